"""The collaborative maze (paper Sec. VI; Co-GAIL's level 1): the task as the pipeline sees it.

This module is the maze's public face. The work is done in small modules, re-exported here:

- :mod:`~stratexplain.tasks.maze_game`: layout, state and the pure step function (the rules);
- :mod:`~stratexplain.tasks.maze_env`: the PettingZoo ``ParallelEnv`` and :func:`run_episode`;
- :mod:`~stratexplain.tasks.maze_planner`: the four :class:`Strategy` values and :func:`plan`;
- :mod:`~stratexplain.tasks.maze_demos`: the human-like demonstrator and :func:`demonstrations`;
- :mod:`~stratexplain.tasks.maze_draw`: pictures of states and games.

:data:`TASK`, a :class:`MazeTask`, implements the :class:`~stratexplain.tasks.base.Task` interface.

Examples
--------
>>> from stratexplain.tasks import maze
>>> ds = maze.TASK.dataset(8, seed=0)
>>> ds.agents, ds.state_columns[:3]
(('H', 'R'), ('H.row', 'H.col', 'H.jewel'))
>>> [maze.Strategy(label).short_name for label in sorted(set(ds.labels.tolist()))]
['HJ1-RJ2', 'RJ2-HJ1', 'RJ1-HJ2', 'HJ2-RJ1']
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from stratexplain.clustering import StrategyClusters
from stratexplain.critical import Categorical
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.maze_demos import (
    POSITION_COLUMNS,
    Demonstrator,
    Game,
    demonstrations,
    human_exits,
    play_game,
)
from stratexplain.tasks.maze_draw import draw_maze, draw_state, draw_trajectory, trajectory_events
from stratexplain.tasks.maze_env import Episode, MazeEnv, Policy, run_episode
from stratexplain.tasks.maze_game import (
    ACTION_NAMES,
    ACTIONS,
    AGENTS,
    LAYOUT,
    MAZE_MAP,
    NO_JEWEL,
    STATE_COLUMNS,
    Cell,
    MazeLayout,
    MazeState,
    StepResult,
    check_action,
    check_state,
    doors_open,
    initial_state,
    is_success,
    render_ascii,
    state_from_vector,
    state_to_vector,
    step,
)
from stratexplain.tasks.maze_landmarks import landmark_features, strategy_policies
from stratexplain.tasks.maze_planner import (
    PlayerPlan,
    Strategy,
    Subgoal,
    choose_exits,
    distance_field,
    plan,
    shortest_path,
    stage,
    strategy_of,
)

__all__ = [
    "ACTIONS",
    "ACTION_NAMES",
    "AGENTS",
    "LAYOUT",
    "MAZE_MAP",
    "NO_JEWEL",
    "POSITION_COLUMNS",
    "STATE_COLUMNS",
    "TASK",
    "Cell",
    "Demonstrator",
    "Episode",
    "Game",
    "MazeEnv",
    "MazeLayout",
    "MazeState",
    "MazeTask",
    "PlayerPlan",
    "Policy",
    "StepResult",
    "Strategy",
    "Subgoal",
    "check_action",
    "check_state",
    "choose_exits",
    "cluster_strategies_followed",
    "demonstrations",
    "DISCRETE_COLUMNS",
    "discretize",
    "distance_field",
    "doors_open",
    "draw_maze",
    "draw_state",
    "draw_trajectory",
    "human_exits",
    "initial_state",
    "is_success",
    "length_spread",
    "plan",
    "play_game",
    "render_ascii",
    "run_episode",
    "shortest_path",
    "stage",
    "state_from_vector",
    "state_to_vector",
    "step",
    "strategy_of",
    "trajectory_events",
]

DISCRETE_COLUMNS: tuple[str, ...] = (*STATE_COLUMNS, "D1.open", "D2.open")
"""The features of :func:`discretize`: the state plus whether each door is open."""


def length_spread(dataset: TrajectoryDataset) -> pd.DataFrame:
    """How much game lengths vary within each true strategy of a demonstration dataset.

    Returns
    -------
    DataFrame
        One row per strategy: ``strategy`` (label), ``name`` (short name), ``n``, ``min``, ``q1``,
        ``median``, ``q3``, ``max``, ``mean`` and ``std`` of the number of steps per game.
    """
    if dataset.labels is None:
        raise ValueError("dataset: got a dataset without labels; expected true strategy labels")
    steps = dataset.lengths - 1
    rows = []
    for label in sorted(set(dataset.labels.tolist())):
        x = steps[dataset.labels == label]
        rows.append({
            "strategy": int(label), "name": Strategy(int(label)).short_name, "n": int(x.size),
            "min": int(x.min()), "q1": float(np.percentile(x, 25)), "median": float(np.median(x)),
            "q3": float(np.percentile(x, 75)), "max": int(x.max()), "mean": float(x.mean()),
            "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
        })  # fmt: skip
    return pd.DataFrame(rows)


def cluster_strategies_followed(
    clusters: StrategyClusters, dataset: TrajectoryDataset
) -> list[Strategy | None]:
    """The strategy each cluster's representative game followed (read from its jewel pickups)."""
    return [strategy_of(dataset.trajectories[int(i)]) for i in clusters.representatives]


