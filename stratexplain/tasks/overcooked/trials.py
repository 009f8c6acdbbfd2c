"""The human-human trials shipped with overcooked-ai 1.1.0, read from the installed package.

The package ships two pickled pandas DataFrames, ``overcooked_ai_py/data/human_data/
clean_train_trials.pickle`` and ``clean_test_trials.pickle`` (Carroll et al., NeurIPS 2019), one
row per time step of a trial, a trial being a ``(layout_name, workerid_num)`` pair. This module
finds them, reads them and parses every state with overcooked-ai's own classes:

- the states are stored in the game's 2019 format (a Python-literal string; ``objects`` a dict
  keyed ``"x,y"``, soups as ``state: [ingredient, count, cooking ticks]``, an ``order_list``),
  which ``OvercookedState.from_dict`` of 1.1.0 does not parse; :func:`convert_state` turns one into
  the 1.1.0 format (objects as a list, the order list as ``all_orders``), and the legacy soup
  entries are read by overcooked-ai's ``SoupState.from_dict``;
- every distinct state string is parsed once per layout (a third of the steps are waits that
  repeat the state), and each trial is parsed on first use and kept in-process
  (:func:`load_trial`, :func:`load_trials`), so a trial costs its parsing once per process and a
  small sample of episodes parses only the trials it draws from.

The parsed states are encoded as vectors (:mod:`~stratexplain.tasks.overcooked.encoding`).
"""

from __future__ import annotations

import ast
import functools
import importlib.util
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice
from stratexplain.tasks.overcooked._package import import_overcooked
from stratexplain.tasks.overcooked.layouts import LAYOUTS, Layout, layout_of

__all__ = [
    "INSTALL_HINT",
    "SOURCES",
    "HumanDataUnavailable",
    "Trial",
    "convert_state",
    "data_files",
    "load_trial",
    "load_trials",
    "parse_seconds",
    "trial_keys",
    "parse_action",
    "parse_literal",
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


_JSON_TABLE = str.maketrans({"'": '"'})


def parse_literal(text: str) -> Any:
    """A Python-literal string of the recordings (a state or a joint action) as Python data.

    The strings hold only dicts, lists, numbers, quoted words and ``True``/``False``, so the fast
    path reads them as JSON after swapping the quotes and the booleans; anything else falls back to
    :func:`ast.literal_eval`, which defines what the strings mean.

    Examples
    --------
    >>> parse_literal("[[0, -1], 'INTERACT']")
    [[0, -1], 'INTERACT']
    """
    if not isinstance(text, str):
        raise TypeError(f"got a {type(text).__name__}; expected a Python-literal string")
    if "None" not in text:
        try:
            return json.loads(
                text.translate(_JSON_TABLE).replace("True", "true").replace("False", "false")
            )
        except ValueError:
            pass
    return ast.literal_eval(text)


def convert_state(old: dict[str, Any]) -> dict[str, Any]:
    """A state of the 2019 recordings in the format ``OvercookedState.from_dict`` of 1.1.0 reads.

    ``objects`` (a dict keyed ``"x,y"``) becomes a list (positions stay lists, which
    overcooked-ai turns into tuples; its ``from_dict`` deep-copies lists faster than tuples); the ``order_list`` (``["onion"]``: a three-onion soup) becomes ``all_orders``; soups keep their
    legacy ``state`` entry, which 1.1.0's ``SoupState.from_dict`` reads. ``pot_explosion`` is
    dropped (it is False throughout the recordings).

    Examples
    --------
    >>> old = {"players": [{"position": [1, 2], "orientation": [0, -1]}], "objects":
    ...        {"3,0": {"name": "soup", "position": [3, 0], "state": ["onion", 1, 0]}},
    ...        "order_list": ["onion"], "pot_explosion": False}
    >>> new = convert_state(old)
    >>> new["players"][0]["position"], new["objects"][0]["state"]
    ([1, 2], ['onion', 1, 0])
    >>> new["all_orders"]
    [{'ingredients': ['onion', 'onion', 'onion']}]
    """
    players = []
    for player in old["players"]:
        held = player.get("held_object")
        players.append(
            {
                "position": player["position"],
                "orientation": player["orientation"],
                "held_object": held,
            }
        )
    objects = list(dict(old["objects"]).values())
    orders = [{"ingredients": [name] * 3} for name in old.get("order_list") or ["onion"]]
    # One order per recipe: the game's order list repeats a recipe once per order.
    unique = [o for i, o in enumerate(orders) if o not in orders[:i]]
    return {"players": players, "objects": objects, "all_orders": unique, "timestep": 0}


def parse_action(value: Any) -> tuple[Any, Any]:
    """A recorded joint action as two overcooked-ai actions (a direction tuple or ``"interact"``).

    Examples
    --------
    >>> parse_action("[[0, 0], 'INTERACT']")
    ((0, 0), 'interact')
    """
    raw = parse_literal(value) if isinstance(value, str) else value
    if not isinstance(raw, list | tuple) or len(raw) != 2:
        raise ValueError(f"got {value!r}; expected a pair of actions")
    out = []
    for a in raw:
        if isinstance(a, str) and a.upper() == "INTERACT":
            out.append("interact")
        elif isinstance(a, list | tuple) and len(a) == 2:
            out.append((int(a[0]), int(a[1])))
        else:
            raise ValueError(f"got the action {a!r}; expected [dx, dy] or 'INTERACT'")
    return tuple(out)  # type: ignore[return-value]


def _parse_trial(
    layout: Layout, source: str, worker: int, rows: pd.DataFrame, cache: dict
) -> Trial:
    import_overcooked()
    from overcooked_ai_py.mdp.overcooked_mdp import OvercookedState

    from stratexplain.tasks.overcooked.encoding import encode_state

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


@functools.cache
def _trial(name: str, source: str, worker: int) -> Trial:
    layout, groups, cache = _layout_rows(name)
    start = time.perf_counter()
    trial = _parse_trial(layout, source, worker, groups[(source, worker)], cache)
    _SECONDS[(name, source, worker)] = time.perf_counter() - start
    return trial


def trial_keys(layout: str) -> list[tuple[str, int]]:
    """The trials of a layout as ``(source, workerid_num)``, in file then worker order (nothing is
    parsed)."""
    name = check_choice("layout", layout, LAYOUTS)
    return list(_layout_rows(name)[1])


def load_trial(layout: str, source: str, trial: int) -> Trial:
    """One trial, parsed on first use and kept in-process.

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
    if key not in _layout_rows(name)[1]:
        raise ValueError(
            f"trial: got ({name}, {source}, {trial}); expected one of {trial_keys(name)}"
        )
    return _trial(name, key[0], int(trial))


def load_trials(layout: str | None = None) -> list[Trial]:
    """The trials of one layout, or of all five, each parsed on first use and kept in-process.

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
    return [_trial(name, s, w) for name in names for s, w in trial_keys(name)]


def parse_seconds(layout: str | None = None) -> float:
    """Seconds spent so far in this process parsing the trials of ``layout`` (all when None)."""
    names = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    return float(sum(v for k, v in _SECONDS.items() if k[0] in names))


def clear_cache() -> None:
    """Forget the trials read so far (the next :func:`load_trials` reads the files again)."""
    _frames.cache_clear()
    _layout_rows.cache_clear()
    _trial.cache_clear()
    _SECONDS.clear()
