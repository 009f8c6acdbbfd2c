"""The social navigation games: the unicycle dynamics, the costs (the C++ example's and
iLQGames.jl's, recomputed in plain numpy from their formulas), the nominal equilibria, Nash."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import minimize

from stratexplain import ilqgames
from stratexplain.tasks import socialnav as sn

#: Tolerances at which each game's nominal solve converges in float32 (iLQGames.jl's game does
#: not reach 1e-3 within 300 iterations: float32 noise in its updates).
TIGHT = {"cpp_example": 1e-3, "ilqgames_jl": 1e-2}


@pytest.fixture(scope="module", params=sn.GAMES)
def tight(request):
    """Each game's nominal start solved to a tight tolerance: a local Nash equilibrium to check."""
    game = request.param
    task = sn.SocialNavigation(game=game)
    return game, task.solve(tolerance=TIGHT[game], max_iterations=300)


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
    dynamics = sn.game_functions(sn.CPP_EXAMPLE)[0]
    assert sn.game_functions(sn.ILQGAMES_JL)[0](x, u, 0).tolist() == dynamics(x, u, 0).tolist()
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


@pytest.mark.parametrize("scenario", [sn.CPP_EXAMPLE, sn.ILQGAMES_JL], ids=sn.GAMES[::-1])
def test_the_time_grid_is_the_reference_s(scenario):
    assert scenario.horizon == 100 and scenario.steps == 99 and scenario.duration == 10.0
    np.testing.assert_allclose(scenario.times[[0, -1]], [0.0, 9.9])
    assert scenario.goal_steps().tolist() == [99]  # t >= 10 - 0.15 s: the last state alone


def test_cost_terms_are_one_sided_and_the_goal_acts_only_at_the_end():
    _, costs, terminal = sn.game_functions(sn.CPP_EXAMPLE)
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


def test_nominal_game_converges_like_the_reference():
    nominal = sn.SocialNavigation(game="cpp_example").solve()
    assert bool(nominal.converged), nominal.reason
    # The reference solver takes 12 iterations from zero controls.
    assert 5 <= int(nominal.iterations) <= 20
    speeds = sn.speeds(nominal.xs)
    assert np.all((speeds[-1] > 0.3) & (speeds[-1] < 1.0)), speeds[-1]
    assert np.all(speeds.max(axis=0) < 1.2)
    assert sn.min_pairwise_distance(nominal.xs) > 0.5
    final = nominal.xs[-1].reshape(3, 4)[:, :2]
    to_goal = np.linalg.norm(final - sn.CPP_EXAMPLE.goal_array, axis=1)
    assert np.all(to_goal > 0.05) and np.all(to_goal < 1.0), to_goal  # close to, short of the goals
    assert np.all(np.isfinite(nominal.P)) and np.abs(nominal.alpha).max() < 0.5


def _deviation_cost(scenario, solution, player):
    """Player's cost when it adds ``delta`` to its controls, the others playing their strategies."""
    dynamics, costs, terminal = sn.game_functions(scenario)
    pi = ilqgames.feedback_policy(solution, feedforward=False)
    x0 = jnp.asarray(solution.xs[0])
    own = slice(2 * player, 2 * player + 2)

    def cost(own_controls):
        def policy(x, k):
            return pi(x, k).at[own].set(own_controls[k])

        xs, us = ilqgames.rollout(dynamics, x0, policy, scenario.steps)
        return ilqgames.player_costs(costs, terminal, xs, us)[player]

    return jax.jit(jax.value_and_grad(cost)), np.asarray(solution.us[:, own])


@pytest.mark.parametrize("player", [0, 1, 2])
def test_no_player_gains_by_deviating_alone(tight, player):
    game, tight = tight
    assert bool(tight.converged), tight.reason
    value_and_grad, u_eq = _deviation_cost(sn.scenario_of(game), tight, player)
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
    # iLQGames.jl's game: a looser tolerance, and Jacobians of an Euler step (the package's)
    # while the rollout is RK4, so its fixed point is an equilibrium up to that difference.
    assert result.fun >= base * (1 - (1e-4 if game == "cpp_example" else 2e-3)), (result.fun, base)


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
    sol = sn.solve_games(x0, scenario=sn.CPP_EXAMPLE)
    assert sol.xs.shape == (3, 100, 12) and sol.us.shape == (3, 99, 6)
    for b in range(3):
        xs, us = np.asarray(sol.xs[b], float), np.asarray(sol.us[b], float)
        np.testing.assert_allclose(xs[0], x0[b], atol=1e-6)
        expected = _reference_costs(xs, us)
        np.testing.assert_allclose(sol.player_costs[b], expected, rtol=2e-4)
        # The goal term is a sizeable part of each cost: a grid that charged it twice would fail.
        final = xs[-1].reshape(3, 4)[:, :2]
        goal_terms = 150 * np.sum((final - sn.CPP_EXAMPLE.goal_array) ** 2, axis=1)
        assert np.all(goal_terms > 0.05 * expected)


def _jl_soft(value: np.ndarray, low: float, high: float, w: float) -> np.ndarray:
    """iLQGames.jl's ``softconstr``: ``w * gap**2`` outside ``[low, high]``."""
    gap = np.where(value < low, value - low, np.where(value > high, value - high, 0.0))
    return w * gap**2


