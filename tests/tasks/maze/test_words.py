"""The maze in words: the prompts of the paper's appendix B, word for word with our coordinates."""

from __future__ import annotations

import re

import numpy as np
import pytest

from stratexplain.narration import (
    LANDMARK_FRAME,
    LANDMARK_INSTRUCTION,
    game_description_prompt,
    landmark_prompt,
)
from stratexplain.tasks.maze import TASK
from stratexplain.tasks.maze.game import LAYOUT, MazeLayout, MazeState
from stratexplain.tasks.maze.task import MazeTask
from stratexplain.tasks.maze.words import MazeWords

RC = r"row (\d+), column (\d+)"

# Appendix B of the paper, as printed (its itemize as "- " lines; its coordinates).
APPENDIX_GAME_DESCRIPTION = """\
A two-player game in a 10 by 10 grid. Row 0, column 0 is the top left corner. This is the starting state of the game.
- H represents Player 1 at row 3, column 4
- R represents Player 2 at row 7, column 6
- J1 represents the jewel at row 3, column 9
- J2 represents the jewel at row 7, column 2
- B1 represents the button at row 2, column 5
- B2 represents the button at row 9, column 7
- E1 represents the exit at row 2, column 2
- E2 represents the exit at row 9, column 9
- D1 represents the door at row 4, column 9
- D2 represents the door at row 6, column 2

Here are the rules of the game. There is a jewel at row 3, column 9, but it is blocked by a door \
at row 4, column 9. There is a second jewel at row 7, column 2, but it's blocked by a door at row \
6, column 2. In order to open the door at row 4, column 9, one of the two players must stand at \
the location of a button, which is located at row 2, column 5. When one of the players stands on \
the button, the door will open, and the other player can collect the jewel. In order to open the \
door at row 6, column 2, one of the two players must stand at the location of a second button, \
which is located at row 9, column 7. Additionally, once a player has collected a jewel, that \
player cannot collect the other jewel. The player who has already collected a jewel must help \
the other player to collect the other jewel. Once both jewels have been collected, one player \
needs to move to the location of an exit, located at row 2, column 2. And the other player needs \
to move to the location of a second exit, located at row 9, column 9. When both players are \
located at each of the exits simultaneously, the game ends."""

APPENDIX_LANDMARK_PROMPT = (
    "State B is the following. In State B, Player R is located at row 8, column 6. Player H is "
    "located at row 3, column 4. Next we will describe a different state, State C. In State C, "
    "Player H is at the location of the button at row 2, column 5. Player R is at row 4, column "
    "9, and is holding a jewel. Describe succinctly (<15 words) and intuitively in present tense "
    "what happened to get from State B to State C."
)

# The appendix's position of each object and the layout's (ours are 0-indexed; the appendix
# shifts by one, and lists R, J2 and D2 one row off again).
PAPER_TO_OURS = {
    "H": ((3, 4), LAYOUT.starts[0]),
    "R": ((7, 6), LAYOUT.starts[1]),
    "J1": ((3, 9), LAYOUT.jewels[0]),
    "J2": ((7, 2), LAYOUT.jewels[1]),
    "B1": ((2, 5), LAYOUT.buttons[0]),
    "B2": ((9, 7), LAYOUT.buttons[1]),
    "E1": ((2, 2), LAYOUT.exits[0]),
    "E2": ((9, 9), LAYOUT.exits[1]),
    "D1": ((4, 9), LAYOUT.doors[0]),
    "D2": ((6, 2), LAYOUT.doors[1]),
}


def substitute(text: str, mapping: dict[tuple[int, int], tuple[int, int]]) -> str:
    """Replace every "row r, column c" of the appendix by ours, in one pass."""

    def ours(m: re.Match) -> str:
        r, c = mapping[(int(m.group(1)), int(m.group(2)))]
        return f"row {r}, column {c}"

    return re.sub(RC, ours, text)


def test_the_game_description_is_the_appendix_with_our_coordinates():
    mapping = dict(PAPER_TO_OURS.values())
    assert len(mapping) == len(PAPER_TO_OURS)  # every appendix position names one object
    expected = substitute(APPENDIX_GAME_DESCRIPTION, mapping)
    assert MazeWords().game_description() == expected
    assert game_description_prompt(TASK) == expected
    # Our coordinates, not the appendix's: R, J2 and D2 show the extra row the appendix is off.
    assert "- R represents Player 2 at row 7, column 5" in expected
    assert "- J2 represents the jewel at row 7, column 1" in expected


