"""N-player feedback Nash iterative LQ games (ILQGames) in JAX, batched.

The solver of Fridovich-Keil et al. (ICRA 2020) for local feedback Nash equilibria of general-sum
discrete-time dynamic games, written as pure functions over ``(x, u, k)``:

* ``dynamics(x, u, k) -> x_next``, with ``u`` all players' controls concatenated in player order
  (``control_dims`` their sizes);
* one running cost per player, ``g_i(x, u, k) -> scalar``, summed over ``k = 0 .. horizon - 1``, and
  optionally one terminal cost per player, ``g_i^T(x) -> scalar``, at ``k = horizon``.

Each iteration linearises the dynamics and quadraticises every player's cost about the current
operating point (:func:`linearize`, :func:`quadratize`: ``jax.jacfwd``/``jax.hessian`` vmapped over
time), solves the feedback Nash LQ game by the coupled Riccati recursion (:func:`solve_lq_game`)
and rolls the new affine strategies out with a backtracking line search on the feedforward term
and a trust region. The iteration is a ``lax.while_loop``, so a whole solve jits
(:func:`make_solver`). A batch (:func:`solve` with ``x0`` of shape ``(B, n)``) advances a fixed
number of games at once with one vmapped, jitted iteration, and a finished game's place is taken by
the next game of the batch, so no game waits for the slowest one, and one compiled function serves
every batch of at least ``slots`` games.
Compiled solvers are kept per problem and shape, and JAX's persistent compilation cache (see
:func:`enable_compilation_cache`) lets a second process skip compilation. The slots are split among
``workers`` threads (default one per CPU core, at most 2), each advancing a fixed share of the
batch with the same compiled function; XLA runs their calls concurrently.

Notes
-----
Speed, measured with ``python -m analysis.benchmarks.ilqgames`` on the 3-player social navigation
game (12 states, 6 controls, 100 steps, float32) on a 2-core CPU: compiling takes about 7-12 s in
a new process and about 2 s with the persistent cache; the nominal game (10 iterations) solves in
about 23-27 ms. A batch of 500 perturbed games (about 13.5 iterations each, 16 slots) takes about
5 s (10 ms per game) with both cores free, two worker threads against one being 1.7x faster
(8.6 s), with identical results; when other work keeps a core busy it takes 9-12 s, and figures
on a shared machine vary by 20 % or more from run to run. One iteration costs about 1.1-1.5 ms
per game with 16 games in flight (about 2.3 ms for one game alone): the coupled-Riccati backward
pass about half (100 sequential steps of some 40 small operations and a 6 x 6 LU solve, where
XLA's fixed cost per operation on tiny matrices dominates), quadratising the three costs about
20 %, linearising the dynamics about 8 %, a line-search rollout about 2 %. More slots (32, 64,
200) are slower: the per-step work stops being overhead-bound and the arrays leave the cache.

Examples
--------
A two-player scalar game with linear dynamics and quadratic costs:

>>> import jax.numpy as jnp
>>> def dynamics(x, u, k):
...     return 0.9 * x + 0.1 * u.sum(keepdims=True)
>>> costs = [lambda x, u, k: x[0] ** 2 + u[0] ** 2, lambda x, u, k: (x[0] - 1) ** 2 + u[1] ** 2]
>>> sol = solve(dynamics, costs, jnp.array([1.0]), control_dims=(1, 1), horizon=10)
>>> bool(sol.converged), sol.xs.shape, sol.P.shape
(True, (11, 1), (10, 2, 1))
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from stratexplain._validation import fail as _fail

__all__ = [
    "STATUS_REASONS",
    "Solution",
    "SolverOptions",
    "enable_compilation_cache",
    "feedback_policy",
    "linearize",
    "make_solver",
    "options_dict",
    "player_costs",
    "quadratize",
    "rollout",
    "solve",
    "solve_lq_game",
]

Array = jax.Array
Dynamics = Callable[[Array, Array, Array], Array]
RunningCost = Callable[[Array, Array, Array], Array]
TerminalCost = Callable[[Array], Array]

#: Solver outcome codes (``Solution.status``) and their meaning.
STATUS_REASONS: dict[int, str] = {
    0: "converged",
    1: "maximum number of iterations reached",
    2: "line search failed: no step met the trust region with a finite rollout",
    3: "the LQ game about the current operating point had a non-finite solution",
}
_RUNNING = -1
_CONVERGED, _MAX_ITERATIONS, _LINESEARCH_FAILED, _NONFINITE = 0, 1, 2, 3

CACHE_ENV = "STRATEXPLAIN_JAX_CACHE"


# ---------------------------------------------------------------------------------------- options
@dataclass(frozen=True)
class SolverOptions:
    """Settings of the ILQGames iteration (hashable: part of the compiled solver's identity).

    Parameters
    ----------
    max_iterations : int
        Most LQ-game iterations before giving up (status 1).
    tolerance : float
        Converged when an accepted step changes no state entry at any step by ``tolerance`` or
        more: :math:`\\max_{k,j} |x^{new}_{k,j} - x^{old}_{k,j}| < \\text{tolerance}`.
    state_regularization, control_regularization : float
        Added times the identity to every player's state Hessian :math:`Q_i` and own-control
        Hessian :math:`R_{ii}` in the quadratic approximation (the costs themselves are unchanged).
    initial_step : float
        First step size on the feedforward term :math:`\\alpha` of the line search.
    step_decay : float
        Factor applied to the step after each rejected trial.
    max_backtracking : int
        Rejected trials allowed per iteration before the line search fails (status 2).
    trust_region : float
        A trial is accepted when its rollout is finite and
        :math:`\\max_{k,j} |x^{new}_{k,j} - x^{ref}_{k,j}| \\le` ``trust_region``.
    """

    max_iterations: int = 100
    tolerance: float = 0.1
    state_regularization: float = 0.0
    control_regularization: float = 0.0
    initial_step: float = 0.75
    step_decay: float = 0.5
    max_backtracking: int = 10
    trust_region: float = 2.0

    def __post_init__(self) -> None:
        def integer(name: str, low: int) -> None:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                raise _fail(name, repr(value), f"an integer >= {low}")
            object.__setattr__(self, name, int(value))

        def number(name: str, ok: Callable[[float], bool], expected: str) -> None:
            value = getattr(self, name)
            try:
                as_float = float(value)
            except (TypeError, ValueError):
                raise _fail(name, repr(value), expected) from None
            if isinstance(value, bool) or np.isnan(as_float) or not ok(as_float):
                raise _fail(name, repr(value), expected)
            object.__setattr__(self, name, as_float)

        integer("max_iterations", 1)
        integer("max_backtracking", 0)
        number("tolerance", lambda v: 0 < v < np.inf, "a positive finite number")
        number("state_regularization", lambda v: 0 <= v < np.inf, "a finite number >= 0")
        number("control_regularization", lambda v: 0 <= v < np.inf, "a finite number >= 0")
        number("initial_step", lambda v: 0 < v <= 1, "a step size in (0, 1]")
        number("step_decay", lambda v: 0 < v < 1, "a factor in (0, 1)")
        number("trust_region", lambda v: v > 0, "a positive number (inf for none)")


# ---------------------------------------------------------------------------------------- solution
class Solution(NamedTuple):
    """A local feedback Nash equilibrium found by :func:`solve` (arrays are numpy).

    For a batch, every field has a leading axis ``B``.

    Attributes
    ----------
    xs : ndarray, shape (horizon + 1, n)
        The equilibrium state trajectory :math:`x^{ref}`.
    us : ndarray, shape (horizon, m)
        The players' controls along it :math:`u^{ref}` (concatenated in player order).
    P : ndarray, shape (horizon, m, n)
        Feedback gains of the strategies, :math:`u_k = u^{ref}_k - P_k (x_k - x^{ref}_k) - \\alpha_k`.
    alpha : ndarray, shape (horizon, m)
        Feedforward terms of the strategies. ``P`` and ``alpha`` are the feedback Nash solution of
        the LQ game about ``(xs, us)``; ``alpha`` is the step a further iteration would take, so it
        vanishes at an exact fixed point and is small once converged.
    converged : bool
        Whether the iteration met the tolerance.
    iterations : int
        LQ-game iterations taken (each a backward pass and a line search).
    player_costs : ndarray, shape (N,)
        Each player's total cost of ``(xs, us)``, running plus terminal (no regularisation).
    status : int
        Outcome code, see :data:`STATUS_REASONS` and :attr:`reason`.
    """

    xs: np.ndarray
    us: np.ndarray
    P: np.ndarray
    alpha: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    player_costs: np.ndarray
    status: np.ndarray

    @property
    def batch_size(self) -> int | None:
        """``B`` for a batch of solutions, ``None`` for a single one."""
        return None if np.ndim(self.converged) == 0 else int(np.shape(self.converged)[0])

    @property
    def reason(self) -> str | list[str]:
        """The outcome in words (a list for a batch)."""
        if self.batch_size is None:
            return STATUS_REASONS[int(self.status)]
        return [STATUS_REASONS[int(s)] for s in np.asarray(self.status)]

    def game(self, index: int) -> Solution:
        """The solution of game ``index`` of a batch."""
        if self.batch_size is None:
            raise _fail("index", index, "a batch of solutions (this is a single one)")
        if not -self.batch_size <= index < self.batch_size:
            raise _fail("index", index, f"an index below the batch size {self.batch_size}")
        return Solution(*(np.asarray(f)[index] for f in self))


# ---------------------------------------------------------------------------------------- pieces
def linearize(dynamics: Dynamics, xs: Array, us: Array, ks: Array) -> tuple[Array, Array]:
    """Jacobians of the dynamics along a trajectory, all steps at once.

    Parameters
    ----------
    dynamics : callable
        ``dynamics(x, u, k) -> x_next``.
    xs : array, shape (T, n)
    us : array, shape (T, m)
    ks : array of int, shape (T,)

    Returns
    -------
    A : array, shape (T, n, n)
        :math:`\\partial f / \\partial x` at each step.
    B : array, shape (T, n, m)
        :math:`\\partial f / \\partial u` at each step.
    """
    return jax.vmap(jax.jacfwd(dynamics, argnums=(0, 1)))(xs, us, ks)


def quadratize(cost: RunningCost, xs: Array, us: Array, ks: Array) -> tuple[Array, ...]:
    """Gradient and Hessian of one player's running cost along a trajectory, all steps at once.

    Returns
    -------
    Q : (T, n, n), N : (T, n, m), R : (T, m, m), l : (T, n), r : (T, m)
        The cost about :math:`(x_k, u_k)` to second order is
        :math:`\\tfrac12 \\delta x^\\top Q \\delta x + \\delta x^\\top N \\delta u
        + \\tfrac12 \\delta u^\\top R \\delta u + l^\\top \\delta x + r^\\top \\delta u` (plus a
        constant).
    """

    def gradient_twice(x: Array, u: Array, k: Array) -> tuple[Any, Any]:
        grad = jax.grad(cost, argnums=(0, 1))(x, u, k)
        return grad, grad

    # Forward over reverse, as jax.hessian, with the gradient as the auxiliary output: one
    # reverse pass gives both.
    hess, grad = jax.vmap(jax.jacfwd(gradient_twice, argnums=(0, 1), has_aux=True))(xs, us, ks)
    (hxx, hxu), (_, huu) = hess
    return hxx, hxu, huu, grad[0], grad[1]


def _owner_mask(control_dims: Sequence[int]) -> np.ndarray:
    """(N, m) 0/1 matrix: row i marks player i's entries of the joint control."""
    m = int(sum(control_dims))
    mask = np.zeros((len(control_dims), m), dtype=np.float32)
    start = 0
    for i, d in enumerate(control_dims):
        mask[i, start : start + d] = 1.0
        start += d
    return mask


def solve_lq_game(
    A: Array,
    B: Array,
    Q: Array,
    N: Array,
    R: Array,
    q: Array,
    r: Array,
    QT: Array,
    lT: Array,
    control_dims: Sequence[int],
) -> tuple[Array, Array]:
    """Feedback Nash equilibrium of a time-varying LQ game by the coupled Riccati recursion.

    Parameters
    ----------
    A : (T, n, n), B : (T, n, m)
        Dynamics :math:`\\delta x_{k+1} = A_k \\delta x_k + B_k \\delta u_k`.
    Q : (N, T, n, n), N : (N, T, n, m), R : (N, T, m, m), q : (N, T, n), r : (N, T, m)
        Each player's stage cost (see :func:`quadratize`; ``q`` is the state gradient
        :math:`l`); ``R[i]`` is player i's Hessian in the
        joint control, its block ``R_ij`` the part in player j's control.
    QT : (N, n, n), lT : (N, n)
        Each player's terminal cost Hessian and gradient.
    control_dims : sequence of int
        Sizes of the players' controls.

    Returns
    -------
    P : (T, m, n), alpha : (T, m)
        The strategies :math:`\\delta u_k = -P_k \\delta x_k - \\alpha_k`.

    Notes
    -----
    Backward from :math:`Z_i = Q^T_i`, :math:`\\zeta_i = l^T_i`, at each step one linear system
    :math:`S [P \\mid \\alpha] = [Y_P \\mid Y_\\alpha]` gives every player's stationarity condition
    at once, player i's block rows being

    .. math::
        S_{ij} = R_{i,ij} + B_i^\\top Z_i B_j, \\quad
        Y_{P,i} = B_i^\\top Z_i A + N_{i,\\cdot i}^\\top, \\quad
        Y_{\\alpha,i} = B_i^\\top \\zeta_i + r_{ii}

    (:math:`R_{i,ij} = 0` for :math:`j \\ne i` and :math:`N = 0` in the reference's costs).
    With :math:`F = A - \\sum_j B_j P_j` and :math:`\\beta = -\\sum_j B_j \\alpha_j`,

    .. math::
        \\zeta_i &\\leftarrow F^\\top (\\zeta_i + Z_i \\beta) + l_i
            + \\sum_j P_j^\\top (R_{ij} \\alpha_j - r_{ij}) - N_i \\alpha, \\\\
        Z_i &\\leftarrow F^\\top Z_i F + Q_i + \\sum_j P_j^\\top R_{ij} P_j - N_i P - P^\\top N_i^\\top.

    The :math:`r_{ij}` terms matter whenever a player's cost has a gradient in a control.
    """
    owner = jnp.asarray(_owner_mask(control_dims), dtype=A.dtype)  # (N, m)
    n = A.shape[-1]

    def step(carry, inputs):
        Z, zeta = carry  # (N, n, n), (N, n)
        a, b, qq, nn, rr, ll, rv = inputs  # one step; player axis leading from qq on
        bz = jnp.einsum("am,iab->imb", b, Z)  # B' Z_i, all rows: (N, m, n)
        s = jnp.einsum("im,imk->mk", owner, bz @ b + rr)  # (m, m)
        yp = jnp.einsum("im,imn->mn", owner, bz @ a + jnp.swapaxes(nn, 1, 2))
        ya = jnp.einsum("im,im->m", owner, jnp.einsum("am,ia->im", b, zeta) + rv)
        x = jnp.linalg.solve(s, jnp.concatenate([yp, ya[:, None]], axis=1))
        p, alpha = x[:, :n], x[:, n]
        f = a - b @ p
        beta = -b @ alpha
        rp = rr @ p  # (N, m, n)
        ra = rr @ alpha  # (N, m)
        npm = nn @ p  # (N, n, n)
        zeta_new = (
            jnp.einsum("ba,ib->ia", f, zeta + jnp.einsum("iab,b->ia", Z, beta))
            + ll
            + jnp.einsum("mn,im->in", p, ra - rv)
            - nn @ alpha
        )
        z_new = (
            jnp.einsum("ba,ibc,cd->iad", f, Z, f)
            + qq
            + jnp.einsum("mn,imk->ink", p, rp)
            - npm
            - jnp.swapaxes(npm, 1, 2)
        )
        z_new = 0.5 * (z_new + jnp.swapaxes(z_new, 1, 2))
        return (z_new, zeta_new), (p, alpha)

    per_step = (A, B, *(jnp.swapaxes(v, 0, 1) for v in (Q, N, R, q, r)))
    _, (P, alpha) = lax.scan(step, (QT, lT), per_step, reverse=True)
    return P, alpha


def rollout(
    dynamics: Dynamics, x0: Array, policy: Callable[[Array, Array], Array], horizon: int
) -> tuple[Array, Array]:
    """Roll a state-feedback policy ``policy(x, k) -> u`` out from ``x0`` (a ``lax.scan``).

    Returns
    -------
    xs : array, shape (horizon + 1, n)
    us : array, shape (horizon, m)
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
    """Each player's total cost of a trajectory: running costs over k < horizon plus terminal."""
    ks = jnp.arange(us.shape[0])
    totals = []
    for i, g in enumerate(costs):
        total = jnp.sum(jax.vmap(g)(xs[:-1], us, ks))
        if terminal_costs is not None:
            total = total + terminal_costs[i](xs[-1])
        totals.append(total)
    return jnp.stack(totals)


# ---------------------------------------------------------------------------------------- the loop
class _Game(NamedTuple):
    """The ILQGames problem of one game, closed over by the jitted pieces."""

    dynamics: Dynamics
    costs: tuple[RunningCost, ...]
    terminal_costs: tuple[TerminalCost, ...] | None
    control_dims: tuple[int, ...]
    horizon: int
    options: SolverOptions


def _lq_about(game: _Game, xs: Array, us: Array) -> tuple[Array, Array]:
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
    A, B = linearize(game.dynamics, xs[:-1], us, ks)
    quads = [quadratize(g, xs[:-1], us, ks) for g in game.costs]
    Q, N, R, grad_x, grad_u = (jnp.stack(parts) for parts in zip(*quads, strict=True))
    if game.terminal_costs is None:
        QT = jnp.zeros((len(game.costs), n, n), xs.dtype)
        lT = jnp.zeros((len(game.costs), n), xs.dtype)
    else:
        QT = jnp.stack([jax.hessian(gT)(xs[-1]) for gT in game.terminal_costs])
        lT = jnp.stack([jax.grad(gT)(xs[-1]) for gT in game.terminal_costs])
    return solve_lq_game(
        A, B, Q + reg_x, N, R + reg_u[:, None], grad_x, grad_u, QT + reg_x, lT, dims
    )


# A game's iteration state: (iterations, xs, us, P, alpha, status). A fresh game holds its initial
# state in xs[0], its initial controls in us and zero strategies: its first pass rolls the initial
# controls out (the first operating point) and solves the LQ game about it, counting no iteration.
_FRESH, _EMPTY = -2, -3


def _fresh_state(
    x0: Array, us0: Array, control_dims: Sequence[int], status: int = _FRESH
) -> tuple[Array, ...]:
    horizon, m = us0.shape
    n = x0.shape[0]
    xs = jnp.broadcast_to(x0, (horizon + 1, n))
    return (
        jnp.asarray(0, jnp.int32), xs, us0, jnp.zeros((horizon, m, n), x0.dtype),
        jnp.zeros((horizon, m), x0.dtype), jnp.asarray(status, jnp.int32),
    )  # fmt: skip


def _iterate(game: _Game, state: tuple[Array, ...]) -> tuple[Array, ...]:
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
    P_new, alpha_new = _lq_about(game, xs_acc, us_acc)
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
    return (status == _RUNNING) | (status == _FRESH)


def _solve_one(game: _Game, x0: Array, us0: Array) -> tuple[Array, ...]:
    """One game, pure JAX, the whole iteration a ``lax.while_loop``."""
    state = _fresh_state(x0, us0, game.control_dims)
    it, xs, us, P, alpha, status = lax.while_loop(
        lambda c: _is_active(c[-1]), lambda c: _iterate(game, c), state
    )
    totals = player_costs(game.costs, game.terminal_costs, xs, us)
    return xs, us, P, alpha, status == _CONVERGED, it, totals, status


def _advance_slots(game: _Game, state: tuple[Array, ...], passes: int) -> tuple[Array, ...]:
    """Up to ``passes`` iterations of every active game in a batch of slots (vmapped)."""
    body = jax.vmap(lambda s: _iterate(game, s))

    def cond(c):
        j, st = c
        return (j < passes) & jnp.any(_is_active(st[-1]))

    _, state = lax.while_loop(cond, lambda c: (c[0] + 1, body(c[1])), (0, state))
    return state


# ---------------------------------------------------------------------------------------- caching
_COMPILED: dict[Any, Any] = {}
_CACHE_STATE: dict[str, str | None] = {}


def _default_cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "stratexplain" / "jax"


def enable_compilation_cache(path: str | os.PathLike | None = None) -> str | None:
    """Turn on JAX's persistent compilation cache, so a second process does not compile again.

    Parameters
    ----------
    path : path-like, optional
        The cache folder. Defaults to the environment variable ``STRATEXPLAIN_JAX_CACHE`` when set
        (an empty value or ``"off"`` disables the cache), else ``$XDG_CACHE_HOME/stratexplain/jax``
        (``~/.cache/stratexplain/jax``).

    Returns
    -------
    str or None
        The folder in use, or ``None`` when disabled. A cache folder the user already gave JAX
        (``jax_compilation_cache_dir``) is kept.

    Notes
    -----
    :func:`solve` and :func:`make_solver` call this once with the defaults.
    """
    existing = jax.config.jax_compilation_cache_dir
    if existing and path is None:
        _CACHE_STATE["dir"] = existing
        return existing
    if path is None:
        env = os.environ.get(CACHE_ENV)
        if env is not None and env.strip().lower() in ("", "0", "off", "none", "false"):
            _CACHE_STATE["dir"] = None
            return None
        path = env if env else _default_cache_dir()
    folder = Path(path).expanduser()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        _CACHE_STATE["dir"] = None
        return None
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    _CACHE_STATE["dir"] = str(folder)
    return str(folder)


def _ensure_cache() -> None:
    if "dir" not in _CACHE_STATE:
        enable_compilation_cache()


def _check_horizon_and_dims(horizon: Any, control_dims: Any) -> tuple[int, ...]:
    """Check the horizon and the players' control sizes; return the sizes as ints."""
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise _fail("horizon", repr(horizon), "an integer number of steps >= 1")
    try:
        dims = tuple(int(d) for d in control_dims)
    except TypeError:
        raise _fail(
            "control_dims", repr(control_dims), "a sequence of positive integers, one per player"
        ) from None
    if (
        not dims
        or any(d < 1 for d in dims)
        or any(isinstance(d, bool) or float(d) != int(d) for d in control_dims)
    ):
        raise _fail(
            "control_dims",
            repr(control_dims),
            "a non-empty sequence of positive integers, one per player",
        )
    return dims


def _check_problem(
    dynamics: Any,
    costs: Any,
    terminal_costs: Any,
    control_dims: Any,
    horizon: Any,
    n: int,
    dtype: Any,
) -> tuple[tuple, tuple | None, tuple[int, ...], int]:
    if not callable(dynamics):
        raise _fail("dynamics", repr(dynamics), "a function dynamics(x, u, k) -> next state")
    dims = _check_horizon_and_dims(horizon, control_dims)
    if (
        isinstance(costs, dict)
        or not isinstance(costs, Sequence)
        or not all(callable(g) for g in costs)
    ):
        raise _fail(
            "costs", repr(costs), "a sequence of functions g_i(x, u, k) -> scalar, one per player"
        )
    costs = tuple(costs)
    if len(costs) != len(dims):
        raise _fail(
            "costs",
            f"{len(costs)} cost functions",
            f"one per player ({len(dims)}, the length of control_dims)",
        )
    if terminal_costs is not None:
        if not isinstance(terminal_costs, Sequence) or not all(callable(g) for g in terminal_costs):
            raise _fail(
                "terminal_costs",
                repr(terminal_costs),
                "None or a sequence of functions g_i(x) -> scalar",
            )
        terminal_costs = tuple(terminal_costs)
        if len(terminal_costs) != len(dims):
            raise _fail(
                "terminal_costs",
                f"{len(terminal_costs)} functions",
                f"one per player ({len(dims)})",
            )
    m = sum(dims)
    x_spec = jax.ShapeDtypeStruct((n,), dtype)
    u_spec = jax.ShapeDtypeStruct((m,), dtype)
    k_spec = jax.ShapeDtypeStruct((), jnp.int32)
    try:
        out = jax.eval_shape(dynamics, x_spec, u_spec, k_spec)
    except Exception as err:  # the user's function failed on these shapes
        raise _fail(
            "control_dims",
            f"{dims} (a joint control of size {m}) with x0 of state size {n}",
            f"sizes adding up to the control size the dynamics take, and a state size they accept "
            f"(dynamics(x, u, k) failed on x of shape ({n},), u of shape ({m},): "
            f"{type(err).__name__}: {err})",
        ) from None
    if getattr(out, "shape", None) != (n,):
        raise _fail(
            "dynamics",
            f"a next state of shape {getattr(out, 'shape', type(out).__name__)}",
            f"shape ({n},), the shape of x0's state",
        )
    for name, fns, args in (
        ("costs", costs, (x_spec, u_spec, k_spec)),
        ("terminal_costs", terminal_costs or (), (x_spec,)),
    ):
        for i, g in enumerate(fns):
            try:
                value = jax.eval_shape(g, *args)
            except Exception as err:
                raise _fail(
                    f"{name}[{i}]",
                    f"a function that failed on x of shape ({n},), u of shape ({m},)",
                    f"a scalar cost ({type(err).__name__}: {err})",
                ) from None
            if getattr(value, "shape", None) != ():
                raise _fail(
                    f"{name}[{i}]", f"a value of shape {getattr(value, 'shape', None)}", "a scalar"
                )
    return costs, terminal_costs, dims, int(horizon)


class _Compiled(NamedTuple):
    one: Callable[..., tuple[Array, ...]]
    many: Callable[..., tuple[Array, ...]]
    advance: Callable[..., tuple[Array, ...]]
    totals: Callable[[Array, Array], Array]


def _compiled(game: _Game) -> _Compiled:
    """The jitted functions of one problem, built once and kept (jax.jit caches per shape)."""
    found = _COMPILED.get(game)
    if found is None:

        def one(x0: Array, us0: Array) -> tuple[Array, ...]:
            return _solve_one(game, x0, us0)

        def advance(state: tuple[Array, ...], passes: int) -> tuple[Array, ...]:
            return _advance_slots(game, state, passes)

        def totals(xs: Array, us: Array) -> Array:
            return jax.vmap(lambda x, u: player_costs(game.costs, game.terminal_costs, x, u))(
                xs, us
            )

        found = _Compiled(
            jax.jit(one),
            jax.jit(jax.vmap(one)),
            jax.jit(advance, static_argnums=1),
            jax.jit(totals),
        )
        _COMPILED[game] = found
    return found


def _game(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    terminal_costs: Sequence[TerminalCost] | None,
    control_dims: Sequence[int],
    horizon: int,
    state_dim: int,
    options: dict[str, Any],
) -> _Game:
    _ensure_cache()
    opts = SolverOptions(**options)
    dtype = jnp.result_type(float)
    costs_t, terminal_t, dims, horizon = _check_problem(
        dynamics, costs, terminal_costs, control_dims, horizon, int(state_dim), dtype
    )
    return _Game(dynamics, costs_t, terminal_t, dims, horizon, opts)


def make_solver(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    control_dims: Sequence[int],
    horizon: int,
    *,
    state_dim: int,
    terminal_costs: Sequence[TerminalCost] | None = None,
    batched: bool = False,
    **options: Any,
) -> Callable[[Array, Array], tuple[Array, ...]]:
    """The jitted solver of one problem, for use inside other JAX code.

    Returns ``fn(x0, us0) -> (xs, us, P, alpha, converged, iterations, player_costs, status)``
    (the fields of :class:`Solution`, as JAX arrays); ``batched=True`` maps it over a leading axis
    of ``x0`` and ``us0`` with ``jax.vmap`` (the whole batch then iterates until its slowest game
    is done; :func:`solve` instead refills finished games' places). Solvers are cached per problem
    (the functions' identities, dimensions and options): pass the same function objects to reuse a
    compiled solver. See :func:`solve` for the arguments.
    """
    game = _game(dynamics, costs, terminal_costs, control_dims, horizon, state_dim, options)
    fns = _compiled(game)
    return fns.many if batched else fns.one


def _default_workers() -> int:
    """Worker threads of a batch solve: one per CPU core, at most 2 (see :func:`solve`)."""
    return max(1, min(2, os.cpu_count() or 1))


def _solve_slots(
    fns: _Compiled,
    x0: np.ndarray,
    us0: np.ndarray,
    slots: int,
    passes: int,
    progress: bool,
    workers: int = 1,
) -> tuple[np.ndarray, ...]:
    """Solve a batch with ``slots`` games in flight, split among ``workers`` threads; a finished
    game's place takes the next one of that worker's share.

    Every game runs exactly the iterations it would alone; the compiled function sees one shape.
    Worker ``w`` takes games ``w, w + workers, ...`` (a fixed split, so results do not depend on
    thread timing); the workers call the same compiled function from their own threads, which
    XLA runs concurrently on separate cores.
    """
    import threading

    from tqdm.auto import tqdm

    n_games, n = x0.shape
    horizon, m = us0.shape[1:]
    dtype = np.dtype(jnp.result_type(float))
    workers = max(1, min(workers, n_games, slots))
    shares = [np.arange(w, n_games, workers) for w in range(workers)]
    c = min(-(-slots // workers), max(len(share) for share in shares))  # slots per worker
    out = {
        "xs": np.zeros((n_games, horizon + 1, n), dtype), "us": np.zeros((n_games, horizon, m), dtype),
        "P": np.zeros((n_games, horizon, m, n), dtype), "alpha": np.zeros((n_games, horizon, m), dtype),
        "iterations": np.zeros(n_games, np.int32), "status": np.zeros(n_games, np.int32),
    }  # fmt: skip
    lock = threading.Lock()
    errors: list[BaseException] = []

    def run(share: np.ndarray, bar: Any) -> None:
        it = np.zeros(c, np.int32)
        xs = np.zeros((c, horizon + 1, n), dtype)
        us = np.zeros((c, horizon, m), dtype)
        P = np.zeros((c, horizon, m, n), dtype)
        alpha = np.zeros((c, horizon, m), dtype)
        status = np.full(c, _EMPTY, np.int32)
        owner = np.full(c, -1)

        def load(slot: int, g: int) -> None:
            it[slot], xs[slot], us[slot], P[slot], alpha[slot] = 0, x0[g], us0[g], 0.0, 0.0
            status[slot], owner[slot] = _FRESH, g

        for slot, g in enumerate(share[:c]):
            load(slot, g)
        queue = min(c, len(share))
        while (owner >= 0).any():
            state = fns.advance((it, xs, us, P, alpha, status), passes)
            it, xs, us, P, alpha, status = (np.array(a) for a in state)
            done = np.flatnonzero((owner >= 0) & (status >= 0))
            for slot in done:
                g = owner[slot]
                out["xs"][g], out["us"][g], out["P"][g], out["alpha"][g] = (
                    xs[slot], us[slot], P[slot], alpha[slot],
                )  # fmt: skip
                out["iterations"][g], out["status"][g] = it[slot], status[slot]
                owner[slot] = -1
                if queue < len(share):
                    load(slot, share[queue])
                    queue += 1
                else:
                    status[slot] = _EMPTY
            with lock:
                bar.update(len(done))

    x64 = dtype == np.float64  # JAX's precision setting is per thread: carry the caller's over

    def guarded(share: np.ndarray, bar: Any) -> None:
        try:
            with jax.enable_x64(x64):
                run(share, bar)
        except BaseException as err:  # re-raised in the calling thread
            errors.append(err)

    with tqdm(total=n_games, desc="ILQGames", unit="game", disable=not progress) as bar:
        if workers == 1:
            run(shares[0], bar)
        else:
            threads = [threading.Thread(target=guarded, args=(share, bar)) for share in shares]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
            if errors:
                raise errors[0]
    # Each game's costs, once at the end, in chunks of the slots' shape (one compiled function).
    totals = []
    for start in range(0, n_games, c):
        chunk = slice(start, start + c)
        pad = c - len(out["xs"][chunk])
        xs_c, us_c = (
            np.concatenate([a, np.repeat(a[-1:], pad, 0)])
            for a in (out["xs"][chunk], out["us"][chunk])
        )
        totals.append(np.asarray(fns.totals(xs_c, us_c))[: c - pad])
    out["player_costs"] = np.concatenate(totals)
    return (
        out["xs"], out["us"], out["P"], out["alpha"], out["status"] == _CONVERGED,
        out["iterations"], out["player_costs"], out["status"],
    )  # fmt: skip


def solve(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    x0: Any,
    control_dims: Sequence[int],
    horizon: int,
    *,
    terminal_costs: Sequence[TerminalCost] | None = None,
    initial_controls: Any = None,
    slots: int = 16,
    passes: int = 1,
    progress: bool = False,
    x64: bool = False,
    workers: int | None = None,
    **options: Any,
) -> Solution:
    """Find a local feedback Nash equilibrium of an N-player dynamic game by ILQGames.

    Parameters
    ----------
    dynamics : callable
        ``dynamics(x, u, k) -> x_next`` (discrete time, ``k`` the integer step; ``u`` all players'
        controls concatenated in player order).
    costs : sequence of callables
        Player i's running cost ``g_i(x, u, k) -> scalar``, summed over ``k = 0 .. horizon - 1``.
    x0 : array_like, shape (n,) or (B, n)
        Initial state, or a batch of ``B`` initial states (solved at once; every field of the
        result gains a leading axis ``B``).
    control_dims : sequence of int
        Size of each player's control; they add up to the joint control size ``m``.
    horizon : int
        Number of steps, at least 1.
    terminal_costs : sequence of callables, optional
        Player i's terminal cost ``g_i^T(x) -> scalar`` at ``k = horizon``.
    initial_controls : array_like, shape (horizon, m) or (B, horizon, m), optional
        Controls of the first operating point (default zeros).
    slots : int
        For a batch: games in flight at once, split among the ``workers`` (one vmapped, jitted
        iteration advances a worker's games); when a game finishes, the next one of that worker's
        share takes its place, so no game waits for the slowest of its batch. On CPU about 16 in
        all is best for small games (more makes XLA's tiny-matrix kernels cache-bound).
    passes : int
        For a batch: iterations per call of the compiled function between refills.
    progress : bool
        For a batch: show a tqdm bar of finished games.
    workers : int, optional
        For a batch: threads among which the ``slots`` are split, each advancing its own games
        of a fixed share of the batch (game ``g`` goes to worker ``g % workers``) with the same
        compiled iteration; XLA runs their calls concurrently, one CPU core each. Default: one
        per CPU core, at most 2.
        A game's result does not depend on ``workers``, ``slots`` or its place in the batch
        beyond float32 rounding (see ``x64``).
    x64 : bool
        Compute in float64 (``jax.enable_x64`` for this call) instead of JAX's default float32:
        about twice the time, and results that no longer depend on rounding (in games near a
        strategy branch, float32 rounding, which differs between batch sizes, can steer the
        iteration to a different local equilibrium).
    **options
        :class:`SolverOptions`: ``max_iterations`` (100), ``tolerance`` (0.1),
        ``state_regularization`` (0), ``control_regularization`` (0), ``initial_step`` (0.75),
        ``step_decay`` (0.5), ``max_backtracking`` (10), ``trust_region`` (2.0).

    Returns
    -------
    Solution
        See :class:`Solution`; ``converged`` False with ``status``/``reason`` saying why when the
        iteration did not converge. The trajectory is always finite (non-finite trials are
        rejected by the line search).

    Raises
    ------
    ValueError
        A bad ``x0`` shape or non-finite ``x0``, ``control_dims`` that do not match the dynamics or
        ``initial_controls``, ``horizon < 1``, a wrong number of costs, or a bad option; the
        message names the parameter, its value and what was expected.

    Notes
    -----
    Iteration :math:`j` linearises the dynamics and quadraticises each player's cost about the
    operating point :math:`(x^{ref}, u^{ref})` (regularised by :math:`\\epsilon_x I` and
    :math:`\\epsilon_u I`), solves the LQ game by :func:`solve_lq_game`, and rolls out

    .. math:: u_k = u^{ref}_k - P_k (x_k - x^{ref}_k) - \\eta \\alpha_k, \\quad
              x_{k+1} = f(x_k, u_k, k), \\quad x_0 \\text{ fixed},

    with :math:`\\eta` = ``initial_step`` halved (``step_decay``) until the rollout is finite and
    :math:`\\max |x - x^{ref}| \\le` ``trust_region``. It stops when the accepted rollout moved no
    state entry by ``tolerance`` (Fridovich-Keil, Ratner, Peters, Dragan and Tomlin, "Efficient
    iterative linear-quadratic approximations for nonlinear multi-player general-sum differential
    games", ICRA 2020).
    """
    with jax.enable_x64(True) if x64 else contextlib.nullcontext():
        return _solve(
            dynamics, costs, x0, control_dims, horizon, terminal_costs, initial_controls,
            slots, passes, progress, workers, options,
        )  # fmt: skip


def _solve(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    x0: Any,
    control_dims: Sequence[int],
    horizon: int,
    terminal_costs: Sequence[TerminalCost] | None,
    initial_controls: Any,
    slots: int,
    passes: int,
    progress: bool,
    workers: int | None,
    options: dict[str, Any],
) -> Solution:
    dtype = jnp.result_type(float)
    x0_arr = np.asarray(x0, dtype=float)
    if (
        x0_arr.ndim not in (1, 2)
        or x0_arr.shape[-1] < 1
        or (x0_arr.ndim == 2 and x0_arr.shape[0] < 1)
    ):
        raise _fail(
            "x0",
            f"an array of shape {x0_arr.shape}",
            "shape (n,) for one game or (B, n) for a batch of B games",
        )
    if not np.all(np.isfinite(x0_arr)):
        where = np.argwhere(~np.isfinite(x0_arr))[0].tolist()
        raise _fail("x0", f"a non-finite value at index {where}", "finite initial states")
    batched = x0_arr.ndim == 2
    n = x0_arr.shape[-1]
    dims = _check_horizon_and_dims(horizon, control_dims)
    m = sum(dims)
    if initial_controls is None:
        us0 = np.zeros((*x0_arr.shape[:-1], horizon, m))
    else:
        us0 = np.asarray(initial_controls, dtype=float)
        if (
            us0.ndim >= 1
            and us0.shape[-1] != m
            and us0.shape[:-1] in ((horizon,), (*x0_arr.shape[:-1], horizon))
        ):
            raise _fail(
                "control_dims",
                f"{tuple(control_dims)} (adding up to {m})",
                f"sizes adding up to {us0.shape[-1]}, the control size of initial_controls",
            )
        if batched and us0.shape == (horizon, m):
            us0 = np.broadcast_to(us0, (x0_arr.shape[0], horizon, m))
        expected = (*x0_arr.shape[:-1], horizon, m)
        if us0.shape != expected:
            raise _fail("initial_controls", f"an array of shape {us0.shape}", f"shape {expected}")
        if not np.all(np.isfinite(us0)):
            raise _fail("initial_controls", "non-finite values", "finite controls")
    workers = _default_workers() if workers is None else workers
    for name, value, low in (("slots", slots, 1), ("passes", passes, 1), ("workers", workers, 1)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
            raise _fail(name, repr(value), f"an integer >= {low}")
    game = _game(dynamics, costs, terminal_costs, control_dims, horizon, n, options)
    fns = _compiled(game)
    if not batched:
        out = fns.one(jnp.asarray(x0_arr, dtype), jnp.asarray(us0, dtype))
        return Solution(*(np.asarray(a) for a in jax.device_get(out)))
    np_dtype = np.dtype(dtype)
    out = _solve_slots(
        fns, x0_arr.astype(np_dtype), us0.astype(np_dtype), int(slots), int(passes), progress,
        int(workers),
    )  # fmt: skip
    return Solution(*out)


def options_dict(**options: Any) -> dict[str, Any]:
    """The full set of solver options (defaults filled in) as a plain dict, e.g. for metadata."""
    return asdict(SolverOptions(**options))
