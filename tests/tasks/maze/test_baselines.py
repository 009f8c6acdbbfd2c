"""The ablation's baselines: the reactive robot (no landmarks, a belief over the maze's objects),
the landmarks of shuffled-label clusters, and eq. 3 over each cluster's first landmark only."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import stratexplain.tasks.maze.baselines as baselines_module
from stratexplain.partner import ablation_contrasts, ablation_summary
from stratexplain.tasks.maze.baselines import (
    OBJECTS,
    ReactiveRobot,
    permuted_clusters,
    shuffled_landmarks,
)
from stratexplain.tasks.maze.episodes import (
    ABLATION_ROBOTS,
    ablation,
    patience_sensitivity,
    play_episode,
)
from stratexplain.tasks.maze.game import MazeState, initial_state, state_to_vector, step
from stratexplain.tasks.maze.robot import MazeRobot, RobotLandmarks, landmarks_from_demonstrations
from stratexplain.tasks.maze.task import MazeTask


def _walk(robot: MazeRobot, state: MazeState, human: list[int]) -> MazeState:
    """Play the human's actions against the robot; return the last state."""
    robot.reset(state)
    for a in human:
        nxt = step(state, (a, robot.act(state))).state
        robot.observe(state, a, nxt)
        state = nxt
    return state


# ---------------------------------------------------------------------------------------- reactive
def test_the_baselines_module_knows_no_strategy():
    tree = ast.parse(Path(baselines_module.__file__).read_text(encoding="utf-8"))
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    banned = {
        "stratexplain.tasks.maze.planner",
        "stratexplain.tasks.maze.policies",
        "stratexplain.tasks.maze.demos",
        "stratexplain.tasks.maze.people",
        "stratexplain.tasks.maze.episodes",
    }
    assert not modules & banned
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not names & {"Strategy", "strategy_of", "plan", "cached_plan", "stage"}
    robot = ReactiveRobot()
    assert robot.k == 0 and robot.followed == -1 and robot.goal_belief.shape == (len(OBJECTS),)


def test_reactive_robot_opens_the_door_of_the_jewel_the_human_heads_for():
    # The human walks down the left side toward the lower pocket (J2 behind D2): the robot
    # infers J2 and goes to stand on B2 (8, 6), which opens D2.
    robot = ReactiveRobot()
    state = _walk(robot, MazeState(h=(2, 2), r=(6, 6)), [2, 2, 3, 2])  # down, down, left, down
    assert OBJECTS[robot.goal] == "J2"
    for _ in range(6):
        state = step(state, (0, robot.act(state))).state
    assert state.r == (8, 6)


def test_reactive_robot_takes_the_jewel_behind_the_door_the_human_opens():
    # From the start, the human steps up and right onto B1 (1, 4) and stays: the robot infers
    # B1 and heads for J1 (2, 8), waiting at D1 until the human has held the button.
    robot = ReactiveRobot()
    state = _walk(robot, initial_state(), [1, 4] + [0] * 18)
    assert OBJECTS[robot.goal] == "B1"
    assert state.r_jewel == 1


def test_reactive_robot_after_the_jewels_takes_the_exit_the_human_does_not():
    # Both carry a jewel; the human walks left along row 1 toward E1 (1, 1).
    robot = ReactiveRobot()
    state = _walk(robot, MazeState(h=(1, 4), r=(4, 6), h_jewel=1, r_jewel=2), [3, 3])
    assert OBJECTS[robot.goal] == "E1"
    for _ in range(12):
        state = step(state, (0, robot.act(state))).state
    assert state.r == (8, 8)


def test_reactive_robot_holds_the_button_while_the_human_is_in_the_pocket():
    robot = ReactiveRobot()
    state = MazeState(h=(2, 8), r=(1, 4), h_jewel=1)
    robot.reset(state)
    for _ in range(10):
        assert robot.act(state) == 0
        robot.observe(state, 0, state)
    assert robot.counts["holds"] == 10


def test_reactive_robot_settings_are_checked_by_name():
    with pytest.raises(ValueError, match=r"^prior: got .+; expected a distribution"):
        ReactiveRobot(prior=[1.0, 0.0])
    with pytest.raises(ValueError, match=r"^beta: got"):
        ReactiveRobot(beta=0.0)


def test_reactive_robot_can_win(demo_landmarks):
    games = [
        play_episode(demo_landmarks, c, "follower", seed=s, robot="reactive")
        for c in range(demo_landmarks.k)
        for s in range(2)
    ]
    assert np.mean([g.success for g in games]) >= 0.75
    assert all(g.identified_at is None and not g.info["has_belief"] for g in games)


