"""The one-call landmark pipeline of a task."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.narration import landmark_captions
from stratexplain.pipeline import DEFAULT_STATE_CLUSTERS, task_landmarks
from stratexplain.tasks import get_task


def test_maze_pipeline_puts_the_critical_state_first():
    maze = get_task("maze")
    games = maze.dataset(40, seed=1)
    clusters = cluster_strategies(games)
    result = task_landmarks(maze, games, clusters)
    assert result.n_state_clusters == maze.n_landmark_clusters
    assert result.critical is not None and result.critical.policies.source == "categorical"
    captions = landmark_captions(result.landmarks, maze)
    for strategy in range(clusters.k):
        chosen = result.landmarks.for_strategy(strategy)
        assert [lm.order for lm in chosen] == list(range(1, len(chosen) + 1))
        assert [lm.kind for lm in chosen[1:]] == ["landmark"] * (len(chosen) - 1)
        info = result.critical.per_strategy.iloc[strategy]
        if info["has_critical"]:
            assert chosen[0].kind == "critical"
            assert chosen[0].coverage == info["coverage"]
            source = games.trajectories[int(info["trajectory"])][int(info["step"])]
            np.testing.assert_array_equal(chosen[0].state, source)
            assert captions[strategy][0] == "Where the strategies part"
        else:
            assert chosen == result.found.for_strategy(strategy)
            assert captions[strategy][0] == "First landmark (no strategy-critical state)"
        assert len(captions[strategy]) == len(chosen)
        assert all(("H" in t and "R" in t) for t in captions[strategy][1:])
    # A threshold nothing passes: no strategy has a critical state, and none is called one.
    strict = task_landmarks(maze, games, clusters, critical_threshold=50.0)
    assert not strict.critical.per_strategy["has_critical"].any()
    assert {lm.kind for lm in strict.landmarks.landmarks} == {"landmark"}
    assert strict.landmarks.landmarks == strict.found.landmarks


class Wordless:
    """The synthetic task without its words: only data, a discretisation and drawings."""

    name = "wordless"
    agents = ("A", "B")

    def __init__(self) -> None:
        self._task = get_task("synthetic", n_strategies=2)

    def dataset(self, n, seed=0):
        return self._task.dataset(n, seed=seed)

    def discretize(self, states):
        return self._task.discretize(states)


def test_task_without_policies_or_words_still_gets_landmarks():
    task = Wordless()
    games = task.dataset(20, seed=0)
    clusters = cluster_strategies(games, k=2)
    result = task_landmarks(task, games, clusters)
    assert result.critical is None and result.landmarks is result.found
    assert result.n_state_clusters == DEFAULT_STATE_CLUSTERS
    captions = landmark_captions(result.landmarks, task)
    assert captions[0][:2] == ["Landmark 1", "Landmark 2"]
    # With words, the same landmarks are told: the step to each later landmark.
    spoken = landmark_captions(result.landmarks, task._task)
    assert spoken[0][0] == "First landmark (no strategy-critical state)"
    assert spoken[0][1] == task._task.narrate(
        result.landmarks.for_strategy(0)[0].state, result.landmarks.for_strategy(0)[1].state
    )
    with pytest.raises(ValueError, match="n_state_clusters"):
        task_landmarks(task, games, clusters, n_state_clusters=0)
