"""The social navigation game (paper Sec. VII): three unicycle agents cross paths to their goals.

Each agent ``i`` has the state :math:`s_i = (p_x, p_y, v, \\psi)` and the control
:math:`a_i = (\\dot v, \\dot\\psi)`; the joint state stacks the three agents in order, the joint
control likewise. Two games share the time grid, the starts and the goal positions: the states
:math:`x_0, \\ldots, x_{99}` at :math:`t_k = 0.1\\,k` s, 99 controls between them, each step two RK4
substeps of 0.05 s, every player's cost summed over those states and controls.

* :data:`ILQGAMES_JL` (:data:`NOMINAL`, the paper's game): iLQGames.jl's three-player unicycle game
  (``NPlayerUnicycleCost``), with soft bounds on the controls, a proximity radius of 2 m, a goal
  cost on position and heading, the Euler linearisation and the solver defaults of that package.
* :data:`CPP_EXAMPLE` (the benchmark game): the 3-player unicycle example of the ILQGames C++
  reference code, which we can build and time here.

See ``docs/social-navigation.md`` for the facts of both and where they come from.

Examples
--------
>>> NOMINAL.x0.shape, NOMINAL.horizon, NOMINAL.steps, NOMINAL.duration, STATE_COLUMNS[:4]
((12,), 100, 99, 10.0, ('1.px', '1.py', '1.v', '1.psi'))
>>> NOMINAL.goal_steps().tolist(), NOMINAL is SCENARIOS["ilqgames_jl"], CPP_EXAMPLE.proximity
([99], True, 1.2)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from stratexplain._validation import check_choice, check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.ilqgames import PlayerCosts

__all__ = [
    "AGENTS",
    "CONTROL_DIM",
    "CONTROL_DIMS",
    "CPP_EXAMPLE",
    "FEATURES",
    "GAMES",
    "ILQGAMES_JL",
    "JL_RELEASE_SOLVER",
    "NOMINAL",
    "SCENARIOS",
    "N_AGENTS",
    "STATE_COLUMNS",
    "STATE_DIM",
    "Scenario",
    "euler_linearization",
    "game_functions",
    "scenario_of",
    "state_quadratization",
    "unicycle_dynamics",
    "unicycle_linearization",
]

AGENTS: tuple[str, ...] = ("1", "2", "3")
FEATURES: tuple[str, ...] = ("px", "py", "v", "psi")
STATE_COLUMNS: tuple[str, ...] = tuple(f"{a}.{f}" for a in AGENTS for f in FEATURES)
N_AGENTS = len(AGENTS)
STATE_DIM = len(FEATURES)  # per agent
CONTROL_DIM = 2  # per agent
CONTROL_DIMS: tuple[int, ...] = (CONTROL_DIM,) * N_AGENTS


@dataclass(frozen=True)
class Scenario:
    """The game's constants: starts, goals, time grid and cost weights (hashable).

    Every cost term is :math:`\\tfrac12 w\\,(\\text{deviation})^2`.

    Attributes
    ----------
    starts : tuple of (px, py, v, psi) per agent
    goals : tuple of (gx, gy) per agent
    dt : float
        Time step (s) between two states.
    horizon : int
        Number of states :math:`x_0, \\ldots, x_{horizon - 1}` at :math:`t_k = k\\,dt` (the
        reference's number of time steps: 100, a time horizon :math:`T = dt \\cdot horizon` of
        10 s whose last state is at 9.9 s); :attr:`steps` ``= horizon - 1`` controls between them.
    rk4_substeps : int
        RK4 substeps of ``dt / rk4_substeps`` per step (the reference's 2).
    w_control : float
        Each of the agent's own controls toward 0.
    w_speed : float
        Its speed toward 0.
    w_speed_bounds, speed_bounds : float, (float, float)
        Its speed below the lower or above the upper bound (one-sided).
    w_proximity, proximity : float, float
        Its distance to each other agent below ``proximity`` (m, one-sided).
    w_goal, goal_window : float, float
        Its x and y toward its goal, only at the states with :math:`t_k \\ge T -` ``goal_window``
        (s): on the reference's grid, :math:`x_{99}` alone.
    goal_headings, w_goal_heading : tuple of float or None, float
        Its heading toward ``goal_headings[i]`` (rad, not wrapped), in the goal's window; none
        when ``goal_headings`` is None.
    acceleration_bounds, turn_rate_bounds, w_control_bounds : (float, float) or None, float
        Its own acceleration and turn rate outside the bounds (one-sided each side); none when
        the bounds are None.
    linearization : {"exact", "euler"}
        The solver's Jacobians of a step: ``"exact"``, those of the RK4 step itself (the C++
        reference's); ``"euler"``, those of an explicit Euler step,
        :math:`I + dt\\,\\partial f/\\partial x` and :math:`dt\\,\\partial f/\\partial u`
        (iLQGames.jl's ``linearize_discrete`` of ``Unicycle4D``), while the rollout stays RK4.
    solver : tuple of (str, value) pairs
        The solver settings this game is solved with by default (:attr:`solver_options`).
    name : str
        The game's name (``"cpp_example"``, ``"ilqgames_jl"`` or one's own).

    Every state term is charged at each of the ``horizon`` states, :math:`x_0` included (a
    constant, counted as the reference counts it), every control term at each of the ``steps``
    controls.

    Examples
    --------
    >>> Scenario(horizon=50).duration, Scenario(horizon=50).steps
    (5.0, 49)
    >>> Scenario(horizon=1)
    Traceback (most recent call last):
    ...
    ValueError: horizon: got 1; expected an integer number of states >= 2
    """

    starts: tuple[tuple[float, float, float, float], ...] = (
        (-3.0, 0.0, 0.05, 0.0),
        (-0.1, 3.0, 0.1, -math.pi / 2),
        (0.1, -3.0, 0.1, math.pi / 2),
    )
    goals: tuple[tuple[float, float], ...] = ((3.0, 0.0), (-0.1, -3.0), (0.1, 3.0))
    dt: float = 0.1
    horizon: int = 100
    rk4_substeps: int = 2
    w_control: float = 10.0
    w_speed: float = 30.0
    w_speed_bounds: float = 50.0
    speed_bounds: tuple[float, float] = (-0.05, 2.0)
    w_proximity: float = 50.0
    proximity: float = 1.2
    w_goal: float = 300.0
    goal_window: float = 0.15
    goal_headings: tuple[float, ...] | None = None
    w_goal_heading: float = 0.0
    acceleration_bounds: tuple[float, float] | None = None
    turn_rate_bounds: tuple[float, float] | None = None
    w_control_bounds: float = 0.0
    linearization: str = "exact"
    solver: tuple[tuple[str, Any], ...] = ()
    name: str = "cpp_example"

    def __post_init__(self) -> None:
        if len(self.starts) != N_AGENTS or any(len(s) != STATE_DIM for s in self.starts):
            raise _fail("starts", self.starts, "three (px, py, v, psi) tuples")
        if len(self.goals) != N_AGENTS or any(len(g) != 2 for g in self.goals):
            raise _fail("goals", self.goals, "three (gx, gy) tuples")
        check_number("dt", self.dt, low=0, low_open=True)
        horizon = check_int("horizon", self.horizon, low=2, what="an integer number of states")
        object.__setattr__(self, "horizon", horizon)
        substeps = check_int(
            "rk4_substeps", self.rk4_substeps, low=1, what="an integer number of substeps"
        )
        object.__setattr__(self, "rk4_substeps", substeps)
        check_number("goal_window", self.goal_window, low=0)
        if self.goal_headings is not None and len(self.goal_headings) != N_AGENTS:
            raise _fail("goal_headings", self.goal_headings, "None or three headings (rad)")
        for name in ("acceleration_bounds", "turn_rate_bounds", "speed_bounds"):
            bounds = getattr(self, name)
            if bounds is not None and (len(bounds) != 2 or not bounds[0] < bounds[1]):
                raise _fail(name, bounds, "None or a pair (low, high) with low < high")
        for name in ("w_goal_heading", "w_control_bounds"):
            check_number(name, getattr(self, name), low=0)
        check_choice("linearization", self.linearization, ("exact", "euler"))
        if not all(isinstance(p, tuple) and len(p) == 2 for p in self.solver):
            raise _fail("solver", self.solver, "a tuple of (option, value) pairs")

    @property
    def x0(self) -> np.ndarray:
        """The nominal joint initial state, shape (12,)."""
        return np.asarray(self.starts, dtype=float).reshape(-1)

    @property
    def solver_options(self) -> dict[str, Any]:
        """The solver settings of this game (:class:`~stratexplain.ilqgames.SolverOptions`)."""
        return dict(self.solver)

    @property
    def goal_array(self) -> np.ndarray:
        """Goals, shape (3, 2)."""
        return np.asarray(self.goals, dtype=float)

    @property
    def duration(self) -> float:
        """The time horizon :math:`T = dt \\cdot horizon` (s); the last state is at ``T - dt``."""
        return self.dt * self.horizon

    @property
    def steps(self) -> int:
        """Number of controls (the solver's horizon), ``horizon - 1``."""
        return self.horizon - 1

    @property
    def times(self) -> np.ndarray:
        """The times :math:`t_k = k\\,dt` of the states, shape (horizon,)."""
        return self.dt * np.arange(self.horizon)

    def goal_active(self, k: Any) -> Any:
        """Whether the goal term acts at state ``k``: :math:`k\\,dt \\ge T -` ``goal_window``.

        Works on ints, numpy and JAX arrays (compared with a tolerance of 1e-6 s).
        """
        return k * self.dt >= self.duration - self.goal_window - 1e-6

    def goal_steps(self) -> np.ndarray:
        """The states ``k`` (of ``0..horizon - 1``) at which the goal cost is active."""
        k = np.arange(self.horizon)
        return k[self.goal_active(k)]


#: The C++ ILQGames reference's solver settings (DESIGN.md, "Social navigation").
_CPP_SOLVER: tuple[tuple[str, Any], ...] = (
    ("max_iterations", 100),
    ("tolerance", 0.1),
    ("state_regularization", 5.0),
    ("control_regularization", 5.0),
    ("initial_step", 0.75),
    ("step_decay", 0.5),
    ("max_backtracking", 10),
    ("trust_region", 2.0),
)

#: iLQGames.jl's ``iLQSolver`` defaults at the commit of its three-player timing scenario
#: (7dd2743, ``timing/time_3p_unicycle.jl``, ``src/ilq_solver.jl``): regularisation 5 on the
#: state and control Hessians, the feedforward term first scaled by 0.75 then halved, at most 20
#: trials (the first and 19 backtrackings), 200 iterations, converged below 0.1, a trial aborted
#: when a state entry leaves the last operating point by more than 2. The released package
#: (v0.2.8) drops the regularisation (:data:`JL_RELEASE_SOLVER`); on this game that does not
#: converge (see ``docs/social-navigation.md``).
_JL_SOLVER: tuple[tuple[str, Any], ...] = (
    ("max_iterations", 200),
    ("tolerance", 0.1),
    ("state_regularization", 5.0),
    ("control_regularization", 5.0),
    ("initial_step", 0.75),
    ("step_decay", 0.5),
    ("max_backtracking", 19),
    ("trust_region", 2.0),
)

#: iLQGames.jl v0.2.8's ``iLQSolver`` defaults: no regularisation, the feedforward term first
#: scaled by 0.5 then halved, 20 trials, 200 iterations, converged below ``0.5 / 10``, a trial
#: aborted beyond ``30 * 0.05``. For comparison (pass them as solver options).
JL_RELEASE_SOLVER: dict[str, Any] = {
    "max_iterations": 200,
    "tolerance": 0.05,
    "state_regularization": 0.0,
    "control_regularization": 0.0,
    "initial_step": 0.5,
    "step_decay": 0.5,
    "max_backtracking": 19,
    "trust_region": 1.5,
}

#: The benchmark game: the 3-player unicycle example of the ILQGames C++ reference code.
CPP_EXAMPLE = Scenario(solver=_CPP_SOLVER, name="cpp_example")

#: The paper's game: iLQGames.jl's three-player unicycle game (``NPlayerUnicycleCost`` defaults
#: of ``src/n_player_unicycle_game.jl``, the scenario of ``timing/time_3p_unicycle.jl``). Its
#: soft bounds and proximity cost are ``w * gap**2`` with w = 50 there, i.e. ``0.5 * 100 *
#: gap**2`` in this class's convention; its quadratic costs are ``0.5 x' Q x`` as here. Its goal
#: states (3, 0, 0, 0.05), (-0.1, -3, 0, 0.1), (0.1, 3, 0, 0.1) in (px, py, heading, v) weigh x,
#: y and heading by 300 and the speed by 0.
ILQGAMES_JL = Scenario(
    proximity=2.0,
    w_proximity=100.0,
    w_speed_bounds=100.0,
    goal_headings=(0.0, 0.0, 0.0),
    w_goal_heading=300.0,
    acceleration_bounds=(-9.81, 9.81),
    turn_rate_bounds=(-math.radians(10.0), math.radians(10.0)),
    w_control_bounds=100.0,
    linearization="euler",
    solver=_JL_SOLVER,
    name="ilqgames_jl",
)

#: The games by name.
SCENARIOS: dict[str, Scenario] = {"ilqgames_jl": ILQGAMES_JL, "cpp_example": CPP_EXAMPLE}

#: The games' names, the paper's first.
GAMES: tuple[str, ...] = tuple(SCENARIOS)

#: The nominal scenario: the paper's game.
NOMINAL = ILQGAMES_JL


def scenario_of(game: str | Scenario) -> Scenario:
    """The scenario of a game name of :data:`SCENARIOS` (a :class:`Scenario` is returned as is).

    Examples
    --------
    >>> scenario_of("cpp_example") is CPP_EXAMPLE
    True
    >>> scenario_of("julia")
    Traceback (most recent call last):
    ...
    ValueError: game: got 'julia'; expected one of ['ilqgames_jl', 'cpp_example']
    """
    if isinstance(game, Scenario):
        return game
    if not isinstance(game, str):
        raise TypeError(f"game: got {game!r}; expected a game name or a Scenario")
    return SCENARIOS[check_choice("game", game, GAMES)]


# ---------------------------------------------------------------------------------------- dynamics
def _simpson_nodes(dt: float, substeps: int) -> tuple[np.ndarray, np.ndarray]:
    """Times in ``[0, dt]`` and weights of ``substeps`` RK4 substeps of the unicycle, in closed
    form (see :func:`unicycle_dynamics`)."""
    h = dt / substeps
    times = np.linspace(0.0, dt, 2 * substeps + 1)
    weights = np.zeros(2 * substeps + 1)
    for j in range(substeps):
        weights[2 * j : 2 * j + 3] += h / 6.0 * np.array([1.0, 4.0, 1.0])
    return times, weights


def _agents_along_step(
    x: jax.Array, u: jax.Array, dt: float, substeps: int
) -> tuple[jax.Array, ...]:
    """Every agent's speed, heading and their cosine and sine at the nodes of the step."""
    times, weights = _simpson_nodes(dt, substeps)
    s = x.reshape(N_AGENTS, STATE_DIM)
    a = u.reshape(N_AGENTS, CONTROL_DIM)
    tau = jnp.asarray(times, x.dtype)
    v = s[:, 2:3] + a[:, 0:1] * tau  # (3, nodes)
    psi = s[:, 3:4] + a[:, 1:2] * tau
    return s, a, tau, jnp.asarray(weights, x.dtype), v, jnp.cos(psi), jnp.sin(psi)


@functools.partial(jax.custom_jvp, nondiff_argnums=(3, 4))
def unicycle_dynamics(
    x: jax.Array, u: jax.Array, k: jax.Array, dt: float = 0.1, substeps: int = 2
) -> jax.Array:
    """One step of ``dt`` of the three unicycles: ``substeps`` RK4 steps of ``dt / substeps``,
    controls held over the step (the reference's integrator: 2 substeps).

    Notes
    -----
    Per agent :math:`\\dot p_x = v\\cos\\psi`, :math:`\\dot p_y = v\\sin\\psi`,
    :math:`\\dot v = \\dot v_{cmd}`, :math:`\\dot\\psi = \\dot\\psi_{cmd}`; each substep of
    :math:`h = dt / substeps` is :math:`x \\leftarrow x + \\tfrac{h}{6}(k_1 + 2k_2 + 2k_3 + k_4)`.

    With the controls held, :math:`v` and :math:`\\psi` are linear in time, so every RK4 stage
    sees them exactly, :math:`k_2 = k_3`, and a substep's change of :math:`p_x` is Simpson's rule
    :math:`\\tfrac{h}{6}(f(0) + 4 f(h/2) + f(h))` of :math:`f(t) = v(t)\\cos\\psi(t)` (likewise
    :math:`p_y`), :math:`v` and :math:`\\psi` advancing by :math:`h\\,\\dot v_{cmd}` and
    :math:`h\\,\\dot\\psi_{cmd}`. The step is computed in that form (the same numbers as the
    RK4 stages, up to rounding, from :math:`2\\,substeps + 1` evaluations of the cosine and sine
    instead of :math:`4\\,substeps`), and its exact derivative is given in closed form as a
    ``jax.custom_jvp``, so the solver's ``jax.jacfwd`` linearisation reuses those evaluations for
    every tangent.
    """
    s, a, _, w, v, cos, sin = _agents_along_step(x, u, dt, substeps)
    return jnp.stack(
        [
            s[:, 0] + (w * v * cos).sum(axis=1),
            s[:, 1] + (w * v * sin).sum(axis=1),
            s[:, 2] + dt * a[:, 0],
            s[:, 3] + dt * a[:, 1],
        ],
        axis=1,
    ).reshape(-1)


@unicycle_dynamics.defjvp
def _unicycle_dynamics_jvp(
    dt: float, substeps: int, primals: tuple, tangents: tuple
) -> tuple[jax.Array, jax.Array]:
    x, u, _ = primals
    dx, du, _ = tangents
    s, a, tau, w, v, cos, sin = _agents_along_step(x, u, dt, substeps)
    ds, da = dx.reshape(N_AGENTS, STATE_DIM), du.reshape(N_AGENTS, CONTROL_DIM)
    out = jnp.stack(
        [
            s[:, 0] + (w * v * cos).sum(axis=1),
            s[:, 1] + (w * v * sin).sum(axis=1),
            s[:, 2] + dt * a[:, 0],
            s[:, 3] + dt * a[:, 1],
        ],
        axis=1,
    )
    # The partial derivatives of the position change, from the primal alone (once, whatever
    # the number of tangents): in v0, psi0, v_dot and psi_dot; v(t) = v0 + v_dot t and
    # psi(t) = psi0 + psi_dot t at the nodes.
    wc, ws = w * cos, w * sin
    x_v, x_psi = wc.sum(axis=1), -(ws * v).sum(axis=1)
    x_a, x_w = (wc * tau).sum(axis=1), -(ws * v * tau).sum(axis=1)
    y_v, y_psi = ws.sum(axis=1), (wc * v).sum(axis=1)
    y_a, y_w = (ws * tau).sum(axis=1), (wc * v * tau).sum(axis=1)
    d_out = jnp.stack(
        [
            ds[:, 0] + x_v * ds[:, 2] + x_psi * ds[:, 3] + x_a * da[:, 0] + x_w * da[:, 1],
            ds[:, 1] + y_v * ds[:, 2] + y_psi * ds[:, 3] + y_a * da[:, 0] + y_w * da[:, 1],
            ds[:, 2] + dt * da[:, 0],
            ds[:, 3] + dt * da[:, 1],
        ],
        axis=1,
    )
    return out.reshape(-1), d_out.reshape(-1)


def _jacobian_blocks(
    x: jax.Array, u: jax.Array, dt: float, substeps: int
) -> tuple[jax.Array, jax.Array]:
    """Every agent's (4, 4) and (4, 2) blocks of the step's Jacobians (those of the JVP above)."""
    _, _, tau, w, v, cos, sin = _agents_along_step(x, u, dt, substeps)
    wc, ws = w * cos, w * sin
    one, zero = jnp.ones(N_AGENTS, x.dtype), jnp.zeros(N_AGENTS, x.dtype)
    a = jnp.stack(
        [
            jnp.stack([one, zero, wc.sum(axis=1), -(ws * v).sum(axis=1)], axis=1),
            jnp.stack([zero, one, ws.sum(axis=1), (wc * v).sum(axis=1)], axis=1),
            jnp.stack([zero, zero, one, zero], axis=1),
            jnp.stack([zero, zero, zero, one], axis=1),
        ],
        axis=1,
    )  # (agent, 4, 4)
    b = jnp.stack(
        [
            jnp.stack([(wc * tau).sum(axis=1), -(ws * v * tau).sum(axis=1)], axis=1),
            jnp.stack([(ws * tau).sum(axis=1), (wc * v * tau).sum(axis=1)], axis=1),
            jnp.stack([dt * one, zero], axis=1),
            jnp.stack([zero, dt * one], axis=1),
        ],
        axis=1,
    )  # (agent, 4, 2)
    return a, b


def unicycle_linearization(
    xs: jax.Array, us: jax.Array, ks: jax.Array, dt: float = 0.1, substeps: int = 2
) -> tuple[jax.Array, jax.Array]:
    """The Jacobians of :func:`unicycle_dynamics` along a trajectory, in closed form.

    Parameters
    ----------
    xs : array, shape (T, 12)
    us : array, shape (T, 6)
    ks : array of int, shape (T,)

    Returns
    -------
    A : array, shape (T, 12, 12)
    B : array, shape (T, 12, 6)
        Block diagonal (each agent's state moves with its own control alone); equal to
        ``jax.jacfwd`` of :func:`unicycle_dynamics` (see
        :func:`stratexplain.ilqgames.linearize`).
    """
    a, b = jax.vmap(lambda x, u: _jacobian_blocks(x, u, dt, substeps))(xs, us)
    eye = jnp.eye(N_AGENTS, dtype=xs.dtype)
    T = xs.shape[0]
    A = jnp.einsum("tapq,ab->tapbq", a, eye).reshape(T, N_AGENTS * STATE_DIM, -1)
    B = jnp.einsum("tapq,ab->tapbq", b, eye).reshape(T, N_AGENTS * STATE_DIM, -1)
    return A, B


def euler_linearization(
    xs: jax.Array, us: jax.Array, ks: jax.Array, dt: float = 0.1
) -> tuple[jax.Array, jax.Array]:
    """The Jacobians of an explicit Euler step of the unicycles along a trajectory.

    iLQGames.jl linearises ``Unicycle4D`` so (``linearize_discrete``: :math:`A = I +
    dt\\,\\partial f/\\partial x`, :math:`B = dt\\,\\partial f/\\partial u`) while it rolls the
    game out with RK4; :data:`ILQGAMES_JL` does the same. Per agent, in our state order
    :math:`(p_x, p_y, v, \\psi)`: :math:`\\partial p_x / \\partial v = dt \\cos\\psi`,
    :math:`\\partial p_x / \\partial \\psi = -dt\\, v \\sin\\psi` (likewise :math:`p_y`), and the
    controls move :math:`v` and :math:`\\psi` by ``dt`` alone.

    Returns
    -------
    A : array, shape (T, 12, 12)
    B : array, shape (T, 12, 6)
    """
    T = xs.shape[0]
    s = xs.reshape(T, N_AGENTS, STATE_DIM)
    v, cos, sin = s[..., 2], jnp.cos(s[..., 3]), jnp.sin(s[..., 3])
    one, zero = jnp.ones_like(v), jnp.zeros_like(v)
    a = jnp.stack(
        [
            jnp.stack([one, zero, dt * cos, -dt * v * sin], axis=-1),
            jnp.stack([zero, one, dt * sin, dt * v * cos], axis=-1),
            jnp.stack([zero, zero, one, zero], axis=-1),
            jnp.stack([zero, zero, zero, one], axis=-1),
        ],
        axis=-2,
    )  # (T, agent, 4, 4)
    b = jnp.broadcast_to(
        jnp.asarray([[0.0, 0.0], [0.0, 0.0], [dt, 0.0], [0.0, dt]], xs.dtype),
        (T, N_AGENTS, STATE_DIM, CONTROL_DIM),
    )
    eye = jnp.eye(N_AGENTS, dtype=xs.dtype)
    A = jnp.einsum("tapq,ab->tapbq", a, eye).reshape(T, N_AGENTS * STATE_DIM, -1)
    B = jnp.einsum("tapq,ab->tapbq", b, eye).reshape(T, N_AGENTS * STATE_DIM, -1)
    return A, B


# ---------------------------------------------------------------------------------------- costs
def _safe_norm(d: jax.Array) -> jax.Array:
    sq = jnp.sum(d * d)
    positive = sq > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, sq, 1.0)), 0.0)


