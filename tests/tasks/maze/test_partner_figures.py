"""Figures of the maze's robot partner: the belief over a game, the game as frames."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest
from matplotlib.figure import Figure

from stratexplain.tasks.maze.draw import trajectory_events
from stratexplain.tasks.maze.episodes import play_episode
from stratexplain.tasks.maze.partner_figures import (
    STRATEGY_NAMES,
    plot_episode_belief,
    plot_episode_frames,
)

NAMES = {0: "first", 1: "second", 2: "third", 3: "fourth"}


@pytest.fixture(scope="module")
def episode(demo_landmarks):
    return play_episode(demo_landmarks, 0, "switcher", seed=3)


def test_strategy_names_are_the_planner_short_names():
    assert STRATEGY_NAMES == {0: "HJ1-RJ2", 1: "RJ2-HJ1", 2: "RJ1-HJ2", 3: "HJ2-RJ1"}


def test_episode_belief_names_the_clusters_and_marks_the_jewel_pickups(episode):
    fig = plot_episode_belief(episode, NAMES)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == list(NAMES.values())
    pickups = [f"{a} takes {j}" for _, a, j in trajectory_events(episode.states) if j[0] == "J"]
    assert [t.get_text() for t in ax.texts] == pickups and len(pickups) == 2
    assert ax.get_title().startswith("switcher told first, played ")
    assert ax.get_ylabel() == "belief" and fig.axes[1].get_xlabel() == "step"
    plt.close(fig)
    default = plot_episode_belief(episode)
    legend = [t.get_text() for t in default.axes[0].get_legend().get_texts()]
    assert legend == [f"cluster {i}" for i in range(4)]
    plt.close(default)


def test_episode_frames_titles_every_frame_with_the_robot_cluster(episode):
    fig = plot_episode_frames(episode, n_frames=8, names=NAMES)
    titled = [ax for ax in fig.axes if ax.get_title()]
    assert len(fig.axes) == 8 and len(titled) == 8
    assert titled[0].get_title() == f"t = 0\nrobot: {NAMES[int(episode.followed[0])]}"
    assert titled[-1].get_title().startswith(f"t = {episode.steps}\n")
    plt.close(fig)
    three = plot_episode_frames(episode, n_frames=3)
    assert len(three.axes) == 3  # one row when five frames or fewer
    plt.close(three)
    with pytest.raises(ValueError, match=r"^n_frames: got 0; expected an integer >= 1"):
        plot_episode_frames(episode, n_frames=0)
