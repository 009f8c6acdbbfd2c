"""Figures of the maze's robot partner: the belief over one game, and the game as frames.

Paper: Sec. VI-B.
Guide: docs/robot-partner.md.
"""

from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from stratexplain._validation import check_int
from stratexplain.partner import PartnerEpisode
from stratexplain.partner_figures import plot_belief_over_time
from stratexplain.style import strategy_color
from stratexplain.tasks.maze.draw import draw_state, trajectory_events
from stratexplain.tasks.maze.game import LAYOUT, MazeLayout
from stratexplain.tasks.maze.planner import Strategy

__all__ = ["STRATEGY_NAMES", "plot_episode_belief", "plot_episode_frames"]

STRATEGY_NAMES: dict[int, str] = {int(s): s.short_name for s in Strategy}
"""The maze planner's strategies by their value: ``{0: "HJ1-RJ2", ...}`` (the demonstrations'
labels; the robot's belief runs over the strategy clusters instead)."""


def _names(episode: PartnerEpisode, names: Mapping[int, str] | None) -> dict[int, str]:
    k = episode.beliefs.shape[1]
    if names is None:
        return {i: f"cluster {i}" for i in range(k)}
    return {int(i): str(n) for i, n in names.items()}


def plot_episode_belief(
    episode: PartnerEpisode, names: Mapping[int, str] | None = None, layout: MazeLayout = LAYOUT
) -> Figure:
    """The belief over the strategy clusters at every step of a maze game, with the jewel pickups.

    :func:`stratexplain.partner_figures.plot_belief_over_time` with a marker, in the player's
    colour, at every step at which a player picks up a jewel.

    Parameters
    ----------
    episode : PartnerEpisode
        A maze game (:func:`~stratexplain.tasks.maze.episodes.play_episode`).
    names : mapping of int to str, optional
        Each cluster's name by its index in the belief.
    layout : MazeLayout

    Returns
    -------
    Figure
    """
    pickups = [
        (t, agent, f"{agent} takes {landmark}")
        for t, agent, landmark in trajectory_events(episode.states, layout)
        if landmark.startswith("J")
    ]
    return plot_belief_over_time(episode, _names(episode, names), events=pickups)


def plot_episode_frames(
    episode: PartnerEpisode,
    n_frames: int = 8,
    names: Mapping[int, str] | None = None,
    layout: MazeLayout = LAYOUT,
) -> Figure:
    """A strip of evenly spaced states of a maze game, each titled with the cluster the robot played.

    Parameters
    ----------
    episode : PartnerEpisode
        A maze game.
    n_frames : int
        How many states to show (>= 1; fewer when the game is shorter), in two rows when more
        than five.
    names : mapping of int to str, optional
        Each cluster's name by its index.
    layout : MazeLayout

    Returns
    -------
    Figure
        One axes per frame, titled with the step and the strategy the robot followed then, in
        that strategy's colour; unused axes are switched off.
    """
    n_frames = check_int("n_frames", n_frames, low=1)
    named = _names(episode, names)
    times = np.unique(np.linspace(0, episode.steps, n_frames).round().astype(int))
    n_cols = int(np.ceil(len(times) / 2)) if len(times) > 5 else len(times)
    n_rows = int(np.ceil(len(times) / n_cols))
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(2.6 * n_cols, 2.9 * n_rows), squeeze=False)
    for ax in axes.flat[len(times) :]:
        ax.axis("off")
    for ax, t in zip(axes.flat, times, strict=False):
        followed = int(episode.followed[min(t, episode.steps - 1)])
        draw_state(episode.states[t], ax=ax, labels=False, layout=layout)
        ax.set_title(
            f"t = {t}\nrobot: {named.get(followed, 'final goal')}",
            fontsize=9,
            color=strategy_color(followed) if followed >= 0 else "black",
        )
    return fig
