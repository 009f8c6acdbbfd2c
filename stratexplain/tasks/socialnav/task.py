"""The social navigation task (paper Sec. VII) behind the :class:`~stratexplain.tasks.base.Task`
interface: datasets of solved games, the grid of landmarks, drawing, the strategies' policies.

Examples
--------
>>> task = SocialNavigation()
>>> task.name, task.agents, task.scenario.x0.shape, task.game
('socialnav', ('1', '2', '3'), (12,), 'ilqgames_jl')
>>> SocialNavigation(game="cpp_example").scenario.proximity
1.2
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from matplotlib.axes import Axes

from stratexplain import ilqgames
from stratexplain._validation import fail as _fail
from stratexplain.data import TrajectoryDataset
from stratexplain.narration.narrator import MAX_WORDS
from stratexplain.policies import DEFAULT_SMOOTHING
from stratexplain.tasks.socialnav import draw
from stratexplain.tasks.socialnav.dataset import solve_dataset, solve_games
from stratexplain.tasks.socialnav.game import (
    AGENTS,
    N_AGENTS,
    NOMINAL,
    STATE_COLUMNS,
    STATE_DIM,
    Scenario,
    scenario_of,
)
from stratexplain.tasks.socialnav.policies import feedback_actions, strategy_policies
from stratexplain.tasks.socialnav.words import SocialNavWords, narrate_socialnav

__all__ = ["SocialNavigation"]


@dataclass(frozen=True)
class SocialNavigation:
    """The social navigation task (implements :class:`~stratexplain.tasks.base.Task`).

    Parameters
    ----------
    game : {"ilqgames_jl", "cpp_example"}
        The game by name (:data:`~stratexplain.tasks.socialnav.game.SCENARIOS`): the paper's
        (iLQGames.jl's, the default) or the C++ ILQGames example (the benchmark game).
    scenario : Scenario, optional
        The game itself, instead of ``game`` (its ``name`` then names it).
    x64 : bool
        Solve the datasets' games in float64 (see
        :func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`; the default, so that the
        same seed gives the same games on any machine and batch shape).
    resolution : float
        Grid cell size (m) of :meth:`discretize`.
    solver_options : dict
        Overrides of :data:`~stratexplain.tasks.socialnav.dataset.SOLVER_OPTIONS`.
    perturbation_scale : float
        The ``scale`` of the initial-state perturbations of :meth:`dataset` (the paper profile's
        0.3, where the games fall into clear passing modes).
    n_landmark_clusters : int
        The default number of state clusters ``k_i`` per strategy for landmarks.
    """

    game: str = NOMINAL.name
    scenario: Scenario | None = None
    x64: bool = True
    resolution: float = 0.5
    solver_options: dict[str, Any] = field(default_factory=dict)
    perturbation_scale: float = 0.3
    n_landmark_clusters: int = 8
    name: str = "socialnav"
    agents: tuple[str, ...] = AGENTS

    def __post_init__(self) -> None:
        if self.scenario is None:
            object.__setattr__(self, "scenario", scenario_of(self.game))
        elif not isinstance(self.scenario, Scenario):
            raise TypeError(f"scenario: got {self.scenario!r}; expected a Scenario or None")
        else:
            object.__setattr__(self, "game", self.scenario.name)
        if not isinstance(self.x64, bool):
            raise TypeError(f"x64: got {self.x64!r}; expected True or False")

    def dataset(
        self, n: int, seed: int = 0, latent: str = "response", **options: Any
    ) -> TrajectoryDataset:
        """``n`` solved perturbed games, see
        :func:`~stratexplain.tasks.socialnav.dataset.solve_dataset` (``options`` go there).

        The perturbations have this task's ``perturbation_scale`` unless ``scale`` is given.
        """
        options.setdefault("scale", self.perturbation_scale)
        options.setdefault("x64", self.x64)
        return solve_dataset(
            n=n,
            seed=seed,
            latent=latent,
            scenario=self.scenario,
            **{**self.solver_options, **options},
        )

    def words(self) -> SocialNavWords:
        """This scenario in words (:class:`~stratexplain.tasks.socialnav.words.SocialNavWords`)."""
        return SocialNavWords(scenario=self.scenario)

    def game_description(self) -> str:
        """The game description prompt: the plane, each agent's start and goal, the rules."""
        return self.words().game_description()

    def describe_state(self, state: np.ndarray) -> str:
        """Where each agent is, where it heads and how fast."""
        return self.words().describe_state(state)

    def narrate(self, state_b: np.ndarray, state_c: np.ndarray, max_words: int = MAX_WORDS) -> str:
        """Who goes first, who yields and the passing side, see
        :func:`~stratexplain.tasks.socialnav.words.narrate_socialnav`."""
        return narrate_socialnav(state_b, state_c, words=self.words(), max_words=max_words)

    def member_actions(
        self, dataset: TrajectoryDataset, states: np.ndarray, steps: np.ndarray
    ) -> np.ndarray:
        """Every game's feedback strategy at given states and steps (for critical states).

        See :func:`~stratexplain.tasks.socialnav.policies.feedback_actions`.
        """
        return feedback_actions(dataset, states, steps)

    def strategy_policies(
        self, dataset: TrajectoryDataset, clusters: Any, smoothing: float = DEFAULT_SMOOTHING
    ) -> list[Callable[[np.ndarray, int], Any]]:
        """Each cluster's Gaussian of its member games' feedback strategies.

        See :func:`~stratexplain.tasks.socialnav.policies.strategy_policies`.
        """
        return strategy_policies(dataset, clusters, smoothing=smoothing)

    def solve(self, x0: np.ndarray | None = None, **options: Any) -> ilqgames.Solution:
        """Solve the game from ``x0`` (default the nominal initial state; (B, 12) for a batch),
        in float64 when ``x64`` (this task's unless given)."""
        x0 = self.scenario.x0 if x0 is None else x0
        options.setdefault("x64", self.x64)
        return solve_games(x0, scenario=self.scenario, **{**self.solver_options, **options})

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Agents' positions on a grid of ``resolution`` metres: (T, 12) -> (T, 6) integer cells."""
        states = np.asarray(states, dtype=float)
        if states.ndim != 2 or states.shape[1] != len(STATE_COLUMNS):
            raise _fail(
                "states", f"an array of shape {states.shape}", f"shape (T, {len(STATE_COLUMNS)})"
            )
        pos = states.reshape(len(states), N_AGENTS, STATE_DIM)[..., :2].reshape(len(states), -1)
        return np.floor(pos / self.resolution).astype(int)

    def draw_state(self, state: np.ndarray, ax: Axes | None = None, **options: Any) -> Axes:
        """The agents as triangles (pointing along their headings) and their goals as diamonds.

        See :func:`~stratexplain.tasks.socialnav.draw.draw_state`.
        """
        return draw.draw_state(state, self.scenario.goal_array, ax=ax, **options)

    def draw_background(self, states: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """The goals, on axes that fit every state of a video.

        See :func:`~stratexplain.tasks.socialnav.draw.draw_background`.
        """
        return draw.draw_background(states, self.scenario.goal_array, ax=ax, **options)

    def draw_moving(self, state: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """The agents of one state, see :func:`~stratexplain.tasks.socialnav.draw.draw_moving`."""
        return draw.draw_moving(state, ax, **options)

    def draw_trajectory(
        self, trajectory: np.ndarray, ax: Axes | None = None, **options: Any
    ) -> Axes:
        """Paths of the agents, triangles at their starts, diamonds at their goals (Fig. 7, right).

        See :func:`~stratexplain.tasks.socialnav.draw.draw_trajectory`.
        """
        return draw.draw_trajectory(trajectory, self.scenario.goal_array, ax=ax, **options)
