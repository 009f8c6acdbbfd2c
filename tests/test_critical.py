"""Strategy-critical states: KL divergences against scipy, the branching point of known policies,
critical states of policies estimated from the clusters (recomputed by hand), the first landmark."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import stats

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import (
    DEFAULT_THRESHOLD,
    Categorical,
    Gaussian,
    find_critical_states,
    kl_divergence,
    mean_pairwise_kl,
    strategy_criticality,
    with_initial_landmarks,
)
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import find_landmarks
from stratexplain.policies import estimate_categorical_policies


def test_categorical_kl_matches_scipy():
    rng = np.random.default_rng(0)
    for _ in range(20):
        p, q = rng.dirichlet(np.ones(5)), rng.dirichlet(np.ones(5))
        assert kl_divergence(Categorical(p), Categorical(q)) == pytest.approx(
            stats.entropy(p, q), rel=1e-10
        )


def test_categorical_kl_with_impossible_action_is_large_but_finite():
    value = kl_divergence(Categorical([0.5, 0.5]), Categorical([1.0, 0.0]))
    assert np.isfinite(value) and value > 10


def test_gaussian_kl_matches_monte_carlo():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(2, 2))
    b = rng.normal(size=(2, 2))
    p = Gaussian([0.3, -0.2], a @ a.T + 0.5 * np.eye(2))
    q = Gaussian([-0.4, 0.6], b @ b.T + 0.5 * np.eye(2))
    x = stats.multivariate_normal(p.mean, p.cov).rvs(size=400_000, random_state=2)
    mc = np.mean(
        stats.multivariate_normal(p.mean, p.cov).logpdf(x)
        - stats.multivariate_normal(q.mean, q.cov).logpdf(x)
    )
    assert kl_divergence(p, q) == pytest.approx(mc, rel=0.02)
    # 1-D closed form: KL(N(0, 1) || N(1, 4)) = ln 2 + (1 + 1) / 8 - 1/2.
    assert kl_divergence(Gaussian([0.0], [[1.0]]), Gaussian([1.0], [[4.0]])) == pytest.approx(
        np.log(2) + 2 / 8 - 0.5
    )


def test_mean_pairwise_kl_is_over_k_squared():
    p, q, r = Categorical([0.9, 0.1]), Categorical([0.1, 0.9]), Categorical([0.5, 0.5])
    by_hand = sum(stats.entropy(a.probs, b.probs) for a in (p, q, r) for b in (p, q, r)) / 9
    assert mean_pairwise_kl([p, q, r]) == pytest.approx(by_hand)
    assert mean_pairwise_kl([p, p]) == 0.0


def test_distribution_errors():
    with pytest.raises(ValueError, match="probs"):
        Categorical([-0.1, 1.1])
    with pytest.raises(ValueError, match="cov"):
        Gaussian([0.0, 0.0], np.eye(3))
    with pytest.raises(ValueError, match="symmetric positive definite"):
        Gaussian([0.0], [[0.0]])
    with pytest.raises(ValueError, match="two Categorical or two Gaussian"):
        kl_divergence(Categorical([1.0]), Gaussian([0.0], [[1.0]]))
    with pytest.raises(ValueError, match="at least 2 strategies"):
        mean_pairwise_kl([Categorical([1.0])])


def test_the_default_threshold_is_one_bit_and_bounds_the_mutual_information():
    assert DEFAULT_THRESHOLD == pytest.approx(np.log(2))
    rng = np.random.default_rng(3)
    for _ in range(20):
        dists = [Categorical(rng.dirichlet(np.ones(4))) for _ in range(3)]
        mixture = np.mean([d.probs for d in dists], axis=0)
        mutual_information = np.mean([stats.entropy(d.probs, mixture) for d in dists])
        assert mean_pairwise_kl(dists) >= mutual_information - 1e-12


def branching_dataset():
    """Two strategies share a corridor for 4 steps (x = 0..3), then one goes up and one down."""
    trajectories, labels = [], []
    for strategy, direction in enumerate((1.0, -1.0)):
        for shift in range(6):
            prefix = np.c_[np.arange(4.0), np.zeros(4)]
            branch = np.c_[np.full(5, 3.0), direction * np.arange(1.0, 6.0) + 0.01 * shift]
            trajectories.append(np.r_[prefix, branch])
            labels.append(strategy)
    latents = np.array([t[-1] for t in trajectories])
    return TrajectoryDataset(trajectories, latents, ("A",), ("A.x", "A.y"), labels=labels)


def corridor_policy(direction):
    """Go right along the corridor, then turn toward ``direction`` at x = 3 (actions: right, up, down)."""

    def policy(state, step):
        if state[0] < 3:
            return Categorical([0.9, 0.05, 0.05])
        if direction > 0:
            return (
                Categorical([0.05, 0.9, 0.05]) if state[1] >= 0 else Categorical([0.05, 0.05, 0.9])
            )
        return Categorical([0.05, 0.05, 0.9]) if state[1] <= 0 else Categorical([0.05, 0.9, 0.05])

    return policy


def early_policy(direction):
    """Prefers turning toward ``direction`` from x = 2 on, one step before the corridor ends."""

    def policy(state, step):
        if state[0] < 2:
            return Categorical([0.9, 0.05, 0.05])
        return Categorical([0.1, 0.8, 0.1]) if direction > 0 else Categorical([0.1, 0.1, 0.8])

    return policy


def _directions(ds, clusters):
    return [1.0 if ds.labels[clusters.members(c)[0]] == 0 else -1.0 for c in range(2)]


def test_the_branching_point_of_closed_form_policies():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    policies = [corridor_policy(d) for d in _directions(ds, clusters)]
    score = strategy_criticality(ds.trajectories[0], policies)
    assert np.all(score[:3] == 0.0) and score[3] > 1.0
    result = find_critical_states(ds, clusters, policies, threshold=0.5)
    # Only the corridor is shared: the branches are scored nowhere, whatever their policies say.
    rows = result.scores.query("strategy == 0")
    assert rows["scored"].tolist() == [True] * 4 + [False] * 5
    assert rows["criticality"].iloc[4:].isna().all()
    assert result.critical()["state"].tolist() == ["[3, 0]"]
    assert result.initial_steps.tolist() == [3, 3]
    np.testing.assert_array_equal(result.initial_states, [[3.0, 0.0], [3.0, 0.0]])
    table = result.per_strategy
    assert table["has_critical"].tolist() == [True, True]
    assert table["coverage"].tolist() == [1.0, 1.0]
    assert table["time"].tolist() == [pytest.approx(3 / 8)] * 2
    with pytest.raises(ValueError, match="policies: got 1; expected one per strategy cluster"):
        find_critical_states(ds, clusters, policies[:1])
    with pytest.raises(ValueError, match="policies: got object"):
        find_critical_states(ds, clusters, object())


def test_of_two_critical_shared_states_the_later_is_where_strategies_part():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    policies = [early_policy(d) for d in _directions(ds, clusters)]
    result = find_critical_states(ds, clusters, policies, threshold=0.5)
    rows = result.scores.query("strategy == 0")
    assert rows["critical"].tolist() == [False, False, True, True] + [False] * 5
    # x = 2 and x = 3 are both critical and passed by every game: the later one is chosen.
    assert result.initial_steps.tolist() == [3, 3]
    assert result.per_strategy["n_critical"].tolist() == [2, 2]


def test_a_strategy_without_a_critical_state_says_so():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    policies = [early_policy(d) for d in _directions(ds, clusters)]
    none = find_critical_states(ds, clusters, policies, threshold=100.0)
    assert none.per_strategy["has_critical"].tolist() == [False, False]
    assert none.initial_steps.tolist() == [-1, -1]
    assert np.isnan(none.initial_states).all()
    assert none.critical().empty
    landmarks = find_landmarks(ds, clusters, n_state_clusters=3, min_coverage=1.0)
    anchored = with_initial_landmarks(landmarks, none, ds, clusters)
    for strategy in (0, 1):
        kept = anchored.for_strategy(strategy)
        assert [lm.kind for lm in kept] == ["landmark"] * len(kept)
        assert kept == landmarks.for_strategy(strategy)


def test_the_critical_state_becomes_landmark_one_and_replaces_the_shared_ones():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    policies = [early_policy(d) for d in _directions(ds, clusters)]
    critical = find_critical_states(ds, clusters, policies, threshold=0.5)
    landmarks = find_landmarks(ds, clusters, n_state_clusters=3, min_coverage=1.0)
    anchored = with_initial_landmarks(landmarks, critical, ds, clusters)
    for strategy in (0, 1):
        chosen = anchored.for_strategy(strategy)
        assert [lm.order for lm in chosen] == list(range(1, len(chosen) + 1))
        first = chosen[0]
        assert first.kind == "critical" and [lm.kind for lm in chosen[1:]] == ["landmark"] * (
            len(chosen) - 1
        )
        np.testing.assert_array_equal(first.state, [3.0, 0.0])
        assert first.coverage == 1.0 and first.time == pytest.approx(3 / 8)
        assert all(lm.time > first.time for lm in chosen[1:])
        before = landmarks.for_strategy(strategy)
        assert len(chosen) - 1 == sum(lm.time > first.time for lm in before)
    frame = anchored.to_frame()
    assert list(frame.columns[:6]) == ["strategy", "order", "kind", "coverage", "time", "state"]
    # A later landmark of Definition 1 at the critical state itself is not shown twice.
    echo = replace(landmarks.for_strategy(0)[-1], state=np.array([3.0, 0.0]), time=0.99)
    twice = replace(landmarks, landmarks=(*landmarks.landmarks, echo))
    again = with_initial_landmarks(twice, critical, ds, clusters).for_strategy(0)
    assert [lm.state.tolist() for lm in again].count([3.0, 0.0]) == 1
    assert len(again) == len(anchored.for_strategy(0))
    assert frame.loc[frame["order"] == 1, "kind"].tolist() == ["critical", "critical"]


def grid_dataset(n_per_strategy=10, seed=0):
    """Two strategies on a line: both start at 0, wait a random number of steps, then strategy 0
    steps right and strategy 1 left to their goals (+3 or -3)."""
    rng = np.random.default_rng(seed)
    trajectories, labels = [], []
    for strategy, sign in enumerate((1, -1)):
        for _ in range(n_per_strategy):
            wait = int(rng.integers(0, 3))
            path = [0] * (wait + 1) + [sign * i for i in range(1, 4)]
            trajectories.append(np.array(path, dtype=float)[:, None])
            labels.append(strategy)
    latents = np.array([[t[-1, 0], len(t)] for t in trajectories], dtype=float)
    return TrajectoryDataset(trajectories, latents, ("A",), ("A.x",), labels=labels)


MOVES = np.array([[-1.0], [0.0], [1.0]])


def _by_hand_criticality(ds, labels, alpha):
    """Count the moves at x = 0 per cluster and compare with scipy's KL."""
    counts = np.zeros((2, 3))
    for traj, c in zip(ds.trajectories, labels, strict=True):
        for a, b in zip(traj[:-1, 0], traj[1:, 0], strict=True):
            if a == 0:
                counts[c, int(b - a) + 1] += 1
    p = (counts + alpha) / (counts + alpha).sum(axis=1, keepdims=True)
    return (stats.entropy(p[0], p[1]) + stats.entropy(p[1], p[0])) / 4


