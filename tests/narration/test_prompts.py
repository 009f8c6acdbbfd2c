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
        return f"The token is on square {int(state[0])}."


class Mute:
    name = "mute"


class Blank(Toy):
    def describe_state(self, state) -> str:
        return "  "


def test_the_landmark_prompt_frames_both_states_then_asks():
    prompt = landmark_prompt(Toy(), [1], [4])
    assert prompt == (
        "This is State B. The token is on square 1. Next comes a different state, State C. "
        "The token is on square 4. " + LANDMARK_INSTRUCTION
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
