"""Textual explanations (paper Sec. IV-C, appendix B): prompts, narrators, a response cache.

Paper: Sec. IV-C, App. B.
Guide: docs/method.md.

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
