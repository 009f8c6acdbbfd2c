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

__all__ = ["Task", "strategy_names"]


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


def strategy_names(task: Any, dataset: TrajectoryDataset, clusters: Any) -> list[str]:
    """Readable names of the strategy clusters: the task's ``strategy_names`` or "Strategy i".

    A task may offer ``strategy_names(dataset, clusters) -> list[str]`` (the maze names a cluster
    after the strategy its representative game followed); otherwise clusters are numbered from 1.
    """
    namer = getattr(task, "strategy_names", None)
    if callable(namer):
        names = list(namer(dataset, clusters))
        if len(names) != clusters.k:
            raise ValueError(f"strategy_names: got {len(names)} names; expected {clusters.k}")
        return names
    return [f"Strategy {i + 1}" for i in range(clusters.k)]
