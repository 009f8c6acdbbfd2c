"""The episodes' game loop steps without re-checking what it made: the same games as ``step``."""

from __future__ import annotations

import numpy as np
import pandas as pd

from stratexplain.tasks.maze import episodes
from stratexplain.tasks.maze.game import ACTIONS, MazeState, apply_step, initial_state, step


def test_apply_step_is_step_on_valid_states_and_moves():
    rng = np.random.default_rng(0)
    state = initial_state()
    for _ in range(400):
        a_h, a_r = (int(a) for a in rng.choice(sorted(ACTIONS), size=2))
        checked = step(state, (a_h, a_r), max_steps=150)
        assert apply_step(state, a_h, a_r, 150) == checked
        state = checked.state if not (checked.success or checked.truncated) else initial_state()
    assert isinstance(state, MazeState)


def test_the_ablation_s_games_are_those_of_the_checked_step(demo_landmarks, monkeypatch):
    settings = {"n_games": 8, "partners": ["follower", "switcher"], "seed": 0,
                "robots": ["landmarks", "reactive", "eq3_first_landmark"]}  # fmt: skip
    fast = episodes.ablation(demo_landmarks, progress=True, **settings)
    monkeypatch.setattr(
        episodes,
        "apply_step",
        lambda state, a_h, a_r, max_steps, layout: step(state, (a_h, a_r), max_steps, layout),
    )
    checked = episodes.ablation(demo_landmarks, **settings)
    pd.testing.assert_frame_equal(fast, checked)
    assert len(fast) == 3 * 2 * 8
