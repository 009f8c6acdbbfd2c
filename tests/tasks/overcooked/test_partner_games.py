"""The cloned human model, the landmark robot and its baselines in the kitchens."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from stratexplain.tasks.overcooked.env import data_mdp, trial_layout_of
from stratexplain.tasks.overcooked.human_model import (
    UNSTUCK_STEPS,
    ClonedHuman,
    evaluate_human_model,
    fit_human_model,
    player_features,
    training_steps,
)
from stratexplain.tasks.overcooked.robot import (
    ROBOTS,
    PartnerStrategy,
    _parts,
    bootstrap_ci,
    partner_table,
    play_game,
)

LAYOUT = "cramped_room"
pytestmark = pytest.mark.filterwarnings("ignore::sklearn.exceptions.ConvergenceWarning")


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    # A small, quick fit: the tests check the plumbing, the notebook measures the real model.
    return fit_human_model(
        LAYOUT, seed=0, hidden=(16,), max_iter=4, waits=False,
        cache_dir=tmp_path_factory.mktemp("human"),
    )  # fmt: skip


def test_player_features_are_one_hot_and_seen_from_the_player():
    room = trial_layout_of(LAYOUT)
    x, y = training_steps(LAYOUT, "test", waits=False)
    assert len(x) == len(y) and set(np.unique(y)) <= {0, 1, 2, 3, 5}
    v = np.zeros((1, 24))
    v[0, :5] = [1, 2, 0, 1, 0]  # P1 at (1, 2) facing north with an onion
    v[0, 5:10] = [3, 1, 1, 0, 0]  # P2 at (3, 1) facing south, empty-handed
    v[0, 10:12] = [0, -1]
    f1, f2 = player_features(v, room, 0)[0], player_features(v, room, 1)[0]
    assert f1.shape == f2.shape == (x.shape[1],)
    w = room.width
    assert f1[1] == 1 and f1[w + 2] == 1  # own x = 1, own y = 2
    assert f2[3] == 1 and f2[w + 1] == 1  # own x = 3, own y = 1
    assert f1[-1] == 0 and f2[-1] == 1
    with pytest.raises(ValueError, match="player"):
        player_features(v, room, 2)


def test_fit_is_cached_and_seeded(model, tmp_path):
    again = fit_human_model(LAYOUT, seed=0, hidden=(16,), max_iter=4, waits=False,
                            cache_dir=tmp_path)  # fmt: skip
    x, _ = training_steps(LAYOUT, "test", waits=False)
    np.testing.assert_allclose(again.probabilities(x[:50]), model.probabilities(x[:50]))
    read = fit_human_model(LAYOUT, seed=0, hidden=(16,), max_iter=4, waits=False,
                           cache_dir=tmp_path)  # fmt: skip
    assert read.info["key"] == again.info["key"] and read.fit_seconds == again.fit_seconds
    assert read.info["converged"] is False  # 4 epochs: stopped by max_iter, recorded
    with pytest.raises(ValueError, match="hidden"):
        fit_human_model(LAYOUT, hidden=(0,))
    with pytest.raises(TypeError, match="waits"):
        fit_human_model(LAYOUT, waits="no")


def test_probabilities_match_scikit_learn(model):
    x, _ = training_steps(LAYOUT, "test", waits=False)
    ours = model.probabilities(x[:200])
    theirs = model.classifier.predict_proba(x[:200])
    np.testing.assert_allclose(ours[:, model.classifier.classes_], theirs, atol=1e-10)


def test_evaluation_beats_the_majority_baseline_on_held_out_steps(model):
    table = evaluate_human_model(model).set_index("model")
    assert list(table.index) == ["cloned", "majority"]
    assert table.loc["cloned", "steps"] == table.loc["majority", "steps"] > 1000
    assert table.loc["cloned", "log_likelihood"] > table.loc["majority", "log_likelihood"]
    assert table.loc["cloned", "accuracy"] > table.loc["majority", "accuracy"]


def test_a_stuck_cloned_player_takes_a_random_move(model):
    state = data_mdp(LAYOUT).get_standard_start_state()
    person = ClonedHuman(model, 0, np.random.default_rng(0))
    for _ in range(UNSTUCK_STEPS):
        person.action(state)
    assert person.unstuck_moves == 0
    move = person.action(state)
    assert person.unstuck_moves == 1 and move in [(0, -1), (0, 1), (1, 0), (-1, 0)]


def test_parts_split_the_work():
    assert _parts(0.9, 0.0) == (frozenset({"onions"}), frozenset({"dishes"}))
    assert _parts(1.0, 1.0) == (frozenset({"onions", "dishes"}), frozenset())


def test_bootstrap_ci_agrees_with_scipy():
    values = np.random.default_rng(1).poisson(10, size=40).astype(float)
    ours = bootstrap_ci(values, seed=0, n_boot=4000)
    ref = stats.bootstrap((values,), np.mean, n_resamples=4000, method="percentile", random_state=0)
    assert ours[0] < values.mean() < ours[1]
    np.testing.assert_allclose(ours, [ref.confidence_interval.low, ref.confidence_interval.high],
                               atol=0.15)  # fmt: skip


def test_partner_table_rows():
    games = pd.DataFrame(
        {
            "robot": ["landmarks"] * 3 + ["greedy"] * 3,
            "layout": LAYOUT,
            "soups": [3, 5, 4, 10, 12, 11],
            "steps": 1200,
            "steps_to_identify": [50, None, 300, None, None, None],
        }
    )
    table = partner_table(games, real_teams=17.8).set_index("robot")
    assert table.loc["landmarks", "soups_per_1200"] == pytest.approx(4.0)
    assert table.loc["landmarks", "identified_within_100"] == pytest.approx(1 / 3)
    assert pd.isna(table.loc["greedy", "identified_within_100"])
    lo, hi = table.loc["greedy", "soups_per_1200_ci"]
    assert 10 <= lo <= 11 <= hi <= 12
    assert (table["real_teams_soups_per_1200"] == 17.8).all()


def test_every_robot_plays_a_short_seeded_game(model, tmp_path):
    strategies = [
        PartnerStrategy("P1 onions, P2 serves", _parts(1.0, 0.0), 1.0, 0.0, 10, (0,)),
        PartnerStrategy("P2 onions, P1 serves", _parts(0.0, 1.0), 0.0, 1.0, 10, (1,)),
    ]
    for robot in ROBOTS:
        a = play_game(LAYOUT, robot, model, strategies, seed=3, cache_dir=tmp_path, steps=40)
        b = play_game(LAYOUT, robot, model, strategies, seed=3, cache_dir=tmp_path, steps=40)
        assert a["robot_player"] == 1 and a["soups"] >= 0
        assert (a["soups"], a["onions_P1"], a["dish_P1"]) == (b["soups"], b["onions_P1"],
                                                             b["dish_P1"])  # fmt: skip
        if robot in ("landmarks", "wrong_landmarks"):
            assert a["final_belief"] == b["final_belief"]
            assert sum(a["final_belief"]) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="robot"):
        play_game(LAYOUT, "oracle", model, strategies, seed=0, steps=1)
