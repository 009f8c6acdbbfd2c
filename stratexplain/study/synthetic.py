"""Synthetic user-study data, for running the analysis end to end and for power analysis.

Paper: Sec. VIII.
Guide: docs/findings.md.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._io import atomic_path
from stratexplain.study.schema import (
    CONDITIONS,
    FLUENCY_COLUMNS,
    FLUENCY_REVERSED,
    LIKERT_RANGE,
    MEASURES,
    STUDY_DESIGN,
    SYNTHETIC_COLUMN,
    TASKS,
    measure_conditions,
    validate_study_data,
)

__all__ = [
    "N_STRATEGIES",
    "default_synthetic_model",
    "is_synthetic",
    "save_synthetic_study_data",
    "synthetic_study_data",
]

#: Strategies per task; part 1 and part 2 together play each once (one game per strategy).
N_STRATEGIES: dict[str, int] = {"maze": 4, "socialnav": 3}

# (task, measure): mean per condition in CONDITIONS order, and the spread (sd) per condition.
_MODEL: dict[tuple[str, str], tuple[tuple[float, ...], tuple[float, ...]]] = {
    ("maze", "task_duration_first_game"): ((48, 50, 58, 66), (12, 13, 20, 16)),
    ("maze", "subjective_fluency"): ((5.2, 5.1, 4.8, 4.5), (1.0, 1.0, 1.4, 1.1)),
    ("maze", "strategy_adherence"): ((2.6, 2.2, 1.7, np.nan), (0.6, 0.8, 0.8, np.nan)),
    ("maze", "strategies_explored"): ((3.3, 3.4, 2.8, 2.1), (0.7, 0.6, 0.9, 0.8)),
    ("maze", "new_partner_duration"): ((38, 38, 39, 39), (10, 10, 11, 10)),
    ("socialnav", "task_duration_first_game"): ((21, 20, 21, 36), (4, 4, 5, 7)),
    ("socialnav", "subjective_fluency"): ((5.6, 5.7, 5.5, 4.2), (0.8, 0.8, 0.9, 1.0)),
    ("socialnav", "strategy_adherence"): ((1.5, 1.5, 1.5, np.nan), (0.6, 0.6, 0.6, np.nan)),
    ("socialnav", "strategies_explored"): ((2.7, 2.7, 2.6, 1.5), (0.45, 0.45, 0.5, 0.6)),
    ("socialnav", "new_partner_duration"): ((22, 22, 23, 24), (5, 5, 6, 6)),
}


def default_synthetic_model() -> pd.DataFrame:
    """The default group means and spreads of the synthetic data.

    Returns
    -------
    pandas.DataFrame
        Columns ``task``, ``measure``, ``condition``, ``mean``, ``sd``: one row per task, measure
        and analysed condition. Durations are in seconds (log-normal with this mean and sd);
        adherence and strategies explored are counts (a normal draw rounded and clipped to the
        possible range); for subjective fluency, mean and sd are those of the latent fluency score
        behind the seven Likert items.

    Examples
    --------
    >>> model = default_synthetic_model()
    >>> model.query("task == 'socialnav' and measure == 'task_duration_first_game'")["mean"].tolist()
    [21.0, 20.0, 21.0, 36.0]
    """
    rows = []
    for (task, measure), (means, sds) in _MODEL.items():
        for condition, mean, sd in zip(CONDITIONS, means, sds, strict=True):
            if condition in measure_conditions(measure):
                rows.append({"task": task, "measure": measure, "condition": condition,
                             "mean": float(mean), "sd": float(sd)})  # fmt: skip
    return pd.DataFrame(rows)


def _count_range(task: str, measure: str) -> tuple[int, int]:
    n = N_STRATEGIES[task]
    return (0, n - 1) if measure == "strategy_adherence" else (1, n)


def synthetic_study_data(
    seed: int = 0,
    design: Mapping[str, Mapping[str, int]] | pd.DataFrame | None = None,
    model: pd.DataFrame | None = None,
    item_sd: float = 0.8,
    likert_range: tuple[int, int] = LIKERT_RANGE,
) -> pd.DataFrame:
    """Draw a labelled synthetic study data set in the study schema.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed gives the same data.
    design : mapping or DataFrame, optional
        Participants per task and condition, ``{task: {condition: n}}`` or a table like
        :func:`~stratexplain.study.study_design`. Defaults to the paper's (after exclusions).
    model : pandas.DataFrame, optional
        Group means and spreads in the format of :func:`default_synthetic_model` (rows given
        replace the defaults).
    item_sd : float
        The spread of each Likert answer around the latent fluency score.
    likert_range : (int, int)
        The Likert scale.

    Returns
    -------
    pandas.DataFrame
        Validated study data (see :func:`~stratexplain.study.study_schema`), one row per
        participant and task, the column ``synthetic`` (``True`` on every row),
        ``attrs["synthetic"] = True`` and ``attrs["seed"] = seed``.
        Participants keep their id and condition across tasks (``synthetic_p01``, ...);
        ``strategy_adherence`` is empty for ``no_explanation``.

    Notes
    -----
    Durations are log-normal with the given mean :math:`m` and sd :math:`s`
    (:math:`\\sigma^2 = \\log(1 + s^2/m^2)`, :math:`\\mu = \\log m - \\sigma^2/2`), right-skewed as
    completion times are. Counts are rounded normal draws clipped to the possible range (0 to the
    number of part-2 games for adherence, 1 to the number of strategies for strategies explored).
    Each Likert answer is the latent fluency score plus normal noise of sd ``item_sd``, rounded and
    clipped to the scale, and mirrored for the negatively worded items.

    Examples
    --------
    >>> data = synthetic_study_data(seed=0)
    >>> data.groupby(["task", "condition"], sort=False).size().tolist()
    [14, 11, 10, 8, 13, 11, 12, 7]
    >>> data.equals(synthetic_study_data(seed=0)), data.attrs["synthetic"]
    (True, True)
    """
    if not isinstance(seed, int | np.integer) or isinstance(seed, bool):
        raise ValueError(f"seed: got {seed!r}; expected an int")
    if not np.isfinite(item_sd) or item_sd < 0:
        raise ValueError(f"item_sd: got {item_sd!r}; expected a non-negative spread")
    sizes = _design(design)
    params = _model(model)
    rng = np.random.default_rng(seed)
    lo, hi = likert_range

    per_condition = {c: max(sizes[t].get(c, 0) for t in sizes) for c in CONDITIONS}
    ids, start = {}, 1
    width = len(str(sum(per_condition.values())))
    for c in CONDITIONS:
        ids[c] = [f"synthetic_p{start + i:0{width}d}" for i in range(per_condition[c])]
        start += per_condition[c]

    rows = []
    for task in TASKS:
        if task not in sizes:
            continue
        for condition in CONDITIONS:
            n = sizes[task].get(condition, 0)
            if n == 0:
                continue
            block = pd.DataFrame(
                {"participant": ids[condition][:n], "task": task, "condition": condition}
            )
            for measure in MEASURES:
                key = (task, measure, condition)
                if key not in params.index:
                    block[measure] = np.nan
                    continue
                mean, sd = params.loc[key, ["mean", "sd"]].astype(float)
                if measure == "subjective_fluency":
                    latent = rng.normal(mean, sd, size=n)
                    answers = np.clip(
                        np.rint(latent[:, None] + rng.normal(0, item_sd, (n, 7))), lo, hi
                    )
                    for j, item in enumerate(FLUENCY_COLUMNS):
                        block[item] = (
                            (lo + hi - answers[:, j]) if item in FLUENCY_REVERSED else answers[:, j]
                        )
                elif measure.endswith("duration") or measure.startswith("task_duration"):
                    sigma2 = np.log1p((sd / mean) ** 2)
                    block[measure] = np.round(
                        rng.lognormal(np.log(mean) - sigma2 / 2, np.sqrt(sigma2), n), 1
                    )
                else:
                    low, high = _count_range(task, measure)
                    block[measure] = np.clip(np.rint(rng.normal(mean, sd, n)), low, high)
            rows.append(block)
    frame = pd.concat(rows, ignore_index=True)
    frame = frame[["participant", "task", "condition",
                   *[m for m in MEASURES if m != "subjective_fluency"], *FLUENCY_COLUMNS]]  # fmt: skip
    frame.attrs = {"synthetic": True, "seed": int(seed)}
    clean = validate_study_data(frame, likert_range=likert_range)
    clean[SYNTHETIC_COLUMN] = True
    return clean


def save_synthetic_study_data(path: str | os.PathLike, seed: int = 0, **options: Any) -> Path:
    """Draw :func:`synthetic_study_data` and write it as CSV (atomically); returns the path.

    Numbers are written with 10 significant digits. The ``synthetic`` column marks the file as
    synthetic whatever its name; the shipped ``data/study_synthetic_seed0.csv`` is
    ``save_synthetic_study_data("data/study_synthetic_seed0.csv", seed=0)``.

    Parameters
    ----------
    path : path-like
        The CSV file to write.
    seed : int
        Passed on to :func:`synthetic_study_data`, with ``options``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from stratexplain.study import load_study_data
    >>> path = save_synthetic_study_data(pathlib.Path(tempfile.mkdtemp()) / "study.csv", seed=2)
    >>> load_study_data(path).attrs["synthetic"]
    True
    """
    data = synthetic_study_data(seed=seed, **options)
    with atomic_path(path) as tmp:
        data.to_csv(tmp, index=False, float_format="%.10g")
    return Path(path)


def is_synthetic(data: pd.DataFrame) -> bool:
    """Whether ``data`` is marked synthetic by its content.

    Marked are: ``attrs["synthetic"]``, a ``synthetic`` column that is True, or participant ids
    starting with ``synthetic`` (as the generator writes them). A file's name plays no part.

    Examples
    --------
    >>> is_synthetic(synthetic_study_data(seed=0))
    True
    """
    if data.attrs.get("synthetic"):
        return True
    if SYNTHETIC_COLUMN in data and data[SYNTHETIC_COLUMN].astype(bool).any():
        return True
    return (
        "participant" in data and data["participant"].astype(str).str.startswith("synthetic").any()
    )


def _design(
    design: Mapping[str, Mapping[str, int]] | pd.DataFrame | None,
) -> dict[str, dict[str, int]]:
    if design is None:
        return {t: dict(s) for t, s in STUDY_DESIGN.items()}
    if isinstance(design, pd.DataFrame):
        need = {"task", "condition", "participants_after_exclusion"}
        if not need <= set(design.columns):
            raise ValueError(f"design: got columns {list(design.columns)}; expected {sorted(need)}")
        out: dict[str, dict[str, int]] = {}
        for row in design.itertuples(index=False):
            out.setdefault(row.task, {})[row.condition] = int(row.participants_after_exclusion)
        design = out
    result = {}
    for task, sizes in design.items():
        if task not in TASKS:
            raise ValueError(f"design: got task {task!r}; expected one of {list(TASKS)}")
        for condition, n in sizes.items():
            if condition not in CONDITIONS:
                raise ValueError(
                    f"design: got condition {condition!r}; expected one of {list(CONDITIONS)}"
                )
            if int(n) != n or n < 0:
                raise ValueError(
                    f"design: got {n!r} participants for {task}/{condition}; expected an int >= 0"
                )
        result[task] = {c: int(n) for c, n in sizes.items()}
    return result


def _model(model: pd.DataFrame | None) -> pd.DataFrame:
    base = default_synthetic_model().set_index(["task", "measure", "condition"])
    if model is None:
        return base
    need = {"task", "measure", "condition", "mean", "sd"}
    if not isinstance(model, pd.DataFrame) or not need <= set(model.columns):
        raise ValueError(
            f"model: got {type(model).__name__}; expected a DataFrame with columns {sorted(need)}"
        )
    given = model.set_index(["task", "measure", "condition"])[["mean", "sd"]].astype(float)
    if (given["sd"] < 0).any() or not np.isfinite(given.to_numpy()).all():
        raise ValueError(
            "model: got a negative or non-finite mean/sd; expected finite means and sds >= 0"
        )
    durations = given.index.get_level_values("measure").str.contains("duration")
    if (given.loc[durations, "mean"] <= 0).any():
        raise ValueError("model: got a duration mean <= 0; expected positive mean durations")
    combined = given.combine_first(base)
    return combined
