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


def test_a_step_is_two_rk4_substeps_of_half_the_step():
    rng = np.random.default_rng(0)
    x, u = rng.normal(size=12), rng.normal(size=6)
    x[2::4], u[1::2] = 4.0, 6.0  # fast and turning hard: one RK4 step of 0.1 s is visibly off

    def rk4(x, h):
        def f(x):
            s = x.reshape(3, 4)
            a = u.reshape(3, 2)
            return np.stack(
                [s[:, 2] * np.cos(s[:, 3]), s[:, 2] * np.sin(s[:, 3]), a[:, 0], a[:, 1]], axis=1
            ).reshape(-1)

        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    two_halves = rk4(rk4(x, 0.05), 0.05)
    dynamics = sn.game_functions()[0]
    np.testing.assert_allclose(
        np.asarray(dynamics(jnp.asarray(x), jnp.asarray(u), 0)), two_halves, atol=3e-6
    )
    assert np.abs(rk4(x, 0.1) - two_halves).max() > 1e-5  # one full RK4 step differs


def test_the_jacobian_rule_gives_the_exact_jacobian_of_the_joint_step():
    def plain(x, u):  # the same step without the custom derivative rule
        def f(x):
            s = x.reshape(3, 4)
            a = u.reshape(3, 2)
            return jnp.stack(
                [s[:, 2] * jnp.cos(s[:, 3]), s[:, 2] * jnp.sin(s[:, 3]), a[:, 0], a[:, 1]], axis=1
            ).reshape(-1)

        for _ in range(2):
            k1 = f(x)
            k2 = f(x + 0.025 * k1)
            k3 = f(x + 0.025 * k2)
            k4 = f(x + 0.05 * k3)
            x = x + 0.05 / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x

    rng = np.random.default_rng(1)
    x, u = jnp.asarray(rng.normal(size=12)), jnp.asarray(rng.normal(size=6))
    A, B = jax.jacfwd(sn.unicycle_dynamics, argnums=(0, 1))(x, u, 0)
    A2, B2 = jax.jacfwd(plain, argnums=(0, 1))(x, u)
    np.testing.assert_allclose(A, A2, atol=1e-5)
    np.testing.assert_allclose(B, B2, atol=1e-5)
    assert float(jnp.abs(A - jnp.eye(12)).max()) > 0.05  # a real Jacobian, not the identity
    grad = jax.grad(lambda u: jnp.sum(sn.unicycle_dynamics(x, u, 0) ** 2))(u)
    grad2 = jax.grad(lambda u: jnp.sum(plain(x, u) ** 2))(u)
    np.testing.assert_allclose(grad, grad2, atol=1e-4)


def test_the_time_grid_is_the_reference_s():
    scenario = sn.NOMINAL
    assert scenario.horizon == 100 and scenario.steps == 99 and scenario.duration == 10.0
    np.testing.assert_allclose(scenario.times[[0, -1]], [0.0, 9.9])
    assert scenario.goal_steps().tolist() == [99]  # t >= 10 - 0.15 s: the last state alone


def test_cost_terms_are_one_sided_and_the_goal_acts_only_at_the_end():
    _, costs, terminal = sn.game_functions()
    far = np.array([-3.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, -3.0, 0.0, 0.0])
    x, u = jnp.asarray(far), jnp.zeros(6)
    # Agent 1 is 3 m from its goal, at rest, far from the others: cost only from the goal term.
    assert float(costs[0](x, u, 10)) == pytest.approx(0.0)
    assert float(costs[0](x, u, 98)) == pytest.approx(0.0)  # t = 9.8 s < 10 - 0.15 s
    assert float(terminal[0](x)) == pytest.approx(0.5 * 300 * 36.0)  # the last state, x_99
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
        ({"horizon": 1}, "horizon"),
        ({"rk4_substeps": 0}, "rk4_substeps"),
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

        xs, us = ilqgames.rollout(dynamics, x0, policy, sn.NOMINAL.steps)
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


def _reference_costs(xs: np.ndarray, us: np.ndarray) -> np.ndarray:
    """Each player's total cost recomputed from DESIGN.md's formulas, in plain numpy: every state
    term over the 100 states x_0..x_99, every control term over the 99 controls, the goal term at
    x_99 only."""
    s = xs.reshape(len(xs), 3, 4)
    a = us.reshape(len(us), 3, 2)
    goals = np.array([[3.0, 0.0], [-0.1, -3.0], [0.1, 3.0]])
    totals = np.zeros(3)
    for i in range(3):
        v = s[:, i, 2]
        state = 0.5 * 30 * v**2
        state += 0.5 * 50 * (np.minimum(v + 0.05, 0.0) ** 2 + np.maximum(v - 2.0, 0.0) ** 2)
        for j in range(3):
            if j != i:
                gap = 1.2 - np.linalg.norm(s[:, i, :2] - s[:, j, :2], axis=1)
                state += 0.5 * 50 * np.maximum(gap, 0.0) ** 2
        goal = 0.5 * 300 * np.sum((s[-1, i, :2] - goals[i]) ** 2)
        control = 0.5 * 10 * np.sum(a[:, i] ** 2)
        totals[i] = state.sum() + goal + control
    return totals


def test_player_costs_match_costs_recomputed_from_the_trajectories():
    x0 = sn.perturbed_initial_states(3, seed=0, scale=0.3)
    sol = sn.solve_games(x0)
    assert sol.xs.shape == (3, 100, 12) and sol.us.shape == (3, 99, 6)
    for b in range(3):
        xs, us = np.asarray(sol.xs[b], float), np.asarray(sol.us[b], float)
        np.testing.assert_allclose(xs[0], x0[b], atol=1e-6)
        expected = _reference_costs(xs, us)
        np.testing.assert_allclose(sol.player_costs[b], expected, rtol=2e-4)
        # The goal term is a sizeable part of each cost: a grid that charged it twice would fail.
        final = xs[-1].reshape(3, 4)[:, :2]
        goal_terms = 150 * np.sum((final - sn.NOMINAL.goal_array) ** 2, axis=1)
        assert np.all(goal_terms > 0.05 * expected)
