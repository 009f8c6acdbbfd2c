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
and a trust region. The iteration is a ``lax.while_loop``, so a whole solve jits, and
``jax.vmap`` solves a batch of games at once (:func:`solve` with ``x0`` of shape ``(B, n)``).
Compiled solvers are kept per problem and shape, and JAX's persistent compilation cache (see
:func:`enable_compilation_cache`) lets a second process skip compilation.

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

import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

__all__ = [
    "STATUS_REASONS",
    "Solution",
    "SolverOptions",
    "enable_compilation_cache",
    "feedback_policy",
    "linearize",
    "make_solver",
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


def _fail(name: str, value: Any, expected: str) -> ValueError:
    return ValueError(f"{name}: got {value}; expected {expected}")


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
    grad = jax.vmap(jax.grad(cost, argnums=(0, 1)))(xs, us, ks)
    (hxx, hxu), (_, huu) = jax.vmap(jax.hessian(cost, argnums=(0, 1)))(xs, us, ks)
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


def feedback_policy(solution: Solution, feedforward: bool = True) -> Callable[[Array, Array], Array]:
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
        raise _fail("solution", f"a batch of {solution.batch_size} solutions", "one game's solution (use .game(i))")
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
def _ilqgames(
    dynamics: Dynamics,
    costs: tuple[RunningCost, ...],
    terminal_costs: tuple[TerminalCost, ...] | None,
    control_dims: tuple[int, ...],
    horizon: int,
    options: SolverOptions,
    x0: Array,
    us0: Array,
) -> tuple[Array, ...]:
    """One game, pure JAX: returns the fields of :class:`Solution` as arrays."""
    n, m = x0.shape[0], us0.shape[1]
    ks = jnp.arange(horizon)
    owner = jnp.asarray(_owner_mask(control_dims), dtype=x0.dtype)
    reg_x = options.state_regularization * jnp.eye(n, dtype=x0.dtype)
    # Control regularisation on each player's own-control block R_ii only.
    reg_u = options.control_regularization * jnp.einsum("im,ik->imk", owner, owner)
    reg_u = reg_u * jnp.eye(m, dtype=x0.dtype)

    def lq_about(xs: Array, us: Array) -> tuple[Array, Array]:
        A, B = linearize(dynamics, xs[:-1], us, ks)
        quads = [quadratize(g, xs[:-1], us, ks) for g in costs]
        Q, N, R, grad_x, grad_u = (jnp.stack(parts) for parts in zip(*quads, strict=True))
        Q = Q + reg_x
        R = R + reg_u[:, None]
        if terminal_costs is None:
            QT = jnp.zeros((len(costs), n, n), x0.dtype)
            lT = jnp.zeros((len(costs), n), x0.dtype)
        else:
            QT = jnp.stack([jax.hessian(gT)(xs[-1]) for gT in terminal_costs])
            lT = jnp.stack([jax.grad(gT)(xs[-1]) for gT in terminal_costs])
        QT = QT + reg_x
        return solve_lq_game(A, B, Q, N, R, grad_x, grad_u, QT, lT, control_dims)

    def trial(xs: Array, us: Array, P: Array, alpha: Array, step: Array) -> tuple[Array, Array]:
        def policy(x: Array, k: Array) -> Array:
            return us[k] - P[k] @ (x - xs[k]) - step * alpha[k]

        return rollout(dynamics, x0, policy, horizon)

    def acceptable(xs_new: Array, xs: Array) -> Array:
        finite = jnp.all(jnp.isfinite(xs_new))
        return finite & (jnp.max(jnp.abs(xs_new - xs)) <= options.trust_region)

    def line_search(xs: Array, us: Array, P: Array, alpha: Array) -> tuple[Array, Array, Array]:
        step0 = jnp.asarray(options.initial_step, x0.dtype)
        xs_new, us_new = trial(xs, us, P, alpha, step0)

        def cond(c):
            j, _, xn, _ = c
            return (j < options.max_backtracking) & ~acceptable(xn, xs)

        def body(c):
            j, step, _, _ = c
            step = step * options.step_decay
            xn, un = trial(xs, us, P, alpha, step)
            return j + 1, step, xn, un

        _, _, xs_new, us_new = lax.while_loop(cond, body, (0, step0, xs_new, us_new))
        return xs_new, us_new, acceptable(xs_new, xs)

    xs, us = rollout(dynamics, x0, lambda x, k: us0[k], horizon)
    P, alpha = lq_about(xs, us)
    lq_finite = jnp.all(jnp.isfinite(P)) & jnp.all(jnp.isfinite(alpha))
    status0 = jnp.where(
        jnp.all(jnp.isfinite(xs)) & jnp.all(jnp.isfinite(us0)),
        jnp.where(lq_finite, _RUNNING, _NONFINITE),
        _LINESEARCH_FAILED,
    ).astype(jnp.int32)

    def cond(c):
        return c[-1] == _RUNNING

    def body(c):
        it, xs, us, P, alpha, _ = c
        xs_new, us_new, ok = line_search(xs, us, P, alpha)
        change = jnp.max(jnp.abs(xs_new - xs))
        xs_acc = jnp.where(ok, xs_new, xs)
        us_acc = jnp.where(ok, us_new, us)
        P_new, alpha_new = lq_about(xs_acc, us_acc)
        finite = jnp.all(jnp.isfinite(P_new)) & jnp.all(jnp.isfinite(alpha_new))
        it = it + 1
        status = jnp.where(
            ~ok,
            _LINESEARCH_FAILED,
            jnp.where(
                ~finite,
                _NONFINITE,
                jnp.where(
                    change < options.tolerance,
                    _CONVERGED,
                    jnp.where(it >= options.max_iterations, _MAX_ITERATIONS, _RUNNING),
                ),
            ),
        ).astype(jnp.int32)
        keep = ok & finite
        P_out = jnp.where(keep, P_new, P)
        alpha_out = jnp.where(keep, alpha_new, alpha)
        return it, xs_acc, us_acc, P_out, alpha_out, status

    it, xs, us, P, alpha, status = lax.while_loop(
        cond, body, (jnp.asarray(0, jnp.int32), xs, us, P, alpha, status0)
    )
    totals = player_costs(costs, terminal_costs, xs, us)
    return xs, us, P, alpha, status == _CONVERGED, it, totals, status


# ---------------------------------------------------------------------------------------- caching
_COMPILED: dict[tuple, Callable[[Array, Array], tuple[Array, ...]]] = {}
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
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise _fail("horizon", repr(horizon), "an integer number of steps >= 1")
    try:
        dims = tuple(int(d) for d in control_dims)
    except TypeError:
        raise _fail("control_dims", repr(control_dims), "a sequence of positive integers, one per player") from None
    if not dims or any(d < 1 for d in dims) or any(
        isinstance(d, bool) or float(d) != int(d) for d in control_dims
    ):
        raise _fail("control_dims", repr(control_dims), "a non-empty sequence of positive integers, one per player")
    if isinstance(costs, dict) or not isinstance(costs, Sequence) or not all(callable(g) for g in costs):
        raise _fail("costs", repr(costs), "a sequence of functions g_i(x, u, k) -> scalar, one per player")
    costs = tuple(costs)
    if len(costs) != len(dims):
        raise _fail("costs", f"{len(costs)} cost functions", f"one per player ({len(dims)}, the length of control_dims)")
    if terminal_costs is not None:
        if not isinstance(terminal_costs, Sequence) or not all(callable(g) for g in terminal_costs):
            raise _fail("terminal_costs", repr(terminal_costs), "None or a sequence of functions g_i(x) -> scalar")
        terminal_costs = tuple(terminal_costs)
        if len(terminal_costs) != len(dims):
            raise _fail("terminal_costs", f"{len(terminal_costs)} functions", f"one per player ({len(dims)})")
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
    for name, fns, args in (("costs", costs, (x_spec, u_spec, k_spec)), ("terminal_costs", terminal_costs or (), (x_spec,))):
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
                raise _fail(f"{name}[{i}]", f"a value of shape {getattr(value, 'shape', None)}", "a scalar")
    return costs, terminal_costs, dims, int(horizon)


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
    """The jitted solver of one problem: ``fn(x0, us0) -> (xs, us, P, alpha, converged, iterations, player_costs, status)``.

    ``batched=True`` maps it over a leading axis of ``x0`` and ``us0``. Solvers are cached per
    problem (the functions' identities, dimensions and options); pass the same function objects to
    reuse a compiled solver. See :func:`solve` for the arguments.
    """
    _ensure_cache()
    opts = SolverOptions(**options)
    dtype = jnp.result_type(float)
    costs_t, terminal_t, dims, horizon = _check_problem(
        dynamics, costs, terminal_costs, control_dims, horizon, int(state_dim), dtype
    )
    key = (dynamics, costs_t, terminal_t, dims, horizon, opts, bool(batched), int(state_dim))
    fn = _COMPILED.get(key)
    if fn is None:

        def single(x0: Array, us0: Array) -> tuple[Array, ...]:
            return _ilqgames(dynamics, costs_t, terminal_t, dims, horizon, opts, x0, us0)

        fn = jax.jit(jax.vmap(single) if batched else single)
        _COMPILED[key] = fn
    return fn


def solve(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    x0: Any,
    control_dims: Sequence[int],
    horizon: int,
    *,
    terminal_costs: Sequence[TerminalCost] | None = None,
    initial_controls: Any = None,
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
    dtype = jnp.result_type(float)
    x0_arr = np.asarray(x0, dtype=float)
    if x0_arr.ndim not in (1, 2) or x0_arr.shape[-1] < 1 or (x0_arr.ndim == 2 and x0_arr.shape[0] < 1):
        raise _fail("x0", f"an array of shape {x0_arr.shape}", "shape (n,) for one game or (B, n) for a batch of B games")
    if not np.all(np.isfinite(x0_arr)):
        where = np.argwhere(~np.isfinite(x0_arr))[0].tolist()
        raise _fail("x0", f"a non-finite value at index {where}", "finite initial states")
    batched = x0_arr.ndim == 2
    n = x0_arr.shape[-1]
    if isinstance(horizon, bool) or not isinstance(horizon, int | np.integer) or horizon < 1:
        raise _fail("horizon", repr(horizon), "an integer number of steps >= 1")
    try:
        dims = tuple(int(d) for d in control_dims)
    except TypeError:
        raise _fail("control_dims", repr(control_dims), "a sequence of positive integers, one per player") from None
    m = sum(dims)
    if initial_controls is None:
        us0 = np.zeros((*x0_arr.shape[:-1], horizon, m))
    else:
        us0 = np.asarray(initial_controls, dtype=float)
        if us0.ndim >= 1 and us0.shape[-1] != m and us0.shape[:-1] in ((horizon,), (*x0_arr.shape[:-1], horizon)):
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
    fn = make_solver(
        dynamics, costs, control_dims, horizon, state_dim=n, terminal_costs=terminal_costs,
        batched=batched, **options,
    )  # fmt: skip
    out = fn(jnp.asarray(x0_arr, dtype), jnp.asarray(us0, dtype))
    return Solution(*(np.asarray(a) for a in jax.device_get(out)))


def options_dict(**options: Any) -> dict[str, Any]:
    """The full set of solver options (defaults filled in) as a plain dict, e.g. for metadata."""
    return asdict(SolverOptions(**options))
