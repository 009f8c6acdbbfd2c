"""What every task's template narrator shares: the word limit, counting words, fitting clauses."""

from __future__ import annotations

import pytest

from stratexplain.narration import MAX_WORDS, fit_clauses, narrate, sentence, word_count


def test_words_are_runs_of_letters_and_digits():
    assert word_count("H moves up to upper button; R waits.") == 8
    assert word_count("J1 isn't D2") == 3
    assert MAX_WORDS == 14


def test_fit_clauses_shortens_as_little_as_it_can():
    long_a, short_a = "A walks all the way up to the top of the hill", "A climbs"
    long_b, short_b = "B waits at the bottom for a while", "B waits"
    assert fit_clauses([[long_a, short_a], [long_b, short_b]], max_words=30) == sentence(
        [long_a, long_b]
    )
    # 11 + 8 words do not fit 14: the later clause is shortened first, then the earlier one.
    assert fit_clauses([[long_a, short_a], [long_b, short_b]], max_words=14) == sentence(
        [long_a, short_b]
    )
    assert fit_clauses([[long_a, short_a], [long_b, short_b]], max_words=8) == "A climbs; B waits."
    # Nothing fits: the last clauses are left out.
    assert fit_clauses([[short_a], [short_b]], max_words=2) == "A climbs."


class Chatty:
    name = "chatty"

    def __init__(self, words: int) -> None:
        self.words = words

    def narrate(self, state_b, state_c) -> str:
        return " ".join(["word"] * self.words) + "."


class Silent:
    name = "silent"

    def narrate(self, state_b, state_c) -> str:
        return ""


class Obliging:
    name = "obliging"

    def narrate(self, state_b, state_c, max_words: int = 14) -> str:
        return " ".join(["word"] * max_words) + "."


def test_narrate_checks_the_tasks_text():
    assert narrate(Chatty(14), 0, 1) == " ".join(["word"] * 14) + "."
    with pytest.raises(ValueError, match=r"chatty\.narrate: got 15 words .*expected at most 14"):
        narrate(Chatty(15), 0, 1)
    with pytest.raises(ValueError, match=r"silent\.narrate: got ''; expected a non-empty"):
        narrate(Silent(), 0, 1)


def test_narrate_passes_the_limit_to_a_task_that_takes_it():
    assert word_count(narrate(Obliging(), 0, 1, max_words=5)) == 5


def test_a_task_without_a_narrator_is_a_clear_error():
    with pytest.raises(ValueError, match="without narrate"):
        narrate(object(), 0, 1)
