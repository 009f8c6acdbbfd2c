"""The study-analysis notebook in the smoke profile: runs, labels synthetic data, records metrics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import statsmodels.api as sm
import statsmodels.formula.api as smf

from analysis.run import load_profile
from stratexplain.study import CONDITIONS, EXPLAINED_CONDITIONS, MEASURES, synthetic_study_data

pytestmark = pytest.mark.notebook


@pytest.fixture(scope="module")
def metrics(smoke):
    return smoke.metrics("study_analysis")


def anova_by_statsmodels(data: pd.DataFrame, task: str, measure: str, k: float) -> dict:
    """The paper's procedure done independently: IQR fences per condition, then OLS + anova_lm."""
    conditions = EXPLAINED_CONDITIONS if measure == "strategy_adherence" else CONDITIONS
    part = data[(data["task"] == task) & data["condition"].isin(conditions)]
    part = part[part[measure].notna()]
    kept = []
    for _, group in part.groupby("condition"):
        q1, q3 = np.percentile(group[measure], [25, 75])  # linear interpolation: R type 7
        low, high = q1 - k * (q3 - q1), q3 + k * (q3 - q1)
        kept.append(group[(group[measure] >= low) & (group[measure] <= high)])
    cleaned = pd.concat(kept)
    fit = smf.ols(f"{measure} ~ C(condition)", data=cleaned).fit()
    table = sm.stats.anova_lm(fit, typ=1)
    between, residual = table.loc["C(condition)"], table.loc["Residual"]
    return {
        "df1": int(between["df"]),
        "df2": int(residual["df"]),
        "F": float(between["F"]),
        "p": float(between["PR(>F)"]),
        "eta2": float(between["sum_sq"] / (between["sum_sq"] + residual["sum_sq"])),
        "N": len(cleaned),
        "n_outliers": len(part) - len(cleaned),
    }


def test_anova_table_equals_statsmodels_on_the_notebooks_data(metrics):
    assert metrics["synthetic"] is True and metrics["data"] == "synthetic"
    assert metrics["outliers_removed"] is True
    (run,) = [r for r in load_profile("smoke")[1] if r.name == "study_analysis"]
    k = run.parameters.get("iqr_k", 1.5)
    data = synthetic_study_data(seed=metrics["seed"])
    assert metrics["n_rows"] == len(data) == 86
    expected_keys = {f"{t}.{m}" for t in ("maze", "socialnav") for m in MEASURES}
    assert set(metrics["anova"]) == expected_keys
    for key, row in metrics["anova"].items():
        task, measure = key.split(".")
        reference = anova_by_statsmodels(data, task, measure, k)
        for name in ("df1", "df2", "N", "n_outliers"):
            assert row[name] == reference[name], (key, name)
        for name in ("F", "p", "eta2"):
            assert row[name] == pytest.approx(reference[name], rel=1e-9, abs=1e-12), (key, name)
    assert sum(r["n_outliers"] for r in metrics["anova"].values()) > 0  # the rule did something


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
