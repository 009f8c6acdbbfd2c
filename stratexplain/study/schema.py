"""The schema of user-study data (paper Sec. VIII): one row per participant and task.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.style import CONDITION_ORDER

__all__ = [
    "CONDITIONS",
    "EXPLAINED_CONDITIONS",
    "FLUENCY_COLUMNS",
    "FLUENCY_ITEMS",
    "FLUENCY_REVERSED",
    "ID_COLUMNS",
    "LIKERT_RANGE",
    "MEASURES",
    "STUDY_DESIGN",
    "SYNTHETIC_COLUMN",
    "TASKS",
    "fluency_score",
    "load_study_data",
    "measure_conditions",
    "reverse_code",
    "study_design",
    "study_schema",
    "validate_study_data",
]

TASKS: tuple[str, ...] = ("maze", "socialnav")
CONDITIONS: tuple[str, ...] = tuple(CONDITION_ORDER)
EXPLAINED_CONDITIONS: tuple[str, ...] = tuple(c for c in CONDITIONS if c != "no_explanation")
ID_COLUMNS: tuple[str, ...] = ("participant", "task", "condition")
LIKERT_RANGE: tuple[int, int] = (1, 7)

#: The measures in the paper's order: (study part, unit, conditions analysed, description).
MEASURES: dict[str, dict[str, str]] = {
    "task_duration_first_game": {
        "part": "P1", "unit": "s", "conditions": "all4", "hypothesis": "H1",
        "label": "Task duration, first game (s)",
        "description": "time the team took to finish the first (zero-shot) game",
    },
    "subjective_fluency": {
        "part": "P1", "unit": "Likert 1-7", "conditions": "all4", "hypothesis": "H1",
        "label": "Subjective fluency (1-7)",
        "description": "mean of the seven fluency items after reverse-coding",
    },
    "strategy_adherence": {
        "part": "P2", "unit": "games", "conditions": "explained3", "hypothesis": "H2",
        "label": "Strategy adherence (games)",
        "description": "games in which the human followed the robot's suggested strategy",
    },
    "strategies_explored": {
        "part": "P2", "unit": "strategies", "conditions": "all4", "hypothesis": "H3",
        "label": "Strategies explored",
        "description": "unique strategies the team played before the new-partner game",
    },
    "new_partner_duration": {
        "part": "P3", "unit": "s", "conditions": "all4", "hypothesis": "H4",
        "label": "Task duration, new partner (s)",
        "description": "time to finish the game with a new partner playing a random strategy",
    },
}  # fmt: skip

#: The seven fluency items (Hoffman 2019, IEEE THMS), the column holding each answer.
FLUENCY_ITEMS: dict[str, str] = {
    "fluency_1": "The human-robot team worked fluently together.",
    "fluency_2": "The robot contributed to the fluency of the interaction.",
    "fluency_3": "The human-robot team improved over time.",
    "fluency_4": "I had to carry the weight to make the human-robot team better.",
    "fluency_5": "I trusted the robot to do the right thing at the right time.",
    "fluency_6": "The robot does not understand what I am trying to accomplish.",
    "fluency_7": "The robot and I are working towards mutually agreed upon goals.",
}
FLUENCY_COLUMNS: tuple[str, ...] = tuple(FLUENCY_ITEMS)
#: The negatively worded items, reverse-coded before scoring.
FLUENCY_REVERSED: tuple[str, ...] = ("fluency_4", "fluency_6")

#: Participants per task and condition after exclusions (paper Sec. VIII, "Participants").
STUDY_DESIGN: dict[str, dict[str, int]] = {
    "maze": {"landmark_images": 14, "landmark_videos": 11, "videos": 10, "no_explanation": 8},
    "socialnav": {"landmark_images": 13, "landmark_videos": 11, "videos": 12, "no_explanation": 7},
}

_MEASURED = tuple(m for m in MEASURES if m != "subjective_fluency")

SYNTHETIC_COLUMN = "synthetic"
"""The column that marks synthetic data: ``True`` on every row (written by the generator)."""
_TRUE, _FALSE = ("true", "1", "1.0", "yes"), ("false", "0", "0.0", "no")


def _fail(name: str, value: Any, expected: str) -> ValueError:
    return ValueError(f"{name}: got {value!r}; expected {expected}")


def measure_conditions(measure: str) -> tuple[str, ...]:
    """The explanation conditions a measure is analysed over (adherence: the three explained ones).

    Examples
    --------
    >>> measure_conditions("strategy_adherence")
    ('landmark_images', 'landmark_videos', 'videos')
    """
    if measure not in MEASURES:
        raise _fail("measure", measure, f"one of {list(MEASURES)}")
    return EXPLAINED_CONDITIONS if MEASURES[measure]["conditions"] == "explained3" else CONDITIONS


def study_design() -> pd.DataFrame:
    """Participants per task and condition after exclusions, as a tidy table.

    Returns
    -------
    pandas.DataFrame
        Columns ``task``, ``condition``, ``participants_after_exclusion``.

    Examples
    --------
    >>> study_design().groupby("task")["participants_after_exclusion"].sum().tolist()
    [43, 43]
    """
    rows = [
        {"task": t, "condition": c, "participants_after_exclusion": n}
        for t, sizes in STUDY_DESIGN.items()
        for c, n in sizes.items()
    ]
    return pd.DataFrame(rows)


def study_schema() -> pd.DataFrame:
    """The columns of study data: name, type, whether required, allowed values, part, meaning.

    Returns
    -------
    pandas.DataFrame
        Columns ``column``, ``dtype``, ``required``, ``allowed``, ``part``, ``description``.

    Examples
    --------
    >>> schema = study_schema()
    >>> schema.loc[schema["column"] == "condition", "allowed"].item()
    'landmark_images, landmark_videos, videos, no_explanation'
    """
    lo, hi = LIKERT_RANGE
    rows = [
        ("participant", "str", True, "any non-empty id", "", "participant identifier"),
        ("task", "str", True, ", ".join(TASKS), "", "the collaborative task"),
        ("condition", "str", True, ", ".join(CONDITIONS), "", "explanation condition"),
    ]
    for name, spec in MEASURES.items():
        if name == "subjective_fluency":
            continue
        rows.append((name, "float", True, ">= 0 or empty", spec["part"], spec["description"]))
    for name, text in FLUENCY_ITEMS.items():
        reverse = " (negatively worded: reverse-coded)" if name in FLUENCY_REVERSED else ""
        rows.append((name, "int", True, f"{lo}..{hi} or empty", "P1", text + reverse))
    rows.append(
        ("subjective_fluency", "float", False, f"{lo}..{hi} or empty", "P1",
         MEASURES["subjective_fluency"]["description"] + "; computed when absent")
    )  # fmt: skip
    rows.append(
        (SYNTHETIC_COLUMN, "bool", False, "True or False, the same on every row", "",
         "marks data drawn by synthetic_study_data; absent or False for study data")
    )  # fmt: skip
    return pd.DataFrame(
        rows, columns=["column", "dtype", "required", "allowed", "part", "description"]
    )


def _plain(value: Any) -> Any:
    """A cell value as people write it: 30, not np.float64(30.0)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value if not isinstance(value, str) else repr(value)


