"""The strategy planner as stochastic policies, for the strategy-critical states of appendix A.

:func:`strategy_action_distribution` is :math:`\\pi(a_H, a_R \\mid s, z)`: both players
Boltzmann-rational toward the subgoals the strategy planner (:func:`~stratexplain.tasks.maze.planner.plan`)
gives them; :func:`strategy_policies` makes one such policy per strategy cluster, for
:func:`~stratexplain.critical.find_critical_states`.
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

__all__ = ["JOINT_ACTIONS", "strategy_action_distribution", "strategy_policies"]

JOINT_ACTIONS: tuple[tuple[int, int], ...] = tuple(product(sorted(ACTIONS), repeat=2))
"""The 25 joint actions ``(a_H, a_R)`` in the order of :func:`strategy_action_distribution`."""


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
    """One strategy-conditioned policy per strategy cluster, for :func:`~stratexplain.critical.find_critical_states`.

    A cluster's strategy is the one its representative game followed (who picked up which jewel
    first).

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
