"""Games of the robot partner with simulated people: seeded and checked; the sweep of 200 games per
kind of person with the paper's landmarks; the ablation (do the landmarks matter?) and part 3."""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
import pytest

from stratexplain.partner import ablation_contrasts, ablation_summary, adaptation_summary
from stratexplain.tasks.maze.episodes import (
    ROBOT_TYPES,
    ablation,
    part3,
    play_episode,
    realised_cluster,
    simulate,
)
from stratexplain.tasks.maze.people import PARTNER_TYPES, make_partner
from stratexplain.tasks.maze.robot import MazeRobot, RobotLandmarks, landmarks_from_demonstrations

N_GAMES = 200  # per kind of person, as in the paper profile
MAX_STEPS = 150
IDENTIFY_WITHIN = 10  # steps


@pytest.fixture(scope="module")
def paper_landmarks() -> RobotLandmarks:
    """The robot's landmarks from the paper profile's 200 demonstrations (seed 0)."""
    return landmarks_from_demonstrations(200, seed=0)[0]


@pytest.fixture(scope="module")
def sweep(paper_landmarks):
    start = time.perf_counter()
    records = ablation(
        paper_landmarks, n_games=N_GAMES, robots=["landmarks"], seed=0, max_steps=MAX_STEPS
    )
    return records, time.perf_counter() - start


def test_same_seed_same_game_other_seed_other_game(demo_landmarks):
    a = play_episode(demo_landmarks, 3, "switcher", seed=11)
    b = play_episode(demo_landmarks, 3, "switcher", seed=11)
    c = play_episode(demo_landmarks, 3, "switcher", seed=12)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.beliefs, b.beliefs)
    np.testing.assert_array_equal(a.actions, b.actions)
    assert a.to_record() == b.to_record()
    assert not (a.states.shape == c.states.shape and np.array_equal(a.states, c.states))


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda lm: play_episode(lm, 0, "lazy"), "partner"),
        (lambda lm: make_partner("lazy", lm.states), "partner"),
        (lambda lm: play_episode(lm, 0, "follower", robot="clever"), "robot"),
        (lambda lm: play_episode(lm, 0, "follower", beta=0.0), "beta"),
        (lambda lm: play_episode(lm, 0, "follower", beta=-2.0), "beta"),
        (lambda lm: MazeRobot(lm, beta=math.nan), "beta"),
        (lambda lm: play_episode(lm, 7, "follower"), "cluster"),
        (lambda lm: play_episode(lm, "HJ1-RJ2", "follower"), "cluster"),
        (lambda lm: play_episode(RobotLandmarks.empty(), 0, "follower"), "landmarks"),
        (lambda lm: simulate(lm, n_episodes=0), "n_episodes"),
        (lambda lm: simulate(lm, n_episodes=1, clusters=[9]), "clusters"),
        (lambda lm: ablation(lm, n_games=0), "n_games"),
        (lambda lm: ablation(lm, n_games=1, robots=["clever"]), "robot"),
        (lambda lm: part3(lm, n_games=0), "n_games"),
        (lambda lm: play_episode(lm, 0, "follower", max_steps=0), "max_steps"),
        (lambda lm: MazeRobot(lm, floor=0.0), "floor"),
    ],
)
def test_bad_input_raises_a_value_error_naming_it(demo_landmarks, call, name):
    with pytest.raises(ValueError, match=rf"^{name}: got .+; expected .+"):
        call(demo_landmarks)


def test_unknown_partner_message_lists_the_kinds(demo_landmarks):
    with pytest.raises(ValueError) as info:
        play_episode(demo_landmarks, 0, "lazy")
    message = str(info.value)
    assert "'lazy'" in message and all(kind in message for kind in PARTNER_TYPES)


def test_simulate_seeds_every_game_so_it_can_be_replayed_alone(demo_landmarks):
    records, kept = simulate(
        demo_landmarks, n_episodes=2, clusters=[1], partners=["pauser"], seed=1, keep=True
    )
    assert records["seed"].tolist() == [1_000_000 + 100_000 + 30_000, 1_000_000 + 100_000 + 30_001]
    for row, episode in zip(records.itertuples(), kept, strict=True):
        again = play_episode(demo_landmarks, 1, "pauser", seed=row.seed)
        np.testing.assert_array_equal(again.states, episode.states)
    with pytest.raises(ValueError, match=r"^n_episodes: got 10001; expected .* in \[1, 10000\]"):
        simulate(demo_landmarks, n_episodes=10_001)
    with pytest.raises(ValueError, match=r"^partners: got an empty list"):
        simulate(demo_landmarks, n_episodes=1, partners=[])


