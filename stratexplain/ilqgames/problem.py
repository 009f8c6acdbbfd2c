"""The ILQGames problem: its function types, the solver's options, its solution, the input checks.

A game is given by pure functions over ``(x, u, k)``: the dynamics ``dynamics(x, u, k) -> x_next``
(``u`` all players' controls concatenated in player order) and one running cost per player
``g_i(x, u, k) -> scalar``, optionally one terminal cost per player ``g_i^T(x) -> scalar``. A game
may also give its local approximations in closed form (:class:`Approximations`), used instead of
automatic differentiation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail

__all__ = [
    "Game",
    "STATUS_REASONS",
    "Approximations",
    "Array",
    "Dynamics",
    "PlayerCosts",
    "RunningCost",
    "Solution",
    "SolverOptions",
    "TerminalCost",
    "options_dict",
]

Array = jax.Array
Dynamics = Callable[[Array, Array, Array], Array]
RunningCost = Callable[[Array, Array, Array], Array]
TerminalCost = Callable[[Array], Array]
Linearize = Callable[[Array, Array, Array], tuple[Array, Array]]
Quadratize = Callable[[Array, Array, Array], tuple[Array, ...]]
QuadratizeTerminal = Callable[[Array], tuple[Array, Array]]

#: Solver outcome codes (``Solution.status``) and their meaning.
STATUS_REASONS: dict[int, str] = {
    0: "converged",
    1: "maximum number of iterations reached",
    2: "line search failed: no step met the trust region with a finite rollout",
    3: "the LQ game about the current operating point had a non-finite solution",
}
_RUNNING = -1
_CONVERGED, _MAX_ITERATIONS, _LINESEARCH_FAILED, _NONFINITE = 0, 1, 2, 3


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

    Examples
    --------
    >>> SolverOptions(max_iterations=50).max_iterations
    50
    >>> SolverOptions(max_backtracking=-1)
    Traceback (most recent call last):
    ...
    ValueError: max_backtracking: got -1; expected an integer >= 0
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
        def number(name: str, ok: Callable[[float], bool], expected: str) -> None:
            value = getattr(self, name)
            try:
                as_float = float(value)
            except (TypeError, ValueError):
                raise _fail(name, repr(value), expected) from None
            if isinstance(value, bool) or np.isnan(as_float) or not ok(as_float):
                raise _fail(name, repr(value), expected)
            object.__setattr__(self, name, as_float)

        for name, low in (("max_iterations", 1), ("max_backtracking", 0)):
            object.__setattr__(self, name, check_int(name, getattr(self, name), low=low))
        number("tolerance", lambda v: 0 < v < np.inf, "a positive finite number")
        number("state_regularization", lambda v: 0 <= v < np.inf, "a finite number >= 0")
        number("control_regularization", lambda v: 0 <= v < np.inf, "a finite number >= 0")
        number("initial_step", lambda v: 0 < v <= 1, "a step size in (0, 1]")
        number("step_decay", lambda v: 0 < v < 1, "a factor in (0, 1)")
        number("trust_region", lambda v: v > 0, "a positive number (inf for none)")


def options_dict(**options: Any) -> dict[str, Any]:
    """The full set of solver options (defaults filled in) as a plain dict, e.g. for metadata.

    Examples
    --------
    >>> options_dict(tolerance=0.01)["tolerance"], options_dict()["max_iterations"]
    (0.01, 100)
    """
    return asdict(SolverOptions(**options))


class Solution(NamedTuple):
    """A local feedback Nash equilibrium found by :func:`~stratexplain.ilqgames.solve`.

    The arrays are numpy; for a batch, every field has a leading axis ``B``.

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
        check_int(
            "index",
            index,
            low=-self.batch_size,
            high=self.batch_size - 1,
            what="an index into the batch",
        )
        return Solution(*(np.asarray(f)[index] for f in self))


class Approximations(NamedTuple):
    """A game's local approximations in closed form, each replacing automatic differentiation.

    Each is optional (``None``: ``jax.jacfwd`` / ``jax.hessian`` of the game's functions) and
    must equal the derivatives of the game's own functions: the solver's results then agree
    with the automatic ones up to rounding. A task gives them for the speed of its game (fewer,
    larger operations than differentiating term by term); :func:`approximations_of` finds them
    on the game's functions.

    Attributes
    ----------
    linearize : callable, optional
        ``linearize(xs, us, ks) -> (A, B)`` over a trajectory: ``xs`` (T, n), ``us`` (T, m),
        ``ks`` (T,) to :math:`A_k = \\partial f / \\partial x` (T, n, n) and
        :math:`B_k = \\partial f / \\partial u` (T, n, m), as
        :func:`~stratexplain.ilqgames.linearize`.
    quadratize : callable, optional
        ``quadratize(xs, us, ks) -> (Q, N, R, l, r)``: every player's running cost to second
        order, shapes (N, T, n, n), (N, T, n, m), (N, T, m, m), (N, T, n), (N, T, m) (the
        player axis first; each player's part as :func:`~stratexplain.ilqgames.quadratize`).
        ``N`` may be ``None`` when no cost couples state and control: the LQ solve then skips
        those terms.
    quadratize_terminal : callable, optional
        ``quadratize_terminal(x) -> (QT, lT)``: every player's terminal cost Hessian (N, n, n)
        and gradient (N, n) at the last state.
    """

    linearize: Linearize | None = None
    quadratize: Quadratize | None = None
    quadratize_terminal: QuadratizeTerminal | None = None


