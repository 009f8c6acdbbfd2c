"""The Overcooked notebook in the smoke profile, checked against the data and the library."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.tasks import get_task
from stratexplain.tasks.overcooked import trial_summary

pytestmark = pytest.mark.notebook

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
