"""Strategy-conditioned landmark states (paper Sec. IV-B, Definition 1).

Paper: Sec. IV-B.
Guide: docs/method.md.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from sklearn.cluster import KMeans

from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset

__all__ = [
    "Landmark",
    "StrategyLandmarks",
    "align_landmarks",
    "as_discretization",
    "find_landmarks",
]

Discretize = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class Landmark:
    """One landmark of one strategy.

    Attributes
    ----------
    strategy : int
        The strategy cluster it belongs to.
    order : int
        Its place in the strategy's sequence of landmarks (1-based, by mean normalised time).
    coverage : float
        Fraction of the strategy's trajectories that visit it.
    time : float
        Mean normalised time in [0, 1] of the visits (each visiting trajectory weighs the same).
    state : ndarray of shape (n,)
        The representative real state: the medoid of the state cluster.
    feature : ndarray of shape (d,)
        The medoid's discretised features.
    trajectory : int
        Index (in the dataset) of the trajectory the medoid comes from.
    step : int
        Time step of the medoid in that trajectory.
    n_states : int
        Number of discretised states in the state cluster.
    kind : str
        ``"landmark"``: a state cluster of Definition 1; ``"critical"``: the strategy's
        strategy-critical state (appendix A), put first by
        :func:`~stratexplain.critical.with_initial_landmarks`.
    state_cluster : int
        The state cluster's number among the strategy's (``state_cluster`` of
        :attr:`StrategyLandmarks.assignments`); -1 for a critical state.
    """

    strategy: int
    order: int
    coverage: float
    time: float
    state: np.ndarray
    feature: np.ndarray
    trajectory: int
    step: int
    n_states: int
    kind: str = "landmark"
    state_cluster: int = -1


@dataclass(frozen=True, eq=False)
class StrategyLandmarks:
    """The landmarks of every strategy cluster.

    Attributes
    ----------
    landmarks : tuple of Landmark
        All landmarks, by strategy and then order.
    candidates : DataFrame
        Every state cluster considered (kept or not): strategy, coverage, time, n_states, kept.
    min_coverage : float
        The coverage threshold used.
    n_state_clusters : int
        The number of state clusters ``k_i`` asked for per strategy.
    assignments : DataFrame or None
        The state cluster of every state of every trajectory: ``strategy``, ``trajectory``,
        ``step``, ``state_cluster`` (from which the coverage and time of every candidate can be
        recomputed).
    """

    landmarks: tuple[Landmark, ...]
    candidates: pd.DataFrame
    min_coverage: float
    n_state_clusters: int
    assignments: pd.DataFrame | None = None

    @property
    def strategies(self) -> list[int]:
        """The strategy clusters, in order."""
        return sorted(set(self.candidates["strategy"]))

    def for_strategy(self, strategy: int) -> list[Landmark]:
        """The landmarks of one strategy, in temporal order."""
        if strategy not in self.strategies:
            raise ValueError(f"strategy: got {strategy}; expected one of {self.strategies}")
        return [lm for lm in self.landmarks if lm.strategy == strategy]

    def states(self, strategy: int) -> np.ndarray:
        """The representative states of one strategy's landmarks, shape (n_landmarks, n)."""
        chosen = self.for_strategy(strategy)
        if not chosen:
            return np.empty((0, 0))
        return np.stack([lm.state for lm in chosen])

    def to_frame(self) -> pd.DataFrame:
        """One row per landmark.

        Columns ``strategy``, ``order``, ``kind`` (``"critical"`` or ``"landmark"``),
        ``coverage``, ``time``, ``state``, then ``trajectory`` and ``step`` (where the state
        comes from), ``n_states`` and ``state_cluster``.
        """
        columns = [
            "strategy",
            "order",
            "kind",
            "coverage",
            "time",
            "state",
            "trajectory",
            "step",
            "n_states",
            "state_cluster",
        ]
        return pd.DataFrame(
            [
                {
                    "strategy": lm.strategy,
                    "order": lm.order,
                    "kind": lm.kind,
                    "coverage": lm.coverage,
                    "time": lm.time,
                    "state": np.array2string(lm.state, precision=3, separator=", "),
                    "trajectory": lm.trajectory,
                    "step": lm.step,
                    "n_states": lm.n_states,
                    "state_cluster": lm.state_cluster,
                }
                for lm in self.landmarks
            ],
            columns=columns,
        )


def _identity(states: np.ndarray) -> np.ndarray:
    return np.asarray(states, dtype=float)


