"""Argument checks shared by the study statistics (messages: "name: got X; expected Y")."""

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
