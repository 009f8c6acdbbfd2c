"""How robust a run's results are over the values of a sweep (seeds, settings).

Paper: none (beyond the paper: results over seeds).
Guide: docs/sweeps.md.

Examples
--------
>>> flatten_metrics({"k": 4, "silhouette": {"2": 0.5}, "sizes": [3, 5], "name": "x"})
{'k': 4, 'silhouette.2': 0.5, 'sizes.0': 3, 'sizes.1': 5, 'name': 'x'}
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice

__all__ = [
    "flatten_metrics",
    "k_counts",
    "landmark_table",
    "metric_summary",
    "plot_k_counts",
    "plot_landmarks",
    "plot_over_values",
    "read_sweep",
    "readable",
]

_SCALARS = (bool, int, float, str, type(None))


def flatten_metrics(metrics: Mapping[str, Any], max_items: int = 64) -> dict[str, Any]:
    """A run's metrics as scalars: nested keys joined with '.', list items by their index.

    Parameters
    ----------
    metrics : mapping or list
        Metrics as a notebook writes them (JSON data; a list of rows is keyed by row index).
    max_items : int
        Lists longer than this are left out (per-game series and the like).

    Returns
    -------
    dict of str to scalar
        Numbers, booleans, text and None, keyed ``a.b`` for ``{"a": {"b": ...}}`` and ``a.0``
        for the first item of ``{"a": [...]}``.
    """
    if isinstance(metrics, list):  # metrics written as a table, one row per item
        metrics = {str(i): row for i, row in enumerate(metrics)}
    if not isinstance(metrics, Mapping):
        raise ValueError(f"metrics: got {type(metrics).__name__}; expected a mapping or a list")
    out: dict[str, Any] = {}

    def walk(value: Any, key: str) -> None:
        if isinstance(value, Mapping):
            for k, v in value.items():
                walk(v, f"{key}.{k}" if key else str(k))
        elif isinstance(value, list | tuple):
            if len(value) <= max_items:
                for i, v in enumerate(value):
                    walk(v, f"{key}.{i}")
        elif isinstance(value, _SCALARS):
            out[key] = value

    walk(metrics, "")
    return out


def read_sweep(path: str | Path) -> pd.DataFrame:
    """Read a sweep table (``sweeps/<run>.csv``), its successful runs only.

    Raises
    ------
    ValueError
        When the file is missing or is not a sweep table (no ``run`` and ``ok`` columns).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"path: got {str(path)!r}, which is not a file; expected a sweep table")
    table = pd.read_csv(path)
    missing = [c for c in ("run", "ok") if c not in table.columns]
    if missing:
        raise ValueError(f"path: {path.name} has no column(s) {missing}; expected a sweep table")
    return table[table["ok"].astype(bool)].reset_index(drop=True)


def k_counts(table: pd.DataFrame, column: str = "k") -> pd.DataFrame:
    """How many runs picked each k: columns ``k``, ``runs``, ``share``.

    Examples
    --------
    >>> k_counts(pd.DataFrame({"k": [4, 4, 5]})).to_dict("records")
    [{'k': 4, 'runs': 2, 'share': 0.6666666666666666}, {'k': 5, 'runs': 1, 'share': 0.3333333333333333}]
    """
    check_choice("column", column, list(table.columns))
    values = table[column].dropna().astype(int)
    counts = values.value_counts().sort_index()
    return pd.DataFrame(
        {
            "k": counts.index.astype(int),
            "runs": counts.to_numpy(dtype=int),
            "share": counts.to_numpy() / max(len(values), 1),
        }
    )


_LANDMARK = re.compile(r"^landmarks\.(\d+)\.(\w+)$")


def landmark_table(table: pd.DataFrame, by: str = "run") -> pd.DataFrame:
    """The landmarks of every strategy cluster of every run of a landmark sweep.

    Reads the flattened ``landmarks.<i>.<field>`` columns (``strategy``, ``strategy_name``,
    ``coverage``) that the landmarks notebook's metrics give.

    Returns
    -------
    DataFrame
        One row per run and strategy cluster: ``by``, ``strategy``, ``strategy_name`` (when
        known), ``landmarks`` (how many), ``mean_coverage``, ``min_coverage``.
    """
    check_choice("by", by, list(table.columns))
    fields: dict[int, dict[str, str]] = {}
    for column in table.columns:
        match = _LANDMARK.match(str(column))
        if match:
            fields.setdefault(int(match[1]), {})[match[2]] = column
    items = [f for _, f in sorted(fields.items()) if {"strategy", "coverage"} <= set(f)]
    if not items:
        raise ValueError(
            "table: got no landmarks.<i>.strategy/coverage columns; expected the sweep table "
            "of a landmarks run"
        )
    rows = []
    for _, run in table.iterrows():
        seen: dict[int, list[tuple[float, str]]] = {}
        for f in items:
            strategy = run[f["strategy"]]
            if pd.isna(strategy):
                continue
            name = run[f["strategy_name"]] if "strategy_name" in f else ""
            seen.setdefault(int(strategy), []).append((float(run[f["coverage"]]), str(name)))
        for strategy, marks in sorted(seen.items()):
            coverage = np.array([c for c, _ in marks])
            rows.append(
                {
                    by: run[by],
                    "strategy": strategy,
                    "strategy_name": marks[0][1],
                    "landmarks": len(marks),
                    "mean_coverage": float(np.nanmean(coverage)),
                    "min_coverage": float(np.nanmin(coverage)),
                }
            )
    return pd.DataFrame(rows)


