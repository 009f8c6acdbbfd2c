"""The test problems of the solver: a random 2-player LQ game with its numpy reference solution,
and a small nonlinear game of two walkers."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

# ---------------------------------------------------------------------------------- LQ game data
N_X, DIMS, T = 4, (2, 1), 8
M = sum(DIMS)
SLICES = [slice(0, 2), slice(2, 3)]

#: Options under which the LQ game is solved exactly (full steps, no trust region).
EXACT = {"initial_step": 1.0, "trust_region": float("inf"), "tolerance": 1e-4}


def random_game(seed: int = 3) -> dict[str, np.ndarray]:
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


def game_functions(game: dict[str, np.ndarray]):
    """``(dynamics, running costs, terminal costs)`` of an LQ game from :func:`random_game`."""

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


def numpy_feedback_nash(game: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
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


# ---------------------------------------------------------------------------------- a small nonlinear game
def two_walkers():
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


#: The walkers' game (the same function objects everywhere, so its compiled solver is reused).
WALKERS = two_walkers()
X0_WALKERS = np.array(
    [[-2.0, 0.1, 0.0, 0.0, 2.0, -0.1, 0.0, 0.0],
     [-2.0, -0.3, 0.2, 0.0, 2.0, 0.2, 0.0, 0.1],
     [-1.5, 0.0, 0.0, 0.1, 2.2, 0.0, -0.1, 0.0]]
)  # fmt: skip
