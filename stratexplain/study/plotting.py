"""The paper's study figures: box plots by condition with means, medians, points and brackets.

Paper: Sec. VIII (its box-plot figures).
Guide: docs/findings.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from stratexplain.study._checks import check_column, check_data, check_numeric, levels
from stratexplain.study.posthoc import significance_stars
from stratexplain.study.schema import MEASURES, TASKS
from stratexplain.style import CONDITION_COLORS, CONDITION_LABELS

__all__ = ["TASK_LABELS", "plot_measure", "plot_study_measure"]

TASK_LABELS: dict[str, str] = {"maze": "Collaborative maze", "socialnav": "Social navigation"}


def plot_measure(
    data: pd.DataFrame,
    dv: str,
    between: str = "condition",
    posthoc: pd.DataFrame | None = None,
    ax: Axes | None = None,
    order: Sequence[str] | None = None,
    threshold: float = 0.05,
    seed: int = 0,
) -> Axes:
    """Box plots of ``dv`` by condition, the paper's way.

    The boxes are seaborn's (:func:`seaborn.boxplot`). Each condition gets its colour (:data:`stratexplain.style.CONDITION_COLORS`); the median is a
    black line, the mean a dotted gray line, every observation a point (jittered sideways), and each
    pair with ``p_bonf < threshold`` in ``posthoc`` a bracket marked ``*`` (p < 0.05) or ``**``
    (p < 0.01).

    Parameters
    ----------
    data : pandas.DataFrame
        Long-format observations (those the analysis used, i.e. after outlier removal).
    dv : str
        The numeric column to plot.
    between : str
        The condition column.
    posthoc : pandas.DataFrame, optional
        A :func:`~stratexplain.study.posthoc_bonferroni` table (columns ``A``, ``B``, ``p_bonf``).
    ax : matplotlib Axes, optional
        Where to draw; a new figure when omitted.
    order : sequence of str, optional
        The conditions, left to right; the paper's order by default.
    threshold : float
        Brackets are drawn for ``p_bonf < threshold``.
    seed : int
        Seed of the sideways jitter of the points.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from stratexplain.study import posthoc_bonferroni, synthetic_study_data
    >>> data = synthetic_study_data(seed=0).query("task == 'socialnav'")
    >>> post = posthoc_bonferroni(data, dv="task_duration_first_game", between="condition")
    >>> ax = plot_measure(data, "task_duration_first_game", posthoc=post)
    >>> len(ax.patches) >= 4  # one box per condition
    True
    """
    check_data(data)
    check_numeric(data, dv, "dv")
    check_column(data, between, "between")
    frame = data[[dv, between]].dropna()
    names = list(order) if order is not None else levels(frame[between])
    if ax is None:
        _, ax = plt.subplots(figsize=(3.6, 3.0))
    values = [frame.loc[frame[between] == c, dv].to_numpy(dtype=float) for c in names]
    positions = np.arange(len(names))  # seaborn's category positions
    palette = {n: CONDITION_COLORS.get(n, "#999999") for n in names}
    sns.boxplot(
        data=frame, x=between, y=dv, order=names, hue=between, hue_order=names, palette=palette,
        legend=False, saturation=1.0, width=0.6, showfliers=False, showmeans=True, meanline=True, ax=ax,
        boxprops={"alpha": 0.55, "edgecolor": "0.25"},
        medianprops={"color": "black", "linewidth": 1.6},
        meanprops={"color": "0.45", "linestyle": ":", "linewidth": 1.6},
        whiskerprops={"color": "0.25"}, capprops={"color": "0.25"},
    )  # fmt: skip
    # The points with our own seeded jitter (seaborn's stripplot draws from the global RNG).
    rng = np.random.default_rng(seed)
    for pos, vals, name in zip(positions, values, names, strict=True):
        jitter = rng.uniform(-0.14, 0.14, size=len(vals))
        ax.scatter(pos + jitter, vals, s=14, color=palette[name],
                   edgecolor="0.15", linewidth=0.5, zorder=3)  # fmt: skip
    ax.set_xticks(
        positions, [CONDITION_LABELS.get(n, str(n)) for n in names], rotation=20, ha="right"
    )
    ax.set_xlabel("")
    ax.set_xlim(-0.6, len(names) - 0.4)
    finite = (
        np.concatenate([v for v in values if v.size])
        if any(v.size for v in values)
        else np.zeros(1)
    )
    low, high = float(np.min(finite)), float(np.max(finite))
    span = high - low if high > low else 1.0
    if posthoc is not None and len(posthoc):
        significant = posthoc.loc[posthoc["p_bonf"] < threshold]
        index = {n: i for i, n in enumerate(names)}
        pairs = [(index[a], index[b], p) for a, b, p in zip(significant["A"], significant["B"], significant["p_bonf"], strict=True)
                 if a in index and b in index]  # fmt: skip
        pairs.sort(key=lambda t: (abs(t[1] - t[0]), min(t[0], t[1])))
        step = 0.13 * span
        for level, (i, j, p) in enumerate(pairs):
            y = high + step * (level + 0.6)
            x1, x2 = positions[min(i, j)], positions[max(i, j)]
            ax.plot(
                [x1, x1, x2, x2],
                [y - 0.25 * step, y, y, y - 0.25 * step],
                color="black",
                linewidth=0.9,
            )
            ax.text(
                (x1 + x2) / 2,
                y - 0.05 * step,
                significance_stars(p),
                ha="center",
                va="bottom",
                fontsize=10,
            )
        top = high + step * (len(pairs) + 0.8)
        ax.set_ylim(top=max(ax.get_ylim()[1], top))
    label = MEASURES.get(dv, {}).get("label", dv)
    ax.set_ylabel(label)
    return ax


def plot_study_measure(
    cleaned: pd.DataFrame,
    posthoc: pd.DataFrame,
    measure: str,
    tasks: Sequence[str] = TASKS,
    synthetic: bool = False,
    between: str = "condition",
    seed: int = 0,
) -> Figure:
    """One paper figure: a measure in each task, side by side.

    Parameters
    ----------
    cleaned : pandas.DataFrame
        From :func:`~stratexplain.study.clean_measures` (columns task, measure, condition, value).
    posthoc : pandas.DataFrame
        From :func:`~stratexplain.study.posthoc_measures`.
    measure : str
        The measure to show.
    tasks : sequence of str
        One panel per task.
    synthetic : bool
        Mark the figure title "SYNTHETIC DATA" (required whenever the data is synthetic).
    between : str
        The condition column.
    seed : int
        Seed of the points' jitter.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> from stratexplain.study import clean_measures, posthoc_measures, synthetic_study_data
    >>> data = synthetic_study_data(seed=0)
    >>> fig = plot_study_measure(clean_measures(data), posthoc_measures(data), "strategies_explored", synthetic=True)
    >>> fig._suptitle.get_text()
    'Strategies explored — SYNTHETIC DATA'
    """
    if measure not in MEASURES:
        raise ValueError(f"measure: got {measure!r}; expected one of {list(MEASURES)}")
    tasks = list(tasks)
    fig, axes = plt.subplots(1, len(tasks), figsize=(3.4 * len(tasks), 3.3), squeeze=False)
    for ax, task in zip(axes[0], tasks, strict=True):
        part = cleaned.loc[(cleaned["task"] == task) & (cleaned["measure"] == measure)]
        post = posthoc.loc[(posthoc["task"] == task) & (posthoc["measure"] == measure)]
        plot_measure(part, "value", between=between, posthoc=post, ax=ax, seed=seed)
        ax.set_title(TASK_LABELS.get(task, task))
        ax.set_ylabel(MEASURES[measure]["label"])
    title = MEASURES[measure]["label"].split(" (")[0]
    fig.suptitle(f"{title} — SYNTHETIC DATA" if synthetic else title)
    fig.tight_layout()
    return fig
