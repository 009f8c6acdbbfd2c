"""The maze's four strategies and a planner that follows one of them.

Paper: Sec. VI-A (Fig. 4, right).
Guide: docs/own-task.md.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import IntEnum
from functools import lru_cache
from types import MappingProxyType
from typing import Any

import numpy as np

from stratexplain._validation import fail as _fail
from stratexplain.tasks.maze.game import (
    ACTIONS,
    AGENTS,
    LAYOUT,
    Cell,
    MazeLayout,
    MazeState,
    check_state,
    doors_open,
    legal_move,
)

__all__ = [
    "UNREACHABLE",
    "PlayerPlan",
    "Strategy",
    "Subgoal",
    "action_towards",
    "available_moves",
    "cached_plan",
    "choose_exits",
    "consistent_strategies",
    "distance_field",
    "passable_cells",
    "plan",
    "shortest_path",
    "stage",
    "strategy_of",
]

UNREACHABLE = 10_000
"""Distance reported for cells that cannot be reached."""


def _partner(agent: str) -> str:
    return "R" if agent == "H" else "H"


class Strategy(IntEnum):
    """The four strategies of the maze, named by the order in which the jewels are collected.

    ``HJ1_RJ2`` reads "H collects J1, then R collects J2" (R stands on B1 first, then H on B2).
    The integer value is the strategy's label in datasets.

    Examples
    --------
    >>> s = Strategy.parse("RJ2-HJ1")
    >>> s.j1_collector, s.first_jewel, s.label
    ('H', 2, 'R: J2, then H: J1')
    """

    HJ1_RJ2 = 0
    RJ2_HJ1 = 1
    RJ1_HJ2 = 2
    HJ2_RJ1 = 3

    @property
    def short_name(self) -> str:
        """A short name such as ``"HJ1-RJ2"``."""
        return self.name.replace("_", "-")

    @property
    def label(self) -> str:
        """A readable name such as ``"H: J1, then R: J2"``."""
        (j_a, c_a, _), (j_b, c_b, _) = self.order
        return f"{c_a}: J{j_a}, then {c_b}: J{j_b}"

    @property
    def j1_collector(self) -> str:
        """The player who collects J1 (``"H"`` or ``"R"``)."""
        return "H" if self in (Strategy.HJ1_RJ2, Strategy.RJ2_HJ1) else "R"

    @property
    def first_jewel(self) -> int:
        """The jewel collected first (1 or 2)."""
        return 1 if self in (Strategy.HJ1_RJ2, Strategy.RJ1_HJ2) else 2

    @property
    def order(self) -> tuple[tuple[int, str, str], tuple[int, str, str]]:
        """``((jewel, collector, button holder), ...)`` for the first and the second jewel."""
        first = self.first_jewel
        second = 3 - first
        collector = {1: self.j1_collector, 2: _partner(self.j1_collector)}
        return (
            (first, collector[first], _partner(collector[first])),
            (second, collector[second], _partner(collector[second])),
        )

    def collector(self, jewel: int) -> str:
        """Who collects ``jewel`` (1 or 2) in this strategy."""
        if jewel not in (1, 2):
            raise _fail("jewel", jewel, "1 (J1) or 2 (J2)")
        return self.j1_collector if jewel == 1 else _partner(self.j1_collector)

    @classmethod
    def from_parts(cls, j1_collector: str, first_jewel: int) -> Strategy:
        """The strategy in which ``j1_collector`` collects J1 and ``first_jewel`` comes first."""
        if j1_collector not in AGENTS:
            raise _fail("j1_collector", repr(j1_collector), "'H' or 'R'")
        if first_jewel not in (1, 2):
            raise _fail("first_jewel", repr(first_jewel), "1 (J1) or 2 (J2)")
        for s in cls:
            if s.j1_collector == j1_collector and s.first_jewel == first_jewel:
                return s
        raise AssertionError("unreachable")

    @classmethod
    def parse(cls, value: Any, name: str = "strategy") -> Strategy:
        """A strategy from itself, its label value 0..3, or its name (``"HJ1_RJ2"``/``"HJ1-RJ2"``).

        ``name`` is the parameter named in the error message when ``value`` is none of these.
        """
        if isinstance(value, cls):
            return value
        expected = f"a Strategy, an int in 0..3 or one of {[s.short_name for s in cls]}"
        if isinstance(value, str):
            key = value.strip().upper().replace("-", "_")
            if key in cls.__members__:
                return cls[key]
            raise _fail(name, repr(value), expected)
        if isinstance(value, bool):
            raise _fail(name, repr(value), expected)
        try:
            as_int = int(value)
        except (TypeError, ValueError):
            raise _fail(name, repr(value), expected) from None
        if as_int != value or as_int not in cls._value2member_map_:
            raise _fail(name, repr(value), expected)
        return cls(as_int)


@dataclass(frozen=True)
class Subgoal:
    """A place a player heads for next.

    Attributes
    ----------
    kind : str
        ``"button"``, ``"jewel"`` or ``"exit"``.
    name : str
        The landmark's name: ``"B1"``, ``"J2"``, ``"E1"``, ...
    cell : Cell
    hold : bool
        For a button: keep standing on it (the partner is in, or on its way into, the pocket).
    """

    kind: str
    name: str
    cell: Cell
    hold: bool = False


@dataclass(frozen=True)
class PlayerPlan:
    """One player's next subgoal and the path toward it.

    Attributes
    ----------
    agent : str
    subgoal : Subgoal
    path : tuple of Cell
        A shortest path from the player's cell (first) to the subgoal, through cells that are
        open now; when a closed door or the partner bars the way, to the reachable cell nearest
        the subgoal (typically the cell in front of the door, where the player waits).
    """

    agent: str
    subgoal: Subgoal
    path: tuple[Cell, ...]

    @property
    def reached(self) -> bool:
        """Whether the player stands on its subgoal."""
        return self.path[0] == self.subgoal.cell

    @property
    def waiting(self) -> bool:
        """Whether the player cannot get closer now (it waits, e.g. for a door to open)."""
        return len(self.path) == 1 and not self.reached

    @property
    def next_cell(self) -> Cell:
        """The next cell on the path (the player's own cell when it stays)."""
        return self.path[1] if len(self.path) > 1 else self.path[0]

    @property
    def action(self) -> int:
        """The action that follows the path for one step."""
        return action_towards(self.path[0], self.next_cell)


def action_towards(cell: Cell, neighbour: Cell) -> int:
    """The action moving from ``cell`` to the adjacent (or same) cell ``neighbour``."""
    delta = (neighbour[0] - cell[0], neighbour[1] - cell[1])
    for action, d in ACTIONS.items():
        if d == delta:
            return action
    raise _fail("neighbour", neighbour, f"a cell next to {cell} (or {cell} itself)")


def available_moves(
    here: Cell, partner: Cell, open_doors: tuple[bool, bool], layout: MazeLayout = LAYOUT
) -> list[tuple[int, Cell]]:
    """Stay, and the actions that really move: not into a wall, a closed door or the partner.

    Returns
    -------
    list of (action, cell)
        ``(0, here)`` first, then each moving action with the cell it leads to.

    Examples
    --------
    >>> available_moves((1, 1), (1, 2), (False, False))
    [(0, (1, 1)), (2, (2, 1))]
    """
    moves = [(0, here)]
    for action in (1, 2, 3, 4):
        target = legal_move(here, action, open_doors, layout)
        if target != here and target != partner:
            moves.append((action, target))
    return moves


@lru_cache(maxsize=64)
def passable_cells(
    open_doors: tuple[bool, bool] | None, layout: MazeLayout = LAYOUT
) -> frozenset[Cell]:
    """The cells a player may enter: free cells minus closed doors (``None``: every door open)."""
    if open_doors is None:
        return layout.free_cells
    closed = {d for d, is_open in zip(layout.doors, open_doors, strict=True) if not is_open}
    return layout.free_cells - closed


def _neighbours(cell: Cell) -> Iterable[Cell]:
    r, c = cell
    return ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1))


