"""Who answers the landmark prompts: the template narrator or an OpenAI-compatible chat model.

Paper: Sec. IV-C.
Guide: docs/method.md.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from stratexplain.narration.cache import ResponseCache
from stratexplain.narration.narrator import MAX_WORDS, narrate
from stratexplain.narration.prompts import game_description_prompt

__all__ = [
    "BACKENDS",
    "Backend",
    "BackendConnectionError",
    "BackendHTTPError",
    "BackendTimeout",
    "EmptyResponseError",
    "MalformedResponseError",
    "NarrationError",
    "OfflineCacheMiss",
    "OpenAIBackend",
    "RefusalError",
    "TemplateBackend",
    "Turn",
    "make_backend",
]

BACKENDS = ("template", "openai")
"""The backend names :func:`make_backend` knows."""

_FALSE = {"0", "false", "no", "off"}
_TRUE = {"1", "true", "yes", "on"}


class NarrationError(RuntimeError):
    """A landmark prompt that could not be answered."""


class OfflineCacheMiss(NarrationError):
    """The backend is offline and its cache has no answer for the request."""


class BackendTimeout(NarrationError):
    """The endpoint did not answer in time."""


class BackendConnectionError(NarrationError):
    """The endpoint could not be reached."""


class BackendHTTPError(NarrationError):
    """The endpoint answered with an HTTP error status."""

    def __init__(self, message: str, status_code: int) -> None:
        super().__init__(message)
        self.status_code = status_code


class RefusalError(NarrationError):
    """The model refused to answer (a refusal, or a content-filter stop)."""


class EmptyResponseError(NarrationError):
    """The model answered with no text."""


class MalformedResponseError(NarrationError):
    """The endpoint's answer is not a chat completion."""


@dataclass(frozen=True, eq=False)
class Turn:
    """One landmark pair to describe.

    Attributes
    ----------
    prompt : str
        The landmark description prompt.
    state_b, state_c : ndarray
        The two landmark states (the template narrator reads these).
    """

    prompt: str
    state_b: np.ndarray
    state_c: np.ndarray


History = Sequence[tuple[str, str]]
"""Earlier turns of the conversation: (prompt, answer) pairs."""


@runtime_checkable
class Backend(Protocol):
    """Anything that answers landmark prompts.

    Attributes
    ----------
    name : str
        ``"template"``, ``"openai"``, ...
    model : str or None
        The model that writes the text (None for the template narrator).
    """

    name: str
    model: str | None

    def answer(self, task: Any, history: History, turn: Turn) -> str:
        """The text for ``turn``, given the conversation so far."""
        ...


class TemplateBackend:
    """The deterministic template narrator as a backend (offline, needs no cache).

    Parameters
    ----------
    max_words : int
        The word limit of each answer.

    Examples
    --------
    >>> from stratexplain.narration.prompts import landmark_prompt
    >>> from stratexplain.tasks import get_task
    >>> maze = get_task("maze")
    >>> b, c = np.array([2, 3, 0, 7, 5, 0]), np.array([1, 4, 0, 3, 8, 1])
    >>> TemplateBackend().answer(maze, [], Turn(landmark_prompt(maze, b, c), b, c))
    'H moves up to upper button; R moves up and right, collecting upper jewel.'
    """

    name = "template"
    model: str | None = None

    def __init__(self, max_words: int = MAX_WORDS) -> None:
        self.max_words = int(max_words)

    def __repr__(self) -> str:
        return f"TemplateBackend(max_words={self.max_words})"

    def answer(self, task: Any, history: History, turn: Turn) -> str:
        """The narrator's text for the two states of ``turn`` (the history is not needed)."""
        return narrate(task, turn.state_b, turn.state_c, max_words=self.max_words)


def _env_flag(name: str) -> bool | None:
    value = os.environ.get(name)
    if value is None or not value.strip():
        return None
    low = value.strip().lower()
    if low in _TRUE:
        return True
    if low in _FALSE:
        return False
    raise ValueError(f"{name}: got {value!r}; expected one of {sorted(_TRUE | _FALSE)}")


