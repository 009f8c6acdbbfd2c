"""What the players did, step by step: pick-ups, put-downs, onions into pots, plating, serving.

Paper: none (beyond the paper: the trials' events).
Guide: docs/overcooked-data.md.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from stratexplain.tasks.overcooked.encoding import AGENTS, PLAYER_FIELDS
from stratexplain.tasks.overcooked.layouts import Layout

__all__ = ["EVENT_COLUMNS", "EVENT_KINDS", "trial_events"]

_HELD = {0: "nothing", 1: "onion", 2: "dish", 3: "soup"}

# (held before, held after, terrain faced) -> event kind
EVENT_KINDS: dict[tuple[int, int, str], str] = {
    (0, 1, "O"): "onion_from_dispenser",
    (0, 1, "X"): "onion_from_counter",
    (0, 2, "D"): "dish_from_dispenser",
    (0, 2, "X"): "dish_from_counter",
    (0, 3, "X"): "soup_from_counter",
    (1, 0, "P"): "onion_into_pot",
    (1, 0, "X"): "onion_onto_counter",
    (2, 0, "X"): "dish_onto_counter",
    (2, 3, "P"): "plate_soup",
    (3, 0, "S"): "serve_soup",
    (3, 0, "X"): "soup_onto_counter",
}
"""Every event a held-item change can be, by (held before, held after, terrain faced)."""

EVENT_COLUMNS: tuple[str, ...] = ("step", "player", "kind", "x", "y")

_DIRECTIONS = ((0, -1), (0, 1), (1, 0), (-1, 0))  # overcooked-ai's Direction.ALL_DIRECTIONS


def trial_events(states: np.ndarray, layout: Layout) -> pd.DataFrame:
    """Every held-item change of a trial as an event.

    Parameters
    ----------
    states : array of shape (T, n)
        The trial's encoded states.
    layout : Layout

    Returns
    -------
    DataFrame
        Columns :data:`EVENT_COLUMNS`: ``step`` (the event happens between ``step`` and
        ``step + 1``), ``player`` (0 or 1), ``kind`` (a value of :data:`EVENT_KINDS`) and the
        square faced, ``x`` and ``y``. Within a step, pick-ups come first.

    Raises
    ------
    ValueError
        For a held-item change that no interaction explains, naming the step and player.
    """
    width = len(PLAYER_FIELDS)
    held = states[:, [p * width + 3 for p in range(len(AGENTS))]].astype(int)
    changed = np.flatnonzero(np.any(held[1:] != held[:-1], axis=1))
    rows = []
    for t in changed.tolist():
        step_rows = []
        for p in range(len(AGENTS)):
            before, after = int(held[t, p]), int(held[t + 1, p])
            if before == after:
                continue
            x, y, o = (int(v) for v in states[t, p * width : p * width + 3])
            dx, dy = _DIRECTIONS[o]
            fx, fy = x + dx, y + dy
            kind = EVENT_KINDS.get((before, after, layout.terrain(fx, fy)))
            if kind is None:
                raise ValueError(
                    f"step {t}, player {p}: the held item went from {_HELD[before]} to "
                    f"{_HELD[after]} facing {layout.place(fx, fy)} at ({fx}, {fy}); expected an "
                    "interaction of the game"
                )
            step_rows.append((before != 0, (t, p, kind, fx, fy)))
        rows += [r for _, r in sorted(step_rows, key=lambda item: item[0])]
    return pd.DataFrame(rows, columns=list(EVENT_COLUMNS))
