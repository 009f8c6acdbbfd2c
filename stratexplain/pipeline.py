"""The paper's explanation pipeline for one task, a call per stage.

Paper: Sec. IV, App. A.
Guide: docs/method.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from stratexplain.clustering import StrategyClusters
from stratexplain.critical import (
    DEFAULT_THRESHOLD,
    CriticalStates,
    find_critical_states,
    with_initial_landmarks,
)
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import StrategyLandmarks, find_landmarks
from stratexplain.policies import DEFAULT_SMOOTHING, has_strategy_policies

__all__ = ["DEFAULT_STATE_CLUSTERS", "TaskLandmarks", "strategy_names", "task_landmarks"]

DEFAULT_STATE_CLUSTERS = 8
"""``k_i`` for a task that does not name its own ``n_landmark_clusters``."""


@dataclass(frozen=True, eq=False)
class TaskLandmarks:
    """A task's landmarks and critical states.

    Attributes
    ----------
    landmarks : StrategyLandmarks
        The landmarks of every strategy; the first is the strategy's critical state
        (``kind="critical"``) when it has one, else its first Definition-1 landmark.
    found : StrategyLandmarks
        The landmarks as Definition 1 finds them, before the critical state is put first.
    critical : CriticalStates or None
        None when the task has no strategy policies (neither ``strategy_policies`` nor
        ``policy_actions``).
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
    critical_threshold: float = DEFAULT_THRESHOLD,
    smoothing: float = DEFAULT_SMOOTHING,
    seed: int = 0,
    critical_permutations: int | None = None,
    progress: bool = False,
) -> TaskLandmarks:
    """Landmarks of every strategy of a task, starting at its strategy-critical state.

    Parameters
    ----------
    task : Task
        Supplies ``discretize`` and, optionally, ``n_landmark_clusters`` (the default ``k_i``)
        and what its strategy policies are made of (:func:`~stratexplain.policies.task_policies`:
        ``policy_actions`` and ``action_space``, or closed-form ``strategy_policies``).
    dataset, clusters
        The task's trajectories and their strategy clusters.
    n_state_clusters : int, optional
        ``k_i``; defaults to the task's ``n_landmark_clusters`` or :data:`DEFAULT_STATE_CLUSTERS`.
    min_coverage : float
        See :func:`~stratexplain.landmarks.find_landmarks`.
    critical_threshold : float
        The criticality threshold ``t`` in nats, see
        :func:`~stratexplain.critical.find_critical_states`.
    smoothing : float
        The smoothing strength of policies estimated from the clusters.
    seed : int
        Seed of the state clusters and of the critical states' permutation test.
    critical_permutations : int, optional
        ``B``, the label permutations of the critical states' test (default: enough that one
        state can pass, see :func:`~stratexplain.critical.default_permutations`).
    progress : bool
        Show a progress bar over the permutations.

    Examples
    --------
    >>> from stratexplain.clustering import cluster_strategies
    >>> from stratexplain.tasks import get_task
    >>> maze = get_task("maze")
    >>> games = maze.dataset(40, seed=0)
    >>> result = task_landmarks(maze, games, cluster_strategies(games))
    >>> result.critical.policies.source, result.landmarks.for_strategy(0)[0].order
    ('categorical', 1)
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
    if not has_strategy_policies(task):
        return TaskLandmarks(found, found, None, int(k_i))
    # The task itself, so that the policies can be re-estimated under permuted labels.
    critical = find_critical_states(
        dataset,
        clusters,
        task,
        threshold=critical_threshold,
        smoothing=smoothing,
        n_permutations=critical_permutations,
        seed=seed,
        progress=progress,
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
