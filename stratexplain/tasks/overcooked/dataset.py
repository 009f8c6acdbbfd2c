"""The soup episodes of a layout as a dataset, their strategy vectors, and the tables of roles.

Paper: Sec. IV-A on real teams (beyond the paper).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice, check_int, check_number
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.overcooked.encoding import AGENTS, PLAYER_FIELDS, state_columns
from stratexplain.tasks.overcooked.episodes import (
    SoupEpisode,
    episode_states,
    role_combination,
    soup_episodes,
)
from stratexplain.tasks.overcooked.events import trial_events
from stratexplain.tasks.overcooked.layouts import LAYOUTS, Layout
from stratexplain.tasks.overcooked.trials import (
    Trial,
    load_trial,
    load_trials,
    trial_keys,
    trial_kitchen,
)

__all__ = [
    "DEFAULT_WEIGHT",
    "QUARTERS",
    "ROLE_FEATURES",
    "SUMMARY_COLUMNS",
    "episode_dataset",
    "latent_columns",
    "layout_episodes",
    "role_crosstab",
    "role_table",
    "trial_layout",
    "trial_summary",
]

ROLE_FEATURES: tuple[str, ...] = (
    "onions_in_P1",
    "onions_fetched_P1",
    "dish_P1",
    "plate_P1",
    "serve_P1",
)
_ROLE_WEIGHTS = (1 / math.sqrt(2),) * 2 + (1 / math.sqrt(3),) * 3
QUARTERS: tuple[str, ...] = ("top_left", "top_right", "bottom_left", "bottom_right")
DEFAULT_WEIGHT = 0.25
"""The default ``pot_weight`` and ``occupancy_weight``."""

SUMMARY_COLUMNS: tuple[str, ...] = (
    "layout", "trial", "source", "steps", "score", "soups_delivered",
    "onions_player0", "onions_player1", "dishes_player0", "dishes_player1",
    "deliveries_player0", "deliveries_player1",
)  # fmt: skip


def latent_columns() -> tuple[str, ...]:
    """The names of the latent strategy vector's entries (see the module's docstring)."""
    occupancy = [f"{a}.{q}" for a in AGENTS for q in QUARTERS]
    return (*ROLE_FEATURES, "pot", *occupancy)


def trial_layout(layout: str) -> Layout:
    """The :class:`~stratexplain.tasks.overcooked.layouts.Layout` of a layout's trials."""
    return trial_kitchen(layout)


def layout_episodes(layout: str) -> list[tuple[Trial, SoupEpisode]]:
    """Every soup of every trial of a layout, complete or not (lapped or not), with its trial."""
    room = trial_layout(layout)
    return [(t, e) for t in load_trials(layout) for e in soup_episodes(t, room)]


def _occupancy(states: np.ndarray, room: Layout) -> list[float]:
    width = len(PLAYER_FIELDS)
    out = []
    for p in range(len(AGENTS)):
        x, y = states[:, p * width], states[:, p * width + 1]
        top, left = y < room.height / 2, x < room.width / 2
        for in_top, in_left in ((True, True), (True, False), (False, True), (False, False)):
            out.append(float(np.mean((top == in_top) & (left == in_left))))
    return out


def episode_latent(
    trial: Trial,
    episode: SoupEpisode,
    room: Layout,
    pot_weight: float = DEFAULT_WEIGHT,
    occupancy_weight: float = DEFAULT_WEIGHT,
) -> np.ndarray:
    """The latent strategy vector of one complete soup episode (columns :func:`latent_columns`)."""
    roles = episode.roles()
    raw = [
        roles["onions_in_P1"] / 3,
        roles["onions_fetched_P1"] / 3,
        roles["dish_P1"],
        roles["plate_P1"],
        roles["serve_P1"],
    ]
    pot = episode.pot / max(len(room.pots) - 1, 1)
    occupancy = _occupancy(trial.states[episode.steps], room)
    return np.array(
        [w * v for w, v in zip(_ROLE_WEIGHTS, raw, strict=True)]
        + [pot_weight * pot]
        + [occupancy_weight * v for v in occupancy]
    )


