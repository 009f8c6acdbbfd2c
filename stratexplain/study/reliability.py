"""Internal consistency of a Likert scale: Cronbach's alpha with its confidence interval.

Paper: Sec. VIII (Cronbach's alpha of the fluency scale).
Guide: docs/findings.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from scipy import stats

from stratexplain.study._checks import (
    RELATIVE_TOLERANCE,
    DegenerateDataError,
    check_column,
    check_data,
)
from stratexplain.study.schema import (
    FLUENCY_COLUMNS,
    FLUENCY_REVERSED,
    LIKERT_RANGE,
    TASKS,
    reverse_code,
)

__all__ = ["cronbach_alpha", "fluency_reliability"]


def cronbach_alpha(
    items: pd.DataFrame,
    reverse: Sequence[str] = (),
    likert_range: tuple[int, int] = LIKERT_RANGE,
    ci: float = 0.95,
) -> pd.DataFrame:
    """Cronbach's alpha of a scale, after reverse-coding its negatively worded items.

    Parameters
    ----------
    items : pandas.DataFrame
        Wide format: one row per respondent, one numeric column per item. Respondents with a
        missing answer are left out (listwise deletion).
    reverse : sequence of str
        Items to reverse-code first (``x -> low + high - x``); for the fluency scale,
        :data:`~stratexplain.study.FLUENCY_REVERSED`.
    likert_range : (int, int)
        The lowest and highest answer, used for reverse-coding.
    ci : float
        Confidence level of the interval, in (0, 1).

    Returns
    -------
    pandas.DataFrame
        One row: ``n`` (respondents), ``k`` (items), ``alpha``, ``ci_low``, ``ci_high``,
        ``ci_level``.

    Notes
    -----
    With item variances :math:`s_i^2` and the variance :math:`s_X^2` of the sum score,

    .. math:: \\alpha = \\frac{k}{k - 1} \\left(1 - \\frac{\\sum_i s_i^2}{s_X^2}\\right).

    The interval is Feldt's (1965), from :math:`(1 - \\alpha)/(1 - \\hat\\alpha) \\sim F(n - 1, (n - 1)(k - 1))`:
    :math:`1 - (1 - \\hat\\alpha) F_{1 - \\gamma/2}` to :math:`1 - (1 - \\hat\\alpha) F_{\\gamma/2}`
    for :math:`\\gamma = 1 - ci`, the interval pingouin reports (pingouin rounds it to 3 digits,
    so it is computed here unrounded). Alpha itself comes from ``pingouin.cronbach_alpha``.

    Raises
    ------
    ValueError
        On bad arguments; :class:`~stratexplain.study.DegenerateDataError` when the sum score
        does not vary (relative to its scale), e.g. every answer the same, where alpha is 0/0.

    Examples
    --------
    >>> items = pd.DataFrame({"a": [1, 2, 3, 4, 5], "b": [2, 2, 3, 5, 5], "c": [5, 4, 3, 2, 2]})
    >>> cronbach_alpha(items, reverse=["c"], likert_range=(1, 5))[["n", "k", "alpha"]].round(3)
       n  k  alpha
    0  5  3  0.979
    """
    import pingouin as pg

    check_data(items)
    if items.shape[1] < 2:
        raise ValueError(f"items: got {items.shape[1]} column(s); expected at least 2 items")
    for column in items.columns:
        if not pd.api.types.is_numeric_dtype(items[column]):
            raise ValueError(
                f"items: got column {column!r} of type {items[column].dtype}; expected numeric items"
            )
    if not 0 < ci < 1:
        raise ValueError(f"ci: got {ci!r}; expected a confidence level in (0, 1)")
    for column in reverse:
        check_column(items, column, "reverse")
    coded = reverse_code(items.astype(float), list(reverse), likert_range).dropna()
    n, k = coded.shape
    if n < 2:
        raise ValueError(f"items: got {n} complete respondent(s); expected at least 2")
    total = coded.sum(axis=1).to_numpy()
    if float(np.ptp(total)) <= RELATIVE_TOLERANCE * float(np.max(np.abs(total))):
        raise DegenerateDataError(
            f"items: the sum score of the {k} items is {total[0]:.6g} for all {n} respondents; "
            "expected answers that vary (alpha is undefined without variance)"
        )
    alpha, _ = pg.cronbach_alpha(data=coded, ci=ci)
    df1, df2 = n - 1, (n - 1) * (k - 1)
    low = 1 - (1 - alpha) * stats.f.isf((1 - ci) / 2, df1, df2)
    high = 1 - (1 - alpha) * stats.f.isf(1 - (1 - ci) / 2, df1, df2)
    return pd.DataFrame([{"n": n, "k": k, "alpha": float(alpha), "ci_low": float(low),
                          "ci_high": float(high), "ci_level": ci}])  # fmt: skip


def fluency_reliability(
    data: pd.DataFrame,
    items: Sequence[str] = FLUENCY_COLUMNS,
    reverse: Sequence[str] = FLUENCY_REVERSED,
    by: str = "task",
    likert_range: tuple[int, int] = LIKERT_RANGE,
    ci: float = 0.95,
) -> pd.DataFrame:
    """Cronbach's alpha of the fluency scale in each task (after reverse-coding).

    Parameters
    ----------
    data : pandas.DataFrame
        Study data (one row per participant and task) holding the item columns.
    items, reverse : sequence of str
        The item columns and the negatively worded ones among them.
    by : str
        The column to split by (``"task"``).
    likert_range, ci
        As in :func:`cronbach_alpha`.

    Returns
    -------
    pandas.DataFrame
        One row per level of ``by``: ``by``, then the columns of :func:`cronbach_alpha`, then
        ``note``: empty, or why alpha is NaN in that row (e.g. answers without variance).

    Examples
    --------
    >>> from stratexplain.study import synthetic_study_data
    >>> rel = fluency_reliability(synthetic_study_data(seed=0))
    >>> rel["task"].tolist(), bool((rel["alpha"] > 0.8).all())
    (['maze', 'socialnav'], True)
    """
    check_data(data)
    check_column(data, by, "by")
    for item in items:
        check_column(data, item, "items")
    order = [t for t in TASKS if t in set(data[by])] if by == "task" else sorted(data[by].unique())
    frames = []
    for level in order:
        part = data.loc[data[by] == level, list(items)]
        try:
            frame = cronbach_alpha(part, reverse=reverse, likert_range=likert_range, ci=ci)
            frame["note"] = ""
        except DegenerateDataError as err:
            complete = part.dropna()
            frame = pd.DataFrame([{"n": len(complete), "k": len(items), "alpha": np.nan,
                                   "ci_low": np.nan, "ci_high": np.nan, "ci_level": ci,
                                   "note": str(err)}])  # fmt: skip
        frame.insert(0, by, level)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)
