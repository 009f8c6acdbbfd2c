"""The permutation test of critical states: its statistic against the policies' own KL, its
p-values against re-estimating every permutation by hand, BH against statsmodels, and its
calibration with the latent vectors shuffled across games."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from statsmodels.stats.multitest import multipletests

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import (
    benjamini_hochberg,
    default_permutations,
    find_critical_states,
    mean_pairwise_kl,
    permutation_test,
    relabelled,
)
from stratexplain.data import TrajectoryDataset
from stratexplain.policies import (
    Categorical,
    estimate_categorical_policies,
    member_statistics,
    policy_statistics,
    task_policies,
)
from stratexplain.tasks import get_task

MOVES = ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1))


class Walks:
    """A task of random walks on a 3 x 3 grid: raw states, the moves as categorical actions."""

    action_space = np.array(MOVES, dtype=float)

    def discretize(self, states):
        return np.asarray(states)

    def policy_actions(self, trajectory):
        return np.diff(np.asarray(trajectory, dtype=float), axis=0)


def walk_dataset(n=30, seed=0, lean=0.6):
    """Walks from the centre; strategy 0 leans right, strategy 1 down (``lean`` of the moves)."""
    rng = np.random.default_rng(seed)
    rest = (1 - lean) / 4
    trajectories, labels = [], []
    for j in range(n):
        probs = np.full(5, rest)
        probs[4 if j % 2 == 0 else 2] = lean
        cell, path = np.array([1, 1]), [np.array([1, 1])]
        for _ in range(int(rng.integers(4, 8))):
            cell = np.clip(cell + np.array(MOVES[rng.choice(5, p=probs)]), 0, 2)
            path.append(cell)
        trajectories.append(np.array(path, dtype=float))
        labels.append(j % 2)
    latents = np.array([[t[:, 1].mean(), t[:, 0].mean()] for t in trajectories])
    return TrajectoryDataset(trajectories, latents, ("A",), ("A.row", "A.col"), labels=labels)


@pytest.fixture(scope="module")
def walks():
    ds = walk_dataset()
    return ds, cluster_strategies(ds, k=2, k_range=[2], seed=0, n_init=3)


@pytest.mark.parametrize("alpha", [0.0, 0.5, 2.0])
def test_the_batched_statistic_is_the_mean_pairwise_kl_of_the_policies(walks, alpha):
    ds, clusters = walks
    model = task_policies(Walks(), ds, clusters, smoothing=alpha)
    rows = np.flatnonzero(model.n_clusters_with_data() >= 2)
    stats = policy_statistics(Walks(), ds, model, rows)
    batched = stats.criticality(clusters.labels[None], clusters.k)[0]
    by_policies = [mean_pairwise_kl(list(model.distributions(r).values())) for r in rows]
    np.testing.assert_allclose(batched, by_policies, rtol=1e-10, atol=1e-12)


def test_gaussian_statistics_give_the_mean_pairwise_kl():
    toy = get_task("synthetic", n_strategies=3)
    ds = toy.dataset(24, seed=0)
    clusters = cluster_strategies(ds, k=3, k_range=[3], seed=0, n_init=3)
    model = task_policies(toy, ds, clusters)
    rows = np.flatnonzero(model.n_clusters_with_data() >= 2)
    assert model.source == "gaussian" and len(rows) > 3
    stats = policy_statistics(toy, ds, model, rows)
    batched = stats.criticality(clusters.labels[None], clusters.k)[0]
    by_policies = [mean_pairwise_kl(list(model.distributions(r).values())) for r in rows]
    np.testing.assert_allclose(batched, by_policies, rtol=1e-9, atol=1e-12)


def test_member_statistics_give_the_mean_pairwise_kl_of_the_members_gaussians():
    rng = np.random.default_rng(4)
    actions = rng.normal(size=(12, 5, 3))
    actions[6:] += 1.5
    labels = np.repeat([0, 1, 2], 4)
    visits = (rng.random((12, 5)) < 0.7).astype(float)
    stats = member_statistics(actions, np.arange(5), visits, smoothing=0.5)
    mean, cov = stats.gaussians(np.eye(3)[labels].T[None])
    from stratexplain.policies import Gaussian

    batched = stats.criticality(labels[None], 3)[0]
    for r in range(5):
        with_data = [c for c in range(3) if visits[labels == c, r].sum() > 0]
        dists = [Gaussian(mean[0, c, r], cov[0, c, r]) for c in with_data]
        if len(dists) >= 2:
            assert batched[r] == pytest.approx(mean_pairwise_kl(dists), rel=1e-9)
        else:
            assert np.isnan(batched[r])


def test_p_values_are_those_of_permutations_re_estimated_by_hand(walks):
    ds, clusters = walks
    task = Walks()
    model = task_policies(task, ds, clusters)
    rows = np.flatnonzero(model.n_clusters_with_data() >= 2)
    stats = policy_statistics(task, ds, model, rows)
    n_perm = 40
    full = permutation_test(stats, clusters.labels, 2, n_perm, seed=3, stop_after=None)
    sequential = permutation_test(stats, clusters.labels, 2, n_perm, seed=3, stop_after=3)
    rng = np.random.default_rng(3)
    nulls = np.full((n_perm, len(rows)), np.nan)
    for b in range(n_perm):
        labels = rng.permutation(clusters.labels)
        again = estimate_categorical_policies(
            ds, replace(clusters, labels=labels), task.discretize, task.policy_actions, MOVES
        )
        for i, r in enumerate(rows):
            dists = again.distributions(int(r))
            if len(dists) >= 2:
                nulls[b, i] = mean_pairwise_kl(list(dists.values()))
    hits = nulls >= full.observed - 1e-12
    defined = ~np.isnan(nulls)
    np.testing.assert_array_equal(full.n_null, defined.sum(axis=0))
    np.testing.assert_allclose(full.p_values, (1 + hits.sum(axis=0)) / (1 + defined.sum(axis=0)))
    # Besag-Clifford: stop at the third exceedance, p = 3 / (permutations until then).
    for i in range(len(rows)):
        count = np.cumsum(hits[:, i])
        if count[-1] >= 3:
            until = int(np.argmax(count >= 3))
            expected = 3 / defined[: until + 1, i].sum()
        else:
            expected = full.p_values[i]
        assert sequential.p_values[i] == pytest.approx(expected), i
    assert (sequential.n_null <= full.n_null).all() and (sequential.n_null < full.n_null).any()


def test_benjamini_hochberg_matches_statsmodels():
    rng = np.random.default_rng(0)
    for m in (1, 5, 84):
        p = np.r_[rng.uniform(size=m - m // 4), rng.uniform(0, 0.002, size=m // 4)]
        np.testing.assert_allclose(benjamini_hochberg(p), multipletests(p, method="fdr_bh")[1])
    with pytest.raises(ValueError, match="p_values"):
        benjamini_hochberg(np.array([0.5, 1.5]))


def test_default_permutations_let_one_state_pass():
    for m in (1, 84, 301):
        b = default_permutations(m)
        assert b >= 200 and 1 / (b + 1) <= 0.05 / m
    with pytest.raises(ValueError, match="fdr"):
        default_permutations(10, fdr=0)


def test_critical_needs_the_threshold_and_the_test(walks):
    ds, clusters = walks
    result = find_critical_states(ds, clusters, Walks(), threshold=0.05)
    st = result.states
    assert result.n_permutations == default_permutations(len(st))
    for column in ("visits", "null_mean", "p_value", "q_value", "n_null", "above_threshold"):
        assert column in st
    np.testing.assert_array_equal(
        st["critical"], st["above_threshold"] & (st["q_value"] <= result.fdr)
    )
    np.testing.assert_allclose(st["q_value"], benjamini_hochberg(st["p_value"].to_numpy()))
    assert st["above_threshold"].sum() > st["critical"].sum()  # the test removes some
    assert -1 <= result.visit_correlation() <= 1
    # The same seed gives the same test; fixed policies are not tested.
    again = find_critical_states(ds, clusters, Walks(), threshold=0.05)
    np.testing.assert_array_equal(again.states["p_value"], st["p_value"])
    fixed = find_critical_states(ds, clusters, task_policies(Walks(), ds, clusters))
    assert fixed.n_permutations == 0 and fixed.states["p_value"].isna().all()


def test_relabelled_clusters_pick_representatives_among_their_new_members(walks):
    _, clusters = walks
    labels = np.random.default_rng(1).permutation(clusters.labels)
    moved = relabelled(clusters, labels)
    for c in range(clusters.k):
        assert labels[moved.representatives[c]] == c
        np.testing.assert_allclose(
            moved.feature_centers[c], clusters.features[labels == c].mean(axis=0)
        )


class _Closed(Walks):
    """Closed-form policies from each cluster's representative: re-asked per permutation."""

    def strategy_policies(self, dataset, clusters):
        def policy(rep):
            lean = np.diff(dataset.trajectories[rep], axis=0).mean(axis=0)
            probs = np.ones(5) + 5 * np.maximum([0, -lean[0], lean[0], -lean[1], lean[1]], 0)
            return lambda state, step: Categorical(probs)

        return [policy(int(r)) for r in clusters.representatives]

    policy_actions = None


