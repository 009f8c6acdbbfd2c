"""The maze's rules, one test (or a few) per rule of the layout and step function."""

from __future__ import annotations

import time

import numpy as np
import pytest

from stratexplain.tasks.maze.game import (
    LAYOUT,
    MAZE_MAP,
    STATE_COLUMNS,
    MazeState,
    check_state,
    check_state_vectors,
    doors_open,
    initial_state,
    is_success,
    render_ascii,
    state_from_vector,
    state_to_vector,
    step,
)

STAY, UP, DOWN, LEFT, RIGHT = range(5)
B1, B2 = LAYOUT.buttons
D1, D2 = LAYOUT.doors
J1, J2 = LAYOUT.jewels
E1, E2 = LAYOUT.exits


# ------------------------------------------------------------------ layout
def test_layout_matches_the_design_coordinates():
    assert LAYOUT.shape == (10, 10)
    assert LAYOUT.starts == ((2, 3), (7, 5))
    assert LAYOUT.jewels == ((2, 8), (7, 1))
    assert LAYOUT.doors == ((3, 8), (6, 1))
    assert LAYOUT.buttons == ((1, 4), (8, 6))
    assert LAYOUT.exits == ((1, 1), (8, 8))
    assert (
        LAYOUT.walls[0].all()
        and LAYOUT.walls[9].all()
        and LAYOUT.walls[:, 0].all()
        and LAYOUT.walls[:, 9].all()
    )
    assert (
        LAYOUT.walls[2, 7]
        and LAYOUT.walls[3, 7]
        and LAYOUT.walls[6, 2]
        and LAYOUT.walls[7, 2]
        and LAYOUT.walls[8, 1]
    )


def test_ascii_rendering_of_the_start_is_the_design_map():
    text = render_ascii(initial_state())
    assert text.replace("H", "p").replace("R", "P") == MAZE_MAP


def test_ascii_shows_open_doors_carriers_and_taken_jewels():
    text = render_ascii(MazeState(h=(3, 8), r=B1, h_jewel=1)).splitlines()
    assert text[3][8] == "h"  # H carries a jewel (lower case), standing in the doorway
    assert text[2][8] == " "  # J1 is gone from its pocket
    assert text[1][4] == "R"  # R covers B1
    assert render_ascii(MazeState(h=(2, 3), r=B1)).splitlines()[3][8] == "_"  # D1 open
    assert render_ascii(initial_state()).splitlines()[3][8] == "d"  # D1 closed


# ------------------------------------------------------------------ doors
def test_door_is_closed_without_a_button_press():
    s = MazeState(h=(4, 8), r=(7, 5))
    assert doors_open(s) == (False, False)
    assert step(s, (UP, STAY)).state.h == (4, 8)
    s2 = MazeState(h=(7, 5), r=(5, 1))
    assert step(s2, (STAY, DOWN)).state.r == (5, 1)


def test_door_is_open_while_its_button_is_pressed():
    s = MazeState(h=(4, 8), r=B1)
    assert doors_open(s) == (True, False)
    assert step(s, (UP, STAY)).state.h == D1
    s2 = MazeState(h=B2, r=(5, 1))
    assert doors_open(s2) == (False, True)
    assert step(s2, (STAY, DOWN)).state.r == D2


def test_button_pressed_during_a_step_opens_the_door_only_from_the_next_step():
    # R steps onto B1 in the same step as H tries to enter D1: the door was closed at the start.
    s = MazeState(h=(4, 8), r=(1, 3))
    s = step(s, (UP, RIGHT)).state
    assert (s.h, s.r) == ((4, 8), B1)
    s = step(s, (UP, STAY)).state
    assert s.h == D1


def test_button_released_during_a_step_keeps_the_door_open_for_that_step():
    s = MazeState(h=(4, 8), r=B1)
    s = step(s, (UP, LEFT)).state  # R leaves B1 as H enters: the door was open at the start
    assert (s.h, s.r) == (D1, (1, 3))
    assert doors_open(s) == (False, False)


def test_player_in_a_doorway_may_step_out_when_the_button_is_released():
    s = MazeState(h=D1, r=(5, 5))
    assert doors_open(s) == (False, False)
    assert step(s, (DOWN, STAY)).state.h == (4, 8)
    assert step(s, (UP, STAY)).state.h == J1  # into the pocket is stepping out of the doorway too


