"""Maze landmarks and critical states on the paper profile's demonstrations."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import find_critical_states, with_initial_landmarks
from stratexplain.landmarks import find_landmarks
from stratexplain.tasks import maze
from stratexplain.tasks.maze_game import LAYOUT, state_from_vector
from stratexplain.tasks.maze_landmarks import (
    JOINT_ACTIONS,
    LANDMARK_FEATURES,
    landmark_features,
    strategy_action_distribution,
)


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


@pytest.fixture(scope="module", params=[0, 1])
def explained(request):
    ds = maze.TASK.dataset(200, seed=request.param)
    clusters = cluster_strategies(ds, seed=0)
    found = find_landmarks(
        ds, clusters, discretize=maze.TASK, n_state_clusters=maze.TASK.n_landmark_clusters
    )
    critical = find_critical_states(ds, clusters, maze.TASK, discretize=maze.TASK)
    return ds, clusters, found, critical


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


def test_critical_states_come_before_the_players_commit(explained):
    ds, clusters, found, critical = explained
    for strategy, j in enumerate(clusters.representatives):
        traj = ds.trajectories[j]
        first_pickup = int(np.flatnonzero((traj[:, 2] > 0) | (traj[:, 5] > 0))[0])
        assert critical.initial_steps[strategy] < first_pickup
        assert critical.summary().loc[strategy, "initial_time"] < 0.35
    anchored = with_initial_landmarks(found, critical, ds, clusters, discretize=maze.TASK)
    for strategy in range(clusters.k):
        first = anchored.for_strategy(strategy)[0]
        np.testing.assert_array_equal(
            first.state,
            ds.trajectories[clusters.representatives[strategy]][critical.initial_steps[strategy]],
        )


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


def test_strategy_policy_prefers_the_planned_moves():
    start = np.array([2, 3, 0, 7, 5, 0], dtype=float)
    for strategy in maze.Strategy:
        dist = strategy_action_distribution(start, strategy, beta=3.0)
        assert dist.probs.sum() == pytest.approx(1.0) and len(dist.probs) == len(JOINT_ACTIONS)
        plans = maze.plan(strategy, state_from_vector(start))
        best = JOINT_ACTIONS[int(np.argmax(dist.probs))]
        field_h = maze.distance_field(plans["H"].subgoal.cell)
        field_r = maze.distance_field(plans["R"].subgoal.cell)
        # The most likely joint action brings both players closer to their subgoals.
        for agent, action, field in (("H", best[0], field_h), ("R", best[1], field_r)):
            here = state_from_vector(start).position(agent)
            dr, dc = maze.ACTIONS[action]
            assert field[(here[0] + dr, here[1] + dc)] == field[here] - 1
    with pytest.raises(ValueError, match="beta"):
        strategy_action_distribution(start, maze.Strategy.HJ1_RJ2, beta=0)
