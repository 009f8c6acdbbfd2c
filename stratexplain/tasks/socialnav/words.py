"""Social navigation in words: the game description, states, and the template narrator.

Every value of the prompts (starts, goals, speed limits, the distance the agents keep) comes from
the scenario, so a change of the scenario changes the prompts. The template narrator
(:func:`narrate_socialnav`) says who crosses the middle first, who yields (slows down or waits),
and on which side the agents pass (swerve left/right; pass each other on the left/right).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from stratexplain.narration.narrator import MAX_WORDS, fit_clauses

__all__ = ["AGENT_NAMES", "SocialNavWords", "compass", "narrate_socialnav"]

AGENT_NAMES: tuple[str, str, str] = ("1", "2", "3")
"""The agents of social navigation as the prompts name them, in state order."""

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
        from stratexplain.tasks.socialnav.game import NOMINAL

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
    agents: tuple[str, ...] = AGENT_NAMES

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

    # -- geometry shared with the narrator ------------------------------------------------------

    def direction(self, i: int) -> np.ndarray:
        """Unit vector from agent ``i``'s start (0-based index) to its goal."""
        d = np.subtract(self.goals[i], self.starts[i])
        return d / np.linalg.norm(d)


def _agent_list(names: Sequence[str]) -> str:
    if len(names) == 1:
        return f"agent {names[0]}"
    return "agents " + ", ".join(names[:-1]) + " and " + names[-1]


