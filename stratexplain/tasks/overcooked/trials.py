"""The human-human trials shipped with overcooked-ai 1.1.0, read from the installed package.

Paper: none (beyond the paper: the human-human trials).
Guide: docs/overcooked-data.md.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import importlib.util
import json
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._io import atomic_path
from stratexplain._validation import check_choice
from stratexplain.tasks.overcooked._package import import_overcooked
from stratexplain.tasks.overcooked.encoding import encode_state
from stratexplain.tasks.overcooked.layouts import LAYOUTS, Layout, layout_of
from stratexplain.tasks.overcooked.records import convert_state, parse_action, parse_literal

__all__ = [
    "INSTALL_HINT",
    "SOURCES",
    "HumanDataUnavailable",
    "Trial",
    "cache_seconds",
    "clear_cache",
    "convert_state",
    "data_files",
    "load_trial",
    "load_trials",
    "parse_action",
    "parse_literal",
    "parse_seconds",
    "trial_cache_key",
    "trial_cache_status",
    "trial_keys",
    "trial_kitchen",
    "use_trial_cache",
]

INSTALL_HINT = "pip install overcooked-ai==1.1.0"
"""How to get the human data: the package's sdist ships it."""

SOURCES: tuple[str, ...] = ("train", "test")
"""The two files of trials, in the order they are read."""

_COLUMNS = (
    "state",
    "next_state",
    "joint_action",
    "layout_name",
    "layout",
    "reward",
    "score",
    "workerid_num",
)


class HumanDataUnavailable(ImportError):
    """overcooked-ai 1.1.0, or its human data, is not installed or cannot be read."""


@dataclass(frozen=True, eq=False)
class Trial:
    """One team's game on one layout: every step's encoded state and what the game recorded.

    Attributes
    ----------
    layout : str
        The layout's name (``layout_name``).
    trial : int
        The team's ``workerid_num``; with the layout it names the trial.
    source : str
        ``"train"`` or ``"test"``, the file the trial comes from.
    states : ndarray of shape (T + 1, n)
        The encoded state of each of the ``T`` recorded steps
        (:func:`~stratexplain.tasks.overcooked.encoding.encode_state`), the joint action taken
        from it included, and the state the last step led to (its actions -1: not recorded).
    reward : ndarray of shape (T,)
        The reward of each step (5 per soup delivered in it).
    score : ndarray of shape (T,)
        The running score the game showed.
    """

    layout: str
    trial: int
    source: str
    states: np.ndarray
    reward: np.ndarray
    score: np.ndarray

    @property
    def steps(self) -> int:
        """Number of recorded steps ``T``."""
        return len(self.reward)

    @property
    def key(self) -> tuple[str, int, str]:
        """``(layout, trial, source)``, the trial's identity."""
        return (self.layout, self.trial, self.source)


def data_files() -> dict[str, Path]:
    """The two pickles of human trials inside the installed overcooked-ai package.

    Returns
    -------
    dict of str to Path
        ``{"train": ..., "test": ...}``.

    Raises
    ------
    HumanDataUnavailable
        When the package is not installed or a file is missing, saying how to install it.
    """
    spec = importlib.util.find_spec("overcooked_ai_py")
    if spec is None or not spec.submodule_search_locations:
        raise HumanDataUnavailable(
            "overcooked_ai_py: got no installed package; expected overcooked-ai 1.1.0, whose "
            f"sdist ships the human-human trials (install it with `{INSTALL_HINT}`)"
        )
    root = Path(next(iter(spec.submodule_search_locations))) / "data" / "human_data"
    files = {s: root / f"clean_{s}_trials.pickle" for s in SOURCES}
    missing = [str(p) for p in files.values() if not p.is_file()]
    if missing:
        raise HumanDataUnavailable(
            f"human data: got no file {missing}; expected the trials of overcooked-ai 1.1.0 "
            f"(reinstall it with `{INSTALL_HINT}`)"
        )
    return files


