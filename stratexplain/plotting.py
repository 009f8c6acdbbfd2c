"""Figures of the strategy clustering (silhouette curve, t-SNE scatter) and of critical states.

Paper: Sec. IV-A (Fig. 4), App. A.
Guide: docs/method.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D

from stratexplain.clustering import StrategyClusters
from stratexplain.style import strategy_color

__all__ = [
    "plot_criticality",
    "plot_silhouette",
    "plot_strategy_scatter",
    "strategy_clusters_figure",
]

NOTEBOOK_WIDTH_PX = 900
"""About how wide a figure is shown in a notebook (and the report), in pixels."""

_TRUE_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def strategy_clusters_figure(k: int) -> tuple[Any, Axes, list[Axes]]:
    """Fig. 4's layout: the latent strategy space on the left, one axes per cluster's strategy
    on the right in two rows; returns the figure, the left axes and the ``k`` right ones.

    The strategies' axes take most of the width, so a task's pictures in them (the maze's
    landmark names) stay legible when the figure is shown about :data:`NOTEBOOK_WIDTH_PX` wide.
    """
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise ValueError(f"k: got {k!r}; expected a number of clusters >= 1")
    n_right = int(np.ceil(k / 2))
    fig = plt.figure(figsize=(3.0 + 3.0 * n_right, 6.4))
    grid = fig.add_gridspec(
        2, 2 + n_right, width_ratios=[0.7, 0.7] + [1.5] * n_right, wspace=0.12, hspace=0.22
    )
    left = fig.add_subplot(grid[:, :2])
    right = [fig.add_subplot(grid[c // n_right, 2 + c % n_right]) for c in range(k)]
    return fig, left, right


def plot_silhouette(clusters: StrategyClusters, ax: Axes | None = None) -> Axes:
    """Mean silhouette score against the number of strategy clusters, the chosen k marked."""
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 3))
    table = clusters.silhouette
    ax.plot(table["k"], table["silhouette"], "-o", color="#333333", label="mean silhouette")
    best = table[table["selected"]]
    ax.plot(
        best["k"], best["silhouette"], "o", ms=12, mfc="none", mec=strategy_color(1), mew=2,
        label=f"selected k = {clusters.k}",
    )  # fmt: skip
    ax.set_xlabel("number of strategy clusters k")
    ax.set_ylabel("mean silhouette score")
    ax.set_xticks(table["k"])
    ax.legend(frameon=False)
    return ax


def plot_strategy_scatter(
    embedding: np.ndarray,
    clusters: StrategyClusters,
    true_labels: np.ndarray | None = None,
    ax: Axes | None = None,
    strategy_names: list[str] | None = None,
    true_names: list[str] | None = None,
) -> Axes:
    """The 2-D embedding of the latent strategies, one colour per strategy cluster.

    Parameters
    ----------
    embedding : array of shape (l, 2)
        For example from :func:`stratexplain.clustering.embed_tsne`.
    clusters : StrategyClusters
        Colours come from ``clusters.labels``; representatives are drawn as black-edged stars.
    true_labels : array of shape (l,), optional
        True strategies, drawn as marker shapes (to see whether clusters match them).
    strategy_names : list of str, optional
        Legend names of the clusters (default "strategy 1", ...).
    true_names : list of str, optional
        Legend names of the true strategies, indexed by their label (default "true strategy 1",
        ...), so that a marker can be matched to the strategy it stands for.
    """
    embedding = np.asarray(embedding, dtype=float)
    if embedding.shape != (len(clusters.labels), 2):
        raise ValueError(
            f"embedding: got shape {embedding.shape}; expected ({len(clusters.labels)}, 2)"
        )
    if ax is None:
        _, ax = plt.subplots(figsize=(4.5, 4))
    names = strategy_names or [f"strategy {c + 1}" for c in range(clusters.k)]
    handles = []
    for c in range(clusters.k):
        members = clusters.labels == c
        if true_labels is None:
            ax.scatter(*embedding[members].T, s=14, color=strategy_color(c), alpha=0.75, lw=0)
        else:
            for t in np.unique(true_labels[members]):
                sel = members & (true_labels == t)
                marker = _TRUE_MARKERS[int(t) % len(_TRUE_MARKERS)]
                ax.scatter(
                    *embedding[sel].T,
                    s=14,
                    color=strategy_color(c),
                    alpha=0.75,
                    lw=0,
                    marker=marker,
                )
        handles.append(Line2D([], [], ls="", marker="o", color=strategy_color(c), label=names[c]))
    rep = embedding[clusters.representatives]
    ax.scatter(
        *rep.T,
        s=160,
        marker="*",
        c=[strategy_color(c) for c in range(clusters.k)],
        edgecolors="black",
        linewidths=1.0,
        zorder=3,
    )
    handles.append(
        Line2D([], [], ls="", marker="*", ms=11, mfc="white", mec="black", label="representative")
    )
    if true_labels is not None:
        for t in np.unique(true_labels):
            handles.append(
                Line2D(
                    [],
                    [],
                    ls="",
                    marker=_TRUE_MARKERS[int(t) % len(_TRUE_MARKERS)],
                    color="#555555",
                    label=(
                        f"true: {true_names[int(t)]}"
                        if true_names is not None
                        else f"true strategy {int(t) + 1}"
                    ),
                )
            )
    ax.set_xlabel("t-SNE 1")
    ax.set_ylabel("t-SNE 2")
    ax.legend(handles=handles, frameon=False, fontsize=8, loc="best")
    return ax


def plot_criticality(critical: Any, names: Sequence[str], ax: Axes | None = None) -> Axes:
    """Criticality along each strategy's representative trajectory, with the threshold.

    Parameters
    ----------
    critical : CriticalStates
        From :func:`~stratexplain.critical.find_critical_states`; its ``scores`` table has
        ``strategy``, ``step``, ``time`` and ``criticality`` columns.
    names : sequence of str
        A name per strategy, for the legend.
    ax : Axes, optional

    Returns
    -------
    Axes
        One curve per strategy (its colour), a dot where each representative passes its
        strategy's critical state (none for a strategy without one), and a dotted line at the
        threshold ``t``, labelled on the line. The legend sits below the axes, clear of the
        curves; the title says when no state is critical.
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.6))
    for c, group in critical.scores.groupby("strategy"):
        ax.plot(group["time"], group["criticality"], color=strategy_color(c), label=names[c])
        first = group[group["step"] == critical.initial_steps[c]]
        ax.plot(first["time"], first["criticality"], "o", color=strategy_color(c), mec="black")
    t = critical.threshold
    ax.axhline(t, color="gray", ls=":")
    ax.annotate(
        f"threshold t = {t:.2f}", (1.0, t), xycoords=("axes fraction", "data"),
        xytext=(-2, 3), textcoords="offset points", ha="right", va="bottom", color="#555555",
        fontsize=9,
    )  # fmt: skip
    top = np.nanmax(critical.scores["criticality"].to_numpy(dtype=float), initial=0.0)
    ax.set_ylim(bottom=0.0, top=1.15 * max(top, t))
    ax.set_xlabel("normalised time of the representative trajectory")
    ax.set_ylabel("mean pairwise KL (nats)")
    if np.any(critical.initial_steps >= 0):
        ax.set_title("Strategy criticality (dots: critical states)")
    else:
        ax.set_title("Strategy criticality: no state above the threshold")
    ax.legend(frameon=False, fontsize=8, ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.22))
    return ax
