"""Overcooked captions: the followed soup's pot only, two episodes said as such, P1/P2 names."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.narration import word_count
from stratexplain.narration.narrator import MAX_WORDS
from stratexplain.tasks import get_task
from stratexplain.tasks.overcooked.dataset import trial_layout
from stratexplain.tasks.overcooked.encoding import (
    COOK_TIME,
    ITEMS,
    STAGES,
    episode_identity,
    state_columns,
)
from stratexplain.tasks.overcooked.words import narrate_overcooked

LEFT = 3  # index of west in overcooked-ai's Direction.ALL_DIRECTIONS


@pytest.fixture(scope="module")
def kitchen():
    """asymmetric_advantages: the upper pot at (4, 2), the lower pot at (4, 3)."""
    room = trial_layout("asymmetric_advantages")
    assert room.pots == ((4, 2), (4, 3)) and room.pot_names == ("upper pot", "lower pot")
    return room


def _state(room, **values):
    columns = state_columns(room)
    v = np.zeros(len(columns))
    v[columns.index("pot1.ticks")] = v[columns.index("pot2.ticks")] = -1
    for name in ("soup.trial", "soup.start", "soup.pot", "soup.stage"):
        v[columns.index(name)] = -1
    for name, value in values.items():
        v[columns.index(name.replace("__", "."))] = value
    return v


def _ready_pots(room, **values):
    """Both pots hold a ready soup; P1 at (5, 3) faces the lower pot holding a dish; P2 stands
    at (1, 3)."""
    return _state(
        room,
        P1__x=5, P1__y=3, P1__orientation=LEFT, P1__held=ITEMS.index("dish"),
        P2__x=1, P2__y=3,
        pot1__onions=3, pot1__ticks=COOK_TIME, pot2__onions=3, pot2__ticks=COOK_TIME,
        **values,
    )  # fmt: skip


def test_a_caption_names_the_followed_soups_pot(kitchen):
    episode = {"soup__trial": 7, "soup__start": 100, "soup__pot": 1}
    before = _ready_pots(kitchen, soup__stage=STAGES.index("ready"), **episode)
    after = before.copy()
    cols = state_columns(kitchen)
    # Both pots were emptied between the two states (they are landmarks, not consecutive steps):
    # the narration used to take the first pot whose count dropped, the upper one.
    after[[cols.index("pot1.onions"), cols.index("pot2.onions")]] = 0
    after[[cols.index("pot1.ticks"), cols.index("pot2.ticks")]] = -1
    after[cols.index("P1.held")] = ITEMS.index("soup")
    after[cols.index("soup.stage")] = STAGES.index("plated")
    text = narrate_overcooked(before, after, kitchen)
    assert "lower pot" in text and "upper pot" not in text, text
    assert text.startswith("P1 plates the soup from the lower pot"), text
    # Followed soup in the upper pot: the same change now names the upper pot only.
    upper = {"soup__trial": 7, "soup__start": 100, "soup__pot": 0}
    b = _ready_pots(kitchen, soup__stage=STAGES.index("ready"), **upper)
    c = after.copy()
    c[cols.index("soup.pot")] = 0
    said = narrate_overcooked(b, c, kitchen)
    assert "lower pot" not in said, said


def test_another_pots_soup_is_not_named(kitchen):
    # P1 faces and plates the upper pot; the episode follows the lower pot's soup.
    cols = state_columns(kitchen)
    before = _ready_pots(kitchen, soup__stage=STAGES.index("cooking"), soup__trial=7,
                         soup__start=100, soup__pot=1)  # fmt: skip
    before[cols.index("P1.y")] = 2
    after = before.copy()
    after[cols.index("pot1.onions")], after[cols.index("pot1.ticks")] = 0, -1
    after[cols.index("P1.held")] = ITEMS.index("soup")
    text = narrate_overcooked(before, after, kitchen)
    assert "upper pot" not in text and "other pot" in text, text


def test_two_episodes_are_said_to_be_two(kitchen):
    first = _ready_pots(kitchen, soup__trial=7, soup__start=100, soup__pot=1,
                        soup__stage=STAGES.index("ready"))  # fmt: skip
    cols = state_columns(kitchen)
    for change in ("soup.trial", "soup.start", "soup.pot"):
        second = first.copy()
        second[cols.index(change)] = 0 if change == "soup.pot" else first[cols.index(change)] + 1
        second[cols.index("P1.held")] = ITEMS.index("soup")
        second[cols.index("soup.stage")] = STAGES.index("plated")
        assert episode_identity(first) != episode_identity(second)
        text = narrate_overcooked(first, second, kitchen)
        assert "another soup" in text.lower(), text
        assert "plates" not in text and word_count(text) <= MAX_WORDS, text
    # The same episode: a change is told.
    same = first.copy()
    same[cols.index("P1.held")] = ITEMS.index("soup")
    same[[cols.index("pot2.onions"), cols.index("pot2.ticks")]] = (0, -1)
    assert "plates" in narrate_overcooked(first, same, kitchen)


def test_players_are_p1_and_p2_in_every_text():
    task = get_task("overcooked", layout="asymmetric_advantages")
    ds = task.dataset(6, seed=1)
    texts = [task.describe_state(ds.trajectories[0][0])]
    for traj in ds.trajectories:
        texts += [task.narrate(b, c) for b, c in zip(traj[:-1], traj[1:], strict=True)]
    texts.append(task.narrate(ds.trajectories[0][5], ds.trajectories[1][5]))
    assert not [t for t in texts if "Player" in t]
    assert any("P1" in t for t in texts) and any("P2" in t for t in texts)
    assert "another soup" in texts[-1].lower()
    assert all(word_count(t) <= MAX_WORDS for t in texts[1:])
    # The system prompt says once who P1 and P2 are.
    assert "Player 1 (P1" in task.game_description()
