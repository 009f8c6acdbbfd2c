"""Pictures of the maze: one state, or a whole game's paths, on a matplotlib axes.

Paper: Sec. VI (Fig. 4).
Guide: docs/own-task.md.
"""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, FancyBboxPatch, Polygon, Rectangle

from stratexplain.style import agent_color
from stratexplain.tasks.maze.game import (
    AGENTS,
    LAYOUT,
    MazeLayout,
    MazeState,
    check_state,
    doors_open,
    state_from_vector,
)

__all__ = [
    "draw_background",
    "draw_maze",
    "draw_moving",
    "draw_state",
    "draw_trajectory",
    "label_cells",
    "trajectory_events",
]

WALL = "#3d3d46"
FLOOR = "#fbfbf8"
GRID = "#dedcd4"
EXIT = "#bfe3c0"
JEWEL = "#f2c14e"
JEWEL_EDGE = "#8a6a10"
DOOR = "#8b5a2b"
BUTTON = "#b9b9b9"
BUTTON_PRESSED = "#5f5f5f"


def _as_state(state: MazeState | np.ndarray | Any, layout: MazeLayout) -> MazeState:
    if isinstance(state, MazeState):
        return check_state(state, layout)
    return state_from_vector(np.asarray(state), layout=layout)


def _axes(ax: Axes | None, layout: MazeLayout, size: float = 3.2) -> Axes:
    if ax is None:
        _, ax = plt.subplots(figsize=(size, size))
    rows, cols = layout.shape
    ax.set_xlim(-0.5, cols - 0.5)
    ax.set_ylim(rows - 0.5, -0.5)
    ax.set_aspect("equal")
    return ax


def _jewel_patch(center: tuple[float, float], radius: float, **kwargs: Any) -> Polygon:
    x, y = center
    points = [(x, y - radius), (x + radius * 0.8, y), (x, y + radius), (x - radius * 0.8, y)]
    return Polygon(points, closed=True, facecolor=JEWEL, edgecolor=JEWEL_EDGE, lw=0.8, **kwargs)


def _floor_edges(layout: MazeLayout) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The edges of the floor cells as (x, y) segments, each once."""
    edges = set()
    for r, c in layout.free_cells:
        x0, x1, y0, y1 = c - 0.5, c + 0.5, r - 0.5, r + 0.5
        edges.update(
            {((x0, y0), (x1, y0)), ((x0, y1), (x1, y1)), ((x0, y0), (x0, y1)), ((x1, y0), (x1, y1))}
        )
    return sorted(edges)


def draw_maze(
    ax: Axes | None = None,
    layout: MazeLayout = LAYOUT,
    open_doors: tuple[bool, bool] = (False, False),
    jewels_present: tuple[bool, bool] = (True, True),
    labels: bool = True,
    coordinates: bool = False,
) -> Axes:
    """Draw the maze without players: walls, exits, buttons, doors and the jewels still in place.

    Parameters
    ----------
    ax : Axes, optional
        Where to draw (a new figure by default).
    layout : MazeLayout
    open_doors : (bool, bool)
        Whether D1 and D2 are drawn open.
    jewels_present : (bool, bool)
        Whether J1 and J2 still lie in their pockets.
    labels : bool
        Write the landmark names (J1, B1, D1, E1, ...) beside them.
    coordinates : bool
        Show row and column numbers (0-indexed) on the axes.
    """
    ax = _axes(ax, layout)
    _draw_fixtures(ax, layout, labels, coordinates)
    _draw_switches(ax, layout, open_doors, jewels_present)
    return ax


def _draw_fixtures(ax: Axes, layout: MazeLayout, labels: bool, coordinates: bool) -> None:
    """What no move changes: cells, grid, exits, the landmarks' names, the axes."""
    rows, cols = layout.shape
    # One image for the cells and one line collection for the floor's grid: far cheaper to draw
    # (every frame of a video) than a patch per cell.
    cells = np.where(layout.walls[..., None], to_rgb(WALL), to_rgb(FLOOR))
    ax.imshow(cells, extent=(-0.5, cols - 0.5, rows - 0.5, -0.5), interpolation="nearest", zorder=0)
    ax.add_collection(LineCollection(_floor_edges(layout), colors=GRID, linewidths=0.4, zorder=0.5))
    for i in range(2):
        er, ec = layout.exits[i]
        ax.add_patch(
            Rectangle(
                (ec - 0.5, er - 0.5), 1, 1, facecolor=EXIT, edgecolor="#6fae72", lw=0.8, zorder=1
            )
        )
    if labels:
        _draw_labels(ax, layout)
    if coordinates:
        ax.set_xticks(range(cols))
        ax.set_yticks(range(rows))
        ax.tick_params(labelsize=6, length=0)
        ax.set_xlabel("column", fontsize=7)
        ax.set_ylabel("row", fontsize=7)
    else:
        ax.set_xticks([])
        ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)


