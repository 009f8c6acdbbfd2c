"""Social navigation in words: the game description and state descriptions, from the scenario."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from stratexplain.narration import LANDMARK_INSTRUCTION, landmark_prompt
from stratexplain.tasks import socialnav
from stratexplain.tasks.socialnav import SocialNavWords


@pytest.fixture(scope="module")
def nav() -> SocialNavWords:
    # The nominal scenario given explicitly, so this test does not need the solver's module.
    return SocialNavWords(
        starts=((-3.0, 0.0), (-0.1, 3.0), (0.1, -3.0)), goals=((3.0, 0.0), (-0.1, -3.0), (0.1, 3.0)),
        headings=(0.0, -math.pi / 2, math.pi / 2), speeds=(0.05, 0.1, 0.1),
        min_distance=1.2, speed_range=(-0.05, 2.0), horizon=10.0,
    )  # fmt: skip


def test_socialnav_description_lists_agents_starts_goals_and_rules(nav):
    text = nav.game_description()
    agents = re.findall(
        r"^- Agent (\d) is at \(([-\d.]+), ([-\d.]+)\), heading (\w+) at [\d.]+ m/s; its goal is \(([-\d.]+), ([-\d.]+)\)$",
        text,
        re.M,
    )
    assert [a[0] for a in agents] == ["1", "2", "3"]
    for (_, x, y, heading, gx, gy), start, goal, expected in zip(
        agents, nav.starts, nav.goals, ("east", "south", "north"), strict=True
    ):
        assert (float(x), float(y)) == pytest.approx(start, abs=0.05)
        assert (float(gx), float(gy)) == pytest.approx(goal, abs=0.05)
        assert heading == expected
    assert "more than 1.2 m away from every other agent" in text
    assert "agents 2 and 3 travel towards each other" in text
    assert "agents 1 and 2 travel across each other's path" in text
    assert "one agent goes first while the other yields" in text and "left or right side" in text


def test_socialnav_defaults_come_from_the_task_module():
    words = SocialNavWords()
    assert words.goals == tuple(tuple(g) for g in socialnav.NOMINAL.goals)
    assert words.min_distance == socialnav.NOMINAL.proximity
    assert words.horizon == pytest.approx(socialnav.NOMINAL.duration)


def test_socialnav_landmark_prompt(nav):
    b = [-3, 0, 0.05, 0, -0.1, 3, 0.1, -math.pi / 2, 0.1, -3, 0.1, math.pi / 2]
    c = np.array(b).reshape(3, 4) + [[1.5, 0.2, 0.5, 0.8], [0, -1, 0.2, 0], [0, 1, 0.2, 0]]
    prompt = landmark_prompt(nav, b, c)
    assert "In State B, Agent 1 is at (-3.0, 0.0), heading east at 0.05 m/s." in prompt
    assert "Agent 1 is at (-1.5, 0.2), heading north-east at 0.55 m/s." in prompt
    assert prompt.endswith(LANDMARK_INSTRUCTION)


def test_the_task_speaks_with_its_own_scenario():
    task = socialnav.SocialNavigation()
    assert task.game_description() == SocialNavWords(scenario=task.scenario).game_description()
    x0 = task.scenario.x0
    assert task.describe_state(x0).startswith("Agent 1 is at (-3.0, 0.0), heading east")
    moved = socialnav.Scenario(starts=np.asarray(task.scenario.starts) + [[0.0, 1.0, 0, 0]] * 3)
    assert "(-3.0, 1.0)" in socialnav.SocialNavigation(scenario=moved).game_description()


def test_invalid_states_are_rejected_with_the_parameter_named():
    with pytest.raises(ValueError, match="state"):
        SocialNavWords(
            starts=((0, 0), (1, 1), (2, 2)),
            goals=((1, 0), (0, 1), (2, 0)),
            headings=(0, 0, 0),
            speeds=(0, 0, 0),
            min_distance=1.0,
            speed_range=(0, 1),
            horizon=5.0,
        ).describe_state(np.zeros(8))