@lru_cache(maxsize=4096)
def distance_field(
    goal: Cell,
    open_doors: tuple[bool, bool] | None = None,
    avoid: Cell | None = None,
    layout: MazeLayout = LAYOUT,
) -> Mapping[Cell, int]:
    """Steps from every cell to ``goal`` (breadth-first search); unreachable cells are absent.

    The result is cached and read-only.

    Parameters
    ----------
    goal : Cell
    open_doors : (bool, bool) or None
        Which doors are open; ``None`` treats every door as open.
    avoid : Cell, optional
        A cell to keep out of (the partner's).
    """
    cells = passable_cells(open_doors, layout)
    if avoid is not None:
        cells = cells - {avoid}
    if goal not in layout.free_cells:
        raise _fail("goal", goal, "a free cell of the maze")
    dist = {goal: 0}
    queue = deque([goal])
    while queue:
        cell = queue.popleft()
        for nb in _neighbours(cell):
            if nb in cells and nb not in dist:
                dist[nb] = dist[cell] + 1
                queue.append(nb)
    return MappingProxyType(dist)


def shortest_path(
    start: Cell,
    goal: Cell,
    open_doors: tuple[bool, bool] | None = None,
    avoid: Cell | None = None,
    layout: MazeLayout = LAYOUT,
) -> tuple[Cell, ...]:
    """A shortest path from ``start`` to ``goal``, or toward it as far as the doors allow.

    The path runs through cells passable under ``open_doors`` (the start may be a closed doorway:
    a player may always step out of one), keeping out of ``avoid``. When ``goal`` cannot be
    reached, the path ends at the reachable cell closest to ``goal`` with every door open (ties:
    the nearer one), which for a jewel behind a closed door is the cell in front of the door.

    Examples
    --------
    >>> shortest_path((4, 8), (2, 8), open_doors=(True, False))
    ((4, 8), (3, 8), (2, 8))
    >>> shortest_path((4, 7), (2, 8), open_doors=(False, False))
    ((4, 7), (4, 8))
    """
    cells = passable_cells(open_doors, layout)
    if avoid is not None:
        cells = cells - {avoid}
    # Breadth-first search from the start, remembering where each cell was reached from.
    parent: dict[Cell, Cell | None] = {start: None}
    order = [start]
    queue = deque([start])
    while queue:
        cell = queue.popleft()
        if cell == goal:
            break
        for nb in _neighbours(cell):
            if nb in cells and nb not in parent:
                parent[nb] = cell
                order.append(nb)
                queue.append(nb)
    if goal in parent:
        end = goal
    else:
        ideal = distance_field(goal, None, None, layout)
        end = min(
            order, key=lambda c: ideal.get(c, UNREACHABLE)
        )  # BFS order breaks ties by nearness
    path = [end]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])
    return tuple(reversed(path))