def _read_frame(source: str, path: Path) -> pd.DataFrame:
    try:
        frame = pd.read_pickle(path)
    except Exception as error:  # any unreadable pickle is the same problem for the user
        raise HumanDataUnavailable(
            f"human data: could not read {path.name} ({type(error).__name__}: {error}); expected "
            f"the pickled trials of overcooked-ai 1.1.0 (reinstall it with `{INSTALL_HINT}`)"
        ) from error
    missing = [c for c in _COLUMNS if c not in getattr(frame, "columns", ())]
    if missing:
        raise HumanDataUnavailable(
            f"human data: {path.name} lacks the columns {missing}; expected the trials of "
            f"overcooked-ai 1.1.0 (reinstall it with `{INSTALL_HINT}`)"
        )
    return frame


@functools.lru_cache(maxsize=1)
def _frames() -> tuple[tuple[str, pd.DataFrame], ...]:
    """The train and test frames, the columns this task uses, read once per process."""
    files = data_files()
    out = []
    for source in SOURCES:
        frame = _read_frame(source, files[source])
        keep = [*_COLUMNS, "cur_gameloop"] if "cur_gameloop" in frame.columns else list(_COLUMNS)
        out.append((source, frame[keep].copy()))
    return tuple(out)


def _parse_trial(
    layout: Layout, source: str, worker: int, rows: pd.DataFrame, cache: dict
) -> Trial:
    import_overcooked()
    from overcooked_ai_py.mdp.overcooked_mdp import OvercookedState

    texts = [*rows["state"], rows["next_state"].iloc[-1]]
    actions = [*rows["joint_action"], None]  # what follows the last state is not recorded
    states = []
    for step, (text, action) in enumerate(zip(texts, actions, strict=True)):
        try:
            joint = (None, None) if action is None else parse_action(action)
            parsed = cache.get(text)
            if parsed is None:
                parsed = OvercookedState.from_dict(convert_state(parse_literal(text)))
                cache[text] = parsed
            states.append(encode_state(parsed, joint, layout, step))
        except Exception as error:
            raise ValueError(
                f"trial ({layout.name}, workerid_num {worker}, {source}) step {step}: the state "
                f"or joint action does not parse ({type(error).__name__}: {error}); expected a "
                "state of the 2019 recordings"
            ) from error
    return Trial(
        layout=layout.name,
        trial=int(worker),
        source=source,
        states=np.array(states, dtype=float),
        reward=rows["reward"].to_numpy(dtype=float),
        score=rows["score"].to_numpy(dtype=float),
    )


@functools.lru_cache(maxsize=len(LAYOUTS))
def _layout_rows(name: str) -> tuple[Layout, dict[tuple[str, int], pd.DataFrame], dict[str, Any]]:
    """A layout's kitchen, the rows of each of its trials by (source, workerid_num), a parse cache."""
    groups: dict[tuple[str, int], pd.DataFrame] = {}
    layout = None
    for source, frame in _frames():
        rows = frame[frame["layout_name"] == name]
        if rows.empty:
            continue
        layout = layout or layout_of(name, rows["layout"].iloc[0])
        order = ["workerid_num", "cur_gameloop"] if "cur_gameloop" in rows else ["workerid_num"]
        for worker, group in rows.sort_values(order, kind="stable").groupby("workerid_num"):
            groups[(source, int(worker))] = group
    if layout is None:
        raise HumanDataUnavailable(
            f"human data: got no trials of the layout {name!r}; expected the trials of "
            f"overcooked-ai 1.1.0 (reinstall it with `{INSTALL_HINT}`)"
        )
    return layout, groups, {}


_SECONDS: dict[tuple[str, str, int], float] = {}
_CACHE_FORMAT = 1
_CACHE: dict[str, Path | None] = {"directory": None}
_STATUS: dict[str, str] = {}
_READ_SECONDS: dict[str, float] = {}
# The modules whose code decides what a parsed trial holds: a change to one of them is a new key.
_PARSING_MODULES = ("_package.py", "records.py", "layouts.py", "encoding.py", "trials.py")


@functools.cache
def _trial(name: str, source: str, worker: int) -> Trial:
    layout, groups, cache = _layout_rows(name)
    start = time.perf_counter()
    trial = _parse_trial(layout, source, worker, groups[(source, worker)], cache)
    _SECONDS[(name, source, worker)] = time.perf_counter() - start
    return trial