def reverse_code(
    items: pd.DataFrame, columns: Sequence[str], likert_range: tuple[int, int] = LIKERT_RANGE
) -> pd.DataFrame:
    """Reverse-code Likert items: ``x -> low + high - x`` for each of ``columns``.

    Parameters
    ----------
    items : pandas.DataFrame
        One column per item.
    columns : sequence of str
        The negatively worded items to reverse.
    likert_range : (int, int)
        The lowest and highest answer.

    Returns
    -------
    pandas.DataFrame
        A copy of ``items`` with ``columns`` reversed.

    Examples
    --------
    >>> reverse_code(pd.DataFrame({"a": [1, 7], "b": [2, 6]}), ["b"])["b"].tolist()
    [6, 2]
    """
    lo, hi = likert_range
    missing = [c for c in columns if c not in items.columns]
    if missing:
        raise _fail("columns", missing, "columns of items")
    out = items.copy()
    for c in columns:
        values = pd.to_numeric(out[c], errors="coerce")
        bad = values.notna() & ((values < lo) | (values > hi)) | (values.isna() & out[c].notna())
        if bad.any():
            row = bad.idxmax()
            raise _fail(
                f"items: row {row}, column {c!r}",
                _plain(items.loc[row, c]),
                f"a Likert answer in {lo}..{hi}",
            )
        out[c] = lo + hi - values
    return out


