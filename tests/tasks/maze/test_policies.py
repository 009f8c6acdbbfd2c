"""The maze's strategy policies: estimated from each cluster's games by the pipeline (its joint
moves, the critical states they give on the paper profile's demonstrations, recomputed by hand),
and the planner's policies kept for comparison."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from stratexplain.critical import find_critical_states, with_initial_landmarks
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks import maze
from stratexplain.tasks.maze.game import state_from_vector
from stratexplain.tasks.maze.policies import (
    JOINT_ACTIONS,
    JOINT_MOVES,
    joint_moves,
    strategy_action_distribution,
    strategy_policies,
)


def _start_criticality_by_hand(ds, labels, k, alpha):
    """The mean pairwise KL at the start state, from the joint moves counted per cluster."""
    start = ds.trajectories[0][0]
    moves = [tuple(m) for m in JOINT_MOVES.tolist()]
    counts = np.zeros((k, len(moves)))
    for traj, c in zip(ds.trajectories, labels, strict=True):
        for a, b in zip(traj[:-1], traj[1:], strict=True):
            if np.array_equal(a, start):
                counts[c, moves.index(tuple((b - a)[[0, 1, 3, 4]]))] += 1
    p = (counts + alpha) / (counts + alpha).sum(axis=1, keepdims=True)
    return sum(stats.entropy(p[i], p[j]) for i in range(k) for j in range(k)) / k**2


def test_the_pipeline_estimates_the_maze_policies_from_the_clusters(explained):
    ds, clusters, _, critical = explained
    assert not hasattr(maze.TASK, "strategy_policies")
    assert critical.policies.source == "categorical" and critical.policies.smoothing == 0.5
    start = critical.states.query("key == '[2, 3, 0, 7, 5, 0, 0, 0]'")
    assert start["n_clusters"].tolist() == [clusters.k]
    assert start["criticality"].iloc[0] == pytest.approx(
        _start_criticality_by_hand(ds, clusters.labels, clusters.k, 0.5), rel=1e-10
    )


def test_critical_states_come_before_the_players_commit(explained):
    ds, clusters, found, critical = explained
    table = critical.per_strategy
    for strategy in np.flatnonzero(table["has_critical"]):
        state = critical.initial_states[strategy]
        assert state[2] == 0 and state[5] == 0  # no jewel collected yet
        assert table.loc[strategy, "criticality"] > critical.threshold
        members = clusters.members(int(strategy))
        passing = np.mean([np.all(ds.trajectories[j] == state, axis=1).any() for j in members])
        assert table.loc[strategy, "coverage"] <= passing + 1e-12
    anchored = with_initial_landmarks(found, critical, ds, clusters, discretize=maze.TASK)
    for strategy in range(clusters.k):
        first = anchored.for_strategy(strategy)[0]
        if table.loc[strategy, "has_critical"]:
            assert first.kind == "critical"
            np.testing.assert_array_equal(first.state, critical.initial_states[strategy])
        else:
            assert first is found.for_strategy(strategy)[0] and first.kind == "landmark"


def test_shuffled_clusters_leave_the_start_uncritical(explained):
    ds, clusters, _, critical = explained
    labels = np.random.default_rng(0).permutation(clusters.labels)
    shuffled = find_critical_states(ds, replace(clusters, labels=labels), maze.TASK)
    at_start = shuffled.states.query("key == '[2, 3, 0, 7, 5, 0, 0, 0]'")["criticality"].iloc[0]
    assert at_start == pytest.approx(_start_criticality_by_hand(ds, labels, clusters.k, 0.5))
    assert at_start < critical.threshold


def test_joint_moves_are_the_change_of_positions():
    game = np.array(
        [[2, 3, 0, 7, 5, 0], [1, 3, 0, 7, 6, 0], [1, 3, 0, 7, 6, 0], [1, 4, 0, 8, 6, 0]]
    )
    np.testing.assert_array_equal(joint_moves(game), [[-1, 0, 0, 1], [0, 0, 0, 0], [0, 1, 1, 0]])
    assert len({tuple(m) for m in JOINT_MOVES.tolist()}) == 25
    for (a_h, a_r), move in zip(JOINT_ACTIONS, JOINT_MOVES.tolist(), strict=True):
        assert move == [*maze.ACTIONS[a_h], *maze.ACTIONS[a_r]]
    with pytest.raises(ValueError, match="trajectory: got a step in which a player moves more"):
        joint_moves([[2, 3, 0, 7, 5, 0], [4, 3, 0, 7, 5, 0]])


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


def test_strategy_policies_follow_each_cluster_representative(explained):
    ds, clusters, _, _ = explained
    policies = strategy_policies(ds, clusters, beta=2.0)
    assert len(policies) == clusters.k
    start = ds.trajectories[0][0]
    for c, policy in enumerate(policies):
        followed = maze.strategy_of(ds.trajectories[clusters.representatives[c]])
        np.testing.assert_allclose(
            policy(start, 0).probs, strategy_action_distribution(start, followed, 2.0).probs
        )


def test_strategy_policies_need_complete_representative_games(explained):
    ds, clusters, _, _ = explained
    rep = int(clusters.representatives[0])
    games = [t[:2] if i == rep else t for i, t in enumerate(ds.trajectories)]
    cut = TrajectoryDataset(
        trajectories=games, latents=ds.latents, agents=ds.agents, state_columns=ds.state_columns
    )
    with pytest.raises(ValueError, match=r"^clusters: got .*fewer than two jewels; expected"):
        strategy_policies(cut, clusters)
