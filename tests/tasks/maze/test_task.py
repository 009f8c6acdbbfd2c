"""The maze as a Task: the interface, cluster names, the environment it makes, its words."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.tasks import get_task, maze
from stratexplain.tasks.base import Task
from stratexplain.tasks.maze.env import MazeEnv
from stratexplain.tasks.maze.planner import Strategy
from stratexplain.tasks.maze.task import TASK, MazeTask, cluster_strategies_followed


def test_maze_task_satisfies_the_task_interface():
    task = maze.TASK
    assert isinstance(task, Task)
    assert task.name == "maze" and task.agents == ("H", "R")
    small = task.dataset(4, seed=1)
    exact = maze.discretize(small.trajectories[0])
    assert exact.shape == (len(small.trajectories[0]), 8) and exact.dtype.kind == "i"
    # Door-open features follow the buttons: at least once in every game someone holds B1 and B2.
    assert exact[:, 6].any() and exact[:, 7].any()
    with pytest.raises(ValueError, match=r"states: got an array of shape \(3, 5\)"):
        maze.discretize(np.zeros((3, 5)))
    # The task's discretisation, for landmarks, weighs events above positions.
    features = task.discretize(small.trajectories[0])
    assert features.shape == (len(small.trajectories[0]), 14)
    with pytest.raises(ValueError, match=r"states: got an array of shape \(3, 5\)"):
        task.discretize(np.zeros((3, 5)))


def test_clusters_are_named_after_their_representatives_strategy(ds):
    clusters = cluster_strategies(ds, k=4, seed=0)
    names = maze.TASK.strategy_names(ds, clusters)
    assert sorted(names) == sorted(s.label for s in Strategy)
    for c, name in enumerate(names):
        members = ds.labels[clusters.labels == c]
        assert Strategy(int(np.bincount(members).argmax())).label == name


def test_get_task_makes_the_maze_from_the_package():
    task = get_task("maze")
    assert isinstance(task, MazeTask) and task.layout is TASK.layout
    assert maze.TASK is TASK and maze.MazeTask is MazeTask


def test_cluster_strategies_followed_reads_each_representative(ds):
    clusters = cluster_strategies(ds, k=4, seed=0)
    followed = cluster_strategies_followed(clusters, ds)
    assert len(followed) == 4
    for c, strategy in enumerate(followed):
        assert strategy == Strategy(int(ds.labels[clusters.representatives[c]]))


def test_make_env_is_a_fresh_environment_of_the_task_layout():
    env = TASK.make_env(max_steps=7)
    assert isinstance(env, MazeEnv) and env.max_steps == 7 and env.layout is TASK.layout
    assert env is not TASK.make_env()


def test_the_task_describes_and_narrates_maze_states():
    assert "J1" in TASK.game_description()
    start = [2, 3, 0, 7, 5, 0]
    assert "H" in TASK.describe_state(start) and "R" in TASK.describe_state(start)
    text = TASK.narrate([1, 4, 0, 4, 8, 1], [5, 1, 0, 8, 6, 1])
    assert text.startswith("H ") and text.endswith(".")


def test_the_maze_offers_what_its_policies_are_estimated_from():
    game = TASK.dataset(2, seed=3).trajectories[0]
    np.testing.assert_array_equal(TASK.policy_states(game), maze.discretize(game))
    moves = TASK.policy_actions(game)
    assert moves.shape == (len(game) - 1, 4)
    np.testing.assert_array_equal(moves, np.diff(game[:, [0, 1, 3, 4]], axis=0))
    space = {tuple(m) for m in np.asarray(TASK.action_space).tolist()}
    assert len(space) == 25 and {tuple(m) for m in moves.tolist()} <= space
    assert get_task("maze", prompt_extras=True).prompt_extras is True
