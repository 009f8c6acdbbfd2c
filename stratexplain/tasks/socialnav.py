"""Social navigation (paper Sec. VII): three unicycle agents cross paths to their goals.

Each agent ``i`` has the state :math:`s_i = (p_x, p_y, v, \\psi)` and the control
:math:`a_i = (\\dot v, \\dot\\psi)`; the joint state stacks the three agents in order, the joint
control likewise. Trajectories are local feedback Nash equilibria from our ILQGames solver
(:mod:`stratexplain.ilqgames`), one per perturbed initial condition; the nominal scenario and the
costs are those of the 3-player unicycle example of the ILQGames reference code.

Examples
--------
>>> task = SocialNavigation()
>>> task.name, task.agents, task.scenario.x0.shape
('socialnav', ('1', '2', '3'), (12,))
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import jax
import jax.numpy as jnp
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from stratexplain import ilqgames
from stratexplain._validation import fail as _fail
from stratexplain.data import TrajectoryDataset
from stratexplain.style import agent_color

__all__ = [
    "AGENTS",
    "NOMINAL",
    "SOLVER_OPTIONS",
    "Scenario",
    "SocialNavigation",
    "passing_sides",
    "perturbed_initial_states",
    "solve_dataset",
    "solve_games",
    "unicycle_dynamics",
]

AGENTS: tuple[str, ...] = ("1", "2", "3")
FEATURES: tuple[str, ...] = ("px", "py", "v", "psi")
STATE_COLUMNS: tuple[str, ...] = tuple(f"{a}.{f}" for a in AGENTS for f in FEATURES)
CONTROL_DIMS: tuple[int, ...] = (2, 2, 2)

#: The solver settings of the reference runs (DESIGN.md, "Social navigation").
SOLVER_OPTIONS: dict[str, Any] = {
    "max_iterations": 100,
    "tolerance": 0.1,
    "state_regularization": 5.0,
    "control_regularization": 5.0,
    "initial_step": 0.75,
    "step_decay": 0.5,
    "max_backtracking": 10,
    "trust_region": 2.0,
}

#: Standard deviations of the initial-condition perturbation at ``scale = 1``: position (m),
#: speed (m/s), heading (rad).
PERTURBATION_STD: dict[str, float] = {"position": 0.5, "speed": 0.05, "heading": 0.2}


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
        if len(self.starts) != len(AGENTS) or any(len(s) != 4 for s in self.starts):
            raise _fail("starts", self.starts, "three (px, py, v, psi) tuples")
        if len(self.goals) != len(AGENTS) or any(len(g) != 2 for g in self.goals):
            raise _fail("goals", self.goals, "three (gx, gy) tuples")
        if not self.dt > 0:
            raise _fail("dt", self.dt, "a positive step (s)")
        if isinstance(self.horizon, bool) or not isinstance(self.horizon, int) or self.horizon < 1:
            raise _fail("horizon", self.horizon, "an integer number of steps >= 1")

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
    s = x.reshape(len(AGENTS), 4)
    a = u.reshape(len(AGENTS), 2)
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


def _safe_norm(d: jax.Array) -> jax.Array:
    sq = jnp.sum(d * d)
    positive = sq > 0
    return jnp.where(positive, jnp.sqrt(jnp.where(positive, sq, 1.0)), 0.0)


def _state_cost(scenario: Scenario, i: int, x: jax.Array, k: jax.Array) -> jax.Array:
    """Player i's state terms at step k: speed, speed bounds, proximity, goal (in the window)."""
    s = x.reshape(len(AGENTS), 4)
    v = s[i, 2]
    lo, hi = scenario.speed_bounds
    cost = 0.5 * scenario.w_speed * v**2
    cost += (
        0.5
        * scenario.w_speed_bounds
        * (jnp.minimum(v - lo, 0.0) ** 2 + jnp.maximum(v - hi, 0.0) ** 2)
    )
    for j in range(len(AGENTS)):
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
    """
    dt = float(scenario.dt)

    def dynamics(x: jax.Array, u: jax.Array, k: jax.Array) -> jax.Array:
        return unicycle_dynamics(x, u, k, dt)

    def running(i: int) -> Callable:
        def cost(x: jax.Array, u: jax.Array, k: jax.Array) -> jax.Array:
            own = u.reshape(len(AGENTS), 2)[i]
            return 0.5 * scenario.w_control * jnp.sum(own**2) + _state_cost(scenario, i, x, k)

        return cost

    def terminal(i: int) -> Callable:
        def cost(x: jax.Array) -> jax.Array:
            return _state_cost(scenario, i, x, jnp.asarray(scenario.horizon))

        return cost

    n = len(AGENTS)
    return dynamics, tuple(running(i) for i in range(n)), tuple(terminal(i) for i in range(n))


# ---------------------------------------------------------------------------------------- games
def perturbed_initial_states(
    n: int, seed: int = 0, scale: float = 1.0, scenario: Scenario = NOMINAL
) -> np.ndarray:
    """``n`` initial joint states: the nominal one plus seeded Gaussian noise.

    Parameters
    ----------
    n : int
        Number of games.
    seed : int
        Seed of the generator (same seed, same states).
    scale : float
        Multiplies the standard deviations :data:`PERTURBATION_STD` (0.5 m on each position,
        0.05 m/s on speed, 0.2 rad on heading at ``scale = 1``); 0 gives ``n`` nominal games.

    Returns
    -------
    ndarray, shape (n, 12)
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise _fail("n", repr(n), "an integer number of games >= 1")
    if not (np.isfinite(scale) and scale >= 0):
        raise _fail("scale", scale, "a finite perturbation scale >= 0")
    rng = np.random.default_rng(seed)
    std = np.tile(
        [PERTURBATION_STD["position"]] * 2
        + [PERTURBATION_STD["speed"], PERTURBATION_STD["heading"]],
        len(AGENTS),
    )
    noise = rng.standard_normal((int(n), 4 * len(AGENTS))) * std * scale
    return scenario.x0[None, :] + noise


