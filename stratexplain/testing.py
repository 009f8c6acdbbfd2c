"""A conformance check for tasks, in the manner of PettingZoo's ``api_test``.

Paper: none (the conformance check of a task).
Guide: docs/own-task.md.

Examples
--------
>>> from stratexplain.tasks import get_task
>>> check_task(get_task("synthetic"), n=12)
"""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np

from stratexplain.critical import Categorical, Gaussian
from stratexplain.data import TrajectoryDataset
from stratexplain.narration.narrator import MAX_WORDS, word_count

__all__ = ["check_task"]


class _Check:
    """Collects the task's name for messages and turns a method's exception into a failure."""

    def __init__(self, task: Any) -> None:
        self.task = task
        self.label = str(getattr(task, "name", type(task).__name__))

    def fail(self, method: str, problem: str) -> AssertionError:
        return AssertionError(f"{self.label}.{method}: {problem}")

    def call(self, method: str, *args: Any, **kwargs: Any) -> Any:
        fn = getattr(self.task, method, None)
        if not callable(fn):
            raise self.fail(method, "missing; the task interface requires it")
        try:
            return fn(*args, **kwargs)
        except Exception as error:  # any failure of the user's code is the method's failure
            raise self.fail(method, f"raised {type(error).__name__}: {error}") from error

    def text(self, method: str, value: Any) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(method, f"returned {value!r}; expected a non-empty string")
        return value


def _same_dataset(a: TrajectoryDataset, b: TrajectoryDataset) -> bool:
    if len(a) != len(b) or a.state_columns != b.state_columns:
        return False
    if not all(np.array_equal(x, y) for x, y in zip(a.trajectories, b.trajectories, strict=True)):
        return False
    if not np.array_equal(a.latents, b.latents):
        return False
    if (a.labels is None) != (b.labels is None):
        return False
    return a.labels is None or np.array_equal(a.labels, b.labels)


def _check_identity(check: _Check) -> tuple[str, ...]:
    name = getattr(check.task, "name", None)
    if not isinstance(name, str) or not name.strip():
        raise check.fail("name", f"is {name!r}; expected a non-empty string")
    agents = getattr(check.task, "agents", None)
    if (
        not isinstance(agents, tuple)
        or not agents
        or not all(isinstance(a, str) and a for a in agents)
        or len(set(agents)) != len(agents)
    ):
        raise check.fail("agents", f"is {agents!r}; expected a tuple of distinct agent names")
    return agents


def _check_dataset(check: _Check, n: int, seed: int, agents: tuple[str, ...]) -> TrajectoryDataset:
    ds = check.call("dataset", n, seed=seed)
    if not isinstance(ds, TrajectoryDataset):
        raise check.fail("dataset", f"returned {type(ds).__name__}; expected a TrajectoryDataset")
    if not 2 <= len(ds) <= n:
        raise check.fail("dataset", f"returned {len(ds)} trajectories for n={n}; expected 2..{n}")
    if tuple(ds.agents) != agents:
        raise check.fail("dataset", f"has agents {ds.agents}; expected the task's agents {agents}")
    latents = np.asarray(ds.latents)
    if latents.ndim != 2 or len(latents) != len(ds) or not np.all(np.isfinite(latents)):
        raise check.fail(
            "dataset",
            f"has latents of shape {latents.shape}; expected ({len(ds)}, q) finite strategy vectors",
        )
    again = check.call("dataset", n, seed=seed)
    if not isinstance(again, TrajectoryDataset) or not _same_dataset(ds, again):
        raise check.fail("dataset", f"gave different data for the same seed ({seed})")
    return ds


def _check_discretize(check: _Check, ds: TrajectoryDataset) -> None:
    for i in (0, len(ds) - 1):
        traj = ds.trajectories[i]
        feat = np.asarray(check.call("discretize", traj))
        if feat.ndim != 2 or feat.shape[0] != len(traj):
            raise check.fail(
                "discretize",
                f"returned shape {feat.shape} for states of shape {np.shape(traj)}; expected "
                f"({len(traj)}, d)",
            )
        if not np.issubdtype(feat.dtype, np.number) or not np.all(np.isfinite(feat)):
            raise check.fail("discretize", "returned non-numeric or non-finite features")
        if not np.array_equal(feat, np.asarray(check.call("discretize", traj))):
            raise check.fail("discretize", "gave different features for the same states")
    k = getattr(check.task, "n_landmark_clusters", None)
    if k is not None and (isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1):
        raise check.fail("n_landmark_clusters", f"is {k!r}; expected an integer >= 1")