def discretize(states: np.ndarray, layout: MazeLayout = LAYOUT) -> np.ndarray:
    """Discrete features of joint states, for landmark clustering.

    The maze's states are already discrete; this checks them, returns them as integers and adds
    whether each door is open (someone on its button), columns :data:`DISCRETE_COLUMNS`.

    Parameters
    ----------
    states : array of shape (T, 6) or (6,)

    Returns
    -------
    ndarray of int, shape (T, 8)
    """
    arr = np.asarray(states, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != len(STATE_COLUMNS):
        raise ValueError(
            f"states: got an array of shape {np.shape(states)}; expected shape (T, {len(STATE_COLUMNS)})"
        )
    rows = []
    for vector in arr:
        s = state_from_vector(vector, layout=layout)
        rows.append([*state_to_vector(s), *doors_open(s, layout)])
    return np.array(rows, dtype=np.int64).reshape(-1, len(DISCRETE_COLUMNS))


class MazeTask:
    """The collaborative maze as a :class:`~stratexplain.tasks.base.Task`.

    Parameters
    ----------
    layout : MazeLayout
        The maze (default: the paper's).
    """

    name = "maze"
    agents: tuple[str, ...] = AGENTS
    state_columns: tuple[str, ...] = STATE_COLUMNS
    strategies: tuple[Strategy, ...] = tuple(Strategy)

    def __init__(self, layout: MazeLayout = LAYOUT) -> None:
        self.layout = layout

    def __repr__(self) -> str:
        return "MazeTask()"

    def dataset(self, n: int, seed: int = 0, **options: Any) -> TrajectoryDataset:
        """``n`` successful human-like games; see :func:`demonstrations` for the options."""
        return demonstrations(n=n, seed=seed, layout=self.layout, **options)

    n_landmark_clusters: int = 10
    """The default number of state clusters ``k_i`` per strategy for landmarks."""

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Event-weighted features for landmarks, see :func:`~stratexplain.tasks.maze_landmarks.landmark_features`.

        The exact discretisation (state plus door flags) is the module function :func:`discretize`.
        """
        return landmark_features(states, self.layout)

    def strategy_policies(
        self, dataset: TrajectoryDataset, clusters: StrategyClusters, beta: float = 2.0
    ) -> list[Callable[[np.ndarray, int], Categorical]]:
        """The strategy planner's Boltzmann policies, one per cluster (for critical states).

        See :func:`~stratexplain.tasks.maze_landmarks.strategy_policies`.
        """
        return strategy_policies(dataset, clusters, beta=beta, layout=self.layout)

    def draw_state(
        self, state: np.ndarray | MazeState, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """See :func:`~stratexplain.tasks.maze_draw.draw_state`."""
        return draw_state(state, ax=ax, layout=self.layout, **options)

    def draw_trajectory(
        self, trajectory: np.ndarray, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """See :func:`~stratexplain.tasks.maze_draw.draw_trajectory`."""
        return draw_trajectory(trajectory, ax=ax, layout=self.layout, **options)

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