def test_the_ablation_plays_the_same_people_with_every_robot(demo_landmarks):
    records = ablation(
        demo_landmarks,
        n_games=8,
        partners=["follower", "random"],
        robots=ROBOT_TYPES,
        seed=0,
        shuffled=demo_landmarks.permuted([1, 2, 3, 0]),
    )
    assert list(dict.fromkeys(records["robot"])) == list(ROBOT_TYPES)
    by_robot = {r: g.reset_index(drop=True) for r, g in records.groupby("robot", sort=False)}
    for robot in ROBOT_TYPES:
        frame = by_robot[robot]
        assert frame["seed"].tolist() == by_robot["landmarks"]["seed"].tolist()
        assert frame["explained"].tolist() == [i % 4 for i in range(8)] * 2
    # The landmark robot's ablation games are games of the sweep.
    sweep, _ = simulate(demo_landmarks, n_episodes=2, partners=["follower", "random"], seed=0)
    mine = by_robot["landmarks"].set_index("seed")
    for row in sweep.itertuples():
        assert mine.loc[row.seed, "steps"] == row.steps
    # The wrong robot holds to a cluster the person does not start with; the goal-only robot
    # has no belief.
    wrong = by_robot["wrong_landmarks"]
    assert (wrong["robot_cluster"] != wrong["person_started"]).all()
    assert (wrong["person_started"] == by_robot["landmarks"]["person_started"]).all()
    for name in ("no_landmarks", "reactive"):
        blind = by_robot[name]
        assert not blind["has_belief"].any() and blind["identified_at"].isna().all()
        assert (blind["robot_cluster"] == -1).all()


def test_realised_cluster_reads_the_landmarks_a_game_passed(demo_landmarks):
    game = play_episode(demo_landmarks, 1, "follower", seed=0)
    assert realised_cluster(game.states, demo_landmarks) == 1 == game.realised
    assert realised_cluster(game.states[:2], demo_landmarks) is None


# ---------------------------------------------------------------------------------------- the sweep
def test_robot_finishes_every_game_with_every_kind_of_person(sweep):
    records, seconds = sweep
    assert len(records) == N_GAMES * len(PARTNER_TYPES)
    table = {row["partner"]: row for row in ablation_summary(records, IDENTIFY_WITHIN)}
    for partner, row in table.items():
        assert row["n_games"] == N_GAMES
        assert row["success_rate"] >= 0.99, (partner, row)
    assert records["steps"].max() < MAX_STEPS
    print(f"\n{len(records)} games in {seconds:.1f} s")
    for row in table.values():
        print(row)


def test_belief_identifies_a_noisy_follower_within_ten_steps(sweep):
    records, _ = sweep
    followers = records[records["partner"] == "follower"]
    within = (
        followers["identified_at"].notna() & (followers["identified_at"] <= IDENTIFY_WITHIN)
    ).mean()
    assert within >= 0.9, within
    assert followers["identified"].mean() >= 0.95


def test_adherence_is_what_each_kind_of_person_does(sweep):
    records, _ = sweep
    rate = records.groupby("partner")["adhered"].mean()
    assert rate["follower"] >= 0.99 and rate["pauser"] >= 0.99
    assert 0.1 <= rate["random"] <= 0.45  # a random cluster is the explained one about 1 in 4
    assert rate["switcher"] <= 0.5


def test_what_the_landmarks_are_worth_against_robots_that_can_win(paper_landmarks, sweep):
    records, _ = sweep
    others = ablation(
        paper_landmarks,
        n_games=40,
        robots=["wrong_landmarks", "eq3_first_landmark", "reactive"],
        seed=0,
        max_steps=MAX_STEPS,
    )
    both = pd.concat([records.assign(robot="landmarks"), others], ignore_index=True)
    table = {
        (row["robot"], row["partner"]): row
        for row in ablation_summary(both, IDENTIFY_WITHIN, n_boot=500, seed=0)
    }
    contrasts = {
        (row["robot"], row["partner"]): row
        for row in ablation_contrasts(both, "landmarks", n_boot=500, seed=0)
    }
    for partner in PARTNER_TYPES:
        best = table["landmarks", partner]["success_rate"]
        # Held on a wrong cluster, or with eq. 3 over first landmarks that are all the start
        # state, the robot loses most games.
        for robot in ("wrong_landmarks", "eq3_first_landmark"):
            assert table[robot, partner]["success_rate"] < best - 0.5, (robot, partner)
        # The reactive robot, without landmarks, wins as often; the landmarks save steps.
        assert table["reactive", partner]["success_rate"] >= 0.95, partner
        assert table["reactive", partner]["identified_within_10"] is None
        assert not contrasts["reactive", partner]["success_clear"]
        assert contrasts["reactive", partner]["steps_clear"], partner
        assert contrasts["reactive", partner]["steps_diff"] > 0


def test_part3_the_person_finds_the_robot_strategy(paper_landmarks):
    records, _ = part3(paper_landmarks, n_games=40, seed=0, max_steps=MAX_STEPS)
    summary = adaptation_summary(records, IDENTIFY_WITHIN)
    assert summary["n_games"] == 40 and summary["success_rate"] >= 0.95
    assert summary["mean_steps"] < MAX_STEPS
    assert set(records["robot_cluster"]) == set(range(paper_landmarks.k))