def episode_dataset(
    layout: str,
    n: int | None = None,
    seed: int = 0,
    pot_weight: float = DEFAULT_WEIGHT,
    occupancy_weight: float = DEFAULT_WEIGHT,
) -> TrajectoryDataset:
    """The complete soup episodes of a layout as a dataset of trajectories and strategy vectors.

    Complete soups that were lapped (their pot's next soup plated before their delivery) are left
    out.

    Parameters
    ----------
    layout : str
        One of :data:`~stratexplain.tasks.overcooked.layouts.LAYOUTS`.
    n : int, optional
        At most this many episodes. None: every complete soup of the layout. Else whole trials are
        drawn in a seeded order, and their soups taken until there are ``n`` (the last trial's
        first ones), so only the trials drawn are parsed; the episodes keep the recordings' order.
    seed : int
        Seed of the order in which trials are drawn.
    pot_weight, occupancy_weight : float
        Weights of the pot and of the occupancy in the latent vector (>= 0).

    Returns
    -------
    TrajectoryDataset
        Agents ``("P1", "P2")``; columns :func:`~stratexplain.tasks.overcooked.encoding.state_columns`;
        latents :func:`latent_columns`; no labels (nobody knows the teams' strategies). Extras:
        ``trial`` (``workerid_num``), ``source``, ``start`` and ``end`` (steps in the trial),
        ``pot``, ``role_combination`` and the role counts of
        :meth:`~stratexplain.tasks.overcooked.episodes.SoupEpisode.roles`. Metadata: the layout,
        its grid and pot names, the latent columns and weights, and ``soups`` and
        ``complete_soups``: the soups of the trials read (complete or not) and the complete ones,
        ``lapped_soups``: the complete ones left out as lapped (see
        :mod:`~stratexplain.tasks.overcooked.episodes`).

    Examples
    --------
    >>> ds = episode_dataset("cramped_room", n=10, seed=0)
    >>> len(ds), ds.agents, ds.extras["source"][:2].tolist()
    (10, ('P1', 'P2'), ['train', 'train'])
    """
    layout = check_choice("layout", layout, LAYOUTS)
    seed = check_int("seed", seed, low=0)
    pot_weight = check_number("pot_weight", pot_weight, low=0)
    occupancy_weight = check_number("occupancy_weight", occupancy_weight, low=0)
    room = trial_layout(layout)
    keys = trial_keys(layout)
    if n is not None:
        n = check_int("n", n, low=2)
        keys = [keys[i] for i in np.random.default_rng(seed).permutation(len(keys))]
    everything, chosen = [], []
    for source, worker in keys:
        trial = load_trial(layout, source, worker)
        soups = soup_episodes(trial, room)
        everything += soups
        chosen += [(trial, e) for e in soups if e.complete and not e.lapped]
        if n is not None and len(chosen) >= n:
            break
    if n is not None:
        chosen = chosen[:n]
    order = {key: i for i, key in enumerate(trial_keys(layout))}
    chosen.sort(key=lambda te: (order[(te[0].source, te[0].trial)], te[1].start, te[1].pot))
    if len(chosen) < 2:
        raise ValueError(f"layout: got {len(chosen)} complete soups in {layout!r}; expected >= 2")
    roles = [e.roles() for _, e in chosen]
    extras: dict[str, np.ndarray] = {
        "trial": np.array([e.trial for _, e in chosen]),
        "source": np.array([e.source for _, e in chosen]),
        "start": np.array([e.start for _, e in chosen]),
        "end": np.array([e.end for _, e in chosen]),
        "pot": np.array([e.pot for _, e in chosen]),
        "role_combination": np.array([role_combination(e) for _, e in chosen]),
        **{key: np.array([r[key] for r in roles]) for key in roles[0]},
    }
    return TrajectoryDataset(
        trajectories=[episode_states(t, e) for t, e in chosen],
        latents=np.array(
            [episode_latent(t, e, room, pot_weight, occupancy_weight) for t, e in chosen]
        ),
        agents=AGENTS,
        state_columns=state_columns(room),
        extras=extras,
        metadata={
            "task": "overcooked",
            "layout": layout,
            "grid": list(room.grid),
            "pot_names": list(room.pot_names),
            "latent_columns": list(latent_columns()),
            "pot_weight": pot_weight,
            "occupancy_weight": occupancy_weight,
            "soups": len(everything),
            "complete_soups": sum(e.complete for e in everything),
            "lapped_soups": sum(e.lapped for e in everything),
            "seed": seed,
        },
    )


