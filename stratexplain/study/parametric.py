"""One-way between-subjects ANOVA with eta squared (paper Sec. VIII)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from stratexplain.study._checks import grouped

__all__ = ["eta2_from_f", "one_way_anova"]


def one_way_anova(data: pd.DataFrame, dv: str, between: str) -> pd.DataFrame:
    """One-way ANOVA of ``dv`` across the levels of ``between``, with eta squared.

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format data, one row per observation.
    dv : str
        The numeric dependent variable. Rows where it (or ``between``) is missing are left out.
    between : str
        The between-subjects factor, e.g. ``"condition"``.

    Returns
    -------
    pandas.DataFrame
        One row: ``Source`` (the factor), ``SS_between``, ``SS_within``, ``SS_total``, ``df1``
        (k - 1), ``df2`` (N - k), ``MS_between``, ``MS_within`` (the MSE), ``F``, ``p``, ``eta2``,
        ``N``, ``k``, then ``n_<level>`` for each level (in the order of the levels: categories for a
        categorical, the paper's order for explanation conditions, sorted otherwise).

    Notes
    -----
    With group means :math:`\\bar y_j`, sizes :math:`n_j` and grand mean :math:`\\bar y`,

    .. math::
        SS_B = \\sum_j n_j (\\bar y_j - \\bar y)^2, \\quad
        SS_W = \\sum_j \\sum_i (y_{ij} - \\bar y_j)^2, \\quad
        F = \\frac{SS_B / (k - 1)}{SS_W / (N - k)}, \\quad
        \\eta^2 = \\frac{SS_B}{SS_B + SS_W},

    and ``p`` is the upper tail of :math:`F(k - 1, N - k)`. In a one-way design eta squared equals
    partial eta squared and :math:`F df_1 / (F df_1 + df_2)`.

    See Also
    --------
    posthoc_bonferroni : the pairwise contrasts on this model.

    Examples
    --------
    >>> import pingouin as pg
    >>> df = pg.read_dataset("anova")
    >>> aov = one_way_anova(df, dv="Pain threshold", between="Hair color")
    >>> aov[["df1", "df2", "F", "p", "eta2"]].round(4)
       df1  df2       F       p   eta2
    0    3   15  6.7914  0.0041  0.576
    """
    names, groups = grouped(data, dv, between)
    sizes = np.array([len(g) for g in groups])
    means = np.array([g.mean() for g in groups])
    n, k = int(sizes.sum()), len(groups)
    grand = np.concatenate(groups).mean()
    ss_between = float(np.sum(sizes * (means - grand) ** 2))
    ss_within = float(sum(np.sum((g - g.mean()) ** 2) for g in groups))
    ss_total = ss_between + ss_within
    df1, df2 = k - 1, n - k
    ms_between, ms_within = ss_between / df1, ss_within / df2
    with np.errstate(divide="ignore", invalid="ignore"):
        f = ms_between / ms_within if ms_within > 0 else (np.inf if ms_between > 0 else np.nan)
        eta2 = ss_between / ss_total if ss_total > 0 else np.nan
    p = float(stats.f.sf(f, df1, df2)) if np.isfinite(f) else (0.0 if f == np.inf else np.nan)
    row = {
        "Source": between, "SS_between": ss_between, "SS_within": ss_within, "SS_total": ss_total,
        "df1": df1, "df2": df2, "MS_between": ms_between, "MS_within": ms_within,
        "F": float(f), "p": p, "eta2": float(eta2), "N": n, "k": k,
    }  # fmt: skip
    row.update({f"n_{name}": int(size) for name, size in zip(names, sizes, strict=True)})
    return pd.DataFrame([row])


def eta2_from_f(F: float | np.ndarray, df1: float | np.ndarray, df2: float | np.ndarray):
    """Eta squared of a one-way ANOVA from its F and degrees of freedom: ``F df1 / (F df1 + df2)``.

    Examples
    --------
    >>> round(eta2_from_f(4.11, 3, 37), 4)
    0.2499
    """
    F, df1, df2 = (np.asarray(v, dtype=float) for v in (F, df1, df2))
    out = F * df1 / (F * df1 + df2)
    return float(out) if out.ndim == 0 else out
