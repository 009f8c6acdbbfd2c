"""An Overcooked kitchen in words: the game description, one state, what happened between two.

Paper: Sec. IV-C, App. B on real teams (beyond the paper).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stratexplain.narration.narrator import MAX_WORDS, fit_clauses
from stratexplain.tasks.overcooked.encoding import (
    AGENTS,
    COOK_TIME,
    ITEMS,
    PLAYER_FIELDS,
    check_vectors,
    episode_identity,
    pot_status,
)
from stratexplain.tasks.overcooked.layouts import PAPER_NAMES, Layout

__all__ = ["OvercookedWords", "narrate_overcooked"]

_FACING = ("up", "down", "right", "left")
_FACING_STEP = ((0, -1), (0, 1), (1, 0), (-1, 0))  # Direction.ALL_DIRECTIONS, y down
_STAGE_WORDS = dict(
    enumerate(
        (
            "its first onion is about to go in",
            "one onion in",
            "two onions in",
            "cooking",
            "ready to plate",
            "plated",
            "served",
        )
    )
)
_ARTICLE = {"onion": "an onion", "dish": "a dish", "soup": "a soup"}


def _cells(layout: Layout, letter: str) -> list[tuple[int, int]]:
    return [
        (x, y)
        for y, row in enumerate(layout.grid)
        for x, _ in enumerate(row)
        if layout.terrain(x, y) == letter
    ]


def _list(cells: list[tuple[int, int]]) -> str:
    return ", ".join(f"({x}, {y})" for x, y in cells)


@dataclass(frozen=True)
class _View:
    """The parts of a state vector the words need."""

    positions: tuple[tuple[int, int], ...]
    facing: tuple[int, ...]
    held: tuple[int, ...]
    onions: tuple[int, ...]
    ticks: tuple[int, ...]
    counters: tuple[int, ...]
    soup_pot: int
    stage: int

    @classmethod
    def of(cls, state: np.ndarray, layout: Layout) -> _View:
        v = check_vectors(state, layout)[0].astype(int)
        w = len(PLAYER_FIELDS)
        base = len(AGENTS) * w
        n_pots = len(layout.pots)
        return cls(
            positions=tuple((int(v[p * w]), int(v[p * w + 1])) for p in range(len(AGENTS))),
            facing=tuple(int(v[p * w + 2]) for p in range(len(AGENTS))),
            held=tuple(int(v[p * w + 3]) for p in range(len(AGENTS))),
            onions=tuple(int(v[base + 2 * j]) for j in range(n_pots)),
            ticks=tuple(int(v[base + 2 * j + 1]) for j in range(n_pots)),
            counters=tuple(
                int(c) for c in v[base + 2 * n_pots : base + 2 * n_pots + len(layout.counters)]
            ),
            soup_pot=int(v[-2]),
            stage=int(v[-1]),
        )


@dataclass(frozen=True)
class OvercookedWords:
    """One kitchen's words for the prompts and the template narrator.

    Parameters
    ----------
    layout : Layout
    """

    layout: Layout

    def game_description(self) -> str:
        """The system prompt: the kitchen, its places, the rules and the players."""
        room = self.layout
        rows = "\n".join(f"  y={y}: {row}" for y, row in enumerate(room.grid))
        pots = "; ".join(
            f"the {name} at ({x}, {y})"
            for name, (x, y) in zip(room.pot_names, room.pots, strict=True)
        )
        return (
            f"You are explaining how two people played Overcooked together in the kitchen "
            f"{PAPER_NAMES[room.name]} (layout {room.name}), {room.width} squares wide and "
            f"{room.height} high. Squares are (x, y), x to the right, y down, (0, 0) top left. "
            "The grid, one row per y (X counter, O onion dispenser, D dish dispenser, P pot, "
            "S serving window, 1 and 2 the players' start squares, blank floor):\n"
            f"{rows}\n"
            f"Onion dispensers at {_list(_cells(room, 'O'))}; dish dispenser at "
            f"{_list(_cells(room, 'D'))}; serving window at {_list(_cells(room, 'S'))}; pots: "
            f"{pots}.\n"
            "Two players, Player 1 (P1, starting on square 1) and Player 2 (P2), walk on the "
            "floor, one square a step, and interact with the square they face: take an onion or a dish from a dispenser, put an item on a counter "
            "or take it back, put an onion into a pot. A pot with three onions cooks a soup for "
            f"{COOK_TIME} steps; a player holding a dish then plates it and hands it in at the "
            "serving window for 5 points. A player holds one item at a time. The team has about "
            "three minutes to serve as many soups as it can."
        )

    def _player(self, view: _View, p: int) -> str:
        x, y = view.positions[p]
        held = ITEMS[view.held[p]]
        holding = "holding nothing" if held == "nothing" else f"holding {_ARTICLE[held]}"
        return (
            f"{AGENTS[p]} is at ({x}, {y}) in the {self.layout.region(x, y)}, facing "
            f"{_FACING[view.facing[p]]}, {holding}."
        )

    def _pot(self, view: _View, j: int) -> str:
        name = self.layout.pot_names[j]
        status = pot_status(view.onions[j], view.ticks[j])
        if status == "empty":
            return f"The {name} is empty."
        if status == "filling":
            return f"The {name} has {view.onions[j]} of 3 onions."
        if status == "cooking":
            return f"The {name} is cooking ({view.ticks[j]} of {COOK_TIME} steps)."
        return f"The {name} has a soup ready to plate."

    def describe_state(self, state: np.ndarray) -> str:
        """Where each player is, what it holds, what the pots and the counters hold."""
        view = _View.of(state, self.layout)
        parts = [self._player(view, p) for p in range(len(AGENTS))]
        parts += [self._pot(view, j) for j in range(len(self.layout.pots))]
        items = [
            f"{_ARTICLE[ITEMS[c]]} at ({x}, {y})"
            for c, (x, y) in zip(view.counters, self.layout.counters, strict=True)
            if c
        ]
        parts.append(
            "On the counters: " + "; ".join(items) + "." if items else "The counters are clear."
        )
        if view.soup_pot >= 0 and view.stage >= 0:
            pot = self.layout.pot_names[view.soup_pot]
            parts.append(f"The soup followed is the {pot}'s: {_STAGE_WORDS[view.stage]}.")
        return " ".join(parts)

    def narrate(self, state_b: np.ndarray, state_c: np.ndarray, max_words: int = MAX_WORDS) -> str:
        """See :func:`narrate_overcooked`."""
        return narrate_overcooked(state_b, state_c, self.layout, max_words=max_words)


def _nearest(layout: Layout, letter: str, pos: tuple[int, int]) -> tuple[int, int]:
    return min(_cells(layout, letter), key=lambda c: abs(c[0] - pos[0]) + abs(c[1] - pos[1]))


def _faced(view: _View, p: int) -> tuple[int, int]:
    """The square player ``p`` faces (the one it interacts with)."""
    (x, y), (dx, dy) = view.positions[p], _FACING_STEP[view.facing[p]]
    return (x + dx, y + dy)


def _pot_words(layout: Layout, pot: int, followed: int) -> str:
    """A pot as a caption names it: by its name outside an episode or when it is the followed
    soup's; else ``"the other pot"`` (an episode's text follows its own soup's pot)."""
    if followed < 0 or pot == followed:
        return f"the {layout.pot_names[pot]}"
    return "the other pot"


