"""Outliers by the interquartile-range rule (paper Sec. VIII: "we removed outliers using the IQR method").

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from stratexplain.study._checks import check_column, check_data, check_numeric

__all__ = ["iqr_fences", "outlier_table", "remove_outliers_iqr"]


def iqr_fences(values: Sequence[float] | np.ndarray, k: float = 1.5) -> tuple[float, float]:
    """The fences ``(Q1 - k IQR, Q3 + k IQR)`` of the finite values.

    Parameters
    ----------
    values : array_like
        Observations; NaN values are ignored.
    k : float
        The fence multiplier (1.5 by convention).

    Returns
    -------
    (float, float)
        The lower and upper fence (NaN, NaN) when no value is finite.

    Notes
    -----
    Quartiles by linear interpolation between order statistics (Hyndman & Fan type 7, R's
    default, numpy's ``method="linear"``): with sorted values :math:`x_{(1)} \\le \\dots \\le x_{(n)}`,
    :math:`Q(p) = x_{(\\lfloor h \\rfloor)} + (h - \\lfloor h \\rfloor)(x_{(\\lfloor h \\rfloor + 1)} - x_{(\\lfloor h \\rfloor)})`
    with :math:`h = (n - 1) p + 1`.

    Examples
    --------
    >>> iqr_fences([1, 2, 3, 4, 5])  # Q1 = 2, Q3 = 4, IQR = 2
    (-1.0, 7.0)
    """
    if not np.isfinite(k) or k < 0:
        raise ValueError(f"k: got {k!r}; expected a non-negative fence multiplier")
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return (np.nan, np.nan)
    q1, q3 = np.percentile(x, [25, 75], method="linear")
    iqr = q3 - q1
    return (float(q1 - k * iqr), float(q3 + k * iqr))


def _groups(data: pd.DataFrame, by: str | Sequence[str] | None):
    if by is None:
        yield (), data
        return
    keys = [by] if isinstance(by, str) else list(by)
    for key in keys:
        check_column(data, key, "by")
    for name, frame in data.groupby(keys, sort=False, observed=True, dropna=False):
        yield (name if isinstance(name, tuple) else (name,)), frame


def outlier_table(
    data: pd.DataFrame, dv: str, by: str | Sequence[str] | None = None, k: float = 1.5
) -> pd.DataFrame:
    """The IQR fences per group and how many values fall strictly outside them.

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format data.
    dv : str
        The numeric column to screen.
    by : str or list of str, optional
        Grouping column(s); the fences are computed within each group.
    k : float
        The fence multiplier.

    Returns
    -------
    pandas.DataFrame
        One row per group: the ``by`` columns, ``n`` (non-missing values), ``q1``, ``q3``, ``iqr``,
        ``lower``, ``upper``, ``n_outliers``.

    Examples
    --------
    >>> df = pd.DataFrame({"g": ["a"] * 5 + ["b"] * 4, "y": [1, 2, 3, 4, 20, 5, 5, 6, 6]})
    >>> outlier_table(df, "y", by="g")[["g", "upper", "n_outliers"]]
       g  upper  n_outliers
    0  a    7.0           1
    1  b    7.5           0
    """
    check_data(data)
    check_numeric(data, dv, "dv")
    keys = [] if by is None else ([by] if isinstance(by, str) else list(by))
    rows = []
    for name, frame in _groups(data, by):
        x = frame[dv].to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        lower, upper = iqr_fences(x, k)
        q1, q3 = np.percentile(x, [25, 75], method="linear") if x.size else (np.nan, np.nan)
        rows.append({
            **dict(zip(keys, name, strict=True)), "n": int(x.size), "q1": float(q1), "q3": float(q3),
            "iqr": float(q3 - q1), "lower": lower, "upper": upper,
            "n_outliers": int(((x < lower) | (x > upper)).sum()),
        })  # fmt: skip
    return pd.DataFrame(rows)


def remove_outliers_iqr(
    data: pd.DataFrame, dv: str, by: str | Sequence[str] | None = None, k: float = 1.5
) -> pd.DataFrame:
    """Drop the rows whose ``dv`` lies strictly outside ``[Q1 - k IQR, Q3 + k IQR]`` of its group.

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format data.
    dv : str
        The numeric column to screen.
    by : str or list of str, optional
        Grouping column(s), e.g. ``"condition"``: quartiles are computed within each group (the
        paper's procedure: per measure and per condition). ``None`` screens all rows together.
    k : float
        The fence multiplier (1.5).

    Returns
    -------
    pandas.DataFrame
        ``data`` without the outlying rows, index and column order kept. Rows with a missing
        ``dv`` are kept (they are not outliers; the tests drop them themselves).

    Notes
    -----
    A value exactly on a fence is kept. Quartiles are type 7 (see :func:`iqr_fences`).

    Examples
    --------
    >>> df = pd.DataFrame({"g": ["a"] * 5 + ["b"] * 4, "y": [1, 2, 3, 4, 20, 5, 5, 6, 6]})
    >>> remove_outliers_iqr(df, "y", by="g")["y"].tolist()
    [1, 2, 3, 4, 5, 5, 6, 6]
    """
    check_data(data)
    check_numeric(data, dv, "dv")
    positional = data.reset_index(drop=True)  # positions, so that a repeated index label is safe
    keep = np.ones(len(data), dtype=bool)
    for _, frame in _groups(positional, by):
        x = frame[dv].to_numpy(dtype=float)
        lower, upper = iqr_fences(x, k)
        keep[frame.index.to_numpy()] = ~((x < lower) | (x > upper))
    return data.iloc[np.flatnonzero(keep)]
