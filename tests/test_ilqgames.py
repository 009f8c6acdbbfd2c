"""The ILQGames solver against closed-form references: the feedback Nash LQ game and LQR."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import pytest

from stratexplain import ilqgames
from stratexplain.ilqgames import Solution, SolverOptions, feedback_policy, rollout, solve

# ---------------------------------------------------------------------------------- LQ game data
N_X, DIMS, T = 4, (2, 1), 8
M = sum(DIMS)
SLICES = [slice(0, 2), slice(2, 3)]


def _random_game(seed: int = 3) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(N_X, N_X))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))  # stable
    B = rng.normal(size=(N_X, M)) * 0.5
    game = {"A": A, "B": B}
    for i in range(2):
        L = rng.normal(size=(N_X, N_X))
        game[f"Q{i}"] = L @ L.T / N_X  # PSD
        LT = rng.normal(size=(N_X, N_X))
        game[f"QT{i}"] = LT @ LT.T / N_X
        game[f"l{i}"] = rng.normal(size=N_X) * 0.3
        for j in range(2):
            d = DIMS[j]
            Lr = rng.normal(size=(d, d))
            # Own control: positive definite; the other's control: PSD coupling in the cost.
            game[f"R{i}{j}"] = Lr @ Lr.T + (np.eye(d) if i == j else 0.2 * np.eye(d))
            game[f"r{i}{j}"] = rng.normal(size=d) * 0.3
    return game


def _costs(game: dict[str, np.ndarray]):
    def running(i):
        def g(x, u, k):
            total = 0.5 * x @ jnp.asarray(game[f"Q{i}"]) @ x + jnp.asarray(game[f"l{i}"]) @ x
            for j in range(2):
                uj = u[SLICES[j]]
                total += (
                    0.5 * uj @ jnp.asarray(game[f"R{i}{j}"]) @ uj
                    + jnp.asarray(game[f"r{i}{j}"]) @ uj
                )
            return total

        return g

    def terminal(i):
        return lambda x: 0.5 * x @ jnp.asarray(game[f"QT{i}"]) @ x

    A, B = jnp.asarray(game["A"]), jnp.asarray(game["B"])
    return (lambda x, u, k: A @ x + B @ u), [running(0), running(1)], [terminal(0), terminal(1)]


def _numpy_feedback_nash(game: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Coupled Riccati recursion of the 2-player feedback Nash LQ game, in plain numpy."""
    A, B = game["A"], game["B"]
    Bs = [B[:, s] for s in SLICES]
    Z = [game["QT0"].copy(), game["QT1"].copy()]
    zeta = [np.zeros(N_X), np.zeros(N_X)]
    Ps, alphas = [], []
    for _ in range(T):
        S = np.zeros((M, M))
        Y = np.zeros((M, N_X + 1))
        for i in range(2):
            for j in range(2):
                block = Bs[i].T @ Z[i] @ Bs[j]
                if i == j:
                    block = block + game[f"R{i}{i}"]
                S[SLICES[i], SLICES[j]] = block
            Y[SLICES[i], :N_X] = Bs[i].T @ Z[i] @ A
            Y[SLICES[i], N_X] = Bs[i].T @ zeta[i] + game[f"r{i}{i}"]
        X = np.linalg.solve(S, Y)
        P, alpha = X[:, :N_X], X[:, N_X]
        Pj = [P[s] for s in SLICES]
        aj = [alpha[s] for s in SLICES]
        F = A - sum(Bs[j] @ Pj[j] for j in range(2))
        beta = -sum(Bs[j] @ aj[j] for j in range(2))
        for i in range(2):
            zeta[i] = (
                F.T @ (zeta[i] + Z[i] @ beta)
                + game[f"l{i}"]
                + sum(Pj[j].T @ (game[f"R{i}{j}"] @ aj[j] - game[f"r{i}{j}"]) for j in range(2))
            )
            Z[i] = (
                F.T @ Z[i] @ F
                + game[f"Q{i}"]
                + sum(Pj[j].T @ game[f"R{i}{j}"] @ Pj[j] for j in range(2))
            )
        Ps.append(P)
        alphas.append(alpha)
    return np.array(Ps[::-1]), np.array(alphas[::-1])


EXACT = {"initial_step": 1.0, "trust_region": float("inf"), "tolerance": 1e-4}


@pytest.fixture(scope="module")
def lq_game():
    game = _random_game()
    dynamics, costs, terminal = _costs(game)
    x0 = np.array([2.0, -1.0, 1.5, 0.5])
    sol = solve(dynamics, costs, x0, DIMS, T, terminal_costs=terminal, **EXACT)
    return game, dynamics, costs, terminal, x0, sol