def _which_pot(layout: Layout, b: _View, c: _View, p: int, changed: list[int]) -> int:
    """Of the pots that ``changed``, the one player ``p`` worked: the pot it faces (after, then
    before), else the followed soup's pot, else the first."""
    for view in (c, b):
        cell = _faced(view, p)
        if cell in layout.pots and layout.pots.index(cell) in changed:
            return layout.pots.index(cell)
    return c.soup_pot if c.soup_pot in changed else changed[0]


def _player_clause(
    layout: Layout, b: _View, c: _View, p: int, pot_filled: list[int], pot_plated: list[int]
) -> list[str] | None:
    """The forms of what player ``p`` did between ``b`` and ``c`` (long to short), or None."""
    name = AGENTS[p]
    followed = c.soup_pot
    before, after = ITEMS[b.held[p]], ITEMS[c.held[p]]
    moved = b.positions[p] != c.positions[p]
    if before != after:
        if after == "soup" and pot_plated:
            pot = _pot_words(layout, _which_pot(layout, b, c, p, pot_plated), followed)
            forms = [f"plates the soup from {pot}", "plates the soup"]
            if pot == "the other pot":
                forms = ["plates the other pot's soup", "plates another soup"]
        elif after in ("onion", "dish"):
            forms = [f"fetches {_ARTICLE[after]}", f"gets {_ARTICLE[after]}"]
        elif after == "soup":
            forms = ["takes a soup", "takes soup"]
        elif before == "onion" and pot_filled:
            pot = _pot_words(layout, _which_pot(layout, b, c, p, pot_filled), followed)
            forms = [f"puts an onion in {pot}", f"fills {pot}", "fills a pot"]
        elif before == "soup":
            forms = ["serves the soup", "serves"]
        else:
            forms = [f"puts down {_ARTICLE[before]}", f"drops {_ARTICLE[before]}"]
    elif after in ("onion", "dish"):
        nearest = layout.pots.index(_nearest(layout, "P", c.positions[p]))
        verb = "carries an onion" if after == "onion" else "brings a dish"
        if followed < 0 or nearest == followed:
            forms = [f"{verb} to {_pot_words(layout, nearest, followed)}", verb]
        else:
            forms = [verb]
    elif after == "soup":
        forms = ["carries the soup to the window", "carries soup"]
    elif moved:
        x, y = c.positions[p]
        forms = [f"moves to the {layout.region(x, y)}", "moves"]
    else:
        return None
    return [f"{name} {f}" for f in forms]


