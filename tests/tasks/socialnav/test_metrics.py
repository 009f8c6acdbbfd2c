"""Measures of social navigation trajectories: passing sides, closest approach, speeds."""

from __future__ import annotations

import math

import numpy as np

from stratexplain.tasks import socialnav as sn


def test_passing_sides():
    # Agent 1 moves along +x; agent 2 passes above it (on its left), agent 3 far below.
    t = np.linspace(-2, 2, 21)
    xs = np.zeros((21, 12))
    xs[:, 0] = t  # agent 1: x = t, y = 0, heading 0
    xs[:, 4], xs[:, 5], xs[:, 7] = -t, 1.0, math.pi  # agent 2 at y = 1 moving along -x
    xs[:, 8], xs[:, 9], xs[:, 11] = 0.0, -2.0 - t, -math.pi / 2  # agent 3 below, moving down
    sides = sn.passing_sides(xs)
    assert sides.tolist() == [1, -1, 1]
    assert sn.passing_sides(np.stack([xs, xs])).shape == (2, 3)


def test_closest_approach_and_speeds_keep_the_batch_axes():
    rng = np.random.default_rng(0)
    xs = rng.normal(size=(2, 5, 7, 12))
    pos = xs.reshape(2, 5, 7, 3, 4)[..., :2]
    brute = np.min(
        [np.linalg.norm(pos[..., i, :] - pos[..., j, :], axis=-1) for i, j in sn.PAIRS], axis=(0, 3)
    )
    np.testing.assert_allclose(sn.min_pairwise_distance(xs), brute)
    np.testing.assert_array_equal(sn.speeds(xs), xs[..., 2::4])
