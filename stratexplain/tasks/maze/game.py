"""The rules of the collaborative maze (Co-GAIL's level 1): layout, state and a pure step function.

Paper: Sec. VI-A.
Guide: docs/own-task.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "AGENTS",
    "LAYOUT",
    "MAZE_MAP",
    "NO_JEWEL",
    "STATE_COLUMNS",
    "Cell",
    "MazeLayout",
    "MazeState",
    "StepResult",
    "apply_step",
    "check_action",
    "check_state",
    "check_state_vectors",
    "doors_open",
    "initial_state",
    "is_success",
    "legal_move",
    "render_ascii",
    "state_from_vector",
    "state_to_vector",
    "step",
]

Cell = tuple[int, int]

AGENTS: tuple[str, str] = ("H", "R")
"""The players: the human ``H`` and the robot ``R`` (in state order)."""

ACTIONS: dict[int, Cell] = {0: (0, 0), 1: (-1, 0), 2: (1, 0), 3: (0, -1), 4: (0, 1)}
"""Action -> (row, col) displacement: 0 stay, 1 up, 2 down, 3 left, 4 right."""

ACTION_NAMES: dict[int, str] = {0: "stay", 1: "up", 2: "down", 3: "left", 4: "right"}

NO_JEWEL = 0
"""Jewel code of an empty-handed player; jewel ``J1`` is 1, ``J2`` is 2."""

STATE_COLUMNS: tuple[str, ...] = ("H.row", "H.col", "H.jewel", "R.row", "R.col", "R.jewel")
"""Columns of a state vector (:func:`state_to_vector`); ``jewel`` is 0 (none), 1 (J1) or 2 (J2)."""

MAZE_MAP = """\
**********
*f  o   **
*  p   *#*
*      *d*
*        *
*        *
*d*      *
*#*  P   *
**    o f*
**********"""


@dataclass(frozen=True, eq=False)
class MazeLayout:
    """Where everything is in the maze.

    Jewel, door and button ``i`` (1 or 2) belong together: door ``i`` closes the pocket of jewel
    ``i`` and button ``i`` opens it.

    Attributes
    ----------
    walls : ndarray of bool, shape (rows, cols)
        True on wall cells.
    jewels, doors, buttons : tuple of Cell
        The cells of J1 and J2, D1 and D2, B1 and B2.
    exits : tuple of Cell
        The cells of E1 and E2.
    starts : tuple of Cell
        Start cells of H and R.
    """

    walls: np.ndarray
    jewels: tuple[Cell, Cell]
    doors: tuple[Cell, Cell]
    buttons: tuple[Cell, Cell]
    exits: tuple[Cell, Cell]
    starts: tuple[Cell, Cell]

    def __post_init__(self) -> None:
        walls = np.asarray(self.walls, dtype=bool).copy()
        walls.setflags(write=False)
        object.__setattr__(self, "walls", walls)
        for name in ("jewels", "doors", "buttons", "exits", "starts"):
            cells = tuple((int(r), int(c)) for r, c in getattr(self, name))
            if len(cells) != 2:
                raise _fail(name, list(cells), "two cells")
            for cell in cells:
                if not self.in_grid(cell) or walls[cell]:
                    raise _fail(name, cell, "cells inside the grid that are not walls")
            object.__setattr__(self, name, cells)
        free = frozenset(
            (r, c) for r in range(walls.shape[0]) for c in range(walls.shape[1]) if not walls[r, c]
        )
        object.__setattr__(self, "free_cells", free)
        # The pocket of a jewel: the cells a player can only leave through that jewel's door.
        object.__setattr__(
            self,
            "pockets",
            tuple(frozenset({j, d}) for j, d in zip(self.jewels, self.doors, strict=True)),
        )

    free_cells: frozenset[Cell] = field(init=False, default=frozenset())
    pockets: tuple[frozenset[Cell], ...] = field(init=False, default=())

    @property
    def shape(self) -> tuple[int, int]:
        """``(rows, cols)`` of the grid."""
        return int(self.walls.shape[0]), int(self.walls.shape[1])

    def in_grid(self, cell: Cell) -> bool:
        """Whether ``cell`` lies inside the grid."""
        rows, cols = self.walls.shape
        return 0 <= cell[0] < rows and 0 <= cell[1] < cols

    def is_free(self, cell: Cell) -> bool:
        """Whether ``cell`` is inside the grid and not a wall (doors count as free)."""
        return cell in self.free_cells

    def landmarks(self) -> dict[str, Cell]:
        """Every named place: ``J1, J2, D1, D2, B1, B2, E1, E2`` and the starts ``H0, R0``."""
        names: dict[str, Cell] = {}
        for prefix, cells in (
            ("J", self.jewels),
            ("D", self.doors),
            ("B", self.buttons),
            ("E", self.exits),
        ):
            for i, cell in enumerate(cells, start=1):
                names[f"{prefix}{i}"] = cell
        names["H0"], names["R0"] = self.starts
        return names

    @classmethod
    def from_map(
        cls,
        text: str,
        jewels: tuple[Cell, Cell],
        doors: tuple[Cell, Cell],
        buttons: tuple[Cell, Cell],
        exits: tuple[Cell, Cell],
    ) -> MazeLayout:
        """Read the walls and starts from an ASCII map and check the named cells against it.

        The map pairs nothing by itself (which door belongs to which jewel), so the jewels, doors,
        buttons and exits are given in order and must sit on the map's ``#``, ``d``, ``o`` and
        ``f`` cells.
        """
        lines = text.splitlines()
        if not lines or len({len(line) for line in lines}) != 1:
            raise _fail(
                "text",
                f"{len(lines)} lines of lengths {sorted({len(x) for x in lines})}",
                "a rectangular map",
            )
        grid = np.array([list(line) for line in lines])
        known = set("*pP#dof ")
        unknown = sorted(set(grid.ravel()) - known)
        if unknown:
            raise _fail("text", f"the characters {unknown}", f"only {sorted(known)}")

        def cells_of(char: str) -> set[Cell]:
            return {(int(r), int(c)) for r, c in np.argwhere(grid == char)}

        for char, name, given in (
            ("#", "jewels", jewels),
            ("d", "doors", doors),
            ("o", "buttons", buttons),
            ("f", "exits", exits),
        ):
            if cells_of(char) != set(given):
                raise _fail(name, list(given), f"the map's {char!r} cells {sorted(cells_of(char))}")
        (h,), (r,) = cells_of("p"), cells_of("P")
        return cls(
            walls=grid == "*",
            jewels=jewels,
            doors=doors,
            buttons=buttons,
            exits=exits,
            starts=(h, r),
        )


LAYOUT = MazeLayout.from_map(
    MAZE_MAP,
    jewels=((2, 8), (7, 1)),
    doors=((3, 8), (6, 1)),
    buttons=((1, 4), (8, 6)),
    exits=((1, 1), (8, 8)),
)
"""The collaborative maze: J1 (2, 8) behind D1 (3, 8), opened by B1 (1, 4); J2 (7, 1) behind
D2 (6, 1), opened by B2 (8, 6); exits E1 (1, 1) and E2 (8, 8); H starts at (2, 3), R at (7, 5)."""


@dataclass(frozen=True, slots=True)
class MazeState:
    """The whole game state: both positions and who holds which jewel.

    Doors are not part of the state: they follow from who stands on a button. Construction does
    not check anything; :func:`check_state` (called by :func:`step`) does.

    Attributes
    ----------
    h, r : Cell
        ``(row, col)`` of H and of R.
    h_jewel, r_jewel : int
        The jewel each player carries: 0 none, 1 J1, 2 J2.
    t : int
        Steps taken so far.
    """

    h: Cell
    r: Cell
    h_jewel: int = NO_JEWEL
    r_jewel: int = NO_JEWEL
    t: int = 0

    def position(self, agent: str) -> Cell:
        """The cell of ``agent`` (``"H"`` or ``"R"``)."""
        if agent == "H":
            return self.h
        if agent == "R":
            return self.r
        raise _fail("agent", repr(agent), "'H' or 'R'")

    def jewel(self, agent: str) -> int:
        """The jewel ``agent`` carries (0 none, 1 J1, 2 J2)."""
        if agent == "H":
            return self.h_jewel
        if agent == "R":
            return self.r_jewel
        raise _fail("agent", repr(agent), "'H' or 'R'")

    def holder(self, jewel: int) -> str | None:
        """Who carries ``jewel`` (1 or 2), or None while it lies in its pocket."""
        if self.h_jewel == jewel:
            return "H"
        if self.r_jewel == jewel:
            return "R"
        return None


class StepResult(NamedTuple):
    """What :func:`step` returns: the next state, whether it is a success, whether truncated."""

    state: MazeState
    success: bool
    truncated: bool


def check_state(state: MazeState, layout: MazeLayout = LAYOUT) -> MazeState:
    """Raise a ValueError unless ``state`` is a possible state of the maze; return it otherwise."""
    if not isinstance(state, MazeState):
        raise _fail("state", type(state).__name__, "a MazeState")
    for agent, cell in (("H", state.h), ("R", state.r)):
        if not (isinstance(cell, tuple) and len(cell) == 2):
            raise _fail(f"state.{agent.lower()}", cell, "a (row, col) tuple")
        if not layout.in_grid(cell):
            raise _fail(
                f"state.{agent.lower()}",
                cell,
                f"a cell inside the {layout.shape[0]}x{layout.shape[1]} grid",
            )
        if cell not in layout.free_cells:
            raise _fail(f"state.{agent.lower()}", cell, "a cell that is not a wall")
    if state.h == state.r:
        raise _fail("state", f"both players on {state.h}", "two different cells")
    for agent, jewel in (("H", state.h_jewel), ("R", state.r_jewel)):
        if jewel not in (0, 1, 2):
            raise _fail(f"state.{agent.lower()}_jewel", jewel, "0 (none), 1 (J1) or 2 (J2)")
    if state.h_jewel == state.r_jewel != NO_JEWEL:
        raise _fail(
            "state",
            f"both players holding J{state.h_jewel}",
            "each jewel held by at most one player",
        )
    check_int("state.t", state.t, low=0, what="a step count")
    return state


def initial_state(layout: MazeLayout = LAYOUT) -> MazeState:
    """The start of a game: H and R on their start cells, both empty-handed, ``t = 0``."""
    return MazeState(h=layout.starts[0], r=layout.starts[1])


def check_action(action: Any, name: str = "action") -> int:
    """Return ``action`` as an int in ``0..4`` or raise a ValueError naming it."""
    if isinstance(action, bool | np.bool_):
        raise _fail(name, repr(action), "an action in 0..4 (0 stay, 1 up, 2 down, 3 left, 4 right)")
    try:
        value = int(action)
    except (TypeError, ValueError):
        raise _fail(
            name, repr(action), "an action in 0..4 (0 stay, 1 up, 2 down, 3 left, 4 right)"
        ) from None
    if value != action or value not in ACTIONS:
        raise _fail(name, repr(action), "an action in 0..4 (0 stay, 1 up, 2 down, 3 left, 4 right)")
    return value


def doors_open(state: MazeState, layout: MazeLayout = LAYOUT) -> tuple[bool, bool]:
    """Whether D1 and D2 are open during the next step (someone stands on B1, B2 now)."""
    b1, b2 = layout.buttons
    return (state.h == b1 or state.r == b1, state.h == b2 or state.r == b2)


def legal_move(
    cell: Cell, action: int, open_doors: tuple[bool, bool], layout: MazeLayout = LAYOUT
) -> Cell:
    """Where one player ends up by itself (walls and doors only; the partner is ignored).

    A move into a wall or into a closed door leaves the player where it is; stepping out of a
    doorway is always possible, whatever the door.
    """
    dr, dc = ACTIONS[action]
    target = (cell[0] + dr, cell[1] + dc)
    if target not in layout.free_cells:
        return cell
    d1, d2 = layout.doors
    if (target == d1 and not open_doors[0]) or (target == d2 and not open_doors[1]):
        return cell
    return target


def is_success(state: MazeState, layout: MazeLayout = LAYOUT) -> bool:
    """Both players hold a jewel and stand on (necessarily different) exits."""
    return (
        state.h_jewel != NO_JEWEL
        and state.r_jewel != NO_JEWEL
        and state.h in layout.exits
        and state.r in layout.exits
    )


def _actions_pair(actions: Mapping[str, Any] | Sequence[Any]) -> tuple[int, int]:
    if isinstance(actions, Mapping):
        missing = [a for a in AGENTS if a not in actions]
        if missing:
            raise _fail("actions", f"a mapping without {missing}", "an action for 'H' and for 'R'")
        extra = [a for a in actions if a not in AGENTS]
        if extra:
            raise _fail("actions", f"unknown agents {extra}", "keys 'H' and 'R' only")
        return check_action(actions["H"], "actions['H']"), check_action(
            actions["R"], "actions['R']"
        )
    if isinstance(actions, str) or len(actions) != 2:
        raise _fail(
            "actions",
            repr(actions),
            "a pair (H's action, R's action) or a mapping {'H': a, 'R': a}",
        )
    return check_action(actions[0], "actions[0] (H)"), check_action(actions[1], "actions[1] (R)")


def step(
    state: MazeState,
    actions: Mapping[str, int] | Sequence[int],
    max_steps: int = 100,
    layout: MazeLayout = LAYOUT,
) -> StepResult:
    """Apply one time step of the maze's rules to ``state``.

    Parameters
    ----------
    state : MazeState
        The state at the start of the step.
    actions : pair of int or mapping {"H": int, "R": int}
        Each player's action: 0 stay, 1 up (row - 1), 2 down (row + 1), 3 left (col - 1),
        4 right (col + 1).
    max_steps : int
        Step limit: the result is truncated when ``t`` reaches it without success.
    layout : MazeLayout

    Returns
    -------
    StepResult
        ``(state, success, truncated)``; ``state.t`` is one more than before.

    Raises
    ------
    ValueError
        An unknown action, a state that cannot occur (a player outside the grid or in a wall,
        both on one cell, a jewel held twice) or ``max_steps < 1``.

    Examples
    --------
    >>> s = initial_state()
    >>> s.h, s.r
    ((2, 3), (7, 5))
    >>> step(s, {"H": 1, "R": 4}).state.h, step(s, (1, 4)).state.r
    ((1, 3), (7, 6))
    """
    a_h, a_r = _actions_pair(actions)
    check_int("max_steps", max_steps, low=1)
    check_state(state, layout)
    return apply_step(state, a_h, a_r, max_steps, layout)


def apply_step(
    state: MazeState, a_h: int, a_r: int, max_steps: int, layout: MazeLayout = LAYOUT
) -> StepResult:
    """:func:`step` without checking its arguments, for a game loop whose states come from
    :func:`step` and whose actions are the players' own (``0..4``)."""
    open_doors = doors_open(state, layout)
    h, r = state.h, state.r
    th = legal_move(h, a_h, open_doors, layout)
    tr = legal_move(r, a_r, open_doors, layout)
    # Two players never share a cell: moving into the partner's (current) cell, swapping, or both
    # entering one cell leaves the mover(s) in place.
    if th == tr:
        th, tr = h, r
    if th == r:
        th = h
    if tr == h:
        tr = r
    h_jewel, r_jewel = state.h_jewel, state.r_jewel
    for i, jewel_cell in enumerate(layout.jewels, start=1):
        if h_jewel == i or r_jewel == i:
            continue
        if th == jewel_cell and h_jewel == NO_JEWEL:
            h_jewel = i
        elif tr == jewel_cell and r_jewel == NO_JEWEL:
            r_jewel = i
    new = MazeState(h=th, r=tr, h_jewel=h_jewel, r_jewel=r_jewel, t=state.t + 1)
    success = is_success(new, layout)
    return StepResult(new, success, (not success) and new.t >= max_steps)