def stage(strategy: Strategy, state: MazeState) -> int:
    """0 before the first jewel is collected, 1 before the second, 2 once both are carried."""
    (j_a, _, _), (j_b, _, _) = strategy.order
    if state.holder(j_a) is None:
        return 0
    if state.holder(j_b) is None:
        return 1
    return 2


def strategy_of(trajectory: Any) -> Strategy | None:
    """The strategy a game followed, read from who picked up which jewel first.

    Parameters
    ----------
    trajectory : array of shape (T, 6)
        State vectors (columns ``H.row, H.col, H.jewel, R.row, R.col, R.jewel``).

    Returns
    -------
    Strategy or None
        None while fewer than two jewels were collected.

    Examples
    --------
    >>> strategy_of(np.array([[0, 0, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0], [0, 0, 2, 0, 0, 1]]))
    <Strategy.HJ2_RJ1: 3>
    """
    traj = np.asarray(trajectory)
    if traj.ndim != 2 or traj.shape[1] != 6:
        raise _fail("trajectory", f"an array of shape {traj.shape}", "shape (T, 6)")
    first_t: dict[int, tuple[int, str]] = {}
    for agent, col in (("H", 2), ("R", 5)):
        held = np.flatnonzero(traj[:, col] > 0)
        if held.size:
            first_t[int(traj[held[0], col])] = (int(held[0]), agent)
    if set(first_t) != {1, 2}:
        return None
    first_jewel = min(first_t, key=lambda j: first_t[j])
    return Strategy.from_parts(first_t[1][1], first_jewel)


