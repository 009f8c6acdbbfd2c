"""The solver's entry points: :func:`solve` (one game or a batch) and :func:`make_solver`.

Both check the problem once, build its jitted functions once and keep them per problem (the
functions' identities, dimensions and options), so a second call with the same function objects
reuses the compiled solver; JAX's persistent compilation cache (:mod:`~stratexplain.ilqgames.cache`)
lets a second process skip compiling.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.ilqgames.batch import (
    _advance_slots,
    _batch_sharding,
    _solve_slots,
    default_slots,
    default_workers,
)
from stratexplain.ilqgames.cache import _ensure_cache
from stratexplain.ilqgames.iteration import _solve_one
from stratexplain.ilqgames.problem import (
    Approximations,
    Array,
    Dynamics,
    Game,
    RunningCost,
    Solution,
    SolverOptions,
    TerminalCost,
    _check_approximations,
    _check_horizon_and_dims,
    _check_problem,
    approximations_of,
)
from stratexplain.ilqgames.trajectory import player_costs

__all__ = ["CompiledGame", "compiled_functions", "make_solver", "prepare_game", "solve"]


class CompiledGame(NamedTuple):
    """The jitted functions of one problem (:func:`compiled_functions`): ``one(x0, us0)`` solves
    one game, ``many`` a vmapped batch, ``advance(state, passes)`` iterates a batch of slots
    (states of :func:`~stratexplain.ilqgames.iteration.fresh_state`, vmapped), ``totals(xs,
    us)`` gives a batch's player costs."""

    one: Callable[..., tuple[Array, ...]]
    many: Callable[..., tuple[Array, ...]]
    advance: Callable[..., tuple[Array, ...]]
    totals: Callable[[Array, Array], Array]


_COMPILED: dict[Any, Any] = {}


def compiled_functions(game: Game) -> CompiledGame:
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

        found = CompiledGame(
            jax.jit(one),
            jax.jit(jax.vmap(one)),
            jax.jit(advance, static_argnums=1),
            jax.jit(totals),
        )
        _COMPILED[game] = found
    return found


def prepare_game(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    terminal_costs: Sequence[TerminalCost] | None,
    control_dims: Sequence[int],
    horizon: int,
    state_dim: int,
    options: dict[str, Any],
    approximations: Approximations | None = None,
) -> Game:
    """The checked problem of one game (:class:`~stratexplain.ilqgames.problem.Game`), enabling
    the persistent compilation cache first; ``options`` are
    :class:`~stratexplain.ilqgames.SolverOptions`' fields, ``approximations`` default to those the
    game's functions carry (:func:`approximations_of`). With :func:`compiled_functions` it gives
    the jitted functions that :func:`solve` runs, e.g. to time their parts."""
    _ensure_cache()
    opts = SolverOptions(**options)
    dtype = jnp.result_type(float)
    if approximations is None:
        approximations = approximations_of(dynamics, costs, terminal_costs)
    costs_t, terminal_t, dims, horizon = _check_problem(
        dynamics, costs, terminal_costs, control_dims, horizon, int(state_dim), dtype
    )
    approx = _check_approximations(
        approximations, int(state_dim), sum(dims), len(dims), terminal_t is not None, dtype
    )
    return Game(dynamics, costs_t, terminal_t, dims, horizon, opts, approx)


def make_solver(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    control_dims: Sequence[int],
    horizon: int,
    *,
    state_dim: int,
    terminal_costs: Sequence[TerminalCost] | None = None,
    batched: bool = False,
    approximations: Approximations | None = None,
    **options: Any,
) -> Callable[[Array, Array], tuple[Array, ...]]:
    """The jitted solver of one problem, for use inside other JAX code.

    Returns ``fn(x0, us0) -> (xs, us, P, alpha, converged, iterations, player_costs, status)``
    (the fields of :class:`~stratexplain.ilqgames.Solution`, as JAX arrays); ``batched=True`` maps
    it over a leading axis of ``x0`` and ``us0`` with ``jax.vmap`` (the whole batch then iterates
    until its slowest game is done; :func:`solve` instead refills finished games' places). Solvers
    are cached per problem (the functions' identities, dimensions and options): pass the same
    function objects to reuse a compiled solver. See :func:`solve` for the arguments.

    Examples
    --------
    >>> def dynamics(x, u, k):
    ...     return x + u
    >>> costs = [lambda x, u, k: x @ x + u @ u]
    >>> fn = make_solver(dynamics, costs, (1,), 5, state_dim=1)
    >>> fn is make_solver(dynamics, costs, (1,), 5, state_dim=1)
    True
    """
    game = prepare_game(
        dynamics, costs, terminal_costs, control_dims, horizon, state_dim, options, approximations
    )
    fns = compiled_functions(game)
    return fns.many if batched else fns.one


