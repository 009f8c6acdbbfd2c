"""overcooked-ai 1.1.0's kitchens with the dynamics of the 2019 recordings, and a trial replay.

It holds the one NumPy-2 shim for overcooked-ai's environment, planners and agents
(:func:`import_planning`), the kitchens as :class:`DataGridworld` (a pot starts cooking on its third
onion, an empty-handed INTERACT on a pot does nothing), :func:`replay_trial` (a trial's recorded
joint actions stepped from its first state and compared with the recorded states), the shared
counters of a kitchen that separates its players, and the planners' ``MediumLevelActionManager``
cached in our own cache directory (:func:`action_manager`).

Paper: Sec. VI (the robot's environment); the data: Carroll et al. (2019).
Guide: docs/overcooked-partner.md.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import pickle
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._io import atomic_path
from stratexplain._validation import check_choice, check_int
from stratexplain.tasks.overcooked._package import import_overcooked
from stratexplain.tasks.overcooked.encoding import (
    AGENTS,
    COOK_TIME,
    PLAYER_FIELDS,
    decode_state,
    encode_state,
    state_columns,
)
from stratexplain.tasks.overcooked.layouts import LAYOUTS, Layout
from stratexplain.tasks.overcooked.trials import load_trial, trial_keys

__all__ = [
    "MLAM_PARAMS",
    "SOUP_REWARD",
    "action_manager",
    "data_mdp",
    "mlam_params",
    "import_planning",
    "replay_rate",
    "replay_trial",
    "shared_counters",
    "step",
    "trial_layout_of",
]

SOUP_REWARD = 5
"""Points per delivered soup in the recordings."""

MLAM_PARAMS: dict[str, Any] = {
    "start_orientations": False,
    "wait_allowed": False,
    "counter_goals": [],
    "counter_drop": [],
    "counter_pickup": [],
    "same_motion_goals": True,
}
"""Parameters of the medium-level action manager: overcooked-ai's defaults for its planners
(counters are left out of the planners' goals, as in its ``NO_COUNTERS_PARAMS``); a kitchen whose
players are separated adds its :func:`shared_counters` (:func:`mlam_params`)."""


@functools.cache
def shared_counters(layout: str) -> tuple[tuple[int, int], ...]:
    """The counters two separated parts of a kitchen's floor both touch (its hand-over squares).

    A square of floor belongs to the part of the floor it is connected to by moves; a counter is
    shared when it is next to squares of two parts. Empty for the kitchens whose players can
    reach each other.

    Examples
    --------
    >>> shared_counters("random0")
    ((2, 1), (2, 2), (2, 3))
    >>> shared_counters("cramped_room")
    ()
    """
    mdp = data_mdp(check_choice("layout", layout, LAYOUTS))
    floor = set(mdp.get_valid_player_positions())
    part: dict[tuple[int, int], int] = {}
    for square in sorted(floor):
        if square in part:
            continue
        part[square], todo = len(set(part.values())), [square]
        while todo:
            x, y = todo.pop()
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if n in floor and n not in part:
                    part[n] = part[square]
                    todo.append(n)
    shared = []
    for x, y in sorted(mdp.terrain_pos_dict["X"]):
        near = {part[n] for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)) if n in part}
        if len(near) > 1:
            shared.append((int(x), int(y)))
    return tuple(shared)


def mlam_params(layout: str) -> dict[str, Any]:
    """:data:`MLAM_PARAMS` for a kitchen: its :func:`shared_counters` as the planners' counter
    goals and the squares where items may be dropped and picked up (a hand-over)."""
    shared = list(shared_counters(layout))
    return {
        **MLAM_PARAMS,
        "counter_goals": shared,
        "counter_drop": list(shared),
        "counter_pickup": list(shared),
    }


def import_planning() -> None:
    """Import overcooked-ai's environment, planners and agents under NumPy 2.

    They read ``np.Inf``, which NumPy 2 removed; it is set to ``np.inf`` (the same value) when
    absent. Call this before importing ``overcooked_ai_py.mdp.overcooked_env``,
    ``overcooked_ai_py.planning`` or ``overcooked_ai_py.agents``.
    """
    if not hasattr(np, "Inf"):
        setattr(np, "Inf", np.inf)  # noqa: B010 (ruff's NumPy-2 rule flags the attribute)
    import_overcooked()
    if "overcooked_ai_py.agents.agent" not in sys.modules:
        import overcooked_ai_py.agents.agent  # noqa: F401
        import overcooked_ai_py.mdp.overcooked_env  # noqa: F401
        import overcooked_ai_py.planning.planners  # noqa: F401


@functools.cache
def _gridworld_class() -> type:
    import_overcooked()
    from overcooked_ai_py.mdp.overcooked_mdp import OvercookedGridworld

    class DataGridworld(OvercookedGridworld):
        """An ``OvercookedGridworld`` whose pots start cooking on their third ingredient, and
        where an empty-handed INTERACT on a pot does nothing (as in the 2019 game)."""

        def soup_to_be_cooked_at_location(self, state: Any, pos: Any) -> bool:
            return False

        def resolve_interacts(self, new_state: Any, joint_action: Any, events_infos: Any) -> Any:
            rewards = super().resolve_interacts(new_state, joint_action, events_infos)
            for obj in new_state.objects.values():
                if obj.name == "soup" and obj.is_full and obj.is_idle:
                    obj.begin_cooking()
            return rewards

    DataGridworld.__module__ = __name__
    DataGridworld.__qualname__ = "DataGridworld"
    return DataGridworld


def __getattr__(name: str) -> Any:
    if name == "DataGridworld":
        return _gridworld_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@functools.cache
def data_mdp(layout: str) -> Any:
    """The kitchen ``layout`` as a :class:`DataGridworld` (the recordings' grid and dynamics).

    Parameters
    ----------
    layout : str
        One of :data:`~stratexplain.tasks.overcooked.layouts.LAYOUTS`.

    Examples
    --------
    >>> mdp = data_mdp("cramped_room")
    >>> type(mdp).__name__, mdp.get_pot_locations()
    ('DataGridworld', [(2, 0)])
    """
    kitchen = trial_layout_of(layout)
    mdp = kitchen.mdp.__class__.__new__(_gridworld_class())
    mdp.__dict__.update(kitchen.mdp.__dict__)
    # The recordings' only order is a three-onion soup; a kitchen built from a grid (random0,
    # random3) would otherwise start with every recipe ordered, which overcooked-ai's planning
    # agents refuse.
    mdp.start_all_orders = [{"ingredients": ["onion"] * 3}]
    return mdp


def trial_layout_of(layout: str) -> Layout:
    """The :class:`~stratexplain.tasks.overcooked.layouts.Layout` the trial reader built for
    ``layout`` (from its first trial's recorded grid)."""
    name = check_choice("layout", layout, LAYOUTS)
    from stratexplain.tasks.overcooked.dataset import trial_layout

    return trial_layout(name)


def step(mdp: Any, state: Any, joint_action: tuple[Any, Any]) -> tuple[Any, int, dict]:
    """One step of the game: the next state, the soups delivered in it and overcooked-ai's infos.

    Parameters
    ----------
    mdp : OvercookedGridworld
        Usually :func:`data_mdp`.
    state : OvercookedState
    joint_action : pair of overcooked-ai actions

    Returns
    -------
    next_state : OvercookedState
    soups : int
        Soups delivered in this step (0, 1 or 2).
    infos : dict
        overcooked-ai's ``get_state_transition`` infos (``event_infos`` and the rewards).
    """
    new, infos = mdp.get_state_transition(state, tuple(joint_action))
    soups = int(sum(infos["event_infos"]["soup_delivery"]))
    return new, soups, infos


def _comparable(vectors: np.ndarray, layout: Layout) -> np.ndarray:
    """The columns ``state_match`` compares (no actions, no step, no soup columns), ticks capped."""
    cols = state_columns(layout)
    keep = [
        i
        for i, c in enumerate(cols)
        if not c.endswith(".action") and c not in ("step", "soup.pot", "soup.stage")
    ]
    out = np.asarray(vectors, dtype=float)[:, keep].copy()
    names = [cols[i] for i in keep]
    for j, c in enumerate(names):
        if c.endswith(".ticks"):
            out[:, j] = np.minimum(out[:, j], COOK_TIME)
    return out


def _source_of(layout: str, trial: int) -> str:
    sources = [s for s, w in trial_keys(layout) if w == trial]
    if not sources:
        raise ValueError(
            f"trial: got {trial!r}; expected a workerid_num of the layout {layout!r}, one of "
            f"{sorted({w for _, w in trial_keys(layout)})}"
        )
    return sources[0]


def replay_trial(layout: str, trial: int) -> pd.DataFrame:
    """Step a trial's recorded joint actions from its recorded first state.

    Parameters
    ----------
    layout : str
        One of :data:`~stratexplain.tasks.overcooked.layouts.LAYOUTS`.
    trial : int
        The team's ``workerid_num`` (``trial_summary()["trial"]``).

    Returns
    -------
    DataFrame
        One row per recorded step: ``step``, ``state_match`` (the state the replay reaches equals
        the recorded next state in players' squares, facings, held items, pots and counters),
        ``soups`` (delivered in the replay's step), ``reward`` and ``recorded_reward``, ``score``
        and ``recorded_score`` (running sums). ``attrs`` holds ``score_match`` (the replay's
        running score equals the recorded one at every step), ``layout``, ``trial`` and
        ``source``.

    Examples
    --------
    >>> rows = replay_trial("cramped_room", 3)
    >>> bool(rows["state_match"].mean() > 0.999), rows.attrs["score_match"]
    (True, True)
    """
    name = check_choice("layout", layout, LAYOUTS)
    worker = check_int("trial", trial)
    source = _source_of(name, worker)
    recorded = load_trial(name, source, worker)
    kitchen = trial_layout_of(name)
    mdp = data_mdp(name)
    import_overcooked()
    from overcooked_ai_py.mdp.actions import Action

    width = len(PLAYER_FIELDS)
    actions = recorded.states[:-1, [i * width + 4 for i in range(len(AGENTS))]].astype(int)
    state = decode_state(recorded.states[0], kitchen)
    reached = []
    soups = np.zeros(recorded.steps, dtype=int)
    for t in range(recorded.steps):
        joint = tuple(Action.ALL_ACTIONS[a] for a in actions[t])
        state, soups[t], _ = step(mdp, state, joint)
        reached.append(encode_state(state, (None, None), kitchen, t + 1))
    match = np.all(
        _comparable(np.array(reached), kitchen) == _comparable(recorded.states[1:], kitchen), axis=1
    )
    reward = soups * SOUP_REWARD
    rows = pd.DataFrame(
        {
            "step": np.arange(recorded.steps),
            "state_match": match,
            "soups": soups,
            "reward": reward,
            "recorded_reward": recorded.reward,
            "score": np.cumsum(reward),
            "recorded_score": np.cumsum(recorded.reward),
        }
    )
    rows.attrs.update(
        layout=name,
        trial=worker,
        source=source,
        score_match=bool(np.array_equal(rows["score"], rows["recorded_score"])),
    )
    return rows


def replay_rate(
    layouts: tuple[str, ...] = LAYOUTS, limit: int | None = None, progress: bool = False
) -> pd.DataFrame:
    """:func:`replay_trial` over every trial of ``layouts`` (the first ``limit`` of each when
    given): one row per trial.

    Returns
    -------
    DataFrame
        ``layout``, ``trial``, ``source``, ``steps``, ``matched`` (steps whose state matches),
        ``match_rate``, ``score_match``, ``recorded_soups``.
    """
    from stratexplain.progress import progress_bar as tqdm

    if limit is not None:
        limit = check_int("limit", limit, low=1)
    keys = [(name, w) for name in layouts for _, w in trial_keys(name)[:limit]]
    out = []
    for name, worker in tqdm(keys, desc="replay", disable=not progress):
        rows = replay_trial(name, worker)
        out.append(
            {
                "layout": name,
                "trial": worker,
                "source": rows.attrs["source"],
                "steps": len(rows),
                "matched": int(rows["state_match"].sum()),
                "match_rate": float(rows["state_match"].mean()),
                "score_match": rows.attrs["score_match"],
                "recorded_soups": int(rows["recorded_reward"].sum() // SOUP_REWARD),
            }
        )
    return pd.DataFrame(out)


def _mlam_file(layout: str, cache_dir: Path) -> Path:
    import overcooked_ai_py

    version = getattr(overcooked_ai_py, "__version__", "1.1.0")
    kitchen = trial_layout_of(layout)
    key = repr((kitchen.grid, sorted(mlam_params(layout).items()), version, "auto-cook")).encode()
    return cache_dir / f"mlam-{layout}-{hashlib.sha256(key).hexdigest()[:16]}.pickle"


def action_manager(layout: str, cache_dir: str | os.PathLike | None) -> Any:
    """overcooked-ai's ``MediumLevelActionManager`` for a kitchen, computed once per cache.

    Parameters
    ----------
    layout : str
    cache_dir : path-like or None
        Where the pickle is kept (``mlam-<layout>-<hash>.pickle``, written atomically); None
        computes it in memory only. Never the installed package's ``data/planners`` folder.

    Returns
    -------
    MediumLevelActionManager
        Its ``mdp`` is :func:`data_mdp` of the layout; ``motion_planner`` and
        ``joint_motion_planner`` come with it.
    """
    name = check_choice("layout", layout, LAYOUTS)
    import_planning()
    from overcooked_ai_py.planning.planners import MediumLevelActionManager

    return _cached_manager(
        name, None if cache_dir is None else str(cache_dir), MediumLevelActionManager
    )


@contextlib.contextmanager
def _motion_planners_in_memory() -> Iterator[None]:
    """While building a manager, compute overcooked-ai's motion planners in memory.

    Its joint planner rolls plans out in an ``OvercookedEnv``, whose motion planner comes from
    ``MotionPlanner.from_pickle_or_compute``: that writes ``<layout>_mp.pkl`` into the installed
    package's ``data/planners`` folder. Here it is computed in memory instead, once per kitchen
    and counter goals of the build.
    """
    from overcooked_ai_py.planning.planners import MotionPlanner

    original = MotionPlanner.__dict__["from_pickle_or_compute"]
    built: dict[tuple, Any] = {}

    def in_memory(mdp: Any, counter_goals: Any, *args: Any, **kwargs: Any) -> Any:
        key = (id(mdp), tuple(map(tuple, counter_goals)))
        if key not in built:
            built[key] = MotionPlanner(mdp, counter_goals)
        return built[key]

    MotionPlanner.from_pickle_or_compute = staticmethod(in_memory)
    try:
        yield
    finally:
        MotionPlanner.from_pickle_or_compute = original


@functools.cache
def _cached_manager(name: str, cache_dir: str | None, cls: type) -> Any:
    mdp = data_mdp(name)
    if cache_dir is not None:
        path = _mlam_file(name, Path(cache_dir))
        if path.is_file():
            try:
                with path.open("rb") as f:
                    manager = pickle.load(f)
                manager.mdp = mdp
                manager.motion_planner.mdp = mdp
                manager.joint_motion_planner.mdp = mdp
                return manager
            except (OSError, pickle.UnpicklingError, EOFError, AttributeError):
                pass  # an unreadable entry is recomputed and replaced
    with _motion_planners_in_memory():
        manager = cls(mdp, mlam_params(name))
    if cache_dir is not None:
        with atomic_path(path) as tmp, tmp.open("wb") as f:
            pickle.dump(manager, f, pickle.HIGHEST_PROTOCOL)
    return manager
