"""The Overcooked-AI human-human trials behind the :class:`~stratexplain.tasks.base.Task` interface.

Paper: Sec. IV on real teams (beyond the paper).
Guide: docs/overcooked.md.

Examples
--------
>>> task = OvercookedTask("cramped_room")
>>> task.name, task.agents, len(task.action_space)
('overcooked', ('P1', 'P2'), 36)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from matplotlib.axes import Axes

from stratexplain._validation import check_choice, check_number
from stratexplain.data import TrajectoryDataset
from stratexplain.narration.narrator import MAX_WORDS
from stratexplain.tasks.overcooked import draw
from stratexplain.tasks.overcooked.dataset import DEFAULT_WEIGHT, episode_dataset, trial_layout
from stratexplain.tasks.overcooked.encoding import (
    ACTION_NAMES,
    AGENTS,
    PLAYER_FIELDS,
    STAGES,
    check_vectors,
    pot_status,
)
from stratexplain.tasks.overcooked.layouts import LAYOUTS, Layout
from stratexplain.tasks.overcooked.words import OvercookedWords

__all__ = ["EVENT_WEIGHT", "JOINT_ACTIONS", "OvercookedTask"]

JOINT_ACTIONS: np.ndarray = np.array(
    list(itertools.product(range(len(ACTION_NAMES)), repeat=len(AGENTS))), dtype=float
)
"""Every joint action (Player 1's, Player 2's), indices into overcooked-ai's ``Action.ALL_ACTIONS``."""

EVENT_WEIGHT = 10.0
"""How much more a held item or the followed soup's stage counts than one square of position, in
:meth:`OvercookedTask.discretize`."""

_STATUS = ("empty", "filling", "cooking", "ready")


def _discrete(states: np.ndarray, layout: Layout) -> np.ndarray:
    """Per player: x, y, facing, held item; per pot: onions and status (0-3); the soup followed:
    its pot and stage."""
    w = len(PLAYER_FIELDS)
    players = [states[:, p * w : p * w + 4] for p in range(len(AGENTS))]
    base = len(AGENTS) * w
    pots = []
    for j in range(len(layout.pots)):
        onions, ticks = states[:, base + 2 * j], states[:, base + 2 * j + 1]
        status = [_STATUS.index(pot_status(o, t)) for o, t in zip(onions, ticks, strict=True)]
        pots.append(np.c_[onions, status])
    return np.concatenate([*players, *pots, states[:, -2:]], axis=1)


