"""The Overcooked notebook in the smoke profile, checked against the data and the library."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.tasks import get_task
from stratexplain.tasks.overcooked import compare_with_soups, team_strategies, trial_summary

pytestmark = [pytest.mark.notebook, pytest.mark.slow]  # a smoke run outside DEFAULT_SMOKE_RUNS

RUN = "overcooked_cramped_room"


def _table(smoke, name: str) -> pd.DataFrame:
    return pd.read_csv(smoke.output_dir / "tables" / f"{RUN}__{name}.csv")


def test_trials_table_is_the_layouts_trials(smoke):
    metrics = smoke.metrics(RUN)
    trials = _table(smoke, "trials")
    expected = trial_summary(metrics["layout"])
    assert len(trials) == metrics["n_trials"] == len(expected) == 16
    assert (trials["score"] == 5 * trials["soups_delivered"]).all()
    assert trials["score"].tolist() == expected["score"].tolist()


def test_clusters_are_those_of_the_library(smoke):
    metrics = smoke.metrics(RUN)
    task = get_task("overcooked", layout=metrics["layout"])
    ds = task.dataset(metrics["n_episodes"], seed=metrics["seed"])
    assert len(ds) == metrics["n_episodes"] == 24
    again = cluster_strategies(ds, k_range=range(2, 5), seed=metrics["seed"])
    assert again.k == metrics["k"]
    assert again.sizes.tolist() == metrics["cluster_sizes"]
    silhouette = _table(smoke, "silhouette")
    eligible = silhouette[silhouette["eligible"]]
    best = eligible.loc[eligible["silhouette"].idxmax()]
    assert int(best["k"]) == metrics["k"]
    assert best["silhouette"] == pytest.approx(metrics["selected_silhouette"])
    assert metrics["strategy_names"] == task.strategy_names(ds, again)


def test_division_of_labour_and_role_crosstab_agree(smoke):
    metrics = smoke.metrics(RUN)
    labour = _table(smoke, "division_of_labour")
    crosstab = _table(smoke, "clusters_vs_roles")
    clusters = [c for c in crosstab.columns if c.startswith("cluster")]
    assert crosstab[clusters].sum().tolist() == labour["soups"].tolist() == metrics["cluster_sizes"]
    assert crosstab["total"].sum() == metrics["n_episodes"]
    purity = crosstab[clusters].max(axis=1).sum() / crosstab["total"].sum()
    assert purity == pytest.approx(metrics["role_purity"])
    shares = labour[["onions_in_P1", "onions_fetched_P1", "dish_P1", "plate_P1", "serve_P1"]]
    assert shares.stack().between(0, 1).all()


def test_landmarks_figures_and_videos_are_written(smoke):
    metrics = smoke.metrics(RUN)
    landmarks = _table(smoke, "landmarks")
    counts = landmarks.groupby("strategy").size().reindex(range(metrics["k"]), fill_value=0)
    assert counts.tolist() == metrics["landmarks_per_strategy"]
    assert all(n >= 1 for n in metrics["landmarks_per_strategy"])
    assert ((landmarks["coverage"] >= 0.95 - 1e-12) | (landmarks["kind"] == "critical")).all()
    for c in range(metrics["k"]):
        assert (smoke.output_dir / "figures" / f"{RUN}__landmarks_strategy{c + 1}.png").is_file()
        for kind in ("video", "landmark_video"):
            path = smoke.output_dir / "media" / f"{RUN}__{kind}_strategy{c + 1}.mp4"
            assert path.is_file() and path.stat().st_size > 0
    assert len(metrics["captions"][str(0)]) == metrics["landmarks_per_strategy"][0]
    assert np.isfinite(metrics["max_criticality"]) and metrics["n_scored_states"] >= 0


def test_team_strategies_are_shown_beside_the_soup_clusters(smoke):
    metrics = smoke.metrics(RUN)
    task = get_task("overcooked", layout=metrics["layout"])
    ds = task.dataset(metrics["n_episodes"], seed=metrics["seed"])
    soup = cluster_strategies(ds, k_range=range(2, 5), seed=metrics["seed"])
    teams = team_strategies(ds, window=metrics["team_window"], seed=metrics["seed"])
    assert metrics["team_k"] == teams.clusters.k and metrics["team_names"] == teams.names
    table = _table(smoke, "team_vs_soup")
    assert table["labels"].tolist() == ["per-soup clusters", "team clusters"]
    again = compare_with_soups(ds, soup.labels, teams, n_shuffles=20, seed=metrics["seed"])
    assert np.allclose(table["ari"], again["ari"]) and np.allclose(
        table["entropy"], again["entropy"]
    )
    assert (table["entropy_p"].between(0, 1)).all() and (table["trials"] == 2).all()
    crosstab = _table(smoke, "team_vs_soup_crosstab")
    assert crosstab["total"].sum() == metrics["n_episodes"]
    assert (smoke.output_dir / "figures" / f"{RUN}__team_silhouette.png").is_file()


def test_every_silhouette_curve_has_its_null_and_the_weight_table(smoke):
    metrics = smoke.metrics(RUN)
    for name in ("silhouette", "team_silhouette"):
        table = _table(smoke, name)
        assert {"null_silhouette", "null_low", "null_high"} <= set(table.columns)
        assert (table["null_low"] <= table["null_high"] + 1e-12).all()
    curve = _table(smoke, "silhouette").set_index("k")
    # On the 24 soups the roles split the soups far more cleanly than the shuffled columns do.
    assert curve.loc[metrics["k"], "silhouette"] > curve.loc[metrics["k"], "null_silhouette"] + 0.2
    assert metrics["null_silhouette"][str(metrics["k"])] == pytest.approx(
        curve.loc[metrics["k"], "null_silhouette"]
    )
    weights = _table(smoke, "weight_sensitivity")
    assert weights["weight"].tolist() == [0.1, 0.25]
    assert int(weights.set_index("weight").loc[0.25, "k"]) == metrics["k"]


def test_notebook_counts_teams_and_names_players_one_way(smoke):
    metrics = smoke.metrics(RUN)
    assert metrics["n_teams"] == metrics["n_trials"] == 16  # one trial per team on a kitchen
    source = Path(__file__).parents[2] / "notebooks" / "overcooked_strategies.ipynb"
    text = " ".join(" ".join(c["source"]) for c in json.loads(source.read_text())["cells"]).replace(
        "\n", " "
    )
    assert "76 trials of 17 teams" in text and "confounded with experience" in text
    captions = [c for cs in metrics["captions"].values() for c in cs]
    assert captions and not [c for c in captions if "Player" in c]
    assert (smoke.output_dir / "figures" / f"{RUN}__kitchen.png").is_file()
