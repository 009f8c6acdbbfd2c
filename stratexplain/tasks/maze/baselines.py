"""Baselines the landmark robot must beat: a reactive robot without landmarks, and landmarks of
clusters with permuted labels.

Paper: Sec. VI-B (baselines beyond the paper).
Guide: docs/robot.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from sklearn.metrics import silhouette_samples

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.partner import DEFAULT_FLOOR, bayes_update
from stratexplain.pipeline import TaskLandmarks, task_landmarks
from stratexplain.tasks.maze.game import LAYOUT, NO_JEWEL, MazeLayout, MazeState
from stratexplain.tasks.maze.robot import MazeRobot, RobotLandmarks, robot_landmarks

__all__ = [
    "OBJECTS",
    "ReactiveRobot",
    "permuted_clusters",
    "shuffled_landmarks",
]

OBJECTS: tuple[str, ...] = ("J1", "J2", "B1", "B2", "E1", "E2")
"""The maze's objects the reactive robot's belief runs over: jewels, buttons, exits."""


class ReactiveRobot(MazeRobot):
    """A robot without landmarks that infers which of the maze's objects the human is heading for.

    Parameters
    ----------
    beta, floor, tolerance, hysteresis, pocket_wait, yield_after, seed, layout
        As for :class:`~stratexplain.tasks.maze.robot.MazeRobot`.
    prior : array of shape (6,), optional
        The belief over :data:`OBJECTS` at the start (default uniform).

    Attributes
    ----------
    goal_belief : ndarray of shape (6,)
        The belief over the object the human heads for.
    goal : int
        The index (into :data:`OBJECTS`) of the object the robot acts on.

    Notes
    -----
    It has no belief over strategy clusters (``k`` is 0, ``belief`` empty, ``followed`` -1), so
    a game with it identifies no cluster. ``counts["goal_switches"]`` counts how often the object
    it acts on changed.

    Examples
    --------
    >>> from stratexplain.tasks.maze.game import initial_state, step
    >>> bot = ReactiveRobot()
    >>> s = initial_state()
    >>> for _ in range(2):                          # the human walks up, toward button B1
    ...     nxt = step(s, (1, bot.act(s))).state
    ...     _ = bot.observe(s, 1, nxt)
    ...     s = nxt
    >>> OBJECTS[bot.goal]
    'B1'
    """

    def __init__(
        self,
        beta: float = 2.0,
        floor: float = DEFAULT_FLOOR,
        prior: Sequence[float] | None = None,
        tolerance: int = 1,
        hysteresis: float = 1.5,
        pocket_wait: int = 2,
        yield_after: int = 2,
        seed: int = 0,
        layout: MazeLayout = LAYOUT,
    ) -> None:
        n = len(OBJECTS)
        if prior is None:
            self.goal_prior = np.full(n, 1.0 / n)
        else:
            p = np.asarray(prior, dtype=float)
            if p.shape != (n,) or np.any(p < 0) or not np.isclose(p.sum(), 1.0):
                raise _fail(
                    "prior", np.round(p, 4).tolist(), f"a distribution over {list(OBJECTS)}"
                )
            self.goal_prior = p
        super().__init__(
            RobotLandmarks.empty(),
            beta=beta,
            floor=floor,
            tolerance=tolerance,
            hysteresis=hysteresis,
            pocket_wait=pocket_wait,
            yield_after=yield_after,
            seed=seed,
            layout=layout,
        )

    def reset(self, state: MazeState | None = None) -> None:
        """Start a new game: the object belief back to its prior."""
        super().reset(state)
        geo = self._geo
        self._cells = (*geo.jewels, *geo.buttons, *geo.exits)
        self.goal_belief = self.goal_prior.copy()
        self.goal = self._best_goal(np.ones(len(OBJECTS), dtype=bool))
        self.counts["goal_switches"] = 0

    # -- inference ------------------------------------------------------------------------
    def _goal_parts(self, state: MazeState) -> list[tuple[int, int] | None]:
        """Each object as a human part ``(cell, jewel)``; None for a jewel that is no goal."""
        hj, rj = state.h_jewel, state.r_jewel
        parts: list[tuple[int, int] | None] = []
        for i, cell in enumerate(self._cells):
            if i < 2:
                jewel = i + 1
                parts.append(None if hj != NO_JEWEL or rj == jewel else (cell, jewel))
            else:
                parts.append((cell, hj))
        return parts

    def _best_goal(self, feasible: np.ndarray) -> int:
        scores = np.where(feasible, self.goal_belief, -1.0)
        return int(np.argmax(scores))  # ties: the first object of OBJECTS

    def observe(self, state: MazeState, human_action: int, next_state: MazeState) -> np.ndarray:
        """Update the object belief from the human's action in ``state`` (eq. 3)."""
        lik = self._action_likelihood(state, human_action, self._goal_parts(state))
        self.goal_belief = bayes_update(self.goal_belief, lik, self.floor)
        feasible = np.array([p is not None for p in self._goal_parts(next_state)])
        best = self._best_goal(feasible)
        if best != self.goal and (
            not feasible[self.goal]
            or self.goal_belief[best] > self.hysteresis * self.goal_belief[self.goal]
        ):
            self.goal = best
            self.counts["goal_switches"] += 1
        return super().observe(state, human_action, next_state)

    # -- acting ---------------------------------------------------------------------------
    def _target_cell(self, state: MazeState) -> tuple[int, str]:
        geo = self._geo
        name = OBJECTS[self.goal]
        kind, number = name[0], int(name[1])
        hj, rj = state.h_jewel, state.r_jewel
        if rj == NO_JEWEL:
            if hj == NO_JEWEL:
                if kind == "J":  # open the human's door
                    return geo.buttons[number - 1], "goal"
                if kind == "B":  # the human opens this door: take its jewel
                    return geo.jewels[number - 1], "goal"
                return self._goal_cell(state), "goal"
            return geo.jewels[(3 - hj) - 1], "goal"
        if hj == NO_JEWEL:
            return geo.buttons[(3 - rj) - 1], "goal"
        if kind == "E":
            other = geo.exits[2 - number]
            if other != geo.index[state.h]:
                return other, "goal"
        return self._goal_cell(state), "goal"


