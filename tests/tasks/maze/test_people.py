"""Simulated people: one person model for the demonstrator and for the robot's partners, its
settings, the partners' landmark following, and the kinds of people."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import stratexplain.tasks.maze.people as people_module
from stratexplain.tasks.maze.episodes import part3, play_episode
from stratexplain.tasks.maze.game import MazeState, doors_open, initial_state, state_to_vector, step
from stratexplain.tasks.maze.people import (
    ADAPTIVE,
    PARTNER_TYPES,
    PERSON_KINDS,
    PersonModel,
    PersonSeat,
    SimulatedHuman,
    human_exits,
    make_partner,
)
from stratexplain.tasks.maze.planner import plan

CAREFUL = PersonModel(rationality=50.0, pause_prob=0.0, detour_prob=0.0, slip_prob=0.0)
"""A person who walks shortest paths and never pauses, detours or slips."""


def _shown(*clusters: tuple[MazeState, ...]) -> list[np.ndarray]:
    return [np.array([state_to_vector(s) for s in states]) for states in clusters]


def test_the_people_share_nothing_with_the_robot():
    tree = ast.parse(Path(people_module.__file__).read_text(encoding="utf-8"))
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    modules |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert not {m for m in modules if m and ("robot" in m or "episodes" in m)}
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not names & {"Strategy", "plan", "cached_plan", "consistent_strategies", "stage"}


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
    assert all(human_exits(state, rng, temperature=0.05)["H"] == 0 for _ in range(50))


# ---------------------------------------------------------------------------------------- landmarks
def _walk(person: SimulatedHuman, state: MazeState, steps: int, robot: int = 0) -> list[MazeState]:
    states = [state]
    for _ in range(steps):
        a = person.act(state)
        state = step(state, (a, robot), max_steps=10_000).state
        states.append(state)
    return states


def test_a_person_walks_to_its_part_of_each_landmark_in_turn():
    start = MazeState(h=(2, 3), r=(7, 5))
    shown = _shown((start, MazeState(h=(2, 6), r=(7, 5)), MazeState(h=(5, 6), r=(7, 5))))
    person = SimulatedHuman("follower", shown, 0, np.random.default_rng(0), person=CAREFUL)
    cells = [s.h for s in _walk(person, start, 8)]
    # Along row 2 to within a step of (2, 6), then down toward (5, 6); the robot stays on its
    # part of every landmark.
    assert cells[:3] == [(2, 3), (2, 4), (2, 5)]
    near = [t for t, (r, c) in enumerate(cells) if abs(r - 5) + abs(c - 6) <= 1]
    assert near and all(c[0] <= 2 for c in cells[:3]) and person.pointers[0] == 2


def test_a_person_waits_for_the_robot_then_gives_up_after_its_patience():
    start = MazeState(h=(2, 3), r=(7, 5))
    shown = _shown((start, MazeState(h=(2, 4), r=(4, 6)), MazeState(h=(5, 3), r=(4, 6))))
    person = SimulatedHuman(
        "follower", shown, 0, np.random.default_rng(0), person=CAREFUL, patience=5
    )
    cells = [s.h for s in _walk(person, start, 12)]
    # The robot never comes to (4, 6): the person waits at (2, 4) (its patience counts from the
    # start, already within a step of it), then goes on to (5, 3).
    assert cells[1:6] == [(2, 4)] * 5 and cells[6] != (2, 4)
    assert cells[-1] == (5, 3) and person.gave_up == 1


def test_a_person_fetches_a_jewel_its_part_carries_and_holds_the_button_for_the_robot():
    start = MazeState(h=(1, 3), r=(4, 8))
    # The robot waits at D1; the person's part: on B1, then at (1, 2) carrying nothing.
    shown = _shown((start, MazeState(h=(1, 4), r=(2, 8), r_jewel=1), MazeState(h=(1, 2), r=(4, 8))))
    person = SimulatedHuman("follower", shown, 0, np.random.default_rng(0), person=CAREFUL)
    state = MazeState(h=(1, 4), r=(2, 8), r_jewel=1)  # the robot in the pocket with J1
    for _ in range(5):
        state = step(state, (person.act(state), 0)).state
    assert state.h == (1, 4)  # it stays on B1 while the robot is in the pocket
    # A part that carries J2: the person walks to J2's pocket first.
    on_b2 = MazeState(h=(1, 3), r=(8, 6))
    shown = _shown((on_b2, MazeState(h=(5, 3), r=(8, 6), h_jewel=2)))
    person = SimulatedHuman("follower", shown, 0, np.random.default_rng(0), person=CAREFUL)
    states = _walk(person, on_b2, 14)
    with_j2 = [s.h for s in states if s.h_jewel == 2]
    assert with_j2[0] == (7, 1) and min(abs(r - 5) + abs(c - 3) for r, c in with_j2) <= 1


def test_make_partner_seeds_the_person_and_passes_its_settings(demo_landmarks):
    person = PersonModel(rationality=1.0)
    a = make_partner("pauser", demo_landmarks.states, 3, seed=5, person=person)
    b = make_partner("pauser", demo_landmarks.states, 3, seed=5, person=person)
    assert isinstance(a, SimulatedHuman) and a.person is person
    assert a.explained == b.explained == 3 == a.cluster
    assert a.pause_starts == b.pause_starts and len(a.pause_starts) >= 1
    assert set(PARTNER_TYPES) == {"follower", "random", "switcher", "pauser"}
    assert PERSON_KINDS == (*PARTNER_TYPES, ADAPTIVE)
    with pytest.raises(ValueError, match=r"^switch_window: got \(3,\); expected 2 integers"):
        make_partner("switcher", demo_landmarks.states, 0, switch_window=(3,))
    with pytest.raises(ValueError, match=r"^partner: got 'lazy'; expected one of"):
        SimulatedHuman("lazy", demo_landmarks.states, 0, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"^cluster: got 4; expected a cluster in \[0, 3\]"):
        make_partner("follower", demo_landmarks.states, 4)
    with pytest.raises(ValueError, match=r"^landmarks: got ndarray; expected a non-empty"):
        make_partner("follower", np.zeros((2, 6)), 0)
    with pytest.raises(ValueError, match=r"^landmarks\[0\]: got an array of shape \(2, 5\)"):
        make_partner("follower", [np.zeros((2, 5))], 0)


def test_the_kinds_of_people_behave_as_described(demo_landmarks):
    switched = [play_episode(demo_landmarks, 2, "switcher", seed=i) for i in range(20)]
    assert sum(ep.played != ep.explained for ep in switched) >= 10
    random_played = {play_episode(demo_landmarks, 2, "random", seed=i).played for i in range(30)}
    assert len(random_played) >= 3
    follower = [play_episode(demo_landmarks, 2, "follower", seed=i) for i in range(20)]
    pauser = [play_episode(demo_landmarks, 2, "pauser", seed=i) for i in range(20)]
    assert all(ep.played == 2 and ep.adhered for ep in follower)
    assert np.mean([ep.steps for ep in pauser]) > np.mean([ep.steps for ep in follower]) + 5


def test_an_adaptive_person_finds_the_robot_strategy_from_its_moves(demo_landmarks):
    records, games = part3(demo_landmarks, n_games=12, seed=0, keep=True)
    assert records["success"].all()
    assert (records["played"] == records["robot_cluster"]).all()
    assert records["person_identified_at"].notna().all()
    assert {int(c) for c in records["robot_cluster"]} != {int(records["robot_cluster"][0])}
    # The person was told nothing: its belief starts uniform over the clusters.
    np.testing.assert_allclose(games[0].info["person_beliefs"][0], 0.25)
    person = make_partner(ADAPTIVE, demo_landmarks.states, seed=1)
    assert person.belief is not None and person.kind == ADAPTIVE
    assert person.act(initial_state()) in range(5)