def consistent_strategies(state: MazeState) -> np.ndarray | None:
    """Which strategies agree with the jewels taken so far: a bool mask of shape (4,), or None.

    None while no jewel has been taken (all strategies agree). Once a jewel is carried, the
    strategies in which that player collects that jewel first (or, with both carried, in which
    each carries its own) are the consistent ones.

    Examples
    --------
    >>> consistent_strategies(MazeState(h=(2, 8), r=(1, 4), h_jewel=1)).tolist()
    [True, False, False, False]
    """
    mask = _consistent(state.h_jewel, state.r_jewel)
    return None if mask is None else np.array(mask, dtype=bool)


@lru_cache(maxsize=16)
def _consistent(h_jewel: int, r_jewel: int) -> tuple[bool, ...] | None:
    held = {j: ("H" if h_jewel == j else "R" if r_jewel == j else None) for j in (1, 2)}
    if held[1] is None and held[2] is None:
        return None
    mask = []
    for s in Strategy:
        (j_a, c_a, _), (j_b, c_b, _) = s.order
        ok = held[j_a] in (None, c_a) and held[j_b] in (None, c_b)
        # The second jewel cannot be carried while the first is still in its pocket.
        mask.append(ok and not (held[j_a] is None and held[j_b] is not None))
    return tuple(mask)


def choose_exits(state: MazeState, layout: MazeLayout = LAYOUT) -> dict[str, int]:
    """The exit of each player (0 for E1, 1 for E2) that gets both out soonest.

    The assignment with the smaller longer walk wins (then the smaller total walk, then H on E1).
    """
    d = {
        (agent, e): distance_field(layout.exits[e], None, None, layout).get(
            state.position(agent), UNREACHABLE
        )
        for agent in AGENTS
        for e in (0, 1)
    }
    straight = (max(d["H", 0], d["R", 1]), d["H", 0] + d["R", 1])
    crossed = (max(d["H", 1], d["R", 0]), d["H", 1] + d["R", 0])
    return {"H": 0, "R": 1} if straight <= crossed else {"H": 1, "R": 0}


def _check_exits(exits: Mapping[str, int]) -> dict[str, int]:
    if set(exits) != set(AGENTS) or any(exits[a] not in (0, 1) for a in AGENTS):
        raise _fail("exits", dict(exits), "{'H': e, 'R': e} with e 0 (E1) or 1 (E2)")
    if exits["H"] == exits["R"]:
        raise _fail("exits", dict(exits), "different exits for H and R")
    return dict(exits)


def _subgoals(
    strategy: Strategy, state: MazeState, exits: Mapping[str, int], layout: MazeLayout
) -> dict[str, Subgoal]:
    def button(i: int, hold: bool) -> Subgoal:
        return Subgoal("button", f"B{i}", layout.buttons[i - 1], hold)

    def jewel(i: int) -> Subgoal:
        return Subgoal("jewel", f"J{i}", layout.jewels[i - 1])

    def exit_(agent: str) -> Subgoal:
        e = exits[agent]
        return Subgoal("exit", f"E{e + 1}", layout.exits[e])

    (j_a, c_a, p_a), (j_b, c_b, p_b) = strategy.order
    current = stage(strategy, state)
    if current == 0:
        return {c_a: jewel(j_a), p_a: button(j_a, hold=True)}
    if current == 1:
        if state.position(c_a) in layout.pockets[j_a - 1]:
            return {p_a: button(j_a, hold=True), c_a: button(j_b, hold=True)}
        return {c_b: jewel(j_b), p_b: button(j_b, hold=True)}
    if state.position(c_b) in layout.pockets[j_b - 1]:
        return {p_b: button(j_b, hold=True), c_b: exit_(c_b)}
    return {a: exit_(a) for a in AGENTS}


