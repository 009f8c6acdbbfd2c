"""Trajectories of a game: rolling a feedback policy out, the equilibrium's policy, their costs."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import jax
import jax.numpy as jnp
from jax import lax

from stratexplain._validation import fail as _fail
from stratexplain.ilqgames.problem import Array, Dynamics, RunningCost, Solution, TerminalCost

__all__ = ["feedback_policy", "player_costs", "rollout"]


def rollout(
    dynamics: Dynamics, x0: Array, policy: Callable[[Array, Array], Array], horizon: int
) -> tuple[Array, Array]:
    """Roll a state-feedback policy ``policy(x, k) -> u`` out from ``x0`` (a ``lax.scan``).

    Returns
    -------
    xs : array, shape (horizon + 1, n)
    us : array, shape (horizon, m)

    Examples
    --------
    >>> import jax.numpy as jnp
    >>> xs, us = rollout(lambda x, u, k: x + u, jnp.zeros(1), lambda x, k: jnp.ones(1), 3)
    >>> xs[:, 0].tolist(), us.shape
    ([0.0, 1.0, 2.0, 3.0], (3, 1))
    """

    def step(x, k):
        u = policy(x, k)
        return dynamics(x, u, k), (x, u)

    x_last, (xs, us) = lax.scan(step, x0, jnp.arange(horizon))
    return jnp.concatenate([xs, x_last[None]], axis=0), us


def feedback_policy(
    solution: Solution, feedforward: bool = True
) -> Callable[[Array, Array], Array]:
    """The equilibrium's feedback strategy as a policy ``pi(x, k) -> u`` for all players.

    Parameters
    ----------
    solution : Solution
        One game's solution (take one from a batch with :meth:`Solution.game`).
    feedforward : bool
        Include :math:`\\alpha_k`; without it, the policy reproduces ``solution.xs`` exactly from
        ``solution.xs[0]``.

    Returns
    -------
    callable
        :math:`\\pi(x, k) = u^{ref}_k - P_k (x - x^{ref}_k) - \\alpha_k` (jit- and vmap-able; ``k``
        an integer step in ``[0, horizon)``, clipped to it).

    Examples
    --------
    >>> import jax.numpy as jnp
    >>> from stratexplain.ilqgames import solve
    >>> sol = solve(lambda x, u, k: x + u, [lambda x, u, k: x @ x + u @ u], jnp.ones(2), (2,), 5)
    >>> pi = feedback_policy(sol, feedforward=False)
    >>> bool(jnp.allclose(pi(jnp.asarray(sol.xs[2]), 2), sol.us[2]))
    True
    """
    if solution.batch_size is not None:
        raise _fail(
            "solution",
            f"a batch of {solution.batch_size} solutions",
            "one game's solution (use .game(i))",
        )
    xs, us, P = (jnp.asarray(a) for a in (solution.xs, solution.us, solution.P))
    alpha = jnp.asarray(solution.alpha) if feedforward else jnp.zeros_like(us)
    horizon = us.shape[0]

    def policy(x: Array, k: Array) -> Array:
        k = jnp.clip(k, 0, horizon - 1)
        return us[k] - P[k] @ (x - xs[k]) - alpha[k]

    return policy


def player_costs(
    costs: Sequence[RunningCost],
    terminal_costs: Sequence[TerminalCost] | None,
    xs: Array,
    us: Array,
) -> Array:
    """Each player's total cost of a trajectory: running costs over k < horizon plus terminal.

    Examples
    --------
    >>> import jax.numpy as jnp
    >>> xs, us = jnp.ones((4, 1)), jnp.ones((3, 1))
    >>> player_costs([lambda x, u, k: u @ u], [lambda x: 10 * x @ x], xs, us).tolist()
    [13.0]
    """
    ks = jnp.arange(us.shape[0])
    totals = []
    for i, g in enumerate(costs):
        total = jnp.sum(jax.vmap(g)(xs[:-1], us, ks))
        if terminal_costs is not None:
            total = total + terminal_costs[i](xs[-1])
        totals.append(total)
    return jnp.stack(totals)
