"""The task interface: everything task-specific that the generic pipeline needs.

Paper: Sec. IV (what the method asks of a task).
Guide: docs/own-task.md.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from matplotlib.axes import Axes

from stratexplain.data import TrajectoryDataset
from stratexplain.pipeline import strategy_names

__all__ = ["OPTIONAL_METHODS", "Task", "strategy_names"]


@runtime_checkable
class Task(Protocol):
    """A collaborative multi-agent task the pipeline can explain.

    Attributes
    ----------
    name : str
        Short identifier, e.g. ``"maze"``.
    agents : tuple of str
        Agent names in state order; the human is one of them.
    """

    name: str
    agents: tuple[str, ...]

    def dataset(self, n: int, seed: int = 0, **options: Any) -> TrajectoryDataset:
        """``n`` trajectories of the task with their latent strategy vectors."""
        ...

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Map joint states of shape (T, n) to discrete features (T, d) for landmark clustering."""
        ...

    def draw_state(self, state: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """Draw one joint state on ``ax``."""
        ...

    def draw_trajectory(self, trajectory: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """Draw a whole trajectory (the agents' paths) on ``ax``."""
        ...

    def game_description(self) -> str:
        """The game in words: the system prompt of the text explanations (paper appendix B)."""
        ...

    def describe_state(self, state: np.ndarray) -> str:
        """One joint state in words; the landmark prompts are built from these."""
        ...

    def narrate(self, state_b: np.ndarray, state_c: np.ndarray) -> str:
        """What happened between two landmark states, in under 15 words (the template narrator)."""
        ...


OPTIONAL_METHODS: tuple[str, ...] = (
    "strategy_names",
    "policy_actions",
    "policy_states",
    "strategy_policies",
)
"""Methods a task may offer beyond :class:`Task`:

- ``policy_actions(trajectory) -> (T - 1, m)``: the action of every step; with it the
  strategy-conditioned policies are estimated from each cluster's trajectories
  (:mod:`stratexplain.policies`), categorical when the task also has a finite ``action_space``
  (a sequence of actions), Gaussian otherwise; ``policy_states(states)`` gives the states the
  policies are compared on (default ``discretize``);
- ``strategy_names(dataset, clusters) -> list[str]``: a readable name per strategy cluster;
- ``strategy_policies(dataset, clusters) -> list[callable]``: per cluster, a closed-form policy
  ``pi(. | s, z_i)`` as a function ``(state, t) -> distribution`` (social navigation's feedback
  strategies), used for strategy-critical states instead of the estimate.

and the attribute ``n_landmark_clusters`` (int): the default number of state clusters per
strategy for landmarks, and ``action_space``.
"""
