"""Features of maze states for landmark clustering.

Paper: Sec. IV-B, VI.
Guide: docs/method.md.
"""

from __future__ import annotations

import numpy as np

from stratexplain._validation import check_number
from stratexplain.tasks.maze.game import (
    AGENTS,
    LAYOUT,
    STATE_COLUMNS,
    MazeLayout,
    check_state_vectors,
    doors_open,
    state_from_vector,
    state_to_vector,
)

__all__ = [
    "DISCRETE_COLUMNS",
    "EVENT_WEIGHT",
    "LANDMARK_FEATURES",
    "discretize",
    "landmark_features",
]

EVENT_WEIGHT = 10.0
"""How much more an event feature counts than one cell of position, in :func:`landmark_features`."""

LANDMARK_FEATURES: tuple[str, ...] = (
    "H.row", "H.col", "R.row", "R.col",
    "H.holds_J1", "H.holds_J2", "R.holds_J1", "R.holds_J2",
    "H.on_B1", "H.on_B2", "R.on_B1", "R.on_B2",
    "H.on_exit", "R.on_exit",
)  # fmt: skip

DISCRETE_COLUMNS: tuple[str, ...] = (*STATE_COLUMNS, "D1.open", "D2.open")
"""The features of :func:`discretize`: the state plus whether each door is open."""


def landmark_features(
    states: np.ndarray, layout: MazeLayout = LAYOUT, event_weight: float = EVENT_WEIGHT
) -> np.ndarray:
    """Event-weighted features of maze states, columns :data:`LANDMARK_FEATURES`.

    Positions count one per cell; each event (a player carrying a jewel, standing on a button or on
    an exit) counts ``event_weight``. State clusters on these features are the phases of a game
    (who holds which button, who carries which jewel), and a cluster's medoid is a state of that
    phase.

    Parameters
    ----------
    states : array of shape (T, 6) or (6,)
        Maze state vectors (``H.row, H.col, H.jewel, R.row, R.col, R.jewel``).
    layout : MazeLayout
    event_weight : float
        Weight of the event features, > 0.

    Returns
    -------
    ndarray of shape (T, 14)

    Examples
    --------
    >>> landmark_features([1, 4, 0, 7, 5, 0])[0, 8:12].tolist()   # H on B1
    [10.0, 0.0, 0.0, 0.0]
    """
    event_weight = check_number("event_weight", event_weight, low=0, low_open=True)
    arr = check_state_vectors(states)
    rows = []
    for vector in arr:
        s = state_from_vector(vector, layout=layout)
        positions = [*s.position("H"), *s.position("R")]
        holds = [float(s.jewel(a) == j) for a in AGENTS for j in (1, 2)]
        on_button = [float(s.position(a) == b) for a in AGENTS for b in layout.buttons]
        on_exit = [float(s.position(a) in layout.exits) for a in AGENTS]
        rows.append(positions + [event_weight * v for v in holds + on_button + on_exit])
    return np.array(rows, dtype=float)


def discretize(states: np.ndarray, layout: MazeLayout = LAYOUT) -> np.ndarray:
    """Discrete features of joint states, for landmark clustering.

    The maze's states are already discrete; this checks them, returns them as integers and adds
    whether each door is open (someone on its button), columns :data:`DISCRETE_COLUMNS`.

    Parameters
    ----------
    states : array of shape (T, 6) or (6,)
    layout : MazeLayout

    Returns
    -------
    ndarray of int, shape (T, 8)

    Examples
    --------
    >>> discretize([1, 4, 0, 7, 5, 0]).tolist()
    [[1, 4, 0, 7, 5, 0, 1, 0]]
    """
    arr = check_state_vectors(states)
    rows = []
    for vector in arr:
        s = state_from_vector(vector, layout=layout)
        rows.append([*state_to_vector(s), *doors_open(s, layout)])
    return np.array(rows, dtype=np.int64).reshape(-1, len(DISCRETE_COLUMNS))
