"""Statistics on degenerate data: an error or NaN with the reason, never a significant p.

Each test's input is a reproduction from a hostile-user review: libraries (pingouin, statsmodels)
report F = 202 or F = 10.4 on a measure that is the same for every participant at 0.1.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pingouin as pg
import pytest
from scipy import stats

from stratexplain.study import (
    DegenerateDataError,
    analyse_measures,
    cronbach_alpha,
    fluency_reliability,
    load_study_data,
    one_way_anova,
    posthoc_bonferroni,
    posthoc_measures,
    synthetic_study_data,
)
from stratexplain.study.schema import FLUENCY_COLUMNS


def constant(value: float) -> pd.DataFrame:
    return pd.DataFrame({"c": list("a" * 14 + "b" * 11 + "c" * 8 + "d" * 10), "y": value})


def test_the_reproduction_fools_the_libraries_but_not_scipy():
    """The input the fix is about: pingouin calls it significant, scipy's f_oneway gives NaN."""
    data = constant(0.1)
    with pytest.warns(Warning):  # pingouin's own pandas deprecation
        assert pg.anova(data=data, dv="y", between="c")["F"].iloc[0] > 100
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert np.isnan(stats.f_oneway(*[g["y"] for _, g in data.groupby("c")]).statistic)


@pytest.mark.parametrize("value", [0.1, 48.3, 3, 0])
def test_anova_and_posthoc_on_a_constant_measure_raise(value):
    data = constant(value)
    with pytest.raises(
        DegenerateDataError, match=r"measure 'y': every value is .*expected a measure that varies"
    ):
        one_way_anova(data, "y", "c")
    with pytest.raises(ValueError, match=r"measure 'y': every value is"):
        posthoc_bonferroni(data, "y", "c")


def test_no_variance_within_any_group_raises():
    data = pd.DataFrame({"c": list("aaabbbccc"), "y": [1.0] * 3 + [2.0] * 3 + [3.0] * 3})
    with pytest.raises(DegenerateDataError, match=r"no variance within any level of 'c'"):
        one_way_anova(data, "y", "c")
    with pytest.raises(DegenerateDataError, match=r"no variance within any level"):
        posthoc_bonferroni(data, "y", "c")
    # the spread counts relative to the scale: rounding noise of a conversion is no variance
    noisy = data.assign(y=data["y"] * 48.3 + np.tile([0, 1e-13, -1e-13], 3))
    with pytest.raises(DegenerateDataError, match="no variance within"):
        one_way_anova(noisy, "y", "c")
    # but a little real variance in one group is enough
    real = data.assign(y=data["y"] + np.array([0, 0.01, 0] + [0] * 6))
    assert np.isfinite(one_way_anova(real, "y", "c")["F"].item())


def test_a_level_without_data_raises_when_the_design_names_it():
    data = pd.DataFrame({"c": list("aaabbbccc"), "y": np.arange(9.0) % 4})
    with pytest.raises(DegenerateDataError, match=r"no data in the level\(s\) \['d'\] of 'c'"):
        one_way_anova(data, "y", "c", levels=list("abcd"))
    with pytest.raises(DegenerateDataError, match=r"\['d'\]"):
        posthoc_bonferroni(data, "y", "c", levels=list("abcd"))
    with pytest.raises(ValueError, match=r"c: got the level\(s\) \['c'\] in data"):
        one_way_anova(data, "y", "c", levels=list("ab"))
    assert one_way_anova(data, "y", "c", levels=list("cba"))["df1"].item() == 2


def test_cronbach_alpha_on_constant_items_raises():
    items = pd.DataFrame({"a": [4, 4, 4, 4], "b": [4, 4, 4, 4], "c": [4, 4, 4, 4]})
    with pytest.raises(DegenerateDataError, match=r"items: the sum score .* is 12 for all 4"):
        cronbach_alpha(items)


def test_fluency_reliability_on_constant_items_gives_nan_with_the_reason():
    data = synthetic_study_data(seed=0)
    maze = data["task"] == "maze"
    data.loc[maze, list(FLUENCY_COLUMNS)] = 4
    rel = fluency_reliability(data).set_index("task")
    assert np.isnan(rel.loc["maze", "alpha"])
    assert "sum score" in rel.loc["maze", "note"]
    assert rel.loc["socialnav", "alpha"] > 0.5 and rel.loc["socialnav", "note"] == ""


@pytest.fixture
def study():
    return synthetic_study_data(seed=0)


def test_a_constant_measure_end_to_end_confirms_nothing(study, tmp_path):
    """A study CSV with every first-game duration at 48.3 once 'confirmed' H1 at p = 1e-16."""
    study["task_duration_first_game"] = 48.3
    study.to_csv(tmp_path / "study.csv", index=False)
    results = analyse_measures(load_study_data(tmp_path / "study.csv"))
    rows = results[results["measure"] == "task_duration_first_game"]
    assert len(rows) == 2
    assert rows["F"].isna().all() and rows["p"].isna().all() and rows["min_p_bonf"].isna().all()
    assert rows["note"].str.contains("every value is 48.3").all()
    assert (rows["posthoc_significant"] == "").all()
    others = results[results["measure"] != "task_duration_first_game"]
    assert others["p"].notna().all() and (others["note"] == "").all()
    post = posthoc_measures(study, measures="task_duration_first_game")
    assert post["p_bonf"].isna().all() and post["note"].str.contains("every value").all()


def test_integer_constants_give_nan_with_a_reason_not_silently(study):
    study["strategies_explored"] = 3
    row = analyse_measures(study, measures="strategies_explored", tasks="maze").iloc[0]
    assert np.isnan(row["p"]) and "every value is 3" in row["note"]


def test_zero_within_condition_variance_gives_nan_not_infinite_f(study):
    means = {
        "no_explanation": 50.0,
        "videos": 40.0,
        "landmark_images": 30.0,
        "landmark_videos": 20.0,
    }
    study["task_duration_first_game"] = study["condition"].map(means)
    rows = analyse_measures(study, measures="task_duration_first_game", outliers=False)
    assert rows["F"].isna().all() and rows["p"].isna().all()
    assert rows["note"].str.contains("no variance within any level").all()


def test_a_condition_missing_from_the_data_is_named_not_dropped(study):
    data = study[~((study["task"] == "maze") & (study["condition"] == "videos"))]
    rows = analyse_measures(data, measures="subjective_fluency").set_index("task")
    assert np.isnan(rows.loc["maze", "p"]) and rows.loc["maze", "df1"] == 3
    assert "no data in the level(s) ['videos']" in rows.loc["maze", "note"]
    assert rows.loc["maze", "n_videos"] == 0
    assert np.isfinite(rows.loc["socialnav", "p"]) and rows.loc["socialnav", "df1"] == 3
