"""The paper's reported statistics: the shipped copy and its consistency, row by row."""

from __future__ import annotations

import pandas as pd
import pytest
from scipy import stats

from stratexplain.study import (
    load_reported_statistics,
    parse_posthoc_claims,
    reported_consistency,
    study_design,
)

from .conftest import DATA


@pytest.fixture(scope="module")
def reported() -> pd.DataFrame:
    return load_reported_statistics(DATA / "reported_statistics.csv")


@pytest.fixture(scope="module")
def table(reported) -> pd.DataFrame:
    return reported_consistency(reported).set_index(["task", "measure"])


def test_shipped_copy_has_every_reported_anova(reported):
    assert len(reported) == 10
    assert set(reported["task"]) == {"maze", "socialnav"}
    assert reported.groupby("task").size().tolist() == [5, 5]


def test_p_and_eta2_recomputed_from_F_and_dfs(reported, table):
    for r in reported.itertuples(index=False):
        row = table.loc[(r.task, r.measure)]
        F, df1, df2 = float(r.F), int(r.df1), int(r.df2)
        assert row["p_from_F"] == pytest.approx(stats.f.sf(F, df1, df2), rel=1e-12)
        assert row["eta2_from_F"] == pytest.approx(F * df1 / (F * df1 + df2), rel=1e-12)
        assert abs(row["eta2_from_F"] - float(r.eta2_reported)) < 0.006  # to the printed rounding
        assert row["N_implied"] == df1 + df2 + 1
        if r.p_bound:
            assert row["p_from_F"] < float(r.p_bound.lstrip("<"))


def test_every_eta2_and_every_N_agree(table):
    assert table["eta2_consistent"].all()
    assert table["k_consistent"].all()
    assert table["N_consistent"].all()  # never more participants than the design has


def test_the_rows_where_the_paper_does_not_agree_with_itself(table):
    """Reported honestly: three rows fail a check, each for a reason the table shows."""
    failing = sorted(table.index[~table["all_consistent"]])
    assert failing == [
        ("socialnav", "strategies_explored"),
        ("socialnav", "strategy_adherence"),
        ("socialnav", "task_duration_first_game"),
    ]
    # F(2, 33) = 0.056 gives p = 0.9456 (0.9452 to 0.9461 over F's rounding): printed 0.94, not 0.95.
    adherence = table.loc[("socialnav", "strategy_adherence")]
    assert not adherence["p_consistent"] and adherence["p_low"] > 0.945
    # F(3, 30) = 20.69 forces some pooled-error p_bonf <= 6 * 2 P(T_30 > sqrt(F)) ~ 5e-4, yet the
    # paper's smallest is 0.03 (the other pairs n.s.); likewise F(3, 39) = 13.48 (bound ~ 0.004).
    for measure in ("task_duration_first_game", "strategies_explored"):
        row = table.loc[("socialnav", measure)]
        assert not row["posthoc_consistent"] and row["p_consistent"]
        assert row["posthoc_min_p_bonf_max"] < 0.01
    passing = table.drop(failing)
    assert passing[["p_consistent", "posthoc_consistent"]].all().all()


def test_n_removed_is_the_outliers_the_paper_must_have_dropped(table):
    removed = table["n_removed"].to_dict()
    assert removed[("maze", "strategy_adherence")] == 0  # 14 + 11 + 10 = 35 = 2 + 32 + 1
    assert removed[("socialnav", "task_duration_first_game")] == 9
    design = study_design().groupby("task")["participants_after_exclusion"].sum()
    all4 = table.loc[table.index.get_level_values("measure") != "strategy_adherence"]
    for (task, _), row in all4.iterrows():
        assert row["N_design"] == design[task]


def test_rounding_intervals_decide_agreement():
    text = pd.DataFrame([{
        "task": "maze", "measure": "m", "hypothesis": "H", "conditions": "all4", "df1": "3",
        "df2": "37", "F": "4.11", "p_reported": "0.02", "p_bound": "", "eta2_reported": "0.25",
        "posthoc_reported": "",
    }])  # fmt: skip
    assert not reported_consistency(text)["p_consistent"].item()
    text.loc[0, "p_reported"] = "0.013"
    assert reported_consistency(text)["p_consistent"].item()
    text.loc[0, "eta2_reported"] = "0.26"
    assert not reported_consistency(text)["eta2_consistent"].item()


def test_claims_parser():
    claims = parse_posthoc_claims(
        "landmark_images<no_explanation p_bonf<0.01; videos vs no_explanation n.s."
    )
    assert claims[["A", "relation", "op", "p"]].values.tolist() == [
        ["landmark_images", "<", "<", "0.01"],
        ["videos", "vs", "n.s.", ""],
    ]
    with pytest.raises(ValueError, match="posthoc_reported: got condition 'slides'"):
        parse_posthoc_claims("slides<videos p_bonf<0.01")
    with pytest.raises(ValueError, match="posthoc_reported: got 'videos beats"):
        parse_posthoc_claims("videos beats no_explanation")
    assert parse_posthoc_claims("").empty
