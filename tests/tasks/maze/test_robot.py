"""The maze's robot partner: the likelihood of eq. 3, its landmarks, and the robot's safety rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stratexplain.partner import update_belief
from stratexplain.tasks.maze.game import MazeState, initial_state, step
from stratexplain.tasks.maze.planner import Strategy, consistent_strategies
from stratexplain.tasks.maze.robot import (
    MazeRobot,
    RobotLandmarks,
    first_landmark_cells,
    first_landmarks_by_name,
    human_action_likelihood,
    landmarks_from_demonstrations,
    planner_landmarks,
    robot_landmarks,
)


# ---------------------------------------------------------------------------------------- likelihood
def test_eq3_on_a_hand_made_maze_example():
    # H at (4, 4) in the open middle of the maze steps right. Two candidate first landmarks: the
    # human's part at (4, 6) (two steps right) or at (4, 2) (two steps left).
    state = MazeState(h=(4, 4), r=(7, 5))
    # Distances after each action (stay, up, down, left, right): to (4, 6): 2, 3, 3, 3, 1; to
    # (4, 2): 2, 3, 3, 1, 3. Rewards -(1 + d), beta = 1: both have the normaliser
    # Z = e^-3 + 3 e^-4 + e^-2, and "right" has e^-2 / Z under (4, 6), e^-4 / Z under (4, 2).
    z = math.exp(-3) + 3 * math.exp(-4) + math.exp(-2)
    lik = human_action_likelihood(state, 4, [(4, 6), (4, 2)], beta=1.0)
    np.testing.assert_allclose(lik, [math.exp(-2) / z, math.exp(-4) / z], rtol=1e-12)
    # Uniform prior: posterior (1 / (1 + e^-2), e^-2 / (1 + e^-2)) = (0.8808, 0.1192).
    posterior = update_belief([0.5, 0.5], lik, floor=1e-12)
    np.testing.assert_allclose(
        posterior, [1 / (1 + math.exp(-2)), math.exp(-2) / (1 + math.exp(-2))], rtol=1e-9
    )
    assert posterior[0] == pytest.approx(0.8808, abs=1e-4)


def test_likelihood_respects_walls_and_closed_doors():
    # In front of the closed door D1, "up" bumps into the door: it is as likely as staying.
    state = MazeState(h=(4, 8), r=(7, 5))
    lik_up = human_action_likelihood(state, 1, [(2, 8)], beta=2.0)
    lik_stay = human_action_likelihood(state, 0, [(2, 8)], beta=2.0)
    assert lik_up[0] == pytest.approx(lik_stay[0])


def test_floor_in_the_maze_an_action_impossible_under_every_strategy():
    # With a near-deterministic human model, stepping away from every first landmark has
    # likelihood 0 under all four strategies (underflow); the belief stays finite and normalised.
    landmarks = planner_landmarks()
    robot = MazeRobot(landmarks, beta=1e4)
    state = MazeState(h=(4, 4), r=(7, 5))
    targets = first_landmark_cells(landmarks)
    away = [
        a for a in range(5) if np.all(human_action_likelihood(state, a, targets, beta=1e4) == 0.0)
    ]
    assert away, "expected an action that no strategy explains"
    nxt = step(state, (away[0], 0)).state
    before = robot.belief.copy()
    belief = robot.observe(state, away[0], nxt)
    assert np.all(np.isfinite(belief)) and np.all(belief > 0)
    assert belief.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(belief, before)


def test_after_the_first_pickup_only_consistent_strategies_keep_weight():
    assert consistent_strategies(initial_state()) is None
    h_took_j1 = MazeState(h=(2, 8), r=(1, 4), h_jewel=1)
    np.testing.assert_array_equal(consistent_strategies(h_took_j1), [True, False, False, False])
    r_took_j2 = MazeState(h=(8, 6), r=(7, 1), r_jewel=2)
    np.testing.assert_array_equal(consistent_strategies(r_took_j2), [False, True, False, False])
    lik = human_action_likelihood(h_took_j1, 2, first_landmark_cells(planner_landmarks()), beta=2.0)
    np.testing.assert_array_equal(lik, [1.0, 0.0, 0.0, 0.0])


# ---------------------------------------------------------------------------------------- landmarks
def test_every_strategy_gets_landmarks_from_the_demonstrations(demo_landmarks):
    assert sorted(c for c in demo_landmarks.clusters if c is not None) == [0, 1, 2, 3]
    cells = first_landmark_cells(demo_landmarks)
    assert len(set(cells)) == 4, cells  # four first landmarks the belief can tell apart
    for s in Strategy:
        assert len(demo_landmarks.states[s]) >= 3
        first = demo_landmarks.states[s][demo_landmarks.first[s]]
        assert (int(first[0]), int(first[1])) in {(1, 4), (8, 6)} or first[2] > 0
    frame = demo_landmarks.to_frame()
    assert frame["first_for_belief"].sum() == 4


def test_first_landmarks_by_name(demo_landmarks):
    named = first_landmarks_by_name(demo_landmarks)
    assert list(named) == [s.short_name for s in Strategy]
    assert tuple(named.values()) == first_landmark_cells(demo_landmarks)


def test_robot_settings_are_checked_by_name():
    for kwargs, name in [
        ({"tolerance": -1}, "tolerance"),
        ({"patience": 1.5}, "patience"),
        ({"hysteresis": 0.5}, "hysteresis"),
        ({"prior": [0.5, 0.5]}, "prior"),
    ]:
        with pytest.raises(ValueError, match=rf"^{name}: got .+; expected .+"):
            MazeRobot(planner_landmarks(), **kwargs)


def test_robot_landmarks_checks_its_inputs(demo_landmarks):
    _, dataset, clusters, found = landmarks_from_demonstrations(24, seed=1)
    assert isinstance(robot_landmarks(dataset, clusters, found), RobotLandmarks)
    with pytest.raises(ValueError, match="^landmarks: got"):
        MazeRobot("not landmarks")


# ---------------------------------------------------------------------------------------- robot rules
def _robot_alone(robot: MazeRobot, state: MazeState, steps: int) -> MazeState:
    """Let the robot act while the human stands still; return the last state."""
    robot.reset(state)
    for _ in range(steps):
        result = step(state, (0, robot.act(state)), max_steps=10_000)
        robot.observe(state, 0, result.state)
        state = result.state
        if result.success:
            break
    return state


def test_robot_never_leaves_a_button_while_the_human_is_in_the_pocket():
    robot = MazeRobot(planner_landmarks(), prior=[0.97, 0.01, 0.01, 0.01])
    state = MazeState(h=(2, 8), r=(1, 4), h_jewel=1)  # H holds J1 inside the pocket, R on B1
    last = _robot_alone(robot, state, 20)
    assert last.r == (1, 4)


def test_robot_takes_the_other_exit_when_the_human_stands_on_its_own():
    robot = MazeRobot(planner_landmarks(), prior=[0.97, 0.01, 0.01, 0.01])
    # Both jewels carried; the human waits on E2, next to which the robot stands.
    state = MazeState(h=(8, 8), r=(8, 6), h_jewel=1, r_jewel=2)
    assert robot.exits(state) == {"H": 1, "R": 0}
    last = _robot_alone(robot, state, 40)
    assert last.r == (1, 1)


def test_robot_does_not_enter_a_pocket_before_the_human_holds_its_button():
    robot = MazeRobot(planner_landmarks(), prior=[0.01, 0.01, 0.97, 0.01])  # R collects J1 first
    # The human has just stepped on B1: the door is open, but only for one step so far.
    state = MazeState(h=(1, 4), r=(4, 8))
    robot.reset(MazeState(h=(1, 3), r=(4, 8)))
    robot._track_buttons(state)
    assert robot.act(state) == 0
    robot._track_buttons(state)  # a second step on the button
    assert robot.act(state) == 1  # up, into the doorway


def test_robot_yields_when_blocked_twice():
    robot = MazeRobot(planner_landmarks(), prior=[0.97, 0.01, 0.01, 0.01], seed=3)
    # The human stands on B1, the robot's button in HJ1-RJ2, and does not move.
    state = MazeState(h=(1, 4), r=(1, 5))
    robot.reset(state)
    moves = []
    for _ in range(4):
        a = robot.act(state)
        nxt = step(state, (0, a)).state
        robot.observe(state, 0, nxt)
        moves.append((a, nxt.r))
        state = nxt
    assert robot.counts["yields"] >= 1
    assert any(cell != (1, 5) for _, cell in moves)