def state_to_vector(state: MazeState) -> np.ndarray:
    """The state as the integer vector ``(H.row, H.col, H.jewel, R.row, R.col, R.jewel)``."""
    return np.array([*state.h, state.h_jewel, *state.r, state.r_jewel], dtype=np.int64)


def state_from_vector(
    vector: Sequence[float] | np.ndarray, t: int = 0, layout: MazeLayout = LAYOUT
) -> MazeState:
    """The :class:`MazeState` of a state vector (see :data:`STATE_COLUMNS`), checked."""
    v = np.asarray(vector)
    if v.shape != (len(STATE_COLUMNS),):
        raise _fail(
            "vector",
            f"an array of shape {v.shape}",
            f"shape ({len(STATE_COLUMNS)},): {list(STATE_COLUMNS)}",
        )
    if not np.all(np.isfinite(v)) or not np.array_equal(v, np.round(v)):
        raise _fail("vector", v.tolist(), "integer entries")
    iv = [int(x) for x in v]
    state = MazeState(h=(iv[0], iv[1]), r=(iv[3], iv[4]), h_jewel=iv[2], r_jewel=iv[5], t=int(t))
    return check_state(state, layout)


def check_state_vectors(states: Any, name: str = "states") -> np.ndarray:
    """``states`` as a float array of state vectors, shape (T, 6); one vector becomes one row.

    Only the shape is checked here; :func:`state_from_vector` checks each vector.

    Examples
    --------
    >>> check_state_vectors([2, 3, 0, 7, 5, 0]).shape
    (1, 6)
    >>> check_state_vectors(np.zeros((3, 5)))
    Traceback (most recent call last):
    ...
    ValueError: states: got an array of shape (3, 5); expected shape (T, 6)
    """
    arr = np.asarray(states, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(STATE_COLUMNS):
        raise _fail(
            name, f"an array of shape {np.shape(states)}", f"shape (T, {len(STATE_COLUMNS)})"
        )
    return arr


def render_ascii(state: MazeState, layout: MazeLayout = LAYOUT) -> str:
    """The state as text in the map's symbols.

    ``H``/``R`` mark the players (lower-case ``h``/``r`` while carrying a jewel); doors show as
    ``d`` when closed and ``_`` when open (someone on the button); a collected jewel's cell is
    empty. A player covers whatever is under it.

    Examples
    --------
    >>> print(render_ascii(initial_state()))
    **********
    *f  o   **
    *  H   *#*
    *      *d*
    *        *
    *        *
    *d*      *
    *#*  R   *
    **    o f*
    **********
    """
    rows, cols = layout.shape
    grid = [["*" if layout.walls[r, c] else " " for c in range(cols)] for r in range(rows)]
    open_doors = doors_open(state, layout)
    for i in range(2):
        (er, ec), (br, bc), (dr, dc) = layout.exits[i], layout.buttons[i], layout.doors[i]
        grid[er][ec] = "f"
        grid[br][bc] = "o"
        grid[dr][dc] = "_" if open_doors[i] else "d"
        if state.holder(i + 1) is None:
            jr, jc = layout.jewels[i]
            grid[jr][jc] = "#"
    grid[state.h[0]][state.h[1]] = "h" if state.h_jewel else "H"
    grid[state.r[0]][state.r[1]] = "r" if state.r_jewel else "R"
    return "\n".join("".join(row) for row in grid)
