"""Strategy-critical states: KL divergences against scipy, the branching point of known policies."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import (
    Categorical,
    Gaussian,
    find_critical_states,
    kl_divergence,
    mean_pairwise_kl,
    strategy_criticality,
)
from stratexplain.data import TrajectoryDataset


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


def test_branching_point_is_the_first_critical_state():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    directions = [1.0 if ds.labels[clusters.members(c)[0]] == 0 else -1.0 for c in range(2)]
    policies = [corridor_policy(d) for d in directions]
    score = strategy_criticality(ds.trajectories[0], policies)
    assert np.all(score[:3] == 0.0) and score[3] > 1.0
    result = find_critical_states(ds, clusters, policies, threshold=0.5)
    # Both strategies part at the end of the shared corridor, step 3.
    assert result.initial_steps.tolist() == [3, 3]
    np.testing.assert_array_equal(result.initial_states[:, 0], [3.0, 3.0])
    summary = result.summary()
    assert summary["initial_time"].tolist() == [pytest.approx(3 / 8)] * 2
    assert (result.critical()["step"] >= 3).all()
    with pytest.raises(ValueError, match="policies: got 1; expected one per strategy cluster"):
        find_critical_states(ds, clusters, policies[:1])
    with pytest.raises(ValueError, match="strategy_policies"):
        find_critical_states(ds, clusters, object())


def test_task_supplies_policies_and_default_threshold_is_a_quantile():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)

    class Corridor:
        def strategy_policies(self, dataset, clusters):
            return [
                corridor_policy(1.0 if dataset.labels[clusters.members(c)[0]] == 0 else -1.0)
                for c in range(2)
            ]

    result = find_critical_states(ds, clusters, Corridor(), quantile=0.5)
    assert result.threshold == pytest.approx(np.quantile(result.scores["criticality"], 0.5))


def early_policy(direction):
    """Prefers turning toward ``direction`` from x = 2 on, one step before the corridor ends."""

    def policy(state, step):
        if state[0] < 2:
            return Categorical([0.9, 0.05, 0.05])
        return Categorical([0.1, 0.8, 0.1]) if direction > 0 else Categorical([0.1, 0.1, 0.8])

    return policy


def test_common_states_decide_where_strategies_part():
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    directions = [1.0 if ds.labels[clusters.members(c)[0]] == 0 else -1.0 for c in range(2)]
    policies = [early_policy(d) for d in directions]
    # Without a discretisation: the first critical state, x = 2.
    plain = find_critical_states(ds, clusters, policies, threshold=0.5)
    assert plain.initial_steps.tolist() == [2, 2]
    # With one: states x = 0..3 on the corridor are common, the branches are not; the last
    # critical common state is the end of the corridor.
    shared = find_critical_states(ds, clusters, policies, threshold=0.5, discretize=lambda s: s)
    assert shared.initial_steps.tolist() == [3, 3]
    rows = shared.scores.query("strategy == 0")
    assert rows["common"].tolist() == [True] * 4 + [False] * 5
    assert rows["critical"].tolist() == [False, False, True, True] + [False] * 5
    # Nothing critical: the last common state.
    none = find_critical_states(ds, clusters, policies, threshold=100.0, discretize=lambda s: s)
    assert none.initial_steps.tolist() == [3, 3]
    with pytest.raises(ValueError, match="discretize: got object"):
        find_critical_states(ds, clusters, policies, discretize=object())


def test_initial_landmark_replaces_the_shared_ones():
    from stratexplain.critical import with_initial_landmarks
    from stratexplain.landmarks import find_landmarks

    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    directions = [1.0 if ds.labels[clusters.members(c)[0]] == 0 else -1.0 for c in range(2)]
    critical = find_critical_states(
        ds, clusters, [early_policy(d) for d in directions], threshold=0.5, discretize=lambda s: s
    )
    landmarks = find_landmarks(ds, clusters, n_state_clusters=3, min_coverage=1.0)
    anchored = with_initial_landmarks(landmarks, critical, ds, clusters)
    for strategy in (0, 1):
        chosen = anchored.for_strategy(strategy)
        assert [lm.order for lm in chosen] == list(range(1, len(chosen) + 1))
        first = chosen[0]
        np.testing.assert_array_equal(first.state, [3.0, 0.0])
        assert first.coverage == 1.0 and first.time == pytest.approx(3 / 8)
        assert all(lm.time > first.time for lm in chosen[1:])
        before = landmarks.for_strategy(strategy)
        assert len(chosen) - 1 == sum(lm.time > first.time for lm in before)


def test_bad_distributions_and_thresholds():
    with pytest.raises(ValueError, match="mean"):
        Gaussian([np.nan], [[1.0]])
    p = Categorical([1.0, 1e-14])
    assert kl_divergence(p, p) == 0.0
    ds = branching_dataset()
    clusters = cluster_strategies(ds, k=2)
    with pytest.raises(ValueError, match="threshold: got nan"):
        find_critical_states(
            ds, clusters, [corridor_policy(1.0), corridor_policy(-1.0)], threshold=np.nan
        )
