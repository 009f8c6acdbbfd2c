"""Figures of the robot partner's games that do not depend on a task."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from stratexplain.partner import PartnerEpisode
from stratexplain.partner_figures import (
    plot_ablation,
    plot_belief_over_time,
    plot_steps_and_identification,
)
from stratexplain.style import strategy_color

NAMES = {0: "first", 1: "second"}


def _records() -> pd.DataFrame:
    return pd.DataFrame({
        "partner": ["follower", "follower", "pauser", "pauser", "follower"],
        "explained": [0, 1, 0, 1, 1],
        "success": [True, True, True, True, False],
        "steps": [30, 25, 40, 45, 150],
        "identified_at": [3.0, 8.0, np.nan, 12.0, np.nan],
    })  # fmt: skip


def test_steps_and_identification_has_two_labelled_panels():
    fig = plot_steps_and_identification(_records(), NAMES, ["follower", "pauser"], within=10)
    assert isinstance(fig, Figure)
    left, right = fig.axes
    assert left.get_ylabel() == "steps to finish"
    assert [t.get_text() for t in left.get_xticklabels()] == ["follower", "pauser"]
    assert [t.get_text() for t in left.get_legend().get_texts()] == ["first", "second"]
    assert "success 80% of 5 games" in left.get_title()
    assert right.get_xlabel() == "step" and right.get_ylabel()
    assert [t.get_text() for t in right.get_legend().get_texts()] == ["follower", "pauser"]
    # The follower's curve: identified at 3 and 8 of its 3 games; by step 10, 2 of 3.
    follower = right.get_lines()[0]
    assert follower.get_xdata()[-1] == 30 and follower.get_ydata()[10] == pytest.approx(2 / 3)
    assert right.get_lines()[1].get_linestyle() == ":"
    plt.close(fig)
    with pytest.raises(ValueError, match="^names: got no strategies"):
        plot_steps_and_identification(_records(), {}, ["follower"], within=10)


def _episode() -> PartnerEpisode:
    beliefs = np.array([[0.5, 0.5], [0.3, 0.7], [0.2, 0.8], [0.1, 0.9]])
    return PartnerEpisode(
        partner="switcher", explained=0, played=1, realised=1, success=True, steps=3,
        states=np.zeros((4, 6)), actions=np.zeros((3, 2)), beliefs=beliefs,
        followed=np.array([0, 1, 1]), identified_at=1, seed=0,
    )  # fmt: skip


def test_belief_over_time_shows_the_belief_the_events_and_what_the_robot_followed():
    fig = plot_belief_over_time(_episode(), NAMES, events=[(2, "H", "H takes J1")])
    assert isinstance(fig, Figure)
    ax, bar = fig.axes
    assert ax.get_ylabel() == "belief" and bar.get_xlabel() == "step"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["first", "second"]
    np.testing.assert_allclose(ax.get_lines()[1].get_ydata(), [0.5, 0.7, 0.8, 0.9])
    assert [t.get_text() for t in ax.texts] == ["H takes J1"]
    assert ax.get_title() == "switcher told first, played second; finished in 3 steps"
    # One span per step in the colour of the strategy followed.
    colors = [p.get_facecolor()[:3] for p in bar.patches]
    assert len(colors) == 3
    np.testing.assert_allclose(colors[1], matplotlib.colors.to_rgb(strategy_color(1)))
    plt.close(fig)
    titled = plot_belief_over_time(_episode(), NAMES, title="x")
    assert titled.axes[0].get_title() == "x"
    plt.close(titled)


def _ablation() -> list[dict]:
    return [
        {"robot": "landmarks", "partner": "follower", "success_rate": 1.0,
         "identified_within_10": 0.9},
        {"robot": "landmarks", "partner": "pauser", "success_rate": 0.95,
         "identified_within_10": 0.7},
        {"robot": "blind", "partner": "follower", "success_rate": 0.0,
         "identified_within_10": None},
        {"robot": "blind", "partner": "pauser", "success_rate": 0.1,
         "identified_within_10": None},
    ]  # fmt: skip


def test_ablation_figure_has_a_bar_per_robot_and_partner():
    fig = plot_ablation(_ablation(), within=10)
    left, right = fig.axes
    assert [t.get_text() for t in left.get_xticklabels()] == ["follower", "pauser"]
    heights = [p.get_height() for p in left.patches]
    assert heights == pytest.approx([1.0, 0.95, 0.0, 0.1])
    # The robot without a belief has no identification bars; the values label the bars above 0.
    visible = [p.get_height() for p in right.patches if p.get_visible()]
    assert visible == pytest.approx([0.9, 0.7])
    assert [t.get_text() for t in left.texts] == ["1.00", "0.95", "0.10"]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["landmarks", "blind"]
    plt.close(fig)
    with pytest.raises(ValueError, match=r"^summary: got a table without \['success_rate'\]"):
        plot_ablation([{"robot": "a", "partner": "b", "identified_within_10": 0.1}])


def test_ablation_figure_draws_steps_and_intervals():
    rows = [
        {"robot": "landmarks", "partner": "follower", "success_rate": 1.0,
         "success_rate_ci": [1.0, 1.0], "mean_steps": 36.0, "mean_steps_ci": [34.0, 38.5],
         "identified_within_10": 0.9},
        {"robot": "reactive", "partner": "follower", "success_rate": 0.9,
         "success_rate_ci": [0.85, 0.95], "mean_steps": 50.0, "mean_steps_ci": [47.0, 53.0],
         "identified_within_10": None},
        {"robot": "shuffled_landmarks", "partner": "follower", "success_rate": 0.0,
         "success_rate_ci": [0.0, 0.0], "mean_steps": None, "mean_steps_ci": None,
         "identified_within_10": 0.0},
    ]  # fmt: skip
    fig = plot_ablation(rows, within=10)
    success, steps, ident = fig.axes
    assert steps.get_ylabel() == "steps" and success.get_xlabel() == "simulated person"
    visible = [p.get_height() for p in steps.patches if p.get_visible()]
    assert visible == pytest.approx([36.0, 50.0])
    # Each panel with intervals carries error bars spanning [lo, hi].
    segments = [seg for coll in steps.collections for seg in coll.get_segments()]
    spans = sorted((round(s[:, 1].min(), 6), round(s[:, 1].max(), 6)) for s in segments)
    assert spans[:2] == [(34.0, 38.5), (47.0, 53.0)]
    colors = [p.get_facecolor() for p in success.patches]
    assert colors[0] != colors[1]
    plt.close(fig)
