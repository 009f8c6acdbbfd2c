"""The study-analysis notebook in the smoke profile: runs, labels synthetic data, records metrics."""

from __future__ import annotations

import pytest

from stratexplain.study import MEASURES

pytestmark = pytest.mark.notebook


@pytest.fixture(scope="module")
def metrics(smoke):
    return smoke.metrics("study_analysis")


def test_metrics_cover_every_measure_of_both_tasks(metrics):
    assert metrics["synthetic"] is True and metrics["data"] == "synthetic"
    assert set(metrics["anova"]) == {f"{t}.{m}" for t in ("maze", "socialnav") for m in MEASURES}
    for key, row in metrics["anova"].items():
        assert row["df1"] == (2 if key.endswith("strategy_adherence") else 3)
        assert 0 <= row["eta2"] <= 1 and 0 <= row["p"] <= 1
        assert row["N"] == row["df1"] + row["df2"] + 1
    assert metrics["n_rows"] == 86


def test_consistency_table_and_power_recorded(metrics):
    assert metrics["consistency_rows"] == 10
    counts = metrics["consistency_pass_counts"]
    assert counts["eta2_consistent"] == 10 and counts["N_consistent"] == 10
    assert counts["p_consistent"] == 9 and counts["posthoc_consistent"] == 8
    assert sorted(metrics["consistency_failures"]) == [
        "socialnav.strategies_explored",
        "socialnav.strategy_adherence",
        "socialnav.task_duration_first_game",
    ]
    assert metrics["power_n_per_group"]["maze.task_duration_first_game"] == 10
    assert set(metrics["fluency_alpha"]) == {"maze", "socialnav"}


def test_five_figures_named_synthetic(smoke, metrics):
    figures = metrics["figures"]
    assert set(figures) == set(MEASURES)
    for name in figures.values():
        assert "synthetic" in name
        assert (smoke.output_dir / "figures" / name).is_file()
    tables = {p.name for p in (smoke.output_dir / "tables").glob("study_analysis__*.csv")}
    assert {
        "study_analysis__synthetic_results.csv",
        "study_analysis__reported_consistency.csv",
        "study_analysis__power_analysis.csv",
    } <= tables
