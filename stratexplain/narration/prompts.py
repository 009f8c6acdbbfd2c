"""The prompts of paper Sec. IV-C and appendix B, generated from each task's own definition.

Two prompts per task, as in the paper:

- the **game description** (the system prompt of a conversation): the board and its convention,
  every object with its position, then the rules;
- the **landmark description** for a pair of landmark states: State B, State C, then
  :data:`LANDMARK_INSTRUCTION`.

A task's prompts come from a *words* object (:class:`MazeWords`, :class:`SocialNavWords`) that
reads the task's constants, so a change of the layout or the scenario changes the prompts. The same
object describes single states, which the landmark prompt and the template narrator
(:mod:`stratexplain.narration.narrator`) share.

The maze is described in the package's convention: ``(row, col)`` 0-indexed with row 0 on top.
The paper's appendix lists the same layout shifted by one (1-indexed), with three positions one row
off again; our prompts are generated from the layout instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from stratexplain.tasks.maze_game import LAYOUT, Cell, MazeLayout, MazeState, state_from_vector

__all__ = [
    "LANDMARK_INSTRUCTION",
    "SOCIALNAV_AGENTS",
    "MazeWords",
    "Place",
    "SocialNavWords",
    "TaskWords",
    "compass",
    "task_words",
]

LANDMARK_INSTRUCTION = (
    "Describe succinctly (<15 words) and intuitively in present tense what happened to get from "
    "State B to State C."
)
"""The closing sentence of every landmark description prompt (paper, appendix B)."""

SOCIALNAV_AGENTS: tuple[str, str, str] = ("1", "2", "3")
"""The agents of social navigation, in state order."""


@runtime_checkable
class TaskWords(Protocol):
    """What narration needs from a task: its name and its two prompts.

    Attributes
    ----------
    task : str
        The task's name (``"maze"``, ``"socialnav"``); selects the template narrator.
    """

    task: str

    def game_description(self) -> str:
        """The game description prompt (the system prompt)."""
        ...

    def landmark_prompt(self, state_b: Any, state_c: Any) -> str:
        """The landmark description prompt for a pair of landmark states."""
        ...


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
    """The collaborative maze in words: game description and landmark description prompts.

    Parameters
    ----------
    layout : MazeLayout
        The maze (default: the package's layout, Co-GAIL's level 1).
    max_steps : int, optional
        A step limit to state in the rules (omitted when None).

    Examples
    --------
    >>> words = MazeWords()
    >>> print(words.game_description().splitlines()[3])
    - J1 is the upper jewel at row 2, column 8
    >>> from stratexplain.tasks.maze_game import MazeState
    >>> words.describe_state(MazeState(h=(1, 4), r=(3, 8), r_jewel=1))
    'H is on the upper button at row 1, column 4. R is in the upper doorway at row 3, column 8, carrying the upper jewel. The upper door is open; the lower door is closed.'
    """

    layout: MazeLayout = LAYOUT
    max_steps: int | None = None
    task: str = field(default="maze", init=False)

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
        """One sentence on where ``agent`` is and what it carries."""
        cell = state.position(agent)
        place = self.place_at(cell)
        if place is None:
            where = f"is at {_rc(cell)}"
        elif place.kind == "door":
            where = f"is in the {place.where} doorway at {_rc(cell)}"
        elif place.kind == "jewel" and state.holder(place.index) is not None:
            where = f"is in the {place.where} jewel's pocket at {_rc(cell)}"
        else:
            where = f"is on the {place.name} at {_rc(cell)}"
        jewel = state.jewel(agent)
        carrying = f", carrying the {self.jewel_name(jewel)}" if jewel else ""
        return f"{agent} {where}{carrying}."

    def describe_state(self, state: MazeState | Sequence[float] | np.ndarray) -> str:
        """Both players, what they carry, and which doors are open (someone on the button)."""
        s = self.state(state)
        doors = []
        for i, button in enumerate(self.layout.buttons, start=1):
            is_open = button in (s.h, s.r)
            doors.append(f"the {self.place(f'D{i}').name} is {'open' if is_open else 'closed'}")
        door_text = "; ".join(doors)
        return " ".join(
            [
                self.describe_player(s, "H"),
                self.describe_player(s, "R"),
                door_text[0].upper() + door_text[1:] + ".",
            ]
        )

    # -- the two prompts ----------------------------------------------------------------------

    def game_description(self) -> str:
        """The game description prompt: grid and convention, objects, walls, rules.

        Every position comes from :attr:`layout`; walls are listed row by row.
        """
        rows, cols = self.layout.shape
        lines = [
            f"Two players, H (the human) and R (the robot), play a game together on a grid of "
            f"{rows} rows and {cols} columns. Rows are numbered from 0 at the top to {rows - 1} at "
            f"the bottom, columns from 0 at the left to {cols - 1} at the right: row 0, column 0 is "
            f"the top left corner. At the start of the game:",
            f"- H is Player H, the human, at {_rc(self.layout.starts[0])}",
            f"- R is Player R, the robot, at {_rc(self.layout.starts[1])}",
        ]
        order = {"jewel": 0, "door": 1, "button": 2, "exit": 3}
        for p in sorted(self.places(), key=lambda p: (order[p.kind], p.index)):
            lines.append(f"- {p.code} is the {p.name} at {_rc(p.cell)}")
        lines.append("Walls fill these cells (no player can enter them):")
        for r in range(rows):
            wall_cols = [int(c) for c in np.flatnonzero(self.layout.walls[r])]
            if wall_cols:
                lines.append(f"- row {r}: columns {_number_list(wall_cols)}")
        lines.append("")
        lines.append(self.rules())
        return "\n".join(lines)

    def rules(self) -> str:
        """The rules paragraph, with the positions of the layout."""
        j = [self.place(f"J{i}") for i in (1, 2)]
        d = [self.place(f"D{i}") for i in (1, 2)]
        b = [self.place(f"B{i}") for i in (1, 2)]
        e = [self.place(f"E{i}") for i in (1, 2)]

        def at(p: Place) -> str:
            return f"the {p.name} ({_rc(p.cell)})"

        sentences = [
            "Rules of the game.",
            f"{at(j[0])[0].upper()}{at(j[0])[1:]} lies behind {at(d[0])}, and {at(j[1])} lies "
            f"behind {at(d[1])}.",
            f"A door is open only while a player stands on its button: {at(b[0])} opens the "
            f"{d[0].name} and {at(b[1])} opens the {d[1].name}, so one player holds a button while "
            f"the other fetches the jewel behind its door.",
            "A closed door cannot be entered, but a player already in a doorway can always step out.",
            "At every step both players move at the same time, one cell up, down, left or right, or "
            "stay where they are; nobody can enter a wall, and the two players never share a cell "
            "or swap places.",
            "A player collects a jewel by stepping onto it and carries it from then on. A player "
            "who carries a jewel cannot collect the other one, so each player collects one jewel "
            "and helps the partner collect the other.",
            f"Once both jewels are collected, one player goes to {at(e[0])} and the other to "
            f"{at(e[1])}.",
            "The game is won when both players, each carrying a jewel, stand on different exits at "
            "the same time.",
        ]
        if self.max_steps is not None:
            sentences.append(
                f"The game is lost if it is not won within {int(self.max_steps)} steps."
            )
        return " ".join(sentences)

    def landmark_prompt(self, state_b: Any, state_c: Any) -> str:
        """The landmark description prompt for the landmark pair (State B, State C).

        Examples
        --------
        >>> from stratexplain.tasks.maze_game import MazeState
        >>> prompt = MazeWords().landmark_prompt(MazeState(h=(2, 3), r=(7, 5)), MazeState(h=(1, 4), r=(3, 8), r_jewel=1))
        >>> prompt.startswith("This is State B. H is at row 2, column 3.")
        True
        """
        return _landmark_prompt(self.describe_state(state_b), self.describe_state(state_c))


def _landmark_prompt(b: str, c: str) -> str:
    return f"This is State B. {b} Next comes a different state, State C. {c} {LANDMARK_INSTRUCTION}"


# -- social navigation --------------------------------------------------------------------------

_NUMBERS = {2: "Two", 3: "Three", 4: "Four", 5: "Five"}
_COMPASS = (
    "east",
    "north-east",
    "north",
    "north-west",
    "west",
    "south-west",
    "south",
    "south-east",
)


def compass(psi: float) -> str:
    """The compass direction of heading ``psi`` (radians, 0 east, counter-clockwise)."""
    sector = int(round((float(psi) % (2 * math.pi)) / (math.pi / 4))) % 8
    return _COMPASS[sector]


def _xy(p: Sequence[float]) -> str:
    return f"({p[0]:.1f}, {p[1]:.1f})"


def _socialnav_defaults(scenario: Any | None) -> dict[str, Any]:
    """Starts, goals, headings, speeds and limits of a social-navigation scenario.

    ``scenario`` is a :class:`stratexplain.tasks.socialnav.Scenario` (or anything with its
    ``starts``, ``goals``, ``speed_bounds``, ``proximity`` and ``duration``); None means the
    nominal scenario of :mod:`stratexplain.tasks.socialnav`.
    """
    if scenario is None:
        from stratexplain.tasks.socialnav import NOMINAL

        scenario = NOMINAL
    starts = np.asarray(scenario.starts, dtype=float)
    return {
        "starts": tuple((float(a), float(b)) for a, b in starts[:, :2]),
        "speeds": tuple(float(v) for v in starts[:, 2]),
        "headings": tuple(float(p) for p in starts[:, 3]),
        "goals": tuple((float(a), float(b)) for a, b in np.asarray(scenario.goals, dtype=float)),
        "speed_range": tuple(float(v) for v in scenario.speed_bounds),
        "min_distance": float(scenario.proximity),
        "horizon": float(scenario.duration),
    }


@dataclass(frozen=True)
class SocialNavWords:
    """Social navigation in words: three unicycle agents crossing paths.

    A state is the vector ``(px, py, v, psi)`` of agent 1, then agent 2, then agent 3 (12 numbers;
    positions in metres, ``v`` in m/s, heading ``psi`` in radians, 0 along +x, counter-clockwise).

    Every value not given comes from ``scenario``.

    Parameters
    ----------
    scenario : stratexplain.tasks.socialnav.Scenario, optional
        The game; default the nominal scenario (:data:`stratexplain.tasks.socialnav.NOMINAL`).
    starts, goals : sequence of (x, y), optional
        Each agent's start and goal.
    headings, speeds : sequence of float, optional
        Initial headings (radians) and speeds (m/s).
    min_distance : float, optional
        The distance the agents try to keep from each other (m).
    speed_range : (float, float), optional
        The speeds the agents keep to (m/s).
    horizon : float, optional
        Duration of the game (s).

    Examples
    --------
    >>> words = SocialNavWords()
    >>> words.describe_state([-3, 0, 0.05, 0, -0.1, 3, 0.1, -1.5708, 0.1, -3, 0.1, 1.5708])
    'Agent 1 is at (-3.0, 0.0), heading east at 0.05 m/s. Agent 2 is at (-0.1, 3.0), heading south at 0.10 m/s. Agent 3 is at (0.1, -3.0), heading north at 0.10 m/s.'
    """

    scenario: Any | None = field(default=None, repr=False)
    starts: tuple[tuple[float, float], ...] | None = None
    goals: tuple[tuple[float, float], ...] | None = None
    headings: tuple[float, ...] | None = None
    speeds: tuple[float, ...] | None = None
    min_distance: float | None = None
    speed_range: tuple[float, float] | None = None
    horizon: float | None = None
    agents: tuple[str, ...] = SOCIALNAV_AGENTS
    task: str = field(default="socialnav", init=False)

    def __post_init__(self) -> None:
        given = (
            self.starts,
            self.goals,
            self.headings,
            self.speeds,
            self.min_distance,
            self.speed_range,
            self.horizon,
        )
        defaults = _socialnav_defaults(self.scenario) if any(v is None for v in given) else {}
        for name in ("min_distance", "horizon"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, defaults[name])
        if self.speed_range is None:
            object.__setattr__(self, "speed_range", defaults["speed_range"])
        for name in ("starts", "goals"):
            value = getattr(self, name)
            value = defaults[name] if value is None else value
            arr = np.asarray(value, dtype=float)
            if arr.shape != (len(self.agents), 2) or not np.all(np.isfinite(arr)):
                raise ValueError(
                    f"{name}: got {value!r}; expected {len(self.agents)} finite (x, y) pairs"
                )
            object.__setattr__(self, name, tuple((float(a), float(b)) for a, b in arr))
        for name in ("headings", "speeds"):
            value = getattr(self, name)
            value = defaults[name] if value is None else value
            arr = np.asarray(value, dtype=float)
            if arr.shape != (len(self.agents),) or not np.all(np.isfinite(arr)):
                raise ValueError(
                    f"{name}: got {value!r}; expected {len(self.agents)} finite numbers"
                )
            object.__setattr__(self, name, tuple(float(a) for a in arr))
        if not self.min_distance > 0:
            raise ValueError(f"min_distance: got {self.min_distance!r}; expected a distance > 0")
        if not self.horizon > 0:
            raise ValueError(f"horizon: got {self.horizon!r}; expected a duration > 0 (s)")

    def state(self, state: Sequence[float] | np.ndarray) -> np.ndarray:
        """The state as an array of shape (3, 4): one row ``(px, py, v, psi)`` per agent."""
        arr = np.asarray(state, dtype=float)
        n = len(self.agents)
        if arr.shape not in ((4 * n,), (n, 4)) or not np.all(np.isfinite(arr)):
            raise ValueError(
                f"state: got an array of shape {arr.shape}; expected {4 * n} finite numbers "
                f"(px, py, v, psi) per agent"
            )
        return arr.reshape(n, 4)

    def describe_state(self, state: Sequence[float] | np.ndarray) -> str:
        """Where each agent is, where it heads and how fast."""
        s = self.state(state)
        return " ".join(
            f"Agent {a} is at {_xy(row[:2])}, heading {compass(row[3])} at {row[2]:.2f} m/s."
            for a, row in zip(self.agents, s, strict=True)
        )

    def game_description(self) -> str:
        """The game description prompt: the plane, each agent's start and goal, the rules."""
        lines = [
            f"{_NUMBERS.get(len(self.agents), str(len(self.agents)))} agents, called "
            f"{', '.join(self.agents[:-1])} and {self.agents[-1]}, move "
            f"on an open plane. Positions are (x, y) in metres, x to the east and y to the north; "
            f"headings are compass directions. At the start:",
        ]
        for a, start, goal, psi, v in zip(
            self.agents, self.starts, self.goals, self.headings, self.speeds, strict=True
        ):
            lines.append(
                f"- Agent {a} is at {_xy(start)}, heading {compass(psi)} at {v:.2f} m/s; its goal "
                f"is {_xy(goal)}"
            )
        lines.append("")
        crossings = []
        for i in range(len(self.agents)):
            for j in range(i + 1, len(self.agents)):
                di, dj = self.direction(i), self.direction(j)
                kind = "towards each other" if float(di @ dj) < -0.5 else "across each other's path"
                crossings.append(f"agents {self.agents[i]} and {self.agents[j]} travel {kind}")
        lines.append(
            "Rules of the game. Each agent drives like a unicycle: it speeds up or slows down and "
            f"turns, and keeps its speed between {self.speed_range[0]:g} and "
            f"{self.speed_range[1]:g} m/s. Each agent wants to be at its goal at the end of the "
            f"game, after {self.horizon:g} seconds, while moving as little and as slowly as it "
            f"can and staying more than {self.min_distance:g} m away from every other agent. "
            f"The straight paths cross near the middle ({'; '.join(crossings)}), so at each "
            "crossing one agent goes first while the other yields, and agents pass each other on "
            "their left or right side."
        )
        return "\n".join(lines)

    def landmark_prompt(self, state_b: Any, state_c: Any) -> str:
        """The landmark description prompt for the landmark pair (State B, State C)."""
        return _landmark_prompt(self.describe_state(state_b), self.describe_state(state_c))

    # -- geometry shared with the narrator ------------------------------------------------------

    def direction(self, i: int) -> np.ndarray:
        """Unit vector from agent ``i``'s start (0-based index) to its goal."""
        d = np.subtract(self.goals[i], self.starts[i])
        return d / np.linalg.norm(d)


def task_words(task: str | TaskWords, **options: Any) -> TaskWords:
    """The words object of a task: ``"maze"``, ``"socialnav"``, or a :class:`TaskWords` itself.

    Examples
    --------
    >>> task_words("maze").task
    'maze'
    """
    if isinstance(task, str):
        known = {"maze": MazeWords, "socialnav": SocialNavWords}
        if task not in known:
            raise ValueError(
                f"task: got {task!r}; expected one of {sorted(known)} or a TaskWords object"
            )
        return known[task](**options)
    if isinstance(task, TaskWords):
        if options:
            raise ValueError(
                f"options: got {sorted(options)} with a TaskWords object; expected none"
            )
        return task
    raise ValueError(
        f"task: got {type(task).__name__}; expected one of ['maze', 'socialnav'] or a TaskWords object"
    )