class PlayerCosts(tuple):
    """The players' cost functions (a tuple), carrying their quadratisation in closed form.

    A task's running or terminal costs as a tuple with a ``quadratize`` attribute (see
    :class:`Approximations`), found by :func:`approximations_of`, so every caller of the solver
    with these costs gets the closed form.

    Examples
    --------
    >>> costs = PlayerCosts([lambda x, u, k: x @ x], quadratize=None)
    >>> len(costs), costs.quadratize is None, costs == tuple(costs)
    (1, True, True)
    """

    quadratize: Callable[..., tuple[Array, ...]] | None

    def __new__(
        cls, costs: Sequence[Callable], quadratize: Callable[..., tuple[Array, ...]] | None = None
    ) -> PlayerCosts:
        self = super().__new__(cls, costs)
        self.quadratize = quadratize
        return self


def approximations_of(dynamics: Any, costs: Any, terminal_costs: Any) -> Approximations:
    """The closed-form approximations a game's functions carry as attributes.

    ``dynamics.linearize``, ``costs.quadratize`` (on the sequence of running costs) and
    ``terminal_costs.quadratize``, each where present (see :class:`Approximations`).

    Examples
    --------
    >>> approximations_of(lambda x, u, k: x, [], None)
    Approximations(linearize=None, quadratize=None, quadratize_terminal=None)
    """
    return Approximations(
        getattr(dynamics, "linearize", None),
        getattr(costs, "quadratize", None),
        getattr(terminal_costs, "quadratize", None),
    )


class Game(NamedTuple):
    """The ILQGames problem of one game, closed over by the jitted pieces."""

    dynamics: Dynamics
    costs: tuple[RunningCost, ...]
    terminal_costs: tuple[TerminalCost, ...] | None
    control_dims: tuple[int, ...]
    horizon: int
    options: SolverOptions
    approximations: Approximations = Approximations()


def _check_horizon_and_dims(horizon: Any, control_dims: Any) -> tuple[int, ...]:
    """Check the horizon and the players' control sizes; return the sizes as ints."""
    check_int("horizon", horizon, low=1, what="an integer number of steps")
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
    """Check a problem's functions and sizes, evaluating each function once on abstract shapes.

    Returns
    -------
    costs, terminal_costs, control_dims, horizon
        As tuples and ints, for :class:`Game`.
    """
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


def _check_approximations(
    approximations: Any, n: int, m: int, players: int, terminal: bool, dtype: Any
) -> Approximations:
    """Check a game's closed-form approximations on abstract shapes; return them."""
    if approximations is None:
        return Approximations()
    if not isinstance(approximations, Approximations):
        raise _fail("approximations", repr(approximations), "None or an ilqgames.Approximations")
    T = 2
    xs, us = jax.ShapeDtypeStruct((T, n), dtype), jax.ShapeDtypeStruct((T, m), dtype)
    ks = jax.ShapeDtypeStruct((T,), jnp.int32)
    N = players
    checks = (
        ("linearize", (xs, us, ks), [(T, n, n), (T, n, m)]),
        ("quadratize", (xs, us, ks), [(N, T, n, n), (N, T, n, m), (N, T, m, m), (N, T, n), (N, T, m)]),
        ("quadratize_terminal", (jax.ShapeDtypeStruct((n,), dtype),), [(N, n, n), (N, n)]),
    )  # fmt: skip
    for name, args, expected in checks:
        fn = getattr(approximations, name)
        if fn is None:
            continue
        if name == "quadratize_terminal" and not terminal:
            raise _fail(
                "approximations.quadratize_terminal", "a function", "None without terminal_costs"
            )
        try:
            out = jax.eval_shape(fn, *args)
            shapes = [None if o is None else tuple(o.shape) for o in out]
        except Exception as err:  # the user's function failed on these shapes
            raise _fail(
                f"approximations.{name}",
                f"a function that failed on shapes {[a.shape for a in args]}",
                f"outputs of shapes {expected} ({type(err).__name__}: {err})",
            ) from None
        if name == "quadratize" and len(shapes) == 5 and shapes[1] is None:
            expected = [e if i != 1 else None for i, e in enumerate(expected)]  # no cross terms
        if shapes != [None if e is None else tuple(e) for e in expected]:
            raise _fail(
                f"approximations.{name}", f"outputs of shapes {shapes}", f"shapes {expected}"
            )
    return approximations