@pytest.mark.parametrize("alpha", [0.1, 0.5, 2.0])
def test_estimated_policies_give_the_criticality_counted_by_hand(alpha):
    ds = grid_dataset()
    clusters = cluster_strategies(ds, k=2)
    model = estimate_categorical_policies(
        ds, clusters, lambda s: s, lambda t: np.diff(t, axis=0), MOVES, smoothing=alpha
    )
    result = find_critical_states(ds, clusters, model)
    start = result.states.query("key == '[0]'")
    assert start["n_clusters"].tolist() == [2]
    assert start["criticality"].iloc[0] == pytest.approx(
        _by_hand_criticality(ds, clusters.labels, alpha), rel=1e-12
    )
    # Only the start is shared by both strategies: no other state is scored.
    assert result.states["key"].tolist() == ["[0]"]


def test_shuffled_cluster_labels_leave_nothing_critical():
    ds = grid_dataset(n_per_strategy=20)
    clusters = cluster_strategies(ds, k=2)
    moves = lambda t: np.diff(t, axis=0)  # noqa: E731
    real = find_critical_states(
        ds, clusters, estimate_categorical_policies(ds, clusters, lambda s: s, moves, MOVES)
    )
    assert real.per_strategy["has_critical"].all()
    labels = np.random.default_rng(0).permutation(clusters.labels)
    shuffled = replace(clusters, labels=labels)
    null = find_critical_states(
        ds, shuffled, estimate_categorical_policies(ds, shuffled, lambda s: s, moves, MOVES)
    )
    start = null.states.query("key == '[0]'")["criticality"].iloc[0]
    assert start == pytest.approx(_by_hand_criticality(ds, labels, 0.5))
    assert start < DEFAULT_THRESHOLD < real.states.query("key == '[0]'")["criticality"].iloc[0]


def test_bad_distributions_and_thresholds():
    with pytest.raises(ValueError, match="mean"):
        Gaussian([np.nan], [[1.0]])
    p = Categorical([1.0, 1e-14])
    assert kl_divergence(p, p) == 0.0
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    policies = [corridor_policy(1.0), corridor_policy(-1.0)]
    for bad in (np.nan, -0.1, "0.5"):
        with pytest.raises(ValueError, match="threshold: got"):
            find_critical_states(ds, clusters, policies, threshold=bad)
    with pytest.raises(ValueError, match="min_clusters"):
        find_critical_states(ds, clusters, policies, min_clusters=1)
