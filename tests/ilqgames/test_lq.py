"""The LQ game: the coupled Riccati recursion against numpy, and the solver on LQ games and LQR."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from stratexplain.ilqgames import solve, solve_lq_game
from tests.ilqgames.problems import DIMS, EXACT, N_X, SLICES, M, T, numpy_feedback_nash


def test_solve_lq_game_matches_the_numpy_coupled_riccati_recursion(lq_game):
    game, *_ = lq_game
    stage = {
        "Q": [game[f"Q{i}"] for i in range(2)],
        "N": [np.zeros((N_X, M)) for _ in range(2)],
        "R": [np.zeros((M, M)) for _ in range(2)],
        "q": [game[f"l{i}"] for i in range(2)],
        "r": [np.zeros(M) for _ in range(2)],
    }
    for i in range(2):
        for j, s in enumerate(SLICES):
            stage["R"][i][s, s] = game[f"R{i}{j}"]
            stage["r"][i][s] = game[f"r{i}{j}"]
    over_time = {  # (N, T, ...): the same stage cost at every step
        key: jnp.asarray(np.stack([np.broadcast_to(v, (T, *v.shape)) for v in values]))
        for key, values in stage.items()
    }
    P, alpha = solve_lq_game(
        jnp.asarray(np.broadcast_to(game["A"], (T, N_X, N_X))),
        jnp.asarray(np.broadcast_to(game["B"], (T, N_X, M))),
        over_time["Q"], over_time["N"], over_time["R"], over_time["q"], over_time["r"],
        jnp.asarray(np.stack([game["QT0"], game["QT1"]])), jnp.zeros((2, N_X)), DIMS,
    )  # fmt: skip
    P_ref, alpha_ref = numpy_feedback_nash(game)
    np.testing.assert_allclose(P, P_ref, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(alpha, alpha_ref, rtol=1e-4, atol=1e-5)
    # N=None (no cross terms) skips their arithmetic and gives the same result as zeros.
    P_none, alpha_none = solve_lq_game(
        jnp.asarray(np.broadcast_to(game["A"], (T, N_X, N_X))),
        jnp.asarray(np.broadcast_to(game["B"], (T, N_X, M))),
        over_time["Q"], None, over_time["R"], over_time["q"], over_time["r"],
        jnp.asarray(np.stack([game["QT0"], game["QT1"]])), jnp.zeros((2, N_X)), DIMS,
    )  # fmt: skip
    np.testing.assert_array_equal(P_none, P)
    np.testing.assert_array_equal(alpha_none, alpha)


def test_lq_game_gains_match_the_numpy_coupled_riccati_recursion(lq_game):
    game, *_, x0, sol = lq_game
    P_ref, alpha_ref = numpy_feedback_nash(game)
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
    np.testing.assert_allclose(one.P, numpy_feedback_nash(game)[0], rtol=1e-4, atol=1e-5)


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
