"""The strategy planner's policies: the critical states they give on the paper profile's
demonstrations, and the policies themselves."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.critical import with_initial_landmarks
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks import maze
from stratexplain.tasks.maze.game import state_from_vector
from stratexplain.tasks.maze.policies import (
    JOINT_ACTIONS,
    strategy_action_distribution,
    strategy_policies,
)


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
