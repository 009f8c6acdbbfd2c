"""Textual explanations (paper Sec. IV-C, appendix B): prompts, narrators, a response cache.

- :mod:`~stratexplain.narration.prompts`: each task's game description and landmark description
  prompts, generated from the task's constants;
- :mod:`~stratexplain.narration.narrator`: the deterministic template narrator;
- :mod:`~stratexplain.narration.backends`: the ``template`` backend and the ``openai`` backend for
  any OpenAI-compatible chat endpoint;
- :mod:`~stratexplain.narration.cache`: the on-disk response cache;
- :mod:`~stratexplain.narration.explanation`: :class:`Explanation` per strategy and
  :func:`explain`;
- :mod:`~stratexplain.narration.figures`: a strategy's landmarks in a row with their texts.

Examples
--------
>>> from stratexplain.narration import explain_states
>>> explain_states([[2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1]], task="maze").texts[0]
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
from stratexplain.narration.narrator import (
    MAX_WORDS,
    narrate,
    narrate_maze,
    narrate_socialnav,
    word_count,
)
from stratexplain.narration.prompts import (
    LANDMARK_INSTRUCTION,
    MazeWords,
    SocialNavWords,
    TaskWords,
    task_words,
)

__all__ = [
    "BACKENDS",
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
    "MazeWords",
    "NarrationError",
    "OfflineCacheMiss",
    "OpenAIBackend",
    "RefusalError",
    "ResponseCache",
    "SocialNavWords",
    "TaskWords",
    "TemplateBackend",
    "Turn",
    "explain",
    "explain_states",
    "explanations_frame",
    "landmark_captions",
    "make_backend",
    "narrate",
    "narrate_maze",
    "narrate_socialnav",
    "plot_explanation",
    "task_words",
    "word_count",
]