# ---------------------------------------------------------------------------------------- eq. 3
def test_eq3_over_the_first_landmark_only_learns_nothing_when_all_first_landmarks_agree():
    start = initial_state()
    left = MazeState(h=(4, 1), r=(7, 5))
    right = MazeState(h=(4, 8), r=(7, 5))
    both = RobotLandmarks(
        (
            np.array([state_to_vector(start), state_to_vector(left)]),
            np.array([state_to_vector(start), state_to_vector(right)]),
        ),
        (0, 1),
    )
    walk = [2, 2, 3, 3]  # down and left, toward cluster 0's second landmark
    first = _walk(MazeRobot(both, belief_landmark="first"), start, walk)
    literal = MazeRobot(both, belief_landmark="first")
    _walk(literal, start, walk)
    nxt = MazeRobot(both)
    _walk(nxt, start, walk)
    assert first.h == (4, 1)
    # Both clusters' first landmark is the start: no action tells them apart.
    np.testing.assert_allclose(literal.belief, [0.5, 0.5])
    # The default moves on to the next landmark once both are at l^1, and learns.
    assert nxt.belief[0] > 0.9
    with pytest.raises(ValueError, match=r"^belief_landmark: got 'last'; expected one of"):
        MazeRobot(both, belief_landmark="last")


# ---------------------------------------------------------------------------------------- shuffled
@pytest.fixture(scope="module")
def pipeline():
    landmarks, dataset, clusters, _ = landmarks_from_demonstrations(40, seed=0)
    return landmarks, dataset, clusters


def test_permuted_clusters_keep_sizes_and_repick_representatives(pipeline):
    _, dataset, clusters = pipeline
    a = permuted_clusters(clusters, 1, dataset.latents)
    b = permuted_clusters(clusters, 1, dataset.latents)
    c = permuted_clusters(clusters, 2, dataset.latents)
    np.testing.assert_array_equal(a.labels, b.labels)
    assert not np.array_equal(a.labels, c.labels)
    assert not np.array_equal(a.labels, clusters.labels)
    np.testing.assert_array_equal(a.sizes, clusters.sizes)
    for cluster, rep in enumerate(a.representatives):
        assert a.labels[rep] == cluster
    np.testing.assert_allclose(
        a.centers[0], dataset.latents[a.labels == 0].mean(axis=0), rtol=1e-12
    )
    with pytest.raises(ValueError, match=r"^latents: got 3 rows"):
        permuted_clusters(clusters, 1, dataset.latents[:3])


def test_shuffled_landmarks_come_from_the_pipeline_on_permuted_labels(pipeline):
    landmarks, dataset, clusters = pipeline
    shuffled, found = shuffled_landmarks(MazeTask(), dataset, clusters, seed=0)
    assert isinstance(shuffled, RobotLandmarks) and shuffled.k == clusters.k
    # Mixed clusters share less than real ones: fewer landmarks.
    assert len(shuffled.to_frame()) < len(landmarks.to_frame())
    again, _ = shuffled_landmarks(MazeTask(), dataset, clusters, seed=0)
    assert all(np.array_equal(x, y) for x, y in zip(shuffled.states, again.states, strict=True))


# ---------------------------------------------------------------------------------------- ablation
def test_the_ablation_plays_every_robot_with_intervals(pipeline):
    landmarks, dataset, clusters = pipeline
    shuffled, _ = shuffled_landmarks(MazeTask(), dataset, clusters, seed=0)
    records = ablation(landmarks, n_games=4, partners=["follower"], seed=0, shuffled=shuffled)
    assert list(dict.fromkeys(records["robot"])) == list(ABLATION_ROBOTS)
    seeds = {r: g["seed"].tolist() for r, g in records.groupby("robot")}
    assert all(s == seeds["landmarks"] for s in seeds.values())
    for row in ablation_summary(records, n_boot=200, seed=0):
        lo, hi = row["success_rate_ci"]
        assert lo <= row["success_rate"] <= hi
        if row["mean_steps"] is not None:
            lo, hi = row["mean_steps_ci"]
            assert lo <= row["mean_steps"] <= hi
        else:
            assert row["mean_steps_ci"] is None
    assert {r["robot"] for r in ablation_contrasts(records, "landmarks", n_boot=200)} == set(
        ABLATION_ROBOTS[1:]
    )
    with pytest.raises(ValueError, match=r"^shuffled: got NoneType; expected the RobotLandmarks"):
        ablation(landmarks, n_games=1, robots=["shuffled_landmarks"])


def test_patience_sensitivity_replays_the_games_with_other_people(pipeline):
    landmarks = pipeline[0]
    table = patience_sensitivity(
        landmarks, [3, 20], n_games=4, partners=["follower"], seed=0, n_boot=200
    )
    assert table[["patience", "robot", "partner"]].values.tolist() == [
        [3, "reactive", "follower"],
        [20, "reactive", "follower"],
    ]
    plain = ablation(landmarks, n_games=4, partners=["follower"], robots=["landmarks"], seed=0)
    assert table.loc[1, "landmarks_success"] == plain["success"].mean()
    with pytest.raises(ValueError, match=r"^patience\[0\]: got -1"):
        patience_sensitivity(landmarks, [-1], n_games=1)
    with pytest.raises(ValueError, match=r"^partner_options: got .+; expected no patience"):
        patience_sensitivity(landmarks, [1], n_games=1, partner_options={"patience": 2})
    with pytest.raises(ValueError, match=r"^robots: got \['landmarks'\]; expected a baseline"):
        patience_sensitivity(landmarks, [1], n_games=1, robots=["landmarks"])
