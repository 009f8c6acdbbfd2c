"""Team-level strategies against per-soup clusters, the silhouette null and the weight table."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.stats import entropy as scipy_entropy
from sklearn.cluster import KMeans
from sklearn.metrics import adjusted_rand_score, silhouette_score

from stratexplain.clustering import cluster_strategies
from stratexplain.tasks.overcooked import episode_dataset
from stratexplain.tasks.overcooked.sensitivity import (
    reweight_latents,
    shuffled_silhouette,
    weight_sensitivity,
)
from stratexplain.tasks.overcooked.teams import (
    TeamStrategies,
    compare_with_soups,
    label_entropy,
    switch_rate,
    team_columns,
    team_crosstab,
    team_latents,
    team_names,
    team_strategies,
    trial_groups,
)


@pytest.fixture(scope="module")
def soups():
    """Soups of a few asymmetric_advantages trials (two pots)."""
    return episode_dataset("asymmetric_advantages", n=80, seed=3)


def _reference_latents(ds) -> pd.DataFrame:
    """The per-trial option recomputed with pandas from the soups' role counts."""
    ex = ds.extras
    frame = pd.DataFrame(
        {
            "trial": ex["trial"],
            "pot": ex["pot"],
            **{f"{r}_{a}": ex[f"{'onions_in' if r == 'fill' else 'serve'}_{a}"] for r in
               ("fill", "serve") for a in ("P1", "P2")},
        }
    )  # fmt: skip
    for a in ("P1", "P2"):
        frame[f"fill_{a}"] = frame[f"fill_{a}"] / 3
    out = {}
    for trial, rows in frame.groupby("trial"):
        vector = []
        for pot in (0, 1):
            in_pot = rows[rows["pot"] == pot]
            for role in ("fill", "serve"):
                for a in ("P1", "P2"):
                    vector.append(in_pot[f"{role}_{a}"].sum() / len(rows))
        out[trial] = vector
    return pd.DataFrame(out).T


def test_per_trial_option_is_the_trials_share_of_each_role_at_each_pot(soups):
    x = team_latents(soups)
    assert x.shape == (len(soups), 8)
    reference = _reference_latents(soups)
    for i, trial in enumerate(soups.extras["trial"]):
        assert np.allclose(x[i], reference.loc[trial].to_numpy())
    # Each role is shared out in full over pots and players.
    assert np.allclose(x[:, [0, 1, 4, 5]].sum(axis=1), 1)
    assert np.allclose(x[:, [2, 3, 6, 7]].sum(axis=1), 1)
    assert team_columns(["upper pot", "lower pot"])[4] == "lower pot.fill_P1"


def test_windows_average_neighbouring_soups_of_one_trial(soups):
    one = team_latents(soups, window=1)
    groups = trial_groups(soups)
    three = team_latents(soups, window=3)
    for index in groups:
        assert np.all(np.diff(soups.extras["start"][index]) >= 0)
        middle = index[1]
        assert np.allclose(three[middle], one[index[:3]].mean(axis=0))
        assert np.allclose(three[index[0]], one[index[:2]].mean(axis=0))  # a trial's first soup
    with pytest.raises(ValueError, match=r"^window: got 0"):
        team_latents(soups, window=0)
    with pytest.raises(TypeError, match=r"^dataset: got a list"):
        team_latents([1, 2, 3])


def test_label_entropy_and_switch_rate_match_direct_counts():
    rng = np.random.default_rng(0)
    labels = rng.integers(0, 3, 40)
    groups = [np.arange(0, 15), np.arange(15, 40)]
    expected = [scipy_entropy(np.bincount(labels[g]), base=2) for g in groups]
    assert np.allclose(label_entropy(labels, groups), expected)
    changes = sum(int(np.sum(np.diff(labels[g]) != 0)) for g in groups)
    assert switch_rate(labels, groups) == pytest.approx(changes / 38)


def test_team_consistent_labels_beat_the_shuffled_order_null(soups):
    teams = team_strategies(soups, seed=0)
    trial_of = pd.factorize(soups.extras["trial"])[0]
    # Labels that are a function of the trial: entropy 0, below every shuffle.
    table = compare_with_soups(soups, trial_of % 2, teams, n_shuffles=99, seed=0)
    row = table.set_index("labels").loc["per-soup clusters"]
    assert row["entropy"] == 0 and row["entropy_null"] > 0.3 and row["entropy_p"] == 0.01
    # Labels drawn at random: no better than the null.
    noise = np.random.default_rng(1).integers(0, 2, len(soups))
    row = compare_with_soups(soups, noise, teams, n_shuffles=99).set_index("labels").iloc[0]
    assert row["entropy_p"] > 0.05
    # Alternating labels within each trial switch more often than shuffles.
    alternating = np.empty(len(soups), dtype=int)
    for index in trial_groups(soups):
        alternating[index] = np.arange(len(index)) % 2
    row = compare_with_soups(soups, alternating, teams, n_shuffles=99).iloc[0]
    assert row["switch_rate"] == 1.0 and row["switch_p_high"] == 0.01
    # The ARI is scikit-learn's, and a per-trial team labelling never switches.
    assert table["ari"].iloc[0] == pytest.approx(adjusted_rand_score(trial_of % 2, teams.labels))
    team_row = table.set_index("labels").loc["team clusters"]
    assert team_row["entropy"] == 0 and team_row["switch_rate"] == 0
    with pytest.raises(ValueError, match=r"^soup_labels: got shape \(3,\)"):
        compare_with_soups(soups, [0, 1, 0], teams)


