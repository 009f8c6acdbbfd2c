"""The template narrator: a deterministic answer to a landmark description prompt.

Paper: Sec. IV-C, App. B.
Guide: docs/method.md.

Examples
--------
>>> fit_clauses([["H moves up and right to the upper button", "H goes to the upper button"],
...              ["R waits"]], max_words=8)
'H goes to the upper button; R waits.'
"""

from __future__ import annotations

import inspect
import itertools
import re
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["MAX_WORDS", "fit_clauses", "narrate", "sentence", "word_count"]

MAX_WORDS = 14
"""The longest answer: the prompt asks for fewer than 15 words."""

_WORD = re.compile(r"[A-Za-z0-9]+(?:'[a-z]+)?")


def word_count(text: str) -> int:
    """Number of words (runs of letters and digits; ``"J1"`` is one word).

    Examples
    --------
    >>> word_count("H moves up to upper button; R waits.")
    8
    """
    return len(_WORD.findall(text))


def sentence(parts: Sequence[str]) -> str:
    """Clauses joined by semicolons into one capitalised sentence.

    Examples
    --------
    >>> sentence(["agent 1 goes first", "agent 2 yields"])
    'Agent 1 goes first; agent 2 yields.'
    """
    text = "; ".join(p for p in parts if p)
    return text[0].upper() + text[1:] + "." if text else ""


def fit_clauses(
    clauses: Sequence[Sequence[str]],
    max_words: int = MAX_WORDS,
    join: Callable[[Sequence[str]], str] = sentence,
) -> str:
    """The combination of clause forms that fits ``max_words`` with the least shortening.

    Parameters
    ----------
    clauses : sequence of sequence of str
        For each clause, its forms from the longest to the shortest.
    max_words : int
        The word limit of the joined text.
    join : callable
        Joins one form of each clause into the text (default :func:`sentence`).

    Returns
    -------
    str
        The shortening is spread over the clauses; among equals the text with more words wins,
        and later clauses are shortened before earlier ones. When even the shortest forms are too
        long, the last clauses are left out.
    """
    best, best_key = None, None
    for choice in itertools.product(*(range(len(c)) for c in clauses)):
        text = join([c[i] for c, i in zip(clauses, choice, strict=True)])
        n = word_count(text)
        if n > max_words:
            continue
        key = (-sum(choice), -max(choice), n, tuple(-i for i in choice))
        if best_key is None or key > best_key:
            best, best_key = text, key
    if best is None:
        if len(clauses) > 1:
            return fit_clauses(clauses[:-1], max_words, join)
        return join([clauses[0][-1]])
    return best


def _takes_max_words(method: Callable[..., Any]) -> bool:
    try:
        parameters = inspect.signature(method).parameters
    except (TypeError, ValueError):
        return False
    return "max_words" in parameters or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values()
    )


def narrate(task: Any, state_b: Any, state_c: Any, max_words: int = MAX_WORDS) -> str:
    """The task's template narration of the landmark pair (State B, State C), checked.

    Parameters
    ----------
    task : Task
        Anything with ``narrate(state_b, state_c)``; a task whose ``narrate`` takes
        ``max_words`` gets the limit passed on.
    state_b, state_c
        The earlier and the later landmark state.
    max_words : int
        The word limit; a longer text is an error naming the task.

    Returns
    -------
    str
    """
    method = getattr(task, "narrate", None)
    name = getattr(task, "name", type(task).__name__)
    if not callable(method):
        raise ValueError(
            f"task: got {name!r} without narrate(state_b, state_c); expected a task with a "
            "template narrator (see stratexplain.tasks.base.Task), or use the openai backend"
        )
    if _takes_max_words(method):
        text = method(state_b, state_c, max_words=max_words)
    else:
        text = method(state_b, state_c)
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{name}.narrate: got {text!r}; expected a non-empty sentence")
    if word_count(text) > max_words:
        raise ValueError(
            f"{name}.narrate: got {word_count(text)} words ({text!r}); expected at most {max_words}"
        )
    return text
