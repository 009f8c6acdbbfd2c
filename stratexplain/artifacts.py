"""An on-disk cache of computed artefacts (datasets, and values such as a task's landmarks), so
that the notebooks of one batch compute each once: entries are keyed by what makes them (the
task, the options, the code), written atomically, and computed by one process at a time.

Paper: none (the batch's plumbing). Guide: docs/outputs.md.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import inspect
import json
import os
import pickle
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from stratexplain._io import atomic_path
from stratexplain.data import TrajectoryDataset

__all__ = ["ArtifactCache", "code_digest", "dataset_fingerprint", "dataset_key"]

T = TypeVar("T")

_FORMAT = 1


@functools.cache
def _source_digest(directory: str) -> str:
    """Hash of every ``.py`` file under ``directory`` (names and contents)."""
    h = hashlib.sha256()
    for path in sorted(Path(directory).rglob("*.py")):
        h.update(str(path.relative_to(directory)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def _code_digest(task: Any) -> str:
    """The source digest of :mod:`stratexplain` and of the package that defines ``task``."""
    import stratexplain

    roots = {str(Path(stratexplain.__file__).parent)}
    module = sys.modules.get(type(task).__module__)
    file = getattr(module, "__file__", None)
    if file is not None:
        parent = Path(file).parent
        roots.add(str(parent) if (parent / "__init__.py").exists() else file)
    h = hashlib.sha256()
    for root in sorted(roots):
        h.update(
            _source_digest(root).encode()
            if Path(root).is_dir()
            else hashlib.sha256(Path(root).read_bytes()).hexdigest().encode()
        )
    return h.hexdigest()


def code_digest(task: Any) -> str:
    """The hash of the source of :mod:`stratexplain` and of the package that defines ``task``
    (part of every key: a change of the code invalidates the entries it could affect)."""
    return _code_digest(task)


def dataset_fingerprint(dataset: TrajectoryDataset) -> str:
    """A hash of what a dataset holds: its trajectories, latents, labels, extras and columns.

    The metadata (timings, the cache's own key) is left out: two datasets with the same data
    have the same fingerprint however they were made.
    """
    h = hashlib.sha256()

    def add(name: str, value: Any) -> None:
        arr = np.ascontiguousarray(value)
        h.update(f"{name}:{arr.dtype.str}:{arr.shape};".encode())
        h.update(arr.tobytes())

    h.update(json.dumps([list(dataset.agents), list(dataset.state_columns)]).encode())
    for j, traj in enumerate(dataset.trajectories):
        add(f"trajectory{j}", traj)
    add("latents", dataset.latents)
    if dataset.labels is not None:
        add("labels", dataset.labels)
    for name in sorted(dataset.extras):
        add(f"extra:{name}", dataset.extras[name])
    return h.hexdigest()


@contextlib.contextmanager
def _entry_lock(path: Path) -> Iterator[None]:
    """Held while this process computes the entry ``path``; another one asking waits here."""
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(path.name + ".lock"), "a+") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    if hasattr(value, "tolist"):
        return value.tolist()
    return repr(value)


def _explicit_options(task: Any, options: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` without those equal to a default declared by ``task.dataset``."""
    try:
        parameters = inspect.signature(task.dataset).parameters
    except (TypeError, ValueError):
        return dict(options)
    out = {}
    for name, value in options.items():
        declared = parameters.get(name)
        if (
            declared is not None
            and declared.default is not inspect.Parameter.empty
            and _jsonable(declared.default) == _jsonable(value)
        ):
            continue
        out[name] = value
    return out


def dataset_key(task: Any, n: int, seed: int, options: Mapping[str, Any]) -> dict[str, Any]:
    """What identifies a dataset of ``task``: the parts of the cache key, as JSON data."""
    return {
        "format": _FORMAT,
        "kind": "dataset",
        "task": str(getattr(task, "name", type(task).__name__)),
        "task_repr": repr(task),
        "n": int(n),
        "seed": int(seed),
        "options": _jsonable(_explicit_options(task, options)),
        "code": _code_digest(task),
    }


class ArtifactCache:
    """Datasets of tasks kept on disk under ``directory``; ``None`` caches nothing.

    Parameters
    ----------
    directory : path-like or None
        Where entries live (created when needed). With None every call computes.

    Attributes
    ----------
    status : dict of str to str
        What each kind of artefact asked for did: ``"hit"`` (read from the cache), ``"miss"``
        (computed and stored) or ``"off"`` (no directory). A notebook records it in its metrics.

    Notes
    -----
    A dataset's key holds the task (its ``name`` and ``repr``, which for a dataclass task holds
    all its options), ``n``, the seed, the dataset options (those equal to the defaults of
    ``task.dataset`` left out, so passing a default explicitly hits the same entry) and the
    source code of the task's package and of :mod:`stratexplain`. Options that change how the
    data is computed but not what it is (``slots``, ``progress``) go in ``run_options``. The
    process that computes an entry holds ``<entry>.lock`` (``fcntl``); another process asking
    for it meanwhile waits, then reads it.

    Examples
    --------
    >>> import tempfile
    >>> from stratexplain.tasks import get_task
    >>> cache = ArtifactCache(tempfile.mkdtemp())
    >>> toy = get_task("synthetic")
    >>> first = cache.dataset(toy, 12, seed=0)
    >>> again = cache.dataset(toy, 12, seed=0)
    >>> cache.status, len(again) == len(first)
    ({'dataset': 'hit'}, True)
    """

    def __init__(self, directory: str | os.PathLike | None) -> None:
        if directory is not None and not isinstance(directory, str | os.PathLike):
            raise ValueError(f"directory: got {type(directory).__name__}; expected a path or None")
        self.directory = None if directory in (None, "") else Path(directory)
        self.status: dict[str, str] = {}

    def __repr__(self) -> str:
        return f"ArtifactCache({str(self.directory)!r})"

    def path(self, key: Mapping[str, Any], suffix: str = ".npz") -> Path:
        """The file of the entry ``key``."""
        if self.directory is None:
            raise ValueError("directory: got None; expected a cache directory")
        digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
        return self.directory / f"{key['kind']}-{key['task']}-{digest}{suffix}"

    def _read_dataset(self, path: Path, key: Mapping[str, Any]) -> TrajectoryDataset | None:
        if not path.is_file():
            return None
        try:
            ds = TrajectoryDataset.load(path)
        except (ValueError, OSError):
            return None  # an unreadable entry is recomputed and replaced
        return ds if ds.metadata.get("cache_key") == key else None

    def dataset(
        self,
        task: Any,
        n: int,
        seed: int = 0,
        run_options: Mapping[str, Any] | None = None,
        wait: float = 0.0,
        **options: Any,
    ) -> TrajectoryDataset:
        """``task.dataset(n, seed=seed, **options, **run_options)``, from the cache when it has it.

        Parameters
        ----------
        task : Task
        n, seed
            As for ``task.dataset``.
        run_options : mapping, optional
            Options passed to ``task.dataset`` that do not change the data (left out of the key).
        wait : float
            Seconds to wait for the entry to appear (another run, the one that reports the
            solver, is to make it) before computing it here; 0: do not wait. A run that computes
            the entry holds its lock, so a wait only needs to last until that run has started.
        **options
            Options that change the data (part of the key).

        Returns
        -------
        TrajectoryDataset
        """
        if isinstance(wait, bool) or not isinstance(wait, int | float) or not wait >= 0:
            raise ValueError(f"wait: got {wait!r}; expected seconds >= 0")
        run_options = dict(run_options or {})
        overlap = sorted(set(run_options) & set(options))
        if overlap:
            raise ValueError(
                f"run_options: got {overlap} also among the options; expected each once"
            )
        if self.directory is None:
            self.status["dataset"] = "off"
            return task.dataset(n, seed=seed, **options, **run_options)
        key = dataset_key(task, n, seed, options)
        path = self.path(key)
        ds = self._read_dataset(path, key)
        deadline = time.monotonic() + float(wait)
        while ds is None and time.monotonic() < deadline:
            time.sleep(min(0.5, max(deadline - time.monotonic(), 0.0)))
            ds = self._read_dataset(path, key)
        if ds is None:
            with _entry_lock(path):
                ds = self._read_dataset(path, key)  # made by another process while we waited
                if ds is None:
                    ds = self._compute_dataset(task, n, seed, key, path, options, run_options)
                    self.status["dataset"] = "miss"
                    return ds
        self.status["dataset"] = "hit"
        return ds

    def _compute_dataset(
        self,
        task: Any,
        n: int,
        seed: int,
        key: Mapping[str, Any],
        path: Path,
        options: Mapping[str, Any],
        run_options: Mapping[str, Any],
    ) -> TrajectoryDataset:
        ds = task.dataset(n, seed=seed, **options, **run_options)
        if not isinstance(ds, TrajectoryDataset):
            raise ValueError(
                f"{key['task']}.dataset: got {type(ds).__name__}; expected a TrajectoryDataset"
            )
        stored = dataclasses.replace(ds, metadata={**dict(ds.metadata), "cache_key": key})
        stored.save(path)
        return stored

    def value(self, kind: str, key: Mapping[str, Any], compute: Callable[[], T]) -> T:
        """``compute()``, from the cache when an entry of ``kind`` has the same ``key``.

        The value is pickled (the cache folder is this user's own: a pickle runs code when read,
        so do not point a cache at files of others). While one process computes an entry, another
        asking for it waits and reads it. ``status[kind]`` says what happened.

        Parameters
        ----------
        kind : str
            What the value is (names the file, e.g. ``"landmarks"``).
        key : mapping
            JSON data that identifies the value, with a ``"task"`` entry (names the file); it
            should hold a :func:`code_digest` and what the value was computed from.
        compute : callable
            Makes the value (called at most once).
        """
        if not isinstance(kind, str) or not kind.isidentifier():
            raise ValueError(f"kind: got {kind!r}; expected a name such as 'landmarks'")
        if not isinstance(key, Mapping) or "task" not in key:
            raise ValueError(f"key: got {key!r}; expected a mapping with a 'task' entry")
        if self.directory is None:
            self.status[kind] = "off"
            return compute()
        full = {"format": _FORMAT, "kind": kind, **_jsonable(dict(key))}
        path = self.path(full, suffix=".pkl")
        found = self._read_value(path, full)
        if found is None:
            with _entry_lock(path):
                found = self._read_value(path, full)
                if found is None:
                    value = compute()
                    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
                        pickle.dump((full, value), handle, protocol=pickle.HIGHEST_PROTOCOL)
                    self.status[kind] = "miss"
                    return value
        self.status[kind] = "hit"
        return found[0]

    @staticmethod
    def _read_value(path: Path, key: Mapping[str, Any]) -> tuple[Any] | None:
        if not path.is_file():
            return None
        try:
            with open(path, "rb") as handle:
                stored_key, value = pickle.load(handle)
        except Exception:  # an unreadable or foreign entry is recomputed and replaced
            return None
        return (value,) if stored_key == key else None
