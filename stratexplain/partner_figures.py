"""Figures and tables of the robot partner's games with simulated people.

Paper: Sec. VI-B.
Guide: docs/robot-partner.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from stratexplain._validation import fail as _fail
from stratexplain.partner import PartnerEpisode
from stratexplain.style import agent_color, strategy_color

__all__ = [
    "LINE_STYLES",
    "ROBOT_COLORS",
    "plot_ablation",
    "plot_belief_over_time",
    "plot_steps_and_identification",
]

LINE_STYLES: dict[str, str] = {"follower": "-", "random": "--", "switcher": "-.", "pauser": ":"}
"""The line style of each kind of simulated person (any other kind: solid)."""


def plot_steps_and_identification(
    records: pd.DataFrame,
    names: Mapping[int, str],
    partners: Sequence[str],
    within: int,
) -> Figure:
    """Two panels over a sweep of games: steps to finish, and when the belief was right for good.

    Left, a box plot of the steps of the successful games for every kind of partner, one box per
    explained strategy in its colour; the title gives the overall success rate. Right, for every
    kind of partner, the share of its games whose belief's top strategy was the one played from
    step ``t`` to the end (:func:`stratexplain.partner.steps_until_identified`), with guides at
    90 % and at step ``within``.

    Parameters
    ----------
    records : DataFrame
        One row per game (:meth:`~stratexplain.partner.PartnerEpisode.to_record`): ``partner``,
        ``explained``, ``success``, ``steps`` and ``identified_at``.
    names : mapping of int to str
        The explained strategies to show and their names (the legend).
    partners : sequence of str
        The kinds of partner, in order along the x axis.
    within : int
        The step of the vertical guide; the right panel runs to ``max(2 * within, 30)``.

    Returns
    -------
    Figure
    """
    strategies = list(names)
    if not strategies:
        raise _fail("names", "no strategies", "at least one strategy")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    ax = axes[0]
    width = 0.8 / len(strategies)
    for j, s in enumerate(strategies):
        data = [
            records[
                (records["partner"] == p) & (records["explained"] == int(s)) & records["success"]
            ]["steps"]
            for p in partners
        ]
        pos = np.arange(len(partners)) + (j - (len(strategies) - 1) / 2) * width
        parts = ax.boxplot(
            data, positions=pos, widths=width * 0.9, patch_artist=True, showfliers=False
        )
        for box in parts["boxes"]:
            box.set(facecolor=strategy_color(int(s)), alpha=0.75)
        for line in parts["medians"]:
            line.set(color="black")
        ax.plot([], [], "s", color=strategy_color(int(s)), label=names[s])
    ax.set_xticks(range(len(partners)), list(partners))
    ax.set_ylabel("steps to finish")
    ax.set_title(
        f"Steps to finish (success {records['success'].mean():.0%} of {len(records)} games)"
    )
    ax.legend(fontsize=8, ncol=2)
    ax = axes[1]
    horizon = np.arange(0, max(2 * within, 30) + 1)
    for p in partners:
        at = records[records["partner"] == p]["identified_at"]
        ax.plot(
            horizon,
            [(at <= t).mean() for t in horizon],
            label=p,
            lw=1.8,
            color="black",
            ls=LINE_STYLES.get(p, "-"),
        )
    ax.axhline(0.9, color="gray", ls=":", lw=1)
    ax.axvline(within, color="gray", ls=":", lw=1)
    ax.set_xlabel("step")
    ax.set_ylabel("share of games with the belief right for good")
    ax.set_title("When the belief finds the person's strategy")
    ax.legend(fontsize=8)
    return fig


def plot_belief_over_time(
    episode: PartnerEpisode,
    names: Mapping[int, str],
    events: Sequence[tuple[int, str, str]] = (),
    title: str | None = None,
) -> Figure:
    """The robot's belief over the strategies at every step of one game, and what it followed.

    The upper panel has one line per strategy, a dashed line in the agent's colour at every event
    and a dotted black line at the step from which the belief was right for good; the bar below
    shows, step by step, the colour of the strategy the robot followed.

    Parameters
    ----------
    episode : PartnerEpisode
    names : mapping of int to str
        Each strategy's name, by its index in the belief.
    events : sequence of (int, str, str)
        ``(step, agent, text)`` to mark, e.g. ``(12, "H", "H takes J1")``.
    title : str, optional
        Default: who was told which strategy, what it played and how long the game took.

    Returns
    -------
    Figure
    """
    fig, (ax, bar) = plt.subplots(
        2, 1, figsize=(7, 3.8), sharex=True, gridspec_kw={"height_ratios": [5, 0.6]}
    )
    steps = np.arange(len(episode.beliefs))
    for s, name in names.items():
        ax.plot(steps, episode.beliefs[:, int(s)], color=strategy_color(int(s)), lw=2, label=name)
    for t, agent, text in events:
        ax.axvline(t, color=agent_color(agent), ls="--", lw=1)
        ax.text(t + 0.3, 1.02, text, fontsize=8, color=agent_color(agent))
    if episode.identified_at is not None:
        ax.axvline(episode.identified_at, color="black", ls=":", lw=1)
    ax.set_ylim(0, 1.1)
    ax.set_ylabel("belief")
    if title is None:
        title = (
            f"{episode.partner} told {names[episode.explained]}, played "
            f"{names[episode.played]}; finished in {episode.steps} steps"
        )
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="center right")
    for t, s in enumerate(episode.followed):
        bar.axvspan(t, t + 1, color=strategy_color(int(s)), lw=0)
    bar.set_yticks([])
    bar.set_ylabel("robot", rotation=0, ha="right", va="center")
    bar.set_xlabel("step")
    bar.set_xlim(0, len(episode.beliefs) - 1)
    return fig


ROBOT_COLORS: dict[str, str] = {
    "landmarks": "#0072B2",
    "wrong_landmarks": "#D55E00",
    "shuffled_landmarks": "#CC79A7",
    "eq3_first_landmark": "#E69F00",
    "reactive": "#009E73",
    "no_landmarks": "#8C8C8C",
}
"""The colour of each robot of the ablation (any other robot: the default colour cycle)."""


def _interval_errors(values: list[float], intervals: list[Any]) -> np.ndarray | None:
    """Error-bar lengths ``(2, n)`` below and above each value from its ``[lo, hi]``."""
    if all(iv is None for iv in intervals):
        return None
    err = np.zeros((2, len(values)))
    for m, (v, iv) in enumerate(zip(values, intervals, strict=True)):
        if iv is not None and not np.isnan(v):
            err[:, m] = [max(v - float(iv[0]), 0.0), max(float(iv[1]) - v, 0.0)]
    return err


def plot_ablation(summary: Sequence[Mapping[str, Any]] | pd.DataFrame, within: int = 10) -> Figure:
    """Grouped bars of the ablation: success rate, mean steps (when given) and identification.

    One group per kind of partner, one bar per kind of robot (in the order of first appearance,
    in the figure's legend, coloured by :data:`ROBOT_COLORS`), labelled with its value when above
    0; a robot without a belief gets no identification bar, a robot without a successful game no
    steps bar. Where the summary has ``success_rate_ci`` and ``mean_steps_ci`` (``[lo, hi]``) the
    bars carry them as error bars.

    Parameters
    ----------
    summary : list of dict or DataFrame
        :func:`stratexplain.partner.ablation_summary`: ``robot``, ``partner``, ``success_rate``
        and ``identified_within_<within>``; optionally ``mean_steps`` and the intervals.
    within : int

    Returns
    -------
    Figure
        Two panels (success, identification), or three with ``mean_steps`` (success, steps,
        identification).
    """
    frame = pd.DataFrame(list(summary) if not isinstance(summary, pd.DataFrame) else summary)
    column = f"identified_within_{int(within)}"
    missing = [c for c in ("robot", "partner", "success_rate", column) if c not in frame]
    if frame.empty or missing:
        raise _fail("summary", f"a table without {missing or 'rows'}", "ablation_summary's records")
    robots = list(dict.fromkeys(frame["robot"]))
    partners = list(dict.fromkeys(frame["partner"]))
    width = 0.8 / len(robots)
    panels = [("success_rate", "Success rate", "share of games", "success_rate_ci")]
    if "mean_steps" in frame:
        panels.append(("mean_steps", "Mean steps (successful games)", "steps", "mean_steps_ci"))
    panels.append((column, f"Belief right from step {int(within)} on", "share of games", None))
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 3.6))
    for ax, (col, title, ylabel, ci) in zip(axes, panels, strict=True):
        top = 0.0
        for j, robot in enumerate(robots):
            rows = frame[frame["robot"] == robot].set_index("partner")
            values = [rows[col].get(p) for p in partners]
            x = np.arange(len(partners)) + (j - (len(robots) - 1) / 2) * width
            heights = [np.nan if v is None or pd.isna(v) else float(v) for v in values]
            intervals = [rows[ci].get(p) if ci and ci in rows else None for p in partners]
            intervals = [
                iv if isinstance(iv, list | tuple | np.ndarray) else None for iv in intervals
            ]
            err = _interval_errors(heights, intervals) if ci else None
            color = ROBOT_COLORS.get(str(robot), f"C{j}")
            bars = ax.bar(
                x, np.nan_to_num(heights), width * 0.9, label=robot, color=color,
                yerr=err, error_kw={"elinewidth": 0.8, "capsize": 1.5, "ecolor": "#333333"},
            )  # fmt: skip
            finite = [h for h in heights if not np.isnan(h)]
            top = max([top, *finite, *[float(iv[1]) for iv in intervals if iv is not None]])
            for bar, h in zip(bars, heights, strict=True):
                if np.isnan(h):
                    bar.set_visible(False)
                elif h > 0:
                    label = f"{h:.2f}" if col != "mean_steps" else f"{h:.0f}"
                    ax.text(
                        bar.get_x() + bar.get_width() / 2, h, label,
                        ha="center", va="bottom", fontsize=5,
                    )  # fmt: skip
        ax.set_xticks(range(len(partners)), partners)
        ax.set_ylim(0, 1.12 if col != "mean_steps" else 1.15 * max(top, 1.0))
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.set_xlabel("simulated person")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=len(robots), fontsize=8, frameon=False)
    fig.subplots_adjust(top=0.8, wspace=0.3)
    return fig