def metric_summary(table: pd.DataFrame, columns: Sequence[str]) -> pd.DataFrame:
    """Spread of each numeric metric over the runs: ``metric``, ``runs``, mean, std, min, max.

    Columns that the table lacks are left out, so one list can serve several tasks.
    """
    rows = []
    for column in columns:
        if column not in table.columns:
            continue
        values = pd.to_numeric(table[column], errors="coerce").dropna()
        rows.append(
            {
                "metric": column,
                "runs": len(values),
                "mean": values.mean() if len(values) else math.nan,
                "std": values.std(ddof=1) if len(values) > 1 else math.nan,
                "min": values.min() if len(values) else math.nan,
                "max": values.max() if len(values) else math.nan,
            }
        )
    return pd.DataFrame(rows, columns=["metric", "runs", "mean", "std", "min", "max"])


READABLE = {
    "robustness_maze": "Maze strategies",
    "robustness_landmarks_maze": "Maze landmarks",
    "robustness_socialnav": "Social navigation",
    "maze_strategies": "Maze strategies",
    "landmarks_maze": "Maze landmarks",
    "socialnav_strategies": "Social navigation",
    "adjusted_rand_index": "ARI against the true strategies",
    "ari_clusters_vs_passing_modes": "ARI against the passing modes",
    "k": "k picked",
    "seed": "seed",
}
"""Words for the run and metric names the robustness figures show."""


def readable(name: str) -> str:
    """A run's or metric's name in words for a figure (the name itself when not known).

    Examples
    --------
    >>> readable("adjusted_rand_index"), readable("maze_strategies__seed=3"), readable("steps")
    ('ARI against the true strategies', 'Maze strategies', 'steps')
    """
    return READABLE.get(name, READABLE.get(name.split("__")[0], name))


def _integer_axis(axis: Any) -> None:
    from matplotlib.ticker import MaxNLocator

    axis.set_major_locator(MaxNLocator(integer=True))


def plot_k_counts(counts: pd.DataFrame, ax: Any = None, title: str = "") -> Any:
    """A bar chart of :func:`k_counts`: how many runs picked each k. Returns the axes."""
    import matplotlib.pyplot as plt

    ax = ax or plt.subplots(figsize=(4, 3))[1]
    ax.bar(counts["k"].astype(str), counts["runs"], color="tab:blue")
    ax.set_xlabel("k picked by silhouette analysis")
    ax.set_ylabel("runs")
    _integer_axis(ax.yaxis)
    ax.set_title(readable(title))
    return ax


def plot_over_values(
    table: pd.DataFrame, column: str, x: str = "seed", ax: Any = None, title: str = ""
) -> Any:
    """A metric against the swept value (e.g. the ARI per seed), with its mean. Returns the axes."""
    import matplotlib.pyplot as plt

    check_choice("column", column, list(table.columns))
    check_choice("x", x, list(table.columns))
    ax = ax or plt.subplots(figsize=(5, 3))[1]
    values = pd.to_numeric(table[column], errors="coerce")
    ax.plot(table[x], values, "o", color="tab:blue")
    ax.axhline(values.mean(), color="grey", linestyle="--", label=f"mean {values.mean():.3g}")
    ax.set_xlabel(readable(x))
    ax.set_ylabel(readable(column))
    if pd.api.types.is_integer_dtype(table[x]):
        _integer_axis(ax.xaxis)
    ax.set_title(readable(title))
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_landmarks(landmarks: pd.DataFrame, ax: Any = None, title: str = "") -> Any:
    """Landmarks per strategy cluster and their mean coverage over the runs (:func:`landmark_table`).

    One box per strategy (named when the table knows the names) of the landmark counts, with the
    mean coverage written above. Returns the axes.
    """
    import matplotlib.pyplot as plt

    ax = ax or plt.subplots(figsize=(6, 3))[1]
    key = (
        "strategy_name"
        if landmarks["strategy_name"].astype(str).str.len().gt(0).all()
        else ("strategy")
    )
    groups = sorted(landmarks.groupby(key), key=lambda g: str(g[0]))
    ax.boxplot([g["landmarks"].to_numpy() for _, g in groups])
    ax.set_xticks(range(1, len(groups) + 1), [str(n) for n, _ in groups], rotation=20)
    for i, (_, g) in enumerate(groups, start=1):
        ax.annotate(
            f"cov {g['mean_coverage'].mean():.2f}",
            (i, g["landmarks"].max()),
            textcoords="offset points",
            xytext=(0, 6),
            ha="center",
            fontsize="small",
        )
    ax.set_ylabel("landmarks")
    _integer_axis(ax.yaxis)
    ax.set_title(readable(title))
    return ax
