"""The figure of the k table (paper Sec. VII): silhouette against k per game, latent and scale,
beside the paper's k = 3.

See :func:`~stratexplain.tasks.socialnav.clusters.k_table` for the table and its curves, and
``docs/social-navigation.md`` for what they show.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.figure import Figure

from stratexplain._validation import fail as _fail
from stratexplain.style import strategy_color

__all__ = ["PAPER_K", "plot_k_curves"]

#: The number of strategy clusters the paper's silhouette analysis found.
PAPER_K = 3

_CURVE_COLUMNS = ("game", "scale", "latent", "k", "silhouette")
_TABLE_COLUMNS = ("game", "scale", "latent", "min_cluster_fraction", "k", "silhouette")


def plot_k_curves(
    curves: pd.DataFrame,
    table: pd.DataFrame,
    games: Sequence[str] | None = None,
    latents: Sequence[str] | None = None,
) -> Figure:
    """One panel per game (rows) and latent (columns): the silhouette of every k, one line per
    perturbation scale, the k each rule picks marked (filled: the 5% rule, open: silhouette
    alone), and the paper's k = 3 as a dashed line.

    Parameters
    ----------
    curves, table : DataFrame
        The curves and the table of :func:`~stratexplain.tasks.socialnav.clusters.k_table`.
    games, latents : sequence of str, optional
        The rows and columns, in order (default: as they occur in ``curves``).

    Returns
    -------
    Figure
    """
    for name, frame, columns in (
        ("curves", curves, _CURVE_COLUMNS),
        ("table", table, _TABLE_COLUMNS),
    ):
        missing = [c for c in columns if c not in frame.columns]
        if missing:
            raise _fail(name, f"a table without the columns {missing}", f"columns {columns}")
    games = list(dict.fromkeys(curves["game"])) if games is None else list(games)
    latents = list(dict.fromkeys(curves["latent"])) if latents is None else list(latents)
    scales = sorted(set(curves["scale"]))
    fig, axes = plt.subplots(
        len(games), len(latents), figsize=(2.6 * len(latents), 2.3 * len(games) + 0.5),
        sharex=True, sharey=True, squeeze=False, layout="constrained",
    )  # fmt: skip
    for r, game in enumerate(games):
        for c, latent in enumerate(latents):
            ax = axes[r, c]
            ax.axvline(PAPER_K, color="0.5", linestyle="--", linewidth=1.0)
            for s, scale in enumerate(scales):
                color = strategy_color(s)
                sel = (curves["game"] == game) & (curves["latent"] == latent)
                line = curves[sel & (curves["scale"] == scale)].sort_values("k")
                ax.plot(line["k"], line["silhouette"], color=color, marker=".", linewidth=1.2,
                        label=f"scale {scale:g}")  # fmt: skip
                cells = table[(table["game"] == game) & (table["latent"] == latent)
                              & (table["scale"] == scale)]  # fmt: skip
                for cell in cells.itertuples():
                    if pd.isna(cell.k):  # no k passes the rule
                        continue
                    filled = cell.min_cluster_fraction > 0
                    ax.plot([cell.k], [cell.silhouette], marker="o", markersize=7,
                            markerfacecolor=color if filled else "none", markeredgecolor=color,
                            linestyle="none")  # fmt: skip
            ax.set_title(f"{game}, {latent}", fontsize=9)
            ax.set_xticks(range(2, int(curves["k"].max()) + 1, 2))
            if r == len(games) - 1:
                ax.set_xlabel("k (clusters)")
            if c == 0:
                ax.set_ylabel("mean silhouette")
    handles = [
        plt.Line2D([], [], color=strategy_color(s), marker=".", label=f"scale {scale:g}")
        for s, scale in enumerate(scales)
    ] + [
        plt.Line2D([], [], color="0.3", marker="o", linestyle="none", label="picked, 5% rule"),
        plt.Line2D([], [], color="0.3", marker="o", markerfacecolor="none", linestyle="none",
                   label="picked, silhouette alone"),
        plt.Line2D([], [], color="0.5", linestyle="--", label=f"paper: k = {PAPER_K}"),
    ]  # fmt: skip
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False,
               fontsize=8)  # fmt: skip
    return fig