LABEL_COLORS = {"E": "#a6e0a8", "B": "#ececec", "D": "#e8b987", "J": JEWEL}
"""The landmark names' colours, light on the dark wall they are written on."""
LABEL_CELL_FRACTION = 0.6
"""A landmark name's font size as a fraction of a cell's side."""
MIN_LABEL_POINTS = 6.0


def label_cells(layout: MazeLayout = LAYOUT) -> dict[str, tuple[int, int]]:
    """Where each landmark's name is written: a wall cell beside it (above, below, left or right,
    the first free of other names), so no name covers an exit, button, door, jewel or player; a
    landmark with no wall beside it gets its own cell."""
    cells: dict[str, tuple[int, int]] = {}
    rows, cols = layout.shape
    for i in range(2):
        for name, (r, c) in (
            (f"E{i + 1}", layout.exits[i]),
            (f"B{i + 1}", layout.buttons[i]),
            (f"D{i + 1}", layout.doors[i]),
            (f"J{i + 1}", layout.jewels[i]),
        ):
            beside = [
                (r + dr, c + dc)
                for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1))
                if 0 <= r + dr < rows and 0 <= c + dc < cols and layout.walls[r + dr, c + dc]
            ]
            free = [cell for cell in beside if cell not in cells.values()]
            cells[name] = free[0] if free else (r, c)
    return cells


def _cell_points(ax: Axes, layout: MazeLayout) -> float:
    """A cell's side in points, as the axes is laid out in its figure."""
    ax.apply_aspect()
    width = ax.get_position().width * ax.figure.get_size_inches()[0] * 72.0
    return width / layout.shape[1]


def _draw_labels(ax: Axes, layout: MazeLayout) -> None:
    """The landmarks' names, on the wall beside each (:func:`label_cells`), sized to the cell."""
    size = max(LABEL_CELL_FRACTION * _cell_points(ax, layout), MIN_LABEL_POINTS)
    for name, (r, c) in label_cells(layout).items():
        on_wall = bool(layout.walls[r, c])
        ax.text(
            c, r, name, color=LABEL_COLORS[name[0]] if on_wall else "#333333",
            fontsize=size, fontweight="bold", ha="center", va="center", zorder=10,
        )  # fmt: skip


def _draw_switches(
    ax: Axes,
    layout: MazeLayout,
    open_doors: tuple[bool, bool],
    jewels_present: tuple[bool, bool],
) -> None:
    """What the players change: buttons pressed or not, doors open or closed, jewels in place."""
    for i in range(2):
        br, bc = layout.buttons[i]
        pressed = open_doors[i]
        ax.add_artist(
            FancyBboxPatch(
                (bc - 0.34, br - 0.34), 0.68, 0.68, boxstyle="round,pad=0,rounding_size=0.12",
                facecolor=BUTTON_PRESSED if pressed else BUTTON, edgecolor="#444444", lw=0.8, zorder=2,
                clip_path=ax.patch,
            )
        )  # fmt: skip
        dr, dc = layout.doors[i]
        # The bar lies across the pocket's corridor.
        across = (dr - 1, dc) in layout.free_cells and (dr + 1, dc) in layout.free_cells
        w, h = (1.0, 0.36) if across else (0.36, 1.0)
        if open_doors[i]:
            door = Rectangle(
                (dc - 0.45, dr - 0.45), 0.9, 0.9, facecolor="none", edgecolor=DOOR, lw=1.0,
                ls="--", zorder=2, clip_path=ax.patch,
            )  # fmt: skip
        else:
            door = Rectangle(
                (dc - w / 2, dr - h / 2), w, h, facecolor=DOOR, edgecolor=DOOR, lw=0.5, zorder=2,
                clip_path=ax.patch,
            )  # fmt: skip
        ax.add_artist(door)
        if jewels_present[i]:
            jr, jc = layout.jewels[i]
            ax.add_artist(_jewel_patch((jc, jr), 0.32, zorder=3, clip_path=ax.patch))


