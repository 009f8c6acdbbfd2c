"""Strategy clustering: silhouette sweep, k-means, representatives, t-SNE."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from sklearn.datasets import make_blobs
from sklearn.metrics import adjusted_rand_score, silhouette_score

from stratexplain.clustering import (
    cluster_strategies,
    embed_tsne,
    isometric_embedding,
    k_over_seeds,
    prepare_latents,
    silhouette_sweep,
)
from stratexplain.data import synthetic_dataset
from stratexplain.plotting import plot_silhouette, plot_strategy_scatter


@pytest.fixture(scope="module")
def blobs():
    x, y = make_blobs(n_samples=120, centers=4, n_features=6, cluster_std=0.6, random_state=7)
    return x, y


def test_recovers_known_k_on_blobs(blobs):
    x, y = blobs
    result = cluster_strategies(x, seed=0)
    assert result.k == 4
    assert adjusted_rand_score(y, result.labels) == pytest.approx(1.0)
    assert result.silhouette["k"].tolist() == list(range(2, 9))
    assert result.silhouette["selected"].sum() == 1


@pytest.mark.parametrize("n_strategies", [2, 3, 5])
def test_recovers_known_k_on_synthetic_trajectories(n_strategies):
    ds = synthetic_dataset(n_per_strategy=15, n_strategies=n_strategies, seed=1)
    result = cluster_strategies(ds, seed=0)
    assert result.k == n_strategies
    assert adjusted_rand_score(ds.labels, result.labels) > 0.95


def test_silhouette_scores_agree_with_scikit_learn(blobs):
    x, _ = blobs
    result = cluster_strategies(x, seed=3, standardize=True, pca=3)
    features, _, _ = prepare_latents(x, standardize=True, pca=3, seed=3)
    np.testing.assert_allclose(result.features, features)
    from sklearn.cluster import KMeans

    for row in result.silhouette.itertuples():
        labels = KMeans(n_clusters=row.k, n_init=10, random_state=3).fit_predict(features)
        assert row.silhouette == pytest.approx(silhouette_score(features, labels), abs=1e-12)
    chosen = result.silhouette.loc[result.silhouette["selected"], "silhouette"].item()
    assert chosen == pytest.approx(silhouette_score(features, result.labels))
    assert chosen == result.silhouette["silhouette"].max()
    assert result.sample_silhouette.mean() == pytest.approx(chosen)


def test_same_seed_same_labels(blobs):
    x, _ = blobs
    noisy = x + np.random.default_rng(0).normal(0, 2.0, x.shape)
    a = cluster_strategies(noisy, seed=11)
    b = cluster_strategies(noisy, seed=11)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.centers, b.centers)
    np.testing.assert_array_equal(embed_tsne(noisy, seed=2), embed_tsne(noisy, seed=2))


def test_labels_numbered_by_first_appearance_and_representatives_are_nearest(blobs):
    x, _ = blobs
    result = cluster_strategies(x, k=4, seed=0)
    firsts = [np.flatnonzero(result.labels == c)[0] for c in range(result.k)]
    assert firsts == sorted(firsts)
    for c, rep in enumerate(result.representatives):
        members = result.members(c)
        assert rep in members
        dist = np.linalg.norm(x[members] - result.centers[c], axis=1)
        assert rep == members[np.argmin(dist)]
        # Without transforms the centre is the members' mean.
        np.testing.assert_allclose(result.centers[c], x[members].mean(axis=0), atol=1e-8)
    frame = result.to_frame()
    assert frame["size"].sum() == len(x)


def test_centers_map_back_through_standardisation(blobs):
    x, _ = blobs
    result = cluster_strategies(x * [1, 10, 100, 1, 1, 1], k=4, standardize=True)
    for c in range(result.k):
        members = result.members(c)
        np.testing.assert_allclose(
            result.centers[c], (x * [1, 10, 100, 1, 1, 1])[members].mean(0), rtol=1e-6
        )


def test_fixed_k_is_added_to_the_sweep(blobs):
    x, _ = blobs
    result = cluster_strategies(x, k=9, k_range=range(2, 5))
    assert result.k == 9
    assert result.silhouette["k"].tolist() == [2, 3, 4, 9]
    assert result.silhouette.set_index("k").loc[9, "selected"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"k": 10}, r"k: got k = 10; expected 2 <= k <= 9"),
        ({"k": 1}, r"k: got k = 1"),
        ({"k": 2.5}, r"k: got 2.5"),
        ({"k_range": []}, r"k_range: got an empty range"),
        ({"k_range": range(2, 12)}, r"k_range: got k = 10"),
        ({"k_range": [1, 2]}, r"k_range: got k = 1"),
        ({"pca": 0}, r"pca: got 0"),
        ({"pca": 1.5}, r"pca: got 1.5"),
        ({"n_init": 0}, r"n_init: got 0"),
    ],
)
def test_clear_errors(kwargs, message):
    x = np.random.default_rng(0).normal(size=(10, 3))
    with pytest.raises(ValueError, match=message):
        cluster_strategies(x, **kwargs)


def test_too_few_trajectories_and_bad_shapes():
    with pytest.raises(ValueError, match="latents: got 2 trajectories; expected at least 3"):
        cluster_strategies(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="latents: got an array of shape"):
        cluster_strategies(np.zeros(5))
    with pytest.raises(ValueError, match="non-finite"):
        cluster_strategies(np.array([[0.0, np.nan]] * 5))


def test_duplicate_latents_do_not_crash():
    x = np.repeat(np.array([[0.0, 0.0], [5.0, 5.0]]), 5, axis=0)
    result = cluster_strategies(x, k_range=range(2, 5))
    assert result.k == 2
    assert result.silhouette["silhouette"].isna().sum() >= 1


def test_tsne_small_dataset_and_plots(blobs):
    x, y = blobs
    emb = embed_tsne(x[:8], seed=0)
    assert emb.shape == (8, 2)
    result = cluster_strategies(x, seed=0)
    fig, axes = plt.subplots(1, 2)
    plot_silhouette(result, ax=axes[0])
    plot_strategy_scatter(embed_tsne(x, seed=0), result, true_labels=y, ax=axes[1])
    assert axes[0].get_xlabel() and axes[1].get_legend() is not None
    with pytest.raises(ValueError, match="embedding"):
        plot_strategy_scatter(emb, result)
    plt.close(fig)


def test_min_cluster_size_skips_k_with_tiny_clusters():
    x, _ = make_blobs(n_samples=40, centers=3, n_features=2, cluster_std=0.3, random_state=0)
    x = np.r_[x, [[8.0, 8.0]]]  # a lone outlier: its own cluster gives the best silhouette, k = 4
    free = cluster_strategies(x, k_range=range(2, 6), min_cluster_fraction=0)
    assert free.k == 4 and free.sizes.min() == 1
    guarded = cluster_strategies(x, k_range=range(2, 6), min_cluster_size=2, min_cluster_fraction=0)
    assert guarded.sizes.min() >= 2
    table = guarded.silhouette.set_index("k")
    assert (
        table.loc[guarded.k, "silhouette"] == table.loc[table["min_size"] >= 2, "silhouette"].max()
    )
    with pytest.raises(ValueError, match="min_cluster_size: got 0"):
        cluster_strategies(x, min_cluster_size=0)
    with pytest.raises(ValueError, match="no k in"):
        cluster_strategies(x[:7], k_range=range(3, 5), min_cluster_size=3)


def test_default_k_range_fits_small_datasets():
    x = np.array([[0.0, 0.0], [0.1, 0.0], [5.0, 5.0], [5.1, 5.0]])
    result = cluster_strategies(x)
    assert result.k == 2 and result.silhouette["k"].tolist() == [2, 3]
    with pytest.raises(ValueError, match="cluster: got 0.5"):
        result.members(0.5)


def odd_few(seed=0):
    """Three tight strategies of 20, and 3 odd trajectories 4 beyond the outermost of them."""
    x, _ = make_blobs(n_samples=60, centers=3, n_features=2, cluster_std=0.3, random_state=seed)
    centre = x.mean(axis=0)
    far = x[np.argmax(np.linalg.norm(x - centre, axis=1))]
    away = (far - centre) / np.linalg.norm(far - centre)
    odd = far + 4.0 * away + np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]])
    return np.r_[x, odd]


def test_min_cluster_fraction_keeps_a_few_odd_trajectories_from_being_a_strategy():
    x = odd_few()
    free = cluster_strategies(x, k_range=range(2, 6), min_cluster_fraction=0)
    assert free.k == 4 and free.sizes.min() == 3
    result = cluster_strategies(x, k_range=range(2, 6))  # default: 5% of 63, at least 4
    assert result.k == 3 and result.sizes.min() >= 4
    table = result.silhouette.set_index("k")
    assert table["eligible"].tolist() == (table["min_size"] >= 4).tolist()
    assert table.loc[4, "silhouette"] > table.loc[3, "silhouette"]  # the rule, not the score
    # Three odd trajectories are 4.8% of 63: a fraction of 0.04 lets them be a cluster again.
    assert cluster_strategies(x, k_range=range(2, 6), min_cluster_fraction=0.04).k == 4
    # With k given, the rule does not apply.
    assert cluster_strategies(x, k=4, k_range=range(2, 6)).k == 4
    for bad in (-0.1, 0.6, "0.05", True):
        with pytest.raises(ValueError, match="min_cluster_fraction: got"):
            cluster_strategies(x, min_cluster_fraction=bad)


def test_k_over_seeds_records_both_choices():
    table = k_over_seeds(odd_few, range(3), k_range=range(2, 6))
    assert table["seed"].tolist() == [0, 1, 2]
    for row in table.itertuples():
        x = odd_few(row.seed)
        assert row.k == cluster_strategies(x, k_range=range(2, 6), seed=row.seed).k
        free = cluster_strategies(x, k_range=range(2, 6), seed=row.seed, min_cluster_fraction=0)
        assert row.k_without_fraction == free.k
        assert row.min_size_without_fraction == free.sizes.min()
        assert row.min_size == cluster_strategies(x, k=row.k, seed=row.seed).sizes.min()


def _wide(seed: int = 3, n: int = 45, d: int = 400) -> np.ndarray:
    """Fewer vectors than dimensions, overlapping groups of unequal spread (k-means iterates)."""
    rng = np.random.default_rng(seed)
    centres = rng.normal(0, 1.0, size=(4, d))
    group = rng.integers(0, 4, size=n)
    spread = np.array([0.6, 0.9, 1.2, 0.4])[group][:, None]
    return centres[group] + spread * rng.normal(size=(n, d)) + 50.0  # an offset to centre away


def test_isometric_embedding_keeps_every_distance_in_fewer_dimensions():
    from scipy.spatial.distance import pdist

    x = _wide()
    y = isometric_embedding(x)
    assert y.shape == (len(x), len(x) - 1)  # the rank of 45 centred vectors in 400 dimensions
    np.testing.assert_allclose(pdist(y), pdist(x), rtol=1e-10)
    np.testing.assert_allclose(y.mean(axis=0), 0.0, atol=1e-9)
    low = np.random.default_rng(0).normal(size=(30, 3))  # more vectors than dimensions: 3 stay
    assert isometric_embedding(low).shape == (30, 3)
    np.testing.assert_allclose(pdist(isometric_embedding(low)), pdist(low), rtol=1e-10)
    rank_two = np.outer(np.arange(10.0), [1.0, 2.0, 0.0, 0.0]) + np.outer(
        np.arange(10.0) ** 2, [0, 0, 1.0, 0]
    )
    assert isometric_embedding(rank_two).shape == (10, 2)


@pytest.mark.parametrize("scaling", [{}, {"standardize": True, "pca": 5}])
def test_silhouette_sweep_equals_cluster_strategies(scaling):
    from threadpoolctl import threadpool_limits

    x = _wide()
    ks = range(2, 9)
    with threadpool_limits(1):  # the plain computation, one thread (fast on a busy machine)
        sweep = silhouette_sweep(x, ks, seed=1, **scaling)
        plain = cluster_strategies(x, k_range=ks, seed=1, min_cluster_fraction=0.0, **scaling)
        table = plain.silhouette
        assert sweep.table["k"].tolist() == table["k"].tolist()
        np.testing.assert_allclose(sweep.table["silhouette"], table["silhouette"], rtol=1e-9)
        np.testing.assert_allclose(sweep.table["inertia"], table["inertia"], rtol=1e-9)
        assert sweep.table["min_size"].tolist() == table["min_size"].tolist()
        for k in ks:  # the same partition at every k, numbered the same way
            fit = cluster_strategies(
                x, k=k, k_range=[k], seed=1, min_cluster_fraction=0.0, **scaling
            )
            assert np.array_equal(sweep.labels[k], fit.labels), k
        for fraction in (0.0, 0.05, 0.2):
            expected = cluster_strategies(x, k_range=ks, seed=1, min_cluster_fraction=fraction,
                                          **scaling).k  # fmt: skip
            assert sweep.pick(fraction) == expected
    # the thread pools as they are give the same numbers
    free = silhouette_sweep(x, ks, seed=1, threads=None, **scaling)
    np.testing.assert_allclose(free.table["silhouette"], sweep.table["silhouette"], rtol=1e-9)
    assert all(np.array_equal(free.labels[k], sweep.labels[k]) for k in ks)


def _picked(x, ks, fraction, size=1):
    try:
        return cluster_strategies(x, k_range=ks, min_cluster_fraction=fraction,
                                  min_cluster_size=size).k  # fmt: skip
    except ValueError:
        return None


def test_silhouette_sweep_rules_and_errors():
    x, _ = make_blobs(n_samples=40, centers=3, n_features=4, random_state=2)
    x = np.vstack([x, x[:1] + 40.0])  # one odd trajectory far away: every k isolates it
    sweep = silhouette_sweep(x, range(2, 7))
    assert sweep.n == 41
    assert sweep.pick(0.0) == _picked(x, range(2, 7), 0.0) is not None
    assert sweep.pick(0.05) is None and _picked(x, range(2, 7), 0.05) is None
    assert sweep.pick(0.0, min_cluster_size=2) is None
    duplicates = np.repeat(np.eye(3), 4, axis=0)  # 3 distinct vectors: k = 4 leaves empty clusters
    dup = silhouette_sweep(duplicates, [2, 3, 4])
    assert np.isnan(dup.table.set_index("k").loc[4, "silhouette"]) and 4 not in dup.labels
    assert (
        dup.pick(0.0) == cluster_strategies(duplicates, k_range=[2, 3, 4], min_cluster_fraction=0).k
    )
    with pytest.raises(ValueError, match="^threads: got 0"):
        silhouette_sweep(x, [2], threads=0)
    with pytest.raises(ValueError, match="^k_range: got an empty range"):
        silhouette_sweep(x, [])
    with pytest.raises(ValueError, match="^k_range: got k = 41"):
        silhouette_sweep(x, [41])
    with pytest.raises(ValueError, match="^min_cluster_fraction: got 0.7"):
        sweep.pick(0.7)
