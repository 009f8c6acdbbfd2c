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