def solve_games(
    x0: np.ndarray,
    scenario: Scenario = NOMINAL,
    slots: int = 16,
    progress: bool = False,
    **options: Any,
) -> ilqgames.Solution:
    """Solve the game from each initial state of ``x0`` (shape (12,) or (B, 12)).

    ``options`` override :data:`SOLVER_OPTIONS`; a batch keeps ``slots`` games in flight (see
    :func:`stratexplain.ilqgames.solve`), with a tqdm bar of finished games when ``progress``.
    """
    dynamics, costs, terminal = game_functions(scenario)
    opts = {**SOLVER_OPTIONS, **options}
    x0 = np.asarray(x0, dtype=float)
    extra = {} if x0.ndim == 1 else {"slots": slots, "progress": progress}
    return ilqgames.solve(
        dynamics,
        costs,
        x0,
        CONTROL_DIMS,
        scenario.horizon,
        terminal_costs=terminal,
        **extra,
        **opts,
    )


LATENTS = ("positions", "states", "strategy")


def _latents(solution: ilqgames.Solution, latent: str) -> np.ndarray:
    xs = np.asarray(solution.xs)
    b = xs.shape[0]
    if latent == "positions":
        pos = xs.reshape(b, xs.shape[1], len(AGENTS), 4)[..., :2]
        return pos.reshape(b, -1)
    if latent == "states":
        return xs.reshape(b, -1)
    if latent == "strategy":
        return np.concatenate(
            [np.asarray(solution.P).reshape(b, -1), np.asarray(solution.alpha).reshape(b, -1)],
            axis=1,
        )
    raise _fail("latent", repr(latent), f"one of {list(LATENTS)}")


def solve_dataset(
    n: int = 500,
    seed: int = 0,
    scale: float = 1.0,
    latent: str = "positions",
    scenario: Scenario = NOMINAL,
    slots: int = 16,
    progress: bool = True,
    drop_failed: bool = False,
    **options: Any,
) -> TrajectoryDataset:
    """Solve ``n`` perturbed games and collect them as a :class:`TrajectoryDataset`.

    Parameters
    ----------
    n, seed, scale
        The initial states, see :func:`perturbed_initial_states`.
    latent : {"positions", "states", "strategy"}
        The latent strategy vector of a game: its flattened agent positions (default, the paper's
        footnote), its flattened joint states, or its feedback strategy (``P`` and ``alpha``
        flattened).
    scenario : Scenario
    slots : int
        Games in flight at once in the batched solver.
    progress : bool
        Show a tqdm bar of finished games.
    drop_failed : bool
        Keep only the games that converged (``extras["game"]`` keeps their original indices).
    **options
        Override :data:`SOLVER_OPTIONS`.

    Returns
    -------
    TrajectoryDataset
        Trajectories of shape (horizon + 1, 12). ``extras``: ``game`` (index), ``x0``,
        ``converged``, ``iterations``, ``status``, ``player_costs``, ``xs``, ``us``, ``P``,
        ``alpha``. ``metadata`` records the settings, the convergence rate and the solve time.
    """
    if latent not in LATENTS:
        raise _fail("latent", repr(latent), f"one of {list(LATENTS)}")
    x0 = perturbed_initial_states(n, seed=seed, scale=scale, scenario=scenario)
    start = time.perf_counter()
    sol = solve_games(x0, scenario=scenario, slots=slots, progress=progress, **options)
    seconds = time.perf_counter() - start
    converged = np.asarray(sol.converged, dtype=bool)
    keep = converged if drop_failed else np.ones(len(x0), dtype=bool)
    if not keep.any():
        raise _fail("n", n, "at least one converged game to keep (none converged)")
    index = np.flatnonzero(keep)
    sol_kept = ilqgames.Solution(*(np.asarray(f)[index] for f in sol))
    extras = {
        "game": index,
        "x0": x0[index],
        "converged": converged[index],
        "iterations": np.asarray(sol.iterations)[index],
        "status": np.asarray(sol.status)[index],
        "player_costs": np.asarray(sol.player_costs)[index],
        "xs": np.asarray(sol.xs)[index],
        "us": np.asarray(sol.us)[index],
        "P": np.asarray(sol.P)[index],
        "alpha": np.asarray(sol.alpha)[index],
    }
    for key in ("P", "alpha", "us"):
        if not np.all(np.isfinite(extras[key])):
            raise _fail(f"extras[{key!r}]", "non-finite values", "finite solver output")
    return TrajectoryDataset(
        trajectories=list(np.asarray(sol.xs)[index]),
        latents=_latents(sol_kept, latent),
        agents=AGENTS,
        state_columns=STATE_COLUMNS,
        extras=extras,
        metadata={
            "task": "socialnav",
            "generator": "stratexplain.tasks.socialnav.solve_dataset",
            "n": int(n),
            "seed": int(seed),
            "scale": float(scale),
            "perturbation_std": dict(PERTURBATION_STD),
            "latent": latent,
            "scenario": _jsonable(asdict(scenario)),
            "solver_options": ilqgames.options_dict(**{**SOLVER_OPTIONS, **options}),
            "converged": int(converged.sum()),
            "convergence_rate": float(converged.mean()),
            "solve_seconds": float(seconds),
            "dropped_failed": bool(drop_failed),
        },
    )


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


