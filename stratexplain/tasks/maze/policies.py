"""What the maze contributes to strategy-critical states (appendix A): its joint moves.

Paper: App. A.
Guide: docs/critical-states.md.
"""

from __future__ import annotations

from collections.abc import Callable
from itertools import product

import numpy as np

from stratexplain._validation import check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.critical import Categorical
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.maze.game import (
    ACTIONS,
    AGENTS,
    LAYOUT,
    MazeLayout,
    check_state_vectors,
    doors_open,
    legal_move,
    state_from_vector,
)
from stratexplain.tasks.maze.planner import (
    UNREACHABLE,
    Strategy,
    distance_field,
    plan,
    strategy_of,
)

__all__ = [
    "JOINT_ACTIONS",
    "JOINT_MOVES",
    "joint_moves",
    "strategy_action_distribution",
    "strategy_policies",
]

JOINT_ACTIONS: tuple[tuple[int, int], ...] = tuple(product(sorted(ACTIONS), repeat=2))
"""The 25 joint actions ``(a_H, a_R)`` in the order of :func:`strategy_action_distribution`."""

JOINT_MOVES: np.ndarray = np.array(
    [[*ACTIONS[a_h], *ACTIONS[a_r]] for a_h, a_r in JOINT_ACTIONS], dtype=float
)
"""The 25 joint moves ``(dH.row, dH.col, dR.row, dR.col)``, in the order of :data:`JOINT_ACTIONS`."""


def joint_moves(trajectory: np.ndarray) -> np.ndarray:
    """The joint move of every step of a game: the change of both players' positions.

    A blocked move (into a wall, a closed door or the other player) shows as staying, as it does
    in the data.

    Parameters
    ----------
    trajectory : array of shape (T, 6)
        Maze state vectors.

    Returns
    -------
    ndarray of shape (T - 1, 4)
        Rows of :data:`JOINT_MOVES`.

    Examples
    --------
    >>> joint_moves([[2, 3, 0, 7, 5, 0], [1, 3, 0, 7, 6, 0]]).tolist()
    [[-1.0, 0.0, 0.0, 1.0]]
    """
    arr = check_state_vectors(trajectory, name="trajectory")
    positions = arr[:, [0, 1, 3, 4]].astype(float)
    moves = np.diff(positions, axis=0)
    if np.any(np.abs(moves).reshape(-1, 2, 2).sum(axis=2) > 1):
        raise _fail(
            "trajectory", "a step in which a player moves more than one cell", "one cell a step"
        )
    return moves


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

    Parameters
    ----------
    state : array of shape (6,)
        A maze state vector.
    strategy : Strategy, int or str
    beta : float
        Rationality, > 0.
    layout : MazeLayout

    Returns
    -------
    Categorical
        Over the 25 :data:`JOINT_ACTIONS`.

    Examples
    --------
    >>> p = strategy_action_distribution([2, 3, 0, 7, 5, 0], "HJ1-RJ2", beta=2.0)
    >>> len(p.probs), JOINT_ACTIONS[int(np.argmax(p.probs))] in {(2, 1), (4, 1), (2, 4), (4, 4)}
    (25, True)
    """
    beta = check_number("beta", beta, low=0, low_open=True)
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
    """The planner's policy of each cluster's representative strategy (for comparison only).

    A cluster's strategy is the one its representative game followed (who picked up which jewel
    first), read from the ground truth of the game; the pipeline estimates the policies from the
    clusters' games instead (:func:`~stratexplain.policies.task_policies`).

    Parameters
    ----------
    dataset : TrajectoryDataset
        The maze demonstrations.
    clusters : StrategyClusters
        Their strategy clusters.
    beta : float
        Rationality of :func:`strategy_action_distribution`.
    layout : MazeLayout

    Returns
    -------
    list of callable
        ``policies[i](state, step)``: the :class:`~stratexplain.critical.Categorical` of cluster
        ``i``'s strategy in ``state``.
    """
    policies = []
    for c, j in enumerate(clusters.representatives):
        strategy = strategy_of(dataset.trajectories[int(j)])
        if strategy is None:
            raise _fail(
                "clusters",
                f"a representative game of strategy cluster {c} that collects fewer than two jewels",
                "complete games",
            )
        policies.append(
            lambda state, step, _s=strategy: strategy_action_distribution(state, _s, beta, layout)
        )
    return policies