def fluency_score(
    data: pd.DataFrame,
    items: Sequence[str] = FLUENCY_COLUMNS,
    reverse: Sequence[str] = FLUENCY_REVERSED,
    likert_range: tuple[int, int] = LIKERT_RANGE,
) -> pd.Series:
    """The subjective-fluency score: the mean of the answered items after reverse-coding.

    Examples
    --------
    >>> row = pd.DataFrame([{f"fluency_{i}": 6 for i in range(1, 8)}])
    >>> float(fluency_score(row).iloc[0])  # items 4 and 6 reversed: (5 * 6 + 2 * 2) / 7
    4.857142857142857
    """
    coded = reverse_code(data[list(items)].astype(float), reverse, likert_range)
    return coded.mean(axis=1, skipna=True).rename("subjective_fluency")


def validate_study_data(
    data: pd.DataFrame, likert_range: tuple[int, int] = LIKERT_RANGE
) -> pd.DataFrame:
    """Check study data against the schema and return a clean copy.

    Parameters
    ----------
    data : pandas.DataFrame
        Study data in the schema of :func:`study_schema` (extra columns are kept).
    likert_range : (int, int)
        The lowest and highest Likert answer.

    Returns
    -------
    pandas.DataFrame
        A copy with measures and items as floats, ``subjective_fluency`` added when absent, and the
        ``attrs`` of ``data`` kept. When ``data`` has the ``synthetic`` column, it is read as
        booleans and sets ``attrs["synthetic"]``.

    Raises
    ------
    ValueError
        On a missing column, an unknown task or condition, an empty participant, a value that is
        not a number, a negative measure, a Likert answer outside ``likert_range`` or not whole, a
        participant listed twice for one task, or a ``synthetic`` column that is not the same
        boolean on every row. The message names the row (the index label of ``data``) and the
        column.

    Examples
    --------
    >>> from stratexplain.study import synthetic_study_data
    >>> clean = validate_study_data(synthetic_study_data(seed=0))
    >>> clean.shape[0]
    86
    >>> bad = clean.copy(); bad.loc[3, "condition"] = "slides"
    >>> validate_study_data(bad)
    Traceback (most recent call last):
    ...
    ValueError: data: row 3, column 'condition': got 'slides'; expected one of ['landmark_images', 'landmark_videos', 'videos', 'no_explanation']
    """
    if not isinstance(data, pd.DataFrame):
        raise _fail("data", type(data).__name__, "a pandas DataFrame in the study schema")
    required = [*ID_COLUMNS, *_MEASURED, *FLUENCY_COLUMNS]
    missing = [c for c in required if c not in data.columns]
    if missing:
        raise ValueError(
            f"data: missing column(s) {missing}; expected the columns {required} (see study_schema())"
        )
    lo, hi = likert_range
    out = data.copy()
    out.attrs = dict(data.attrs)

    def row_error(row: Any, column: str, value: Any, expected: str) -> ValueError:
        if isinstance(value, np.generic):
            value = value.item()
        return ValueError(f"data: row {row}, column {column!r}: got {value!r}; expected {expected}")

    for column, allowed in (("task", TASKS), ("condition", CONDITIONS)):
        for row, value in out[column].items():
            if value not in allowed:
                raise row_error(row, column, value, f"one of {list(allowed)}")
    for row, value in out["participant"].items():
        if pd.isna(value) or str(value).strip() == "":
            raise row_error(row, "participant", value, "a non-empty participant id")
    out["participant"] = out["participant"].astype(str)

    numeric = [*_MEASURED, *FLUENCY_COLUMNS]
    if "subjective_fluency" in out.columns:
        numeric.append("subjective_fluency")
    for column in numeric:
        values = pd.to_numeric(out[column], errors="coerce")
        bad = values.isna() & out[column].notna()
        if bad.any():
            pos = int(np.argmax(bad.to_numpy()))
            raise row_error(
                out.index[pos], column, out[column].iloc[pos], "a number or an empty cell"
            )
        values = values.astype(float)
        infinite = ~np.isfinite(values) & values.notna()
        if infinite.any():
            pos = int(np.argmax(infinite.to_numpy()))
            raise row_error(
                out.index[pos], column, values.iloc[pos], "a finite number or an empty cell"
            )
        if column in FLUENCY_COLUMNS or column == "subjective_fluency":
            outside = (values < lo) | (values > hi)
            if outside.any():
                pos = int(np.argmax(outside.to_numpy()))
                raise row_error(
                    out.index[pos], column, values.iloc[pos], f"a Likert answer in {lo}..{hi}"
                )
            if column in FLUENCY_COLUMNS:
                fractional = values.notna() & (values != np.round(values))
                if fractional.any():
                    pos = int(np.argmax(fractional.to_numpy()))
                    raise row_error(
                        out.index[pos],
                        column,
                        values.iloc[pos],
                        f"a whole Likert answer in {lo}..{hi}",
                    )
        elif (values < 0).any():
            pos = int(np.argmax((values < 0).to_numpy()))
            raise row_error(
                out.index[pos], column, values.iloc[pos], "a non-negative number or an empty cell"
            )
        out[column] = values

    duplicated = out.duplicated(["participant", "task"], keep="first")
    if duplicated.any():
        pos = int(np.argmax(duplicated.to_numpy()))
        raise row_error(
            out.index[pos], "participant", out["participant"].iloc[pos],
            f"one row per participant and task (listed twice for task {out['task'].iloc[pos]!r})",
        )  # fmt: skip
    if "subjective_fluency" not in out.columns:
        out["subjective_fluency"] = fluency_score(out, likert_range=likert_range)
    if SYNTHETIC_COLUMN in out.columns:
        flags = []
        for row, value in out[SYNTHETIC_COLUMN].items():
            flag = _flag(value)
            if flag is None:
                raise row_error(row, SYNTHETIC_COLUMN, value, "True or False")
            flags.append(flag)
        if len(set(flags)) > 1:
            pos = flags.index(not flags[0])
            raise row_error(
                out.index[pos], SYNTHETIC_COLUMN, flags[pos],
                f"{flags[0]}, as on the first row (synthetic or not, all rows alike)",
            )  # fmt: skip
        out[SYNTHETIC_COLUMN] = np.array(flags, dtype=bool)
        out.attrs["synthetic"] = bool(flags[0]) if flags else False
    return out