def narrate_socialnav(
    state_b: Any,
    state_c: Any,
    words: SocialNavWords | None = None,
    max_words: int = MAX_WORDS,
    swerve: float = 0.15,
    slow: float = 0.05,
) -> str:
    """Who goes first, who yields and the passing side between two social-navigation states.

    Each agent's progress and lateral offset are measured along its straight path from start to
    goal. An agent *crosses* when it passes the middle of the scenario (the point of its path
    nearest the centroid of all starts and goals); the agents that cross between B and C go first,
    furthest past the middle first. An agent that has not crossed in C while another did *yields*;
    it *slows* when its speed drops by more than ``slow``. Two agents travelling towards each
    other *pass on the left/right* when they have gone past each other between B and C (the side
    on which each sees the other). An agent *swerves* left/right when its lateral offset in C
    exceeds ``swerve`` metres.

    Parameters
    ----------
    state_b, state_c : array of 12 numbers or (3, 4)
        ``(px, py, v, psi)`` per agent.
    words : SocialNavWords, optional
        The scenario (starts and goals); default :class:`SocialNavWords`.
    max_words : int
    swerve, slow : float
        Thresholds (m, m/s).

    Examples
    --------
    >>> b = [-1.5, 0, 0.6, 0, -0.1, 1.5, 0.6, -1.57, 0.1, -1.5, 0.6, 1.57]
    >>> c = [0.8, 0.4, 0.6, 0, -0.4, 0.5, 0.2, -1.57, 0.3, -0.9, 0.3, 1.57]
    >>> narrate_socialnav(b, c)
    'Agent 1 goes first, swerving left; agents 2 and 3 slow down and yield.'
    """
    words = words or SocialNavWords()
    b, c = words.state(state_b), words.state(state_c)
    names = words.agents
    n = len(names)
    starts = np.asarray(words.starts)
    centre = np.vstack([starts, np.asarray(words.goals)]).mean(0)
    dirs = [words.direction(i) for i in range(n)]

    def along(s: np.ndarray, i: int) -> float:
        return float((s[i, :2] - starts[i]) @ dirs[i])

    def lateral(s: np.ndarray, i: int) -> float:
        d = s[i, :2] - starts[i]
        return float(dirs[i][0] * d[1] - dirs[i][1] * d[0])

    def head_on(i: int, j: int) -> bool:
        return float(dirs[i] @ dirs[j]) < -0.5

    middle = [float((centre - starts[i]) @ dirs[i]) for i in range(n)]
    crossed_b = [along(b, i) > middle[i] for i in range(n)]
    crossed_c = [along(c, i) > middle[i] for i in range(n)]
    now = sorted(
        (i for i in range(n) if crossed_c[i] and not crossed_b[i]),
        key=lambda i: -(along(c, i) - middle[i]),
    )
    waiting = [i for i in range(n) if not crossed_c[i]]

    # Agents travelling towards each other that pass each other between B and C, and the side.
    passes: dict[tuple[int, int], str] = {}
    for i, j in itertools.combinations(range(n), 2):
        if not head_on(i, j):
            continue
        gap_b = float((b[j, :2] - b[i, :2]) @ dirs[i])
        gap_c = float((c[j, :2] - c[i, :2]) @ dirs[i])
        if gap_b > 0 >= gap_c:
            rel = c[j, :2] - c[i, :2]
            passes[i, j] = "left" if dirs[i][0] * rel[1] - dirs[i][1] * rel[0] > 0 else "right"

    clauses: list[list[str]] = []
    mentioned: set[int] = set()
    # Who goes first: the agents that cross between B and C, in groups (agents travelling towards
    # each other cross together, and pass each other on a side), furthest past the middle first.
    groups: list[list[int]] = []
    for i in now:
        if groups and all(head_on(i, j) for j in groups[-1]):
            groups[-1].append(i)
        else:
            groups.append([i])
    for rank, group in enumerate(groups):
        who = _agent_list([names[i] for i in sorted(group)])
        single = len(group) == 1
        verb = (
            ("goes first" if single else "go first")
            if rank == 0
            else ("follows" if single else "follow")
        )
        pair = tuple(sorted(group))
        if len(group) == 2 and pair in passes:
            side = passes.pop(pair)
            clauses.append(
                [
                    f"{who} {verb}, passing each other on the {side}",
                    f"{who} {verb}, passing on the {side}",
                ]
            )
        elif single and rank == 0 and abs(lateral(c, group[0])) > swerve:
            side = "left" if lateral(c, group[0]) > 0 else "right"
            clauses.append([f"{who} {verb}, swerving {side}", f"{who} {verb}"])
        else:
            clauses.append([f"{who} {verb}"])
    mentioned.update(now)
    for (i, j), side in passes.items():
        pair = f"agents {names[i]} and {names[j]}"
        clauses.append([f"{pair} pass each other on the {side}", f"{pair} pass on the {side}"])
        mentioned.update((i, j))
    # Who yields: the agents that have not crossed while another did.
    if now:
        slowed = [names[i] for i in waiting if c[i, 2] < b[i, 2] - slow]
        held = [names[i] for i in waiting if names[i] not in slowed]
        if slowed:
            clauses.append(
                [
                    f"{_agent_list(slowed)} slow{'s' if len(slowed) == 1 else ''} down and yield{'s' if len(slowed) == 1 else ''}",
                    f"{_agent_list(slowed)} yield{'s' if len(slowed) == 1 else ''}",
                ]
            )
        if held:
            clauses.append([f"{_agent_list(held)} yield{'s' if len(held) == 1 else ''}"])
        mentioned.update(waiting)
    # Everyone else: how each moves, agents doing the same thing together.
    actions: dict[str, list[str]] = {}
    for i in range(n):
        if i in mentioned:
            continue
        side = lateral(c, i) - lateral(b, i)
        dv = c[i, 2] - b[i, 2]
        if along(c, i) - along(b, i) < 0.05:
            action = "wait"
        elif abs(lateral(c, i)) < abs(lateral(b, i)) - swerve:
            action = "return to the path"
        elif abs(side) > swerve:
            action = f"swerve {'left' if side > 0 else 'right'}"
        elif dv < -slow:
            action = "slow down"
        elif dv > slow:
            action = "speed up"
        elif crossed_b[i]:
            action = "head to the goal"
        else:
            action = "keep going"
        actions.setdefault(action, []).append(names[i])
    for action, who in actions.items():
        if len(who) == 1:
            verb, _, tail = action.partition(" ")
            verb = {
                "wait": "waits",
                "swerve": "swerves",
                "slow": "slows",
                "speed": "speeds",
                "head": "heads",
                "keep": "keeps",
                "return": "returns",
            }[verb]
            tail = tail.replace("the goal", "its goal").replace("the path", "its path")
            clauses.append([f"agent {who[0]} {verb}{' ' + tail if tail else ''}"])
        else:
            clauses.append(
                [
                    f"{_agent_list(who)} {action.replace('the goal', 'their goals').replace('the path', 'their paths')}"
                ]
            )
    return fit_clauses(clauses, max_words)