def _held_clause(view: _View, p: int) -> list[str]:
    held = ITEMS[view.held[p]]
    if held == "nothing":
        return [f"{AGENTS[p]} holds nothing", f"{AGENTS[p]} empty-handed"]
    return [f"{AGENTS[p]} holds {_ARTICLE[held]}", f"{AGENTS[p]} has {held}"]


def _another_episode(layout: Layout, c: _View, max_words: int) -> str:
    """The later landmark of a pair from two different soup episodes, said as such: where its own
    soup stands and what each player holds, no change claimed between the two."""
    pot = layout.pot_names[c.soup_pot]
    stage = _STAGE_WORDS[c.stage] if c.stage >= 0 else "under way"
    which = f" ({pot})" if len(layout.pots) > 1 else ""
    clauses = [
        [
            f"in another soup's episode{which}, the soup: {stage}",
            f"another soup{which}: {stage}",
            f"another soup: {stage}",
        ],
        *(_held_clause(c, p) for p in range(len(AGENTS))),
    ]
    return fit_clauses(clauses, max_words)


def narrate_overcooked(
    state_b: np.ndarray, state_c: np.ndarray, layout: Layout, max_words: int = MAX_WORDS
) -> str:
    """What happened between two states of a kitchen, in at most ``max_words`` words.

    A clause per player (what it fetched, put into a pot, plated or served, or where it carried
    what it holds), then what the pots did (started cooking, ready). In a soup episode the text
    follows the episode's own soup: only its pot is named (``"the other pot"`` else), and only its
    pot's changes are told. Two states of two different soup episodes (other ``soup.trial``,
    ``soup.start`` or ``soup.pot``: consecutive landmarks are often medoids of different
    episodes) have no change between them to tell: the text says it is another soup's episode and
    describes the second state (its soup's stage, what each player holds). When nothing changed,
    "Both players wait.". Players are named ``P1`` and ``P2`` throughout.

    Examples
    --------
    >>> from stratexplain.tasks.overcooked.dataset import trial_layout
    >>> from stratexplain.tasks.overcooked.encoding import state_columns
    >>> room = trial_layout("cramped_room")
    >>> b = np.full(len(state_columns(room)), -1.0)
    >>> b[[0, 1, 2, 3, 5, 6, 7, 8, 10]] = [1, 1, 0, 0, 3, 1, 0, 0, 0]  # squares, an empty pot
    >>> b[12:-5] = 0  # clear counters
    >>> c = b.copy(); c[3] = 1  # P1 now holds an onion
    >>> narrate_overcooked(b, c, room)
    'P1 fetches an onion.'
    """
    b, c = _View.of(state_b, layout), _View.of(state_c, layout)
    first, second = episode_identity(state_b), episode_identity(state_c)
    if first is not None and second is not None and first != second:
        return _another_episode(layout, c, max_words)
    filled = [j for j in range(len(layout.pots)) if c.onions[j] > b.onions[j]]
    plated = [j for j in range(len(layout.pots)) if b.onions[j] > 0 and c.onions[j] < b.onions[j]]
    clauses = []
    for p in range(len(AGENTS)):
        forms = _player_clause(layout, b, c, p, filled, plated)
        if forms is not None:
            clauses.append(forms)
    for j, name in enumerate(layout.pot_names):
        if c.soup_pot >= 0 and j != c.soup_pot:
            continue  # an episode's text follows its own soup's pot
        was, now = pot_status(b.onions[j], b.ticks[j]), pot_status(c.onions[j], c.ticks[j])
        if now == was or now in ("empty", "filling"):
            continue
        verb = "starts cooking" if now == "cooking" else "has a soup ready"
        clauses.append([f"the {name} {verb}", f"{name} {verb.split()[-1]}"])
    if not clauses:
        return "Both players wait."
    return fit_clauses(clauses, max_words)
