"""The five kitchens of the human trials as overcooked-ai MDPs, and the names of their places.

Paper: none (beyond the paper: the kitchens).
Guide: docs/overcooked-data.md.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

from stratexplain._validation import check_choice
from stratexplain.tasks.overcooked._package import import_overcooked
from stratexplain.tasks.overcooked.records import parse_literal

__all__ = ["LAYOUTS", "PAPER_NAMES", "Layout", "layout_of"]

LAYOUTS: tuple[str, ...] = (
    "cramped_room",
    "asymmetric_advantages",
    "coordination_ring",
    "random3",
    "random0",
)
"""The layouts of the recordings, in the order the teams played them."""

PAPER_NAMES: dict[str, str] = {
    "cramped_room": "Cramped Room",
    "asymmetric_advantages": "Asymmetric Advantages",
    "coordination_ring": "Coordination Ring",
    "random3": "Counter Circuit",
    "random0": "Forced Coordination",
}
"""The layouts' names in Carroll et al. (2019)."""

_FILES = {"cramped_room", "asymmetric_advantages", "coordination_ring"}

TERRAIN_WORDS: dict[str, str] = {
    "X": "counter",
    "O": "onion dispenser",
    "D": "dish dispenser",
    "P": "pot",
    "S": "serving window",
    " ": "floor",
}


@dataclass(frozen=True, eq=False)
class Layout:
    """One kitchen: its grid, its overcooked-ai MDP and its places in a fixed order.

    Attributes
    ----------
    name : str
    grid : tuple of str
        The rows as the recordings store them (start tiles ``1`` and ``2`` included).
    mdp : OvercookedGridworld
    pots, counters : tuple of (x, y)
        Pot and counter squares, sorted by (x, y); the state vector has a column per each.
    pot_names : tuple of str
        A name per pot (``"pot"`` on one-pot layouts; ``"left pot"``, ``"top pot"``, ... else).
    """

    name: str
    grid: tuple[str, ...]
    mdp: Any
    pots: tuple[tuple[int, int], ...]
    counters: tuple[tuple[int, int], ...]
    pot_names: tuple[str, ...]

    @property
    def width(self) -> int:
        return len(self.grid[0])

    @property
    def height(self) -> int:
        return len(self.grid)

    def terrain(self, x: int, y: int) -> str:
        """The terrain letter at ``(x, y)`` (``" "`` for floor, start tiles included); ``"X"``
        outside the grid."""
        if 0 <= y < self.height and 0 <= x < self.width:
            c = self.grid[y][x]
            return " " if c in "12" else c
        return "X"

    def place(self, x: int, y: int) -> str:
        """The place at ``(x, y)`` in words, a pot by its name (``"the left pot"``)."""
        c = self.terrain(x, y)
        if c == "P":
            return f"the {self.pot_names[self.pots.index((x, y))]}"
        return f"the {TERRAIN_WORDS[c]}"

    def region(self, x: float, y: float) -> str:
        """The quarter of the kitchen ``(x, y)`` lies in: ``"top left"``, ..."""
        vertical = "top" if y < self.height / 2 else "bottom"
        horizontal = "left" if x < self.width / 2 else "right"
        return f"{vertical} {horizontal}"


def _wall(pos: tuple[int, int], width: int, height: int) -> str | None:
    x, y = pos
    if y == 0:
        return "top"
    if y == height - 1:
        return "bottom"
    if x == 0:
        return "left"
    if x == width - 1:
        return "right"
    return None


def _pot_names(pots: tuple[tuple[int, int], ...], width: int, height: int) -> tuple[str, ...]:
    """Pots named by the wall they stand in, or, sharing one, by where they lie along it."""
    if len(pots) == 1:
        return ("pot",)
    walls = [_wall(p, width, height) for p in pots]
    if len(pots) == 2 and walls[0] != walls[1] and None not in walls:
        return tuple(f"{w} pot" for w in walls)
    (x0, y0), (x1, y1) = pots[0], pots[-1]
    if len(pots) == 2 and abs(x1 - x0) >= abs(y1 - y0):
        return ("left pot", "right pot") if x0 < x1 else ("right pot", "left pot")
    if len(pots) == 2:
        return ("upper pot", "lower pot") if y0 < y1 else ("lower pot", "upper pot")
    return tuple(f"pot {i + 1}" for i in range(len(pots)))


def _terrain_rows(grid: tuple[str, ...]) -> list[list[str]]:
    return [[" " if c in "12" else c for c in row] for row in grid]


@functools.cache
def layout_of(name: str, grid: str | tuple[str, ...]) -> Layout:
    """The kitchen ``name`` whose rows the recordings store as ``grid``.

    Parameters
    ----------
    name : str
        One of :data:`LAYOUTS`.
    grid : str or tuple of str
        The ``layout`` column of the recordings (a Python-literal list of rows) or the rows.

    Returns
    -------
    Layout

    Raises
    ------
    ValueError
        For an unknown name, or a stored grid that differs from the layout file's.

    Examples
    --------
    >>> room = layout_of("cramped_room", "['XXPXX', 'O  2O', 'X1  X', 'XDXSX']")
    >>> room.pots, room.pot_names, room.mdp.start_player_positions
    (((2, 0),), ('pot',), [(1, 2), (3, 1)])
    """
    import_overcooked()
    from overcooked_ai_py.mdp.overcooked_mdp import OvercookedGridworld

    name = check_choice("layout", name, LAYOUTS)
    rows = tuple(parse_literal(grid)) if isinstance(grid, str) else tuple(grid)
    if name in _FILES:
        mdp = OvercookedGridworld.from_layout_name(name)
        if [list(r) for r in mdp.terrain_mtx] != _terrain_rows(rows):
            raise ValueError(
                f"layout {name!r}: got the stored grid {list(rows)}; expected the grid of "
                f"overcooked-ai's layout file, {[''.join(r) for r in mdp.terrain_mtx]}"
            )
    else:
        mdp = OvercookedGridworld.from_grid(list(rows), base_layout_params={"layout_name": name})
    pots = tuple(sorted(tuple(p) for p in mdp.get_pot_locations()))
    counters = tuple(sorted(tuple(p) for p in mdp.get_counter_locations()))
    return Layout(
        name=name,
        grid=rows,
        mdp=mdp,
        pots=pots,
        counters=counters,
        pot_names=_pot_names(pots, len(rows[0]), len(rows)),
    )
