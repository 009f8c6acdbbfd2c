"""Pictures of the maze: states, whole games, and the events they mark."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.tasks import maze
from stratexplain.tasks.maze.demos import demonstrations


def test_drawing_states_and_games():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    small = demonstrations(n=4, seed=0)
    fig, axes = plt.subplots(1, 2)
    maze.TASK.draw_state(small.trajectories[0][10], ax=axes[0])
    maze.TASK.draw_trajectory(
        small.trajectories[0], ax=axes[1], title="x", frame_color="#000000", legend=True
    )
    # The cells are one image, the floor grid one line collection, the objects and players patches.
    assert len(axes[0].images) == 1 and len(axes[0].collections) == 1
    assert len(axes[0].patches) >= 8 and len(axes[1].lines) >= 2
    plt.close(fig)
    events = maze.trajectory_events(small.trajectories[0])
    assert [e[2] for e in events if e[2].startswith("J")] and events[-1][2].startswith("E")
    with pytest.raises(ValueError, match=r"state\.h: got \(0, 0\)"):
        maze.draw_state(np.array([0, 0, 0, 7, 5, 0]))


def test_fig4_s_landmark_names_are_legible_and_clear_of_the_icons():
    """Fig. 4's names were about 6 px high at notebook width and sat on the buttons and jewels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from stratexplain.plotting import NOTEBOOK_WIDTH_PX, strategy_clusters_figure

    games = demonstrations(n=4, seed=0).trajectories
    fig, _, right = strategy_clusters_figure(4)
    for ax, game in zip(right, games, strict=True):
        maze.TASK.draw_trajectory(game, ax=ax, title="1: a strategy", frame_color="#000000")
    dpi = NOTEBOOK_WIDTH_PX / fig.get_size_inches()[0]  # as a notebook shows it
    fig.set_dpi(dpi)
    renderer = fig.canvas.get_renderer()
    fig.canvas.draw()
    names = set(maze.draw.label_cells())
    assert len(names) == 8
    for ax in right:
        labels = [t for t in ax.texts if t.get_text() in names]
        assert {t.get_text() for t in labels} == names
        for text in labels:
            pixels = text.get_fontsize() * dpi / 72
            assert pixels >= 11, f"{text.get_text()}: {pixels:.1f} px at notebook width"
        boxes = [t.get_window_extent(renderer) for t in labels]
        assert min(b.height for b in boxes) >= 8
        whole = ax.get_window_extent(renderer)
        icons = [
            a.get_window_extent(renderer)
            for a in ax.get_children()
            if isinstance(a, Patch) and a is not ax.patch
        ]
        icons = [b for b in icons if b.width < whole.width / 2]  # not the strategy's frame
        assert len(icons) >= 12  # exits, buttons, doors, jewels, four player discs
        for text, box in zip(labels, boxes, strict=True):
            covered = [b for b in icons if box.overlaps(b)]
            assert not covered, f"{text.get_text()} overlaps {covered}"
            others = [b for b in boxes if b is not box and box.overlaps(b)]
            assert not others, f"{text.get_text()} overlaps another name"
    plt.close(fig)
