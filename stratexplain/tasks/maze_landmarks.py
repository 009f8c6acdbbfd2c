"""What the maze contributes to landmarks and critical states.

Two things: :func:`landmark_features`, a discretisation of maze states in which the events a person
would name (standing on a button, carrying a jewel, standing on an exit) weigh more than where
exactly the players walk, so that state clusters follow the phases of a game; and
:func:`strategy_policies`, the strategy-conditioned joint action distributions
:math:`\\pi(\\cdot \\mid s, z_i)` of the strategy planner with Boltzmann action noise, for the
strategy-critical states of appendix A.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import product

import numpy as np

from stratexplain.clustering import StrategyClusters
from stratexplain.critical import Categorical
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.maze_game import (
    ACTIONS,
    AGENTS,
    LAYOUT,
    STATE_COLUMNS,
    MazeLayout,
    doors_open,
    legal_move,
    state_from_vector,
)
from stratexplain.tasks.maze_planner import UNREACHABLE, Strategy, distance_field, plan, strategy_of

__all__ = [
    "EVENT_WEIGHT",
    "JOINT_ACTIONS",
    "LANDMARK_FEATURES",
    "landmark_features",
    "strategy_action_distribution",
    "strategy_policies",
]

EVENT_WEIGHT = 10.0
"""How much more an event feature counts than one cell of position, in :func:`landmark_features`."""

LANDMARK_FEATURES: tuple[str, ...] = (
    "H.row", "H.col", "R.row", "R.col",
    "H.holds_J1", "H.holds_J2", "R.holds_J1", "R.holds_J2",
    "H.on_B1", "H.on_B2", "R.on_B1", "R.on_B2",
    "H.on_exit", "R.on_exit",
)  # fmt: skip

JOINT_ACTIONS: tuple[tuple[int, int], ...] = tuple(product(sorted(ACTIONS), repeat=2))
"""The 25 joint actions ``(a_H, a_R)`` in the order of :func:`strategy_action_distribution`."""


def _check_states(states: np.ndarray) -> np.ndarray:
    arr = np.asarray(states, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(STATE_COLUMNS):
        raise ValueError(
            f"states: got an array of shape {np.shape(states)}; expected shape (T, {len(STATE_COLUMNS)})"
        )
    return arr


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
    """
    if not event_weight > 0:
        raise ValueError(f"event_weight: got {event_weight!r}; expected a positive weight")
    arr = _check_states(states)
    rows = []
    for vector in arr:
        s = state_from_vector(vector, layout=layout)
        positions = [*s.position("H"), *s.position("R")]
        holds = [float(s.jewel(a) == j) for a in AGENTS for j in (1, 2)]
        on_button = [float(s.position(a) == b) for a in AGENTS for b in layout.buttons]
        on_exit = [float(s.position(a) in layout.exits) for a in AGENTS]
        rows.append(positions + [event_weight * v for v in holds + on_button + on_exit])
    return np.array(rows, dtype=float)


def strategy_action_distribution(
    state: np.ndarray,
    strategy: Strategy | int | str,
    beta: float = 2.0,
    layout: MazeLayout = LAYOUT,
) -> Categorical:
    """:math:`\\pi(a_H, a_R \\mid s, z)`: both players Boltzmann-rational toward their strategy subgoals.

    Each player's action values are the negative remaining distance (every door open) from the
    cell the action leads to (blocked moves stay) to the subgoal the strategy planner gives it; the
    two players' softmax distributions with rationality ``beta`` are independent, so the joint
    distribution over :data:`JOINT_ACTIONS` is their product.
    """
    if not beta > 0:
        raise ValueError(f"beta: got {beta!r}; expected a positive rationality")
    s = state_from_vector(np.asarray(state, dtype=float).ravel(), layout=layout)
    plans = plan(strategy, s, layout=layout)
    open_doors = doors_open(s, layout)
    per_player = []
    for agent in AGENTS:
        field = distance_field(plans[agent].subgoal.cell, None, None, layout)
        here = s.position(agent)
        values = np.array(
            [
                -field.get(legal_move(here, a, open_doors, layout), UNREACHABLE)
                for a in sorted(ACTIONS)
            ],
            dtype=float,
        )
        logits = beta * (values - values.max())
        p = np.exp(logits)
        per_player.append(p / p.sum())
    return Categorical(np.outer(per_player[0], per_player[1]).ravel())


def strategy_policies(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    beta: float = 2.0,
    layout: MazeLayout = LAYOUT,
) -> list[Callable[[np.ndarray, int], Categorical]]:
    """One strategy-conditioned policy per strategy cluster, for :func:`~stratexplain.critical.find_critical_states`.

    A cluster's strategy is the one its representative game followed (who picked up which jewel
    first).
    """
    policies = []
    for c, j in enumerate(clusters.representatives):
        strategy = strategy_of(dataset.trajectories[int(j)])
        if strategy is None:
            raise ValueError(
                f"clusters: the representative game of strategy cluster {c} collects fewer than two "
                "jewels; expected complete games"
            )
        policies.append(
            lambda state, step, _s=strategy: strategy_action_distribution(state, _s, beta, layout)
        )
    return policies
