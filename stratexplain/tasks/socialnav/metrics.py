"""Measures of social navigation trajectories: closest approach, passing sides, speeds.

Every function takes joint trajectories of shape ``(..., T, 12)`` (any leading batch axes).
"""

from __future__ import annotations

import numpy as np

from stratexplain.tasks.socialnav.game import N_AGENTS, STATE_DIM

__all__ = ["PAIRS", "min_pairwise_distance", "passing_modes", "passing_sides", "speeds"]

#: The pairs of agents (indices), in the order of :func:`passing_sides`.
PAIRS: tuple[tuple[int, int], ...] = ((0, 1), (0, 2), (1, 2))


def _agents(xs: np.ndarray) -> np.ndarray:
    """``xs`` (..., T, 12) as (..., T, 3, 4): one row per agent."""
    xs = np.asarray(xs, dtype=float)
    return xs.reshape(*xs.shape[:-1], N_AGENTS, STATE_DIM)


def min_pairwise_distance(xs: np.ndarray) -> np.ndarray:
    """Smallest distance between any two agents over each trajectory; xs (..., T, 12) -> (...).

    Examples
    --------
    >>> xs = np.zeros((2, 12))
    >>> xs[:, 4], xs[:, 9] = [3.0, 2.0], [4.0, 5.0]
    >>> float(min_pairwise_distance(xs))
    2.0
    """
    pos = _agents(xs)[..., :2]
    dists = [
        np.linalg.norm(pos[..., i, :] - pos[..., j, :], axis=-1)
        for i in range(N_AGENTS)
        for j in range(i + 1, N_AGENTS)
    ]
    return np.min(np.stack(dists, axis=-1), axis=(-1, -2))


def passing_sides(xs: np.ndarray) -> np.ndarray:
    """On which side each pair of agents passes: +1 when, at their closest approach, the second
    agent of the pair is on the first one's left, -1 on its right.

    Parameters
    ----------
    xs : array, shape (..., T, 12)

    Returns
    -------
    ndarray of int, shape (..., 3)
        For the pairs (1, 2), (1, 3), (2, 3). The 2^3 combinations are the game's discrete
        interaction modes.
    """
    s = _agents(xs)
    sides = []
    for i, j in PAIRS:
        rel = s[..., j, :2] - s[..., i, :2]
        closest = np.argmin(np.linalg.norm(rel, axis=-1), axis=-1)[..., None, None]
        rel_c = np.take_along_axis(rel, closest, axis=-2)[..., 0, :]
        psi = np.take_along_axis(s[..., i, 3], closest[..., 0], axis=-1)[..., 0]
        cross = np.cos(psi) * rel_c[..., 1] - np.sin(psi) * rel_c[..., 0]
        sides.append(np.where(cross >= 0, 1, -1))
    return np.stack(sides, axis=-1)


def passing_modes(xs: np.ndarray) -> np.ndarray:
    """Each game's passing mode in words: the sides of :func:`passing_sides` as ``L``/``R`` for
    the pairs (1, 2), (1, 3), (2, 3); xs (..., T, 12) -> (...) strings such as ``"L R L"``.

    Examples
    --------
    >>> xs = np.zeros((2, 12))
    >>> xs[:, 4], xs[:, 9] = [3.0, 2.0], [4.0, 5.0]
    >>> str(passing_modes(xs))
    'L L L'
    """
    sides = passing_sides(xs)
    words = np.where(sides > 0, "L", "R")
    return np.apply_along_axis(" ".join, -1, words) if words.ndim > 1 else np.array(" ".join(words))


def speeds(xs: np.ndarray) -> np.ndarray:
    """The agents' speeds, xs (..., T, 12) -> (..., T, 3)."""
    return _agents(xs)[..., 2]
