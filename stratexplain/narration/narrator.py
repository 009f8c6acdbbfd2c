"""The template narrator: a deterministic answer to a landmark description prompt.

It reads the two landmark states themselves (not the prompt's text) and says, in the style of the
paper's example answer, what each agent did between them, in at most :data:`MAX_WORDS` (14)
words, as the prompt asks for fewer than 15:

- maze: per player, the direction of its displacement (up/down, left/right), the place it ends
  on, named upper/lower, and the event: it collects a jewel, reaches a button or an exit, waits;
- social navigation: who crosses the middle first, who yields (slows down or waits), and on
  which side the agents pass (swerve left/right; pass each other on the left/right).

Every clause comes in a long form and shorter ones that drop detail (the smaller component of a
diagonal move, then the direction, keeping the event); the combination that fits the word limit
with the least shortening is chosen, so the text is deterministic and always short enough. When
even the shortest forms are too long, the last clauses are left out.

Examples
--------
>>> from stratexplain.tasks.maze_game import MazeState
>>> narrate_maze(MazeState(h=(2, 3), r=(7, 5)), MazeState(h=(1, 4), r=(3, 8), r_jewel=1))
'H moves up to upper button; R moves up and right, collecting upper jewel.'
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from stratexplain.narration.prompts import MazeWords, SocialNavWords, TaskWords
from stratexplain.tasks.maze_game import AGENTS, MazeState

__all__ = [
    "MAX_WORDS",
    "NARRATORS",
    "directions",
    "narrate",
    "narrate_maze",
    "narrate_socialnav",
    "word_count",
]

MAX_WORDS = 14
"""The longest answer: the prompt asks for fewer than 15 words."""

_WORD = re.compile(r"[A-Za-z0-9]+(?:'[a-z]+)?")


def word_count(text: str) -> int:
    """Number of words (runs of letters and digits; ``"J1"`` is one word).

    Examples
    --------
    >>> word_count("H moves up to upper button; R waits.")
    8
    """
    return len(_WORD.findall(text))


def _pick(
    clauses: Sequence[Sequence[str]], join: Callable[[Sequence[str]], str], max_words: int
) -> str:
    """The combination of clause forms (each list: longest first) that fits with least shortening."""
    best, best_key = None, None
    for choice in itertools.product(*(range(len(c)) for c in clauses)):
        text = join([c[i] for c, i in zip(clauses, choice, strict=True)])
        n = word_count(text)
        if n > max_words:
            continue
        # The least shortening, spread over the clauses; then the most words; then shorten later
        # clauses before earlier ones.
        key = (-sum(choice), -max(choice), n, tuple(-i for i in choice))
        if best_key is None or key > best_key:
            best, best_key = text, key
    if best is None:  # too much happened: leave out the last clauses
        return _pick(clauses[:-1], join, max_words) if len(clauses) > 1 else join([clauses[0][-1]])
    return best


def _sentence(parts: Sequence[str]) -> str:
    text = "; ".join(p for p in parts if p)
    return text[0].upper() + text[1:] + "." if text else ""


# -- the maze -------------------------------------------------------------------------------------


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
    return _pick(clauses, _sentence, max_words)


# -- social navigation ------------------------------------------------------------------------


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
    return _pick(clauses, _sentence, max_words)


NARRATORS: dict[str, Callable[..., str]] = {"maze": narrate_maze, "socialnav": narrate_socialnav}
"""The template narrator of each task, by the task's name."""


def narrate(words: TaskWords, state_b: Any, state_c: Any, max_words: int = MAX_WORDS) -> str:
    """The template narrator's text for a landmark pair of the task described by ``words``."""
    if words.task not in NARRATORS:
        raise ValueError(f"words.task: got {words.task!r}; expected one of {sorted(NARRATORS)}")
    return NARRATORS[words.task](state_b, state_c, words=words, max_words=max_words)