def _clean(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


class OpenAIBackend:
    """Answers from an OpenAI-compatible chat-completions endpoint, through a response cache.

    Parameters
    ----------
    model : str, optional
        The model name; default ``OPENAI_MODEL``.
    base_url : str, optional
        The endpoint, e.g. ``"http://127.0.0.1:11434/v1"`` for a local Ollama; default
        ``OPENAI_BASE_URL``.
    api_key : str, optional
        Default ``OPENAI_API_KEY``, else a placeholder (local servers need no key).
    temperature : float
        Sampling temperature (part of the cache key).
    cache : ResponseCache or path-like
        Where answers are kept; required.
    offline : bool, optional
        Answer only from the cache. Default: ``STRATEXPLAIN_OFFLINE`` when set, else offline
        exactly when no base URL is configured.
    timeout : float
        Seconds to wait for one answer.
    max_retries : int
        Retries of the ``openai`` client after a failed request (0: one request per prompt).
    max_tokens : int, optional
        Upper bound of the answer's length in tokens (part of the cache key); None sends no
        limit (for endpoints that reject ``max_tokens``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> backend = OpenAIBackend("some-model", cache=pathlib.Path(tempfile.mkdtemp()) / "c.json", offline=True)
    >>> backend.offline, backend.name, backend.model
    (True, 'openai', 'some-model')
    """

    name = "openai"

    def __init__(
        self,
        model: str | None = None,
        base_url: str | None = None,
        api_key: str | None = None,
        temperature: float = 0.0,
        cache: ResponseCache | str | os.PathLike | None = None,
        offline: bool | None = None,
        timeout: float = 60.0,
        max_retries: int = 0,
        max_tokens: int | None = 100,
    ) -> None:
        model = model or os.environ.get("OPENAI_MODEL") or None
        if not isinstance(model, str) or not model.strip():
            raise ValueError(
                f"model: got {model!r}; expected a model name (parameter model or OPENAI_MODEL)"
            )
        if cache is None:
            raise ValueError(
                "cache: got None; expected a ResponseCache or the path of its JSON file"
            )
        if not isinstance(temperature, int | float) or not 0.0 <= float(temperature) <= 2.0:
            raise ValueError(f"temperature: got {temperature!r}; expected a number in [0, 2]")
        if not isinstance(timeout, int | float) or not float(timeout) > 0:
            raise ValueError(f"timeout: got {timeout!r}; expected seconds > 0")
        if isinstance(max_retries, bool) or not isinstance(max_retries, int) or max_retries < 0:
            raise ValueError(f"max_retries: got {max_retries!r}; expected an integer >= 0")
        if max_tokens is not None and (
            isinstance(max_tokens, bool) or not isinstance(max_tokens, int) or max_tokens < 1
        ):
            raise ValueError(f"max_tokens: got {max_tokens!r}; expected an integer >= 1 or None")
        self.model = model.strip()
        self.base_url = base_url or os.environ.get("OPENAI_BASE_URL") or None
        self._api_key = api_key or os.environ.get("OPENAI_API_KEY") or "not-needed"
        self.temperature = float(temperature)
        self.cache = cache if isinstance(cache, ResponseCache) else ResponseCache(Path(cache))
        if offline is None:
            flag = _env_flag("STRATEXPLAIN_OFFLINE")
            offline = flag if flag is not None else self.base_url is None
        if not offline and self.base_url is None:
            raise ValueError(
                "base_url: got None with offline=False; expected the endpoint's URL "
                "(parameter base_url or OPENAI_BASE_URL)"
            )
        self.offline = bool(offline)
        self.timeout = float(timeout)
        self.max_retries = max_retries
        self.max_tokens = max_tokens
        self._client: Any = None

    def __repr__(self) -> str:
        where = "offline" if self.offline else self.base_url
        return f"OpenAIBackend(model={self.model!r}, {where}, {self.cache!r})"

    # -- the conversation -----------------------------------------------------------------------

    @staticmethod
    def messages(system: str, history: History, prompt: str) -> list[dict[str, str]]:
        """The chat messages: the game description, earlier turns, then the new prompt."""
        out = [{"role": "system", "content": system}]
        for asked, answered in history:
            out += [{"role": "user", "content": asked}, {"role": "assistant", "content": answered}]
        out.append({"role": "user", "content": prompt})
        return out

    def answer(self, task: Any, history: History, turn: Turn) -> str:
        """The model's text for ``turn`` (from the cache when it has it).

        Raises
        ------
        OfflineCacheMiss
            Offline and not cached.
        BackendTimeout, BackendConnectionError, BackendHTTPError, RefusalError,
        EmptyResponseError, MalformedResponseError
            The request failed; nothing is cached.
        """
        messages = self.messages(game_description_prompt(task), history, turn.prompt)
        key = ResponseCache.key(
            self.name, self.model, messages, self.temperature, max_tokens=self.max_tokens
        )
        cached = self.cache.get(key)
        if cached is not None:
            return cached
        if self.offline:
            raise OfflineCacheMiss(
                f"{self.name} backend (model {self.model!r}): no cached answer in {self.cache.path} "
                f"for this {getattr(task, 'name', type(task).__name__)} prompt, and the backend is offline. To fill the cache, run once "
                f"online: give base_url (or set OPENAI_BASE_URL) and offline=False (or "
                f"STRATEXPLAIN_OFFLINE=0); or use backend='template'."
            )
        text = self._request(messages)
        self.cache.put(
            key,
            text,
            backend=self.name,
            model=self.model,
            temperature=self.temperature,
            prompt=turn.prompt,
        )
        return text

    # -- one request --------------------------------------------------------------------------

    def _client_(self) -> Any:
        if self._client is None:
            import openai

            self._client = openai.OpenAI(
                base_url=self.base_url,
                api_key=self._api_key,
                timeout=self.timeout,
                max_retries=self.max_retries,
            )
        return self._client

    def _request(self, messages: list[dict[str, str]]) -> str:
        import openai

        where = f"{self.name} backend (model {self.model!r} at {self.base_url})"
        options: dict[str, Any] = {"temperature": self.temperature}
        if self.max_tokens is not None:
            options["max_tokens"] = int(self.max_tokens)
        try:
            response = self._client_().chat.completions.create(
                model=self.model, messages=messages, **options
            )
        except openai.APITimeoutError:
            raise BackendTimeout(
                f"{where}: no answer within {self.timeout:g} s; raise timeout or check the server"
            ) from None
        except openai.APIConnectionError as err:
            raise BackendConnectionError(
                f"{where}: cannot connect ({err}); is the server running?"
            ) from None
        except openai.APIStatusError as err:
            detail = _clean(str(getattr(err, "message", err)))[:300]
            raise BackendHTTPError(
                f"{where}: HTTP {err.status_code}: {detail}", err.status_code
            ) from None
        except openai.APIError as err:  # a body that is not a chat completion
            raise MalformedResponseError(
                f"{where}: malformed answer ({_clean(str(err))[:300]})"
            ) from None
        return self._text(response, where)

    @staticmethod
    def _text(response: Any, where: str) -> str:
        choices = getattr(response, "choices", None)
        if not choices:
            raise MalformedResponseError(
                f"{where}: the answer has no choices; expected a chat completion"
            )
        choice = choices[0]
        message = getattr(choice, "message", None)
        if message is None:
            raise MalformedResponseError(f"{where}: the answer's first choice has no message")
        refusal = getattr(message, "refusal", None)
        if refusal:
            raise RefusalError(f"{where}: the model refused: {_clean(str(refusal))[:300]}")
        if getattr(choice, "finish_reason", None) == "content_filter":
            raise RefusalError(f"{where}: the answer was stopped by a content filter")
        content = getattr(message, "content", None)
        if not isinstance(content, str) or not content.strip():
            raise EmptyResponseError(f"{where}: the model answered with no text")
        return _clean(content)


def make_backend(backend: str | Backend = "template", **options: Any) -> Backend:
    """A backend by name (``"template"`` or ``"openai"``) with its options, or ``backend`` itself.

    Examples
    --------
    >>> make_backend("template").name
    'template'
    >>> make_backend("gpt")
    Traceback (most recent call last):
    ...
    ValueError: backend: got 'gpt'; expected one of ['template', 'openai']
    """
    if isinstance(backend, str):
        if backend == "template":
            return TemplateBackend(**options)
        if backend == "openai":
            return OpenAIBackend(**options)
        raise ValueError(f"backend: got {backend!r}; expected one of {list(BACKENDS)}")
    if isinstance(backend, Backend):
        if options:
            raise ValueError(f"options: got {sorted(options)} with a backend object; expected none")
        return backend
    raise ValueError(
        f"backend: got {type(backend).__name__}; expected one of {list(BACKENDS)} or a Backend"
    )
