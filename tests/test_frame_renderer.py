"""Video frames drawn over a cached background look like frames drawn whole."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.media import FrameRenderer, render_frame, strategy_video
from stratexplain.tasks import maze
from stratexplain.tasks.socialnav.game import NOMINAL
from stratexplain.tasks.socialnav.task import SocialNavigation
from stratexplain.tasks.synthetic import SyntheticTask

SMALL = {"size": (3.0, 3.3), "dpi": 60}
MAX_DIFFERING = 0.004
"""Share of a frame's pixels that may differ from the whole frame's (antialiasing where a moving
part meets a background artist drawn above it)."""
MAX_MEAN = 0.5
"""Mean absolute difference per channel, out of 255."""


def difference(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    assert a.shape == b.shape and a.dtype == b.dtype == np.uint8
    d = np.abs(a.astype(int) - b.astype(int))
    return float((d.max(axis=-1) > 0).mean()), float(d.mean())


@pytest.fixture(scope="module")
def maze_game():
    return maze.TASK.dataset(4, seed=1).trajectories[0]


def test_maze_frames_look_like_whole_frames(maze_game):
    renderer = FrameRenderer(maze.TASK, maze_game, title="Strategy 1", **SMALL)
    assert renderer.blits
    worst = []
    for t, state in enumerate(maze_game):
        caption = "Landmark 1: H stands on B1" if t % 7 == 3 else None
        fast = renderer.frame(state, caption=caption)
        whole = render_frame(maze.TASK, state, caption=caption, title="Strategy 1", **SMALL)
        worst.append(difference(fast, whole))
    differing, mean = np.max(worst, axis=0)
    assert differing <= MAX_DIFFERING and mean <= MAX_MEAN, (differing, mean)
    # the frames are of different states: the bound is not met by frames that are all alike
    first, last = renderer.frame(maze_game[0]), renderer.frame(maze_game[-1])
    assert difference(first, last)[0] > 2 * MAX_DIFFERING


def test_socialnav_frames_look_like_whole_frames():
    task = SocialNavigation()
    # states inside the square every frame shows, so the whole frames have the same axes
    steps = np.linspace(0.0, 1.0, 12)[:, None]
    game = NOMINAL.x0 + steps * np.tile([0.8, -0.3, 0.0, 0.4], 3)
    renderer = FrameRenderer(task, game, title="Strategy 2", **SMALL)
    assert renderer.blits
    for state in game[::3]:
        fast = renderer.frame(state)
        whole = render_frame(task, state, title="Strategy 2", **SMALL)
        differing, mean = difference(fast, whole)
        assert differing <= MAX_DIFFERING and mean <= MAX_MEAN, (differing, mean)


def test_a_task_that_does_not_split_its_picture_gets_whole_frames():
    task = SyntheticTask(n_strategies=2)
    renderer = FrameRenderer(task, title="t", **SMALL)
    assert not renderer.blits
    state = np.linspace(-1, 1, 4)
    np.testing.assert_array_equal(
        renderer.frame(state, caption="c"),
        render_frame(task, state, caption="c", title="t", **SMALL),
    )


class Zooming:
    """A task whose moving parts change the axes' limits: such a frame is drawn whole."""

    def draw_state(self, state, ax, **options):
        self.draw_background(None, ax)
        return self.draw_moving(state, ax)

    def draw_background(self, states, ax, **options):
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        return ax

    def draw_moving(self, state, ax, **options):
        ax.plot([state[0]], [state[1]], "o")
        if state[0] > 1:
            ax.set_xlim(0, state[0] + 1)
        return ax


def test_a_frame_whose_moving_parts_change_the_limits_is_drawn_whole():
    task = Zooming()
    renderer = FrameRenderer(task, **SMALL)
    inside, outside = np.array([0.5, 0.5]), np.array([3.0, 0.5])
    renderer.frame(inside)
    np.testing.assert_array_equal(renderer.frame(outside), render_frame(task, outside, **SMALL))
    # and the background is still the first one's afterwards
    differing, _ = difference(renderer.frame(inside), render_frame(task, inside, **SMALL))
    assert differing <= MAX_DIFFERING


def test_strategy_video_frames_are_the_renderers(maze_game):
    from stratexplain.landmarks import Landmark

    middle = len(maze_game) // 2
    state = maze_game[middle]
    feature = maze.TASK.discretize(state[None])[0]
    landmark = Landmark(0, 0, 1.0, 0.5, state, feature, 0, middle, 1)
    video = strategy_video(maze.TASK, maze_game, [landmark], fps=2, freeze_seconds=1.0, title="s")
    assert len(video.frames) == len(maze_game)
    assert len(video.landmark_frames) == len(maze_game) + 2
    whole = render_frame(maze.TASK, maze_game[0], title="s")
    assert difference(video.frames[0], whole)[0] <= MAX_DIFFERING
