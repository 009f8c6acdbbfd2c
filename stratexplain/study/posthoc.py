"""Bonferroni post hoc contrasts on the one-way ANOVA model, as JASP reports ``p_bonf``.

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.study._checks import check_levels, check_variance, grouped

__all__ = ["posthoc_bonferroni", "significance_stars"]


def posthoc_bonferroni(
    data: pd.DataFrame, dv: str, between: str, levels: Sequence[Any] | None = None
) -> pd.DataFrame:
    """All pairwise contrasts between the levels of ``between``, on the pooled ANOVA error.

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format data, one row per observation.
    dv : str
        The numeric dependent variable (missing rows are left out).
    between : str
        The between-subjects factor.
    levels : sequence, optional
        The design's levels in order, each of which must hold data (as in
        :func:`~stratexplain.study.one_way_anova`); None: the observed levels.

    Returns
    -------
    pandas.DataFrame
        One row per pair of levels (``A`` before ``B`` in level order): ``A``, ``B``, ``n_A``,
        ``n_B``, ``mean_A``, ``mean_B``, ``diff`` (mean_A - mean_B), ``se``, ``t``, ``df``
        (N - k), ``p_unc`` (two-sided), ``p_bonf``, ``cohen_d``.

    Notes
    -----
    With the mean squared error of the whole one-way model, :math:`MSE = SS_W / (N - k)`,

    .. math::
        t = \\frac{\\bar y_A - \\bar y_B}{\\sqrt{MSE (1/n_A + 1/n_B)}}, \\quad
        p_{bonf} = \\min(1, m\\, p_{unc}), \\quad d = \\frac{\\bar y_A - \\bar y_B}{\\sqrt{MSE}},

    with :math:`p_{unc}` from Student's t on :math:`N - k` degrees of freedom and
    :math:`m = k (k - 1) / 2` pairs. This is JASP's ANOVA post hoc (and R's
    ``pairwise.t.test(pool.sd = TRUE, p.adjust = "bonferroni")``); it is not
    ``pingouin.pairwise_tests``, which runs a separate t-test per pair. The contrasts come from
    statsmodels (``OLS(...).t_test_pairwise(..., method="bonferroni")``).

    Raises
    ------
    ValueError
        On bad arguments; :class:`~stratexplain.study.DegenerateDataError` on a constant measure,
        one without variance within any level, or a level of ``levels`` without data (see
        :func:`~stratexplain.study.one_way_anova`).

    Examples
    --------
    >>> import pingouin as pg
    >>> df = pg.read_dataset("anova")
    >>> ph = posthoc_bonferroni(df, dv="Pain threshold", between="Hair color")
    >>> ph.loc[ph["p_bonf"] < 0.05, ["A", "B", "diff", "p_bonf"]].round(4)
                   A               B  diff  p_bonf
    3  Dark Brunette     Light Blond -21.8  0.0045
    5    Light Blond  Light Brunette  16.7  0.0490
    """
    import statsmodels.formula.api as smf

    names, groups = grouped(data, dv, between)
    names, groups = check_levels(names, groups, levels, dv, between)
    check_variance(groups, dv, between)
    sizes = np.array([len(g) for g in groups])
    k = len(groups)
    long = pd.DataFrame({
        "y": np.concatenate(groups),
        "g": pd.Categorical(np.repeat(np.arange(k), sizes), categories=range(k)),
    })  # fmt: skip
    fit = smf.ols("y ~ C(g)", data=long).fit()
    # rows for (i, j), i < j, in level order; statsmodels' contrast is mean_j - mean_i
    tests = fit.t_test_pairwise("C(g)", method="bonferroni").result_frame
    mse = float(fit.mse_resid)
    pairs = list(itertools.combinations(range(k), 2))
    if len(tests) != len(pairs):  # pragma: no cover - statsmodels' layout changed
        raise RuntimeError(f"t_test_pairwise gave {len(tests)} contrasts for {len(pairs)} pairs")
    rows = []
    for (i, j), (_, test) in zip(pairs, tests.iterrows(), strict=True):
        diff = -float(test["coef"])
        rows.append({
            "A": names[i], "B": names[j], "n_A": int(sizes[i]), "n_B": int(sizes[j]),
            "mean_A": float(groups[i].mean()), "mean_B": float(groups[j].mean()),
            "diff": diff, "se": float(test["std err"]), "t": -float(test["t"]),
            "df": int(fit.df_resid), "p_unc": float(test["P>|t|"]),
            "p_bonf": float(test["pvalue-bonferroni"]), "cohen_d": diff / np.sqrt(mse),
        })  # fmt: skip
    return pd.DataFrame(rows)


def significance_stars(p: float) -> str:
    """The paper's marks: ``"**"`` for p < 0.01, ``"*"`` for p < 0.05, ``""`` otherwise.

    Examples
    --------
    >>> [significance_stars(p) for p in (0.004, 0.03, 0.2)]
    ['**', '*', '']
    """
    if p is None or not np.isfinite(p):
        return ""
    return "**" if p < 0.01 else "*" if p < 0.05 else ""
