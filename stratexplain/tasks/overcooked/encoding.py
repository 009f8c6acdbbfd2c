"""Overcooked states as the numeric vectors of a :class:`~stratexplain.data.TrajectoryDataset`.

Paper: Sec. IV-A, IV-B on real teams (beyond the paper).
Guide: docs/overcooked-data.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from stratexplain._validation import fail as _fail
from stratexplain.tasks.overcooked._package import import_overcooked
from stratexplain.tasks.overcooked.layouts import Layout

__all__ = [
    "ACTION_NAMES",
    "AGENTS",
    "COOK_TIME",
    "EPISODE_FIELDS",
    "INTERACT",
    "ITEMS",
    "PLAYER_FIELDS",
    "STAGES",
    "STAY",
    "decode_state",
    "encode_state",
    "episode_identity",
    "pot_status",
    "state_columns",
]

AGENTS: tuple[str, ...] = ("P1", "P2")
"""Player 1 (overcooked-ai's index 0, starting on tile ``1``) and Player 2 (index 1)."""

PLAYER_FIELDS: tuple[str, ...] = ("x", "y", "orientation", "held", "action")
ITEMS: tuple[str, ...] = ("nothing", "onion", "dish", "soup")
ACTION_NAMES: tuple[str, ...] = ("up", "down", "right", "left", "stay", "interact")
"""Words for ``Action.ALL_ACTIONS`` in its order (north is up: y grows downward)."""
STAGES: tuple[str, ...] = (
    "started",
    "one onion",
    "two onions",
    "cooking",
    "ready",
    "plated",
    "served",
)
"""The stages of the soup a soup episode follows: its first onion about to go in (the episode's
first state), one or two onions in, cooking, ready, plated (held or on a counter), served (the
last state)."""
EPISODE_FIELDS: tuple[str, ...] = ("soup.trial", "soup.start")
"""The columns naming the soup episode a state belongs to (-1 outside an episode)."""
STAY, INTERACT = 4, 5
COOK_TIME = 20
"""Cooking ticks of a soup in the recordings (the 2019 game's and overcooked-ai's default)."""


def state_columns(layout: Layout) -> tuple[str, ...]:
    """The names of a layout's state vector columns (see the module's docstring).

    Examples
    --------
    >>> from stratexplain.tasks.overcooked.layouts import layout_of
    >>> room = layout_of("cramped_room", ("XXPXX", "O  2O", "X1  X", "XDXSX"))
    >>> state_columns(room)[:6], len(state_columns(room))
    (('P1.x', 'P1.y', 'P1.orientation', 'P1.held', 'P1.action', 'P2.x'), 26)
    """
    players = [f"{a}.{f}" for a in AGENTS for f in PLAYER_FIELDS]
    pots = [f"pot{i + 1}.{f}" for i in range(len(layout.pots)) for f in ("onions", "ticks")]
    counters = [f"counter_{x}_{y}" for x, y in layout.counters]
    return (*players, *pots, *counters, *EPISODE_FIELDS, "step", "soup.pot", "soup.stage")


def _item(obj: Any) -> int:
    if obj is None:
        return 0
    return ITEMS.index(obj.name)


def encode_state(
    state: Any, joint_action: tuple[Any, Any], layout: Layout, step: int
) -> list[float]:
    """An ``OvercookedState`` and the joint action taken from it as a state vector.

    Parameters
    ----------
    state : OvercookedState
    joint_action : pair of overcooked-ai actions
        A direction tuple, ``(0, 0)`` to stay, or ``"interact"`` per player (None: not
        recorded).
    layout : Layout
    step : int
        The step of the trial.

    Returns
    -------
    list of float
        One value per :func:`state_columns`.
    """
    import_overcooked()
    from overcooked_ai_py.mdp.actions import Action, Direction

    row: list[float] = []
    for player, action in zip(state.players, joint_action, strict=True):
        row += [
            player.position[0],
            player.position[1],
            Direction.ALL_DIRECTIONS.index(tuple(player.orientation)),
            _item(player.held_object),
            -1 if action is None else Action.ALL_ACTIONS.index(action),
        ]
    for pot in layout.pots:
        soup = state.objects.get(pot)
        if soup is None:
            row += [0, -1]
        else:
            row += [len(soup.ingredients), soup._cooking_tick]
    placed = set(layout.pots) | set(layout.counters)
    stray = [p for p in state.objects if p not in placed]
    if stray:
        raise ValueError(f"objects at {stray}, which are neither pots nor counters")
    row += [_item(state.objects.get(c)) for c in layout.counters]
    row += [-1] * len(EPISODE_FIELDS) + [step, -1, -1]
    return [float(v) for v in row]


def check_vectors(states: Any, layout: Layout) -> np.ndarray:
    """States as an array of shape (T, n) for ``layout``, or a clear error."""
    arr = np.asarray(states, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    n = len(state_columns(layout))
    if arr.ndim != 2 or arr.shape[1] != n:
        raise _fail(
            "states", f"an array of shape {np.shape(states)}", f"shape (T, {n}) or ({n},) for "
            f"the layout {layout.name!r}"
        )  # fmt: skip
    return arr


def pot_status(onions: float, ticks: float) -> str:
    """``"empty"``, ``"filling"`` (1-2 onions), ``"cooking"`` or ``"ready"``.

    Examples
    --------
    >>> [pot_status(0, -1), pot_status(2, -1), pot_status(3, 7), pot_status(3, 20)]
    ['empty', 'filling', 'cooking', 'ready']
    """
    if onions <= 0:
        return "empty"
    if ticks < 0:
        return "filling"
    return "ready" if ticks >= COOK_TIME else "cooking"


def decode_state(vector: Any, layout: Layout) -> Any:
    """A state vector back as an ``OvercookedState`` (the recorded actions are not part of it).

    A soup held or put on a counter is a finished three-onion soup, as in the recordings.
    """
    import_overcooked()
    from overcooked_ai_py.mdp.actions import Direction
    from overcooked_ai_py.mdp.overcooked_mdp import (
        ObjectState,
        OvercookedState,
        PlayerState,
        SoupState,
    )

    v = check_vectors(vector, layout)[0]

    def item(code: float, pos: tuple[int, int]) -> Any:
        name = ITEMS[int(code)]
        if name == "nothing":
            return None
        if name == "soup":
            return SoupState.get_soup(pos, num_onions=3, finished=True)
        return ObjectState(name, pos)

    players = []
    width = len(PLAYER_FIELDS)
    for i in range(len(AGENTS)):
        x, y, o, held, _ = v[i * width : (i + 1) * width]
        pos = (int(x), int(y))
        players.append(PlayerState(pos, Direction.ALL_DIRECTIONS[int(o)], item(held, pos)))
    objects = {}
    base = len(AGENTS) * width
    for j, pot in enumerate(layout.pots):
        onions, ticks = int(v[base + 2 * j]), int(v[base + 2 * j + 1])
        if onions > 0:
            objects[pot] = SoupState.get_soup(
                pot, num_onions=onions, cooking_tick=ticks, finished=ticks >= COOK_TIME
            )
    base += 2 * len(layout.pots)
    for j, counter in enumerate(layout.counters):
        obj = item(v[base + j], counter)
        if obj is not None:
            objects[counter] = obj
    return OvercookedState(
        players, objects, all_orders=[{"ingredients": ["onion"] * 3}], timestep=int(v[-3])
    )


def episode_identity(vector: Any) -> tuple[int, int, int] | None:
    """The soup episode a state vector belongs to, ``(trial, start, pot)``, or None outside one.

    Examples
    --------
    >>> episode_identity([0.0] * 20 + [7, 120, 300, 1, 4])
    (7, 120, 1)
    >>> episode_identity([0.0] * 20 + [-1, -1, 300, -1, -1]) is None
    True
    """
    v = np.asarray(vector, dtype=float).ravel()
    trial, start, pot = int(v[-5]), int(v[-4]), int(v[-2])
    if trial < 0 or pot < 0:
        return None
    return (trial, start, pot)
