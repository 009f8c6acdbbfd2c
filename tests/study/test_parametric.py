"""One-way ANOVA against statsmodels, scipy, and sums of squares worked out by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pingouin as pg
import pytest
import statsmodels.api as sm
import statsmodels.formula.api as smf
from scipy import stats

from stratexplain.study import eta2_from_f, one_way_anova

TOL = 1e-8


def test_matches_statsmodels_anova_lm_and_scipy_f_oneway(dataset):
    aov = one_way_anova(dataset, dv="y", between="group").iloc[0]
    fit = smf.ols("y ~ C(group)", data=dataset).fit()
    table = sm.stats.anova_lm(fit, typ=2)
    assert aov["F"] == pytest.approx(table.loc["C(group)", "F"], rel=TOL)
    assert aov["p"] == pytest.approx(table.loc["C(group)", "PR(>F)"], rel=TOL, abs=1e-15)
    assert aov["SS_between"] == pytest.approx(table.loc["C(group)", "sum_sq"], rel=TOL)
    assert aov["SS_within"] == pytest.approx(table.loc["Residual", "sum_sq"], rel=TOL)
    assert aov["df1"] == table.loc["C(group)", "df"]
    assert aov["df2"] == table.loc["Residual", "df"]
    assert aov["MS_within"] == pytest.approx(fit.mse_resid, rel=TOL)
    assert aov["eta2"] == pytest.approx(
        table.loc["C(group)", "sum_sq"] / table["sum_sq"].sum(), rel=TOL
    )
    groups = [g["y"].to_numpy() for _, g in dataset.groupby("group")]
    scipy_result = stats.f_oneway(*groups)
    assert aov["F"] == pytest.approx(scipy_result.statistic, rel=TOL)
    assert aov["p"] == pytest.approx(scipy_result.pvalue, rel=TOL, abs=1e-15)
    assert aov["eta2"] == pytest.approx(eta2_from_f(aov["F"], aov["df1"], aov["df2"]), rel=TOL)
    sizes = dataset.groupby("group").size()
    for name, n in sizes.items():
        assert aov[f"n_{name}"] == n
    assert aov["N"] == len(dataset) and aov["k"] == len(sizes)


def test_pingouin_hair_colour_by_hand():
    df = pg.read_dataset("anova")
    aov = one_way_anova(df, dv="Pain threshold", between="Hair color").iloc[0]
    y = df["Pain threshold"].to_numpy(dtype=float)
    labels = df["Hair color"].to_numpy()
    grand = y.mean()
    ss_between = 0.0
    ss_within = 0.0
    for level in np.unique(labels):
        g = y[labels == level]
        ss_between += len(g) * (g.mean() - grand) ** 2
        ss_within += ((g - g.mean()) ** 2).sum()
    ss_total = ((y - grand) ** 2).sum()
    assert ss_between + ss_within == pytest.approx(ss_total, rel=1e-12)
    k, n = len(np.unique(labels)), len(y)
    f = (ss_between / (k - 1)) / (ss_within / (n - k))
    assert (aov["df1"], aov["df2"]) == (3, 15)
    assert [
        aov[f"n_{c}"] for c in ("Dark Blond", "Dark Brunette", "Light Blond", "Light Brunette")
    ] == [5, 5, 5, 4]
    assert aov["SS_between"] == pytest.approx(ss_between, rel=1e-12)
    assert aov["SS_within"] == pytest.approx(ss_within, rel=1e-12)
    assert aov["F"] == pytest.approx(f, rel=1e-12)
    assert aov["p"] == pytest.approx(stats.f.sf(f, k - 1, n - k), rel=1e-12)
    assert aov["eta2"] == pytest.approx(ss_between / ss_total, rel=1e-12)
    # and pingouin agrees (its np2 is eta squared in a one-way design)
    ref = pg.anova(data=df, dv="Pain threshold", between="Hair color", detailed=True)
    assert aov["F"] == pytest.approx(ref.loc[0, "F"], rel=TOL)
    assert aov["eta2"] == pytest.approx(ref.loc[0, "np2"], rel=TOL)


def test_missing_values_are_left_out():
    df = pd.DataFrame({"g": list("aaabbbccc") + ["a"], "y": [1, 2, 3, 2, 3, 4, 5, 6, 7, np.nan]})
    aov = one_way_anova(df, "y", "g").iloc[0]
    assert aov["N"] == 9 and aov["n_a"] == 3
    assert aov["F"] == pytest.approx(stats.f_oneway([1, 2, 3], [2, 3, 4], [5, 6, 7]).statistic)


def test_condition_levels_in_paper_order_and_categorical_order():
    df = pd.DataFrame(
        {"c": ["videos", "no_explanation", "landmark_images"] * 3, "y": np.arange(9.0)}
    )
    cols = [c for c in one_way_anova(df, "y", "c").columns if c.startswith("n_")]
    assert cols == ["n_landmark_images", "n_videos", "n_no_explanation"]
    df["c"] = pd.Categorical(
        df["c"], categories=["videos", "landmark_images", "no_explanation", "unused"]
    )
    cols = [c for c in one_way_anova(df, "y", "c").columns if c.startswith("n_")]
    assert cols == ["n_videos", "n_landmark_images", "n_no_explanation"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dv": "nope", "between": "g"}, "dv: got 'nope'"),
        ({"dv": "label", "between": "g"}, "dv: got 'label'; expected a numeric column of data"),
        ({"dv": "y", "between": "nope"}, "between: got 'nope'"),
        ({"dv": "y", "between": "one"}, "expected at least 2"),
    ],
)
def test_bad_arguments_raise_value_errors(kwargs, message):
    df = pd.DataFrame(
        {"g": list("aabb"), "one": ["x"] * 4, "label": list("wxyz"), "y": [1.0, 2, 3, 5]}
    )
    with pytest.raises(ValueError, match=message):
        one_way_anova(df, **kwargs)
    with pytest.raises(ValueError, match="data: got list"):
        one_way_anova([1, 2], dv="y", between="g")


def test_too_few_observations():
    df = pd.DataFrame({"g": ["a", "b"], "y": [1.0, 2.0]})
    with pytest.raises(ValueError, match="more observations than groups"):
        one_way_anova(df, "y", "g")