def as_discretization(discretize: Discretize | Any | None) -> Discretize:
    """The discretisation function meant by ``discretize``: itself, a task's method, or identity.

    Raises
    ------
    ValueError
        For an object that is neither callable nor has a ``discretize`` method.
    """
    if discretize is None:
        return _identity
    if callable(discretize):
        return discretize
    method = getattr(discretize, "discretize", None)
    if not callable(method):
        raise ValueError(
            f"discretize: got {type(discretize).__name__}, which has no discretize(states); "
            "expected a task with a state discretisation or a function of the states"
        )
    return method


def _medoid(points: np.ndarray) -> int:
    """Index of the point with the least total distance to the others (a subsample when large)."""
    if len(points) > 2000:
        # Distances to a fixed, evenly spaced subsample keep memory bounded; deterministic.
        ref = points[np.linspace(0, len(points) - 1, 2000).astype(int)]
    else:
        ref = points
    total = np.zeros(len(points))
    for start in range(0, len(points), 1024):
        block = points[start : start + 1024]
        total[start : start + 1024] = np.linalg.norm(
            block[:, None, :] - ref[None, :, :], axis=2
        ).sum(1)
    return int(np.argmin(total))


def find_landmarks(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    discretize: Discretize | Any | None = None,
    n_state_clusters: int = 8,
    min_coverage: float = 0.95,
    seed: int = 0,
) -> StrategyLandmarks:
    """Find the strategy-conditioned landmark states of every strategy cluster.

    Parameters
    ----------
    dataset : TrajectoryDataset
        The trajectories whose latents were clustered.
    clusters : StrategyClusters
        The strategy clusters of ``dataset`` (``clusters.labels`` has one entry per trajectory).
    discretize : callable or task, optional
        Maps a trajectory's joint states (T, n) to discrete features (T, d); a task stands for its
        ``discretize`` method. Defaults to the raw states.
    n_state_clusters : int
        ``k_i``, the number of state clusters per strategy (fewer when a strategy has fewer
        distinct discretised states).
    min_coverage : float
        Keep the state clusters visited by at least this fraction of the strategy's trajectories;
        Definition 1 asks for all (1.0).
    seed : int
        Seed of the state clustering.

    Returns
    -------
    StrategyLandmarks

    Notes
    -----
    Each trajectory's time steps are normalised to ``t / (T - 1)``. A state cluster's time is the
    mean, over the trajectories that visit it, of their mean normalised visit time, so long and
    short games weigh the same; landmarks are ordered by it. The representative state is the
    medoid of the cluster's discretised states, so it is a real state of the data.

    Examples
    --------
    >>> from stratexplain.clustering import cluster_strategies
    >>> from stratexplain.data import synthetic_dataset
    >>> ds = synthetic_dataset(n_per_strategy=10, n_strategies=2, noise=0.05)
    >>> result = find_landmarks(ds, cluster_strategies(ds), n_state_clusters=3, min_coverage=1.0)
    >>> [lm.order for lm in result.for_strategy(0)]
    [1, 2, 3]
    """
    if not isinstance(dataset, TrajectoryDataset):
        raise ValueError(f"dataset: got {type(dataset).__name__}; expected a TrajectoryDataset")
    if not isinstance(clusters, StrategyClusters):
        raise ValueError(
            f"clusters: got {type(clusters).__name__}; expected the StrategyClusters of the dataset"
        )
    if len(clusters.labels) != len(dataset):
        raise ValueError(
            f"clusters: got labels for {len(clusters.labels)} trajectories; expected one per "
            f"trajectory of the dataset ({len(dataset)})"
        )
    if (
        isinstance(n_state_clusters, bool)
        or not isinstance(n_state_clusters, int | np.integer)
        or n_state_clusters < 1
    ):
        raise ValueError(f"n_state_clusters: got {n_state_clusters!r}; expected an integer >= 1")
    if (
        isinstance(min_coverage, bool)
        or not isinstance(min_coverage, int | float)
        or not 0.0 < min_coverage <= 1.0
    ):
        raise ValueError(f"min_coverage: got {min_coverage!r}; expected a fraction in (0, 1]")
    discretize = as_discretization(discretize)
    sizes = clusters.sizes
    if np.any(sizes < 2):
        lonely = np.flatnonzero(sizes < 2).tolist()
        raise ValueError(
            f"clusters: got strategy cluster(s) {lonely} with a single trajectory; expected at least "
            "2 trajectories per strategy for landmarks to mean anything (choose a smaller k)"
        )

    landmarks: list[Landmark] = []
    rows = []
    assigned = []
    for strategy in range(clusters.k):
        members = clusters.members(strategy)
        features, times, owners, steps = [], [], [], []
        for j in members:
            traj = dataset.trajectories[j]
            feat = np.asarray(discretize(traj), dtype=float)
            if feat.ndim != 2 or len(feat) != len(traj):
                raise ValueError(
                    f"discretize: returned shape {feat.shape} for a trajectory of {len(traj)} steps; "
                    f"expected ({len(traj)}, d)"
                )
            features.append(feat)
            times.append(np.arange(len(traj)) / max(len(traj) - 1, 1))
            owners.append(np.full(len(traj), j))
            steps.append(np.arange(len(traj)))
        x = np.concatenate(features)
        time = np.concatenate(times)
        owner = np.concatenate(owners)
        step = np.concatenate(steps)
        n_distinct = len(np.unique(x, axis=0))
        k_i = int(min(n_state_clusters, n_distinct))
        assignment = KMeans(n_clusters=k_i, n_init=10, random_state=seed).fit_predict(x)
        assigned.append(
            pd.DataFrame(
                {
                    "strategy": strategy,
                    "trajectory": owner,
                    "step": step,
                    "state_cluster": assignment,
                }
            )
        )

        kept = []
        for c in range(k_i):
            inside = assignment == c
            visitors = np.unique(owner[inside])
            coverage = len(visitors) / len(members)
            per_traj = [time[inside & (owner == j)].mean() for j in visitors]
            mean_time = float(np.mean(per_traj))
            keep = coverage >= min_coverage - 1e-12
            rows.append(
                {
                    "strategy": strategy,
                    "state_cluster": c,
                    "coverage": coverage,
                    "time": mean_time,
                    "n_states": int(inside.sum()),
                    "kept": keep,
                }
            )
            if keep:
                idx = np.flatnonzero(inside)
                medoid = idx[_medoid(x[idx])]
                kept.append((mean_time, coverage, medoid, int(inside.sum()), c))
        for order, (mean_time, coverage, medoid, size, c) in enumerate(sorted(kept), start=1):
            j, t = int(owner[medoid]), int(step[medoid])
            landmarks.append(
                Landmark(
                    strategy=strategy,
                    order=order,
                    coverage=float(coverage),
                    time=mean_time,
                    state=np.array(dataset.trajectories[j][t]),
                    feature=x[medoid],
                    trajectory=j,
                    step=t,
                    n_states=size,
                    kind="landmark",
                    state_cluster=int(c),
                )
            )
    candidates = (
        pd.DataFrame(rows).sort_values(["strategy", "time"], kind="stable").reset_index(drop=True)
    )
    return StrategyLandmarks(
        tuple(landmarks),
        candidates,
        float(min_coverage),
        int(n_state_clusters),
        pd.concat(assigned, ignore_index=True),
    )