def _state_cost(scenario: Scenario, i: int, x: jax.Array, k: jax.Array) -> jax.Array:
    """Player i's state terms at state k: speed, speed bounds, proximity, goal (in the window)."""
    s = x.reshape(N_AGENTS, STATE_DIM)
    v = s[i, 2]
    lo, hi = scenario.speed_bounds
    cost = 0.5 * scenario.w_speed * v**2
    cost += (
        0.5
        * scenario.w_speed_bounds
        * (jnp.minimum(v - lo, 0.0) ** 2 + jnp.maximum(v - hi, 0.0) ** 2)
    )
    for j in range(N_AGENTS):
        if j != i:
            gap = jnp.maximum(scenario.proximity - _safe_norm(s[i, :2] - s[j, :2]), 0.0)
            cost += 0.5 * scenario.w_proximity * gap**2
    goal = jnp.asarray(scenario.goals[i], dtype=x.dtype)
    at_goal = 0.5 * scenario.w_goal * jnp.sum((s[i, :2] - goal) ** 2)
    if scenario.goal_headings is not None:
        at_goal += 0.5 * scenario.w_goal_heading * (s[i, 3] - scenario.goal_headings[i]) ** 2
    cost += jnp.where(scenario.goal_active(k), at_goal, 0.0)
    return cost