def trial_summary(layout: str | None = None) -> pd.DataFrame:
    """One row per trial: its length, score, soups and what each player picked up and handed in.

    Parameters
    ----------
    layout : str, optional
        One layout; None gives all five (76 trials).

    Returns
    -------
    DataFrame
        Columns :data:`SUMMARY_COLUMNS`: ``layout``, ``trial`` (``workerid_num``), ``source``
        (``"train"`` or ``"test"``), ``steps`` (recorded steps), ``score`` (the game's final
        score), ``soups_delivered`` (soups handed in at the serving window), and per player
        (``player0`` is Player 1, overcooked-ai's index 0) how often it picked up an onion (from
        a dispenser or a counter), picked up a dish (likewise) and handed a soup in.

    Examples
    --------
    >>> trial_summary("random0")[["layout", "source"]].value_counts().tolist()
    [6, 6]
    """
    names: Sequence[str] = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    rows = []
    for name in names:
        room = trial_layout(name)
        for trial in load_trials(name):
            events = trial_events(trial.states, room)
            row = {
                "layout": name,
                "trial": trial.trial,
                "source": trial.source,
                "steps": trial.steps,
                "score": float(trial.score[-1]),
            }
            counts = events.groupby(["kind", "player"]).size()

            def count(kinds: tuple[str, ...], player: int, table: pd.Series = counts) -> int:
                return int(sum(table.get((k, player), 0) for k in kinds))

            row["soups_delivered"] = count(("serve_soup",), 0) + count(("serve_soup",), 1)
            for p in range(len(AGENTS)):
                row[f"onions_player{p}"] = count(("onion_from_dispenser", "onion_from_counter"), p)
                row[f"dishes_player{p}"] = count(("dish_from_dispenser", "dish_from_counter"), p)
                row[f"deliveries_player{p}"] = count(("serve_soup",), p)
            rows.append(row)
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


def role_table(layout: str | None = None) -> pd.DataFrame:
    """How often each combination of roles occurs in a layout's soup episodes: the direct count.

    The episodes are those of :func:`episode_dataset` (complete soups that were not lapped).

    Parameters
    ----------
    layout : str, optional
        One layout; None gives every layout's table, stacked.

    Returns
    -------
    DataFrame
        One row per layout and role combination
        (:func:`~stratexplain.tasks.overcooked.episodes.role_combination`), most frequent first:
        ``layout``, ``role_combination``, ``onions_in_P1`` (of 3), ``dish``, ``plate``, ``serve``
        (the player), ``soups`` and ``share`` (of the layout's soups).
    """
    names: Sequence[str] = LAYOUTS if layout is None else (check_choice("layout", layout, LAYOUTS),)
    frames = []
    for name in names:
        episodes = [e for _, e in layout_episodes(name) if e.complete and not e.lapped]
        rows = pd.DataFrame(
            {
                "layout": name,
                "role_combination": [role_combination(e) for e in episodes],
                "onions_in_P1": [e.roles()["onions_in_P1"] for e in episodes],
                "dish": [f"P{e.dish_fetcher + 1}" for e in episodes],
                "plate": [f"P{e.plater + 1}" for e in episodes],
                "serve": [f"P{e.server + 1}" for e in episodes],
            }
        )
        table = (
            rows.groupby(list(rows.columns), sort=False)
            .size()
            .rename("soups")
            .reset_index()
            .sort_values(["soups", "role_combination"], ascending=[False, True], kind="stable")
        )
        table["share"] = table["soups"] / len(episodes)
        frames.append(table)
    return pd.concat(frames, ignore_index=True)


def role_crosstab(dataset: TrajectoryDataset, labels: Sequence[int] | np.ndarray) -> pd.DataFrame:
    """Strategy clusters against role combinations: how many soups of each in each cluster.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Episodes of :func:`episode_dataset` (its ``role_combination`` extra).
    labels : sequence of int
        The strategy cluster of each episode.

    Returns
    -------
    DataFrame
        Rows: role combinations (most frequent first); columns: ``cluster 1`` ... ``cluster k``
        (1-based) and ``total``.
    """
    combos = dataset.extras.get("role_combination")
    if combos is None:
        raise ValueError(
            "dataset: got no 'role_combination' extra; expected episodes of episode_dataset"
        )
    labels = np.asarray(labels, dtype=int)
    if labels.shape != (len(dataset),):
        raise ValueError(f"labels: got shape {labels.shape}; expected ({len(dataset)},)")
    table = pd.crosstab(pd.Series(combos, name="role_combination"), pd.Series(labels + 1))
    table.columns = [f"cluster {c}" for c in table.columns]
    table["total"] = table.sum(axis=1)
    return table.sort_values("total", ascending=False, kind="stable")