@dataclass(frozen=True)
class OvercookedTask:
    """One kitchen of the Overcooked-AI human-human trials (implements
    :class:`~stratexplain.tasks.base.Task`).

    Parameters
    ----------
    layout : str
        One of :data:`~stratexplain.tasks.overcooked.layouts.LAYOUTS`.
    pot_weight, occupancy_weight : float
        Weights in the latent strategy vector, see
        :func:`~stratexplain.tasks.overcooked.dataset.episode_dataset`.
    event_weight : float
        See :data:`EVENT_WEIGHT`.
    n_landmark_clusters : int
        The default number of state clusters ``k_i`` per strategy for landmarks.
    """

    layout: str = "cramped_room"
    pot_weight: float = DEFAULT_WEIGHT
    occupancy_weight: float = DEFAULT_WEIGHT
    event_weight: float = EVENT_WEIGHT
    n_landmark_clusters: int = 8
    name: str = "overcooked"
    agents: tuple[str, ...] = AGENTS

    def __post_init__(self) -> None:
        check_choice("layout", self.layout, LAYOUTS)
        check_number("pot_weight", self.pot_weight, low=0)
        check_number("occupancy_weight", self.occupancy_weight, low=0)
        check_number("event_weight", self.event_weight, low=0, low_open=True)

    @cached_property
    def kitchen(self) -> Layout:
        """The layout's :class:`~stratexplain.tasks.overcooked.layouts.Layout` (reads the data)."""
        return trial_layout(self.layout)

    @property
    def action_space(self) -> np.ndarray:
        """The 36 joint actions (:data:`JOINT_ACTIONS`): the policies are categorical."""
        return JOINT_ACTIONS

    def dataset(self, n: int | None = None, seed: int = 0, **options: Any) -> TrajectoryDataset:
        """The layout's complete soup episodes (at most ``n``, a seeded sample), see
        :func:`~stratexplain.tasks.overcooked.dataset.episode_dataset`."""
        return episode_dataset(
            self.layout,
            n=n,
            seed=seed,
            pot_weight=options.pop("pot_weight", self.pot_weight),
            occupancy_weight=options.pop("occupancy_weight", self.occupancy_weight),
            **options,
        )

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Each player's square, facing and held item, the pots, and the followed soup's stage.

        Squares count one per square and facings half; the held items (one-hot per player) and
        the stage of the soup the episode follows (one-hot, :data:`~stratexplain.tasks.overcooked.
        encoding.STAGES`) count ``event_weight``, so that state clusters follow the stages of a
        soup and who holds what, more than the exact squares; each pot's onions and status count
        one step per onion and per status.
        """
        s = check_vectors(states, self.kitchen)
        d = _discrete(s, self.kitchen)
        cols = []
        for p in range(len(AGENTS)):
            x, y, facing, held = (d[:, p * 4 + i] for i in range(4))
            cols += [x, y, 0.5 * facing]
            cols += [self.event_weight * (held == item) for item in (1, 2, 3)]
        pots = d[:, len(AGENTS) * 4 : -2]  # per pot: onions (0-3), status (0-3)
        cols += [pots[:, i] for i in range(pots.shape[1])]
        cols += [self.event_weight * (d[:, -1] == stage) for stage in range(len(STAGES))]
        return np.column_stack(cols).astype(float)

    def policy_states(self, states: np.ndarray) -> np.ndarray:
        """The states the strategy policies are compared on: the exact discrete state (players'
        squares, facings, held items; pots' onions and status; the followed soup's pot and
        stage)."""
        return _discrete(check_vectors(states, self.kitchen), self.kitchen).astype(int)

    def policy_actions(self, trajectory: np.ndarray) -> np.ndarray:
        """The recorded joint action of every step but the last: (T - 1, 2) action indices."""
        s = check_vectors(trajectory, self.kitchen)
        w = len(PLAYER_FIELDS)
        return s[:-1, [p * w + 4 for p in range(len(AGENTS))]]

    def words(self) -> OvercookedWords:
        """This kitchen in words (:class:`~stratexplain.tasks.overcooked.words.OvercookedWords`)."""
        return OvercookedWords(self.kitchen)

    def game_description(self) -> str:
        """The kitchen, its places and the rules: the system prompt of the text explanations."""
        return self.words().game_description()

    def describe_state(self, state: np.ndarray) -> str:
        """Where each player is and what it holds; the pots and the counters."""
        return self.words().describe_state(state)

    def narrate(self, state_b: np.ndarray, state_c: np.ndarray, max_words: int = MAX_WORDS) -> str:
        """What each player did between two states, see
        :func:`~stratexplain.tasks.overcooked.words.narrate_overcooked`."""
        return self.words().narrate(state_b, state_c, max_words=max_words)

    def strategy_names(self, dataset: TrajectoryDataset, clusters: Any) -> list[str]:
        """Each cluster named after its division of labour, see
        :func:`~stratexplain.tasks.overcooked.strategies.division_of_labour`."""
        from stratexplain.tasks.overcooked.strategies import cluster_names

        return cluster_names(dataset, clusters.labels, clusters.k)

    def draw_state(self, state: np.ndarray, ax: Axes | None = None, **options: Any) -> Axes:
        """See :func:`~stratexplain.tasks.overcooked.draw.draw_state`."""
        return draw.draw_state(state, self.kitchen, ax=ax, **options)

    def draw_trajectory(
        self, trajectory: np.ndarray, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """See :func:`~stratexplain.tasks.overcooked.draw.draw_trajectory`."""
        return draw.draw_trajectory(trajectory, self.kitchen, ax=ax, **options)
