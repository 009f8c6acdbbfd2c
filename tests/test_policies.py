"""Strategy policies estimated from the clusters' trajectories, checked against counts by hand."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.policies import (
    Categorical,
    Gaussian,
    closed_form_policies,
    estimate_categorical_policies,
    estimate_gaussian_policies,
    task_policies,
)
from stratexplain.tasks import get_task

MOVES = ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1))


def walk_dataset(n=24, seed=0):
    """Random walks on a 3 x 3 grid from the centre; the strategy is which way they lean."""
    rng = np.random.default_rng(seed)
    trajectories, labels = [], []
    for j in range(n):
        strategy = j % 2
        lean = np.array([0.1, 0.1, 0.1, 0.6, 0.1]) if strategy else np.array([0.1] * 4 + [0.6])
        cell, path = np.array([1, 1]), [np.array([1, 1])]
        for _ in range(int(rng.integers(4, 8))):
            move = np.array(MOVES[rng.choice(5, p=lean)])
            cell = np.clip(cell + move, 0, 2)
            path.append(cell)
        trajectories.append(np.array(path, dtype=float))
        labels.append(strategy)
    latents = np.array([[t[:, 1].mean(), t[:, 0].mean()] for t in trajectories])
    return TrajectoryDataset(trajectories, latents, ("A",), ("A.row", "A.col"), labels=labels)


def moves(trajectory):
    return np.diff(np.asarray(trajectory, dtype=float), axis=0)


@pytest.fixture(scope="module")
def walks():
    ds = walk_dataset()
    return ds, cluster_strategies(ds, k=2, seed=0)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 3.0])
def test_categorical_policies_are_the_smoothed_counts(walks, alpha):
    ds, clusters = walks
    model = estimate_categorical_policies(ds, clusters, lambda s: s, moves, MOVES, alpha)
    counted = Counter()
    for traj, c in zip(ds.trajectories, clusters.labels, strict=True):
        for a, b in zip(traj[:-1], traj[1:], strict=True):
            counted[(tuple(a), int(c), tuple(b - a))] += 1
    for key, cell in enumerate(model.keys):
        for c in range(2):
            n = np.array([counted[(tuple(cell), c, m)] for m in MOVES], dtype=float)
            dist = model.distributions(key).get(c)
            assert model.samples[key, c] == n.sum()
            if n.sum() == 0:
                assert dist is None
            else:
                np.testing.assert_allclose(dist.probs, (n + alpha) / (n + alpha).sum())
    assert model.source == "categorical" and model.smoothing == alpha
    table = model.table()
    assert table["n_clusters"].tolist() == model.n_clusters_with_data().tolist()


def test_categorical_policies_reject_unknown_actions_and_bad_smoothing(walks):
    ds, clusters = walks
    with pytest.raises(ValueError, match=r"policy_actions: got the action \[.*\]; expected one of"):
        estimate_categorical_policies(ds, clusters, lambda s: s, moves, MOVES[:3])
    with pytest.raises(ValueError, match="smoothing: got -1"):
        estimate_categorical_policies(ds, clusters, lambda s: s, moves, MOVES, smoothing=-1)
    with pytest.raises(ValueError, match="policy_actions: got shape"):
        estimate_categorical_policies(ds, clusters, lambda s: s, lambda t: t, MOVES)
    with pytest.raises(ValueError, match="action_space: got repeated actions"):
        estimate_categorical_policies(ds, clusters, lambda s: s, moves, MOVES + MOVES[:1])


def test_gaussian_policies_shrink_toward_the_pooled_actions(walks):
    ds, clusters = walks
    kappa = 2.0
    model = estimate_gaussian_policies(ds, clusters, lambda s: s, moves, smoothing=kappa)
    pooled = np.concatenate([moves(t) for t in ds.trajectories])
    mu0, sigma0 = pooled.mean(axis=0), np.cov(pooled, rowvar=False, bias=True)
    for key, cell in enumerate(model.keys):
        for c, dist in model.distributions(key).items():
            x = np.array(
                [
                    b - a
                    for traj, label in zip(ds.trajectories, clusters.labels, strict=True)
                    if label == c
                    for a, b in zip(traj[:-1], traj[1:], strict=True)
                    if np.array_equal(a, cell)
                ]
            )
            n = len(x)
            assert model.samples[key, c] == n
            np.testing.assert_allclose(dist.mean, (n * x.mean(0) + kappa * mu0) / (n + kappa))
            scatter = (x - x.mean(0)).T @ (x - x.mean(0))
            np.testing.assert_allclose(
                dist.cov, (scatter + kappa * sigma0) / (n + kappa), atol=1e-5
            )
    with pytest.raises(ValueError, match="smoothing: got 0"):
        estimate_gaussian_policies(ds, clusters, lambda s: s, moves, smoothing=0)


def test_closed_form_policies_are_evaluated_at_the_first_visit(walks):
    ds, clusters = walks

    def policy(state, step):
        return Gaussian([float(step)], [[1.0]])

    model = closed_form_policies(ds, clusters, [policy, policy])
    first = {}
    for traj in ds.trajectories:
        for t, state in enumerate(traj):
            first.setdefault(tuple(state), t)
    for key, cell in enumerate(model.keys):
        for dist in model.distributions(key).values():
            assert dist.mean[0] == first[tuple(cell)]
    visits = Counter(
        (tuple(s), int(c))
        for traj, c in zip(ds.trajectories, clusters.labels, strict=True)
        for s in traj
    )
    assert model.samples.sum() == sum(visits.values())
    with pytest.raises(ValueError, match="policies: got 1; expected one per strategy cluster"):
        closed_form_policies(ds, clusters, [policy])


class _Closed:
    def discretize(self, states):
        return np.asarray(states)

    def strategy_policies(self, dataset, clusters):
        return [lambda s, t: Categorical([1.0, 1.0])] * clusters.k


def test_task_policies_take_what_the_task_offers(walks):
    ds, clusters = walks
    maze = get_task("maze")
    games = maze.dataset(12, seed=0)
    in_maze = task_policies(maze, games, cluster_strategies(games, k=2, seed=0))
    assert in_maze.source == "categorical"
    # The maze's 25 joint moves: every distribution is over them.
    key = int(np.argmax(in_maze.n_clusters_with_data()))
    assert {len(d.probs) for d in in_maze.distributions(key).values()} == {25}
    toy = get_task("synthetic", n_strategies=2)
    points = toy.dataset(10, seed=0)
    assert task_policies(toy, points, cluster_strategies(points, k=2)).source == "gaussian"
    assert task_policies(_Closed(), ds, clusters).source == "closed form"
    assert task_policies(object(), ds, clusters) is None
