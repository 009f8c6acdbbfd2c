"""Maze state features: the landmarks they give on the paper profile's demonstrations, and the
features themselves."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.tasks import maze
from stratexplain.tasks.maze.features import (
    DISCRETE_COLUMNS,
    LANDMARK_FEATURES,
    discretize,
    landmark_features,
)
from stratexplain.tasks.maze.game import LAYOUT, state_from_vector


def button_holds_partner_jewel(state) -> bool:
    s = state_from_vector(state)
    return any(
        s.position(a) == LAYOUT.buttons[j - 1] and s.jewel(o) == j
        for j in (1, 2)
        for a, o in (("H", "R"), ("R", "H"))
    )


def both_on_exits(state) -> bool:
    s = state_from_vector(state)
    return {s.position("H"), s.position("R")} == set(LAYOUT.exits)


def test_landmarks_name_the_events_of_every_strategy(explained):
    ds, clusters, found, _ = explained
    assert clusters.k == 4
    sequences = set()
    for strategy in range(clusters.k):
        landmarks = found.for_strategy(strategy)
        assert len(landmarks) >= 4
        assert all(lm.coverage >= 0.95 for lm in landmarks)
        times = [lm.time for lm in landmarks]
        assert times == sorted(times)
        assert any(button_holds_partner_jewel(lm.state) for lm in landmarks)
        assert both_on_exits(landmarks[-1].state)
        sequences.add(tuple(tuple(lm.state.astype(int)) for lm in landmarks))
    assert len(sequences) == 4


def test_landmark_features_are_exact_and_event_weighted():
    ds = maze.TASK.dataset(8, seed=3)
    traj = ds.trajectories[0]
    features = landmark_features(traj)
    assert features.shape == (len(traj), len(LANDMARK_FEATURES))
    # Exact: distinct states give distinct features.
    assert len({tuple(f) for f in features}) == len({tuple(s) for s in traj})
    start = landmark_features(traj[0])[0]
    np.testing.assert_array_equal(start[:4], [2, 3, 7, 5])
    assert not start[4:].any()
    with pytest.raises(ValueError, match="event_weight"):
        landmark_features(traj, event_weight=0)


def test_discretize_is_the_state_plus_the_doors():
    state = [1, 4, 0, 7, 5, 0]  # H on B1: D1 open
    got = discretize(state)
    assert got.shape == (1, len(DISCRETE_COLUMNS)) and got.dtype.kind == "i"
    assert got[0].tolist() == [1, 4, 0, 7, 5, 0, 1, 0]
    assert discretize([[2, 3, 0, 8, 6, 0]])[0, 6:].tolist() == [0, 1]  # R on B2
