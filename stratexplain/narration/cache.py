"""An on-disk cache of chat responses, so that generated text can be reproduced offline.

Paper: Sec. IV-C.
Guide: docs/method.md.

Examples
--------
>>> import tempfile, pathlib
>>> cache = ResponseCache(pathlib.Path(tempfile.mkdtemp()) / "cache.json")
>>> key = cache.key("openai", "some-model", [{"role": "user", "content": "Hi"}], temperature=0.0)
>>> cache.get(key) is None
True
>>> cache.put(key, "Hello.", backend="openai", model="some-model", prompt="Hi")
>>> ResponseCache(cache.path).get(key)
'Hello.'
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from stratexplain._io import atomic_write_text

try:  # POSIX; elsewhere writers are not serialised (one process per cache file)
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None  # type: ignore[assignment]

__all__ = ["CACHE_FORMAT", "CacheError", "ResponseCache"]

CACHE_FORMAT = "stratexplain.narration.cache/1"
"""The ``format`` field of a cache file."""


class CacheError(RuntimeError):
    """A cache file that cannot be read (not JSON, or not a narration cache)."""


class ResponseCache:
    """Chat responses on disk, keyed by a hash of the request.

    Parameters
    ----------
    path : path-like
        The JSON file; created on the first :meth:`put`.

    Attributes
    ----------
    hits, misses : int
        Lookups answered from the cache, and not, since this object was made.
    """

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.hits = 0
        self.misses = 0
        self._entries = self._read()

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, key: str) -> bool:
        return key in self._entries

    def __repr__(self) -> str:
        return f"ResponseCache({self.path.name!r}, {len(self)} entries)"

    @staticmethod
    def key(
        backend: str,
        model: str,
        messages: Sequence[Mapping[str, str]],
        temperature: float | None = None,
        **options: Any,
    ) -> str:
        """The cache key of a request: SHA-256 of its canonical JSON.

        ``options`` are further request settings that change the answer (e.g. ``max_tokens``);
        None values are left out, so adding an unset option keeps old keys valid.
        """
        request = {
            "backend": str(backend),
            "model": str(model),
            "temperature": None if temperature is None else float(temperature),
            "messages": [{"role": str(m["role"]), "content": str(m["content"])} for m in messages],
        }
        extra = {str(k): v for k, v in options.items() if v is not None}
        if extra:
            request["options"] = extra
        canonical = json.dumps(request, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
        return hashlib.sha256(canonical.encode("utf-8")).hexdigest()

    def get(self, key: str) -> str | None:
        """The cached response for ``key``, or None (counted as a hit or a miss)."""
        entry = self._entries.get(key)
        if entry is None:
            self.misses += 1
            return None
        self.hits += 1
        return entry["response"]

    @property
    def lock_path(self) -> Path:
        """The lock file that serialises writers: ``.<name>.lock`` beside the cache."""
        return self.path.with_name(f".{self.path.name}.lock")

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        """Hold the exclusive writer lock (blocks until other writers are done)."""
        if fcntl is None:  # pragma: no cover
            yield
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.lock_path, "a+b") as handle:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(handle.fileno(), fcntl.LOCK_UN)

    def put(self, key: str, response: str, **info: Any) -> None:
        """Store ``response`` under ``key`` (with ``info``: backend, model, prompt) and save.

        Entries written meanwhile by other objects or processes are kept: under the writer lock,
        the file is re-read, the entry added and the file replaced.
        """
        if not isinstance(response, str) or not response.strip():
            raise ValueError(f"response: got {response!r}; expected a non-empty string")
        entry = {**{k: v for k, v in info.items() if v is not None}, "response": response}
        with self._locked():
            entries = dict(self._entries)
            entries.update(self._read())
            entries[key] = entry
            document = {"format": CACHE_FORMAT, "entries": dict(sorted(entries.items()))}
            atomic_write_text(self.path, json.dumps(document, indent=1, ensure_ascii=False) + "\n")
        self._entries = entries

    def _read(self) -> dict[str, dict[str, Any]]:
        if not self.path.is_file():
            return {}
        try:
            document = json.loads(self.path.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as err:
            raise CacheError(
                f"cache {self.path}: not valid JSON ({err}); expected a narration cache file"
            ) from None
        if not isinstance(document, dict) or document.get("format") != CACHE_FORMAT:
            raise CacheError(
                f"cache {self.path}: not a narration cache; expected format {CACHE_FORMAT!r}"
            )
        entries = document.get("entries")
        if not isinstance(entries, dict) or not all(
            isinstance(e, dict) and isinstance(e.get("response"), str) for e in entries.values()
        ):
            raise CacheError(
                f"cache {self.path}: malformed entries; expected key -> {{'response': text, ...}}"
            )
        return entries