def solve(
    dynamics: Dynamics,
    costs: Sequence[RunningCost],
    x0: Any,
    control_dims: Sequence[int],
    horizon: int,
    *,
    terminal_costs: Sequence[TerminalCost] | None = None,
    initial_controls: Any = None,
    slots: int | None = None,
    passes: int = 1,
    progress: bool = False,
    x64: bool = False,
    workers: int | None = None,
    approximations: Approximations | None = None,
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
    slots : int, optional
        For a batch: games in flight at once, split among the ``workers`` (one vmapped, jitted
        iteration advances a worker's games); when a game finishes, the next one of that worker's
        share takes its place, so no game waits for the slowest of its batch. Default: 16 per
        worker on a CPU (measured best for small games: fewer leave XLA's fixed costs
        unamortised, more fall out of the caches), 1024 on an accelerator or several devices
        (a GPU wants wide batches).
    passes : int
        For a batch: iterations per call of the compiled function between refills.
    progress : bool
        For a batch: show a tqdm bar of finished games.
    workers : int, optional
        For a batch: threads among which the ``slots`` are split, each advancing its own games
        of a fixed share of the batch (game ``g`` goes to worker ``g % workers``) with the same
        compiled iteration; XLA runs their calls concurrently, one CPU core each. Default: one
        per CPU core, at most 2, on a single CPU device; one on an accelerator (GPU) or with
        several devices, over which the slots are then sharded (``jax.devices()``, a 1-D mesh
        of the batch axis).
        A game's result does not depend on ``workers``, ``slots`` or its place in the batch
        beyond float32 rounding (see ``x64``).
    x64 : bool
        Compute in float64 (``jax.enable_x64`` for this call) instead of JAX's default float32:
        slower, and results that no longer depend on rounding (in games near a strategy branch,
        float32 rounding, which differs between batch sizes, can steer the iteration to a
        different local equilibrium).
    approximations : Approximations, optional
        The game's linearisation and quadratisations in closed form, used instead of automatic
        differentiation (faster; the same results up to rounding). Default: those the game's
        functions carry as attributes (``dynamics.linearize``, ``costs.quadratize``,
        ``terminal_costs.quadratize``; see :func:`~stratexplain.ilqgames.approximations_of`),
        else automatic differentiation.
    **options
        :class:`~stratexplain.ilqgames.SolverOptions`: ``max_iterations`` (100), ``tolerance``
        (0.1), ``state_regularization`` (0), ``control_regularization`` (0), ``initial_step``
        (0.75), ``step_decay`` (0.5), ``max_backtracking`` (10), ``trust_region`` (2.0).

    Returns
    -------
    Solution
        See :class:`~stratexplain.ilqgames.Solution`; ``converged`` False with ``status``/``reason``
        saying why when the iteration did not converge. The trajectory is always finite (non-finite
        trials are rejected by the line search).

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
    :math:`\\epsilon_u I`), solves the LQ game by :func:`~stratexplain.ilqgames.solve_lq_game`, and
    rolls out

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
            slots, passes, progress, workers, options, approximations,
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
    approximations: Approximations | None = None,
) -> Solution:
    """:func:`solve` in the caller's precision."""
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
    workers = default_workers() if workers is None else workers
    slots = default_slots(workers) if slots is None else slots
    slots, passes, workers = (
        check_int(name, value, low=1)
        for name, value in (("slots", slots), ("passes", passes), ("workers", workers))
    )
    game = prepare_game(
        dynamics, costs, terminal_costs, control_dims, horizon, n, options, approximations
    )
    fns = compiled_functions(game)
    if not batched:
        out = fns.one(jnp.asarray(x0_arr, dtype), jnp.asarray(us0, dtype))
        return Solution(*(np.asarray(a) for a in jax.device_get(out)))
    np_dtype = np.dtype(dtype)
    out = _solve_slots(
        fns.advance, fns.totals, x0_arr.astype(np_dtype), us0.astype(np_dtype), slots, passes, progress, workers,
        _batch_sharding(),
    )  # fmt: skip
    return Solution(*out)
