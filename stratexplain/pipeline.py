"""The paper's explanation pipeline for one task, a call per stage.

Data flows one way: a task's dataset -> strategy clusters (Sec. IV-A) -> landmarks with the
strategy-critical state as the first one (Sec. IV-B, appendix A). Notebooks that need the same
landmarks (figures, videos, text) get them from :func:`task_landmarks`, so they agree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from stratexplain.clustering import StrategyClusters
from stratexplain.critical import CriticalStates, find_critical_states, with_initial_landmarks
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import StrategyLandmarks, find_landmarks

__all__ = ["DEFAULT_STATE_CLUSTERS", "TaskLandmarks", "strategy_names", "task_landmarks"]

DEFAULT_STATE_CLUSTERS = 8
"""``k_i`` for a task that does not name its own ``n_landmark_clusters``."""


@dataclass(frozen=True, eq=False)
class TaskLandmarks:
    """A task's landmarks and critical states.

    Attributes
    ----------
    landmarks : StrategyLandmarks
        The landmarks of every strategy; the first is the strategy-critical state when the task
        offers strategy policies.
    found : StrategyLandmarks
        The landmarks as Definition 1 finds them, before the critical state is put first.
    critical : CriticalStates or None
        None when the task has no ``strategy_policies``.
    n_state_clusters : int
        The ``k_i`` used.
    """

    landmarks: StrategyLandmarks
    found: StrategyLandmarks
    critical: CriticalStates | None
    n_state_clusters: int


def task_landmarks(
    task: Any,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    n_state_clusters: int | None = None,
    min_coverage: float = 0.95,
    critical_quantile: float = 0.9,
    seed: int = 0,
) -> TaskLandmarks:
    """Landmarks of every strategy of a task, starting at its strategy-critical state.

    Parameters
    ----------
    task : Task
        Supplies ``discretize`` and, optionally, ``n_landmark_clusters`` (the default ``k_i``) and
        ``strategy_policies`` (for critical states).
    dataset, clusters
        The task's trajectories and their strategy clusters.
    n_state_clusters : int, optional
        ``k_i``; defaults to the task's ``n_landmark_clusters`` or :data:`DEFAULT_STATE_CLUSTERS`.
    min_coverage : float
        See :func:`~stratexplain.landmarks.find_landmarks`.
    critical_quantile : float
        The criticality threshold as a quantile of the scores, see
        :func:`~stratexplain.critical.find_critical_states`.
    seed : int

    Examples
    --------
    >>> from stratexplain.clustering import cluster_strategies
    >>> from stratexplain.tasks import get_task
    >>> maze = get_task("maze")
    >>> games = maze.dataset(40, seed=0)
    >>> result = task_landmarks(maze, games, cluster_strategies(games))
    >>> result.landmarks.for_strategy(0)[0].order, result.critical is not None
    (1, True)
    """
    k_i = (
        getattr(task, "n_landmark_clusters", DEFAULT_STATE_CLUSTERS)
        if n_state_clusters is None
        else n_state_clusters
    )
    found = find_landmarks(
        dataset,
        clusters,
        discretize=task,
        n_state_clusters=k_i,
        min_coverage=min_coverage,
        seed=seed,
    )
    if not callable(getattr(task, "strategy_policies", None)):
        return TaskLandmarks(found, found, None, int(k_i))
    critical = find_critical_states(
        dataset, clusters, task, quantile=critical_quantile, discretize=task
    )
    anchored = with_initial_landmarks(found, critical, dataset, clusters, discretize=task)
    return TaskLandmarks(anchored, found, critical, int(k_i))


def strategy_names(task: Any, dataset: TrajectoryDataset, clusters: Any) -> list[str]:
    """Readable names of the strategy clusters: the task's ``strategy_names`` or "Strategy i".

    A task may offer ``strategy_names(dataset, clusters) -> list[str]`` (the maze names a cluster
    after the strategy its representative game followed); otherwise clusters are numbered from 1.
    """
    namer = getattr(task, "strategy_names", None)
    if callable(namer):
        names = list(namer(dataset, clusters))
        if len(names) != clusters.k:
            raise ValueError(f"strategy_names: got {len(names)} names; expected {clusters.k}")
        return [str(n) for n in names]
    return [f"Strategy {i + 1}" for i in range(clusters.k)]