def _jl_costs(xs: np.ndarray, us: np.ndarray) -> np.ndarray:
    """Each player's total cost in iLQGames.jl's game, recomputed in plain numpy from the
    package's formulas (``NPlayerUnicycleCost`` defaults; its state order (px, py, heading, v)
    and control order (turn rate, acceleration), mapped from ours): ``0.5 u' (10 I) u``, soft
    input bounds +-10 deg/s and +-9.81 (w = 50), ``0.5 * 30 v**2``, a soft speed bound
    [-0.05, 2] (w = 50), proximity ``50 (d - 2)**2`` for d < 2, and ``0.5 dx' diag(300, 300,
    300, 0) dx`` to the goal (x, y, heading) for t >= 10 - 1.5 * 0.1 s."""
    s = xs.reshape(len(xs), 3, 4)[..., [0, 1, 3, 2]]  # -> (px, py, heading, v)
    a = us.reshape(len(us), 3, 2)[..., [1, 0]]  # -> (turn rate, acceleration)
    goals = np.array([[3.0, 0.0, 0.0, 0.05], [-0.1, -3.0, 0.0, 0.1], [0.1, 3.0, 0.0, 0.1]])
    t = 0.1 * np.arange(len(xs))
    active = t >= 10.0 - 1.5 * 0.1
    totals = np.zeros(3)
    for i in range(3):
        cost = 0.5 * 10 * np.sum(a[:, i] ** 2)
        cost += _jl_soft(a[:, i, 0], np.deg2rad(-10), np.deg2rad(10), 50).sum()
        cost += _jl_soft(a[:, i, 1], -9.81, 9.81, 50).sum()
        cost += (0.5 * 30 * s[:, i, 3] ** 2).sum() + _jl_soft(s[:, i, 3], -0.05, 2.0, 50).sum()
        for j in range(3):
            if j != i:
                d = np.linalg.norm(s[:, i, :2] - s[:, j, :2], axis=1)
                cost += _jl_soft(d, 2.0, np.inf, 50).sum()
        dx = s[active, i] - goals[i]
        cost += (0.5 * dx**2 @ np.array([300.0, 300.0, 300.0, 0.0])).sum()
        totals[i] = cost
    return totals


def test_ilqgames_jl_costs_match_the_package_s_formulas_recomputed_in_numpy():
    x0 = sn.perturbed_initial_states(3, seed=1, scale=0.3)
    sol = sn.solve_games(x0, scenario=sn.ILQGAMES_JL, max_iterations=30)
    rng = np.random.default_rng(0)
    for b in range(3):
        xs, us = np.asarray(sol.xs[b], float), np.asarray(sol.us[b], float)
        np.testing.assert_allclose(sol.player_costs[b], _jl_costs(xs, us), rtol=2e-4)
        # Controls beyond their soft bounds and agents closer than 2 m: every term is active.
        wild = us + rng.normal(size=us.shape) * np.tile([12.0, 0.5], 3)
        _, costs, terminal = sn.game_functions(sn.ILQGAMES_JL)
        got = np.asarray(ilqgames.player_costs(costs, terminal, jnp.asarray(xs), jnp.asarray(wild)))
        np.testing.assert_allclose(got, _jl_costs(xs, wild), rtol=2e-4)
    assert (np.abs(wild[:, 1::2]) > np.deg2rad(10)).any() and (np.abs(wild[:, 0::2]) > 9.81).any()
    pairs = np.linalg.norm(sol.xs[..., 0:2] - sol.xs[..., 4:6], axis=-1)
    assert (pairs < 2.0).any()  # the proximity term acted in these games


def test_ilqgames_jl_linearises_an_euler_step():
    rng = np.random.default_rng(3)
    xs, us = rng.normal(size=(4, 12)), rng.normal(size=(4, 6))
    dynamics, _, _ = sn.game_functions(sn.ILQGAMES_JL)
    A, B = dynamics.linearize(jnp.asarray(xs), jnp.asarray(us), jnp.arange(4))

    def euler(x, u):  # x + dt f(x, u), f the unicycles' vector field
        s, a = x.reshape(3, 4), u.reshape(3, 2)
        f = jnp.stack([s[:, 2] * jnp.cos(s[:, 3]), s[:, 2] * jnp.sin(s[:, 3]), a[:, 0], a[:, 1]], 1)
        return x + 0.1 * f.reshape(-1)

    for t in range(4):
        A2, B2 = jax.jacfwd(euler, argnums=(0, 1))(jnp.asarray(xs[t]), jnp.asarray(us[t]))
        np.testing.assert_allclose(A[t], A2, atol=1e-6)
        np.testing.assert_allclose(B[t], B2, atol=1e-6)
    exact = sn.game_functions(sn.CPP_EXAMPLE)[0].linearize(
        jnp.asarray(xs), jnp.asarray(us), jnp.arange(4)
    )
    assert float(jnp.abs(exact[1] - B).max()) > 1e-3  # not the RK4 step's own Jacobian


def test_games_by_name():
    assert sn.SocialNavigation().scenario is sn.ILQGAMES_JL is sn.NOMINAL
    assert sn.SocialNavigation(game="cpp_example").scenario is sn.CPP_EXAMPLE
    assert sn.solver_options(sn.ILQGAMES_JL)["state_regularization"] == 5.0
    with pytest.raises(ValueError, match=r"^game: got 'julia'; expected one of"):
        sn.SocialNavigation(game="julia")
    with pytest.raises(ValueError, match=r"^linearization: got 'rk2'; expected one of"):
        sn.Scenario(linearization="rk2")
