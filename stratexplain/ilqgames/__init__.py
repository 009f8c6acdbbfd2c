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
(:func:`make_solver`). A game may give these approximations in closed form instead
(:class:`Approximations`). A batch (:func:`solve` with ``x0`` of shape ``(B, n)``) advances a fixed
number of games at once with one vmapped, jitted iteration, and a finished game's place is taken by
the next game of the batch, so no game waits for the slowest one, and one compiled function serves
every batch of at least ``slots`` games.
Compiled solvers are kept per problem and shape, and JAX's persistent compilation cache (see
:func:`enable_compilation_cache`) lets a second process skip compilation. The slots are split among
``workers`` threads (default one per CPU core, at most 2), each advancing a fixed share of the
batch with the same compiled function; XLA runs their calls concurrently.

The modules: :mod:`~stratexplain.ilqgames.problem` (function types, :class:`SolverOptions`,
:class:`Solution`, input checks), :mod:`~stratexplain.ilqgames.approx` (linearise, quadratise),
:mod:`~stratexplain.ilqgames.lq` (the LQ game), :mod:`~stratexplain.ilqgames.trajectory`
(rollouts, the feedback policy, player costs), :mod:`~stratexplain.ilqgames.iteration` (one
iteration with its line search, one whole solve), :mod:`~stratexplain.ilqgames.batch` (slots and
worker threads), :mod:`~stratexplain.ilqgames.cache` (the persistent compilation cache) and
:mod:`~stratexplain.ilqgames.solver` (:func:`solve`, :func:`make_solver`).
``python -m analysis.benchmarks.ilqgames`` measures the solver's speed.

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

from stratexplain.ilqgames.approx import linearize, quadratize
from stratexplain.ilqgames.batch import default_slots, default_workers
from stratexplain.ilqgames.cache import CACHE_ENV as CACHE_ENV
from stratexplain.ilqgames.cache import enable_compilation_cache
from stratexplain.ilqgames.iteration import fresh_state, iterate, lq_about
from stratexplain.ilqgames.lq import solve_lq_game
from stratexplain.ilqgames.problem import (
    STATUS_REASONS,
    Approximations,
    Game,
    PlayerCosts,
    Solution,
    SolverOptions,
    approximations_of,
    options_dict,
)
from stratexplain.ilqgames.problem import Array as Array
from stratexplain.ilqgames.problem import Dynamics as Dynamics
from stratexplain.ilqgames.problem import RunningCost as RunningCost
from stratexplain.ilqgames.problem import TerminalCost as TerminalCost
from stratexplain.ilqgames.solver import (
    CompiledGame,
    compiled_functions,
    make_solver,
    prepare_game,
    solve,
)
from stratexplain.ilqgames.trajectory import feedback_policy, player_costs, rollout

__all__ = [
    "STATUS_REASONS",
    "Approximations",
    "CompiledGame",
    "Game",
    "compiled_functions",
    "default_slots",
    "default_workers",
    "fresh_state",
    "iterate",
    "lq_about",
    "prepare_game",
    "PlayerCosts",
    "Solution",
    "SolverOptions",
    "approximations_of",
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
