"""Drawing an Overcooked kitchen with matplotlib: the grid, the players, what they hold, the pots.

Paper: none (beyond the paper: the kitchens' pictures).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import PatchCollection
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Rectangle, Wedge

from stratexplain.style import agent_color
from stratexplain.tasks.overcooked.encoding import (
    AGENTS,
    COOK_TIME,
    ITEMS,
    PLAYER_FIELDS,
    check_vectors,
)
from stratexplain.tasks.overcooked.layouts import Layout

__all__ = ["draw_kitchen", "draw_null_silhouette", "draw_state", "draw_trajectory", "kitchen_key"]

_TERRAIN_COLORS = {
    " ": "#f4ede1",
    "X": "#c8a46e",
    "O": "#c8a46e",
    "D": "#c8a46e",
    "P": "#5b5b5b",
    "S": "#9fb7c9",
}
_ITEM_COLORS = {"onion": "#e3c16f", "dish": "#ffffff", "soup": "#e07b39"}
_FACING = ((0, -1), (0, 1), (1, 0), (-1, 0))
_FACING_ANGLE = (90.0, 270.0, 0.0, 180.0)  # degrees, y axis pointing down on screen


def _item_patch(name: str, x: float, y: float, r: float) -> Circle:
    return Circle(
        (x, y), r, facecolor=_ITEM_COLORS[name], edgecolor="#6b4e16" if name == "onion" else "#555",
        linewidth=0.6,
    )  # fmt: skip


def draw_kitchen(layout: Layout, ax: Axes) -> Axes:
    """The kitchen's squares: floor, counters, dispensers, pots and serving window."""
    squares, marks = [], []
    for y, row in enumerate(layout.grid):
        for x, _ in enumerate(row):
            t = layout.terrain(x, y)
            squares.append(
                Rectangle((x - 0.5, y - 0.5), 1, 1, facecolor=_TERRAIN_COLORS[t], edgecolor="#8a7350",
                          linewidth=0.4)
            )  # fmt: skip
            if t == "O":
                marks += [_item_patch("onion", x + dx, y + dy, 0.15) for dx, dy in
                          ((-0.17, -0.12), (0.17, -0.12), (0.0, 0.16))]  # fmt: skip
            elif t == "D":
                marks += [_item_patch("dish", x, y + dy, 0.3) for dy in (0.08, -0.04)]
            elif t == "S":
                ax.text(x, y, "S", ha="center", va="center", fontsize=8, color="#2c4a60",
                        fontweight="bold", zorder=3)  # fmt: skip
    ax.add_collection(PatchCollection(squares, match_original=True, zorder=1))
    if marks:
        ax.add_collection(PatchCollection(marks, match_original=True, zorder=2))
    ax.set_xlim(-0.5, layout.width - 0.5)
    ax.set_ylim(layout.height - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax


def _pots(layout: Layout, v: np.ndarray, ax: Axes) -> None:
    base = len(AGENTS) * len(PLAYER_FIELDS)
    followed = int(v[-2])  # the pot of the soup an episode follows (-1: none)
    for j, (x, y) in enumerate(layout.pots):
        onions, ticks = int(v[base + 2 * j]), int(v[base + 2 * j + 1])
        if j == followed:
            ax.add_patch(Rectangle((x - 0.46, y - 0.46), 0.92, 0.92, facecolor="none",
                                   edgecolor="#f2b01e", lw=2.0, zorder=3))  # fmt: skip
        ax.add_patch(Circle((x, y), 0.38, facecolor="#2f2f2f", edgecolor="#111", lw=0.6, zorder=3))
        if onions and ticks >= COOK_TIME:
            ax.add_patch(Circle((x, y), 0.3, facecolor=_ITEM_COLORS["soup"], lw=0, zorder=4))
            ax.text(x, y, "\u2713", ha="center", va="center", fontsize=9, color="white", zorder=5)
            continue
        for i in range(onions):
            angle = np.pi / 2 + 2 * np.pi * i / 3
            ax.add_patch(_item_patch("onion", x + 0.17 * np.cos(angle), y - 0.17 * np.sin(angle),
                                     0.11))  # fmt: skip
            ax.patches[-1].set_zorder(4)
        if ticks >= 0:
            ax.text(x, y + 0.02, str(ticks), ha="center", va="center", fontsize=6, color="white",
                    zorder=5)  # fmt: skip


def _counters(layout: Layout, v: np.ndarray, ax: Axes) -> None:
    base = len(AGENTS) * len(PLAYER_FIELDS) + 2 * len(layout.pots)
    patches = []
    for j, (x, y) in enumerate(layout.counters):
        item = ITEMS[int(v[base + j])]
        if item != "nothing":
            patches.append(_item_patch(item, x, y, 0.22 if item != "onion" else 0.18))
    if patches:
        ax.add_collection(PatchCollection(patches, match_original=True, zorder=3))


def _players(v: np.ndarray, ax: Axes, names: bool) -> None:
    w = len(PLAYER_FIELDS)
    for p, _ in enumerate(AGENTS):
        x, y, o, held = (int(c) for c in v[p * w : p * w + 4])
        color = agent_color(str(p + 1))
        angle = _FACING_ANGLE[o]
        ax.add_patch(Circle((x, y), 0.32, facecolor=color, edgecolor="black", lw=0.7, zorder=6))
        ax.add_patch(Wedge((x, y), 0.42, -angle - 25, -angle + 25, facecolor=color,
                           edgecolor="black", lw=0.5, zorder=5))  # fmt: skip
        if names:
            ax.text(x, y, str(p + 1), ha="center", va="center", fontsize=8, color="white",
                    fontweight="bold", zorder=7)  # fmt: skip
        item = ITEMS[held]
        if item != "nothing":
            dx, dy = _FACING[o]
            patch = _item_patch(item, x + 0.3 * dx + 0.2 * dy, y + 0.3 * dy - 0.2 * dx, 0.16)
            patch.set_zorder(8)
            ax.add_patch(patch)


def draw_state(state: np.ndarray, layout: Layout, ax: Axes | None = None, **options: Any) -> Axes:
    """One kitchen state: the squares, the items on counters, the pots and both players.

    Parameters
    ----------
    state : array of shape (n,)
        A state vector of ``layout`` (:mod:`~stratexplain.tasks.overcooked.encoding`).
    layout : Layout
    ax : Axes, optional
        Where to draw (default a new figure).
    **options
        ``names`` (True: each player's number on its disc), ``step`` (False: the trial's step
        as the axes' title).

    Examples
    --------
    >>> from stratexplain.tasks.overcooked.dataset import episode_dataset, trial_layout
    >>> ds = episode_dataset("cramped_room", n=2)
    >>> ax = draw_state(ds.trajectories[0][0], trial_layout("cramped_room"))
    >>> [float(v) for v in ax.get_xlim()]
    [-0.5, 4.5]
    >>> plt.close(ax.figure)
    """
    v = check_vectors(state, layout)[0]
    ax = ax or plt.subplots(figsize=(0.6 * layout.width + 0.4, 0.6 * layout.height + 0.4))[1]
    draw_kitchen(layout, ax)
    _counters(layout, v, ax)
    _pots(layout, v, ax)
    _players(v, ax, bool(options.get("names", True)))
    if options.get("step", False):
        ax.set_title(f"step {int(v[-3])}", fontsize=8)
    return ax


def draw_trajectory(
    trajectory: np.ndarray, layout: Layout, ax: Axes | None = None, **options: Any
) -> Axes:
    """Both players' paths through one episode over the kitchen, the last state's players on top.

    Parameters
    ----------
    trajectory : array of shape (T, n)
    layout : Layout
    ax : Axes, optional
    **options
        ``alpha`` (0.8) and ``linewidth`` (2) of the paths.
    """
    traj = check_vectors(trajectory, layout)
    ax = ax or plt.subplots(figsize=(0.6 * layout.width + 0.4, 0.6 * layout.height + 0.4))[1]
    draw_kitchen(layout, ax)
    _pots(layout, traj[-1], ax)
    w = len(PLAYER_FIELDS)
    for p, _ in enumerate(AGENTS):
        offset = -0.12 if p == 0 else 0.12  # two paths along one corridor stay apart
        xs, ys = traj[:, p * w] + offset, traj[:, p * w + 1] + offset
        ax.plot(xs, ys, color=agent_color(str(p + 1)), lw=float(options.get("linewidth", 2.0)),
                alpha=float(options.get("alpha", 0.8)), zorder=4, solid_capstyle="round")  # fmt: skip
        ax.plot(xs[0], ys[0], "o", ms=4, color=agent_color(str(p + 1)), mec="black", zorder=5)
    _players(traj[-1], ax, True)
    return ax


def kitchen_key(ax: Axes, **legend_options: Any) -> Legend:
    """A key to the kitchen pictures: the squares, the players, the items and the pot frame.

    Parameters
    ----------
    ax : Axes
        An axes :func:`draw_state` or :func:`draw_trajectory` drew into.
    **legend_options
        Passed to ``Axes.legend`` (default: to the right of the kitchen, no frame).

    Returns
    -------
    Legend
    """
    edge = "#8a7350"
    handles = [
        Patch(facecolor=_TERRAIN_COLORS[" "], edgecolor=edge, label="floor"),
        Patch(facecolor=_TERRAIN_COLORS["X"], edgecolor=edge, label="counter"),
        Patch(facecolor=_TERRAIN_COLORS["P"], edgecolor=edge, label="pot (dots: onions, number: cooking steps)"),
        Patch(facecolor=_TERRAIN_COLORS["S"], edgecolor=edge, label="serving window (S)"),
        Line2D([], [], marker="o", ls="", ms=7, mfc=_ITEM_COLORS["onion"], mec="#6b4e16",
               label="onion (three on a square: onion dispenser)"),
        Line2D([], [], marker="o", ls="", ms=8, mfc=_ITEM_COLORS["dish"], mec="#555",
               label="dish (two stacked: dish dispenser)"),
        Line2D([], [], marker="o", ls="", ms=8, mfc=_ITEM_COLORS["soup"], mec="#555",
               label="soup (in a pot: ready, \u2713)"),
        *(
            Line2D([], [], marker="o", ls="", ms=10, mfc=agent_color(str(p + 1)), mec="black",
                   label=f"{agent} (wedge: facing; item beside it: held)")
            for p, agent in enumerate(AGENTS)
        ),
        Patch(facecolor="none", edgecolor="#f2b01e", lw=2.0, label="pot of the soup followed"),
    ]  # fmt: skip
    options = {"loc": "center left", "bbox_to_anchor": (1.02, 0.5), "frameon": False,
               "fontsize": 7, "handlelength": 1.2}  # fmt: skip
    options.update(legend_options)
    return ax.legend(handles=handles, **options)


def draw_null_silhouette(ax: Axes, null: Any, label: str = "column-shuffled null") -> Axes:
    """The silhouette curve of a null (:func:`~stratexplain.tasks.overcooked.sensitivity.
    shuffled_silhouette`) on an axes with a silhouette curve: its mean dashed, its 5-95% band
    shaded; the legend is redrawn."""
    ax.plot(null["k"], null["null_silhouette"], "--", color="#888888", marker="s", ms=3,
            label=f"{label} (mean of {int(null['n_shuffles'].iloc[0])})")  # fmt: skip
    ax.fill_between(null["k"], null["null_low"], null["null_high"], color="#888888", alpha=0.2,
                    lw=0, label=f"{label}, 5-95%")  # fmt: skip
    ax.set_ylim(min(0.0, ax.get_ylim()[0]), 1.0)
    ax.legend(frameon=False, fontsize=7)
    return ax
