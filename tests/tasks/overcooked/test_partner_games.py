"""The cloned human model, the landmark robot and its baselines in the kitchens."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from stratexplain.tasks.overcooked.env import (
    action_manager,
    data_mdp,
    shared_counters,
    step,
    trial_layout_of,
)
from stratexplain.tasks.overcooked.human_model import (
    UNSTUCK_STEPS,
    ClonedHuman,
    evaluate_human_model,
    fit_human_model,
    history_features,
    player_features,
    recorded_history,
    training_steps,
)
from stratexplain.tasks.overcooked.robot import (
    PARTS,
    ROBOTS,
    PartnerStrategy,
    RoleAgent,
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


@pytest.fixture(scope="module")
def history_model(tmp_path_factory):
    return fit_human_model(
        LAYOUT, seed=0, hidden=(16,), max_iter=4, waits=False, history=True,
        cache_dir=tmp_path_factory.mktemp("human"),
    )  # fmt: skip


def test_recorded_history_is_the_last_action_other_than_stay_and_whether_it_moved():
    # Player 1 moves east (2) from (1, 1), stays, interacts (5), then tries north (0) into a wall.
    states = np.zeros((5, 10))
    states[:, :2] = [[1, 1], [2, 1], [2, 1], [2, 1], [2, 1]]
    states[:, 4] = [2, 4, 5, 0, -1]
    previous, moved = recorded_history(states, 0)
    np.testing.assert_array_equal(previous, [4, 2, 2, 5])
    np.testing.assert_array_equal(moved, [False, True, True, False])
    f = history_features(previous, moved)
    assert f.shape == (4, 7) and f[1, 2] == 1 and f[1, 6] == 1 and f[0, 4] == 1
    with pytest.raises(ValueError, match="previous"):
        history_features([1, 2], [True])


def test_history_features_add_seven_columns_and_fit_better_than_majority(history_model, model):
    x, _ = training_steps(LAYOUT, "test", waits=False)
    xh, yh = training_steps(LAYOUT, "test", waits=False, history=True)
    assert xh.shape == (x.shape[0], x.shape[1] + 7)
    np.testing.assert_array_equal(xh[:, : x.shape[1]], x)
    assert history_model.info["history"] is True and model.info["history"] is False
    assert history_model.info["key"] != model.info["key"]
    table = evaluate_human_model(history_model).set_index("model")
    assert table.loc["cloned", "log_likelihood"] > table.loc["majority", "log_likelihood"]
    with pytest.raises(TypeError, match="history"):
        fit_human_model(LAYOUT, history=1)


def test_a_cloned_player_in_play_feeds_its_own_history(history_model):
    mdp = data_mdp(LAYOUT)
    state = mdp.get_standard_start_state()
    person = ClonedHuman(history_model, 0, np.random.default_rng(0), choice="argmax")
    other = ClonedHuman(history_model, 1, np.random.default_rng(1))
    before = person.probabilities(state)
    a = person.action(state)
    start = state.players[0].position
    state, _, _ = step(mdp, state, (a, other.action(state)))
    person.action(state)  # reads what its first action did
    assert person._moved == (state.players[0].position != start)
    assert person._previous != 4  # never stays: the model was fitted without waits
    np.testing.assert_allclose(before.sum(), 1.0)
    with pytest.raises(ValueError, match="unstuck"):
        ClonedHuman(history_model, 0, np.random.default_rng(0), unstuck="wait")
    with pytest.raises(ValueError, match="choice"):
        ClonedHuman(history_model, 0, np.random.default_rng(0), choice="best")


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
    person = ClonedHuman(model, 0, np.random.default_rng(0), unstuck="random")
    for _ in range(UNSTUCK_STEPS):
        person.action(state)
    assert person.unstuck_moves == 0
    move = person.action(state)
    assert person.unstuck_moves == 1 and move in [(0, -1), (0, 1), (1, 0), (-1, 0)]


def test_a_stuck_cloned_player_leaves_out_the_actions_that_kept_it_stuck(model):
    from overcooked_ai_py.mdp.actions import Action

    state = data_mdp(LAYOUT).get_standard_start_state()  # the same state: the player is stuck
    for seed in range(5):
        person = ClonedHuman(model, 0, np.random.default_rng(seed), choice="argmax")
        taken = [Action.ACTION_TO_INDEX[person.action(state)] for _ in range(UNSTUCK_STEPS)]
        assert person.unstuck_moves == 0 and len(set(taken)) == 1  # argmax: the same action
        free = Action.ACTION_TO_INDEX[person.action(state)]
        assert person.unstuck_moves == 1 and free not in taken


def test_parts_split_the_work():
    assert _parts(0.9, 0.0) == (frozenset({"onions"}), frozenset({"dishes"}))
    assert _parts(1.0, 1.0) == (frozenset({"onions", "dishes"}), frozenset())
    # Shared onions are both players' part.
    assert _parts(0.5, 1.0) == (frozenset({"onions", "dishes"}), frozenset({"onions"}))


def test_shared_counters_only_where_the_players_are_separated():
    assert shared_counters("random0") == ((2, 1), (2, 2), (2, 3))
    for layout in ("cramped_room", "asymmetric_advantages", "coordination_ring", "random3"):
        assert shared_counters(layout) == ()


def test_planner_partners_hand_over_through_the_counter_in_random0(tmp_path):
    # Forced Coordination: one side has the onions and dishes, the other the pots and the
    # window. Two planner partners doing every part can only make soup by hand-overs.
    mdp = data_mdp("random0")
    mlam = action_manager("random0", tmp_path)
    np.random.seed(0)  # noqa: NPY002 (GreedyHumanModel's unsticking)
    agents = [RoleAgent(mlam, p, frozenset(PARTS)) for p in (0, 1)]
    state, soups, handed = mdp.get_standard_start_state(), 0, set()
    for _ in range(300):
        state, delivered, _ = step(mdp, state, (agents[0].action(state), agents[1].action(state)))
        soups += delivered
        handed |= {state.objects[c].name for c in shared_counters("random0") if c in state.objects}
    assert {"onion", "dish"} <= handed
    assert soups >= 2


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
    assert ROBOTS[-1] == "human_model_argmax"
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