# ---------------------------------------------------------------------------------------- drawing
def _triangle(
    ax: Axes, x: float, y: float, heading: float, color: str, size: float, **kw: Any
) -> None:
    ax.plot(
        x, y, marker=(3, 0, math.degrees(heading) - 90.0), ms=size, color=color, mec="black",
        mew=0.6, ls="", zorder=5, **kw,
    )  # fmt: skip


def _goals(ax: Axes, goals: np.ndarray, size: float) -> None:
    for i, agent in enumerate(AGENTS):
        ax.plot(
            *goals[i],
            marker="D",
            ms=size * 0.8,
            color=agent_color(agent),
            mec="black",
            mew=0.6,
            ls="",
            zorder=4,
        )


def _frame(ax: Axes, points: np.ndarray) -> None:
    lo = np.minimum(points.min(axis=0), -3.5) - 0.5
    hi = np.maximum(points.max(axis=0), 3.5) + 0.5
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


@dataclass(frozen=True)
class SocialNavigation:
    """The social navigation task (implements :class:`~stratexplain.tasks.base.Task`).

    Parameters
    ----------
    scenario : Scenario
        The game (default :data:`NOMINAL`).
    resolution : float
        Grid cell size (m) of :meth:`discretize`.
    solver_options : dict
        Overrides of :data:`SOLVER_OPTIONS`.
    perturbation_scale : float
        The ``scale`` of the initial-state perturbations of :meth:`dataset` (the paper profile's
        0.3, where the games fall into clear passing modes).
    n_landmark_clusters : int
        The default number of state clusters ``k_i`` per strategy for landmarks.
    """

    scenario: Scenario = NOMINAL
    resolution: float = 0.5
    solver_options: dict[str, Any] = field(default_factory=dict)
    perturbation_scale: float = 0.3
    n_landmark_clusters: int = 8
    name: str = "socialnav"
    agents: tuple[str, ...] = AGENTS

    def dataset(self, n: int, seed: int = 0, **options: Any) -> TrajectoryDataset:
        """``n`` solved perturbed games, see :func:`solve_dataset` (``options`` go there)."""
        options.setdefault("scale", self.perturbation_scale)
        return solve_dataset(
            n=n, seed=seed, scenario=self.scenario, **{**self.solver_options, **options}
        )

    def strategy_policies(
        self, dataset: TrajectoryDataset, clusters: Any, action_std: float = 0.5
    ) -> list[Callable[[np.ndarray, int], Any]]:
        """Each cluster's feedback strategy with Gaussian action noise (for critical states).

        See :func:`~stratexplain.tasks.socialnav_landmarks.strategy_policies`.
        """
        from stratexplain.tasks.socialnav_landmarks import strategy_policies

        return strategy_policies(dataset, clusters, action_std=action_std)

    def solve(self, x0: np.ndarray | None = None, **options: Any) -> ilqgames.Solution:
        """Solve the game from ``x0`` (default the nominal initial state; (B, 12) for a batch)."""
        x0 = self.scenario.x0 if x0 is None else x0
        return solve_games(x0, scenario=self.scenario, **{**self.solver_options, **options})

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Agents' positions on a grid of ``resolution`` metres: (T, 12) -> (T, 6) integer cells."""
        states = np.asarray(states, dtype=float)
        if states.ndim != 2 or states.shape[1] != len(STATE_COLUMNS):
            raise _fail(
                "states", f"an array of shape {states.shape}", f"shape (T, {len(STATE_COLUMNS)})"
            )
        pos = states.reshape(len(states), len(AGENTS), 4)[..., :2].reshape(len(states), -1)
        return np.floor(pos / self.resolution).astype(int)

    def draw_state(self, state: np.ndarray, ax: Axes | None = None, **options: Any) -> Axes:
        """The agents as triangles (pointing along their headings) and their goals as diamonds."""
        ax = ax or plt.subplots(figsize=(4, 4))[1]
        s = np.asarray(state, dtype=float).reshape(len(AGENTS), 4)
        size = float(options.get("marker_size", 11))
        _goals(ax, self.scenario.goal_array, size)
        for i, agent in enumerate(AGENTS):
            _triangle(ax, s[i, 0], s[i, 1], s[i, 3], agent_color(agent), size)
        _frame(ax, np.concatenate([s[:, :2], self.scenario.goal_array]))
        return ax

    def draw_trajectory(
        self, trajectory: np.ndarray, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """Paths of the agents, triangles at their starts, diamonds at their goals (Fig. 7, right)."""
        ax = ax or plt.subplots(figsize=(4, 4))[1]
        traj = np.asarray(trajectory, dtype=float)
        if traj.ndim != 2 or traj.shape[1] != len(STATE_COLUMNS):
            raise _fail(
                "trajectory", f"an array of shape {traj.shape}", f"shape (T, {len(STATE_COLUMNS)})"
            )
        s = traj.reshape(len(traj), len(AGENTS), 4)
        size = float(options.get("marker_size", 11))
        alpha = float(options.get("alpha", 1.0))
        lw = float(options.get("linewidth", 1.8))
        for i, agent in enumerate(AGENTS):
            ax.plot(
                s[:, i, 0],
                s[:, i, 1],
                color=agent_color(agent),
                lw=lw,
                alpha=alpha,
                label=f"agent {agent}",
            )
            if options.get("starts", True):
                _triangle(ax, s[0, i, 0], s[0, i, 1], s[0, i, 3], agent_color(agent), size)
        if options.get("goals", True):
            _goals(ax, self.scenario.goal_array, size)
        _frame(ax, np.concatenate([s[:, :, :2].reshape(-1, 2), self.scenario.goal_array]))
        return ax


def min_pairwise_distance(xs: np.ndarray) -> np.ndarray:
    """Smallest distance between any two agents over each trajectory; xs (..., T, 12) -> (...)."""
    xs = np.asarray(xs, dtype=float)
    pos = xs.reshape(*xs.shape[:-1], len(AGENTS), 4)[..., :2]
    dists = [
        np.linalg.norm(pos[..., i, :] - pos[..., j, :], axis=-1)
        for i in range(3)
        for j in range(i + 1, 3)
    ]
    return np.min(np.stack(dists, axis=-1), axis=(-1, -2))


PAIRS: tuple[tuple[int, int], ...] = ((0, 1), (0, 2), (1, 2))


def passing_sides(xs: np.ndarray) -> np.ndarray:
    """On which side each pair of agents passes: +1 when, at their closest approach, the second
    agent of the pair is on the first one's left, -1 on its right.

    Parameters
    ----------
    xs : array, shape (..., T, 12)

    Returns
    -------
    ndarray of int, shape (..., 3)
        For the pairs (1, 2), (1, 3), (2, 3). The 2^3 combinations are the game's discrete
        interaction modes.
    """
    xs = np.asarray(xs, dtype=float)
    s = xs.reshape(*xs.shape[:-1], len(AGENTS), 4)
    sides = []
    for i, j in PAIRS:
        rel = s[..., j, :2] - s[..., i, :2]
        closest = np.argmin(np.linalg.norm(rel, axis=-1), axis=-1)[..., None, None]
        rel_c = np.take_along_axis(rel, closest, axis=-2)[..., 0, :]
        psi = np.take_along_axis(s[..., i, 3], closest[..., 0], axis=-1)[..., 0]
        cross = np.cos(psi) * rel_c[..., 1] - np.sin(psi) * rel_c[..., 0]
        sides.append(np.where(cross >= 0, 1, -1))
    return np.stack(sides, axis=-1)


def speeds(xs: np.ndarray) -> np.ndarray:
    """The agents' speeds, xs (..., T, 12) -> (..., T, 3)."""
    xs = np.asarray(xs, dtype=float)
    return xs.reshape(*xs.shape[:-1], len(AGENTS), 4)[..., 2]
