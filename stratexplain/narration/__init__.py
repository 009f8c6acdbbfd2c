"""Textual explanations (paper Sec. IV-C, appendix B): prompts, narrators, a response cache.

- :mod:`~stratexplain.narration.prompts`: the game description and landmark description prompts,
  framed around what the task says (``game_description``, ``describe_state``);
- :mod:`~stratexplain.narration.narrator`: the word limit and what every task's template narrator
  shares (``task.narrate`` writes the text);
- :mod:`~stratexplain.narration.backends`: the ``template`` backend and the ``openai`` backend for
  any OpenAI-compatible chat endpoint;
- :mod:`~stratexplain.narration.cache`: the on-disk response cache;
- :mod:`~stratexplain.narration.explanation`: :class:`Explanation` per strategy and
  :func:`explain`;
- :mod:`~stratexplain.narration.figures`: a strategy's landmarks in a row with their texts.

Examples
--------
Nothing here knows a particular task: every function takes the task as a value.

>>> from stratexplain.narration import explain_states
>>> from stratexplain.tasks import get_task
>>> explain_states([[2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1]], get_task("maze")).texts[0]
'H moves up to upper button; R moves up and right, collecting upper jewel.'
"""

from stratexplain.narration.backends import (
    BACKENDS,
    Backend,
    BackendConnectionError,
    BackendHTTPError,
    BackendTimeout,
    EmptyResponseError,
    MalformedResponseError,
    NarrationError,
    OfflineCacheMiss,
    OpenAIBackend,
    RefusalError,
    TemplateBackend,
    Turn,
    make_backend,
)
from stratexplain.narration.cache import CacheError, ResponseCache
from stratexplain.narration.explanation import (
    Explanation,
    explain,
    explain_states,
    explanations_frame,
    landmark_captions,
)
from stratexplain.narration.figures import plot_explanation
from stratexplain.narration.narrator import MAX_WORDS, fit_clauses, narrate, sentence, word_count
from stratexplain.narration.prompts import (
    LANDMARK_FRAME,
    LANDMARK_INSTRUCTION,
    game_description_prompt,
    has_words,
    landmark_prompt,
)

__all__ = [
    "BACKENDS",
    "LANDMARK_FRAME",
    "LANDMARK_INSTRUCTION",
    "MAX_WORDS",
    "Backend",
    "BackendConnectionError",
    "BackendHTTPError",
    "BackendTimeout",
    "CacheError",
    "EmptyResponseError",
    "Explanation",
    "MalformedResponseError",
    "NarrationError",
    "OfflineCacheMiss",
    "OpenAIBackend",
    "RefusalError",
    "ResponseCache",
    "TemplateBackend",
    "Turn",
    "explain",
    "explain_states",
    "explanations_frame",
    "fit_clauses",
    "game_description_prompt",
    "has_words",
    "landmark_captions",
    "landmark_prompt",
    "make_backend",
    "narrate",
    "plot_explanation",
    "sentence",
    "word_count",
]
