"""Multi-agent trajectory datasets: trajectories, latent strategy vectors and their io.

Paper: Sec. IV-A.
Guide: docs/own-data.md.
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from collections.abc import Callable, Mapping, Sequence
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
            if raw.dtype.kind not in "biuf":
                raise _fail("labels", f"an array of dtype {raw.dtype}", "integer strategy labels")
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
        """The dataset in long format: one row per trajectory, time step and agent.

        Columns, in order:

        - ``trajectory`` (0 ... l-1), ``t`` (0 ... T_j - 1) and ``agent`` (in the order of
          :attr:`agents`);
        - the agents' features: the part of each state column name after ``"<agent>."``, in one
          order shared by all agents; a feature an agent lacks is empty on that agent's rows;
        - ``shared.<column>`` for each state column of no agent (doors, a ball), repeated on every
          agent's row;
        - ``strategy``, the true label, when known;
        - ``latent.0`` ... ``latent.<q-1>``, the latent strategy vector, on the first row of each
          trajectory (empty elsewhere).

        This is the format :meth:`from_long_frame` reads back into the same state columns,
        trajectories, latents and labels. Extras and metadata are not part of it (save as ``.npz``
        to keep them).

        Raises
        ------
        ValueError
            When the long format cannot hold the state columns as they are: an agent's columns not
            named ``"<agent>.<feature>"``, columns out of the order the format reads back (each
            agent's columns in agent order, features in one shared order, then shared columns), or
            a feature named like a reserved column.
        """
        features, shared = self._long_layout()
        n_agents = len(self.agents)
        lengths = self.lengths
        states = np.concatenate(self.trajectories, axis=0)
        n_steps = len(states)
        index = {c: i for i, c in enumerate(self.state_columns)}
        columns: dict[str, Any] = {
            "trajectory": np.repeat(np.repeat(np.arange(len(self)), lengths), n_agents),
            "t": np.repeat(np.concatenate([np.arange(n) for n in lengths]), n_agents),
            "agent": np.tile(np.array(self.agents, dtype=object), n_steps),
        }
        for feature in features:
            block = np.full((n_steps, n_agents), np.nan)
            for a, agent in enumerate(self.agents):
                c = index.get(f"{agent}.{feature}")
                if c is not None:
                    block[:, a] = states[:, c]
            columns[feature] = block.ravel()
        for name in shared:
            columns[_SHARED_PREFIX + name] = np.repeat(states[:, index[name]], n_agents)
        if self.labels is not None:
            columns[LABEL_COLUMN] = np.repeat(np.repeat(self.labels, lengths), n_agents)
        first_rows = np.concatenate([[0], np.cumsum(lengths)[:-1]]) * n_agents
        for i in range(self.latent_dim):
            column = np.full(n_steps * n_agents, np.nan)
            column[first_rows] = self.latents[:, i]
            columns[f"{_LATENT_PREFIX}{i}"] = column
        return pd.DataFrame(columns)

    def _long_layout(self) -> tuple[list[str], list[str]]:
        """The feature names and shared columns of :meth:`to_long_frame`, checked to read back."""
        by_prefix = _columns_by_prefix(self.agents, self.state_columns)
        if dict(self.agent_columns) != by_prefix:
            raise _fail(
                "agent_columns",
                {a: list(c) for a, c in self.agent_columns.items()},
                f"each agent's state columns named '<agent>.<feature>' ({by_prefix}) to write the "
                "long format; save as .npz to keep other groupings",
            )
        sequences: list[list[str]] = []
        for agent in self.agents:
            sequence = []
            for c in by_prefix.get(agent, ()):
                name = _feature_name(self.state_columns[c], agent)
                if name in _RESERVED or name.startswith((_LATENT_PREFIX, _SHARED_PREFIX)):
                    raise _fail(
                        "state_columns",
                        f"{self.state_columns[c]!r}, whose feature name {name!r} is reserved",
                        f"feature names other than {list(_RESERVED)}, 'latent.*' and 'shared.*' "
                        "to write the long format",
                    )
                sequence.append(name)
            sequences.append(sequence)
        features = _merge_orders(sequences)
        owned = {c for cols in by_prefix.values() for c in cols}
        shared = [c for i, c in enumerate(self.state_columns) if i not in owned]
        present = set(self.state_columns)
        expected = [
            f"{a}.{f}" for a in self.agents for f in features if f"{a}.{f}" in present
        ] + shared
        if expected != list(self.state_columns):
            raise _fail(
                "state_columns",
                list(self.state_columns),
                f"the order the long format reads back, {expected} (each agent's columns in agent "
                "order, features in one shared order, then shared columns); reorder the columns "
                "or save as .npz",
            )
        return features, shared

    def summary(self) -> pd.DataFrame:
        """One row per trajectory: its length and, when known, its true strategy label."""
        table = pd.DataFrame({"trajectory": np.arange(len(self)), "length": self.lengths})
        if self.labels is not None:
            table["strategy"] = self.labels
        return table

    # ------------------------------------------------------------------ io
    def save(self, path: str | os.PathLike) -> Path:
        """Save to a compressed ``.npz`` file (written atomically) and return its path.

        Raises
        ------
        ValueError
            On a file name not ending in ``.npz``, or an extra holding Python objects (the file is
            read back without pickle, so only numeric, boolean and string arrays are kept).
        """
        path = Path(path)
        if path.suffix != ".npz":
            raise _fail("path", repr(str(path)), "a file name ending in '.npz'")
        for key, value in self.extras.items():
            if value.dtype.hasobject:
                raise _fail(
                    f"extras[{key!r}]",
                    f"an array of dtype {value.dtype}",
                    "numeric, boolean or string arrays (a .npz dataset is read without pickle)",
                )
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
        """Load a dataset written by :meth:`save` (validated like a new one).

        Raises
        ------
        ValueError
            Naming the file and what is wrong with it: missing, not a zip archive (a text file or
            a single ``.npy`` array renamed), truncated or corrupt, without the dataset's arrays or
            header fields, of another ``format_version``, or holding an invalid dataset.
        """
        path = Path(path)
        if not path.is_file():
            raise _fail(
                "path", repr(str(path)), "an existing .npz file written by TrajectoryDataset.save"
            )
        header, arrays = _read_npz(path)
        extras = {k: arrays[f"extra__{k}"] for k in header["extras"]}
        lengths = arrays["lengths"]
        states = arrays["states"]
        what = f"file {str(path)!r}"
        if lengths.ndim != 1 or lengths.dtype.kind not in "iu" or (lengths < 1).any():
            raise _fail(
                what, f"lengths {lengths.tolist()!r}", "a 1-D array of trajectory lengths >= 1"
            )
        if states.ndim != 2 or int(lengths.sum()) != len(states):
            raise _fail(
                what,
                f"states of shape {states.shape} for lengths summing to {int(lengths.sum())}",
                "one stored state row per time step",
            )
        try:
            return cls(
                trajectories=np.split(states, np.cumsum(lengths)[:-1]),
                latents=arrays["latents"],
                agents=header["agents"],
                state_columns=header["state_columns"],
                agent_columns=header["agent_columns"],
                labels=arrays.get("labels"),
                extras=extras,
                metadata=header["metadata"],
            )
        except ValueError as err:
            raise ValueError(f"{what}: {err}") from None

    @classmethod
    def from_long_frame(
        cls,
        frame: pd.DataFrame,
        features: Sequence[str] | None = None,
        agents: Sequence[str] | None = None,
        latents: np.ndarray | str = "auto",
        label_column: str | None = "auto",
        n_points: int = 20,
        metadata: Mapping[str, Any] | None = None,
    ) -> TrajectoryDataset:
        """Build a dataset from a long-format table (the format of :meth:`to_long_frame`).

        Parameters
        ----------
        frame : DataFrame
            Columns ``trajectory``, ``t``, ``agent`` and the agents' state features; one row per
            trajectory, time step and agent. Time steps are consecutive integers within each
            trajectory, and every agent has a row at every step. Optional columns:
            ``shared.<name>`` (a state column of no agent, the same on every agent's row of a
            step), ``strategy`` (the true label) and ``latent.0`` ... ``latent.<q-1>`` (each
            trajectory's latent vector, on at least one of its rows).
        features : sequence of str, optional
            The agents' feature columns. Defaults to every column except ``trajectory``, ``t``,
            ``agent``, ``strategy``, the label column and the ``latent.*`` and ``shared.*``
            columns; every feature column must hold numbers. A feature empty on every row of an
            agent is not one of that agent's state columns.
        agents : sequence of str, optional
            The expected agents, in order. Defaults to the agents of the table in order of first
            appearance. An agent in the table that is not listed is an error.
        latents : array of shape (l, q), ``"auto"`` or ``"resample"``
            The latent strategy vectors in order of sorted trajectory id; ``"resample"`` for
            :func:`resampled_latents` with ``n_points`` points; ``"auto"`` (default) for the
            ``latent.*`` columns when the table has them, else ``"resample"``.
        label_column : str or None
            The column holding each trajectory's true strategy label (constant within a
            trajectory); ``"auto"`` (default) for ``strategy`` when the table has it; None for no
            labels.
        n_points : int
            Resampled time points per trajectory for ``latents="resample"``.
        metadata : mapping, optional
            Added to the dataset's metadata (which records the ``trajectory_ids``).

        Raises
        ------
        ValueError
            Naming the column and the first bad row: a missing column, a cell that is not a
            number, a gap in ``t`` (naming the trajectory), a missing or repeated row, an unknown
            agent, labels or latents that differ within a trajectory.
        """
        return _from_long(
            cls, frame, features, agents, latents, label_column, n_points, metadata,
            row=lambda i: f"row {i}",
        )  # fmt: skip

    @classmethod
    def from_long_csv(cls, path: str | os.PathLike, **kwargs: Any) -> TrajectoryDataset:
        """Read a long-format CSV (see :meth:`from_long_frame` for the format and options).

        Every cell is read as text first and converted exactly, so numbers written by
        :meth:`to_long_csv` come back bit for bit and an agent named ``NA`` stays ``"NA"``. Errors
        name the file and its line (the header is line 1).
        """
        path = Path(path)
        if not path.is_file():
            raise _fail("path", repr(str(path)), "an existing CSV file")
        try:
            frame = pd.read_csv(path, dtype=str, keep_default_na=False)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
            message = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise _fail(
                f"file {str(path)!r}", f"a file pandas cannot read as CSV ({message})",
                "a long-format CSV with a header line",
            ) from None  # fmt: skip
        try:
            return _from_long(cls, frame, **kwargs, row=lambda i: f"line {int(i) + 2}")
        except ValueError as err:
            raise ValueError(f"file {str(path)!r}: {err}") from None

    def to_long_csv(self, path: str | os.PathLike) -> Path:
        """Write :meth:`to_long_frame` as CSV (atomically) and return the path."""
        frame = self.to_long_frame()
        with atomic_path(path) as tmp:
            frame.to_csv(tmp, index=False)
        return Path(path)


_RESERVED = ("trajectory", "t", "agent", "strategy")
LABEL_COLUMN = "strategy"
"""The long format's column of true strategy labels."""
_LATENT_PREFIX = "latent."
_SHARED_PREFIX = "shared."
_HEADER_FIELDS = (
    "format_version",
    "agents",
    "state_columns",
    "agent_columns",
    "extras",
    "metadata",
)


def _read_npz(path: Path) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The checked header and the arrays of a dataset ``.npz`` file, or a ValueError naming it."""
    what = f"file {str(path)!r}"
    expected = "a .npz dataset file written by TrajectoryDataset.save"
    try:
        archive = np.load(path, allow_pickle=False)
    except (
        ValueError
    ):  # numpy found neither a zip archive nor an .npy array and refused to unpickle
        raise _fail(what, "content that is not a .npz archive", expected) from None
    except (zipfile.BadZipFile, EOFError, OSError) as err:
        raise _fail(
            what, f"a truncated or corrupt archive ({type(err).__name__}: {err})", expected
        ) from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise _fail(what, f"a single .npy array of shape {np.shape(archive)}", expected)
    with archive:
        required = ["header", "states", "lengths", "latents"]
        missing = [k for k in required if k not in archive.files]
        if missing:
            raise _fail(what, f"an archive without the arrays {missing}", expected)
        try:
            arrays = {name: archive[name] for name in archive.files}
        except (ValueError, zipfile.BadZipFile, EOFError, OSError, zlib.error) as err:
            raise _fail(
                what, f"an array that cannot be read ({type(err).__name__}: {err})", expected
            ) from None
    raw = arrays["header"]
    try:
        header = json.loads(str(raw)) if raw.ndim == 0 and raw.dtype.kind == "U" else None
    except json.JSONDecodeError:
        header = None
    if not isinstance(header, dict):
        raise _fail(what, "a header that is not a JSON object", expected)
    missing = [k for k in _HEADER_FIELDS if k not in header]
    if missing:
        raise _fail(
            what, f"a header without {missing}", f"the header fields {list(_HEADER_FIELDS)}"
        )
    version = header["format_version"]
    if version != _FORMAT_VERSION or isinstance(version, bool):
        raise _fail(
            f"{what}: format_version",
            repr(version),
            f"{_FORMAT_VERSION} (the format this version of stratexplain reads)",
        )
    kinds = {
        "agents": (list, "a list of agent names"),
        "state_columns": (list, "a list of column names"),
        "agent_columns": (dict, "a mapping of agent to column indices"),
        "extras": (list, "a list of extra names"),
        "metadata": (dict, "a JSON object"),
    }
    for key, (kind, wanted) in kinds.items():
        if not isinstance(header[key], kind):
            raise _fail(f"{what}: header {key!r}", repr(header[key]), wanted)
    absent = [k for k in header["extras"] if f"extra__{k}" not in arrays]
    if absent:
        raise _fail(what, f"no arrays for the extras {absent}", "one array per extra in the header")
    return header, arrays


def _numbers(
    column: pd.Series, name: str, row: Callable[[Any], str], expected: str = "numbers"
) -> np.ndarray:
    """A column as floats (NaN for empty cells), or an error naming the column and first bad row."""
    if pd.api.types.is_bool_dtype(column) or pd.api.types.is_numeric_dtype(column):
        return column.to_numpy(dtype=float, na_value=np.nan)
    text = column.astype(object).where(column.notna(), "nan").astype(str).str.strip()
    text = text.where(text != "", "nan")
    try:
        return text.to_numpy(dtype=object).astype(float)  # float() of each cell: exact
    except (TypeError, ValueError):
        pass
    values = column.to_numpy(dtype=object)
    for label, value in zip(column.index, values, strict=True):
        if value is None or (isinstance(value, float) and np.isnan(value)):
            continue
        if isinstance(value, str) and not value.strip():
            continue
        try:
            float(value)
        except (TypeError, ValueError):
            raise _fail(
                f"column {name!r}", f"{value!r} in {row(label)}", f"{expected} (or an empty cell)"
            ) from None
    raise _fail(f"column {name!r}", "values that are not numbers", expected)  # pragma: no cover


def _ids(column: pd.Series, row: Callable[[Any], str]) -> np.ndarray:
    """Trajectory ids as an object array of sortable Python scalars (text ids read as ints)."""
    missing = column.isna() | (column.astype(str).str.strip() == "")
    if missing.any():
        raise _fail(
            "column 'trajectory'", f"an empty cell in {row(missing.idxmax())}", "a trajectory id"
        )
    if not pd.api.types.is_numeric_dtype(column):
        text = column.astype(str).str.strip()
        if text.str.fullmatch(r"[-+]?\d+").all():
            return np.array([int(v) for v in text], dtype=object)
        return text.to_numpy(dtype=object)
    return np.array([_jsonable(v) for v in column.to_numpy()], dtype=object)


def _from_long(
    cls: type[TrajectoryDataset],
    frame: pd.DataFrame,
    features: Sequence[str] | None = None,
    agents: Sequence[str] | None = None,
    latents: np.ndarray | str = "auto",
    label_column: str | None = "auto",
    n_points: int = 20,
    metadata: Mapping[str, Any] | None = None,
    *,
    row: Callable[[Any], str],
) -> TrajectoryDataset:
    """:meth:`TrajectoryDataset.from_long_frame`, with ``row`` naming a row in messages."""
    if not isinstance(frame, pd.DataFrame):
        raise _fail("frame", type(frame).__name__, "a pandas DataFrame in long format")
    required = ["trajectory", "t", "agent"]
    missing = [c for c in required if c not in frame.columns]
    if missing:
        header = [str(c)[:60] for c in frame.columns[:12]]
        more = f" and {len(frame.columns) - 12} more" if len(frame.columns) > 12 else ""
        expected = f"the columns {required} and state features, comma-separated"
        seps = [
            s for s in (";", "\t", "|") if len(frame.columns) == 1 and s in str(frame.columns[0])
        ]
        if seps:
            expected += f" (this header is separated by {seps[0]!r}; write the file with ',')"
        raise _fail("columns", f"a table without {missing} (its header: {header}{more})", expected)
    if len(frame) == 0:
        raise _fail("frame", "an empty table", "at least one row")
    names = [str(c) for c in frame.columns]
    if len(set(names)) != len(names):
        raise _fail("columns", names, "distinct column names")
    frame = frame.set_axis(names, axis=1)

    # Which columns are what.
    if label_column == "auto":
        label_column = LABEL_COLUMN if LABEL_COLUMN in names else None
    if label_column is not None and label_column not in names:
        raise _fail("label_column", repr(label_column), f"a column of {names}")
    latent_names = [c for c in names if c.startswith(_LATENT_PREFIX)]
    shared_names = [c for c in names if c.startswith(_SHARED_PREFIX)]
    skip = {*required, LABEL_COLUMN, label_column, *latent_names, *shared_names}
    if features is None:
        features = [c for c in names if c not in skip]
    else:
        features = [str(f) for f in features]
        absent = [c for c in features if c not in names]
        if absent:
            raise _fail("features", f"columns {absent} that the table lacks", f"columns of {names}")
        clash = [
            c for c in features if c in {*required, label_column, *latent_names, *shared_names}
        ]
        if clash:
            raise _fail("features", clash, "state feature columns, not id, label or latent columns")
    if len(set(features)) != len(features):
        raise _fail("features", features, "distinct feature columns")
    if not features and not shared_names:
        raise _fail("features", "no state feature columns", "at least one numeric state column")

    # Agents.
    agent_cells = frame["agent"]
    empty = agent_cells.isna() | (agent_cells.astype(str).str.strip() == "")
    if empty.any():
        raise _fail("column 'agent'", f"an empty cell in {row(empty.idxmax())}", "an agent name")
    agent_of_row = agent_cells.astype(str).to_numpy()
    present = list(dict.fromkeys(agent_of_row))
    agents = present if agents is None else [str(a) for a in agents]
    unknown = [a for a in present if a not in agents]
    if unknown:
        raise _fail("agent", f"unknown agent(s) {unknown}", f"one of {agents}")
    silent = [a for a in agents if a not in present]
    if silent:
        raise _fail("agents", f"{silent} without rows in the table", "a row per agent and step")

    # Trajectories and time steps.
    ids = _ids(frame["trajectory"], row)
    try:
        order = sorted(set(ids.tolist()))
    except TypeError:
        raise _fail("column 'trajectory'", "ids of mixed types", "ids of one type") from None
    rank = {v: i for i, v in enumerate(order)}
    traj = np.array([rank[v] for v in ids.tolist()], dtype=int)
    t_float = _numbers(frame["t"], "t", row, "integer time steps")
    bad = np.isnan(t_float) | (t_float != np.round(t_float))
    if bad.any():
        i = int(np.argmax(bad))
        value = _jsonable(frame["t"].iloc[i])
        raise _fail("column 't'", f"{value!r} in {row(frame.index[i])}", "integer time steps")
    t = t_float.astype(np.int64)
    agent_rank = {a: i for i, a in enumerate(agents)}
    who = np.array([agent_rank[a] for a in agent_of_row], dtype=int)
    keys = pd.DataFrame({"traj": traj, "t": t, "agent": who})
    duplicated = keys.duplicated().to_numpy()
    if duplicated.any():
        i = int(np.argmax(duplicated))
        raise _fail(
            "rows",
            f"a repeated (trajectory, t, agent) = ({order[traj[i]]}, {t[i]}, {agent_of_row[i]}) "
            f"in {row(frame.index[i])}",
            "one row per trajectory, time step and agent",
        )
    steps = keys[["traj", "t"]].drop_duplicates().sort_values(["traj", "t"])
    gap = (steps["traj"].diff() == 0) & (steps["t"].diff() != 1)
    if gap.any():
        pos = int(np.argmax(gap.to_numpy()))
        j, after = int(steps["traj"].iloc[pos]), int(steps["t"].iloc[pos])
        raise _fail(
            "t",
            f"a gap in trajectory {order[j]!r} (t = {int(steps['t'].iloc[pos - 1])} is followed "
            f"by t = {after})",
            "consecutive integer time steps in every trajectory",
        )
    n_agents = len(agents)
    counts = keys.groupby(["traj", "t"], sort=True).size()
    if (counts != n_agents).any():
        j, step = counts.index[int(np.argmax((counts != n_agents).to_numpy()))]
        have = set(keys.loc[(keys["traj"] == j) & (keys["t"] == step), "agent"])
        lacking = [a for a in agents if agent_rank[a] not in have]
        raise _fail(
            "rows",
            f"no row for agent {lacking[0]!r} at trajectory {order[j]!r}, t = {step}",
            "a row for every agent at every time step",
        )

    # Values, ordered by (trajectory, t, agent): row k is step k // n_agents, agent k % n_agents.
    sort = np.lexsort((who, t, traj))
    n_steps = len(frame) // n_agents
    labels_of_rows = frame.index.to_numpy()[sort]
    step_traj = traj[sort][::n_agents]
    step_t = t[sort][::n_agents]

    def values(name: str, expected: str = "numbers") -> np.ndarray:
        return _numbers(frame[name], name, row, expected)[sort]

    state_blocks: list[np.ndarray] = []
    state_columns: list[str] = []
    agent_columns: dict[str, list[int]] = {}
    feature_values = {f: values(f).reshape(n_steps, n_agents) for f in features}
    for a, agent in enumerate(agents):
        for f in features:
            column = feature_values[f][:, a]
            missing_cells = np.isnan(column)
            if missing_cells.all():
                continue  # not a feature of this agent
            if missing_cells.any():
                k = int(np.argmax(missing_cells))
                raise _fail(
                    f"column {f!r}",
                    f"an empty or NaN cell for agent {agent!r} at trajectory "
                    f"{order[step_traj[k]]!r}, t = {step_t[k]} "
                    f"({row(labels_of_rows[k * n_agents + a])})",
                    "a value for every agent at every time step (or none for an agent without "
                    "this feature)",
                )
            agent_columns.setdefault(agent, []).append(len(state_columns))
            state_columns.append(f"{agent}.{f}")
            state_blocks.append(column)
    for name in shared_names:
        block = values(name).reshape(n_steps, n_agents)
        with np.errstate(all="ignore"):
            none = np.isnan(block).all(axis=1)
            low, high = (
                np.nanmin(np.where(none[:, None], 0, block), axis=1),
                np.nanmax(np.where(none[:, None], 0, block), axis=1),
            )
        bad = none | (low != high)
        if bad.any():
            k = int(np.argmax(bad))
            raise _fail(
                f"column {name!r}",
                f"{'no value' if none[k] else 'different values'} at trajectory "
                f"{order[step_traj[k]]!r}, t = {step_t[k]}",
                "one value per time step (shared by the agents' rows)",
            )
        state_columns.append(name[len(_SHARED_PREFIX) :])
        state_blocks.append(low)
    if not state_columns:
        raise _fail("features", "columns empty for every agent", "at least one state value")
    wide = np.stack(state_blocks, axis=1)
    bounds = np.flatnonzero(np.diff(step_traj)) + 1
    trajectories = np.split(wide, bounds)

    def per_trajectory(name: str, expected: str) -> np.ndarray:
        table = pd.DataFrame({"traj": traj, "v": _numbers(frame[name], name, row, expected)})
        stats = table.groupby("traj")["v"].agg(["count", "nunique", "first"])
        stats = stats.reindex(range(len(order)))
        bad = (stats["count"].fillna(0) == 0) | (stats["nunique"].fillna(0) > 1)
        if bad.any():
            j = int(np.argmax(bad.to_numpy()))
            problem = "no value" if not stats["count"].fillna(0).iloc[j] else "several values"
            raise _fail(
                f"column {name!r}",
                f"{problem} in trajectory {order[j]!r}",
                f"one {expected} per trajectory",
            )
        return stats["first"].to_numpy(dtype=float)

    labels = None
    if label_column is not None:
        raw = per_trajectory(label_column, "integer strategy label")
        if not np.all(raw == np.round(raw)):
            j = int(np.argmax(raw != np.round(raw)))
            raise _fail(
                f"column {label_column!r}",
                f"{raw[j]!r} in trajectory {order[j]!r}",
                "integer strategy labels",
            )
        labels = raw.astype(int)
    if isinstance(latents, str):
        if latents not in ("auto", "resample"):
            raise _fail("latents", repr(latents), "an (l, q) array, 'auto' or 'resample'")
        if latents == "auto" and latent_names:
            expected_names = [f"{_LATENT_PREFIX}{i}" for i in range(len(latent_names))]
            if sorted(latent_names, key=_latent_index) != expected_names:
                raise _fail(
                    "columns",
                    f"the latent columns {latent_names}",
                    f"latent.0 ... latent.{len(latent_names) - 1}",
                )
            latents = np.stack([per_trajectory(c, "latent value") for c in expected_names], axis=1)
        else:
            latents = resampled_latents(trajectories, n_points=n_points)
    return cls(
        trajectories=trajectories,
        latents=latents,
        agents=agents,
        state_columns=state_columns,
        agent_columns=agent_columns,
        labels=labels,
        metadata={"trajectory_ids": [_jsonable(i) for i in order], **dict(metadata or {})},
    )


def _merge_orders(sequences: Sequence[Sequence[str]]) -> list[str]:
    """One order of all names that keeps the order of every sequence (when there is one).

    Names come as early as the sequences allow, ties broken by first appearance. When the
    sequences contradict each other, the names come in order of first appearance (and the
    caller's check of the column order reports it).

    Examples
    --------
    >>> _merge_orders([["a0"], ["a", "a0"]])
    ['a', 'a0']
    """
    first: dict[str, int] = {}
    after: dict[str, set[str]] = {}
    for sequence in sequences:
        for name in sequence:
            first.setdefault(name, len(first))
            after.setdefault(name, set())
        for before, name in zip(sequence, sequence[1:], strict=False):
            after[before].add(name)
    waiting = {name: 0 for name in first}
    for successors in after.values():
        for name in successors:
            waiting[name] += 1
    ready = sorted((n for n, w in waiting.items() if w == 0), key=first.__getitem__)
    order: list[str] = []
    while ready:
        name = ready.pop(0)
        order.append(name)
        for successor in after[name]:
            waiting[successor] -= 1
            if waiting[successor] == 0:
                ready.append(successor)
        ready.sort(key=first.__getitem__)
    return order if len(order) == len(first) else sorted(first, key=first.__getitem__)


def _latent_index(name: str) -> tuple[int, str]:
    suffix = name[len(_LATENT_PREFIX) :]
    return (int(suffix), "") if suffix.isdigit() else (10**9, suffix)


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