def test_the_landmark_prompt_of_the_appendix_pair_is_the_appendix_with_our_coordinates():
    # The appendix's state pair: the start, then H on B1 and R in D1's doorway with J1.
    b = MazeState(h=(2, 3), r=(7, 5))
    c = MazeState(h=(1, 4), r=(3, 8), r_jewel=1)
    # In State B the appendix shifts R by one like everything else: (8, 6) is R's start.
    mapping = {(8, 6): (7, 5), (3, 4): (2, 3), (2, 5): (1, 4), (4, 9): (3, 8)}
    expected = substitute(APPENDIX_LANDMARK_PROMPT, mapping)
    # The appendix tells R first in State B and H first in State C; we always tell H, then R.
    r_first = "Player R is located at row 7, column 5. Player H is located at row 2, column 3."
    h_first = "Player H is located at row 2, column 3. Player R is located at row 7, column 5."
    assert r_first in expected
    expected = expected.replace(r_first, h_first)
    assert landmark_prompt(TASK, b, c) == expected
    assert landmark_prompt(TASK, [2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1]) == expected
    assert expected.endswith(LANDMARK_INSTRUCTION)
    assert (
        LANDMARK_FRAME.format(state_b=TASK.describe_state(b), state_c=TASK.describe_state(c))
        == expected
    )


@pytest.mark.parametrize(
    "state, agent, sentence",
    [
        (MazeState(h=(2, 3), r=(7, 5)), "H", "Player H is located at row 2, column 3."),
        (
            MazeState(h=(1, 4), r=(7, 5)),
            "H",
            "Player H is at the location of the button at row 1, column 4.",
        ),
        (
            MazeState(h=(3, 8), r=(1, 4), h_jewel=1),
            "H",
            "Player H is at row 3, column 8, and is holding a jewel.",
        ),
        (
            MazeState(h=(8, 8), r=(1, 1), h_jewel=2, r_jewel=1),
            "R",
            "Player R is at the location of the exit at row 1, column 1, and is holding a jewel.",
        ),
        (
            MazeState(h=(2, 8), r=(1, 4), h_jewel=1),
            "H",
            "Player H is at row 2, column 8, and is holding a jewel.",
        ),
    ],
)
def test_each_player_is_told_in_the_appendix_words(state, agent, sentence):
    assert MazeWords().describe_player(state, agent) == sentence


def test_extras_are_off_by_default_and_add_names_doors_and_walls():
    plain, rich = MazeWords(), MazeWords(extras=True)
    for text in (plain.game_description(), plain.describe_state([1, 4, 0, 3, 8, 1])):
        assert "upper" not in text and "lower" not in text and "Walls" not in text
    description = rich.game_description()
    assert description.startswith(plain.game_description() + "\n\nMore details. ")
    walls = np.zeros(LAYOUT.shape, dtype=bool)
    for m in re.finditer(r"^- row (\d+): columns ([\d, ]+)$", description, re.M):
        walls[int(m.group(1)), [int(c) for c in m.group(2).split(", ")]] = True
    np.testing.assert_array_equal(walls, LAYOUT.walls)
    for kind, cells in (("jewel", LAYOUT.jewels), ("button", LAYOUT.buttons)):
        upper = 1 + int(np.argmin([r for r, _ in cells]))
        assert f"{kind[0].upper()}{upper} is the upper {kind}" in description
    state = rich.describe_state([1, 4, 0, 3, 8, 1])
    assert state == (
        "Player H is at the location of the upper button at row 1, column 4. Player R is in the "
        "upper doorway at row 3, column 8, and is holding the upper jewel. The upper door is "
        "open; the lower door is closed."
    )
    assert MazeTask(prompt_extras=True).game_description() == description
    assert MazeTask(prompt_extras=True).describe_state([1, 4, 0, 3, 8, 1]) == state
    assert repr(MazeTask(prompt_extras=True)) == "MazeTask(prompt_extras=True)"
    with pytest.raises(ValueError, match="prompt_extras: got 'yes'"):
        MazeTask(prompt_extras="yes")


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
    assert description.startswith("A two-player game in a 7 by 7 grid.")
    assert "- J2 represents the jewel at row 5, column 1" in description
    assert "- H represents Player 1 at row 3, column 1" in description
    assert (
        "There is a jewel at row 1, column 5, but it is blocked by a door at row 2, column 5."
        in (description)
    )
    assert "which is located at row 5, column 4." in description
    assert description.endswith("The game is lost if it is not won within 80 steps.")
    assert "- row 1: columns 0, 6" in MazeWords(layout, extras=True).game_description()


def test_invalid_states_are_rejected_with_the_parameter_named():
    with pytest.raises(ValueError, match="vector"):
        MazeWords().describe_state([1, 2, 3])


def test_the_task_speaks_with_its_layout():
    assert game_description_prompt(TASK) == MazeWords(TASK.layout).game_description()
    assert TASK.describe_state([2, 3, 0, 7, 5, 0]) == MazeWords().describe_state([2, 3, 0, 7, 5, 0])