def test_lq_game_gains_match_the_numpy_coupled_riccati_recursion(lq_game):
    game, *_, x0, sol = lq_game
    P_ref, alpha_ref = _numpy_feedback_nash(game)
    np.testing.assert_allclose(sol.P, P_ref, rtol=1e-4, atol=1e-5)
    # The equilibrium trajectory of the reference strategies (about the zero operating point).
    x, xs_ref, us_ref = x0.copy(), [x0.copy()], []
    for k in range(T):
        u = -P_ref[k] @ x - alpha_ref[k]
        x = game["A"] @ x + game["B"] @ u
        us_ref.append(u)
        xs_ref.append(x)
    np.testing.assert_allclose(sol.us, np.array(us_ref), rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(sol.xs, np.array(xs_ref), rtol=1e-4, atol=1e-4)
    # About the equilibrium itself the LQ game's feedforward term vanishes.
    assert np.max(np.abs(sol.alpha)) < 1e-4


def test_lq_game_converges_in_at_most_two_iterations(lq_game):
    *_, sol = lq_game
    assert bool(sol.converged) and sol.reason == "converged"
    assert 1 <= int(sol.iterations) <= 2


def test_lq_game_gains_are_the_same_in_one_iteration(lq_game):
    game, dynamics, costs, terminal, x0, _ = lq_game
    one = solve(dynamics, costs, x0, DIMS, T, terminal_costs=terminal, max_iterations=1, **EXACT)
    assert int(one.iterations) == 1
    np.testing.assert_allclose(one.P, _numpy_feedback_nash(game)[0], rtol=1e-4, atol=1e-5)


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


def test_single_player_problem_agrees_with_lqr():
    rng = np.random.default_rng(11)
    n, m, horizon = 3, 2, 12
    A = rng.normal(size=(n, n)) * 0.4 + np.eye(n) * 0.8
    B = rng.normal(size=(n, m))
    L = rng.normal(size=(n, n))
    Q = L @ L.T + 0.1 * np.eye(n)
    R = np.diag([0.5, 2.0])
    QT = 3.0 * np.eye(n)
    Aj, Bj, Qj, Rj, QTj = (jnp.asarray(a) for a in (A, B, Q, R, QT))
    sol = solve(
        lambda x, u, k: Aj @ x + Bj @ u,
        [lambda x, u, k: 0.5 * x @ Qj @ x + 0.5 * u @ Rj @ u],
        np.array([1.0, -2.0, 0.5]),
        (m,),
        horizon,
        terminal_costs=[lambda x: 0.5 * x @ QTj @ x],
        **EXACT,
    )
    Z, gains = QT, []
    for _ in range(horizon):
        K = np.linalg.solve(R + B.T @ Z @ B, B.T @ Z @ A)
        Z = Q + A.T @ Z @ (A - B @ K)
        gains.append(K)
    np.testing.assert_allclose(sol.P, np.array(gains[::-1]), rtol=1e-4, atol=1e-5)
    assert bool(sol.converged) and int(sol.iterations) <= 2


# ---------------------------------------------------------------------------------- a small nonlinear game
def _two_walkers():
    """Two planar point robots (x, y, vx, vy) swapping sides with a soft collision penalty."""

    def dynamics(x, u, k):
        s = x.reshape(2, 4)
        a = u.reshape(2, 2)
        pos = s[:, :2] + 0.2 * s[:, 2:] + 0.02 * a
        vel = s[:, 2:] + 0.2 * a
        return jnp.concatenate([pos, vel], axis=1).reshape(-1)

    goals = jnp.array([[2.0, 0.0], [-2.0, 0.0]])

    def cost(i):
        def g(x, u, k):
            s = x.reshape(2, 4)
            gap = jnp.maximum(1.0 - jnp.sqrt(jnp.sum((s[0, :2] - s[1, :2]) ** 2) + 1e-6), 0.0)
            return (
                0.5 * jnp.sum(u.reshape(2, 2)[i] ** 2)
                + 0.05 * jnp.sum((s[i, :2] - goals[i]) ** 2)
                + 10.0 * gap**2
            )

        return g

    return dynamics, [cost(0), cost(1)]


WALKERS = _two_walkers()
X0_WALKERS = np.array(
    [[-2.0, 0.1, 0.0, 0.0, 2.0, -0.1, 0.0, 0.0],
     [-2.0, -0.3, 0.2, 0.0, 2.0, 0.2, 0.0, 0.1],
     [-1.5, 0.0, 0.0, 0.1, 2.2, 0.0, -0.1, 0.0]]
)  # fmt: skip


def test_batch_equals_one_by_one():
    dynamics, costs = WALKERS
    batch = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    assert batch.batch_size == 3 and batch.xs.shape == (3, 21, 8) and batch.P.shape == (3, 20, 4, 8)
    for b in range(3):
        one = solve(dynamics, costs, X0_WALKERS[b], (2, 2), 20)
        got = batch.game(b)
        assert bool(got.converged) == bool(one.converged)
        assert int(got.iterations) == int(one.iterations)
        for name in ("xs", "us", "P", "alpha", "player_costs"):
            np.testing.assert_allclose(
                getattr(got, name), getattr(one, name), rtol=1e-4, atol=1e-4, err_msg=name
            )


def test_same_inputs_give_identical_outputs():
    dynamics, costs = WALKERS
    first = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    second = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


def test_compiled_solver_is_reused():
    dynamics, costs = WALKERS
    fn1 = ilqgames.make_solver(dynamics, costs, (2, 2), 20, state_dim=8, batched=True)
    fn2 = ilqgames.make_solver(dynamics, costs, (2, 2), 20, state_dim=8, batched=True)
    assert fn1 is fn2


def test_policy_reproduces_the_trajectory_without_feedforward():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20)
    xs, us = rollout(dynamics, jnp.asarray(sol.xs[0]), feedback_policy(sol, feedforward=False), 20)
    np.testing.assert_allclose(xs, sol.xs, atol=1e-5)
    np.testing.assert_allclose(us, sol.us, atol=1e-5)


