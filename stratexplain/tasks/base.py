"""The task interface: what the generic pipeline needs from a collaborative task.

A task is any object with these attributes and methods (a :class:`typing.Protocol`, so a user's
own task needs no base class). Later stages use more of it: landmarks need :meth:`discretize`,
figures and videos :meth:`draw_state`, explanations the ``describe_*`` methods.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from matplotlib.axes import Axes

from stratexplain.data import TrajectoryDataset

__all__ = ["Task"]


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
