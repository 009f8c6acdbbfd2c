"""The collaborative maze in words: its game description, its states, and its template narrator.

Paper: Sec. IV-C, App. B.
Guide: docs/method.md.

Examples
--------
>>> from stratexplain.tasks.maze.game import MazeState
>>> narrate_maze(MazeState(h=(2, 3), r=(7, 5)), MazeState(h=(1, 4), r=(3, 8), r_jewel=1))
'H moves up to upper button; R moves up and right, collecting upper jewel.'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from stratexplain.narration.narrator import MAX_WORDS, fit_clauses
from stratexplain.tasks.maze.game import (
    AGENTS,
    LAYOUT,
    Cell,
    MazeLayout,
    MazeState,
    state_from_vector,
)

__all__ = ["MazeWords", "Place", "directions", "narrate_maze"]


def _rc(cell: Cell) -> str:
    return f"row {cell[0]}, column {cell[1]}"


def _number_list(values: Sequence[int]) -> str:
    return ", ".join(str(v) for v in values)


@dataclass(frozen=True)
class Place:
    """A named cell of the maze.

    Attributes
    ----------
    code : str
        ``"J1"``, ``"D2"``, ``"B1"``, ``"E2"``, ...
    kind : str
        ``"jewel"``, ``"door"``, ``"button"`` or ``"exit"``.
    index : int
        1 or 2: which of the pair.
    where : str
        ``"upper"`` or ``"lower"``: its position relative to the other of the pair.
    cell : Cell
    """

    code: str
    kind: str
    index: int
    where: str
    cell: Cell

    @property
    def name(self) -> str:
        """``"upper button"``, ``"lower jewel"``, ..."""
        return f"{self.where} {self.kind}"


def _upper_lower(cells: Sequence[Cell]) -> tuple[str, str]:
    (r1, c1), (r2, c2) = cells
    if r1 == r2:
        raise ValueError(
            f"layout: got two cells on row {r1} ({cells}); expected a pair on different rows"
        )
    return ("upper", "lower") if r1 < r2 else ("lower", "upper")


@dataclass(frozen=True)
class MazeWords:
    """The collaborative maze in words: the game description and state descriptions of appendix B.

    Parameters
    ----------
    layout : MazeLayout
        The maze (default: the package's layout, Co-GAIL's level 1).
    max_steps : int, optional
        A step limit to state in the rules (omitted when None, as in the appendix).
    extras : bool
        Add what the appendix's prompts leave out: in the game description, the name (upper or
        lower) of every object, the movement rules and the walls, row by row; in a state
        description, the object a player stands on by name (a doorway too), which jewel it
        holds and which doors are open. Off by default: the prompts are the appendix's.

    Examples
    --------
    >>> words = MazeWords()
    >>> print(words.game_description().splitlines()[3])
    - J1 represents the jewel at row 2, column 8
    >>> from stratexplain.tasks.maze.game import MazeState
    >>> words.describe_state(MazeState(h=(1, 4), r=(3, 8), r_jewel=1))
    'Player H is at the location of the button at row 1, column 4. Player R is at row 3, column 8, and is holding a jewel.'
    >>> MazeWords(extras=True).describe_state(MazeState(h=(1, 4), r=(3, 8), r_jewel=1))
    'Player H is at the location of the upper button at row 1, column 4. Player R is in the upper doorway at row 3, column 8, and is holding the upper jewel. The upper door is open; the lower door is closed.'
    """

    layout: MazeLayout = LAYOUT
    max_steps: int | None = None
    extras: bool = False

    # -- the named places ---------------------------------------------------------------------

    def places(self) -> tuple[Place, ...]:
        """Every jewel, door, button and exit of the layout, named upper/lower within its pair."""
        out = []
        for kind, prefix, cells in (
            ("jewel", "J", self.layout.jewels),
            ("door", "D", self.layout.doors),
            ("button", "B", self.layout.buttons),
            ("exit", "E", self.layout.exits),
        ):
            wheres = _upper_lower(cells)
            for i, (cell, where) in enumerate(zip(cells, wheres, strict=True), start=1):
                out.append(Place(f"{prefix}{i}", kind, i, where, cell))
        return tuple(out)

    def place(self, code: str) -> Place:
        """The place called ``code`` (``"J1"``, ``"B2"``, ...)."""
        for p in self.places():
            if p.code == code:
                return p
        raise ValueError(f"code: got {code!r}; expected one of {[p.code for p in self.places()]}")

    def place_at(self, cell: Cell) -> Place | None:
        """The place on ``cell``, or None."""
        for p in self.places():
            if p.cell == tuple(cell):
                return p
        return None

    def jewel_name(self, jewel: int) -> str:
        """``"upper jewel"`` or ``"lower jewel"`` for jewel 1 or 2."""
        return self.place(f"J{jewel}").name

    # -- states -------------------------------------------------------------------------------

    def state(self, state: MazeState | Sequence[float] | np.ndarray) -> MazeState:
        """A checked :class:`MazeState` from a state or a state vector."""
        if isinstance(state, MazeState):
            return state
        return state_from_vector(np.asarray(state), layout=self.layout)

    def describe_player(self, state: MazeState, agent: str) -> str:
        """One sentence on where ``agent`` is and whether it holds a jewel (appendix B's words).

        On a button or an exit: "Player H is at the location of the button at row r, column c";
        elsewhere "Player H is located at row r, column c", or, holding a jewel, "Player H is at
        row r, column c, and is holding a jewel".
        """
        if self.extras:
            return self._describe_player_extras(state, agent)
        cell = state.position(agent)
        place = self.place_at(cell)
        jewel = state.jewel(agent)
        if place is not None and place.kind in ("button", "exit"):
            where = f"is at the location of the {place.kind} at {_rc(cell)}"
        elif jewel:
            where = f"is at {_rc(cell)}"
        else:
            where = f"is located at {_rc(cell)}"
        holding = ", and is holding a jewel" if jewel else ""
        return f"Player {agent} {where}{holding}."

    def _describe_player_extras(self, state: MazeState, agent: str) -> str:
        cell = state.position(agent)
        place = self.place_at(cell)
        jewel = state.jewel(agent)
        if place is None:
            where = f"is at {_rc(cell)}" if jewel else f"is located at {_rc(cell)}"
        elif place.kind == "door":
            where = f"is in the {place.where} doorway at {_rc(cell)}"
        else:
            where = f"is at the location of the {place.name} at {_rc(cell)}"
        holding = f", and is holding the {self.jewel_name(jewel)}" if jewel else ""
        return f"Player {agent} {where}{holding}."

    def describe_state(self, state: MazeState | Sequence[float] | np.ndarray) -> str:
        """Both players, H then R, in appendix B's words (and the doors, with ``extras``)."""
        s = self.state(state)
        sentences = [self.describe_player(s, "H"), self.describe_player(s, "R")]
        if self.extras:
            doors = []
            for i, button in enumerate(self.layout.buttons, start=1):
                is_open = button in (s.h, s.r)
                doors.append(f"the {self.place(f'D{i}').name} is {'open' if is_open else 'closed'}")
            door_text = "; ".join(doors)
            sentences.append(door_text[0].upper() + door_text[1:] + ".")
        return " ".join(sentences)

    # -- the game description -----------------------------------------------------------------

    def game_description(self) -> str:
        """The game description prompt of appendix B, with the layout's size and positions.

        The grid and its origin, one line per object (the players at their starts, then the
        jewels, buttons, exits and doors), a blank line, then the rules (:meth:`rules`).
        """
        rows, cols = self.layout.shape
        lines = [
            f"A two-player game in a {rows} by {cols} grid. Row 0, column 0 is the top left "
            "corner. This is the starting state of the game.",
            f"- H represents Player 1 at {_rc(self.layout.starts[0])}",
            f"- R represents Player 2 at {_rc(self.layout.starts[1])}",
        ]
        order = {"jewel": 0, "button": 1, "exit": 2, "door": 3}
        for p in sorted(self.places(), key=lambda p: (order[p.kind], p.index)):
            lines.append(f"- {p.code} represents the {p.kind} at {_rc(p.cell)}")
        lines.append("")
        lines.append(self.rules())
        if self.extras:
            lines.append("")
            lines.extend(self._extra_description())
        return "\n".join(lines)

    def rules(self) -> str:
        """The rules paragraph of appendix B, with the positions of the layout."""
        j = [_rc(self.place(f"J{i}").cell) for i in (1, 2)]
        d = [_rc(self.place(f"D{i}").cell) for i in (1, 2)]
        b = [_rc(self.place(f"B{i}").cell) for i in (1, 2)]
        e = [_rc(self.place(f"E{i}").cell) for i in (1, 2)]
        sentences = [
            "Here are the rules of the game.",
            f"There is a jewel at {j[0]}, but it is blocked by a door at {d[0]}.",
            f"There is a second jewel at {j[1]}, but it's blocked by a door at {d[1]}.",
            f"In order to open the door at {d[0]}, one of the two players must stand at the "
            f"location of a button, which is located at {b[0]}.",
            "When one of the players stands on the button, the door will open, and the other "
            "player can collect the jewel.",
            f"In order to open the door at {d[1]}, one of the two players must stand at the "
            f"location of a second button, which is located at {b[1]}.",
            "Additionally, once a player has collected a jewel, that player cannot collect the "
            "other jewel.",
            "The player who has already collected a jewel must help the other player to collect "
            "the other jewel.",
            "Once both jewels have been collected, one player needs to move to the location of "
            f"an exit, located at {e[0]}.",
            "And the other player needs to move to the location of a second exit, located at "
            f"{e[1]}.",
            "When both players are located at each of the exits simultaneously, the game ends.",
        ]
        if self.max_steps is not None:
            sentences.append(
                f"The game is lost if it is not won within {int(self.max_steps)} steps."
            )
        return " ".join(sentences)

    def _extra_description(self) -> list[str]:
        """The lines ``extras`` adds: names, movement rules, walls."""
        rows, _ = self.layout.shape
        names = "; ".join(f"{p.code} is the {p.name}" for p in self.places())
        lines = [
            f"More details. {names}. A door is open only while a player stands on its button; a "
            "closed door cannot be entered, but a player already in a doorway can always step "
            "out. At every step both players move at the same time, one cell up, down, left or "
            "right, or stay where they are; nobody can enter a wall, and the two players never "
            "share a cell or swap places. Walls fill these cells (no player can enter them):"
        ]
        for r in range(rows):
            wall_cols = [int(c) for c in np.flatnonzero(self.layout.walls[r])]
            if wall_cols:
                lines.append(f"- row {r}: columns {_number_list(wall_cols)}")
        return lines


def directions(delta_row: int, delta_col: int) -> list[str]:
    """The direction words of a displacement on the grid (row 0 on top).

    Examples
    --------
    >>> directions(-4, 3)
    ['up', 'right']
    >>> directions(0, 0)
    []
    """
    words = []
    if delta_row < 0:
        words.append("up")
    elif delta_row > 0:
        words.append("down")
    if delta_col < 0:
        words.append("left")
    elif delta_col > 0:
        words.append("right")
    return words


def _maze_place_name(words: MazeWords, state: MazeState, cell: tuple[int, int]) -> str | None:
    place = words.place_at(cell)
    if place is None:
        return None
    if place.kind == "jewel" and state.holder(place.index) is not None:
        return f"{place.where} pocket"
    return place.name


def _near(words: MazeWords, state: MazeState, cell: tuple[int, int]) -> str | None:
    """The place next to ``cell`` (one step away), if exactly one is."""
    names = {
        _maze_place_name(words, state, p.cell)
        for p in words.places()
        if abs(p.cell[0] - cell[0]) + abs(p.cell[1] - cell[1]) == 1
    }
    names.discard(None)
    return names.pop() if len(names) == 1 else None


def _main_direction(delta_row: int, delta_col: int) -> list[str]:
    """The larger component of a displacement (the vertical one on a tie)."""
    if abs(delta_row) >= abs(delta_col):
        return directions(delta_row, 0)
    return directions(0, delta_col)


def _maze_clause(words: MazeWords, b: MazeState, c: MazeState, agent: str) -> list[str]:
    """The forms of one player's clause, longest first."""
    start, end = b.position(agent), c.position(agent)
    delta = (end[0] - start[0], end[1] - start[1])
    ways = []  # "moves up and right", then "moves up" when that is shorter
    for dirs in (directions(*delta), _main_direction(*delta)):
        phrase = f"moves {' and '.join(dirs)}" if dirs else ""
        if phrase and phrase not in ways:
            ways.append(phrase)
    place = _maze_place_name(words, c, end)
    got = c.jewel(agent) if c.jewel(agent) != b.jewel(agent) else 0
    a = agent

    if got:
        jewel = words.jewel_name(got)
        if place is not None and place.endswith(("button", "exit")):
            return [
                f"{a} collects {jewel}, then moves to {place}",
                f"{a} collects {jewel}, then {place}",
            ]
        towards = set(
            directions(
                words.layout.jewels[got - 1][0] - start[0],
                words.layout.jewels[got - 1][1] - start[1],
            )
        )
        if not towards <= set(directions(*delta)):
            # It went for the jewel and came back another way: say so in that order.
            return [*(f"{a} collects {jewel}, then {w}" for w in ways), f"{a} collects {jewel}"]
        forms = [f"{a} {w} to collect {jewel}" for w in ways[:1]]
        forms += [f"{a} {w}, collecting {jewel}" for w in ways]
        return [*forms, f"{a} collects {jewel}"]
    if not ways:
        if place is not None:
            verb = "stays on" if place.endswith("button") else "waits at"
            return [f"{a} {verb} {place}", f"{a} waits"]
        return [f"{a} stays", f"{a} waits"]
    if place is not None:
        if place.endswith("exit") and c.jewel(agent):
            return [*(f"{a} {w} to reach {place}" for w in ways), f"{a} reaches {place}"]
        if place.endswith("door"):
            doorway = place.replace("door", "doorway")
            return [*(f"{a} {w} into {doorway}" for w in ways), f"{a} enters {doorway}"]
        return [*(f"{a} {w} to {place}" for w in ways), f"{a} goes to {place}"]
    left = _maze_place_name(words, b, start)
    if left is not None and left.endswith("button") and abs(delta[0]) + abs(delta[1]) <= 2:
        # A step or two off a button: that it left the button is the news.
        return [*(f"{a} {w}, leaving {left}" for w in ways), f"{a} leaves {left}"]
    near = _near(words, c, end)
    if near is not None:
        return [*(f"{a} {w} next to {near}" for w in ways), *_ways_named(a, ways)]
    return _ways_named(a, ways)


def _ways_named(agent: str, ways: Sequence[str]) -> list[str]:
    """``agent`` followed by each movement phrase."""
    return [f"{agent} {w}" for w in ways]


def narrate_maze(
    state_b: Any, state_c: Any, words: MazeWords | None = None, max_words: int = MAX_WORDS
) -> str:
    """What happened in the maze between two landmark states, in at most ``max_words`` words.

    Parameters
    ----------
    state_b, state_c : MazeState or state vector
        The earlier and the later landmark state.
    words : MazeWords, optional
        The maze's words (its layout); default :class:`MazeWords`.
    max_words : int
        The word limit.

    Returns
    -------
    str
        One sentence, a clause per player (``"H ...; R ..."``).

    Examples
    --------
    >>> narrate_maze([1, 4, 0, 4, 8, 1], [5, 1, 0, 8, 6, 1])
    'H moves down next to lower door; R moves down to lower button.'
    """
    words = words or MazeWords()
    b, c = words.state(state_b), words.state(state_c)
    if (b.h, b.r, b.h_jewel, b.r_jewel) == (c.h, c.r, c.h_jewel, c.r_jewel):
        return "H and R stay where they are."
    clauses = [_maze_clause(words, b, c, agent) for agent in AGENTS]
    return fit_clauses(clauses, max_words)
