"""The recordings' Python-literal strings (states, joint actions, grids) as Python data.

Paper: none (beyond the paper: reading the recordings).
Guide: docs/overcooked-data.md.
"""

from __future__ import annotations

import ast
import json
from typing import Any

__all__ = ["convert_state", "parse_action", "parse_literal"]

_JSON_TABLE = str.maketrans({"'": '"'})


def parse_literal(text: str) -> Any:
    """A Python-literal string of the recordings (a state or a joint action) as Python data.

    The strings hold only dicts, lists, numbers, quoted words and ``True``/``False``, so the fast
    path reads them as JSON after swapping the quotes and the booleans; anything else falls back to
    :func:`ast.literal_eval`, which defines what the strings mean.

    Examples
    --------
    >>> parse_literal("[[0, -1], 'INTERACT']")
    [[0, -1], 'INTERACT']
    """
    if not isinstance(text, str):
        raise TypeError(f"got a {type(text).__name__}; expected a Python-literal string")
    if "None" not in text:
        try:
            return json.loads(
                text.translate(_JSON_TABLE).replace("True", "true").replace("False", "false")
            )
        except ValueError:
            pass
    return ast.literal_eval(text)


def convert_state(old: dict[str, Any]) -> dict[str, Any]:
    """A state of the 2019 recordings in the format ``OvercookedState.from_dict`` of 1.1.0 reads.

    ``objects`` (a dict keyed ``"x,y"``) becomes a list (positions stay lists, which
    overcooked-ai turns into tuples; its ``from_dict`` deep-copies lists faster than tuples); the ``order_list`` (``["onion"]``: a three-onion soup) becomes ``all_orders``; soups keep their
    legacy ``state`` entry, which 1.1.0's ``SoupState.from_dict`` reads. ``pot_explosion`` is
    dropped (it is False throughout the recordings).

    Examples
    --------
    >>> old = {"players": [{"position": [1, 2], "orientation": [0, -1]}], "objects":
    ...        {"3,0": {"name": "soup", "position": [3, 0], "state": ["onion", 1, 0]}},
    ...        "order_list": ["onion"], "pot_explosion": False}
    >>> new = convert_state(old)
    >>> new["players"][0]["position"], new["objects"][0]["state"]
    ([1, 2], ['onion', 1, 0])
    >>> new["all_orders"]
    [{'ingredients': ['onion', 'onion', 'onion']}]
    """
    players = []
    for player in old["players"]:
        held = player.get("held_object")
        players.append(
            {
                "position": player["position"],
                "orientation": player["orientation"],
                "held_object": held,
            }
        )
    objects = list(dict(old["objects"]).values())
    orders = [{"ingredients": [name] * 3} for name in old.get("order_list") or ["onion"]]
    # One order per recipe: the game's order list repeats a recipe once per order.
    unique = [o for i, o in enumerate(orders) if o not in orders[:i]]
    return {"players": players, "objects": objects, "all_orders": unique, "timestep": 0}


def parse_action(value: Any) -> tuple[Any, Any]:
    """A recorded joint action as two overcooked-ai actions (a direction tuple or ``"interact"``).

    Examples
    --------
    >>> parse_action("[[0, 0], 'INTERACT']")
    ((0, 0), 'interact')
    """
    raw = parse_literal(value) if isinstance(value, str) else value
    if not isinstance(raw, list | tuple) or len(raw) != 2:
        raise ValueError(f"got {value!r}; expected a pair of actions")
    out = []
    for a in raw:
        if isinstance(a, str) and a.upper() == "INTERACT":
            out.append("interact")
        elif isinstance(a, list | tuple) and len(a) == 2:
            out.append((int(a[0]), int(a[1])))
        else:
            raise ValueError(f"got the action {a!r}; expected [dx, dy] or 'INTERACT'")
    return tuple(out)  # type: ignore[return-value]
