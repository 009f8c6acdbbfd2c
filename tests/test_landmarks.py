"""Strategy landmarks on data whose landmarks are known."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset, synthetic_dataset
from stratexplain.landmarks import find_landmarks
from stratexplain.tasks import Task
from stratexplain.tasks.synthetic import SyntheticTask


def corridor_dataset():
    """Two strategies on a line: strategy 0 visits 0 -> 5 -> 10, strategy 1 visits 0 -> -5 -> 10.

    Every trajectory dwells a few steps at its waypoints; trajectory lengths differ.
    """
    rng = np.random.default_rng(0)
    trajectories, labels = [], []
    for strategy, waypoint in enumerate((5.0, -5.0)):
        for _ in range(12):
            dwell = [int(rng.integers(2, 5)) for _ in range(3)]
            path = np.concatenate(
                [
                    np.full(dwell[0], 0.0),
                    np.full(dwell[1], waypoint),
                    np.full(dwell[2], 10.0),
                ]
            )
            trajectories.append(np.c_[path, path * 0])
            labels.append(strategy)
    latents = np.array([[t[:, 0].min(), t[:, 0].max()] for t in trajectories])
    return TrajectoryDataset(trajectories, latents, ("A",), ("A.x", "A.y"), labels=labels)


def test_known_landmarks_in_temporal_order():
    ds = corridor_dataset()
    clusters = cluster_strategies(ds, k=2)
    result = find_landmarks(ds, clusters, n_state_clusters=3, min_coverage=1.0)
    for strategy in (0, 1):
        waypoint = 5.0 if ds.labels[clusters.members(strategy)[0]] == 0 else -5.0
        landmarks = result.for_strategy(strategy)
        assert [lm.order for lm in landmarks] == [1, 2, 3]
        assert [lm.state[0] for lm in landmarks] == [0.0, waypoint, 10.0]
        assert all(lm.coverage == 1.0 for lm in landmarks)
        times = [lm.time for lm in landmarks]
        assert times == sorted(times) and 0 <= times[0] < times[-1] <= 1
        for lm in landmarks:
            np.testing.assert_array_equal(ds.trajectories[lm.trajectory][lm.step], lm.state)
            assert clusters.labels[lm.trajectory] == strategy
    table = result.to_frame()
    assert list(table.columns[:6]) == ["strategy", "order", "kind", "coverage", "time", "state"]
    assert len(table) == 6 and set(table["kind"]) == {"landmark"}


def test_coverage_and_time_recomputed_from_the_state_assignments():
    task = SyntheticTask(n_strategies=2)
    ds = task.dataset(30, seed=1, noise=0.1)
    clusters = cluster_strategies(ds, k=2, seed=0)
    result = find_landmarks(
        ds, clusters, discretize=task, n_state_clusters=6, min_coverage=0.9, seed=0
    )
    states = result.assignments
    assert len(states) == sum(len(t) for t in ds.trajectories)
    for row in result.candidates.itertuples():
        members = clusters.members(row.strategy)
        inside = states.query("strategy == @row.strategy and state_cluster == @row.state_cluster")
        visitors = sorted(set(inside["trajectory"]))
        assert row.coverage == pytest.approx(len(visitors) / len(members))
        times = [
            np.mean(inside.query("trajectory == @j")["step"] / (len(ds.trajectories[j]) - 1))
            for j in visitors
        ]
        assert row.time == pytest.approx(np.mean(times))
        assert row.kept == (row.coverage >= 0.9)
    for lm in result.landmarks:
        # The medoid is a state of its own cluster.
        here = states.query("trajectory == @lm.trajectory and step == @lm.step")
        assert here["state_cluster"].tolist() == [lm.state_cluster]


def test_coverage_threshold_drops_detours():
    ds = corridor_dataset()
    # One trajectory of strategy 0 makes a detour to 20 that no other takes.
    trajectories = list(ds.trajectories)
    trajectories[0] = np.r_[trajectories[0][:-1], [[20.0, 0.0]], trajectories[0][-1:]]
    ds = TrajectoryDataset(trajectories, ds.latents, ds.agents, ds.state_columns, labels=ds.labels)
    clusters = cluster_strategies(ds, k=2)
    strict = find_landmarks(ds, clusters, n_state_clusters=4, min_coverage=0.95)
    loose = find_landmarks(ds, clusters, n_state_clusters=4, min_coverage=0.05)
    s0 = clusters.labels[0]
    assert 20.0 not in [lm.state[0] for lm in strict.for_strategy(s0)]
    assert 20.0 in [lm.state[0] for lm in loose.for_strategy(s0)]
    detour = strict.candidates.query("strategy == @s0 and not kept")
    assert detour["coverage"].tolist() == [pytest.approx(1 / 12)]


def test_synthetic_task_waypoints_are_landmarks():
    task = SyntheticTask(n_strategies=3)
    assert isinstance(task, Task)
    ds = task.dataset(60, seed=2, noise=0.05)
    clusters = cluster_strategies(ds, seed=0)
    assert clusters.k == 3
    result = find_landmarks(
        ds, clusters, discretize=task.discretize, n_state_clusters=7, min_coverage=0.95
    )
    for strategy in range(3):
        states = result.states(strategy)
        true = ds.labels[clusters.members(strategy)[0]]
        angle = 2 * np.pi * true / 3 + np.pi / 2
        waypoint_a = 1.5 * np.array([np.cos(angle), np.sin(angle)])
        # Agent A's mid-course landmark lies near its strategy's waypoint.
        dist = np.linalg.norm(states[:, :2] - waypoint_a, axis=1)
        assert dist.min() < 0.35
        # The first landmark is near the start, the last near the goal.
        assert np.linalg.norm(states[0, :2] - [-2, 0]) < 1.0
        assert np.linalg.norm(states[-1, :2] - [2, 0]) < 1.0


def test_same_seed_same_landmarks():
    ds = synthetic_dataset(n_per_strategy=10, seed=1)
    clusters = cluster_strategies(ds)
    a = find_landmarks(ds, clusters, seed=4).to_frame()
    b = find_landmarks(ds, clusters, seed=4).to_frame()
    assert a.equals(b)


def test_errors():
    ds = synthetic_dataset(n_per_strategy=5, n_strategies=2)
    clusters = cluster_strategies(ds, k=2)
    with pytest.raises(ValueError, match="clusters: got labels for 10"):
        find_landmarks(ds.subset(range(6)), clusters)
    with pytest.raises(ValueError, match="n_state_clusters: got 0"):
        find_landmarks(ds, clusters, n_state_clusters=0)
    with pytest.raises(ValueError, match="min_coverage: got 1.5"):
        find_landmarks(ds, clusters, min_coverage=1.5)
    with pytest.raises(ValueError, match="discretize: returned shape"):
        find_landmarks(ds, clusters, discretize=lambda s: s[:1])
    result = find_landmarks(ds, clusters)
    with pytest.raises(ValueError, match="strategy: got 7"):
        result.for_strategy(7)


def test_one_trajectory_cluster_and_task_without_discretisation_are_refused():
    ds = synthetic_dataset(n_per_strategy=5, n_strategies=2)
    labels = np.r_[np.zeros(9, int), 1]
    clusters = cluster_strategies(ds, k=2)
    lonely = type(clusters)(**{**clusters.__dict__, "labels": labels})
    with pytest.raises(ValueError, match=r"strategy cluster\(s\) \[1\] with a single trajectory"):
        find_landmarks(ds, lonely)

    class NoGrid:
        name = "nogrid"

    with pytest.raises(ValueError, match="discretize: got NoGrid, which has no discretize"):
        find_landmarks(ds, clusters, discretize=NoGrid())
    # A task stands for its discretisation.
    task = SyntheticTask(n_strategies=2)
    by_task = find_landmarks(ds, clusters, discretize=task).to_frame()
    by_fn = find_landmarks(ds, clusters, discretize=task.discretize).to_frame()
    assert by_task.equals(by_fn)


def test_clusters_and_coverage_must_be_what_they_say():
    ds = synthetic_dataset(n_per_strategy=5, n_strategies=2)
    with pytest.raises(ValueError, match="clusters: got str"):
        find_landmarks(ds, "x")
    with pytest.raises(ValueError, match="min_coverage: got '0.9'"):
        find_landmarks(ds, cluster_strategies(ds, k=2), min_coverage="0.9")