def _draw_player(
    ax: Axes,
    agent: str,
    cell: tuple[int, int],
    jewel: int,
    alpha: float = 1.0,
    radius: float = 0.36,
) -> None:
    r, c = cell
    # add_artist, not add_patch: the limits are fixed, and updating the data limits of every
    # patch is a large share of drawing a video frame.
    ax.add_artist(
        Circle(
            (c, r),
            radius,
            facecolor=agent_color(agent),
            edgecolor="white",
            lw=1.0,
            alpha=alpha,
            zorder=7,
        )
    )
    ax.text(
        c,
        r,
        agent,
        color="white",
        fontsize=8,
        fontweight="bold",
        ha="center",
        va="center",
        alpha=alpha,
        zorder=8,
    )
    if jewel:
        ax.add_artist(_jewel_patch((c + 0.27, r - 0.27), 0.2, zorder=9, alpha=alpha))


def draw_state(
    state: MazeState | np.ndarray,
    ax: Axes | None = None,
    layout: MazeLayout = LAYOUT,
    labels: bool = True,
    coordinates: bool = False,
    title: str | None = None,
) -> Axes:
    """Draw one state: the maze with its doors as they are, the jewels not yet taken, both players.

    Parameters
    ----------
    state : MazeState or array of shape (6,)
        A state, or a state vector ``(H.row, H.col, H.jewel, R.row, R.col, R.jewel)``.
    ax : Axes, optional
    layout : MazeLayout
    labels, coordinates : bool
        See :func:`draw_maze`.
    title : str, optional

    Examples
    --------
    >>> from stratexplain.tasks.maze.game import initial_state
    >>> ax = draw_state(initial_state())
    """
    ax = _axes(ax, layout)
    _draw_fixtures(ax, layout, labels, coordinates)
    draw_moving(state, ax, layout=layout)
    if title:
        ax.set_title(title)
    return ax


def draw_background(
    states: np.ndarray | None = None,
    ax: Axes | None = None,
    layout: MazeLayout = LAYOUT,
    labels: bool = True,
    coordinates: bool = False,
) -> Axes:
    """What every state of a video shares: walls, floor, exits, the names, the axes' limits.

    With :func:`draw_moving` on top it is :func:`draw_state`'s picture (used by
    :class:`stratexplain.media.FrameRenderer` to draw it once per video).

    Parameters
    ----------
    states : array of shape (T, 6), optional
        The states that will be drawn on it (the maze's picture does not depend on them).
    ax : Axes, optional
    layout : MazeLayout
    labels, coordinates : bool
        See :func:`draw_maze`.
    """
    ax = _axes(ax, layout)
    _draw_fixtures(ax, layout, labels, coordinates)
    return ax


def draw_moving(state: MazeState | np.ndarray, ax: Axes, layout: MazeLayout = LAYOUT) -> Axes:
    """What a state changes, on :func:`draw_background`: buttons, doors, jewels, both players."""
    s = _as_state(state, layout)
    present = (s.holder(1) is None, s.holder(2) is None)
    _draw_switches(ax, layout, doors_open(s, layout), present)
    for agent in AGENTS:
        _draw_player(ax, agent, s.position(agent), s.jewel(agent))
    return ax


def trajectory_events(
    trajectory: np.ndarray, layout: MazeLayout = LAYOUT
) -> list[tuple[int, str, str]]:
    """The game's milestones in order: ``(t, agent, landmark)`` for each jewel pickup, each arrival
    on a button and each final arrival on an exit.

    Examples
    --------
    >>> from stratexplain.tasks.maze.demos import play_game
    >>> game = play_game("HJ1-RJ2", np.random.default_rng(0))
    >>> [e[1:] for e in trajectory_events(game.states) if e[2].startswith("J")]
    [('H', 'J1'), ('R', 'J2')]
    """
    traj = np.asarray(trajectory).astype(int)
    events: list[tuple[int, str, str]] = []
    for a, (rc, cc, jc) in zip(AGENTS, ((0, 1, 2), (3, 4, 5)), strict=True):
        cells = [(int(r), int(c)) for r, c in traj[:, [rc, cc]]]
        for t in range(1, len(traj)):
            if traj[t, jc] and not traj[t - 1, jc]:
                events.append((t, a, f"J{traj[t, jc]}"))
            for i, b in enumerate(layout.buttons, start=1):
                if cells[t] == b and cells[t - 1] != b:
                    events.append((t, a, f"B{i}"))
        for i, e in enumerate(layout.exits, start=1):
            if cells[-1] == e:
                first = len(cells) - 1
                while first > 0 and cells[first - 1] == e:
                    first -= 1
                events.append((first, a, f"E{i}"))
    return sorted(events)