def align_landmarks(
    trajectory: np.ndarray,
    landmarks: list[Landmark],
    discretize: Discretize | None = None,
) -> np.ndarray:
    """The step of a trajectory at which it passes each landmark, in the landmarks' order.

    Used to freeze a rollout at its landmarks (the landmark video): for each landmark in turn, the
    first step at or after the previous landmark's step whose discretised state is nearest to the
    landmark's feature.

    Parameters
    ----------
    trajectory : array of shape (T, n)
    landmarks : list of Landmark
        One strategy's landmarks, in temporal order.
    discretize : callable, optional
        The discretisation the landmarks were found with (default: raw states).

    Returns
    -------
    ndarray of int, shape (len(landmarks),), non-decreasing
    """
    traj = np.asarray(trajectory, dtype=float)
    if traj.ndim != 2 or len(traj) == 0:
        raise ValueError(f"trajectory: got shape {traj.shape}; expected (T, n) with T >= 1")
    feat = np.asarray(as_discretization(discretize)(traj), dtype=float)
    steps = np.empty(len(landmarks), dtype=int)
    start = 0
    for i, lm in enumerate(landmarks):
        if lm.feature.shape != feat.shape[1:]:
            raise ValueError(
                f"landmarks[{i}]: got a feature of shape {lm.feature.shape}; expected {feat.shape[1:]}"
                " (the same discretisation as the trajectory's)"
            )
        dist = np.linalg.norm(feat[start:] - lm.feature, axis=1)
        start = start + int(np.argmin(dist))
        steps[i] = start
    return steps