def use_trial_cache(directory: str | os.PathLike | None) -> Path | None:
    """Keep the parsed trials of each layout in ``directory``, shared by every process using it.

    Parsing a layout's trials takes seconds (every state goes through overcooked-ai's classes);
    with a cache folder, the first process to need a layout parses all of its trials once and
    writes them (atomically) to ``overcooked-trials-<layout>-<key>.npz``, and every later process
    reads that file instead of the recordings. The key (:func:`trial_cache_key`) holds the data
    files' names, sizes and modification times and a digest of the parsing code, so a reinstalled
    package or a change of the parsing gives a new entry. None turns the cache off (each process
    parses what it reads, trial by trial).

    Parameters
    ----------
    directory : path-like or None

    Returns
    -------
    Path or None
        The folder used before.
    """
    if directory is not None and not isinstance(directory, str | os.PathLike):
        raise TypeError(
            f"directory: got a {type(directory).__name__}; expected a path-like or None"
        )
    before = _CACHE["directory"]
    _CACHE["directory"] = None if directory in (None, "") else Path(directory)
    return before


@functools.cache
def _code_digest() -> str:
    here = Path(__file__).parent
    h = hashlib.sha256()
    for name in _PARSING_MODULES:
        h.update(name.encode())
        h.update((here / name).read_bytes())
    try:
        h.update(importlib.metadata.version("overcooked-ai").encode())
    except importlib.metadata.PackageNotFoundError:
        pass
    return h.hexdigest()


def trial_cache_key(layout: str) -> dict[str, Any]:
    """What identifies a layout's parsed trials on disk: the data files and the parsing code."""
    name = check_choice("layout", layout, LAYOUTS)
    files = {}
    for source, path in data_files().items():
        info = path.stat()
        files[source] = [path.name, int(info.st_size), int(info.st_mtime_ns)]
    return {"format": _CACHE_FORMAT, "layout": name, "data": files, "code": _code_digest()}


def _cache_file(directory: Path, key: dict[str, Any]) -> Path:
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
    return directory / f"overcooked-trials-{key['layout']}-{digest}.npz"


def _write_layout(path: Path, key: dict[str, Any], layout: Layout, trials: list[Trial]) -> None:
    header = {
        "key": key,
        "grid": list(layout.grid),
        "trials": [[t.source, t.trial, t.steps] for t in trials],
    }
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        np.savez_compressed(
            handle,
            header=np.array(json.dumps(header)),
            states=np.concatenate([t.states for t in trials]),
            reward=np.concatenate([t.reward for t in trials]),
            score=np.concatenate([t.score for t in trials]),
        )


def _read_layout(path: Path, key: dict[str, Any]) -> tuple[Layout, dict] | None:
    """The layout and trials of a cache file, or None when it is unreadable or of another key."""
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            states, reward, score = data["states"], data["reward"], data["score"]
    except (OSError, ValueError, KeyError):
        return None
    if header.get("key") != key:
        return None
    layout = layout_of(key["layout"], tuple(header["grid"]))
    trials: dict[tuple[str, int], Trial] = {}
    row = 0  # the trials' steps lie one after another; each keeps one more state than steps
    for source, worker, steps in header["trials"]:
        trials[(source, int(worker))] = Trial(
            layout=layout.name,
            trial=int(worker),
            source=source,
            states=states[row + len(trials) : row + len(trials) + steps + 1],
            reward=reward[row : row + steps],
            score=score[row : row + steps],
        )
        row += steps
    return layout, trials


@functools.cache
def _cached_layout(name: str, directory: Path) -> tuple[Layout, dict[tuple[str, int], Trial]]:
    key = trial_cache_key(name)
    path = _cache_file(directory, key)
    start = time.perf_counter()
    found = _read_layout(path, key) if path.is_file() else None
    if found is not None:
        _STATUS[name] = "hit"
        _READ_SECONDS[name] = time.perf_counter() - start
        return found
    layout, groups, _ = _layout_rows(name)
    trials = {k: _trial(name, *k) for k in groups}
    _write_layout(path, key, layout, list(trials.values()))
    _STATUS[name] = "miss"
    _READ_SECONDS[name] = time.perf_counter() - start
    return layout, trials


