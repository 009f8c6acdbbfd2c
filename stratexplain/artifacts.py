"""An on-disk cache of computed artefacts, so that notebooks of one batch share a task's dataset.

Paper: none (a cache of computed datasets).
Guide: docs/outputs.md.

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

from __future__ import annotations

import dataclasses
import functools
import hashlib
import inspect
import json
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from stratexplain.data import TrajectoryDataset

__all__ = ["ArtifactCache", "dataset_key"]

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
    """

    def __init__(self, directory: str | os.PathLike | None) -> None:
        if directory is not None and not isinstance(directory, str | os.PathLike):
            raise ValueError(f"directory: got {type(directory).__name__}; expected a path or None")
        self.directory = None if directory in (None, "") else Path(directory)
        self.status: dict[str, str] = {}

    def __repr__(self) -> str:
        return f"ArtifactCache({str(self.directory)!r})"

    def path(self, key: Mapping[str, Any]) -> Path:
        """The file of the entry ``key``."""
        if self.directory is None:
            raise ValueError("directory: got None; expected a cache directory")
        digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
        return self.directory / f"{key['kind']}-{key['task']}-{digest}.npz"

    def dataset(
        self,
        task: Any,
        n: int,
        seed: int = 0,
        run_options: Mapping[str, Any] | None = None,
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
        **options
            Options that change the data (part of the key).

        Returns
        -------
        TrajectoryDataset
        """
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
        if path.is_file():
            try:
                ds = TrajectoryDataset.load(path)
            except (ValueError, OSError):
                ds = None  # an unreadable entry is recomputed and replaced
            if ds is not None and ds.metadata.get("cache_key") == key:
                self.status["dataset"] = "hit"
                return ds
        ds = task.dataset(n, seed=seed, **options, **run_options)
        if not isinstance(ds, TrajectoryDataset):
            raise ValueError(
                f"{key['task']}.dataset: got {type(ds).__name__}; expected a TrajectoryDataset"
            )
        stored = dataclasses.replace(ds, metadata={**dict(ds.metadata), "cache_key": key})
        self.directory.mkdir(parents=True, exist_ok=True)
        stored.save(path)
        self.status["dataset"] = "miss"
        return stored
