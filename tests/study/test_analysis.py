"""The whole procedure: outliers per condition, ANOVA, post hoc, for every measure and task."""

from __future__ import annotations

import numpy as np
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
    with pytest.raises(ValueError, match=r"measures: got 'speed'; expected among \['task_dur"):
        analyse_measures(data, measures="speed")
    with pytest.raises(ValueError, match=r"tasks: got 'kitchen'; expected among \['maze', 'soc"):
        analyse_measures(data, tasks="kitchen")
    with pytest.raises(ValueError, match=r"tasks: got \[\]; expected one or more of"):
        analyse_measures(data, tasks=[])
    only_maze = data[data["task"] == "maze"]
    with pytest.raises(ValueError, match=r"tasks: got 'socialnav'; expected among the tasks in da"):
        posthoc_measures(only_maze, tasks="socialnav")


@pytest.mark.parametrize(
    ("column", "value", "allowed"),
    [
        ("condition", "videos ", r"\['landmark_images', 'landmark_videos', 'videos', 'no_expl"),
        ("condition", "Landmark_Images", r"\['landmark_images'"),
        ("task", "Maze", r"\['maze', 'socialnav'\]"),
        ("task", "social_nav", r"\['maze', 'socialnav'\]"),
    ],
)
def test_misspelt_rows_are_errors_not_dropped(data, column, value, allowed):
    bad = data.copy()
    bad.loc[7, column] = value
    for analysis in (analyse_measures, clean_measures, posthoc_measures):
        with pytest.raises(
            ValueError,
            match=rf"data: row 7, column '{column}': got '{value}'; expected one of {allowed}",
        ):
            analysis(bad)


def test_every_task_misspelt_is_a_schema_error_not_a_pandas_one(data):
    bad = data.assign(task=data["task"].str.upper())
    with pytest.raises(ValueError, match=r"column 'task': got 'MAZE'; expected one of"):
        analyse_measures(bad)


def test_errors_of_one_analysis_name_its_task_and_measure(data):
    one_condition = data[(data["task"] == "socialnav") & (data["condition"] == "videos")]
    with pytest.raises(
        ValueError, match=r"task 'socialnav', measure 'strategies_explored': between: got"
    ):
        analyse_measures(one_condition, measures="strategies_explored")
    no_adherence = data.assign(strategy_adherence=np.nan)
    with pytest.raises(
        ValueError,
        match=r"task 'maze', measure 'strategy_adherence': data: got no values in the conditions",
    ):
        analyse_measures(no_adherence, measures="strategy_adherence")
    text = data.astype({"new_partner_duration": object})
    text.loc[4, "new_partner_duration"] = "slow"
    with pytest.raises(ValueError, match=r"row 4, column 'new_partner_duration': got 'slow'"):
        analyse_measures(text)


def test_compare_with_reported(results):
    source = pd.read_csv(DATA / "reported_statistics.csv", dtype=str, keep_default_na=False)
    table = compare_with_reported(
        results, load_reported_statistics(DATA / "reported_statistics.csv")
    )
    assert table[["task", "measure"]].values.tolist() == source[["task", "measure"]].values.tolist()
    reported = source.set_index(["task", "measure"])
    ours = results.set_index(["task", "measure"])
    for r in table.itertuples(index=False):
        src, own = reported.loc[(r.task, r.measure)], ours.loc[(r.task, r.measure)]
        # the reported side comes from the file, row by row (not shifted, not swapped)
        assert (r.df1_reported, r.df2_reported) == (int(src["df1"]), int(src["df2"]))
        assert r.F_reported == float(src["F"]) and r.eta2_reported == float(src["eta2_reported"])
        assert r.p_reported == (src["p_reported"] or src["p_bound"])
        # our side is the analysis
        assert (r.df1, r.df2, r.F, r.p) == (own["df1"], own["df2"], own["F"], own["p"])
        assert r.same_df == (r.df1 == int(src["df1"]) and r.df2 == int(src["df2"]))
        p = r.p_reported
        reported_significant = float(p[1:]) <= 0.05 if p.startswith("<") else float(p) < 0.05
        assert r.same_significance == ((r.p < 0.05) == reported_significant)
    # seed 0 keeps the design's group sizes but drops other outliers than the paper did
    assert table["same_df"].tolist() == [
        False, False, False, False, True, False, False, True, True, False,
    ]  # fmt: skip
    assert table["same_significance"].dtype == bool