def test_a_per_trial_option_clusters_teams_not_their_soups(soups):
    teams = team_strategies(soups, seed=0)
    groups = trial_groups(soups)
    assert teams.vectors.shape == (len(groups), 8)
    for i, (g, label) in enumerate(zip(groups, teams.clusters.labels, strict=True)):
        assert (teams.labels[g] == label).all()
        assert np.allclose(teams.latents[g], teams.vectors[i])
    assert np.bincount(teams.clusters.labels).min() >= 2  # every team strategy has two teams


def test_team_clusters_table_and_crosstab_count_every_soup(soups):
    teams = team_strategies(soups, window=3, seed=0)
    assert isinstance(teams, TeamStrategies) and len(teams.names) == teams.clusters.k
    assert teams.table()["soups"].sum() == len(soups)
    soup = cluster_strategies(soups, k=3, seed=0)
    cross = team_crosstab(soup.labels, ["a", "b", "c"], teams)
    assert cross["total"].sum() == len(soups)
    assert cross.drop(columns="total").sum().sum() == len(soups)


def test_team_names_read_the_division_of_labour():
    pots = ["upper pot", "lower pot"]
    # Columns per pot: fill_P1, fill_P2, serve_P1, serve_P2.
    own = [0.5, 0, 0.5, 0, 0, 0.5, 0, 0.5]  # P1 runs the upper pot, P2 the lower one
    split = [0.5, 0, 0, 0.5, 0.5, 0, 0, 0.5]  # P1 fills both, P2 serves both
    alone = [0.5, 0, 0.5, 0, 0.5, 0, 0.5, 0]
    upper = [0.8, 0, 0.8, 0, 0.2, 0, 0.2, 0]
    names = team_names(np.array([own, split, alone, upper]), [0, 1, 2, 3], pots)
    assert names == [
        "pot each: P1 the upper pot, P2 the lower pot",
        "P1 fills, P2 serves (upper pot 50%)",
        "P1 fills and serves (upper pot 50%)",
        "P1 fills and serves (upper pot 80%)",
    ]
    assert team_names(np.array([[1, 0, 0, 1]] * 2), [0, 0], ["pot"]) == ["P1 fills, P2 serves"]
    with pytest.raises(ValueError, match=r"^latents: got shape"):
        team_names(np.zeros((3, 4)), [0, 1, 2], pots)


def test_column_shuffled_null_breaks_joint_structure_only():
    rng = np.random.default_rng(0)
    # Two clusters along the diagonal: shuffling a column mixes them into four corners.
    blobs = np.r_[rng.normal(0, 0.05, (30, 2)), rng.normal(1, 0.05, (30, 2))]
    null = shuffled_silhouette(blobs, [2, 3], n_shuffles=5, seed=0)
    real = KMeans(2, n_init=4, random_state=0).fit_predict(blobs)
    assert null["k"].tolist() == [2, 3] and (null["null_low"] <= null["null_high"]).all()
    assert null["null_silhouette"].iloc[0] < silhouette_score(blobs, real) - 0.2
    # Independent columns: the null is the data's own kind, it scores alike.
    noise = rng.normal(size=(60, 2))
    real_noise = silhouette_score(noise, KMeans(2, n_init=4, random_state=0).fit_predict(noise))
    assert shuffled_silhouette(noise, [2], n_shuffles=5)["null_silhouette"].iloc[0] == (
        pytest.approx(real_noise, abs=0.08)
    )
    with pytest.raises(ValueError, match=r"^n_shuffles: got 0"):
        shuffled_silhouette(blobs, [2], n_shuffles=0)


def test_weight_table_reproduces_the_default_clusters(soups):
    assert np.allclose(reweight_latents(soups, 0.25, 0.25), soups.latents)
    zero = reweight_latents(soups, 0.0, 0.0)
    assert np.all(zero[:, 5:] == 0) and np.allclose(zero[:, :5], soups.latents[:, :5])
    table = weight_sensitivity(soups, weights=[0.25, 1.0], k_range=range(2, 6), n_shuffles=2)
    default = cluster_strategies(soups, k_range=range(2, 6), seed=0)
    row = table.set_index("weight").loc[0.25]
    assert row["k"] == default.k
    assert row["silhouette"] == pytest.approx(default.silhouette_scores()[default.k])
    assert row["sizes"] == " ".join(map(str, default.sizes.tolist()))
    assert (
        table[["ari_serve_roles", "ari_role_combinations", "ari_pot"]].stack().between(-1, 1).all()
    )
    flat = episode_dataset("cramped_room", n=12, pot_weight=0.0)
    with pytest.raises(ValueError, match=r"^dataset: got pot_weight 0.0"):
        reweight_latents(flat, 0.1, 0.1)
