"""The pooled-error Bonferroni post hoc against statsmodels' OLS pairwise t-tests and by hand."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pingouin as pg
import pytest
import statsmodels.formula.api as smf
from scipy import stats

from stratexplain.study import one_way_anova, posthoc_bonferroni, significance_stars

TOL = 1e-8


def test_matches_statsmodels_t_test_pairwise_bonferroni(dataset):
    post = posthoc_bonferroni(dataset, dv="y", between="group")
    fit = smf.ols("y ~ C(group)", data=dataset).fit()
    ref = fit.t_test_pairwise("C(group)", method="bonferroni").result_frame
    k = dataset["group"].nunique()
    assert len(post) == len(ref) == k * (k - 1) // 2
    for row in post.itertuples(index=False):
        if f"{row.B}-{row.A}" in ref.index:  # statsmodels: B minus A
            r, sign = ref.loc[f"{row.B}-{row.A}"], -1.0
        else:
            r, sign = ref.loc[f"{row.A}-{row.B}"], 1.0
        assert row.diff == pytest.approx(sign * r["coef"], rel=TOL, abs=1e-12)
        assert row.se == pytest.approx(r["std err"], rel=TOL)
        assert row.t == pytest.approx(sign * r["t"], rel=TOL, abs=1e-12)
        assert row.p_unc == pytest.approx(r["P>|t|"], rel=TOL, abs=1e-15)
        assert row.p_bonf == pytest.approx(r["pvalue-bonferroni"], rel=TOL, abs=1e-15)
        assert row.df == fit.df_resid


def test_by_hand_on_pingouin_hair_colour():
    df = pg.read_dataset("anova")
    post = posthoc_bonferroni(df, dv="Pain threshold", between="Hair color")
    y, g = df["Pain threshold"].to_numpy(float), df["Hair color"].to_numpy()
    levels = sorted(np.unique(g))
    groups = {lv: y[g == lv] for lv in levels}
    mse = sum(((v - v.mean()) ** 2).sum() for v in groups.values()) / (len(y) - len(levels))
    expected = []
    for a, b in itertools.combinations(levels, 2):
        diff = groups[a].mean() - groups[b].mean()
        t = diff / np.sqrt(mse * (1 / len(groups[a]) + 1 / len(groups[b])))
        p = 2 * stats.t.sf(abs(t), len(y) - len(levels))
        expected.append((a, b, diff, t, p, min(1.0, 6 * p), diff / np.sqrt(mse)))
    got = post[["A", "B", "diff", "t", "p_unc", "p_bonf", "cohen_d"]].itertuples(index=False)
    for row, exp in zip(got, expected, strict=True):
        assert (row.A, row.B) == exp[:2]
        np.testing.assert_allclose(row[2:], exp[2:], rtol=1e-12)
    # The one JASP flags: Dark Brunette vs Light Blond.
    flagged = post.loc[post["p_bonf"] < 0.01, ["A", "B"]].values.tolist()
    assert flagged == [["Dark Brunette", "Light Blond"]]


def test_p_bonf_is_capped_at_one_and_differs_from_pingouin_pairwise_tests():
    df = pd.DataFrame(
        {"g": list("aaaabbbbcccc"), "y": [1, 2, 3, 4, 1.5, 2.5, 3.5, 4.5, 1, 5, 1, 5.0]}
    )
    post = posthoc_bonferroni(df, "y", "g")
    assert post["p_bonf"].max() == 1.0
    assert (post["p_bonf"] >= post["p_unc"]).all()
    separate = pg.pairwise_tests(data=df, dv="y", between="g", padjust="bonf")
    # separate t-tests use each pair's own variance, not the pooled MSE: the numbers differ
    assert not np.allclose(post["t"].abs().to_numpy(), separate["T"].abs().to_numpy())


def test_largest_pairwise_t_squared_is_at_least_F(dataset):
    """The identity the consistency table uses: F = sum (n_i + n_j) t_ij^2 / (N (k - 1))."""
    aov = one_way_anova(dataset, "y", "group").iloc[0]
    post = posthoc_bonferroni(dataset, "y", "group")
    weighted = ((post["n_A"] + post["n_B"]) * post["t"] ** 2).sum() / (aov["N"] * aov["df1"])
    assert weighted == pytest.approx(aov["F"], rel=1e-10)
    assert (post["t"] ** 2).max() >= aov["F"] - 1e-12


def test_stars():
    assert [significance_stars(p) for p in (0.0099, 0.01, 0.049, 0.05, np.nan)] == [
        "**",
        "*",
        "*",
        "",
        "",
    ]