# ---------------------------------------------------------------------------------------- shuffled
def permuted_clusters(
    clusters: StrategyClusters, seed: int, latents: np.ndarray | None = None
) -> StrategyClusters:
    """The same clustering with its labels permuted across the trajectories (a seeded null).

    Cluster sizes stay as they are; each cluster's feature centre is the mean of its new members'
    features, its representative the member nearest to that centre, its latent centre the mean of
    its members' ``latents`` (the old centres when ``latents`` is not given), and the per-sample
    silhouette is recomputed for the new labels.

    Parameters
    ----------
    clusters : StrategyClusters
    seed : int
        Seed of the permutation.
    latents : array of shape (l, q), optional
        The clustered latent vectors (``TrajectoryDataset.latents``).

    Returns
    -------
    StrategyClusters
    """
    if not isinstance(clusters, StrategyClusters):
        raise _fail("clusters", type(clusters).__name__, "StrategyClusters")
    seed = check_int("seed", seed, low=0)
    labels = np.random.default_rng(seed).permutation(clusters.labels)
    features = np.asarray(clusters.features, dtype=float)
    centres = np.stack([features[labels == c].mean(axis=0) for c in range(clusters.k)])
    representatives = np.array(
        [
            int(m[np.argmin(((features[m] - centres[c]) ** 2).sum(axis=1))])
            for c in range(clusters.k)
            for m in [np.flatnonzero(labels == c)]
        ],
        dtype=np.int64,
    )
    centers = clusters.centers
    if latents is not None:
        z = np.asarray(latents, dtype=float)
        if z.shape[0] != labels.size:
            raise _fail("latents", f"{z.shape[0]} rows", f"one row per trajectory ({labels.size})")
        centers = np.stack([z[labels == c].mean(axis=0) for c in range(clusters.k)])
    sample = (
        silhouette_samples(features, labels)
        if 1 < clusters.k < labels.size
        else clusters.sample_silhouette
    )
    return replace(
        clusters,
        labels=labels,
        centers=centers,
        representatives=representatives,
        feature_centers=centres,
        sample_silhouette=sample,
    )


def shuffled_landmarks(
    task: Any,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    seed: int = 0,
    n_state_clusters: int | None = None,
    min_coverage: float = 0.95,
    layout: MazeLayout = LAYOUT,
) -> tuple[RobotLandmarks, TaskLandmarks]:
    """The robot's landmarks for clusters whose labels were permuted (:func:`permuted_clusters`).

    Parameters
    ----------
    task : Task
        The maze task (its discretisation and policies).
    dataset, clusters
        The demonstrations and their strategy clusters.
    seed : int
        Seed of the permutation (and of the landmarks' state clustering).
    n_state_clusters, min_coverage
        As for :func:`~stratexplain.pipeline.task_landmarks`.
    layout : MazeLayout

    Returns
    -------
    (RobotLandmarks, TaskLandmarks)
        The shuffled clusters' landmarks as the robot takes them, and the pipeline's result.
    """
    shuffled = permuted_clusters(clusters, seed, dataset.latents)
    found = task_landmarks(
        task,
        dataset,
        shuffled,
        n_state_clusters=n_state_clusters,
        min_coverage=min_coverage,
        seed=seed,
    )
    return robot_landmarks(found, layout), found
