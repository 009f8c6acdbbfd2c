"""One-way between-subjects ANOVA with eta squared (paper Sec. VIII).

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.study._checks import DegenerateDataError, check_levels, check_variance, grouped

__all__ = ["DegenerateDataError", "eta2_from_f", "one_way_anova"]


def one_way_anova(
    data: pd.DataFrame, dv: str, between: str, levels: Sequence[Any] | None = None
) -> pd.DataFrame:
    """One-way ANOVA of ``dv`` across the levels of ``between``, with eta squared.

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format data, one row per observation.
    dv : str
        The numeric dependent variable. Rows where it (or ``between``) is missing are left out.
    between : str
        The between-subjects factor, e.g. ``"condition"``.
    levels : sequence, optional
        The levels the design has, in order (e.g. the four conditions); each must hold data.
        None: the levels observed in ``data``.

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
    partial eta squared and :math:`F df_1 / (F df_1 + df_2)`. The sums of squares, F and p come
    from ``pingouin.anova``.

    Raises
    ------
    ValueError
        On bad arguments; :class:`~stratexplain.study.DegenerateDataError` (a ``ValueError``
        naming the measure and the reason) when F is undefined: the measure is constant, or has
        no variance within any level (relative to its scale), or a level of ``levels`` has no
        data. Libraries report a significant F on a constant 0.1 (rounding noise over rounding
        noise); this function refuses it.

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
    import pingouin as pg

    names, groups = grouped(data, dv, between)
    names, groups = check_levels(names, groups, levels, dv, between)
    check_variance(groups, dv, between)
    sizes = np.array([len(g) for g in groups])
    n, k = int(sizes.sum()), len(groups)
    long = pd.DataFrame({
        "y": np.concatenate(groups),
        "g": np.repeat(np.arange(k), sizes),
    })  # fmt: skip
    with warnings.catch_warnings():  # pingouin's own use of a deprecated pandas keyword
        warnings.filterwarnings("ignore", message=".*inplace keyword", category=Warning)
        table = pg.anova(data=long, dv="y", between="g", detailed=True)
    effect, error = table.iloc[0], table.iloc[1]
    p_column = "p_unc" if "p_unc" in table.columns else "p-unc"
    ss_between, ss_within = float(effect["SS"]), float(error["SS"])
    df1, df2 = int(effect["DF"]), int(error["DF"])
    row = {
        "Source": between, "SS_between": ss_between, "SS_within": ss_within,
        "SS_total": ss_between + ss_within, "df1": df1, "df2": df2,
        "MS_between": float(effect["MS"]), "MS_within": float(error["MS"]),
        "F": float(effect["F"]), "p": float(effect[p_column]), "eta2": float(effect["np2"]),
        "N": n, "k": k,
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
