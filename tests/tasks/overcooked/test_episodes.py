"""Soup episodes: each ends with its soup served, holds its three onions, and one soup of its pot."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.tasks.overcooked import (
    LAYOUTS,
    layout_episodes,
    load_trials,
    role_table,
    trial_events,
    trial_layout,
    trial_summary,
)
from stratexplain.tasks.overcooked.encoding import STAGES
from stratexplain.tasks.overcooked.episodes import episode_states

POT_BASE = 10  # two players of five columns each come first


class _Events:
    """A trial's events as arrays (pandas queries per episode would be slow)."""

    def __init__(self, frame):
        self.step = frame["step"].to_numpy()
        self.player = frame["player"].to_numpy()
        self.kind = frame["kind"].to_numpy()
        self.x, self.y = frame["x"].to_numpy(), frame["y"].to_numpy()


@pytest.fixture(scope="module", params=LAYOUTS)
def episodes(request):
    layout = request.param
    room = trial_layout(layout)
    events = {t.key: _Events(trial_events(t.states, room)) for t in load_trials(layout)}
    return layout, room, layout_episodes(layout), events


def test_each_episode_ends_with_its_soup_served(episodes):
    _, _, pairs, events = episodes
    for trial, ep in pairs:
        if not ep.complete:
            continue
        ev = events[trial.key]
        last = (ev.step == ep.end - 1) & (ev.kind == "serve_soup")
        assert ep.server in ev.player[last].tolist(), (trial.key, ep.start)
        assert trial.reward[ep.end - 1] >= 5
        assert ep.start < ep.plated < ep.end


def test_complete_soups_hold_three_onions_with_known_origin(episodes):
    _, _, pairs, _ = episodes
    for _, ep in pairs:
        if ep.complete:
            assert len(ep.onion_carriers) == 3 and len(ep.onion_fetchers) == 3
            assert set(ep.onion_carriers) <= {0, 1} and set(ep.onion_fetchers) <= {0, 1}
            assert ep.dish_fetcher in (0, 1) and ep.plater in (0, 1) and ep.server in (0, 1)
        else:
            assert ep.server == -1 and len(ep.onion_carriers) <= 3


def test_no_episode_spans_two_soups_of_its_pot(episodes):
    _, room, pairs, events = episodes
    for trial, ep in pairs:
        if not ep.complete:
            continue
        ev = events[trial.key]
        x, y = room.pots[ep.pot]
        at_pot = (ev.step >= ep.start) & (ev.step < ep.end) & (ev.x == x) & (ev.y == y)
        # A lapped soup waited while its pot made and plated the next one: left out of the data.
        platings = int((at_pot & (ev.kind == "plate_soup")).sum())
        assert platings >= 2 if ep.lapped else platings == 1, trial.key
        # From the first onion to the plating the pot only fills: the same soup throughout.
        onions = trial.states[ep.start : ep.plated + 1, POT_BASE + 2 * ep.pot]
        assert onions[0] == 0 and onions[-1] == 3 and np.all(np.diff(onions) >= 0)
        intos = at_pot & (ev.kind == "onion_into_pot") & (ev.step < ep.plated)
        assert int(intos.sum()) == 3


def test_every_delivered_soup_is_one_episode(episodes):
    layout, _, pairs, _ = episodes
    delivered = trial_summary(layout)["soups_delivered"].sum()
    assert sum(ep.complete for _, ep in pairs) == delivered
    kept = sum(ep.complete and not ep.lapped for _, ep in pairs)
    assert sum(ep.lapped for _, ep in pairs) <= 1  # one lapped soup at most per layout here
    assert role_table(layout)["soups"].sum() == kept


def test_episode_states_follow_the_soup_through_its_stages(episodes):
    _, _, pairs, _ = episodes
    for trial, ep in pairs[:40]:
        if not ep.complete:
            continue
        states = episode_states(trial, ep)
        assert (states[:, -2] == ep.pot).all()
        stage = states[:, -1]
        assert stage[0] == STAGES.index("started") and stage[-1] == STAGES.index("served")
        assert np.all(np.diff(stage) >= 0)
        assert STAGES.index("plated") in stage
