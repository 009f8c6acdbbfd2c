"""Drawing social navigation: agents as triangles along their headings, goals as diamonds, paths.

Each agent has its colour (:func:`stratexplain.style.agent_color`); the axes show at least the
square from -4 m to 4 m in x and y, where the nominal game's agents start and end.
"""

from __future__ import annotations

import math
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D

from stratexplain._validation import fail as _fail
from stratexplain.style import agent_color
from stratexplain.tasks.socialnav.game import AGENTS, N_AGENTS, STATE_COLUMNS, STATE_DIM

__all__ = [
    "agent_legend_handles",
    "draw_background",
    "draw_moving",
    "draw_state",
    "draw_trajectory",
]


def _triangle(
    ax: Axes, x: float, y: float, heading: float, color: str, size: float, **kw: Any
) -> None:
    ax.plot(
        x, y, marker=(3, 0, math.degrees(heading) - 90.0), ms=size, color=color, mec="black",
        mew=0.6, ls="", zorder=5, **kw,
    )  # fmt: skip


def _name(ax: Axes, x: float, y: float, agent: str) -> None:
    """The agent's number beside its triangle, so that a panel needs no legend to be read."""
    ax.annotate(
        agent, (x, y), xytext=(6, 4), textcoords="offset points", fontsize=9, fontweight="bold",
        color=agent_color(agent), zorder=6,
    )  # fmt: skip


def agent_legend_handles() -> list[Line2D]:
    """Legend entries for the agents (a line in each one's colour, ``agent 1`` ...) and for the
    markers: a triangle is an agent (pointing along its heading), a diamond its goal."""
    handles = [Line2D([], [], color=agent_color(a), lw=2, label=f"agent {a}") for a in AGENTS]
    handles.append(Line2D([], [], ls="", marker="^", color="#999999", mec="black", label="agent"))
    handles.append(
        Line2D([], [], ls="", marker="D", color="#999999", mec="black", label="its goal")
    )
    return handles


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


def draw_state(
    state: np.ndarray, goal_array: np.ndarray, ax: Axes | None = None, **options: Any
) -> Axes:
    """The agents as triangles (pointing along their headings) and their goals as diamonds.

    Parameters
    ----------
    state : array, shape (12,)
        One joint state.
    goal_array : array, shape (3, 2)
        The agents' goals.
    ax : Axes, optional
        Where to draw (default a new 4 x 4 in figure).
    **options
        ``marker_size`` (11), ``names`` (True: each agent's number beside it).
    """
    ax = ax or plt.subplots(figsize=(4, 4))[1]
    s = np.asarray(state, dtype=float).reshape(N_AGENTS, STATE_DIM)
    goals = np.asarray(goal_array, dtype=float)
    _goals(ax, goals, float(options.get("marker_size", 11)))
    draw_moving(state, ax, **options)
    _frame(ax, np.concatenate([s[:, :2], goals]))
    return ax


def draw_background(
    states: np.ndarray, goal_array: np.ndarray, ax: Axes | None = None, **options: Any
) -> Axes:
    """What every frame of a video of ``states`` shares: the goals, and axes that fit them all.

    With :func:`draw_moving` on top it is :func:`draw_state`'s picture of each state, the axes'
    limits fitting every state instead of one (so that a video does not jump); used by
    :class:`stratexplain.media.FrameRenderer`.

    Parameters
    ----------
    states : array, shape (T, 12)
        The joint states the video shows.
    goal_array : array, shape (3, 2)
    ax : Axes, optional
    **options
        ``marker_size`` (11).
    """
    ax = ax or plt.subplots(figsize=(4, 4))[1]
    s = np.asarray(states, dtype=float).reshape(-1, N_AGENTS, STATE_DIM)
    goals = np.asarray(goal_array, dtype=float)
    _goals(ax, goals, float(options.get("marker_size", 11)))
    _frame(ax, np.concatenate([s[:, :, :2].reshape(-1, 2), goals]))
    return ax


def draw_moving(state: np.ndarray, ax: Axes, **options: Any) -> Axes:
    """The agents of one state (triangles along their headings, their numbers), on
    :func:`draw_background`. ``options``: ``marker_size`` (11), ``names`` (True)."""
    s = np.asarray(state, dtype=float).reshape(N_AGENTS, STATE_DIM)
    size = float(options.get("marker_size", 11))
    for i, agent in enumerate(AGENTS):
        _triangle(ax, s[i, 0], s[i, 1], s[i, 3], agent_color(agent), size)
        if options.get("names", True):
            _name(ax, s[i, 0], s[i, 1], agent)
    return ax


def draw_trajectory(
    trajectory: np.ndarray, goal_array: np.ndarray, ax: Axes | None = None, **options: Any
) -> Axes:
    """Paths of the agents, triangles at their starts, diamonds at their goals (Fig. 7, right).

    Parameters
    ----------
    trajectory : array, shape (T, 12)
    goal_array : array, shape (3, 2)
        The agents' goals.
    ax : Axes, optional
        Where to draw (default a new 4 x 4 in figure).
    **options
        ``marker_size`` (11), ``alpha`` (1), ``linewidth`` (1.8), ``starts`` (True: triangles at
        the starts), ``goals`` (True: diamonds at the goals), ``names`` (True: each agent's
        number beside its start).

    Examples
    --------
    >>> from stratexplain.tasks.socialnav.game import NOMINAL
    >>> ax = draw_trajectory(np.tile(NOMINAL.x0, (5, 1)), NOMINAL.goal_array)
    >>> len(ax.lines)  # per agent its path and its start, then the three goals
    9
    >>> plt.close(ax.figure)
    """
    ax = ax or plt.subplots(figsize=(4, 4))[1]
    traj = np.asarray(trajectory, dtype=float)
    if traj.ndim != 2 or traj.shape[1] != len(STATE_COLUMNS):
        raise _fail(
            "trajectory", f"an array of shape {traj.shape}", f"shape (T, {len(STATE_COLUMNS)})"
        )
    goals = np.asarray(goal_array, dtype=float)
    s = traj.reshape(len(traj), N_AGENTS, STATE_DIM)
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
            if options.get("names", True):
                _name(ax, s[0, i, 0], s[0, i, 1], agent)
    if options.get("goals", True):
        _goals(ax, goals, size)
    _frame(ax, np.concatenate([s[:, :, :2].reshape(-1, 2), goals]))
    return ax
