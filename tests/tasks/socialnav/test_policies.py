"""The strategies' Gaussian policies for critical states, from all member games' feedback laws
(on hand-made strategies, no solver)."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import Gaussian
from stratexplain.data import TrajectoryDataset
from stratexplain.policies import first_visits, task_policies
from stratexplain.tasks.socialnav.policies import (
    feedback_action,
    feedback_actions,
    strategy_policies,
)

HORIZON = 5


@pytest.fixture(scope="module")
def games():
    rng = np.random.default_rng(0)
    n = 6
    xs = rng.normal(size=(n, HORIZON + 1, 12))
    xs[3:] += 5.0  # two clear strategies
    extras = {
        "xs": xs,
        "us": rng.normal(size=(n, HORIZON, 6)),
        "P": rng.normal(size=(n, HORIZON, 6, 12)),
        "alpha": rng.normal(size=(n, HORIZON, 6)),
    }
    dataset = TrajectoryDataset(
        trajectories=list(xs), latents=xs.reshape(n, -1), agents=("1", "2", "3"),
        state_columns=tuple(f"{a}.{f}" for a in "123" for f in ("px", "py", "v", "psi")),
        extras=extras,
    )  # fmt: skip
    return dataset, cluster_strategies(dataset, k=2, seed=0)


def test_feedback_action_is_the_affine_strategy_clipped_to_the_horizon(games):
    dataset, _ = games
    e = dataset.extras
    state = np.arange(12.0)
    for step, k in ((0, 0), (3, 3), (99, HORIZON - 1), (-2, 0)):
        expected = e["us"][2][k] - e["P"][2][k] @ (state - e["xs"][2][k]) - e["alpha"][2][k]
        np.testing.assert_allclose(feedback_action(e, 2, state, step), expected)


def _by_hand(dataset, members, state, step, kappa):
    """The members' feedback actions' mean and covariance, shrunk toward all games'."""
    every = np.array([feedback_action(dataset.extras, g, state, step) for g in range(len(dataset))])
    mu, sigma = every.mean(axis=0), np.cov(every, rowvar=False, bias=True)
    sigma = sigma + 1e-6 * max(np.trace(sigma) / 6, 1.0) * np.eye(6)
    own = every[members]
    n = len(own)
    scatter = (own - own.mean(axis=0)).T @ (own - own.mean(axis=0))
    return (own.sum(axis=0) + kappa * mu) / (n + kappa), (scatter + kappa * sigma) / (n + kappa)


def test_one_gaussian_policy_per_cluster_from_all_its_member_games(games):
    dataset, clusters = games
    policies = strategy_policies(dataset, clusters, smoothing=0.5)
    assert len(policies) == clusters.k
    state = np.ones(12)
    for c, policy in enumerate(policies):
        dist = policy(state, 1)
        assert isinstance(dist, Gaussian)
        mean, cov = _by_hand(dataset, clusters.members(c), state, 1, 0.5)
        np.testing.assert_allclose(dist.mean, mean, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(dist.cov, cov, rtol=1e-8, atol=1e-10)


def test_feedback_actions_are_every_games_law_at_every_state(games):
    dataset, _ = games
    rng = np.random.default_rng(3)
    states, steps = rng.normal(size=(4, 12)), np.array([0, 2, 9, -1])
    u = feedback_actions(dataset, states, steps)
    assert u.shape == (len(dataset), 4, 6)
    for g in range(len(dataset)):
        for r in range(4):
            np.testing.assert_allclose(
                u[g, r], feedback_action(dataset.extras, g, states[r], steps[r]), atol=1e-12
            )


def test_member_policies_of_the_task_match_the_callables(games):
    dataset, clusters = games

    class Games:  # what the task gives: each game's own law, states on a grid
        member_actions = staticmethod(feedback_actions)

        @staticmethod
        def discretize(states):
            return np.floor(np.asarray(states)[:, :2])

    model = task_policies(Games(), dataset, clusters, smoothing=0.5)
    assert model.source == "members"
    policies = strategy_policies(dataset, clusters, smoothing=0.5)
    states, steps = first_visits(dataset, model.key_index, len(model.keys))
    for key in range(len(model.keys)):
        for c, dist in model.distributions(key).items():
            again = policies[c](states[key], int(steps[key]))
            np.testing.assert_allclose(dist.mean, again.mean, atol=1e-10)
            np.testing.assert_allclose(dist.cov, again.cov, atol=1e-10)


def test_bad_input_names_the_parameter(games):
    dataset, clusters = games
    with pytest.raises(ValueError, match=r"^smoothing: got 0; expected a finite number > 0"):
        strategy_policies(dataset, clusters, smoothing=0)
    bare = TrajectoryDataset(
        trajectories=dataset.trajectories, latents=dataset.latents, agents=dataset.agents,
        state_columns=dataset.state_columns,
    )  # fmt: skip
    with pytest.raises(
        ValueError, match=r"^dataset: got extras without \['xs', 'us', 'P', 'alpha'\]"
    ):
        strategy_policies(bare, clusters)