def test_a_failing_line_search_is_reported_not_hidden():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, trust_region=1e-6, max_backtracking=2)
    assert not bool(sol.converged) and int(sol.status) == 2
    assert "line search" in sol.reason
    assert np.all(np.isfinite(sol.xs)) and np.all(np.isfinite(sol.P))


def test_max_iterations_is_reported():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, max_iterations=1, tolerance=1e-9)
    assert not bool(sol.converged) and int(sol.status) == 1 and int(sol.iterations) == 1


# ---------------------------------------------------------------------------------- bad input
def _match(*words: str) -> str:
    return ".*".join(words)


@pytest.mark.parametrize(
    "x0, message",
    [
        (np.zeros((2, 3, 8)), _match("x0", r"\(2, 3, 8\)", "expected shape")),
        (np.zeros(5), _match("control_dims", "x0 of state size 5", "expected", "state size")),
        (np.array([0.0, np.nan, 0, 0, 0, 0, 0, 0]), _match("x0", "non-finite", "expected finite")),
    ],
)
def test_bad_x0_is_a_value_error(x0, message):
    dynamics, costs = WALKERS
    with pytest.raises(ValueError, match=message):
        solve(dynamics, costs, x0, (2, 2), 20)


def test_control_dims_that_do_not_add_up_are_a_value_error():
    dynamics, costs = WALKERS
    with pytest.raises(
        ValueError, match=_match("control_dims", r"\(2, 1\)", "expected sizes adding up")
    ):
        solve(dynamics, costs, X0_WALKERS[0], (2, 1), 20)
    with pytest.raises(
        ValueError, match=_match("control_dims", r"\(2, 3\)", "expected sizes adding up to 4")
    ):
        solve(dynamics, costs, X0_WALKERS[0], (2, 3), 20, initial_controls=np.zeros((20, 4)))


@pytest.mark.parametrize("horizon", [0, -3, 2.5])
def test_bad_horizon_is_a_value_error(horizon):
    dynamics, costs = WALKERS
    with pytest.raises(
        ValueError, match=_match("horizon", f"got {horizon}", "expected an integer")
    ):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), horizon)


def test_bad_costs_and_options_are_value_errors():
    dynamics, costs = WALKERS
    with pytest.raises(ValueError, match=_match("costs", "1 cost functions", "one per player")):
        solve(dynamics, costs[:1], X0_WALKERS[0], (2, 2), 20)
    with pytest.raises(ValueError, match=_match("tolerance", "-1", "expected a positive")):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, tolerance=-1)
    with pytest.raises(TypeError):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, no_such_option=1)
    with pytest.raises(ValueError, match="initial_step"):
        SolverOptions(initial_step=1.5)


def test_solution_accessors():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    assert isinstance(sol, Solution) and sol.reason == ["converged"] * 3
    with pytest.raises(ValueError, match="index"):
        sol.game(5)
    with pytest.raises(ValueError, match="solution"):
        feedback_policy(sol)


def test_a_diverging_game_reports_failure_without_nans():
    # The initial rollout overflows: the solver says so instead of returning non-finite arrays.
    sol = solve(
        lambda x, u, k: 10.0 * x**3 + u, [lambda x, u, k: x @ x + u @ u], np.array([3.0]), (1,), 30
    )
    assert not bool(sol.converged) and int(sol.status) == 2
    for field in (sol.xs, sol.us, sol.P, sol.alpha):
        assert np.all(np.isfinite(field))
