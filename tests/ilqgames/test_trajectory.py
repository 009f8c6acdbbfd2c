"""Rollouts and the equilibrium's feedback policy: the Nash property, reproducing the trajectory."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from stratexplain import ilqgames
from stratexplain.ilqgames import feedback_policy, rollout, solve
from tests.ilqgames.problems import SLICES, WALKERS, X0_WALKERS, M, T


def test_lq_equilibrium_resists_unilateral_deviations(lq_game):
    """No player lowers its own cost by changing its control sequence alone (others' feedback fixed)."""
    _, dynamics, costs, terminal, x0, sol = lq_game
    rng = np.random.default_rng(0)
    pi = feedback_policy(sol)
    for i, s in enumerate(SLICES):
        base = None
        for trial in range(6):
            delta = np.zeros((T, M))
            if trial:
                delta[:, s] = rng.normal(size=(T, s.stop - s.start)) * 0.05
            delta = jnp.asarray(delta)

            def policy(x, k, delta=delta):
                return pi(x, k) + delta[k]

            xs, us = rollout(dynamics, jnp.asarray(x0, jnp.float32), policy, T)
            cost = float(ilqgames.player_costs(costs, terminal, xs, us)[i])
            if base is None:
                base = cost
            else:
                assert cost >= base - 1e-5, (i, trial, cost, base)


def test_policy_reproduces_the_trajectory_without_feedforward():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20)
    xs, us = rollout(dynamics, jnp.asarray(sol.xs[0]), feedback_policy(sol, feedforward=False), 20)
    np.testing.assert_allclose(xs, sol.xs, atol=1e-5)
    np.testing.assert_allclose(us, sol.us, atol=1e-5)