def _flag(value: Any) -> bool | None:
    """A cell of the ``synthetic`` column as a bool (None when it is not one)."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | float | np.integer | np.floating) and value in (0, 1):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in (*_TRUE, *_FALSE):
        return value.strip().lower() in _TRUE
    return None


def load_study_data(
    path: str | os.PathLike, likert_range: tuple[int, int] = LIKERT_RANGE
) -> pd.DataFrame:
    """Read study data from a CSV file in the schema and validate it.

    Rows are indexed from 0 (the first data row after the header), so a validation error's row
    ``i`` is line ``i + 2`` of the file. Whether the data is synthetic is read from the file's
    content, never its name: ``attrs["synthetic"]`` is the value of its ``synthetic`` column
    (written by :func:`~stratexplain.study.synthetic_study_data`), False without one.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from stratexplain.study import synthetic_study_data
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> synthetic_study_data(seed=1).to_csv(folder / "drawn.csv", index=False)
    >>> data = load_study_data(folder / "drawn.csv")
    >>> len(data), data.attrs["synthetic"]
    (86, True)
    >>> data.drop(columns="synthetic").to_csv(folder / "synthetic_named.csv", index=False)
    >>> load_study_data(folder / "synthetic_named.csv").attrs["synthetic"]
    False
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise _fail("path", path, "an existing CSV file of study data")
    frame = pd.read_csv(path, dtype={"participant": str, "task": str, "condition": str})
    frame.attrs["synthetic"] = False
    return validate_study_data(frame, likert_range=likert_range)
