"""Drawing social navigation: paths, start triangles and goal diamonds in the agents' colours."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest

from stratexplain.style import agent_color
from stratexplain.tasks import socialnav as sn


def test_drawing(nominal):
    task = sn.SocialNavigation()
    fig, (a, b) = plt.subplots(1, 2)
    task.draw_trajectory(nominal.xs, ax=a)
    task.draw_state(nominal.xs[50], ax=b)
    assert len(a.lines) == 3 + 3 + 3  # per agent its path and start triangle, then the goals
    markers = {line.get_marker() for line in a.lines[1::2]}
    assert "D" in markers and any(isinstance(m, tuple) and m[0] == 3 for m in markers)
    paths = a.lines[0:6:2]
    assert [line.get_color() for line in paths] == [agent_color(x) for x in sn.AGENTS]
    plt.close(fig)
    with pytest.raises(ValueError, match="trajectory"):
        task.draw_trajectory(np.zeros((5, 4)))


def test_drawing_options_leave_out_starts_and_goals(nominal):
    fig, ax = plt.subplots()
    sn.draw.draw_trajectory(nominal.xs, sn.NOMINAL.goal_array, ax=ax, starts=False, goals=False)
    assert len(ax.lines) == 3
    low, high = ax.get_xlim()
    assert low <= -4.0 and high >= 4.0
    plt.close(fig)
