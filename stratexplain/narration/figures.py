"""A strategy's landmarks in a row, each transition captioned with its text (paper Fig. 1).

Paper: Sec. IV-C (Fig. 1).
Guide: docs/method.md.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from stratexplain._validation import check_int
from stratexplain.narration.explanation import Explanation

__all__ = ["plot_explanation"]

DrawState = Callable[..., Axes]


def plot_explanation(
    explanation: Explanation,
    draw_state: DrawState,
    panel_size: float = 2.4,
    wrap: int = 30,
    title: str | None = None,
    color: Any = None,
    max_columns: int = 4,
) -> Figure:
    """Draw the landmark states of one explanation, with the text under each step.

    Panel ``k + 1`` shows landmark ``k + 1``; under it is the text of the pair
    ``(landmark k, landmark k + 1)``: what happened to get there. The panels run left to right
    in rows of at most ``max_columns``, so that the figure stays legible at a notebook's width.

    Parameters
    ----------
    explanation : Explanation
    draw_state : callable
        The task's ``draw_state(state, ax=ax)``.
    panel_size : float
        Width of a panel (inches).
    wrap : int
        Characters per caption line.
    title : str, optional
        Figure title; default names the strategy, backend and model.
    color : matplotlib colour, optional
        Colour of the title.
    max_columns : int
        Panels per row.

    Returns
    -------
    Figure

    Examples
    --------
    >>> import numpy as np
    >>> from stratexplain.narration import explain_states
    >>> from stratexplain.tasks import get_task
    >>> maze = get_task("maze")
    >>> ex = explain_states([np.array([2, 3, 0, 7, 5, 0]), np.array([1, 4, 0, 3, 8, 1])], maze)
    >>> fig = plot_explanation(ex, maze.draw_state)
    >>> len(fig.axes)  # a panel per landmark, and a caption under each
    4
    """
    check_int("max_columns", max_columns, low=1)
    n = len(explanation.states)
    columns = min(n, max_columns)
    rows = -(-n // columns)
    fig, axes = plt.subplots(
        2 * rows, columns, figsize=(panel_size * columns, panel_size * 1.5 * rows),
        squeeze=False, height_ratios=[1.0, 0.32] * rows, layout="constrained",
    )  # fmt: skip
    orders = explanation.orders
    for k in range(rows * columns):
        row, col = divmod(k, columns)
        ax, below = axes[2 * row, col], axes[2 * row + 1, col]
        below.set_axis_off()
        if k >= n:
            ax.remove()
            below.remove()
            continue
        draw_state(np.asarray(explanation.states[k]), ax=ax)
        ax.set_title("start" if orders[k] == 0 else f"landmark {orders[k]}", fontsize=9)
        caption = "" if k == 0 else textwrap.fill(explanation.texts[k - 1], wrap)
        below.text(0.5, 1.0, caption, transform=below.transAxes, ha="center", va="top", fontsize=8)
    model = f", {explanation.model}" if explanation.model else ""
    fig.suptitle(
        title or f"Strategy {explanation.strategy} ({explanation.backend}{model})",
        color=color,
        fontsize=10,
    )
    return fig
