"""The latents compared against the passing modes, and k over data seeds (hand-made games)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import adjusted_rand_score

from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks import socialnav as sn
from stratexplain.tasks.socialnav.partner import unicycle_step

HORIZON = 30
START = np.array([-3.0, 0.0, 0.5, 0.0, -0.1, 3.0, 0.5, -np.pi / 2, 0.1, -3.0, 0.5, np.pi / 2])


def _games(seed: int, n_per_turn: int = 5) -> TrajectoryDataset:
    """Open-loop games in which every agent turns at one of three rates (plus jitter)."""
    rng = np.random.default_rng(seed)
    xs, us = [], []
    for turn in [-0.5] * n_per_turn + [0.0] * n_per_turn + [0.5] * n_per_turn:
        u = np.zeros((HORIZON, 6))
        u[:, 1::2] = turn + rng.normal(0, 0.01, size=(HORIZON, 3))
        path = [START + rng.normal(0, 0.02, size=12)]
        for step in u:
            path.append(unicycle_step(path[-1], step))
        xs.append(np.array(path))
        us.append(u)
    xs, us = np.array(xs), np.array(us)
    extras = {
        "xs": xs,
        "us": us,
        "P": np.zeros((*us.shape, 12)),
        "alpha": rng.normal(0, 1e-3, size=us.shape),
        "converged": np.ones(len(xs), dtype=bool),
    }
    latents = sn.game_latents(xs, "response", us=us, P=extras["P"], start=START)
    return TrajectoryDataset(
        trajectories=list(xs), latents=latents, agents=sn.AGENTS, state_columns=sn.STATE_COLUMNS,
        extras=extras, metadata={"latent": "response", "response_start": START.tolist()},
    )  # fmt: skip


@pytest.mark.slow  # k sweeps over four latents of solved games: a reference check
def test_each_latent_is_clustered_and_compared_with_the_passing_modes():
    ds = _games(0)
    table = sn.compare_latents(ds, sn.K_TABLE_LATENTS, k_range=range(2, 6))
    assert table["latent"].tolist() == ["response", "positions", "policy", "policy_pca"]
    assert table["dimension"].tolist() == [(HORIZON + 1) * 6] * 2 + [HORIZON * 6 * 13] * 2
    assert table["standardize"].tolist() == [False, False, False, True]
    with pytest.warns(DeprecationWarning, match="'strategy' is deprecated; use 'policy_pca'"):
        old = sn.compare_latents(ds, ("strategy",), k_range=range(2, 6))
    assert old["latent"].tolist() == ["policy_pca"] and old["k"][0] == table["k"][3]
    response = table.set_index("latent").loc["response"]
    # The three turning rates are three strategies and three passing modes.
    modes = sn.passing_modes(ds.extras["xs"])
    assert len(set(modes)) == 3 and response["k"] == 3
    clusters = cluster_strategies(ds.latents, k_range=range(2, 6), seed=0)
    assert response["ari_passing_modes"] == pytest.approx(
        adjusted_rand_score(modes, clusters.labels)
    )
    assert response["ari_passing_modes"] == pytest.approx(1.0)
    assert response["silhouette"] == pytest.approx(clusters.silhouette_scores()[3])


def test_k_over_seeds_solves_each_seed_and_counts_the_converged_games():
    class Task:
        calls: list[tuple[int, int, str]] = []

        def dataset(self, n, seed=0, latent="response", **options):
            self.calls.append((n, seed, latent))
            ds = _games(seed)
            converged = np.ones(len(ds), dtype=bool)
            converged[0] = False  # one game did not converge: it is left out
            return TrajectoryDataset(
                trajectories=ds.trajectories, latents=ds.latents, agents=ds.agents,
                state_columns=ds.state_columns, metadata=ds.metadata,
                extras={**ds.extras, "converged": converged},
            )  # fmt: skip

    task = Task()
    table = sn.k_by_seed(task, [3, 4], n=15, k_range=range(2, 6))
    assert task.calls == [(15, 3, "response"), (15, 4, "response")]
    assert table["seed"].tolist() == [3, 4] and table["k"].tolist() == [3, 3]
    assert table["n"].tolist() == [14, 14] and table["n_converged"].tolist() == [14, 14]
    assert np.all(table["ari_passing_modes"] > 0.9)
    with pytest.raises(ValueError, match="^latent: got"):
        sn.k_by_seed(task, [0], latent="nope")


def test_label_agreement_matches_labels_one_to_one():
    a = np.array([0, 0, 0, 1, 1, 2, 2, 2])
    b = np.array([2, 2, 1, 0, 0, 1, 1, 1])  # a relabelled, one game moved
    got = sn.label_agreement(a, b)
    assert got["matched_fraction"] == pytest.approx(7 / 8)
    assert got["ari"] == pytest.approx(adjusted_rand_score(a, b))
    assert sn.label_agreement(a, a) == {"ari": 1.0, "matched_fraction": 1.0}
    with pytest.raises(ValueError, match=r"^a, b: got arrays of shapes"):
        sn.label_agreement(a, b[:3])


@pytest.mark.slow  # the k table over two game sets, four latents, two rules
def test_k_table_cells_follow_the_silhouette_curves_and_the_rule():
    sets = {("hand_made", 0.3): _games(0), ("hand_made", 0.6): _games(1, n_per_turn=4)}
    table, curves, labels = sn.k_table(sets, k_range=range(2, 6), progress=False)
    assert list(table.columns[:7]) == list(sn.K_TABLE_COLUMNS)
    assert len(table) == 2 * 4 * 2 and len(curves) == 2 * 4 * 4
    assert set(table["min_cluster_fraction"]) == {0.05, 0.0}
    for row in table.itertuples():
        curve = curves[(curves["game"] == row.game) & (curves["scale"] == row.scale)
                       & (curves["latent"] == row.latent)]  # fmt: skip
        smallest = np.ceil(row.min_cluster_fraction * row.n_games - 1e-9)
        allowed = curve[curve["min_size"] >= max(smallest, 1)]
        assert row.k == allowed.loc[allowed["silhouette"].idxmax(), "k"]
        sizes = [int(v) for v in row.sizes.split()]
        assert sum(sizes) == row.n_games and len(sizes) == row.k and sizes == sorted(sizes)[::-1]
        lab = labels[(row.game, row.scale, row.latent, row.min_cluster_fraction)]
        assert sorted(np.bincount(lab).tolist(), reverse=True) == sizes
    # The response latent finds the three turning rates in both sets.
    response = table[(table["latent"] == "response") & (table["min_cluster_fraction"] == 0.05)]
    assert response["k"].tolist() == [3, 3]


def test_k_figure_draws_a_panel_per_game_and_latent():
    from stratexplain.tasks.socialnav.k_figure import plot_k_curves

    table, curves, _ = sn.k_table({("hand_made", 0.3): _games(0)}, k_range=range(2, 5),
                                  latents=("response", "positions"), progress=False)  # fmt: skip
    fig = plot_k_curves(curves, table)
    axes = fig.axes
    assert len(axes) == 2 and axes[0].get_title() == "hand_made, response"
    assert axes[0].get_xlabel() == "k (clusters)" and axes[0].get_ylabel() == "mean silhouette"
    with pytest.raises(ValueError, match=r"^curves: got a table without the columns"):
        plot_k_curves(curves.drop(columns="k"), table)


def _plain_k(z, ks, fraction, scaling):
    try:
        return cluster_strategies(z, k_range=ks, seed=0, min_cluster_fraction=fraction, **scaling)
    except ValueError:
        return None


def test_k_table_cells_equal_plain_cluster_strategies():
    from threadpoolctl import threadpool_limits

    sets = {("hand_made", 0.3): _games(2, n_per_turn=6)}
    ks = range(2, 7)
    table, curves, labels = sn.k_table(sets, k_range=ks, progress=False)
    ds = sets[("hand_made", 0.3)]
    with threadpool_limits(1):
        for row in table.itertuples():
            scaling = sn.latent_clustering_options(row.latent)
            z = sn.game_latents(ds.extras["xs"], row.latent, us=ds.extras["us"], P=ds.extras["P"],
                                alpha=ds.extras["alpha"], start=START)  # fmt: skip
            plain = _plain_k(z, ks, row.min_cluster_fraction, scaling)
            assert plain is not None and row.k == plain.k, (row.latent, row.min_cluster_fraction)
            key = ("hand_made", 0.3, row.latent, row.min_cluster_fraction)
            assert np.array_equal(labels[key], plain.labels)
            assert row.silhouette == pytest.approx(plain.silhouette_scores()[plain.k], rel=1e-9)
            curve = curves[curves["latent"] == row.latent]
            np.testing.assert_allclose(curve["silhouette"], plain.silhouette["silhouette"],
                                       rtol=1e-9)  # fmt: skip


def test_sweeps_computed_once_serve_the_comparison_and_the_k_table():
    ds = _games(0)
    sweeps = sn.latent_sweeps(ds, sn.K_TABLE_LATENTS, k_range=range(2, 7))
    assert set(sweeps) == set(sn.K_TABLE_LATENTS)
    given = sn.compare_latents(ds, sn.K_TABLE_LATENTS, k_range=range(2, 6), sweeps=sweeps)
    fresh = sn.compare_latents(ds, sn.K_TABLE_LATENTS, k_range=range(2, 6))
    assert given.drop(columns="silhouette").equals(fresh.drop(columns="silhouette"))
    np.testing.assert_allclose(given["silhouette"], fresh["silhouette"], rtol=1e-12)
    sets = {("hand_made", 0.3): ds}
    reused, reused_curves, _ = sn.k_table(sets, k_range=range(2, 6), progress=False,
                                          sweeps={("hand_made", 0.3): sweeps})  # fmt: skip
    again, again_curves, _ = sn.k_table(sets, k_range=range(2, 6), progress=False)
    assert reused.equals(again) and reused_curves.equals(again_curves)
    assert reused_curves["k"].max() == 5  # restricted to the table's own k range
    with pytest.raises(ValueError, match=r"^k_range: got \[2, 9\]"):
        sn.restrict_sweep(sweeps["response"], [2, 9])


def test_a_cell_without_an_eligible_k_is_empty_and_the_figure_skips_it(tmp_path):
    from stratexplain.tasks.socialnav.k_figure import plot_k_curves

    ds = _games(0)
    alpha = ds.extras["alpha"].copy()
    alpha[0] += 1e3  # one game's feedforward terms far from the others': alone at every k
    odd = TrajectoryDataset(
        trajectories=ds.trajectories, latents=ds.latents, agents=ds.agents,
        state_columns=ds.state_columns, metadata=ds.metadata, extras={**ds.extras, "alpha": alpha},
    )  # fmt: skip
    table, curves, labels = sn.k_table({("hand_made", 0.3): odd}, latents=("policy",),
                                       k_range=range(2, 5), min_cluster_fractions=(0.2, 0.0),
                                       progress=False)  # fmt: skip
    ruled = table[table["min_cluster_fraction"] == 0.2].iloc[0]
    free = table[table["min_cluster_fraction"] == 0.0].iloc[0]
    assert pd.isna(ruled["k"]) and pd.isna(ruled["sizes"]) and free["k"] >= 2
    assert ("hand_made", 0.3, "policy", 0.2) not in labels
    assert str(table["k"].dtype) == "Int64"
    table.to_csv(tmp_path / "k.csv", index=False)
    back = pd.read_csv(tmp_path / "k.csv")
    assert back["k"].isna().tolist() == [True, False] and back["k"].iloc[1] == free["k"]
    fig = plot_k_curves(curves, table)
    assert len(fig.axes) == 1
