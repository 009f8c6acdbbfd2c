"""The social navigation game: the unicycle dynamics, the costs, the nominal equilibrium, Nash."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import minimize

from stratexplain import ilqgames
from stratexplain.tasks import socialnav as sn


@pytest.fixture(scope="module")
def tight():
    """The nominal game solved to a tight tolerance: a local Nash equilibrium to check."""
    return sn.SocialNavigation().solve(tolerance=1e-3, max_iterations=200)


def test_unicycle_rk4_follows_a_circle():
    # Constant speed and turn rate: the exact path is a circle of radius v / omega.
    v, omega, steps = 1.0, 0.5, 40
    x = jnp.array([0.0, 0.0, v, 0.0] * 3)
    u = jnp.array([0.0, omega] * 3)
    for k in range(steps):
        x = sn.unicycle_dynamics(x, u, k, 0.1)
    t = 0.1 * steps
    exact = np.array([v / omega * math.sin(omega * t), v / omega * (1 - math.cos(omega * t))])
    np.testing.assert_allclose(np.asarray(x[:2]), exact, atol=1e-4)
    assert float(x[3]) == pytest.approx(omega * t, abs=1e-5)


def test_cost_terms_are_one_sided_and_the_goal_acts_only_at_the_end():
    _, costs, terminal = sn.game_functions()
    far = np.array([-3.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, -3.0, 0.0, 0.0])
    x, u = jnp.asarray(far), jnp.zeros(6)
    # Agent 1 is 3 m from its goal, at rest, far from the others: cost only from the goal term.
    assert float(costs[0](x, u, 10)) == pytest.approx(0.0)
    assert float(costs[0](x, u, 99)) == pytest.approx(0.5 * 300 * 36.0)
    assert float(terminal[0](x)) == pytest.approx(0.5 * 300 * 36.0)
    assert sn.NOMINAL.goal_steps().tolist() == [99, 100]
    close = far.copy()
    close[4:6] = [-3.0, 0.7]  # agent 2 at 0.7 m from agent 1
    assert float(costs[0](jnp.asarray(close), u, 10)) == pytest.approx(0.5 * 50 * 0.5**2, rel=1e-5)
    fast = far.copy()
    fast[2] = 2.5  # above the 2 m/s bound
    assert float(costs[0](jnp.asarray(fast), u, 10)) == pytest.approx(
        0.5 * 30 * 6.25 + 0.5 * 50 * 0.25, rel=1e-5
    )
    assert float(costs[0](x, jnp.array([1.0, 2.0, 5, 5, 5, 5]), 10)) == pytest.approx(
        0.5 * 10 * 5.0
    )


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"starts": ((0.0, 0.0, 0.0, 0.0),) * 2}, "starts"),
        ({"goals": ((0.0, 0.0, 0.0),) * 3}, "goals"),
        ({"dt": 0.0}, "dt"),
        ({"horizon": 2.5}, "horizon"),
    ],
)
def test_a_bad_scenario_names_the_parameter(change, name):
    with pytest.raises(ValueError, match=rf"^{name}: got .+; expected .+"):
        sn.Scenario(**change)


def test_nominal_game_converges_like_the_reference(nominal):
    assert bool(nominal.converged), nominal.reason
    # The reference solver takes 12 iterations from zero controls.
    assert 5 <= int(nominal.iterations) <= 20
    speeds = sn.speeds(nominal.xs)
    assert np.all((speeds[-1] > 0.3) & (speeds[-1] < 1.0)), speeds[-1]
    assert np.all(speeds.max(axis=0) < 1.2)
    assert sn.min_pairwise_distance(nominal.xs) > 0.5
    final = nominal.xs[-1].reshape(3, 4)[:, :2]
    to_goal = np.linalg.norm(final - sn.NOMINAL.goal_array, axis=1)
    assert np.all(to_goal > 0.05) and np.all(to_goal < 1.0), to_goal  # close to, short of the goals
    assert np.all(np.isfinite(nominal.P)) and np.abs(nominal.alpha).max() < 0.5


def _deviation_cost(solution, player):
    """Player's cost when it adds ``delta`` to its controls, the others playing their strategies."""
    dynamics, costs, terminal = sn.game_functions()
    pi = ilqgames.feedback_policy(solution, feedforward=False)
    x0 = jnp.asarray(solution.xs[0])
    own = slice(2 * player, 2 * player + 2)

    def cost(own_controls):
        def policy(x, k):
            return pi(x, k).at[own].set(own_controls[k])

        xs, us = ilqgames.rollout(dynamics, x0, policy, sn.NOMINAL.horizon)
        return ilqgames.player_costs(costs, terminal, xs, us)[player]

    return jax.jit(jax.value_and_grad(cost)), np.asarray(solution.us[:, own])


@pytest.mark.parametrize("player", [0, 1, 2])
def test_no_player_gains_by_deviating_alone(tight, player):
    assert bool(tight.converged)
    value_and_grad, u_eq = _deviation_cost(tight, player)
    base = float(value_and_grad(jnp.asarray(u_eq))[0])
    assert base == pytest.approx(float(tight.player_costs[player]), rel=1e-5)
    rng = np.random.default_rng(player)
    for _ in range(4):
        delta = rng.normal(size=u_eq.shape) * 0.05
        for sign in (1.0, -1.0):
            assert float(value_and_grad(jnp.asarray(u_eq + sign * delta))[0]) >= base - 1e-3
    # Re-optimising its whole control sequence alone (L-BFGS from the equilibrium) gains ~nothing.
    result = minimize(
        lambda z: tuple(np.asarray(a, float) for a in value_and_grad(jnp.asarray(z.reshape(u_eq.shape), jnp.float32))),
        u_eq.ravel(), jac=True, method="L-BFGS-B", options={"maxiter": 100},
    )  # fmt: skip
    assert result.fun >= base * (1 - 1e-4), (result.fun, base)