def _gap(value: jax.Array, bounds: tuple[float, float]) -> jax.Array:
    """How far ``value`` lies outside ``bounds`` (negative below, positive above, else 0)."""
    lo, hi = bounds
    return jnp.minimum(value - lo, 0.0) + jnp.maximum(value - hi, 0.0)


def _control_bounds(scenario: Scenario) -> list[tuple[int, tuple[float, float]]]:
    """(control index within an agent, bounds) of the game's soft control bounds."""
    pairs = [(0, scenario.acceleration_bounds), (1, scenario.turn_rate_bounds)]
    return [(c, b) for c, b in pairs if b is not None and scenario.w_control_bounds > 0]


def _control_cost(scenario: Scenario, own: jax.Array) -> jax.Array:
    """A player's control terms of its own controls (v_dot, psi_dot): quadratic and bounds."""
    cost = 0.5 * scenario.w_control * jnp.sum(own**2)
    for c, bounds in _control_bounds(scenario):
        cost += 0.5 * scenario.w_control_bounds * _gap(own[c], bounds) ** 2
    return cost


def _pair_signs() -> np.ndarray:
    """(i, j, a): the sign of agent a's position in :math:`p_i - p_j` (0 for j = i)."""
    eye = np.eye(N_AGENTS)
    signs = eye[:, None, :] - eye[None, :, :]
    signs[np.arange(N_AGENTS), np.arange(N_AGENTS)] = 0.0
    return signs