def _cached(name: str) -> tuple[Layout, dict[tuple[str, int], Trial]] | None:
    directory = _CACHE["directory"]
    return None if directory is None else _cached_layout(name, directory)


def trial_cache_status(layout: str | None = None) -> dict[str, str]:
    """Per layout read so far in this process: ``"hit"`` (read from the trial cache), ``"miss"``
    (parsed and written to it) or ``"off"`` (parsed, no cache folder)."""
    names = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    out = {}
    for name in names:
        if name in _STATUS:
            out[name] = _STATUS[name]
        elif any(k[0] == name for k in _SECONDS):
            out[name] = "off"
    return out


def trial_kitchen(layout: str) -> Layout:
    """The :class:`~stratexplain.tasks.overcooked.layouts.Layout` of a layout's trials (the grid
    the recordings store, or the trial cache's)."""
    name = check_choice("layout", layout, LAYOUTS)
    cached = _cached(name)
    return cached[0] if cached is not None else _layout_rows(name)[0]


def trial_keys(layout: str) -> list[tuple[str, int]]:
    """The trials of a layout as ``(source, workerid_num)``, in file then worker order (nothing is
    parsed without a trial cache)."""
    name = check_choice("layout", layout, LAYOUTS)
    cached = _cached(name)
    return list(cached[1] if cached is not None else _layout_rows(name)[1])


def load_trial(layout: str, source: str, trial: int) -> Trial:
    """One trial, parsed on first use (or read from the trial cache) and kept in-process.

    Parameters
    ----------
    layout : str
    source : str
        ``"train"`` or ``"test"``.
    trial : int
        Its ``workerid_num``.
    """
    name = check_choice("layout", layout, LAYOUTS)
    key = (check_choice("source", source, SOURCES), trial)
    keys = trial_keys(name)
    if key not in keys:
        raise ValueError(f"trial: got ({name}, {source}, {trial}); expected one of {keys}")
    cached = _cached(name)
    if cached is not None:
        return cached[1][key]
    return _trial(name, key[0], int(trial))


def load_trials(layout: str | None = None) -> list[Trial]:
    """The trials of one layout, or of all five, each parsed on first use and kept in-process.

    With a trial cache (:func:`use_trial_cache`) a layout's trials are read from it, or parsed
    all at once and written to it.

    Parameters
    ----------
    layout : str, optional
        One of :data:`~stratexplain.tasks.overcooked.layouts.LAYOUTS`; None reads every layout.

    Returns
    -------
    list of Trial
        Ordered by layout (in :data:`LAYOUTS` order), then file (train, test), then
        ``workerid_num``.

    Raises
    ------
    HumanDataUnavailable
        When overcooked-ai 1.1.0 or its data is missing or unreadable.
    ValueError
        For an unknown layout, or a state that does not parse (naming the trial and step).

    Examples
    --------
    >>> len(load_trials("cramped_room"))
    16
    """
    names: Sequence[str] = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    return [load_trial(name, s, w) for name in names for s, w in trial_keys(name)]


def parse_seconds(layout: str | None = None) -> float:
    """Seconds spent so far in this process parsing the trials of ``layout`` (all when None)."""
    names = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    return float(sum(v for k, v in _SECONDS.items() if k[0] in names))


def cache_seconds(layout: str | None = None) -> float:
    """Seconds spent so far in this process getting ``layout``'s trials through the trial cache
    (reading the file on a hit; parsing and writing on a miss)."""
    names = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    return float(sum(v for k, v in _READ_SECONDS.items() if k in names))


def clear_cache() -> None:
    """Forget the trials read so far in this process (the trial cache folder stays as it is)."""
    _frames.cache_clear()
    _layout_rows.cache_clear()
    _trial.cache_clear()
    _cached_layout.cache_clear()
    _SECONDS.clear()
    _STATUS.clear()
    _READ_SECONDS.clear()
