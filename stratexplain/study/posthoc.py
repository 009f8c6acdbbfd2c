"""Bonferroni post hoc contrasts on the one-way ANOVA model, as JASP reports ``p_bonf``."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
from scipy import stats

from stratexplain.study._checks import grouped

__all__ = ["posthoc_bonferroni", "significance_stars"]


def posthoc_bonferroni(data: pd.DataFrame, dv: str, between: str) -> pd.DataFrame:
    """All pairwise contrasts between the levels of ``between``, on the pooled ANOVA error.

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format data, one row per observation.
    dv : str
        The numeric dependent variable (missing rows are left out).
    between : str
        The between-subjects factor.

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
    ``pingouin.pairwise_tests``, which runs a separate t-test per pair.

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
    names, groups = grouped(data, dv, between)
    sizes = np.array([len(g) for g in groups])
    n, k = int(sizes.sum()), len(groups)
    df = n - k
    mse = float(sum(np.sum((g - g.mean()) ** 2) for g in groups)) / df
    pairs = list(itertools.combinations(range(k), 2))
    rows = []
    for i, j in pairs:
        diff = groups[i].mean() - groups[j].mean()
        se = np.sqrt(mse * (1 / sizes[i] + 1 / sizes[j]))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = diff / se
            d = diff / np.sqrt(mse)
        p_unc = float(2 * stats.t.sf(abs(t), df))  # NaN when the pair and the error are both flat
        rows.append({
            "A": names[i], "B": names[j], "n_A": int(sizes[i]), "n_B": int(sizes[j]),
            "mean_A": float(groups[i].mean()), "mean_B": float(groups[j].mean()),
            "diff": float(diff), "se": float(se), "t": float(t), "df": df,
            "p_unc": p_unc, "p_bonf": float(np.minimum(1.0, p_unc * len(pairs))), "cohen_d": float(d),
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