def _to_state_blocks(blocks: jax.Array, grads: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Agent-by-agent position blocks (..., a, b, 2, 2) and gradients (..., a, 2) as the joint
    state's (..., 12, 12) Hessian and (..., 12) gradient, the other state entries zero."""
    lead = blocks.shape[:-4]
    pad = STATE_DIM - 2
    h = jnp.swapaxes(blocks, -3, -2)  # (..., a, x, b, y)
    h = jnp.pad(h, [(0, 0)] * (len(lead) + 1) + [(0, pad), (0, 0), (0, pad)])
    g = jnp.pad(grads, [(0, 0)] * (len(lead) + 1) + [(0, pad)])
    n = N_AGENTS * STATE_DIM
    return h.reshape((*lead, n, n)), g.reshape((*lead, n))


def state_quadratization(
    scenario: Scenario, xs: jax.Array, ks: jax.Array
) -> tuple[jax.Array, jax.Array]:
    """Every player's state terms to second order at the states ``xs`` (T, 12), steps ``ks``.

    Returns
    -------
    Q : array, shape (3, T, 12, 12)
    l : array, shape (3, T, 12)
        Hessian and gradient of player i's state terms (speed, speed bounds, proximity, goal;
        see :class:`Scenario`) at each state, in closed form; equal to automatic
        differentiation of the game's costs (:func:`game_functions`).

    Notes
    -----
    Player i's position terms live in the agents' 2 x 2 position blocks: a proximity term in
    :math:`d = p_i - p_j` with Hessian :math:`H_{ij}` in ``d`` adds :math:`s_a s_b H_{ij}` to
    block (a, b), :math:`s` the signs of the agents in ``d``; the goal adds
    :math:`w_{goal} I` to block (i, i). They are summed per block and placed into the joint state
    once, and the speed terms go on the diagonal.
    """
    dtype = xs.dtype
    T = xs.shape[0]
    s = xs.reshape(T, N_AGENTS, STATE_DIM)
    signs = jnp.asarray(_pair_signs(), dtype)  # (i, j, a)
    eye = jnp.eye(N_AGENTS, dtype=dtype)
    # Proximity: 0.5 w (d0 - |p_i - p_j|)^2 while |p_i - p_j| < d0, for each other agent j.
    p = s[:, :, :2]
    d = p[:, :, None, :] - p[:, None, :, :]  # (T, i, j, 2): p_i - p_j
    sq = jnp.sum(d * d, axis=-1)
    apart = sq > 0
    rho = jnp.sqrt(jnp.where(apart, sq, 1.0))
    gap = scenario.proximity - rho
    active = apart & (gap > 0) & ~jnp.eye(N_AGENTS, dtype=bool)
    gap = jnp.where(active, gap, 0.0)
    unit = d / rho[..., None]
    w_p = scenario.w_proximity
    grad = -w_p * gap[..., None] * unit  # in d = p_i - p_j
    ratio = (gap / rho)[..., None, None]
    hess = w_p * (
        (1.0 + ratio) * unit[..., :, None] * unit[..., None, :] - ratio * jnp.eye(2, dtype=dtype)
    )
    hess = jnp.where(active[..., None, None], hess, 0.0)
    blocks = jnp.einsum("ija,ijb,tijxy->itabxy", signs, signs, hess)
    grads = jnp.einsum("ija,tijx->itax", signs, grad)
    # The goal, at the states of its window: w_goal I and w_goal (p_i - goal_i) on agent i.
    on = jnp.asarray(scenario.goal_active(ks), dtype) * scenario.w_goal  # (T,)
    goal = jnp.asarray(scenario.goals, dtype)
    own = eye[:, None, :, None] * eye[:, None, None, :]  # (i, 1, a, b): block (i, i)
    blocks = blocks + (on[None, :, None, None] * own)[..., None, None] * jnp.eye(2, dtype=dtype)
    grads = grads + on[None, :, None, None] * eye[:, None, :, None] * (p - goal)[None]
    Q, grad_x = _to_state_blocks(blocks, grads)
    if scenario.goal_headings is not None:  # the heading toward the goal's, in its window
        heading = np.zeros((N_AGENTS, N_AGENTS * STATE_DIM), np.dtype(dtype))
        heading[np.arange(N_AGENTS), STATE_DIM * np.arange(N_AGENTS) + 3] = 1.0
        heading = jnp.asarray(heading)
        w_psi = jnp.asarray(scenario.goal_active(ks), dtype) * scenario.w_goal_heading  # (T,)
        h_psi = jnp.broadcast_to(w_psi[:, None], (T, N_AGENTS))
        g_psi = w_psi[:, None] * (s[:, :, 3] - jnp.asarray(scenario.goal_headings, dtype))
        Q = Q + h_psi.T[:, :, None, None] * (heading[:, :, None] * heading[:, None, :])[:, None]
        grad_x = grad_x + g_psi.T[:, :, None] * heading[:, None, :]
    # Speed toward 0 and its one-sided bounds (each player's own speed) on the diagonal.
    v = s[:, :, 2]
    lo, hi = scenario.speed_bounds
    w_b = scenario.w_speed_bounds
    h_v = scenario.w_speed + w_b * ((v < lo).astype(dtype) + (v > hi).astype(dtype))
    g_v = scenario.w_speed * v + w_b * (jnp.minimum(v - lo, 0.0) + jnp.maximum(v - hi, 0.0))
    speed = np.zeros((N_AGENTS, N_AGENTS * STATE_DIM), np.dtype(dtype))
    speed[np.arange(N_AGENTS), STATE_DIM * np.arange(N_AGENTS) + 2] = 1.0
    speed = jnp.asarray(speed)
    Q = Q + h_v.T[:, :, None, None] * (speed[:, :, None] * speed[:, None, :])[:, None]
    grad_x = grad_x + g_v.T[:, :, None] * speed[:, None, :]
    return Q, grad_x


@functools.lru_cache(maxsize=32)
def game_functions(
    scenario: Scenario = NOMINAL,
) -> tuple[Callable, tuple[Callable, ...], tuple[Callable, ...]]:
    """The game of a scenario: ``(dynamics, running costs, terminal costs)``, for the solver with
    ``horizon = scenario.steps``.

    The running cost of player i at step ``k = 0 .. steps - 1`` is its control terms of
    :math:`u_k` plus its state terms of :math:`x_k`; the terminal cost is its state terms of the
    last state :math:`x_{steps}` (``k = horizon - 1``, where the goal term acts), so the total is
    summed over the ``horizon`` states and ``steps`` controls, nothing beyond. The same scenario
    returns the same function objects, so the compiled solver is reused.

    The functions carry their derivatives in closed form for the solver
    (:func:`stratexplain.ilqgames.approximations_of`): ``dynamics.linearize``
    (:func:`unicycle_linearization`) and the cost tuples' ``quadratize``
    (:func:`state_quadratization` plus the control terms); the costs are
    :class:`stratexplain.ilqgames.PlayerCosts`, tuples.

    Examples
    --------
    >>> dynamics, costs, terminal = game_functions()
    >>> len(costs), len(terminal), game_functions() == (dynamics, costs, terminal)
    (3, 3, True)
    """
    dt, substeps = float(scenario.dt), int(scenario.rk4_substeps)

    def dynamics(x: jax.Array, u: jax.Array, k: jax.Array) -> jax.Array:
        return unicycle_dynamics(x, u, k, dt, substeps)

    def running(i: int) -> Callable:
        def cost(x: jax.Array, u: jax.Array, k: jax.Array) -> jax.Array:
            own = u.reshape(N_AGENTS, CONTROL_DIM)[i]
            return _control_cost(scenario, own) + _state_cost(scenario, i, x, k)

        return cost

    def terminal(i: int) -> Callable:
        def cost(x: jax.Array) -> jax.Array:
            return _state_cost(scenario, i, x, jnp.asarray(scenario.horizon - 1))

        return cost

    m = N_AGENTS * CONTROL_DIM
    owner = np.kron(np.eye(N_AGENTS), np.ones(CONTROL_DIM))  # (3, 6): player i's controls

    def linearize(xs: jax.Array, us: jax.Array, ks: jax.Array) -> tuple[jax.Array, ...]:
        if scenario.linearization == "euler":
            return euler_linearization(xs, us, ks, dt)
        return unicycle_linearization(xs, us, ks, dt, substeps)

    bounds = _control_bounds(scenario)

    def quadratize(xs: jax.Array, us: jax.Array, ks: jax.Array) -> tuple[jax.Array, ...]:
        Q, grad_x = state_quadratization(scenario, xs, ks)
        own = jnp.asarray(owner, xs.dtype)
        T = xs.shape[0]
        if not bounds:  # quadratic controls alone: a constant Hessian
            R = jnp.broadcast_to(
                scenario.w_control * jax.vmap(jnp.diag)(own)[:, None], (N_AGENTS, T, m, m)
            )
            return Q, None, R, grad_x, scenario.w_control * own[:, None, :] * us[None]
        h_u = scenario.w_control * jnp.ones_like(us)  # (T, 6): every control's own curvature
        g_u = scenario.w_control * us
        for c, b in bounds:
            u_c = us[:, c::CONTROL_DIM]  # (T, 3): control c of every agent
            gap = _gap(u_c, b)
            h_u = h_u.at[:, c::CONTROL_DIM].add(
                scenario.w_control_bounds * (gap != 0).astype(xs.dtype)
            )
            g_u = g_u.at[:, c::CONTROL_DIM].add(scenario.w_control_bounds * gap)
        R = jax.vmap(jax.vmap(jnp.diag))(own[:, None, :] * h_u[None])  # (3, T, 6, 6)
        r = own[:, None, :] * g_u[None]
        return Q, None, R, grad_x, r  # None: no state-control cross terms

    def quadratize_terminal(x: jax.Array) -> tuple[jax.Array, jax.Array]:
        Q, grad_x = state_quadratization(scenario, x[None], jnp.asarray([scenario.horizon - 1]))
        return Q[:, 0], grad_x[:, 0]

    dynamics.linearize = linearize  # type: ignore[attr-defined]
    players = range(N_AGENTS)
    return (
        dynamics,
        PlayerCosts([running(i) for i in players], quadratize=quadratize),
        PlayerCosts([terminal(i) for i in players], quadratize=quadratize_terminal),
    )