def plan(
    strategy: Strategy | int | str,
    state: MazeState,
    exits: Mapping[str, int] | None = None,
    avoid_partner: bool = True,
    layout: MazeLayout = LAYOUT,
) -> dict[str, PlayerPlan]:
    """Each player's next subgoal under ``strategy`` and a shortest path toward it.

    Parameters
    ----------
    strategy : Strategy, int or str
    state : MazeState
    exits : mapping {"H": e, "R": e}, optional
        Which exit (0: E1, 1: E2) each player heads for once both jewels are carried. Defaults to
        :func:`choose_exits` (the assignment that gets both out soonest).
    avoid_partner : bool
        Route around the partner's cell when that is possible.
    layout : MazeLayout

    Returns
    -------
    dict of str to PlayerPlan
        One plan for ``"H"`` and one for ``"R"``. Paths respect the doors as they are in
        ``state``: a player whose jewel lies behind a closed door is led to the cell in front of
        the door and waits there.

    Examples
    --------
    >>> from stratexplain.tasks.maze.game import initial_state
    >>> plans = plan(Strategy.HJ1_RJ2, initial_state())
    >>> plans["H"].subgoal.name, plans["R"].subgoal.name, plans["H"].path[-1]
    ('J1', 'B1', (4, 8))
    """
    strategy = Strategy.parse(strategy)
    check_state(state, layout)
    exits = choose_exits(state, layout) if exits is None else _check_exits(exits)
    open_doors = doors_open(state, layout)
    goals = _subgoals(strategy, state, exits, layout)
    plans = {}
    for agent in AGENTS:
        goal = goals[agent]
        here, partner = state.position(agent), state.position(_partner(agent))
        path = shortest_path(
            here, goal.cell, open_doors, partner if avoid_partner else None, layout
        )
        if avoid_partner and path[-1] != goal.cell:
            # The partner may be the only thing in the way: then queue up behind it.
            direct = shortest_path(here, goal.cell, open_doors, None, layout)
            if goal.cell != partner and direct[-1] == goal.cell:
                path = (
                    tuple(c for c in direct[: direct.index(partner)])
                    if partner in direct
                    else direct
                )
        plans[agent] = PlayerPlan(agent, goal, path)
    return plans


@lru_cache(maxsize=200_000)
def _plan_cached(
    strategy: Strategy,
    h: Cell,
    r: Cell,
    h_jewel: int,
    r_jewel: int,
    exit_h: int,
    layout: MazeLayout,
) -> dict[str, PlayerPlan]:
    exits = None if exit_h < 0 else {"H": exit_h, "R": 1 - exit_h}
    return plan(
        strategy, MazeState(h=h, r=r, h_jewel=h_jewel, r_jewel=r_jewel), exits=exits, layout=layout
    )


def cached_plan(
    strategy: Strategy,
    state: MazeState,
    exits: Mapping[str, int] | None,
    layout: MazeLayout = LAYOUT,
) -> dict[str, PlayerPlan]:
    """:func:`plan`, memoised on everything it depends on (not the time ``state.t``).

    For inner loops: ``strategy`` must be a :class:`Strategy` and ``state`` a valid state (the
    first call for a state checks it); ``exits`` empty or None lets :func:`choose_exits` decide.
    The plans returned are shared between calls, so they must not be changed.
    """
    return _plan_cached(
        strategy,
        state.h,
        state.r,
        state.h_jewel,
        state.r_jewel,
        -1 if not exits else exits["H"],
        layout,
    )