def test_player_in_a_pocket_is_shut_in_while_the_door_is_closed():
    s = MazeState(h=J1, r=(5, 5), h_jewel=1)
    assert step(s, (DOWN, STAY)).state.h == J1
    s_open = MazeState(h=J1, r=B1, h_jewel=1)
    assert step(s_open, (DOWN, STAY)).state.h == D1


def test_walls_stop_a_move():
    s = MazeState(h=(1, 2), r=(7, 5))
    assert step(s, (UP, STAY)).state.h == (1, 2)
    assert step(MazeState(h=(2, 6), r=(7, 5)), (RIGHT, STAY)).state.h == (2, 6)


# ------------------------------------------------------------------ players never share a cell
def test_move_into_the_partners_cell_is_blocked():
    s = MazeState(h=(4, 4), r=(4, 5))
    nxt = step(s, (RIGHT, STAY)).state
    assert (nxt.h, nxt.r) == ((4, 4), (4, 5))


def test_move_into_the_partners_cell_is_blocked_even_if_the_partner_moves_on():
    s = MazeState(h=(4, 4), r=(4, 5))
    nxt = step(s, (RIGHT, RIGHT)).state
    assert (nxt.h, nxt.r) == ((4, 4), (4, 6))


def test_swap_is_blocked_for_both():
    s = MazeState(h=(4, 4), r=(4, 5))
    nxt = step(s, (RIGHT, LEFT)).state
    assert (nxt.h, nxt.r) == ((4, 4), (4, 5))


def test_two_players_moving_into_one_cell_both_stay():
    s = MazeState(h=(4, 4), r=(4, 6))
    nxt = step(s, (RIGHT, LEFT)).state
    assert (nxt.h, nxt.r) == ((4, 4), (4, 6))


def test_blocked_move_leaves_the_other_players_move_alone():
    s = MazeState(h=(4, 4), r=(4, 5))
    nxt = step(s, (RIGHT, DOWN)).state
    assert (nxt.h, nxt.r) == ((4, 4), (5, 5))


# ------------------------------------------------------------------ jewels
def test_jewel_is_picked_up_by_stepping_on_it_and_carried():
    s = MazeState(h=D1, r=B1)
    s = step(s, (UP, STAY)).state
    assert (s.h, s.h_jewel, s.holder(1)) == (J1, 1, "H")
    s = step(s, (DOWN, STAY)).state
    assert (s.h, s.h_jewel) == (D1, 1)
    assert render_ascii(s).splitlines()[2][8] == " "


def test_player_holding_a_jewel_cannot_pick_up_the_other():
    s = MazeState(h=D2, r=B2, h_jewel=1)
    s = step(s, (DOWN, STAY)).state
    assert (s.h, s.h_jewel, s.holder(2)) == (J2, 1, None)
    assert render_ascii(s).splitlines()[7][1] == "h"  # H stands on the jewel it cannot take
    s = MazeState(h=(4, 4), r=D2, h_jewel=1)  # after H leaves, R can still take J2
    s = step(s, (STAY, DOWN)).state
    assert (s.r_jewel, s.holder(2)) == (2, "R")


def test_taken_jewel_cannot_be_taken_again():
    s = MazeState(h=(4, 4), r=D1, h_jewel=1)
    s = step(s, (STAY, UP)).state
    assert (s.r, s.r_jewel) == (J1, 0)


# ------------------------------------------------------------------ success and truncation
def test_success_when_both_carry_jewels_on_different_exits():
    s = MazeState(h=(1, 2), r=(8, 7), h_jewel=1, r_jewel=2)
    result = step(s, (LEFT, RIGHT))
    assert result.success and not result.truncated
    assert is_success(result.state)


def test_no_success_without_both_jewels():
    s = MazeState(h=(1, 2), r=(8, 7), h_jewel=1)
    assert not step(s, (LEFT, RIGHT)).success
    s = MazeState(h=(1, 2), r=(8, 7))
    assert not step(s, (LEFT, RIGHT)).success


def test_no_success_with_one_player_off_the_exits():
    s = MazeState(h=(1, 2), r=(8, 6), h_jewel=1, r_jewel=2)
    assert not step(s, (LEFT, STAY)).success


def test_both_players_cannot_end_on_the_same_exit():
    s = MazeState(h=(1, 2), r=(2, 1), h_jewel=1, r_jewel=2)
    result = step(s, (LEFT, UP))
    assert (result.state.h, result.state.r) == ((1, 2), (2, 1))
    assert not result.success


def test_truncation_at_the_step_limit():
    s = initial_state()
    flags = []
    for _ in range(3):
        result = step(s, (STAY, STAY), max_steps=3)
        s = result.state
        flags.append(result.truncated)
    assert flags == [False, False, True]
    assert s.t == 3


