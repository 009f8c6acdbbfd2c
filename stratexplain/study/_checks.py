"""Argument checks shared by the study statistics (messages: "name: got X; expected Y").

Paper: Sec. VIII.
Guide: docs/reliability.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from stratexplain.style import CONDITION_ORDER


def check_data(data: Any) -> pd.DataFrame:
    if not isinstance(data, pd.DataFrame):
        raise ValueError(
            f"data: got {type(data).__name__}; expected a pandas DataFrame in long format"
        )
    return data


def check_column(data: pd.DataFrame, column: Any, name: str) -> str:
    if not isinstance(column, str) or column not in data.columns:
        raise ValueError(
            f"{name}: got {column!r}; expected a column of data ({list(data.columns)})"
        )
    return column


def check_numeric(data: pd.DataFrame, column: Any, name: str) -> str:
    check_column(data, column, name)
    if not pd.api.types.is_numeric_dtype(data[column]) or pd.api.types.is_bool_dtype(data[column]):
        raise ValueError(f"{name}: got {column!r}; expected a numeric column of data")
    return column


def levels(values: pd.Series) -> list[Any]:
    """The observed levels of a factor in a stable order.

    Categories of a categorical in their order; the explanation conditions in the paper's order;
    anything else sorted.
    """
    present = pd.unique(values.dropna())
    if isinstance(values.dtype, pd.CategoricalDtype):
        return [c for c in values.cat.categories if c in set(present)]
    if all(v in CONDITION_ORDER for v in present):
        return [c for c in CONDITION_ORDER if c in set(present)]
    return sorted(present, key=lambda v: (str(type(v)), v))


def grouped(data: pd.DataFrame, dv: str, between: str) -> tuple[list[Any], list[np.ndarray]]:
    """Check ``data``/``dv``/``between`` and return the levels and each level's finite values."""
    check_data(data)
    check_numeric(data, dv, "dv")
    check_column(data, between, "between")
    frame = data[[dv, between]].dropna()
    names = levels(frame[between])
    groups = [frame.loc[frame[between] == g, dv].to_numpy(dtype=float) for g in names]
    if len(names) < 2:
        raise ValueError(
            f"between: got {between!r} with {len(names)} level(s) holding data; expected at least 2"
        )
    n = sum(len(g) for g in groups)
    if n - len(names) < 1:
        raise ValueError(
            f"data: got {n} observations in {len(names)} groups; expected more observations than groups"
        )
    return names, groups


RELATIVE_TOLERANCE = 1e-9
"""Spreads below this fraction of a measure's scale (its largest absolute value) count as none."""


class DegenerateDataError(ValueError):
    """Data on which a test statistic is undefined: no variance, or a condition without data.

    A ``ValueError``, so callers that catch those keep working; :func:`analyse_measures` catches
    this one alone and records NaN with the reason.
    """


def check_levels(
    names: list[Any], groups: list[np.ndarray], expected: Any, dv: str, between: str
) -> tuple[list[Any], list[np.ndarray]]:
    """The groups of the ``expected`` levels, in their order; a level without data is an error.

    ``expected`` None keeps the observed levels. Observed levels outside ``expected`` are a
    ``ValueError`` too (a misspelt condition is not left out silently).
    """
    if expected is None:
        return names, groups
    if isinstance(expected, str) or not hasattr(expected, "__iter__"):
        raise ValueError(f"levels: got {expected!r}; expected a list of the levels of {between!r}")
    expected = list(expected)
    extra = [n for n in names if n not in expected]
    if extra:
        raise ValueError(
            f"{between}: got the level(s) {extra} in data; expected only the levels {expected}"
        )
    missing = [level for level in expected if level not in names]
    if missing:
        raise DegenerateDataError(
            f"measure {dv!r}: no data in the level(s) {missing} of {between!r}; expected values "
            f"in every one of {expected}"
        )
    by_name = dict(zip(names, groups, strict=True))
    return expected, [by_name[level] for level in expected]


def check_variance(groups: list[np.ndarray], dv: str, between: str) -> None:
    """Raise :class:`DegenerateDataError` when the F test and the t tests have no error to use.

    The measure has no spread at all, or none within any level of ``between``; "none" is a
    spread (max - min) of at most :data:`RELATIVE_TOLERANCE` times the measure's scale, so a
    constant 0.1 (whose sums of squares are rounding noise, not zero) counts as constant.
    """
    values = np.concatenate(groups)
    scale = float(np.max(np.abs(values)))
    tolerance = RELATIVE_TOLERANCE * scale
    if float(np.ptp(values)) <= tolerance:
        raise DegenerateDataError(
            f"measure {dv!r}: every value is {values[0]:.6g}; expected a measure that varies "
            "(an ANOVA on a constant has no F)"
        )
    if all(len(g) < 2 or float(np.ptp(g)) <= tolerance for g in groups):
        raise DegenerateDataError(
            f"measure {dv!r}: no variance within any level of {between!r} (each level's values "
            "are equal); expected variation within levels to test against (F would be infinite)"
        )
