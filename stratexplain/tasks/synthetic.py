"""A minimal task around :func:`stratexplain.data.synthetic_dataset`: a worked example of the interface.

Paper: none (a minimal worked example of a task).
Guide: docs/own-task.md.

Examples
--------
>>> task = SyntheticTask()
>>> task.narrate([-2.0, 0.0, 2.0, 0.0], [0.0, 1.5, 0.0, -1.5])
'A moves up and right; B moves down and left.'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.axes import Axes

from stratexplain.data import TrajectoryDataset, synthetic_dataset
from stratexplain.style import agent_color

__all__ = ["SyntheticTask"]


@dataclass(frozen=True)
class SyntheticTask:
    """Two agents swapping sides through strategy-specific waypoints.

    Parameters
    ----------
    n_strategies : int
        Number of strategies of the generated datasets.
    cell : float
        Edge of the grid cells that :meth:`discretize` snaps positions to.
    """

    n_strategies: int = 3
    cell: float = 0.5
    name: str = "synthetic"
    agents: tuple[str, ...] = ("A", "B")

    def dataset(self, n: int, seed: int = 0, **options: Any) -> TrajectoryDataset:
        """``n`` trajectories (rounded down to a multiple of ``n_strategies``)."""
        if n < self.n_strategies:
            raise ValueError(f"n: got {n}; expected at least n_strategies = {self.n_strategies}")
        return synthetic_dataset(
            n_per_strategy=n // self.n_strategies,
            n_strategies=self.n_strategies,
            seed=seed,
            **options,
        )

    def discretize(self, states: np.ndarray) -> np.ndarray:
        """Snap every position to the centre of its grid cell."""
        return (np.floor(np.asarray(states, dtype=float) / self.cell) + 0.5) * self.cell

    def policy_actions(self, trajectory: np.ndarray) -> np.ndarray:
        """The action of every step: both agents' displacements, shape (T - 1, 4)."""
        return np.diff(np.asarray(trajectory, dtype=float), axis=0)

    def game_description(self) -> str:
        """The game in words: the plane, the agents' starts and goals."""
        return (
            "Two agents, A and B, move on an open plane; positions are (x, y), x to the right and "
            "y up. A starts at (-2.0, 0.0) and B at (2.0, 0.0); they swap sides, each ending where "
            "the other started, and pass each other on the way."
        )

    def describe_state(self, state: np.ndarray) -> str:
        """Where each agent is."""
        xy = np.asarray(state, dtype=float).reshape(len(self.agents), 2)
        return " ".join(
            f"{a} is at ({x:.1f}, {y:.1f})." for a, (x, y) in zip(self.agents, xy, strict=True)
        )

    def narrate(self, state_b: np.ndarray, state_c: np.ndarray) -> str:
        """The direction each agent moved between two states (moves under ``cell`` are ignored)."""
        b = np.asarray(state_b, dtype=float).reshape(len(self.agents), 2)
        c = np.asarray(state_c, dtype=float).reshape(len(self.agents), 2)
        clauses = []
        for a, (dx, dy) in zip(self.agents, c - b, strict=True):
            ways = [w for w, d in (("up", dy), ("down", -dy)) if d > self.cell]
            ways += [w for w, d in (("right", dx), ("left", -dx)) if d > self.cell]
            clauses.append(f"{a} moves {' and '.join(ways)}" if ways else f"{a} stays")
        text = "; ".join(clauses)
        return text[0].upper() + text[1:] + "."

    def draw_state(self, state: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """Both agents as coloured discs on the plane."""
        state = np.asarray(state, dtype=float)
        for i, agent in enumerate(self.agents):
            ax.plot(*state[2 * i : 2 * i + 2], "o", ms=10, color=agent_color(agent), label=agent)
        self._frame(ax)
        return ax

    def draw_trajectory(self, trajectory: np.ndarray, ax: Axes, **options: Any) -> Axes:
        """Both agents' paths, starts as discs."""
        trajectory = np.asarray(trajectory, dtype=float)
        for i, agent in enumerate(self.agents):
            xy = trajectory[:, 2 * i : 2 * i + 2]
            ax.plot(*xy.T, "-", color=agent_color(agent), alpha=0.8, label=agent, **options)
            ax.plot(*xy[0], "o", color=agent_color(agent))
        self._frame(ax)
        return ax

    @staticmethod
    def _frame(ax: Axes) -> None:
        ax.set_xlim(-2.8, 2.8)
        ax.set_ylim(-2.3, 2.3)
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
