"""The whole procedure: outliers per condition, ANOVA, post hoc, for every measure and task."""

from __future__ import annotations

import pandas as pd
import pytest

from stratexplain.study import (
    MEASURES,
    analyse_measures,
    clean_measures,
    compare_with_reported,
    load_reported_statistics,
    one_way_anova,
    posthoc_bonferroni,
    posthoc_measures,
    remove_outliers_iqr,
    synthetic_study_data,
)

from .conftest import DATA


@pytest.fixture(scope="module")
def data() -> pd.DataFrame:
    return synthetic_study_data(seed=0)


@pytest.fixture(scope="module")
def results(data) -> pd.DataFrame:
    return analyse_measures(data)


def test_one_row_per_task_and_measure(results):
    assert results[["task", "measure"]].values.tolist() == [
        [t, m] for t in ("maze", "socialnav") for m in MEASURES
    ]
    for col in (
        "F",
        "df1",
        "df2",
        "p",
        "eta2",
        "N",
        "n_outliers",
        "min_p_bonf",
        "posthoc_significant",
    ):
        assert col in results.columns


def test_adherence_leaves_out_no_explanation(results):
    adherence = results[results["measure"] == "strategy_adherence"]
    assert (adherence["df1"] == 2).all() and adherence["n_no_explanation"].isna().all()
    others = results[results["measure"] != "strategy_adherence"]
    assert (others["df1"] == 3).all() and others["n_no_explanation"].notna().all()


def test_equals_the_steps_done_by_hand(data, results):
    for task in ("maze", "socialnav"):
        part = data[(data["task"] == task)]
        part = part[part["condition"] != "no_explanation"]
        cleaned = remove_outliers_iqr(part, "strategy_adherence", by="condition")
        by_hand = one_way_anova(cleaned, dv="strategy_adherence", between="condition").iloc[0]
        row = results[
            (results["task"] == task) & (results["measure"] == "strategy_adherence")
        ].iloc[0]
        assert row["F"] == pytest.approx(by_hand["F"], rel=1e-12)
        assert row["N"] == by_hand["N"] == len(part) - row["n_outliers"]
        post = posthoc_bonferroni(cleaned, "strategy_adherence", "condition")
        assert row["min_p_bonf"] == pytest.approx(post["p_bonf"].min(), rel=1e-12)


def test_outlier_switch(data):
    on = analyse_measures(data, measures="task_duration_first_game", outliers=True)
    off = analyse_measures(data, measures="task_duration_first_game", outliers=False)
    assert (off["n_outliers"] == 0).all()
    assert (off["N"] - on["N"]).tolist() == on["n_outliers"].tolist()
    assert on["n_outliers"].sum() > 0  # the log-normal durations have some


def test_cleaned_and_posthoc_tables_line_up(data, results):
    long = clean_measures(data)
    counts = long.groupby(["task", "measure"], sort=False).size()
    for r in results.itertuples(index=False):
        assert counts[(r.task, r.measure)] == r.N
    post = posthoc_measures(data)
    assert post.groupby(["task", "measure"], sort=False).size().tolist() == [6, 6, 3, 6, 6] * 2
    sig = post[post["p_bonf"] < 0.05].groupby(["task", "measure"]).size()
    for r in results.itertuples(index=False):
        claims = [c for c in r.posthoc_significant.split("; ") if c]
        assert len(claims) == sig.get((r.task, r.measure), 0)


def test_selection_errors(data):
    with pytest.raises(ValueError, match="measures: got 'speed'"):
        analyse_measures(data, measures="speed")
    with pytest.raises(ValueError, match="tasks: got 'kitchen'"):
        analyse_measures(data, tasks="kitchen")


def test_compare_with_reported(results):
    table = compare_with_reported(
        results, load_reported_statistics(DATA / "reported_statistics.csv")
    )
    assert len(table) == 10
    assert table["df1"].tolist() == table["df1_reported"].tolist()
    assert table["same_significance"].dtype == bool
