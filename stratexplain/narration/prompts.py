"""The prompts of paper Sec. IV-C and appendix B, framed from what a task says about itself.

Paper: Sec. IV-C, App. B.
Guide: docs/method.md.

Examples
--------
>>> class Toy:
...     name = "toy"
...     def game_description(self):
...         return "A toy game."
...     def describe_state(self, state):
...         return f"the token is on square {int(state[0])}."
>>> print(landmark_prompt(Toy(), [1], [4]))
State B is the following. In State B, the token is on square 1. Next we will describe a different state, State C. In State C, the token is on square 4. Describe succinctly (<15 words) and intuitively in present tense what happened to get from State B to State C.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "LANDMARK_FRAME",
    "LANDMARK_INSTRUCTION",
    "describe",
    "game_description_prompt",
    "has_words",
    "landmark_prompt",
]

LANDMARK_INSTRUCTION = (
    "Describe succinctly (<15 words) and intuitively in present tense what happened to get from "
    "State B to State C."
)
"""The closing sentence of every landmark description prompt (paper, appendix B)."""

LANDMARK_FRAME = (
    "State B is the following. In State B, {state_b} Next we will describe a different state, "
    "State C. In State C, {state_c} " + LANDMARK_INSTRUCTION
)
"""The landmark description prompt of appendix B, with the two state descriptions left open."""

_WORD_METHODS = ("game_description", "describe_state")


def has_words(task: Any) -> bool:
    """Whether ``task`` can be put into words: it has ``game_description`` and ``describe_state``."""
    return all(callable(getattr(task, m, None)) for m in _WORD_METHODS)


def _check_words(task: Any) -> None:
    missing = [m for m in _WORD_METHODS if not callable(getattr(task, m, None))]
    if missing:
        raise ValueError(
            f"task: got {type(task).__name__} without {', '.join(missing)}; expected a task with "
            "game_description() and describe_state(state) (see stratexplain.tasks.base.Task)"
        )


def _text(task: Any, method: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise ValueError(
            f"{getattr(task, 'name', type(task).__name__)}.{method}: got {value!r}; "
            "expected a non-empty string"
        )
    return value.strip()


def game_description_prompt(task: Any) -> str:
    """The game description prompt (the conversation's system prompt) of ``task``."""
    _check_words(task)
    return _text(task, "game_description", task.game_description())


def describe(task: Any, state: Any) -> str:
    """``task.describe_state(state)``, checked to be text."""
    _check_words(task)
    return _text(task, "describe_state", task.describe_state(state))


def landmark_prompt(task: Any, state_b: Any, state_c: Any) -> str:
    """The landmark description prompt for the landmark pair (State B, State C) of ``task``.

    :data:`LANDMARK_FRAME` (appendix B, word for word) around ``task.describe_state`` of each.
    """
    return LANDMARK_FRAME.format(state_b=describe(task, state_b), state_c=describe(task, state_c))
