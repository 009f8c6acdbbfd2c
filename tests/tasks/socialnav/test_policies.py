"""The strategies' Gaussian policies for critical states (on hand-made strategies, no solver)."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import Gaussian
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.policies import feedback_action, strategy_policies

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


def test_one_gaussian_policy_per_cluster_from_its_representative(games):
    dataset, clusters = games
    policies = strategy_policies(dataset, clusters, action_std=0.5)
    assert len(policies) == clusters.k
    state = np.ones(12)
    for policy, game in zip(policies, clusters.representatives, strict=True):
        dist = policy(state, 1)
        assert isinstance(dist, Gaussian)
        np.testing.assert_allclose(dist.mean, feedback_action(dataset.extras, int(game), state, 1))
        np.testing.assert_allclose(dist.cov, 0.25 * np.eye(6))


def test_bad_input_names_the_parameter(games):
    dataset, clusters = games
    with pytest.raises(ValueError, match=r"^action_std: got 0; expected a finite number > 0"):
        strategy_policies(dataset, clusters, action_std=0)
    bare = TrajectoryDataset(
        trajectories=dataset.trajectories, latents=dataset.latents, agents=dataset.agents,
        state_columns=dataset.state_columns,
    )  # fmt: skip
    with pytest.raises(
        ValueError, match=r"^dataset: got extras without \['xs', 'us', 'P', 'alpha'\]"
    ):
        strategy_policies(bare, clusters)
