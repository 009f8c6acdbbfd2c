"""Multi-agent trajectory datasets: trajectories, latent strategy vectors and their io.

A :class:`TrajectoryDataset` is the dataset :math:`\\mathcal{D} = \\{\\xi_1, \\ldots, \\xi_l\\}` of the
paper (Sec. IV-A) together with the strategy vectors :math:`\\mathcal{L} = \\{z_1, \\ldots, z_l\\}`:
``l`` trajectories of the joint state of ``N`` agents (each trajectory may have its own length), one
latent strategy vector per trajectory, and, when known, each trajectory's true strategy label.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._io import atomic_path
from stratexplain._validation import fail as _fail

__all__ = [
    "TrajectoryDataset",
    "load_dataset",
    "resample_trajectory",
    "resampled_latents",
    "synthetic_dataset",
]

_FORMAT_VERSION = 1


@dataclass(frozen=True, eq=False)
class TrajectoryDataset:
    """Trajectories of ``N`` agents with one latent strategy vector each.

    Parameters
    ----------
    trajectories : sequence of array_like, each of shape (T_j, n)
        The joint state at every time step of each trajectory. Lengths ``T_j >= 1`` may differ;
        the state dimension ``n`` is shared.
    latents : array_like of shape (l, q)
        The latent strategy vector of each of the ``l`` trajectories.
    agents : sequence of str
        Agent names in order, e.g. ``("H", "R")``.
    state_columns : sequence of str
        A name for each of the ``n`` state columns, e.g. ``("H.row", "H.col", "R.row", "R.col")``.
    agent_columns : mapping of str to sequence of int
        Which state columns belong to which agent. Defaults to grouping the columns named
        ``"<agent>.<feature>"`` by their prefix; columns of no agent (shared state such as doors)
        are allowed.
    labels : array_like of int, shape (l,), optional
        True strategy label of each trajectory, when known (demonstrations of a known strategy).
    extras : mapping of str to array_like, optional
        Further per-trajectory arrays (leading axis ``l``), e.g. solver convergence flags.
    metadata : mapping, optional
        Free JSON-serialisable metadata (task name, generator settings, ...).

    Raises
    ------
    ValueError
        On an empty dataset, mismatched shapes, NaN or infinite values, a latent count that differs
        from the trajectory count, or agent columns naming unknown agents or columns. The message
        names the field, the value and what was expected.

    Examples
    --------
    >>> import numpy as np
    >>> ds = TrajectoryDataset(
    ...     trajectories=[np.zeros((3, 2)), np.ones((5, 2))],
    ...     latents=np.eye(2),
    ...     agents=("A", "B"),
    ...     state_columns=("A.x", "B.x"),
    ... )
    >>> len(ds), ds.lengths.tolist(), ds.agent_states(1, "B").shape
    (2, [3, 5], (5, 1))
    """

    trajectories: tuple[np.ndarray, ...]
    latents: np.ndarray
    agents: tuple[str, ...]
    state_columns: tuple[str, ...]
    agent_columns: Mapping[str, tuple[int, ...]] = field(default_factory=dict)
    labels: np.ndarray | None = None
    extras: Mapping[str, np.ndarray] = field(default_factory=dict)
    metadata: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if isinstance(self.trajectories, np.ndarray) and self.trajectories.ndim == 3:
            trajectories = list(self.trajectories)
        else:
            trajectories = list(self.trajectories)
        if len(trajectories) == 0:
            raise _fail("trajectories", "an empty sequence", "at least one trajectory")
        agents = tuple(str(a) for a in self.agents)
        if len(agents) == 0:
            raise _fail("agents", "an empty sequence", "at least one agent name")
        if len(set(agents)) != len(agents):
            raise _fail("agents", list(agents), "distinct agent names")
        columns = tuple(str(c) for c in self.state_columns)
        n = len(columns)
        if n == 0:
            raise _fail("state_columns", "an empty sequence", "one name per state column")
        if len(set(columns)) != n:
            raise _fail("state_columns", list(columns), "distinct column names")

        converted = []
        for j, traj in enumerate(trajectories):
            arr = np.asarray(traj, dtype=float)
            if arr.ndim != 2 or arr.shape[1] != n or arr.shape[0] < 1:
                raise _fail(
                    f"trajectories[{j}]",
                    f"an array of shape {arr.shape}",
                    f"shape (T, {n}) with T >= 1 (one column per state column)",
                )
            if not np.all(np.isfinite(arr)):
                bad = np.argwhere(~np.isfinite(arr))[0]
                raise _fail(
                    f"trajectories[{j}]",
                    f"a non-finite value {arr[tuple(bad)]} at step {bad[0]}, column {columns[bad[1]]!r}",
                    "finite numbers only",
                )
            arr.setflags(write=False)
            converted.append(arr)
        set_(self, "trajectories", tuple(converted))
        n_traj = len(converted)

        latents = np.asarray(self.latents, dtype=float)
        if latents.ndim == 1 and n_traj > 1:
            raise _fail("latents", f"a 1-D array of shape {latents.shape}", f"shape ({n_traj}, q)")
        if latents.ndim == 1:
            latents = latents[None, :]
        if latents.ndim != 2 or latents.shape[1] == 0:
            raise _fail(
                "latents", f"an array of shape {latents.shape}", f"shape ({n_traj}, q), q >= 1"
            )
        if latents.shape[0] != n_traj:
            raise _fail(
                "latents",
                f"{latents.shape[0]} latent vectors",
                f"one per trajectory ({n_traj})",
            )
        if not np.all(np.isfinite(latents)):
            row = int(np.argwhere(~np.isfinite(latents))[0][0])
            raise _fail("latents", f"a non-finite value in row {row}", "finite numbers only")
        latents.setflags(write=False)
        set_(self, "latents", latents)

        if self.labels is not None:
            raw = np.asarray(self.labels)
            if raw.shape != (n_traj,):
                raise _fail("labels", f"an array of shape {raw.shape}", f"shape ({n_traj},)")
            if raw.dtype.kind == "f" and not np.all(np.isfinite(raw)):
                raise _fail("labels", "a non-finite label", "integer strategy labels")
            labels = raw.astype(int)
            if raw.dtype.kind == "f" and not np.array_equal(labels, raw):
                raise _fail("labels", "non-integer values", "integer strategy labels")
            labels.setflags(write=False)
            set_(self, "labels", labels)

        agent_columns = dict(self.agent_columns) or _columns_by_prefix(agents, columns)
        checked: dict[str, tuple[int, ...]] = {}
        for agent, cols in agent_columns.items():
            if agent not in agents:
                raise _fail("agent_columns", f"unknown agent {agent!r}", f"one of {list(agents)}")
            idx = tuple(int(c) for c in cols)
            if any(c < 0 or c >= n for c in idx):
                raise _fail(f"agent_columns[{agent!r}]", list(idx), f"column indices in [0, {n})")
            checked[agent] = idx
        set_(self, "agents", agents)
        set_(self, "state_columns", columns)
        set_(self, "agent_columns", checked)

        extras = {}
        for key, value in dict(self.extras).items():
            arr = np.asarray(value)
            if arr.ndim == 0 or arr.shape[0] != n_traj:
                raise _fail(
                    f"extras[{key!r}]", f"an array of shape {arr.shape}", f"leading axis {n_traj}"
                )
            extras[str(key)] = arr
        set_(self, "extras", extras)
        metadata = dict(self.metadata)
        try:
            json.dumps(metadata)
        except TypeError as err:
            raise _fail(
                "metadata", f"a value that is not JSON-serialisable ({err})", "JSON data"
            ) from None
        set_(self, "metadata", metadata)

    # ------------------------------------------------------------------ views
    def __len__(self) -> int:
        return len(self.trajectories)

    def __repr__(self) -> str:
        lengths = self.lengths
        return (
            f"TrajectoryDataset(l={len(self)}, agents={list(self.agents)}, n={self.state_dim}, "
            f"q={self.latent_dim}, lengths={lengths.min()}..{lengths.max()}, "
            f"labels={'yes' if self.labels is not None else 'no'})"
        )

    @property
    def state_dim(self) -> int:
        """Dimension ``n`` of the joint state."""
        return len(self.state_columns)

    @property
    def latent_dim(self) -> int:
        """Dimension ``q`` of the latent strategy vectors."""
        return int(self.latents.shape[1])

    @property
    def lengths(self) -> np.ndarray:
        """Number of time steps of each trajectory, shape (l,)."""
        return np.array([len(t) for t in self.trajectories], dtype=int)

    def agent_states(self, index: int, agent: str) -> np.ndarray:
        """The columns of trajectory ``index`` that belong to ``agent``, shape (T, d_agent)."""
        if agent not in self.agent_columns:
            raise _fail("agent", repr(agent), f"one of {sorted(self.agent_columns)}")
        return self.trajectories[index][:, list(self.agent_columns[agent])]

    def subset(self, indices: Sequence[int] | np.ndarray) -> TrajectoryDataset:
        """A new dataset holding the trajectories at ``indices`` (in that order)."""
        idx = np.asarray(indices)
        if idx.dtype == bool:
            idx = np.flatnonzero(idx)
        idx = idx.astype(int)
        if idx.size == 0:
            raise _fail("indices", "an empty selection", "at least one trajectory")
        if idx.min() < -len(self) or idx.max() >= len(self):
            raise _fail(
                "indices", f"values in [{idx.min()}, {idx.max()}]", f"indices below {len(self)}"
            )
        return TrajectoryDataset(
            trajectories=[self.trajectories[i] for i in idx],
            latents=self.latents[idx],
            agents=self.agents,
            state_columns=self.state_columns,
            agent_columns=self.agent_columns,
            labels=None if self.labels is None else self.labels[idx],
            extras={k: v[idx] for k, v in self.extras.items()},
            metadata=self.metadata,
        )

    def with_latents(self, latents: np.ndarray) -> TrajectoryDataset:
        """The same trajectories with other latent strategy vectors."""
        return TrajectoryDataset(
            self.trajectories, latents, self.agents, self.state_columns,
            self.agent_columns, self.labels, self.extras, self.metadata,
        )  # fmt: skip

    def to_long_frame(self) -> pd.DataFrame:
        """The trajectories in long format: one row per trajectory, time step and agent.

        Columns are ``trajectory``, ``t``, ``agent`` and the agent's features (the part of its
        state column names after ``"<agent>."``). Shared columns (of no agent) are repeated on every
        agent's row. This is the format :meth:`from_long_csv` reads.
        """
        shared = [
            i for i in range(self.state_dim)
            if not any(i in cols for cols in self.agent_columns.values())
        ]  # fmt: skip
        frames = []
        for agent in self.agents:
            cols = list(self.agent_columns.get(agent, ()))
            names = [_feature_name(self.state_columns[c], agent) for c in cols]
            names += [self.state_columns[c] for c in shared]
            for j, traj in enumerate(self.trajectories):
                block = pd.DataFrame(traj[:, cols + shared], columns=names)
                block.insert(0, "agent", agent)
                block.insert(0, "t", np.arange(len(traj)))
                block.insert(0, "trajectory", j)
                if self.labels is not None:
                    block["strategy"] = int(self.labels[j])
                frames.append(block)
        frame = pd.concat(frames, ignore_index=True)
        return frame.sort_values(["trajectory", "t", "agent"], kind="stable").reset_index(drop=True)

    def summary(self) -> pd.DataFrame:
        """One row per trajectory: its length and, when known, its true strategy label."""
        table = pd.DataFrame({"trajectory": np.arange(len(self)), "length": self.lengths})
        if self.labels is not None:
            table["strategy"] = self.labels
        return table

    # ------------------------------------------------------------------ io
    def save(self, path: str | os.PathLike) -> Path:
        """Save to a compressed ``.npz`` file (written atomically) and return its path."""
        path = Path(path)
        if path.suffix != ".npz":
            raise _fail("path", repr(str(path)), "a file name ending in '.npz'")
        header = {
            "format_version": _FORMAT_VERSION,
            "agents": list(self.agents),
            "state_columns": list(self.state_columns),
            "agent_columns": {a: list(c) for a, c in self.agent_columns.items()},
            "extras": list(self.extras),
            "metadata": dict(self.metadata),
        }
        arrays: dict[str, np.ndarray] = {
            "header": np.array(json.dumps(header)),
            "states": np.concatenate(self.trajectories, axis=0),
            "lengths": self.lengths,
            "latents": self.latents,
        }
        if self.labels is not None:
            arrays["labels"] = self.labels
        for key, value in self.extras.items():
            arrays[f"extra__{key}"] = value
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(fh, **arrays)
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> TrajectoryDataset:
        """Load a dataset written by :meth:`save` (validated like a new one)."""
        path = Path(path)
        if not path.is_file():
            raise _fail(
                "path", repr(str(path)), "an existing .npz file written by TrajectoryDataset.save"
            )
        with np.load(path, allow_pickle=False) as archive:
            missing = {"header", "states", "lengths", "latents"} - set(archive.files)
            if missing:
                raise _fail(
                    "path", f"a file without {sorted(missing)}", "a TrajectoryDataset .npz file"
                )
            header = json.loads(str(archive["header"]))
            lengths = archive["lengths"].astype(int)
            states = archive["states"]
            if lengths.sum() != len(states):
                raise _fail(
                    "lengths", f"a total of {lengths.sum()} steps", f"{len(states)} stored states"
                )
            splits = np.split(states, np.cumsum(lengths)[:-1])
            return cls(
                trajectories=splits,
                latents=archive["latents"],
                agents=header["agents"],
                state_columns=header["state_columns"],
                agent_columns=header["agent_columns"],
                labels=archive["labels"] if "labels" in archive.files else None,
                extras={k: archive[f"extra__{k}"] for k in header["extras"]},
                metadata=header["metadata"],
            )

    @classmethod
    def from_long_frame(
        cls,
        frame: pd.DataFrame,
        features: Sequence[str] | None = None,
        agents: Sequence[str] | None = None,
        latents: np.ndarray | str = "resample",
        label_column: str | None = None,
        n_points: int = 20,
        metadata: Mapping[str, Any] | None = None,
    ) -> TrajectoryDataset:
        """Build a dataset from a long-format table.

        Parameters
        ----------
        frame : DataFrame
            Columns ``trajectory``, ``t``, ``agent`` and the agents' state features; one row per
            trajectory, time step and agent. Every agent must have a row at every time step of
            every trajectory.
        features : sequence of str, optional
            The state feature columns (same for every agent). Defaults to every numeric column
            other than ``trajectory``, ``t`` and ``label_column``.
        agents : sequence of str, optional
            The expected agents, in order. Defaults to the agents of the table in order of first
            appearance. An agent in the table that is not listed is an error.
        latents : array of shape (l, q) or ``"resample"``
            The latent strategy vectors in order of sorted trajectory id, or ``"resample"`` to use
            :func:`resampled_latents` with ``n_points`` points.
        label_column : str, optional
            A column holding each trajectory's true strategy label (constant within a trajectory).
        """
        required = ["trajectory", "t", "agent"]
        missing = [c for c in required if c not in frame.columns]
        if missing:
            raise _fail(
                "columns",
                f"a table without {missing}",
                f"the columns {required} and state features",
            )
        if len(frame) == 0:
            raise _fail("frame", "an empty table", "at least one row")
        present = list(dict.fromkeys(frame["agent"].astype(str)))
        if agents is None:
            agents = present
        agents = [str(a) for a in agents]
        unknown = [a for a in present if a not in agents]
        if unknown:
            raise _fail("agent", f"unknown agent(s) {unknown}", f"one of {agents}")
        if features is None:
            skip = set(required) | {label_column}
            features = [
                c
                for c in frame.columns
                if c not in skip and pd.api.types.is_numeric_dtype(frame[c])
            ]
        features = list(features)
        absent = [c for c in features if c not in frame.columns]
        if absent:
            raise _fail(
                "features",
                f"columns {absent} that the table lacks",
                f"columns of {list(frame.columns)}",
            )
        if not features:
            raise _fail("features", "no state feature columns", "at least one numeric state column")
        for c in features:
            if not pd.api.types.is_numeric_dtype(frame[c]):
                raise _fail(f"column {c!r}", f"dtype {frame[c].dtype}", "numeric state values")

        frame = frame.assign(agent=frame["agent"].astype(str))
        duplicated = frame.duplicated(["trajectory", "t", "agent"])
        if duplicated.any():
            row = frame[duplicated].iloc[0]
            raise _fail(
                "rows",
                f"a repeated (trajectory, t, agent) = ({row.trajectory}, {row.t}, {row.agent})",
                "one row per trajectory, time step and agent",
            )
        steps = frame[["trajectory", "t"]].drop_duplicates().sort_values(["trajectory", "t"])
        wide = steps.set_index(["trajectory", "t"])
        for agent in agents:
            block = frame.loc[frame["agent"] == agent, ["trajectory", "t", *features]]
            block = block.set_index(["trajectory", "t"]).add_prefix(f"{agent}.")
            wide = wide.join(block, how="left")
        state_columns = [f"{a}.{f}" for a in agents for f in features]
        values = wide[state_columns].to_numpy(dtype=float)
        if np.isnan(values).any():
            t_idx, c_idx = np.argwhere(np.isnan(values))[0]
            traj, t = wide.index[t_idx]
            raise _fail(
                f"state {state_columns[c_idx]!r}",
                f"a missing or NaN value at trajectory {traj}, t = {t}",
                "a value for every agent at every time step",
            )
        ids = wide.index.get_level_values("trajectory").to_numpy()
        order = sorted(set(ids.tolist()))
        trajectories = [values[ids == i] for i in order]
        labels = None
        if label_column is not None:
            if label_column not in frame.columns:
                raise _fail(
                    "label_column", repr(label_column), f"a column of {list(frame.columns)}"
                )
            per_traj = frame.groupby("trajectory")[label_column].nunique()
            if (per_traj > 1).any():
                raise _fail(
                    label_column,
                    f"several labels in trajectory {per_traj.idxmax()}",
                    "one label per trajectory",
                )
            labels = frame.groupby("trajectory")[label_column].first().reindex(order).to_numpy()
        if isinstance(latents, str):
            if latents != "resample":
                raise _fail("latents", repr(latents), "an (l, q) array or 'resample'")
            latents = resampled_latents(trajectories, n_points=n_points)
        return cls(
            trajectories=trajectories,
            latents=latents,
            agents=agents,
            state_columns=state_columns,
            labels=labels,
            metadata={"trajectory_ids": [_jsonable(i) for i in order], **dict(metadata or {})},
        )

    @classmethod
    def from_long_csv(cls, path: str | os.PathLike, **kwargs: Any) -> TrajectoryDataset:
        """Read a long-format CSV (see :meth:`from_long_frame` for the format and options)."""
        path = Path(path)
        if not path.is_file():
            raise _fail("path", repr(str(path)), "an existing CSV file")
        return cls.from_long_frame(pd.read_csv(path), **kwargs)

    def to_long_csv(self, path: str | os.PathLike) -> Path:
        """Write :meth:`to_long_frame` as CSV (atomically) and return the path."""
        with atomic_path(path) as tmp:
            self.to_long_frame().to_csv(tmp, index=False)
        return Path(path)


def _jsonable(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


def _feature_name(column: str, agent: str) -> str:
    prefix = f"{agent}."
    return column[len(prefix) :] if column.startswith(prefix) else column


def _columns_by_prefix(agents: Sequence[str], columns: Sequence[str]) -> dict[str, tuple[int, ...]]:
    grouped: dict[str, tuple[int, ...]] = {}
    for agent in agents:
        idx = tuple(i for i, c in enumerate(columns) if c.startswith(f"{agent}."))
        if idx:
            grouped[agent] = idx
    return grouped


def resample_trajectory(trajectory: np.ndarray, n_points: int) -> np.ndarray:
    """Resample a trajectory at ``n_points`` equally spaced normalised times in [0, 1].

    Linear interpolation between steps; a one-step trajectory is repeated.

    Examples
    --------
    >>> resample_trajectory(np.array([[0.0], [2.0]]), 3).ravel().tolist()
    [0.0, 1.0, 2.0]
    """
    traj = np.asarray(trajectory, dtype=float)
    if traj.ndim != 2:
        raise _fail("trajectory", f"an array of shape {traj.shape}", "shape (T, n)")
    if n_points < 2:
        raise _fail("n_points", n_points, "an integer >= 2")
    if len(traj) == 1:
        return np.repeat(traj, n_points, axis=0)
    src = np.linspace(0.0, 1.0, len(traj))
    dst = np.linspace(0.0, 1.0, n_points)
    return np.stack([np.interp(dst, src, traj[:, c]) for c in range(traj.shape[1])], axis=1)


def resampled_latents(
    trajectories: Sequence[np.ndarray], n_points: int = 20, columns: Sequence[int] | None = None
) -> np.ndarray:
    """Latent strategy vectors as flattened, time-normalised resamplings of the trajectories.

    The paper's footnote to Sec. IV-A allows flattened trajectories as strategy vectors; resampling
    to a fixed number of normalised times makes trajectories of different lengths comparable.

    Parameters
    ----------
    trajectories : sequence of arrays of shape (T_j, n)
    n_points : int
        Resampled time points per trajectory.
    columns : sequence of int, optional
        The state columns to keep (for example only positions). Defaults to all.

    Returns
    -------
    ndarray of shape (l, n_points * len(columns))
    """
    rows = []
    for traj in trajectories:
        traj = np.asarray(traj, dtype=float)
        if columns is not None:
            traj = traj[:, list(columns)]
        rows.append(resample_trajectory(traj, n_points).ravel())
    return np.stack(rows)


def synthetic_dataset(
    n_per_strategy: int = 30,
    n_strategies: int = 3,
    length: tuple[int, int] = (20, 40),
    noise: float = 0.15,
    seed: int = 0,
) -> TrajectoryDataset:
    """A small synthetic two-agent dataset with a known number of strategies.

    Agents ``"A"`` and ``"B"`` move in the plane from fixed starts to fixed goals; each strategy
    routes them through its own pair of waypoints (evenly spread on a circle), with Gaussian noise
    and a random length per trajectory. Useful to try the pipeline before bringing real data.

    Parameters
    ----------
    n_per_strategy : int
        Trajectories per strategy.
    n_strategies : int
        Number of strategies (true clusters), at least 1.
    length : (int, int)
        Inclusive range of trajectory lengths.
    noise : float
        Standard deviation of the positional noise.
    seed : int
        Seed of the random generator; the same seed gives the same dataset.

    Examples
    --------
    >>> ds = synthetic_dataset(n_per_strategy=5, n_strategies=2, seed=1)
    >>> len(ds), sorted(set(ds.labels.tolist()))
    (10, [0, 1])
    """
    if n_per_strategy < 1:
        raise _fail("n_per_strategy", n_per_strategy, "an integer >= 1")
    if n_strategies < 1:
        raise _fail("n_strategies", n_strategies, "an integer >= 1")
    lo, hi = length
    if not 2 <= lo <= hi:
        raise _fail("length", length, "a range (lo, hi) with 2 <= lo <= hi")
    if noise < 0:
        raise _fail("noise", noise, "a non-negative standard deviation")
    rng = np.random.default_rng(seed)
    starts = np.array([[-2.0, 0.0], [2.0, 0.0]])
    goals = np.array([[2.0, 0.0], [-2.0, 0.0]])
    trajectories, labels = [], []
    for s in range(n_strategies):
        angle = 2 * np.pi * s / n_strategies + np.pi / 2
        way = np.array([[np.cos(angle), np.sin(angle)], [-np.cos(angle), -np.sin(angle)]]) * 1.5
        for _ in range(n_per_strategy):
            T = int(rng.integers(lo, hi + 1))
            tau = np.linspace(0.0, 1.0, T)[:, None]
            # Each agent passes its waypoint at mid-course: piecewise-linear start -> waypoint -> goal.
            first = np.minimum(tau * 2, 1.0)
            second = np.clip(tau * 2 - 1, 0.0, 1.0)
            agents_xy = [
                starts[a] + first * (way[a] - starts[a]) + second * (goals[a] - way[a])
                for a in range(2)
            ]
            traj = np.concatenate(agents_xy, axis=1) + rng.normal(0.0, noise, (T, 4))
            trajectories.append(traj)
            labels.append(s)
    return TrajectoryDataset(
        trajectories=trajectories,
        latents=resampled_latents(trajectories, n_points=20),
        agents=("A", "B"),
        state_columns=("A.x", "A.y", "B.x", "B.y"),
        labels=np.array(labels),
        metadata={
            "task": "synthetic",
            "generator": "stratexplain.data.synthetic_dataset",
            "n_per_strategy": n_per_strategy,
            "n_strategies": n_strategies,
            "seed": seed,
        },
    )


def load_dataset(
    source: str | os.PathLike, seed: int = 0, **synthetic_options: Any
) -> TrajectoryDataset:
    """Load a dataset by name or path: ``"synthetic"``, a ``.npz`` file or a long-format ``.csv``.

    Parameters
    ----------
    source : str or path-like
        ``"synthetic"`` for :func:`synthetic_dataset` (``seed`` and ``synthetic_options`` are passed
        on), or the path of a file written by :meth:`TrajectoryDataset.save` (``.npz``) or in the
        long format of :meth:`TrajectoryDataset.from_long_csv` (``.csv``, latents by resampling).
    """
    if str(source) == "synthetic":
        return synthetic_dataset(seed=seed, **synthetic_options)
    path = Path(source)
    if path.suffix == ".npz":
        return TrajectoryDataset.load(path)
    if path.suffix == ".csv":
        return TrajectoryDataset.from_long_csv(path)
    raise _fail(
        "source", repr(str(source)), "'synthetic', a .npz dataset file or a long-format .csv file"
    )