def _check_drawing(check: _Check, ds: TrajectoryDataset) -> None:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    with matplotlib.rc_context({"figure.max_open_warning": 0}):
        for method, value in (
            ("draw_state", ds.trajectories[0][0]),
            ("draw_state", ds.trajectories[-1][-1]),
            ("draw_trajectory", ds.trajectories[0]),
        ):
            fig = Figure(figsize=(3, 3))
            ax = fig.add_subplot()
            result = check.call(method, value, ax=ax)
            if result is not None and not isinstance(result, Axes):
                raise check.fail(method, f"returned {type(result).__name__}; expected the Axes")
            try:
                fig.canvas.draw()  # the artists must render, not only be created
            except Exception as error:
                raise check.fail(method, f"made a figure that fails to render: {error}") from error


def _check_words(check: _Check, ds: TrajectoryDataset) -> None:
    description = check.text("game_description", check.call("game_description"))
    if description != check.call("game_description"):
        raise check.fail("game_description", "changed between two calls")
    first, last = ds.trajectories[0][0], ds.trajectories[0][-1]
    for state in (first, last):
        said = check.text("describe_state", check.call("describe_state", state))
        if said != check.call("describe_state", state):
            raise check.fail("describe_state", "described the same state differently")
    pairs = [(first, last), (last, first), (first, first)]
    if len(ds) > 1:
        pairs.append((ds.trajectories[1][0], ds.trajectories[1][-1]))
    for b, c in pairs:
        text = check.text("narrate", check.call("narrate", b, c))
        n_words = word_count(text)
        if n_words > MAX_WORDS:
            raise check.fail(
                "narrate", f"returned {n_words} words ({text!r}); expected fewer than 15"
            )
        if text != check.call("narrate", b, c):
            raise check.fail("narrate", "narrated the same pair differently")


def _check_optional(check: _Check, ds: TrajectoryDataset, seed: int) -> None:
    has_names = callable(getattr(check.task, "strategy_names", None))
    has_policies = callable(getattr(check.task, "strategy_policies", None))
    if not (has_names or has_policies):
        return
    from stratexplain.clustering import cluster_strategies

    clusters = cluster_strategies(ds, k=2, k_range=range(2, 3), seed=seed)
    if has_names:
        names = check.call("strategy_names", ds, clusters)
        if len(list(names)) != clusters.k or not all(isinstance(s, str) for s in names):
            raise check.fail("strategy_names", f"returned {names!r}; expected {clusters.k} strings")
    if has_policies:
        policies = list(check.call("strategy_policies", ds, clusters))
        if len(policies) != clusters.k or not all(callable(p) for p in policies):
            raise check.fail(
                "strategy_policies",
                f"returned {len(policies)} items; expected {clusters.k} callables",
            )
        traj = ds.trajectories[int(clusters.representatives[0])]
        for t in (0, len(traj) - 1):
            for i, policy in enumerate(policies):
                try:
                    dist = policy(traj[t], t)
                except Exception as error:
                    raise check.fail(
                        "strategy_policies",
                        f"policy {i} raised {type(error).__name__} at step {t}: {error}",
                    ) from error
                if not isinstance(dist, Categorical | Gaussian):
                    raise check.fail(
                        "strategy_policies",
                        f"policy {i} returned {type(dist).__name__} at step {t}; expected a "
                        "Categorical or a Gaussian",
                    )


def check_task(task: Any, n: int = 12, seed: int = 0) -> None:
    """Check that ``task`` implements the task interface; raise at the first method that does not.

    Checks, in this order: ``name`` and ``agents``; ``dataset(n, seed)`` (a
    :class:`~stratexplain.data.TrajectoryDataset` of at most ``n`` trajectories with the task's
    agents and finite latents, the same for the same seed); ``discretize`` (one feature row per
    state, deterministic) and ``n_landmark_clusters``; ``draw_state`` and ``draw_trajectory``
    (they draw on a figure that renders); ``game_description``, ``describe_state`` and
    ``narrate`` (non-empty, deterministic, narrations under 15 words); and, when present,
    ``strategy_names`` and ``strategy_policies``.

    Parameters
    ----------
    task : Task
        The task to check.
    n : int
        Trajectories of the test dataset (at least 4).
    seed : int
        Its seed.

    Raises
    ------
    AssertionError
        Naming the first method that breaks the interface and how.
    ValueError
        When ``n`` or ``seed`` is not valid.
    """
    from stratexplain._validation import check_int

    n = check_int("n", n, low=4)
    seed = check_int("seed", seed, low=0)
    check = _Check(task)
    agents = _check_identity(check)
    ds = _check_dataset(check, n, seed, agents)
    _check_discretize(check, ds)
    _check_drawing(check, ds)
    _check_words(check, ds)
    _check_optional(check, ds, seed)
