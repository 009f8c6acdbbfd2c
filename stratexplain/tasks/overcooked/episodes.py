"""A trial cut into soup episodes, and who did what in each: the team's division of labour.

Paper: none (beyond the paper: soup episodes).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from stratexplain.tasks.overcooked.encoding import AGENTS, COOK_TIME, PLAYER_FIELDS
from stratexplain.tasks.overcooked.events import trial_events
from stratexplain.tasks.overcooked.layouts import Layout
from stratexplain.tasks.overcooked.trials import Trial

__all__ = ["SoupEpisode", "episode_states", "role_combination", "soup_episodes"]

UNKNOWN = -1
"""The player of a role nobody is recorded doing (an item whose origin is not in the trial)."""


@dataclass(frozen=True)
class SoupEpisode:
    """One soup of one trial, from its first onion to its delivery.

    Attributes
    ----------
    layout, trial, source
        The trial's identity (see :class:`~stratexplain.tasks.overcooked.trials.Trial`).
    pot : int
        Index of its pot in the layout's ``pots``.
    start : int
        The step its first onion goes into the pot (the state before the drop).
    end : int or None
        The state after the serve (its step + 1); None for a soup never served.
    plated : int or None
        The step it was plated.
    onion_carriers : tuple of int
        The player who put each of its onions into the pot, in order.
    onion_fetchers : tuple of int
        The player who took each of those onions from a dispenser (-1: unknown).
    dish_fetcher, plater, server : int
        Who took the plating dish from the dish dispenser, who plated, who served (-1: not done).
    lapped : bool
        The next soup of its pot was plated before this one was served.
    """

    layout: str
    trial: int
    source: str
    pot: int
    start: int
    end: int | None = None
    plated: int | None = None
    onion_carriers: tuple[int, ...] = ()
    onion_fetchers: tuple[int, ...] = ()
    dish_fetcher: int = UNKNOWN
    plater: int = UNKNOWN
    server: int = UNKNOWN
    lapped: bool = False

    @property
    def complete(self) -> bool:
        """The soup was served before the trial ended."""
        return self.end is not None

    @property
    def steps(self) -> slice:
        """The episode's states in its trial's ``states``."""
        if self.end is None:
            raise ValueError("episode: got an incomplete soup; expected a served one")
        return slice(self.start, self.end + 1)

    def roles(self) -> dict[str, int]:
        """Counts of each role per player (``onions_in_P1``, ``dish_P2``, ...)."""
        out = {}
        for p, agent in enumerate(AGENTS):
            out[f"onions_in_{agent}"] = sum(c == p for c in self.onion_carriers)
            out[f"onions_fetched_{agent}"] = sum(c == p for c in self.onion_fetchers)
            out[f"dish_{agent}"] = int(self.dish_fetcher == p)
            out[f"plate_{agent}"] = int(self.plater == p)
            out[f"serve_{agent}"] = int(self.server == p)
        return out


@dataclass
class _Open:
    pot: int
    start: int
    carriers: list[int] = field(default_factory=list)
    fetchers: list[int] = field(default_factory=list)
    plated: int | None = None
    plater: int = UNKNOWN
    dish_fetcher: int = UNKNOWN


def _player_name(p: int) -> str:
    return "nobody" if p == UNKNOWN else f"P{p + 1}"


def role_combination(episode: SoupEpisode) -> str:
    """The division of labour of one soup in a few words: the direct count's category.

    The onions put into the pot per player, then who fetched the dish, plated and served, e.g.
    ``"onions P1 3, P2 0; dish P2; plate P2; serve P2"``.
    """
    onions = ", ".join(
        f"{agent} {sum(c == p for c in episode.onion_carriers)}" for p, agent in enumerate(AGENTS)
    )
    return (
        f"onions {onions}; dish {_player_name(episode.dish_fetcher)}; "
        f"plate {_player_name(episode.plater)}; serve {_player_name(episode.server)}"
    )


def soup_episodes(trial: Trial, layout: Layout) -> list[SoupEpisode]:
    """Every soup of a trial, complete or not, in the order their pots started to fill.

    Parameters
    ----------
    trial : Trial
    layout : Layout
        The trial's kitchen.

    Returns
    -------
    list of SoupEpisode

    Raises
    ------
    ValueError
        When the recorded pot contents disagree with the onions followed into it, or a soup is
        plated from a pot with no soup started, naming the trial and step.
    """
    width = len(PLAYER_FIELDS)
    pot_base = len(AGENTS) * width
    events = trial_events(trial.states, layout)
    holding: dict[int, tuple[str, int]] = {}  # player -> (item, fetcher or episode index)
    on_counter: dict[tuple[int, int], tuple[str, int]] = {}
    open_pots: dict[int, int] = {}  # pot -> index into records
    records: list[_Open] = []
    served: dict[int, tuple[int, int]] = {}  # record -> (step of the serve's next state, server)
    filled: list[tuple[int, int, _Open]] = []  # (step, pot, soup) of every onion into a pot

    def where(message: str, step: int) -> ValueError:
        return ValueError(
            f"trial ({trial.layout}, workerid_num {trial.trial}, {trial.source}) step {step}: "
            f"{message}"
        )

    for step, player, kind, x, y in events.itertuples(index=False):
        cell = (int(x), int(y))
        if kind in ("onion_from_dispenser", "dish_from_dispenser"):
            holding[player] = (kind.split("_")[0], player)
        elif kind.endswith("_from_counter"):
            holding[player] = on_counter.pop(cell, (kind.split("_")[0], UNKNOWN))
        elif kind.endswith("_onto_counter"):
            on_counter[cell] = holding.pop(player, (kind.split("_")[0], UNKNOWN))
        elif kind == "onion_into_pot":
            pot = layout.pots.index(cell)
            if pot not in open_pots:
                open_pots[pot] = len(records)
                records.append(_Open(pot=pot, start=int(step)))
            record = records[open_pots[pot]]
            record.carriers.append(int(player))
            record.fetchers.append(holding.pop(player, ("onion", UNKNOWN))[1])
            filled.append((int(step), pot, record))
        elif kind == "plate_soup":
            pot = layout.pots.index(cell)
            if pot not in open_pots:
                raise where(f"a soup was plated from the empty {layout.pot_names[pot]}", int(step))
            index = open_pots.pop(pot)
            record = records[index]
            record.plated, record.plater = int(step), int(player)
            record.dish_fetcher = holding.pop(player, ("dish", UNKNOWN))[1]
            holding[player] = ("soup", index)
        elif kind == "serve_soup":
            _, index = holding.pop(player, ("soup", UNKNOWN))
            if index != UNKNOWN:
                served[index] = (int(step) + 1, int(player))
    # Checked after all the events of a step: both players can drop an onion into a pot at once.
    for step, pot, record in filled:
        inside = trial.states[step + 1, pot_base + 2 * pot]
        count = sum(1 for s, p, r in filled if p == pot and r is record and s <= step)
        if inside != count:
            raise where(
                f"the {layout.pot_names[pot]} holds {int(inside)} onions after this step; "
                f"expected {count}, the onions followed into it",
                step,
            )
    out = []
    for index, r in enumerate(records):
        end, server = served.get(index, (None, UNKNOWN))
        lapped = end is not None and any(
            o.pot == r.pot and o.plated is not None and r.start < o.plated < end
            for o in records
            if o is not r
        )
        out.append(
            SoupEpisode(
                layout=trial.layout,
                trial=trial.trial,
                source=trial.source,
                pot=r.pot,
                start=r.start,
                end=end,
                plated=r.plated,
                onion_carriers=tuple(r.carriers),
                onion_fetchers=tuple(r.fetchers),
                dish_fetcher=r.dish_fetcher,
                plater=r.plater,
                server=server,
                lapped=lapped,
            )
        )
    return out


def episode_states(trial: Trial, episode: SoupEpisode) -> np.ndarray:
    """The joint states of a complete episode, with its identity and its soup's pot and stage.

    ``soup.trial`` and ``soup.start`` hold the trial's ``workerid_num`` and the episode's start
    (:data:`~stratexplain.tasks.overcooked.encoding.EPISODE_FIELDS`), so that words and pictures
    can tell states of one episode from states of two.

    The stage (:data:`~stratexplain.tasks.overcooked.encoding.STAGES`) is read from the pot up
    to the plating, "plated" after it, "served" in the last state.
    """
    states = np.array(trial.states[episode.steps], dtype=float)
    pot_base = len(AGENTS) * len(PLAYER_FIELDS)
    onions = states[:, pot_base + 2 * episode.pot]
    ticks = states[:, pot_base + 2 * episode.pot + 1]
    stage = np.where(ticks >= COOK_TIME, 4, np.where(ticks >= 0, 3, np.clip(onions, 0, 2)))
    after_plating = np.arange(len(states)) + episode.start > episode.plated
    stage = np.where(after_plating, 5, stage)
    stage[-1] = 6
    states[:, -5] = episode.trial
    states[:, -4] = episode.start
    states[:, -2] = episode.pot
    states[:, -1] = stage
    return states