def test_closed_form_policies_are_tested_with_representatives_re_picked(walks):
    ds, clusters = walks
    result = find_critical_states(ds, clusters, _Closed(), n_permutations=30)
    st = result.states
    assert result.n_permutations == 30 and st["p_value"].between(1 / 31, 1).all()
    assert st["n_null"].max() <= 30


def test_shuffled_latents_flag_at_most_five_percent_and_true_ones_flag_the_branch():
    """Calibration: with latent vectors shuffled across games, the clusters are random groups
    and (averaged over shuffles) at most 5% of the scored states may be flagged; with the
    strategies' own latents the branching states are found."""
    ds = walk_dataset(n=40, seed=1, lean=0.8)
    task = Walks()
    real = find_critical_states(
        ds, cluster_strategies(ds, k=2, k_range=[2], seed=0, n_init=3), task, threshold=0.1
    )
    assert real.states["critical"].sum() >= 1
    rng = np.random.default_rng(0)
    fractions = []
    for i in range(8):
        shuffled = replace(ds, latents=ds.latents[rng.permutation(len(ds))])
        null = find_critical_states(
            shuffled,
            cluster_strategies(shuffled, k=2, k_range=[2], seed=0, n_init=3),
            task,
            threshold=0.1,
            seed=i,
        )
        fractions.append(null.states["critical"].mean())
    assert np.mean(fractions) <= 0.05


def test_bad_test_parameters_name_themselves(walks):
    ds, clusters = walks
    with pytest.raises(ValueError, match="n_permutations"):
        find_critical_states(ds, clusters, Walks(), n_permutations=0)
    with pytest.raises(ValueError, match="fdr"):
        find_critical_states(ds, clusters, Walks(), fdr=1.5)
    with pytest.raises(ValueError, match="seed"):
        find_critical_states(ds, clusters, Walks(), seed=-1)
