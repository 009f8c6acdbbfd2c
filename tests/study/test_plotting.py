"""The paper-style box plots: colours per condition, mean and median lines, points, brackets."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from stratexplain.study import (  # noqa: E402
    clean_measures,
    plot_measure,
    plot_study_measure,
    posthoc_bonferroni,
    posthoc_measures,
    synthetic_study_data,
)
from stratexplain.style import CONDITION_COLORS, CONDITION_ORDER  # noqa: E402


def _frame():
    # no_explanation far above the rest: three significant pairs, the others not
    values = {"landmark_images": [1, 2, 3, 2, 1, 2], "landmark_videos": [2, 1, 2, 3, 2, 1],
              "videos": [1, 3, 2, 2, 1, 2], "no_explanation": [9, 10, 11, 10, 9, 10]}  # fmt: skip
    return pd.DataFrame([{"condition": c, "y": float(v)} for c, vs in values.items() for v in vs])


def test_boxes_lines_points_and_brackets():
    df = _frame()
    post = posthoc_bonferroni(df, "y", "condition")
    assert (post["p_bonf"] < 0.01).sum() == 3
    ax = plot_measure(df, "y", posthoc=post)
    faces = [mcolors.to_hex(p.get_facecolor(), keep_alpha=False) for p in ax.patches]
    assert faces == [CONDITION_COLORS[c].lower() for c in CONDITION_ORDER]
    lines = ax.get_lines()
    dotted_gray = [
        ln
        for ln in lines
        if ln.get_linestyle() == ":" and mcolors.to_hex(ln.get_color()) == "#737373"
    ]
    black_medians = [
        ln
        for ln in lines
        if ln.get_linestyle() == "-"
        and mcolors.to_hex(ln.get_color()) == "#000000"
        and len(ln.get_xdata()) == 2
    ]
    assert len(dotted_gray) == 4 and len(black_medians) == 4
    brackets = [ln for ln in lines if len(ln.get_xdata()) == 4]
    assert len(brackets) == 3
    assert [t.get_text() for t in ax.texts] == ["**", "**", "**"]
    points = sum(len(c.get_offsets()) for c in ax.collections)
    assert points == len(df)
    plt.close("all")


def test_no_brackets_without_significance():
    df = _frame()
    df["y"] = [1.0, 2, 3] * 8
    ax = plot_measure(df, "y", posthoc=posthoc_bonferroni(df, "y", "condition"))
    assert not ax.texts
    plt.close("all")


def test_study_figure_is_labelled_synthetic():
    data = synthetic_study_data(seed=0)
    fig = plot_study_measure(
        clean_measures(data), posthoc_measures(data), "strategy_adherence", synthetic=True
    )
    assert "SYNTHETIC" in fig._suptitle.get_text()
    assert [ax.get_title() for ax in fig.axes] == ["Collaborative maze", "Social navigation"]
    assert all(len(ax.patches) == 3 for ax in fig.axes)  # adherence: three explained conditions
    plt.close("all")
