"""The collaborative maze as the pipeline sees it: :class:`MazeTask` and the paper's :data:`TASK`.

Paper: Sec. VI, App. B.
Guide: docs/own-task.md.

Examples
--------
>>> ds = TASK.dataset(8, seed=0)
>>> ds.agents, ds.state_columns[:3]
(('H', 'R'), ('H.row', 'H.col', 'H.jewel'))
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes

from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.maze.demos import demonstrations
from stratexplain.tasks.maze.draw import draw_background, draw_moving, draw_state, draw_trajectory
from stratexplain.tasks.maze.env import MazeEnv
from stratexplain.tasks.maze.features import discretize as exact_discretize
from stratexplain.tasks.maze.features import landmark_features
from stratexplain.tasks.maze.game import AGENTS, LAYOUT, STATE_COLUMNS, MazeLayout, MazeState
from stratexplain.tasks.maze.planner import Strategy, strategy_of
from stratexplain.tasks.maze.policies import JOINT_MOVES, joint_moves

__all__ = ["TASK", "MazeTask", "cluster_strategies_followed"]


def cluster_strategies_followed(
    clusters: StrategyClusters, dataset: TrajectoryDataset
) -> list[Strategy | None]:
    """The strategy each cluster's representative game followed (read from its jewel pickups).

    Parameters
    ----------
    clusters : StrategyClusters
    dataset : TrajectoryDataset
        The maze games the clusters were found in.

    Returns
    -------
    list of Strategy or None
        One per cluster; None for a representative that did not collect both jewels.
    """
    return [strategy_of(dataset.trajectories[int(i)]) for i in clusters.representatives]


class MazeTask:
    """The collaborative maze as a :class:`~stratexplain.tasks.base.Task`.

    Parameters
    ----------
    layout : MazeLayout
        The maze (default: the paper's).
    prompt_extras : bool
        Add to the prompts of appendix B what they leave out (see
        :class:`~stratexplain.tasks.maze.words.MazeWords`): off by default, so the prompts are the
        paper's word for word.
    """

    name = "maze"
    agents: tuple[str, ...] = AGENTS
    state_columns: tuple[str, ...] = STATE_COLUMNS
    strategies: tuple[Strategy, ...] = tuple(Strategy)
    action_space: np.ndarray = JOINT_MOVES
    """The 25 joint moves, the actions of the strategy policies (a finite set: categorical)."""

    def __init__(self, layout: MazeLayout = LAYOUT, prompt_extras: bool = False) -> None:
        if not isinstance(prompt_extras, bool):
            raise ValueError(f"prompt_extras: got {prompt_extras!r}; expected True or False")
        self.layout = layout
        self.prompt_extras = prompt_extras

    def __repr__(self) -> str:
        return "MazeTask(prompt_extras=True)" if self.prompt_extras else "MazeTask()"

    def dataset(self, n: int, seed: int = 0, **options: Any) -> TrajectoryDataset:
        """``n`` successful human-like games; see :func:`~stratexplain.tasks.maze.demos.demonstrations` for the options."""
        return demonstrations(n=n, seed=seed, layout=self.layout, **options)

    n_landmark_clusters: int = 10
    """The default number of state clusters ``k_i`` per strategy for landmarks."""

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Event-weighted features for landmarks, see :func:`~stratexplain.tasks.maze.features.landmark_features`.

        The exact discretisation (state plus door flags) is
        :func:`~stratexplain.tasks.maze.features.discretize`.
        """
        return landmark_features(states, self.layout)

    def policy_states(self, states: np.ndarray) -> np.ndarray:
        """The states the strategy policies are compared on: the exact discrete state.

        See :func:`~stratexplain.tasks.maze.features.discretize` (positions, jewels, doors).
        """
        return exact_discretize(states, self.layout)

    def policy_actions(self, trajectory: np.ndarray) -> np.ndarray:
        """The action of every step: both players' moves, see :func:`~stratexplain.tasks.maze.policies.joint_moves`."""
        return joint_moves(trajectory)

    def draw_state(
        self, state: np.ndarray | MazeState, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """See :func:`~stratexplain.tasks.maze.draw.draw_state`."""
        return draw_state(state, ax=ax, layout=self.layout, **options)

    def draw_background(self, states: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """See :func:`~stratexplain.tasks.maze.draw.draw_background`."""
        return draw_background(states, ax=ax, layout=self.layout, **options)

    def draw_moving(self, state: np.ndarray | MazeState, ax: Axes) -> Axes:
        """See :func:`~stratexplain.tasks.maze.draw.draw_moving`."""
        return draw_moving(state, ax, layout=self.layout)

    def draw_trajectory(
        self, trajectory: np.ndarray, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """See :func:`~stratexplain.tasks.maze.draw.draw_trajectory`."""
        return draw_trajectory(trajectory, ax=ax, layout=self.layout, **options)

    def game_description(self) -> str:
        """The game in words, the system prompt of the text explanations (paper appendix B).

        See :meth:`~stratexplain.tasks.maze.words.MazeWords.game_description`.
        """
        return self.words().game_description()

    def describe_state(self, state: np.ndarray | MazeState) -> str:
        """One joint state in words, see :meth:`~stratexplain.tasks.maze.words.MazeWords.describe_state`."""
        return self.words().describe_state(state)

    def narrate(self, state_b: np.ndarray | MazeState, state_c: np.ndarray | MazeState) -> str:
        """What happened between two landmark states, see :func:`~stratexplain.tasks.maze.words.narrate_maze`."""
        from stratexplain.tasks.maze.words import MazeWords, narrate_maze

        return narrate_maze(state_b, state_c, words=MazeWords(self.layout))

    def words(self) -> Any:
        """This maze in words (:class:`~stratexplain.tasks.maze.words.MazeWords`)."""
        from stratexplain.tasks.maze.words import MazeWords

        return MazeWords(self.layout, extras=self.prompt_extras)

    def strategy_names(self, dataset: TrajectoryDataset, clusters: StrategyClusters) -> list[str]:
        """Each strategy cluster named after the strategy its representative game followed.

        For example ``"H: J1, then R: J2"``; ``"Strategy i"`` (1-based) for a cluster whose
        representative did not collect both jewels.
        """
        return [
            s.label if s is not None else f"Strategy {i + 1}"
            for i, s in enumerate(cluster_strategies_followed(clusters, dataset))
        ]

    def make_env(self, max_steps: int = 100, render_mode: str | None = None) -> MazeEnv:
        """A fresh PettingZoo environment of this maze."""
        return MazeEnv(max_steps=max_steps, render_mode=render_mode, layout=self.layout)


TASK = MazeTask()
"""The paper's maze task."""
