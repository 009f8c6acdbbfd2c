"""The social-navigation template narrator: who goes first, who yields, the passing side."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from stratexplain.narration import word_count
from stratexplain.tasks.socialnav import SocialNavigation, SocialNavWords, narrate_socialnav

LIMIT = 15  # the prompt asks for fewer than 15 words

# -- social navigation, on hand-made states ----------------------------------------------------------

NAV = SocialNavWords(
    starts=((-3.0, 0.0), (-0.1, 3.0), (0.1, -3.0)), goals=((3.0, 0.0), (-0.1, -3.0), (0.1, 3.0)),
    headings=(0.0, -math.pi / 2, math.pi / 2), speeds=(0.05, 0.1, 0.1),
    min_distance=1.2, speed_range=(-0.05, 2.0), horizon=10.0,
)  # fmt: skip
E, S, N = 0.0, -math.pi / 2, math.pi / 2


def nav_state(*agents: tuple[float, float, float, float]) -> np.ndarray:
    return np.array(agents, dtype=float).reshape(-1)


@pytest.mark.parametrize(
    ("b", "c", "expected"),
    [
        (  # agent 1 crosses first, to its left (north); 2 and 3 slow down for it
            nav_state((-1.5, 0, 0.6, E), (-0.1, 1.5, 0.6, S), (0.1, -1.5, 0.6, N)),
            nav_state((0.8, 0.4, 0.6, E), (-0.4, 0.5, 0.2, S), (0.3, -0.9, 0.3, N)),
            "Agent 1 goes first, swerving left; agents 2 and 3 slow down and yield.",
        ),
        (  # 2 and 3 cross first, passing each other with each on the other's left; 1 waits
            nav_state((-1.5, 0, 0.5, E), (-0.1, 1.0, 0.6, S), (0.1, -1.0, 0.6, N)),
            nav_state((-1.4, 0, 0.1, E), (-0.3, -1.0, 0.6, S), (0.3, 1.0, 0.6, N)),
            "Agents 2 and 3 go first, passing on the left; agent 1 yields.",
        ),
        (  # the mirror image: they pass on the right
            nav_state((-1.5, 0, 0.5, E), (-0.1, 1.0, 0.6, S), (0.1, -1.0, 0.6, N)),
            nav_state((-1.4, 0, 0.5, E), (0.3, -1.0, 0.6, S), (-0.3, 1.0, 0.6, N)),
            "Agents 2 and 3 go first, passing on the right; agent 1 yields.",
        ),
        (  # 1 then 2 cross; 3 slows down
            nav_state((-1.0, 0, 0.6, E), (-0.1, 1.0, 0.6, S), (0.1, -2.5, 0.6, N)),
            nav_state((1.5, 0, 0.6, E), (-0.1, -0.5, 0.6, S), (0.1, -2.3, 0.2, N)),
            "Agent 1 goes first; agent 2 follows; agent 3 slows down and yields.",
        ),
        (  # 2 and 3 cross first, passing each other on the right; 1 crosses after them
            nav_state((-1.2, 0, 0.6, E), (-0.1, 0.5, 0.6, S), (0.1, -0.5, 0.6, N)),
            nav_state((0.5, 0, 0.6, E), (0.3, -1.8, 0.6, S), (-0.3, 1.8, 0.6, N)),
            "Agents 2 and 3 go first, passing on the right; agent 1 follows.",
        ),
        (  # nobody crosses yet: 1 swerves right (south), 2 and 3 speed up
            nav_state((-3, 0, 0.05, E), (-0.1, 3, 0.1, S), (0.1, -3, 0.1, N)),
            nav_state((-2, -0.3, 0.5, E), (-0.1, 2, 0.5, S), (0.1, -2, 0.5, N)),
            "Agent 1 swerves right; agents 2 and 3 speed up.",
        ),
        (  # after the crossing: everyone heads to its goal
            nav_state((1.0, 0, 0.5, E), (-0.1, -1, 0.5, S), (0.1, 1, 0.5, N)),
            nav_state((2.5, 0, 0.5, E), (-0.1, -2.5, 0.5, S), (0.1, 2.5, 0.5, N)),
            "Agents 1, 2 and 3 head to their goals.",
        ),
    ],
)
def test_socialnav_who_goes_first_who_yields_and_the_side(b, c, expected):
    assert narrate_socialnav(b, c, words=NAV) == expected
    assert word_count(expected) < LIMIT


def test_socialnav_random_pairs_are_short_and_name_agents():
    rng = np.random.default_rng(1)
    for _ in range(200):
        b = nav_state(
            *[
                (*rng.uniform(-3, 3, 2), rng.uniform(0, 1), rng.uniform(-math.pi, math.pi))
                for _ in range(3)
            ]
        )
        c = nav_state(
            *[
                (*rng.uniform(-3, 3, 2), rng.uniform(0, 1), rng.uniform(-math.pi, math.pi))
                for _ in range(3)
            ]
        )
        text = narrate_socialnav(b, c, words=NAV)
        assert 0 < word_count(text) < LIMIT and len(text.split()) < LIMIT, text
        assert re.search(r"\b[Aa]gents? [123]\b", text), text
        # Every number in the text names an agent: no positions, speeds or made-up agents.
        assert set(re.findall(r"\d+(?:\.\d+)?", text)) <= {"1", "2", "3"}, text


def test_the_task_narrates_with_its_own_words():
    task = SocialNavigation()
    b = nav_state((-1.5, 0, 0.6, E), (-0.1, 1.5, 0.6, S), (0.1, -1.5, 0.6, N))
    c = nav_state((0.8, 0.4, 0.6, E), (-0.4, 0.5, 0.2, S), (0.3, -0.9, 0.3, N))
    assert (
        task.narrate(b, c)
        == "Agent 1 goes first, swerving left; agents 2 and 3 slow down and yield."
    )
