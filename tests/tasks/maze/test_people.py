"""Simulated people: one person model for the demonstrator and for the robot's partners, its
settings, and the kinds of people."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.tasks.maze.demos import play_game
from stratexplain.tasks.maze.episodes import play_episode
from stratexplain.tasks.maze.game import MazeState, doors_open, state_from_vector
from stratexplain.tasks.maze.people import (
    PARTNER_TYPES,
    PersonModel,
    PersonSeat,
    SimulatedHuman,
    human_exits,
    make_partner,
)
from stratexplain.tasks.maze.planner import Strategy, plan, stage


def test_a_follower_plays_the_human_seat_exactly_as_the_person_model_does():
    # Replay the states of a demonstration: the follower and a bare PersonSeat with the same
    # model and the same random stream choose the same action at every step.
    game = play_game("RJ1-HJ2", np.random.default_rng(4))
    person = PersonModel(rationality=2.0, pause_prob=0.1, detour_prob=0.5)
    follower = SimulatedHuman("follower", "RJ1-HJ2", np.random.default_rng(9), person=person)
    seat, rng = PersonSeat(person), np.random.default_rng(9)
    assert follower.person is person and follower.seat.person is person
    for t, vector in enumerate(game.states[:-1]):
        state = state_from_vector(vector, t=t)
        current = stage(Strategy.RJ1_HJ2, state)
        if current == 2:  # the exit choice draws from the follower's generator alone
            break
        expected = seat.act(
            current,
            plan("RJ1-HJ2", state)["H"],
            state.h,
            state.r,
            doors_open(state),
            rng,
        )
        assert follower.act(state) == expected, t


def test_person_settings_are_checked_by_name():
    for kwargs, pattern in [
        ({"rationality": -1.0}, r"^rationality: got -1\.0; expected a finite number > 0"),
        ({"detour_prob": 1.0}, r"^detour_prob: got 1\.0; expected a finite number >= 0 and < 1"),
        ({"slip_prob": float("nan")}, r"^slip_prob: got nan"),
        ({"detour_radius": 1.5}, r"^detour_radius: got 1\.5; expected an integer >= 1"),
        ({"exit_temperature": 0}, r"^exit_temperature: got 0; expected a finite number > 0"),
    ]:
        with pytest.raises(ValueError, match=pattern):
            PersonModel(**kwargs)
    with pytest.raises(ValueError, match=r"^person: got dict; expected a PersonModel"):
        PersonSeat({"rationality": 3.0})


def test_a_seat_pauses_and_detours_as_told():
    start = MazeState(h=(4, 4), r=(7, 5))
    p = plan("HJ1-RJ2", start)["H"]
    rng = np.random.default_rng(0)
    seat = PersonSeat(PersonModel(detour_prob=0.999, pause_prob=0.0))
    seat.pause_for(3)
    seat.pause_for(1)  # a shorter pause does not cut the longer one
    actions = [seat.act(0, p, start.h, start.r, doors_open(start), rng) for _ in range(3)]
    assert actions == [0, 0, 0] and seat.pause == 0
    # On taking up the subgoal it picked a detour: a cell near by, outside the pockets.
    assert seat.detour is not None and seat.detour != start.h
    assert abs(seat.detour[0] - 4) + abs(seat.detour[1] - 4) <= seat.person.detour_radius
    assert all(seat.detour not in pocket for pocket in seat.layout.pockets)


def test_people_usually_take_the_nearer_exit():
    # H at (4, 4) is 6 steps from E1 and 8 from E2, and nearer an exit than R at (4, 5), so it
    # chooses first: E1 with probability 1 / (1 + exp(-2 / 1.5)) = 0.79; R takes the other exit.
    state = MazeState(h=(4, 4), r=(4, 5), h_jewel=1, r_jewel=2)
    rng = np.random.default_rng(0)
    choices = [human_exits(state, rng, temperature=1.5) for _ in range(2000)]
    assert all(c["H"] + c["R"] == 1 for c in choices)
    near = np.mean([c["H"] == 0 for c in choices])
    assert near == pytest.approx(1 / (1 + np.exp(-2 / 1.5)), abs=0.03)
    # A colder choice is (almost) always the nearer exit.
    assert all(human_exits(state, rng, temperature=0.05)["H"] == 0 for _ in range(50))


def test_make_partner_seeds_the_person_and_passes_its_settings():
    person = PersonModel(rationality=1.0)
    a = make_partner("pauser", "HJ2-RJ1", seed=5, person=person)
    b = make_partner("pauser", 3, seed=5, person=person)
    assert isinstance(a, SimulatedHuman) and a.person is person
    assert a.explained == b.explained == Strategy.HJ2_RJ1
    assert a.pause_starts == b.pause_starts and len(a.pause_starts) >= 1
    assert set(PARTNER_TYPES) == {"follower", "random", "switcher", "pauser"}
    with pytest.raises(ValueError, match=r"^switch_window: got \(3,\); expected 2 integers"):
        make_partner("switcher", 0, switch_window=(3,))
    with pytest.raises(ValueError, match=r"^partner: got 'lazy'; expected one of"):
        SimulatedHuman("lazy", 0, np.random.default_rng(0))


def test_the_kinds_of_people_behave_as_described(demo_landmarks):
    switched = [play_episode(demo_landmarks, "RJ1-HJ2", "switcher", seed=i) for i in range(20)]
    assert sum(ep.played != ep.explained for ep in switched) >= 10
    random_played = {
        play_episode(demo_landmarks, "RJ1-HJ2", "random", seed=i).played for i in range(30)
    }
    assert len(random_played) >= 3
    follower = [play_episode(demo_landmarks, "RJ1-HJ2", "follower", seed=i) for i in range(20)]
    pauser = [play_episode(demo_landmarks, "RJ1-HJ2", "pauser", seed=i) for i in range(20)]
    assert all(ep.adhered for ep in follower)
    assert np.mean([ep.steps for ep in pauser]) > np.mean([ep.steps for ep in follower]) + 5
