"""One ILQGames iteration of one game, and a whole solve as a ``lax.while_loop``.

An iteration rolls the current affine strategies out with a backtracking line search on their
feedforward term and a trust region, then linearises the dynamics and quadratises every player's
cost about the accepted operating point and solves the feedback Nash LQ game there, which gives
the next strategies. Everything is pure JAX, so a whole solve jits and a batch of games vmaps.

A game's iteration state is ``(iterations, xs, us, P, alpha, status)``. A fresh game
(``status`` :data:`_FRESH`) holds its initial state in ``xs[0]``, its initial controls in ``us``
and zero strategies: its first pass rolls the initial controls out (the first operating point) and
solves the LQ game about it, counting no iteration. A finished game keeps its state; an empty slot
of a batch (:data:`_EMPTY`) is never active.
"""

from __future__ import annotations

from collections.abc import Sequence

import jax
import jax.numpy as jnp
from jax import lax

from stratexplain.ilqgames.approx import linearize, quadratize
from stratexplain.ilqgames.lq import _owner_mask, solve_lq_game
from stratexplain.ilqgames.problem import (
    _CONVERGED,
    _LINESEARCH_FAILED,
    _MAX_ITERATIONS,
    _NONFINITE,
    _RUNNING,
    Array,
    Game,
)
from stratexplain.ilqgames.trajectory import player_costs, rollout

__all__ = ["fresh_state", "iterate", "lq_about"]

_FRESH, _EMPTY = -2, -3


def lq_about(game: Game, xs: Array, us: Array) -> tuple[Array, Array]:
    """The feedback Nash strategies of the (regularised) LQ game about ``(xs, us)``."""
    opts, dims = game.options, game.control_dims
    n, m = xs.shape[1], us.shape[1]
    ks = jnp.arange(game.horizon)
    owner = jnp.asarray(_owner_mask(dims), dtype=xs.dtype)
    reg_x = opts.state_regularization * jnp.eye(n, dtype=xs.dtype)
    # Control regularisation on each player's own-control block R_ii.
    reg_u = (
        opts.control_regularization
        * jnp.einsum("im,ik->imk", owner, owner)
        * jnp.eye(m, dtype=xs.dtype)
    )
    approx = game.approximations
    if approx.linearize is None:
        A, B = linearize(game.dynamics, xs[:-1], us, ks)
    else:
        A, B = approx.linearize(xs[:-1], us, ks)
    if approx.quadratize is None:
        quads = [quadratize(g, xs[:-1], us, ks) for g in game.costs]
        Q, N, R, grad_x, grad_u = (jnp.stack(parts) for parts in zip(*quads, strict=True))
    else:
        Q, N, R, grad_x, grad_u = approx.quadratize(xs[:-1], us, ks)
    if game.terminal_costs is None:
        QT = jnp.zeros((len(game.costs), n, n), xs.dtype)
        lT = jnp.zeros((len(game.costs), n), xs.dtype)
    elif approx.quadratize_terminal is not None:
        QT, lT = approx.quadratize_terminal(xs[-1])
    else:
        QT = jnp.stack([jax.hessian(gT)(xs[-1]) for gT in game.terminal_costs])
        lT = jnp.stack([jax.grad(gT)(xs[-1]) for gT in game.terminal_costs])
    return solve_lq_game(
        A, B, Q + reg_x, N, R + reg_u[:, None], grad_x, grad_u, QT + reg_x, lT, dims
    )


def fresh_state(
    x0: Array, us0: Array, control_dims: Sequence[int], status: int = _FRESH
) -> tuple[Array, ...]:
    """The iteration state of a game not yet started from ``x0`` with controls ``us0``."""
    horizon, m = us0.shape
    n = x0.shape[0]
    xs = jnp.broadcast_to(x0, (horizon + 1, n))
    return (
        jnp.asarray(0, jnp.int32), xs, us0, jnp.zeros((horizon, m, n), x0.dtype),
        jnp.zeros((horizon, m), x0.dtype), jnp.asarray(status, jnp.int32),
    )  # fmt: skip


def iterate(game: Game, state: tuple[Array, ...]) -> tuple[Array, ...]:
    """One ILQGames iteration of one game: line search on the current strategies, then the LQ game
    about the accepted operating point and the convergence test."""
    it, xs, us, P, alpha, status = state
    opts = game.options
    fresh = status == _FRESH
    dtype = xs.dtype

    def trial(step: Array) -> tuple[Array, Array]:
        def policy(x: Array, k: Array) -> Array:
            return us[k] - P[k] @ (x - xs[k]) - step * alpha[k]

        return rollout(game.dynamics, xs[0], policy, game.horizon)

    def acceptable(xs_new: Array) -> Array:
        finite = jnp.all(jnp.isfinite(xs_new))
        return finite & ((jnp.max(jnp.abs(xs_new - xs)) <= opts.trust_region) | fresh)

    step0 = jnp.asarray(opts.initial_step, dtype)
    xs_new, us_new = trial(step0)

    def retry(c):
        j, _, xn, _ = c
        return (j < opts.max_backtracking) & ~acceptable(xn)

    def backtrack(c):
        j, step, _, _ = c
        step = step * opts.step_decay
        xn, un = trial(step)
        return j + 1, step, xn, un

    _, _, xs_new, us_new = lax.while_loop(retry, backtrack, (0, step0, xs_new, us_new))
    ok = acceptable(xs_new)
    change = jnp.max(jnp.abs(xs_new - xs))
    xs_acc = jnp.where(ok, xs_new, xs)
    us_acc = jnp.where(ok, us_new, us)
    P_new, alpha_new = lq_about(game, xs_acc, us_acc)
    finite = jnp.all(jnp.isfinite(P_new)) & jnp.all(jnp.isfinite(alpha_new))
    it_new = jnp.where(fresh, it, it + 1)
    outcome = jnp.where(
        ~ok,
        _LINESEARCH_FAILED,
        jnp.where(
            ~finite,
            _NONFINITE,
            jnp.where(
                fresh,
                _RUNNING,
                jnp.where(
                    change < opts.tolerance,
                    _CONVERGED,
                    jnp.where(it_new >= opts.max_iterations, _MAX_ITERATIONS, _RUNNING),
                ),
            ),
        ),
    ).astype(jnp.int32)
    keep = ok & finite
    new = (
        it_new,
        xs_acc,
        us_acc,
        jnp.where(keep, P_new, P),
        jnp.where(keep, alpha_new, alpha),
        outcome,
    )
    # Finished (or empty) games stay as they are.
    active = (status == _RUNNING) | fresh
    return tuple(jnp.where(active, a, b) for a, b in zip(new, state, strict=True))


def _is_active(status: Array) -> Array:
    """Whether a game of this status still iterates (running or fresh)."""
    return (status == _RUNNING) | (status == _FRESH)


def _solve_one(game: Game, x0: Array, us0: Array) -> tuple[Array, ...]:
    """One game, pure JAX, the whole iteration a ``lax.while_loop``."""
    state = fresh_state(x0, us0, game.control_dims)
    it, xs, us, P, alpha, status = lax.while_loop(
        lambda c: _is_active(c[-1]), lambda c: iterate(game, c), state
    )
    totals = player_costs(game.costs, game.terminal_costs, xs, us)
    return xs, us, P, alpha, status == _CONVERGED, it, totals, status
