"""Reading the human trials: the 76 trials, their scores, the parsing of the 2019 states."""

from __future__ import annotations

import ast

import numpy as np
import pandas as pd
import pytest

from stratexplain.tasks.overcooked import (
    LAYOUTS,
    SUMMARY_COLUMNS,
    decode_state,
    load_trials,
    trial_layout,
    trial_summary,
)
from stratexplain.tasks.overcooked import trials as trials_module
from stratexplain.tasks.overcooked.encoding import encode_state

# Trials per layout (Carroll et al. 2019's human-human data, as DESIGN.md counts them).
TRIALS_PER_LAYOUT = {
    "asymmetric_advantages": 17,
    "coordination_ring": 16,
    "cramped_room": 16,
    "random0": 12,
    "random3": 15,
}


@pytest.fixture(scope="module")
def summary() -> pd.DataFrame:
    return trial_summary()


def test_trial_summary_covers_the_76_trials(summary):
    assert list(summary.columns) == list(SUMMARY_COLUMNS)
    assert len(summary) == 76
    assert summary.groupby("layout").size().to_dict() == TRIALS_PER_LAYOUT
    assert summary["source"].value_counts().to_dict() == {"train": 39, "test": 37}
    # A trial is a (layout, workerid) pair, in one file only.
    assert not summary.duplicated(["layout", "trial"]).any()
    assert summary["steps"].between(1132, 1204).all()


def test_scores_are_five_per_delivered_soup(summary):
    assert (summary["score"] == 5 * summary["soups_delivered"]).all()
    assert (
        summary["soups_delivered"] == summary["deliveries_player0"] + summary["deliveries_player1"]
    ).all()
    # The game's reward column, summed per trial, is the final score too.
    rewards = pd.Series({(t.layout, t.trial): t.reward.sum() for t in load_trials()}, name="reward")
    by_trial = summary.set_index(["layout", "trial"])["score"]
    assert np.array_equal(by_trial.sort_index().to_numpy(), rewards.sort_index().to_numpy())


def test_every_soup_needs_an_onion_pickup_per_onion(summary):
    onions = summary["onions_player0"] + summary["onions_player1"]
    dishes = summary["dishes_player0"] + summary["dishes_player1"]
    assert (onions >= 3 * summary["soups_delivered"]).all()
    assert (dishes >= summary["soups_delivered"]).all()


def test_trials_keep_their_identity_and_the_last_next_state():
    for trial in load_trials("cramped_room"):
        assert trial.key == ("cramped_room", trial.trial, trial.source)
        assert len(trial.states) == trial.steps + 1  # the last step's next state is kept
        assert (trial.states[:-1, [4, 9]] >= 0).all() and (trial.states[-1, [4, 9]] == -1).all()
        assert np.array_equal(trial.states[:, -3], np.arange(trial.steps + 1))


def test_layouts_come_from_overcooked_ai():
    for name in LAYOUTS:
        room = trial_layout(name)
        # random0 and random3 have no layout file: built from the recorded grid.
        assert (room.mdp.layout_name == name) and len(room.pots) == (
            1 if name == "cramped_room" else 2
        )
    assert trial_layout("coordination_ring").pot_names == ("top pot", "right pot")
    assert trial_layout("random3").pot_names == ("left pot", "right pot")
    assert trial_layout("asymmetric_advantages").pot_names == ("upper pot", "lower pot")


def test_states_parse_with_overcooked_ai_and_round_trip():
    from overcooked_ai_py.mdp.overcooked_mdp import OvercookedState

    frame = trials_module._frames()[0][1]
    rows = frame[frame["layout_name"] == "random3"].iloc[::97]
    room = trial_layout("random3")
    for text in rows["state"]:
        # The fast reader agrees with the definition of the strings.
        assert trials_module.parse_literal(text) == ast.literal_eval(text)
        state = OvercookedState.from_dict(trials_module.convert_state(ast.literal_eval(text)))
        vector = encode_state(state, ((0, 0), "interact"), room, 0)
        again = encode_state(decode_state(vector, room), ((0, 0), "interact"), room, 0)
        assert again == vector


def test_a_state_that_does_not_parse_names_the_trial_and_step():
    layout, groups, _ = trials_module._layout_rows("cramped_room")
    (source, worker), rows = next(iter(groups.items()))
    broken = rows.copy()
    broken.iloc[7, broken.columns.get_loc("state")] = "{'players': [{'position': [1, 2]"
    with pytest.raises(
        ValueError, match=rf"cramped_room, workerid_num {worker}, {source}\) step 7"
    ):
        trials_module._parse_trial(layout, source, worker, broken, {})


def test_missing_package_says_how_to_install_it(monkeypatch):
    monkeypatch.setattr(trials_module.importlib.util, "find_spec", lambda name: None)
    with pytest.raises(
        trials_module.HumanDataUnavailable, match=r"pip install overcooked-ai==1\.1\.0"
    ):
        trials_module.data_files()


def test_unreadable_data_says_how_to_install_it(monkeypatch, tmp_path):
    bad = tmp_path / "clean_train_trials.pickle"
    bad.write_bytes(b"not a pickle")
    monkeypatch.setattr(trials_module, "data_files", lambda: {"train": bad, "test": bad})
    with pytest.raises(
        trials_module.HumanDataUnavailable, match=r"pip install overcooked-ai==1\.1\.0"
    ):
        trials_module._frames.__wrapped__()  # the uncached reader: the cache stays as it was


def test_missing_data_files_say_how_to_install_them(monkeypatch, tmp_path):
    class Spec:
        submodule_search_locations = [str(tmp_path)]

    monkeypatch.setattr(trials_module.importlib.util, "find_spec", lambda name: Spec())
    with pytest.raises(trials_module.HumanDataUnavailable, match=r"overcooked-ai==1\.1\.0"):
        trials_module.data_files()


def test_unknown_layout_is_refused():
    with pytest.raises(ValueError, match="layout: got 'kitchen'"):
        load_trials("kitchen")
