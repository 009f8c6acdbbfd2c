"""The social navigation game: three unicycle agents cross paths to their goals.

Each agent ``i`` has the state :math:`s_i = (p_x, p_y, v, \\psi)` and the control
:math:`a_i = (\\dot v, \\dot\\psi)`; the joint state stacks the three agents in order, the joint
control likewise. The nominal scenario and the costs are those of the 3-player unicycle example of
the ILQGames reference code.

Examples
--------
>>> NOMINAL.x0.shape, NOMINAL.duration, STATE_COLUMNS[:4]
((12,), 10.0, ('1.px', '1.py', '1.v', '1.psi'))
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from stratexplain._validation import check_int, check_number
from stratexplain._validation import fail as _fail

__all__ = [
    "AGENTS",
    "CONTROL_DIM",
    "CONTROL_DIMS",
    "FEATURES",
    "NOMINAL",
    "N_AGENTS",
    "STATE_COLUMNS",
    "STATE_DIM",
    "Scenario",
    "game_functions",
    "unicycle_dynamics",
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
        Integration step (s), RK4.
    horizon : int
        Number of steps (10 s at 0.1 s).
    w_control : float
        Each of the agent's own controls toward 0.
    w_speed : float
        Its speed toward 0.
    w_speed_bounds, speed_bounds : float, (float, float)
        Its speed below the lower or above the upper bound (one-sided).
    w_proximity, proximity : float, float
        Its distance to each other agent below ``proximity`` (m, one-sided).
    w_goal, goal_window : float, float
        Its x and y toward its goal, only at times :math:`t_k \\ge T -` ``goal_window`` (s).

    Examples
    --------
    >>> Scenario(horizon=50).duration
    5.0
    >>> Scenario(horizon=0)
    Traceback (most recent call last):
    ...
    ValueError: horizon: got 0; expected an integer number of steps >= 1
    """

    starts: tuple[tuple[float, float, float, float], ...] = (
        (-3.0, 0.0, 0.05, 0.0),
        (-0.1, 3.0, 0.1, -math.pi / 2),
        (0.1, -3.0, 0.1, math.pi / 2),
    )
    goals: tuple[tuple[float, float], ...] = ((3.0, 0.0), (-0.1, -3.0), (0.1, 3.0))
    dt: float = 0.1
    horizon: int = 100
    w_control: float = 10.0
    w_speed: float = 30.0
    w_speed_bounds: float = 50.0
    speed_bounds: tuple[float, float] = (-0.05, 2.0)
    w_proximity: float = 50.0
    proximity: float = 1.2
    w_goal: float = 300.0
    goal_window: float = 0.15

    def __post_init__(self) -> None:
        if len(self.starts) != N_AGENTS or any(len(s) != STATE_DIM for s in self.starts):
            raise _fail("starts", self.starts, "three (px, py, v, psi) tuples")
        if len(self.goals) != N_AGENTS or any(len(g) != 2 for g in self.goals):
            raise _fail("goals", self.goals, "three (gx, gy) tuples")
        check_number("dt", self.dt, low=0, low_open=True)
        horizon = check_int("horizon", self.horizon, low=1, what="an integer number of steps")
        object.__setattr__(self, "horizon", horizon)

    @property
    def x0(self) -> np.ndarray:
        """The nominal joint initial state, shape (12,)."""
        return np.asarray(self.starts, dtype=float).reshape(-1)

    @property
    def goal_array(self) -> np.ndarray:
        """Goals, shape (3, 2)."""
        return np.asarray(self.goals, dtype=float)

    @property
    def duration(self) -> float:
        """The horizon in seconds."""
        return self.dt * self.horizon

    def goal_steps(self) -> np.ndarray:
        """The steps ``k`` (of ``0..horizon``) at which the goal cost is active."""
        k = np.arange(self.horizon + 1)
        return k[k * self.dt >= self.duration - self.goal_window - 1e-9]


#: The nominal scenario.
NOMINAL = Scenario()


# ---------------------------------------------------------------------------------------- dynamics
def _unicycle_rates(x: jax.Array, u: jax.Array) -> jax.Array:
    s = x.reshape(N_AGENTS, STATE_DIM)
    a = u.reshape(N_AGENTS, CONTROL_DIM)
    v, psi = s[:, 2], s[:, 3]
    return jnp.stack([v * jnp.cos(psi), v * jnp.sin(psi), a[:, 0], a[:, 1]], axis=1).reshape(-1)


def unicycle_dynamics(x: jax.Array, u: jax.Array, k: jax.Array, dt: float = 0.1) -> jax.Array:
    """One RK4 step of the three unicycles, controls held over the step.

    Notes
    -----
    Per agent :math:`\\dot p_x = v\\cos\\psi`, :math:`\\dot p_y = v\\sin\\psi`,
    :math:`\\dot v = \\dot v_{cmd}`, :math:`\\dot\\psi = \\dot\\psi_{cmd}`;
    :math:`x_{k+1} = x_k + \\tfrac{dt}{6}(k_1 + 2k_2 + 2k_3 + k_4)`.
    """
    k1 = _unicycle_rates(x, u)
    k2 = _unicycle_rates(x + 0.5 * dt * k1, u)
    k3 = _unicycle_rates(x + 0.5 * dt * k2, u)
    k4 = _unicycle_rates(x + dt * k3, u)
    return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


# ---------------------------------------------------------------------------------------- costs
def _safe_norm(d: jax.Array) -> jax.Array:
    sq = jnp.sum(d * d)
    positive = sq > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, sq, 1.0)), 0.0)


def _state_cost(scenario: Scenario, i: int, x: jax.Array, k: jax.Array) -> jax.Array:
    """Player i's state terms at step k: speed, speed bounds, proximity, goal (in the window)."""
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
    active = k * scenario.dt >= scenario.duration - scenario.goal_window - 1e-6
    cost += jnp.where(active, 0.5 * scenario.w_goal * jnp.sum((s[i, :2] - goal) ** 2), 0.0)
    return cost


@functools.lru_cache(maxsize=32)
def game_functions(
    scenario: Scenario = NOMINAL,
) -> tuple[Callable, tuple[Callable, ...], tuple[Callable, ...]]:
    """The game of a scenario: ``(dynamics, running costs, terminal costs)``.

    The same scenario returns the same function objects, so the compiled solver is reused.
    The terminal cost is the state part of the running cost at ``k = horizon``.

    Examples
    --------
    >>> dynamics, costs, terminal = game_functions()
    >>> len(costs), len(terminal), game_functions() == (dynamics, costs, terminal)
    (3, 3, True)
    """
    dt = float(scenario.dt)

    def dynamics(x: jax.Array, u: jax.Array, k: jax.Array) -> jax.Array:
        return unicycle_dynamics(x, u, k, dt)

    def running(i: int) -> Callable:
        def cost(x: jax.Array, u: jax.Array, k: jax.Array) -> jax.Array:
            own = u.reshape(N_AGENTS, CONTROL_DIM)[i]
            return 0.5 * scenario.w_control * jnp.sum(own**2) + _state_cost(scenario, i, x, k)

        return cost

    def terminal(i: int) -> Callable:
        def cost(x: jax.Array) -> jax.Array:
            return _state_cost(scenario, i, x, jnp.asarray(scenario.horizon))

        return cost

    n = N_AGENTS
    return dynamics, tuple(running(i) for i in range(n)), tuple(terminal(i) for i in range(n))