def draw_trajectory(
    trajectory: np.ndarray,
    ax: Axes | None = None,
    layout: MazeLayout = LAYOUT,
    labels: bool = True,
    coordinates: bool = False,
    title: str | None = None,
    title_color: str | None = None,
    frame_color: str | None = None,
    legend: bool = False,
) -> Axes:
    """Draw a game: the maze at the start and the paths both players walked.

    Each player's path is a line in its colour (H and R slightly apart, so shared corridors show
    both), with arrowheads along the way. The start is a faint disc, the last position a full one
    (with the carried jewel); a small gold diamond marks where each jewel was picked up, numbered in
    the order the jewels were collected.

    Parameters
    ----------
    trajectory : array of shape (T, 6)
        State vectors over time (columns :data:`~stratexplain.tasks.maze.game.STATE_COLUMNS`).
    ax : Axes, optional
    layout : MazeLayout
    labels, coordinates : bool
        See :func:`draw_maze`.
    title : str, optional
    title_color, frame_color : str, optional
        Colours of the title and of a frame around the maze (a strategy's colour, for example).
    legend : bool
        Add a legend for H and R.
    """
    traj = np.asarray(trajectory, dtype=float)
    if traj.ndim != 2 or traj.shape[1] != 6 or len(traj) < 1:
        raise ValueError(
            f"trajectory: got an array of shape {traj.shape}; expected shape (T, 6) with T >= 1"
        )
    start = _as_state(traj[0], layout)
    end = _as_state(traj[-1], layout)
    ax = draw_maze(ax, layout, jewels_present=(True, True), labels=labels, coordinates=coordinates)
    offsets = {"H": -0.11, "R": 0.11}
    for agent, (rc, cc) in zip(AGENTS, ((0, 1), (3, 4)), strict=True):
        color = agent_color(agent)
        rows = traj[:, rc] + offsets[agent]
        cols = traj[:, cc] + offsets[agent]
        # Drop repeated cells (waits) so arrows sit on real moves.
        keep = np.r_[True, (np.diff(rows) != 0) | (np.diff(cols) != 0)]
        rows, cols = rows[keep], cols[keep]
        ax.plot(cols, rows, color=color, lw=1.6, alpha=0.85, solid_capstyle="round", zorder=4)
        for i in range(1, len(rows), 3):
            ax.annotate(
                "", xy=(cols[i], rows[i]), xytext=(cols[i - 1], rows[i - 1]),
                arrowprops={"arrowstyle": "-|>", "color": color, "lw": 0, "mutation_scale": 7, "alpha": 0.9},
                zorder=5,
            )  # fmt: skip
        _draw_player(ax, agent, start.position(agent), 0, alpha=0.35, radius=0.3)
    pickups = [e for e in trajectory_events(traj, layout) if e[2].startswith("J")]
    for n, (t, agent, _) in enumerate(pickups, start=1):
        r, c = traj[t, 0:2] if agent == "H" else traj[t, 3:5]
        ax.text(
            c + 0.33,
            r + 0.3,
            str(n),
            fontsize=8,
            fontweight="bold",
            color=agent_color(agent),
            ha="center",
            va="center",
            zorder=9,
        )
    for agent in AGENTS:
        _draw_player(ax, agent, end.position(agent), end.jewel(agent))
    if frame_color:
        rows_, cols_ = layout.shape
        ax.add_patch(
            Rectangle(
                (-0.5, -0.5),
                cols_,
                rows_,
                facecolor="none",
                edgecolor=frame_color,
                lw=3,
                zorder=10,
                clip_on=False,
            )
        )
    if title:
        ax.set_title(title, color=title_color or "black", fontsize=9)
    if legend:
        handles = [Line2D([], [], color=agent_color(a), lw=2, marker="o", label=a) for a in AGENTS]
        ax.legend(
            handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False, fontsize=8
        )
    return ax