def test_success_on_the_last_step_is_not_truncation():
    s = MazeState(h=(1, 2), r=(8, 7), h_jewel=1, r_jewel=2, t=9)
    result = step(s, (LEFT, RIGHT), max_steps=10)
    assert result.success and not result.truncated


def test_step_is_pure():
    s = MazeState(h=(4, 8), r=B1)
    a, b = step(s, (UP, STAY)), step(s, (UP, STAY))
    assert a == b and s == MazeState(h=(4, 8), r=B1)


def test_actions_as_a_mapping_or_a_pair_agree():
    s = initial_state()
    assert step(s, {"H": UP, "R": LEFT}) == step(s, (UP, LEFT))


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("bad", [5, -1, 1.5, "up", None, True])
def test_unknown_action_is_a_value_error_naming_it(bad):
    with pytest.raises(ValueError, match=r"actions\['H'\]: got .*expected an action in 0\.\.4"):
        step(initial_state(), {"H": bad, "R": 0})


def test_missing_agent_action_is_a_value_error():
    with pytest.raises(ValueError, match=r"actions: got a mapping without \['R'\]"):
        step(initial_state(), {"H": 0})


@pytest.mark.parametrize(
    ("state", "pattern"),
    [
        (
            MazeState(h=(0, 0), r=(7, 5)),
            r"state\.h: got \(0, 0\); expected a cell that is not a wall",
        ),
        (
            MazeState(h=(2, 3), r=(10, 3)),
            r"state\.r: got \(10, 3\); expected a cell inside the 10x10 grid",
        ),
        (MazeState(h=(2, 3), r=(-1, 3)), r"state\.r: got \(-1, 3\); expected a cell inside"),
        (
            MazeState(h=(2, 3), r=(2, 3)),
            r"state: got both players on \(2, 3\); expected two different cells",
        ),
        (
            MazeState(h=(2, 3), r=(7, 5), h_jewel=3),
            r"state\.h_jewel: got 3; expected 0 \(none\), 1 \(J1\) or 2 \(J2\)",
        ),
        (
            MazeState(h=(2, 3), r=(7, 5), h_jewel=1, r_jewel=1),
            r"state: got both players holding J1",
        ),
    ],
)
def test_impossible_state_is_a_value_error(state, pattern):
    with pytest.raises(ValueError, match=pattern):
        step(state, (0, 0))
    with pytest.raises(ValueError, match=pattern):
        check_state(state)


def test_bad_step_limit_is_a_value_error():
    with pytest.raises(ValueError, match=r"max_steps: got 0; expected an integer >= 1"):
        step(initial_state(), (0, 0), max_steps=0)


def test_bad_state_time_is_a_value_error():
    for t in (-1, 1.5, True):
        with pytest.raises(ValueError, match=r"^state\.t: got .*; expected a step count >= 0"):
            check_state(MazeState(h=(2, 3), r=(7, 5), t=t))


def test_state_vectors_are_checked_for_their_shape():
    assert check_state_vectors(np.array([2, 3, 0, 7, 5, 0])).shape == (1, 6)
    assert check_state_vectors([[2, 3, 0, 7, 5, 0]] * 3).dtype == float
    with pytest.raises(ValueError, match=r"^trajectory: got an array of shape \(2, 2, 6\)"):
        check_state_vectors(np.zeros((2, 2, 6)), name="trajectory")


def test_state_vector_round_trip_and_check():
    s = MazeState(h=(3, 8), r=B1, h_jewel=1)
    v = state_to_vector(s)
    assert v.tolist() == [3, 8, 1, 1, 4, 0] and len(STATE_COLUMNS) == 6
    assert state_from_vector(v) == s
    with pytest.raises(ValueError, match=r"state\.h: got \(0, 0\)"):
        state_from_vector(np.array([0, 0, 0, 7, 5, 0]))
    with pytest.raises(ValueError, match=r"vector: got an array of shape \(5,\)"):
        state_from_vector(np.zeros(5))


def test_ten_thousand_steps_take_well_under_a_second():
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 5, size=(10_000, 2)).tolist()
    best = float("inf")
    for _ in range(3):  # the best of three: a loaded machine may preempt one try
        s = initial_state()
        start = time.perf_counter()
        for a in actions:
            result = step(s, a, max_steps=200)
            s = initial_state() if result.success or result.truncated else result.state
        best = min(best, time.perf_counter() - start)
    assert best < 0.5
