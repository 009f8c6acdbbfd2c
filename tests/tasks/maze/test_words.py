"""The maze in words: game description and state descriptions, checked against the layout."""

from __future__ import annotations

import re

import numpy as np
import pytest

from stratexplain.narration import LANDMARK_INSTRUCTION, game_description_prompt, landmark_prompt
from stratexplain.tasks.maze import TASK
from stratexplain.tasks.maze.game import LAYOUT, MazeLayout, MazeState
from stratexplain.tasks.maze.words import MazeWords

RC = r"row (\d+), column (\d+)"


def cell(match: re.Match, offset: int = 0) -> tuple[int, int]:
    return int(match.group(1 + offset)), int(match.group(2 + offset))


@pytest.fixture(scope="module")
def description() -> str:
    return MazeWords().game_description()


def test_grid_size_and_origin_come_from_the_layout(description):
    rows, cols = LAYOUT.shape
    assert f"grid of {rows} rows and {cols} columns" in description
    assert "row 0, column 0 is the top left corner" in description
    assert f"from 0 at the top to {rows - 1} at the bottom" in description


def test_every_object_is_listed_with_its_layout_cell(description):
    listed = {
        m.group(1): cell(m, 1)
        for m in re.finditer(rf"^- (\w+) is [^\n]*? at {RC}$", description, re.M)
    }
    expected = {"H": LAYOUT.starts[0], "R": LAYOUT.starts[1]}
    for prefix, cells in (
        ("J", LAYOUT.jewels),
        ("D", LAYOUT.doors),
        ("B", LAYOUT.buttons),
        ("E", LAYOUT.exits),
    ):
        expected.update({f"{prefix}{i}": c for i, c in enumerate(cells, start=1)})
    assert listed == expected
    # Our convention, not the paper's 1-indexed (and partly shifted) positions.
    assert listed["R"] == (7, 5) and listed["J2"] == (7, 1) and listed["D2"] == (6, 1)


def test_objects_are_named_upper_and_lower_by_their_rows(description):
    for kind, cells in (
        ("jewel", LAYOUT.jewels),
        ("door", LAYOUT.doors),
        ("button", LAYOUT.buttons),
        ("exit", LAYOUT.exits),
    ):
        upper = min(cells)  # the smaller row
        match = re.search(rf"the upper {kind} at {RC}", description)
        assert match and cell(match) == upper, kind


def test_walls_are_listed_row_by_row(description):
    walls = np.zeros(LAYOUT.shape, dtype=bool)
    for m in re.finditer(r"^- row (\d+): columns ([\d, ]+)$", description, re.M):
        walls[int(m.group(1)), [int(c) for c in m.group(2).split(", ")]] = True
    np.testing.assert_array_equal(walls, LAYOUT.walls)


def test_rules_pair_each_jewel_with_its_door_and_button(description):
    rules = description.split("Rules of the game.")[1]
    behind = re.findall(rf"jewel \({RC}\) lies behind the \w+ door \({RC}\)", rules)
    assert {((int(a), int(b)), (int(c), int(d))) for a, b, c, d in behind} == set(
        zip(LAYOUT.jewels, LAYOUT.doors, strict=True)
    )
    opens = re.findall(rf"the (\w+) button \({RC}\) opens the (\w+) door", rules)
    for where, r, c, door_where in opens:
        i = LAYOUT.buttons.index((int(r), int(c)))
        assert where == door_where
        assert re.search(
            rf"the {door_where} door \(row {LAYOUT.doors[i][0]}, column {LAYOUT.doors[i][1]}\)",
            rules,
        )
    assert len(opens) == 2
    exits = {cell(m) for m in re.finditer(rf"exit \({RC}\)", rules)}
    assert exits == set(LAYOUT.exits)


@pytest.mark.parametrize(
    "phrase",
    [
        "A door is open only while a player stands on its button",
        "A closed door cannot be entered, but a player already in a doorway can always step out",
        "both players move at the same time, one cell up, down, left or right, or stay",
        "never share a cell or swap places",
        "A player collects a jewel by stepping onto it and carries it",
        "cannot collect the other one",
        "each carrying a jewel, stand on different exits at the same time",
    ],
)
def test_rules_state_each_rule_of_the_game(description, phrase):
    assert phrase in description


def test_the_prompt_follows_a_changed_layout():
    text = """\
*******
*f o #*
*    d*
*p  P *
*d    *
*#  of*
*******"""
    layout = MazeLayout.from_map(
        text,
        jewels=((1, 5), (5, 1)),
        doors=((2, 5), (4, 1)),
        buttons=((1, 3), (5, 4)),
        exits=((1, 1), (5, 5)),
    )
    description = MazeWords(layout, max_steps=80).game_description()
    assert "grid of 7 rows and 7 columns" in description
    assert "- J2 is the lower jewel at row 5, column 1" in description
    assert "- H is Player H, the human, at row 3, column 1" in description
    assert "- row 1: columns 0, 6" in description
    assert "within 80 steps" in description


def test_landmark_prompt_describes_both_states_then_asks():
    words = MazeWords()
    b = MazeState(h=(2, 3), r=(7, 5))
    c = MazeState(h=(1, 4), r=(3, 8), r_jewel=1)
    prompt = landmark_prompt(TASK, b, c)
    assert prompt.endswith(LANDMARK_INSTRUCTION)
    assert LANDMARK_INSTRUCTION.startswith(
        "Describe succinctly (<15 words) and intuitively in present tense"
    )
    state_b, state_c = prompt.split("State C.", 1)
    assert "H is at row 2, column 3." in state_b and "R is at row 7, column 5." in state_b
    assert "H is on the upper button at row 1, column 4." in state_c
    assert "R is in the upper doorway at row 3, column 8, carrying the upper jewel." in state_c
    assert "The upper door is open; the lower door is closed." in state_c
    # State vectors give the same prompt as states.
    assert landmark_prompt(TASK, [2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1]) == prompt
    assert landmark_prompt(words, b, c) == prompt


def test_a_collected_jewels_cell_is_its_pocket():
    s = MazeState(h=(2, 8), r=(1, 4), h_jewel=1)
    assert (
        MazeWords().describe_player(s, "H")
        == "H is in the upper jewel's pocket at row 2, column 8, carrying the upper jewel."
    )
    assert MazeWords().describe_player(
        MazeState(h=(8, 8), r=(1, 1), h_jewel=2, r_jewel=1), "R"
    ) == ("R is on the upper exit at row 1, column 1, carrying the upper jewel.")


def test_invalid_states_are_rejected_with_the_parameter_named():
    with pytest.raises(ValueError, match="vector"):
        MazeWords().describe_state([1, 2, 3])


def test_the_task_speaks_with_its_layout():
    assert game_description_prompt(TASK) == MazeWords(TASK.layout).game_description()
    assert TASK.describe_state([2, 3, 0, 7, 5, 0]) == MazeWords().describe_state([2, 3, 0, 7, 5, 0])
