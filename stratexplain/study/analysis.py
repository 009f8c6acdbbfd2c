"""The paper's whole procedure (Sec. VIII) over every measure of both tasks.

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.study._checks import DegenerateDataError, check_column, check_data
from stratexplain.study.outliers import outlier_table, remove_outliers_iqr
from stratexplain.study.parametric import one_way_anova
from stratexplain.study.posthoc import posthoc_bonferroni
from stratexplain.study.schema import CONDITIONS, MEASURES, TASKS, measure_conditions

__all__ = ["analyse_measures", "clean_measures", "compare_with_reported", "posthoc_measures"]


def _selection(name: str, value: Any, allowed: Sequence[str]) -> list[str]:
    """``value`` (None, one name or several) as a list of names from ``allowed``."""
    if value is None:
        return list(allowed)
    items = [value] if isinstance(value, str) else list(value)
    if not items:
        raise ValueError(f"{name}: got []; expected one or more of {list(allowed)}")
    for item in items:
        if item not in allowed:
            raise ValueError(f"{name}: got {item!r}; expected among {list(allowed)}")
    return items


def _check_values(data: pd.DataFrame, column: str, allowed: Sequence[str]) -> None:
    """Every cell of ``column`` is one of ``allowed`` (the first that is not is named)."""
    known = set(allowed)
    for row, value in data[column].items():
        if not isinstance(value, str) or value not in known:
            if isinstance(value, np.generic):
                value = value.item()
            raise ValueError(
                f"data: row {row}, column {column!r}: got {value!r}; expected one of {list(allowed)}"
            )


def _check_selection(
    data: pd.DataFrame,
    measures: str | Sequence[str] | None,
    tasks: str | Sequence[str] | None,
    between: str,
) -> tuple[list[str], list[str]]:
    """Check data and the selection against the schema before any row is left out."""
    check_data(data)
    check_column(data, between, "between")
    check_column(data, "task", "data")
    if len(data) == 0:
        raise ValueError("data: got an empty table; expected one row per participant and task")
    _check_values(data, "task", TASKS)
    _check_values(data, between, CONDITIONS)
    measures = _selection("measures", measures, list(MEASURES))
    for m in measures:
        check_column(data, m, "measures")
        values = pd.to_numeric(data[m], errors="coerce")
        bad = values.isna() & data[m].notna()
        if bad.any() or pd.api.types.is_bool_dtype(data[m]):
            row = bad.idxmax() if bad.any() else data.index[0]
            value = data.loc[row, m]
            value = value.item() if isinstance(value, np.generic) else value
            raise ValueError(
                f"data: row {row}, column {m!r}: got {value!r}; expected a number or an empty cell"
            )
    present = [t for t in TASKS if t in set(data["task"])]
    tasks = present if tasks is None else _selection("tasks", tasks, list(TASKS))
    for t in tasks:
        if t not in present:
            raise ValueError(f"tasks: got {t!r}; expected among the tasks in data {present}")
    return measures, tasks


@contextlib.contextmanager
def _about(task: str, measure: str) -> Iterator[None]:
    """Name the task and measure in a ValueError raised by one analysis."""
    try:
        yield
    except ValueError as err:
        raise ValueError(f"task {task!r}, measure {measure!r}: {err}") from None


def _steps(
    data: pd.DataFrame,
    measures: str | Sequence[str] | None,
    tasks: str | Sequence[str] | None,
    between: str,
    outliers: bool,
    k: float,
) -> Iterator[tuple[str, str, pd.DataFrame, pd.DataFrame]]:
    """(task, measure, cleaned long data, outlier table) for each analysis."""
    measures, tasks = _check_selection(data, measures, tasks, between)
    for task in tasks:
        for measure in measures:
            conditions = measure_conditions(measure)
            part = data.loc[(data["task"] == task) & data[between].isin(conditions)]
            part = part.assign(**{measure: pd.to_numeric(part[measure], errors="coerce")})
            part = part.loc[part[measure].notna()]
            with _about(task, measure):
                if part.empty:
                    raise ValueError(
                        f"data: got no values in the conditions {list(conditions)}; expected "
                        "values in at least two of them"
                    )
                fences = outlier_table(part, measure, by=between, k=k)
                cleaned = remove_outliers_iqr(part, measure, by=between, k=k) if outliers else part
            if not outliers:
                fences["n_outliers"] = 0
            yield task, measure, cleaned, fences


def clean_measures(
    data: pd.DataFrame,
    measures: str | Sequence[str] | None = None,
    tasks: str | Sequence[str] | None = None,
    between: str = "condition",
    outliers: bool = True,
    k: float = 1.5,
) -> pd.DataFrame:
    """The observations each analysis uses, in long format.

    Returns
    -------
    pandas.DataFrame
        Columns ``participant``, ``task``, ``measure``, ``between`` and ``value``: for each task and
        measure, the non-missing values of the analysed conditions that survive the outlier rule.

    Examples
    --------
    >>> from stratexplain.study import synthetic_study_data
    >>> long = clean_measures(synthetic_study_data(seed=0), measures="strategy_adherence", tasks="maze")
    >>> sorted(long["condition"].unique())
    ['landmark_images', 'landmark_videos', 'videos']
    """
    frames = []
    for task, measure, cleaned, _ in _steps(data, measures, tasks, between, outliers, k):
        frames.append(pd.DataFrame({
            "participant": cleaned["participant"].to_numpy() if "participant" in cleaned else range(len(cleaned)),
            "task": task, "measure": measure, between: cleaned[between].to_numpy(),
            "value": cleaned[measure].to_numpy(dtype=float),
        }))  # fmt: skip
    return pd.concat(frames, ignore_index=True)


def _claims(post: pd.DataFrame, threshold: float = 0.05) -> str:
    parts = []
    for r in post.loc[post["p_bonf"] < threshold].itertuples(index=False):
        relation = "<" if r.diff < 0 else ">"
        value = "<0.01" if r.p_bonf < 0.01 else f"={r.p_bonf:.2f}"
        parts.append(f"{r.A}{relation}{r.B} p_bonf{value}")
    return "; ".join(parts)


def analyse_measures(
    data: pd.DataFrame,
    measures: str | Sequence[str] | None = None,
    tasks: str | Sequence[str] | None = None,
    between: str = "condition",
    outliers: bool = True,
    k: float = 1.5,
) -> pd.DataFrame:
    """Outlier removal, one-way ANOVA and eta squared for every measure of every task.

    Parameters
    ----------
    data : pandas.DataFrame
        Study data in the schema (:func:`~stratexplain.study.validate_study_data`).
    measures : str or list of str, optional
        Measures to analyse; all five (:data:`~stratexplain.study.MEASURES`) by default.
    tasks : str or list of str, optional
        Tasks to analyse; every task in ``data`` by default.
    between : str
        The factor (``"condition"``).
    outliers : bool
        Drop IQR outliers per condition first (the paper's procedure).
    k : float
        The IQR fence multiplier.

    Returns
    -------
    pandas.DataFrame
        One row per task and measure: ``task``, ``measure``, ``hypothesis``, ``conditions``
        (``all4`` or ``explained3``), ``n_outliers``, the columns of
        :func:`~stratexplain.study.one_way_anova` (``df1``, ``df2``, ``F``, ``p``, ``eta2``, ``N``,
        ``n_<condition>``, ...), ``min_p_bonf``, ``posthoc_significant`` (the pairs with
        p_bonf < 0.05, worded like the paper's claims in ``reported_statistics.csv``) and
        ``note``: empty, or why the row's statistics are NaN. A measure without variance (or
        none within any condition, relative to its scale) or a condition without data after the
        outliers are dropped gives NaN statistics and the reason there; the other measures go
        on. NaN is never significant.

    Raises
    ------
    ValueError
        Before any row is left out: on a task or condition in ``data`` that the schema does not
        know (naming the row and listing the allowed values), on an unknown or empty selection of
        ``measures`` or ``tasks`` (listing the allowed ones), or on a measure cell that is not a
        number. An analysis that cannot run (e.g. one condition left) names its task and measure.

    See Also
    --------
    posthoc_measures : the post hoc tables of the same analyses.

    Examples
    --------
    >>> from stratexplain.study import synthetic_study_data
    >>> results = analyse_measures(synthetic_study_data(seed=0))
    >>> results.shape[0], results.loc[results["measure"] == "strategy_adherence", "df1"].tolist()
    (10, [2, 2])
    """
    rows = []
    for task, measure, cleaned, fences in _steps(data, measures, tasks, between, outliers, k):
        conditions = list(measure_conditions(measure))
        note = ""
        with _about(task, measure):
            try:
                aov = one_way_anova(cleaned, measure, between, levels=conditions).iloc[0].to_dict()
                post = posthoc_bonferroni(cleaned, measure, between, levels=conditions)
                min_p_bonf, claims = float(post["p_bonf"].min()), _claims(post)
            except DegenerateDataError as err:
                aov, note = _undefined(cleaned, between, conditions), str(err)
                min_p_bonf, claims = np.nan, ""
        spec = MEASURES[measure]
        rows.append({
            "task": task, "measure": measure, "hypothesis": spec["hypothesis"],
            "conditions": spec["conditions"], "n_outliers": int(fences["n_outliers"].sum()),
            **{key: value for key, value in aov.items() if key != "Source"},
            "min_p_bonf": min_p_bonf, "posthoc_significant": claims, "note": note,
        })  # fmt: skip
    return pd.DataFrame(rows)


_STATISTICS = ("SS_between", "SS_within", "SS_total", "MS_between", "MS_within", "F", "p", "eta2")


def _undefined(cleaned: pd.DataFrame, between: str, conditions: list[str]) -> dict[str, Any]:
    """An ANOVA row of NaN statistics with the design's degrees of freedom and the counts."""
    counts = cleaned[between].value_counts()
    n, k = len(cleaned), len(conditions)
    return {
        **dict.fromkeys(_STATISTICS, np.nan), "df1": k - 1, "df2": n - k, "N": n, "k": k,
        **{f"n_{c}": int(counts.get(c, 0)) for c in conditions},
    }  # fmt: skip


def _undefined_pairs(cleaned: pd.DataFrame, measure: str, between: str, conditions: list[str]):
    """Post hoc rows of NaN statistics (counts and means kept) for a degenerate analysis."""
    import itertools

    rows = []
    for a, b in itertools.combinations(conditions, 2):
        va = cleaned.loc[cleaned[between] == a, measure].to_numpy(dtype=float)
        vb = cleaned.loc[cleaned[between] == b, measure].to_numpy(dtype=float)
        mean_a = float(va.mean()) if len(va) else np.nan
        mean_b = float(vb.mean()) if len(vb) else np.nan
        rows.append({
            "A": a, "B": b, "n_A": len(va), "n_B": len(vb), "mean_A": mean_a, "mean_B": mean_b,
            "diff": mean_a - mean_b, "se": np.nan, "t": np.nan, "df": len(cleaned) - len(conditions),
            "p_unc": np.nan, "p_bonf": np.nan, "cohen_d": np.nan,
        })  # fmt: skip
    return pd.DataFrame(rows)


def posthoc_measures(
    data: pd.DataFrame,
    measures: str | Sequence[str] | None = None,
    tasks: str | Sequence[str] | None = None,
    between: str = "condition",
    outliers: bool = True,
    k: float = 1.5,
) -> pd.DataFrame:
    """The pooled-error Bonferroni post hoc of every analysis of :func:`analyse_measures`.

    Returns
    -------
    pandas.DataFrame
        ``task``, ``measure``, then the columns of :func:`~stratexplain.study.posthoc_bonferroni`,
        then ``note`` (empty, or why the analysis's t, p and d are NaN, as in
        :func:`analyse_measures`).

    Examples
    --------
    >>> from stratexplain.study import synthetic_study_data
    >>> post = posthoc_measures(synthetic_study_data(seed=0), tasks="maze")
    >>> post.groupby("measure", sort=False).size().tolist()
    [6, 6, 3, 6, 6]
    """
    frames = []
    for task, measure, cleaned, _ in _steps(data, measures, tasks, between, outliers, k):
        conditions = list(measure_conditions(measure))
        with _about(task, measure):
            try:
                post = posthoc_bonferroni(cleaned, measure, between, levels=conditions)
                post["note"] = ""
            except DegenerateDataError as err:
                post = _undefined_pairs(cleaned, measure, between, conditions)
                post["note"] = str(err)
        post.insert(0, "measure", measure)
        post.insert(0, "task", task)
        frames.append(post)
    return pd.concat(frames, ignore_index=True)


def compare_with_reported(results: pd.DataFrame, reported: pd.DataFrame) -> pd.DataFrame:
    """Put recomputed ANOVAs beside the reported ones, row by row.

    Parameters
    ----------
    results : pandas.DataFrame
        From :func:`analyse_measures`.
    reported : pandas.DataFrame
        From :func:`~stratexplain.study.load_reported_statistics`.

    Returns
    -------
    pandas.DataFrame
        ``task``, ``measure``, ``df1``/``df2``/``F``/``p``/``eta2`` recomputed, the reported
        ``df1_reported``, ``df2_reported``, ``F_reported``, ``p_reported`` (exact or bound),
        ``eta2_reported``, the post hoc claims of both, ``same_df`` and ``same_significance``
        (both below or both above 0.05).

    Examples
    --------
    >>> import io
    >>> from stratexplain.study import load_reported_statistics, synthetic_study_data
    >>> text = "task,measure,hypothesis,conditions,df1,df2,F,p_reported,p_bound,eta2_reported,posthoc_reported\\n"
    >>> text += "maze,subjective_fluency,H1,all4,3,38,2.06,0.122,,0.14,\\n"
    >>> rep = load_reported_statistics(io.StringIO(text))
    >>> table = compare_with_reported(analyse_measures(synthetic_study_data(seed=0)), rep)
    >>> table[["task", "measure", "df1_reported"]].values.tolist()
    [['maze', 'subjective_fluency', 3]]
    """
    rep = reported.copy()
    rep["df1_reported"] = rep["df1"].astype(int)
    rep["df2_reported"] = rep["df2"].astype(int)
    rep["F_reported"] = rep["F"].astype(float)
    rep["p_reported"] = [
        p if p else b for p, b in zip(rep["p_reported"], rep["p_bound"], strict=True)
    ]
    rep["eta2_reported"] = rep["eta2_reported"].astype(float)
    rep = rep[["task", "measure", "df1_reported", "df2_reported", "F_reported", "p_reported",
               "eta2_reported", "posthoc_reported"]]  # fmt: skip
    ours = results[["task", "measure", "df1", "df2", "F", "p", "eta2", "posthoc_significant"]]
    table = ours.merge(rep, on=["task", "measure"], how="inner")
    table["same_df"] = (table["df1"] == table["df1_reported"]) & (
        table["df2"] == table["df2_reported"]
    )
    reported_sig = [(p.startswith("<") and float(p[1:]) <= 0.05) or (not p.startswith("<") and float(p) < 0.05)
                    for p in table["p_reported"]]  # fmt: skip
    table["same_significance"] = (table["p"] < 0.05) == pd.Series(reported_sig, index=table.index)
    return table
