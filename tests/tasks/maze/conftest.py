"""Data shared by the maze's test modules, each made once per test session."""

from __future__ import annotations

import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import find_critical_states
from stratexplain.landmarks import find_landmarks
from stratexplain.tasks import maze
from stratexplain.tasks.maze.demos import demonstrations
from stratexplain.tasks.maze.robot import RobotLandmarks, landmarks_from_demonstrations


@pytest.fixture(scope="session")
def ds():
    """60 demonstrations (seed 11)."""
    return demonstrations(n=60, seed=11)


@pytest.fixture(scope="session")
def demo_landmarks() -> RobotLandmarks:
    """The robot's landmarks from 80 demonstrations, in four strategy clusters."""
    landmarks, _, clusters, _ = landmarks_from_demonstrations(80, seed=0)
    assert clusters.k == 4
    return landmarks


@pytest.fixture(scope="session", params=[0, 1])
def explained(request):
    """The paper profile's 200 demonstrations (seeds 0 and 1), their clusters, landmarks and
    critical states."""
    ds = maze.TASK.dataset(200, seed=request.param)
    clusters = cluster_strategies(ds, seed=0)
    found = find_landmarks(
        ds, clusters, discretize=maze.TASK, n_state_clusters=maze.TASK.n_landmark_clusters
    )
    critical = find_critical_states(ds, clusters, maze.TASK, discretize=maze.TASK)
    return ds, clusters, found, critical
