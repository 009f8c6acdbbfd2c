"""Games of the robot partner with simulated people: seeded, checked, and the full sweep of seeded
games (every strategy x every kind of person, 200 games each)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from stratexplain.partner import summarize_episodes
from stratexplain.tasks.maze.episodes import play_episode, simulate
from stratexplain.tasks.maze.people import PARTNER_TYPES, make_partner
from stratexplain.tasks.maze.planner import Strategy
from stratexplain.tasks.maze.robot import MazeRobot, planner_landmarks

N_EPISODES = 200
MAX_STEPS = 150
IDENTIFY_WITHIN = 10  # steps: the reported bound for a noisy strategy follower


@pytest.fixture(scope="module")
def sweep(demo_landmarks):
    start = time.perf_counter()
    records, _ = simulate(demo_landmarks, n_episodes=N_EPISODES, seed=0, max_steps=MAX_STEPS)
    return records, time.perf_counter() - start


def test_same_seed_same_game_other_seed_other_game(demo_landmarks):
    a = play_episode(demo_landmarks, "HJ2-RJ1", "switcher", seed=11)
    b = play_episode(demo_landmarks, "HJ2-RJ1", "switcher", seed=11)
    c = play_episode(demo_landmarks, "HJ2-RJ1", "switcher", seed=12)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.beliefs, b.beliefs)
    np.testing.assert_array_equal(a.actions, b.actions)
    assert a.to_record() == b.to_record()
    assert not (a.states.shape == c.states.shape and np.array_equal(a.states, c.states))


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda lm: play_episode(lm, "HJ1-RJ2", "lazy"), "partner"),
        (lambda lm: make_partner("lazy", 0), "partner"),
        (lambda lm: play_episode(lm, "HJ1-RJ2", "follower", beta=0.0), "beta"),
        (lambda lm: play_episode(lm, "HJ1-RJ2", "follower", beta=-2.0), "beta"),
        (lambda lm: MazeRobot(lm, beta=math.nan), "beta"),
        (lambda lm: play_episode(lm, 7, "follower"), "strategy"),
        (lambda lm: play_episode(lm, "XJ1-RJ2", "follower"), "strategy"),
        (lambda lm: simulate(lm, n_episodes=0), "n_episodes"),
        (lambda lm: simulate(lm, n_episodes=1, strategies=[9]), "strategies"),
        (lambda lm: play_episode(lm, 0, "follower", max_steps=0), "max_steps"),
        (lambda lm: MazeRobot(lm, floor=0.0), "floor"),
    ],
)
def test_bad_input_raises_a_value_error_naming_it(call, name):
    with pytest.raises(ValueError, match=rf"^{name}: got .+; expected .+"):
        call(planner_landmarks())


def test_unknown_partner_message_lists_the_kinds():
    with pytest.raises(ValueError) as info:
        play_episode(planner_landmarks(), 0, "lazy")
    message = str(info.value)
    assert "'lazy'" in message and all(kind in message for kind in PARTNER_TYPES)


def test_simulate_seeds_every_game_so_it_can_be_replayed_alone():
    landmarks = planner_landmarks()
    records, kept = simulate(
        landmarks, n_episodes=2, strategies=["RJ2-HJ1"], partners=["pauser"], seed=1, keep=True
    )
    assert records["seed"].tolist() == [1_000_000 + 100_000 + 30_000, 1_000_000 + 100_000 + 30_001]
    for row, episode in zip(records.itertuples(), kept, strict=True):
        again = play_episode(landmarks, "RJ2-HJ1", "pauser", seed=row.seed)
        np.testing.assert_array_equal(again.states, episode.states)
    with pytest.raises(ValueError, match=r"^n_episodes: got 10001; expected .* in \[1, 10000\]"):
        simulate(landmarks, n_episodes=10_001)
    with pytest.raises(ValueError, match=r"^partners: got an empty list"):
        simulate(landmarks, n_episodes=1, partners=[])


# ---------------------------------------------------------------------------------------- the sweep
def test_robot_finishes_every_game_with_every_person_and_strategy(sweep):
    records, seconds = sweep
    assert len(records) == N_EPISODES * len(Strategy) * len(PARTNER_TYPES)
    table = summarize_episodes(records)
    failed = records[~records["success"]]
    assert failed.empty, failed[["explained", "partner", "seed"]].to_dict("records")[:10]
    assert (table["success_rate"] == 1.0).all()
    assert records["steps"].max() < MAX_STEPS
    print(
        f"\n{len(records)} games in {seconds:.1f} s ({1000 * seconds / len(records):.1f} ms a game)"
    )
    print(
        table[
            ["explained", "partner", "success_rate", "steps_mean", "steps_max", "identified_median"]
        ].to_string()
    )


def test_belief_identifies_a_noisy_follower_quickly(sweep):
    records, _ = sweep
    followers = records[records["partner"] == "follower"]
    within = (
        followers["identified_at"].notna() & (followers["identified_at"] <= IDENTIFY_WITHIN)
    ).mean()
    assert within >= 0.9, within
    # And per strategy, the belief was right for good by the end of every follower's game.
    assert followers["identified"].all()
    per_strategy = followers.groupby("explained")["identified_at"].quantile(0.9)
    assert (per_strategy <= 2 * IDENTIFY_WITHIN).all(), per_strategy.to_dict()


def test_adherence_is_what_each_kind_of_person_does(sweep):
    records, _ = sweep
    rate = records.groupby("partner")["adhered"].mean()
    assert rate["follower"] >= 0.99 and rate["pauser"] >= 0.99
    assert 0.1 <= rate["random"] <= 0.45  # a random strategy matches the explained one about 1 in 4
    assert rate["switcher"] <= 0.4
