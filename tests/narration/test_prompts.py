"""The prompt frame (appendix B) around what any task says about itself."""

from __future__ import annotations

import pytest

from stratexplain.narration import (
    LANDMARK_INSTRUCTION,
    game_description_prompt,
    has_words,
    landmark_prompt,
)


class Toy:
    name = "toy"

    def game_description(self) -> str:
        return "A token moves along a line of ten squares."

    def describe_state(self, state) -> str:
        return f"the token is on square {int(state[0])}."


class Mute:
    name = "mute"


class Blank(Toy):
    def describe_state(self, state) -> str:
        return "  "


def test_the_landmark_prompt_is_the_appendix_frame_around_both_states():
    prompt = landmark_prompt(Toy(), [1], [4])
    # Appendix B's landmark prompt, word for word, with the toy's two state descriptions.
    assert prompt == (
        "State B is the following. In State B, the token is on square 1. Next we will describe a "
        "different state, State C. In State C, the token is on square 4. Describe succinctly "
        "(<15 words) and intuitively in present tense what happened to get from State B to "
        "State C."
    )
    assert LANDMARK_INSTRUCTION.startswith(
        "Describe succinctly (<15 words) and intuitively in present tense"
    )


def test_the_game_description_is_the_tasks_own():
    assert game_description_prompt(Toy()) == "A token moves along a line of ten squares."


def test_a_task_without_words_is_named_in_the_error():
    assert not has_words(Mute()) and has_words(Toy())
    with pytest.raises(ValueError, match="task: got Mute without game_description, describe_state"):
        game_description_prompt(Mute())
    with pytest.raises(ValueError, match=r"toy\.describe_state: got '  '; expected a non-empty"):
        landmark_prompt(Blank(), [1], [2])
