"""The maze's robot partner: what it knows (the clusters' landmarks only), the likelihood of eq. 3,
the landmark planner, and the rules of the doors."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import stratexplain.tasks.maze.robot as robot_module
from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.partner import update_belief
from stratexplain.pipeline import task_landmarks
from stratexplain.tasks.maze.demos import demonstrations
from stratexplain.tasks.maze.episodes import play_episode
from stratexplain.tasks.maze.game import MazeState, initial_state, state_to_vector, step
from stratexplain.tasks.maze.people import SimulatedHuman
from stratexplain.tasks.maze.robot import (
    MazeRobot,
    RobotLandmarks,
    first_landmark_cells,
    first_landmarks_by_name,
    human_action_likelihood,
    robot_landmarks,
)
from stratexplain.tasks.maze.task import MazeTask


def _lm(*states: MazeState) -> np.ndarray:
    return np.array([state_to_vector(s) for s in states])


def _one_cluster(*states: MazeState) -> RobotLandmarks:
    return RobotLandmarks((_lm(*states),), (0,))


# ---------------------------------------------------------------------------------------- knowledge
def _imports(path: Path) -> tuple[set[str], set[str], set[str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules, names, attributes = set(), set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            modules.add(node.module or "")
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Import):
            modules.update(alias.name for alias in node.names)
        elif isinstance(node, ast.Name):
            names.add(node.id)
        elif isinstance(node, ast.Attribute):
            attributes.add(node.attr)
    return modules, names, attributes


def test_the_robot_module_does_not_know_the_maze_strategies():
    modules, names, attributes = _imports(Path(robot_module.__file__))
    banned_modules = {
        "stratexplain.tasks.maze.planner",
        "stratexplain.tasks.maze.policies",
        "stratexplain.tasks.maze.demos",
        "stratexplain.tasks.maze.people",
        "stratexplain.tasks.maze.episodes",
    }
    assert not modules & banned_modules, modules & banned_modules
    banned = {
        "Strategy",
        "strategy_of",
        "consistent_strategies",
        "cluster_strategies_followed",
        "plan",
        "cached_plan",
        "stage",
        "choose_exits",
        "strategy_names",
    }
    assert not names & banned, names & banned
    # Nor does it read a dataset's labels or a cluster's representative game.
    assert not attributes & {"labels", "representatives", "trajectories"}


def _relabelled(ds: TrajectoryDataset, labels: np.ndarray | None) -> TrajectoryDataset:
    return TrajectoryDataset(
        trajectories=ds.trajectories,
        latents=ds.latents,
        agents=ds.agents,
        state_columns=ds.state_columns,
        agent_columns=ds.agent_columns,
        labels=labels,
        extras=ds.extras,
        metadata=ds.metadata,
    )


def test_shuffled_or_removed_labels_leave_the_robot_as_it_is():
    ds = demonstrations(n=24, seed=3)
    shuffled = np.random.default_rng(0).permutation(ds.labels)
    assert not np.array_equal(shuffled, ds.labels)
    task = MazeTask()
    runs = []
    for labels in (ds.labels, shuffled, None):
        data = _relabelled(ds, labels)
        clusters = cluster_strategies(data, k_range=range(2, 6), seed=0, min_cluster_size=2)
        runs.append(robot_landmarks(task_landmarks(task, data, clusters, seed=0)))
    first = runs[0]
    for other in runs[1:]:
        assert other.k == first.k
        for a, b in zip(first.states, other.states, strict=True):
            np.testing.assert_array_equal(a, b)
    for seed in range(3):
        games = [play_episode(lm, seed % first.k, "follower", seed=seed) for lm in runs]
        for game in games[1:]:
            np.testing.assert_array_equal(game.actions, games[0].actions)
            np.testing.assert_array_equal(game.beliefs, games[0].beliefs)


def _game(robot: MazeRobot, human: SimulatedHuman, max_steps: int = 150):
    state = initial_state()
    robot.reset(state)
    actions, beliefs, followed = [], [robot.belief.copy()], []
    for _ in range(max_steps):
        followed.append(robot.followed)
        a_r, a_h = robot.act(state), human.act(state)
        result = step(state, (a_h, a_r), max_steps=max_steps)
        robot.observe(state, a_h, result.state)
        human.observe(state, a_r, result.state)
        state = result.state
        actions.append((a_h, a_r))
        beliefs.append(robot.belief.copy())
        if result.success or result.truncated:
            break
    return np.array(actions), np.array(beliefs), followed, result.success


def test_a_robot_handed_permuted_landmarks_plays_the_permuted_strategy(demo_landmarks):
    order = [2, 0, 3, 1]
    permuted = demo_landmarks.permuted(order)
    assert permuted.clusters == tuple(demo_landmarks.clusters[i] for i in order)

    def person(cluster: int, seed: int, kind: str = "follower") -> SimulatedHuman:
        return SimulatedHuman(kind, demo_landmarks.states, cluster, np.random.default_rng(seed))

    # Held on entry i, the robot plays the landmarks now at i (cluster order[i]), move for move.
    for i, original in enumerate(order):
        a = _game(MazeRobot(permuted, fixed=i), person(original, seed=i))
        b = _game(MazeRobot(demo_landmarks, fixed=original), person(original, seed=i))
        np.testing.assert_array_equal(a[0], b[0])
        assert a[3] and b[3]
    # Inferring, it plays the same game as with the clusters in their first order; its belief
    # and the cluster it plays are the permuted ones.
    for seed, kind in enumerate(["follower", "switcher", "pauser", "random"]):
        a = _game(MazeRobot(permuted), person(seed % 4, seed, kind))
        b = _game(MazeRobot(demo_landmarks), person(seed % 4, seed, kind))
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_allclose(a[1], b[1][:, order], rtol=0, atol=1e-12)
        assert [order[f] for f in a[2]] == b[2]


def test_robot_landmarks_come_from_the_pipeline(demo_landmarks):
    assert demo_landmarks.k == 4 and demo_landmarks.clusters == (0, 1, 2, 3)
    for states, kinds in zip(demo_landmarks.states, demo_landmarks.kinds, strict=True):
        assert states.shape[1] == 6 and len(states) >= 3 and len(kinds) == len(states)
        # Every landmark ends with both players on the exits with a jewel each.
        assert states[-1][2] > 0 and states[-1][5] > 0
    frame = demo_landmarks.to_frame()
    assert len(frame) == sum(len(s) for s in demo_landmarks.states)
    assert list(frame.columns[:4]) == ["index", "cluster", "order", "kind"]
    cells = first_landmark_cells(demo_landmarks)
    assert cells == tuple((int(s[0, 0]), int(s[0, 1])) for s in demo_landmarks.states)
    named = first_landmarks_by_name(demo_landmarks, ["a", "b", "c", "d"])
    assert list(named) == ["a", "b", "c", "d"] and tuple(named.values()) == cells


def test_landmark_inputs_are_checked_by_name(demo_landmarks):
    with pytest.raises(ValueError, match=r"^landmarks: got str; expected the StrategyLandmarks"):
        robot_landmarks("landmarks")
    with pytest.raises(ValueError, match=r"^landmarks: got str; expected RobotLandmarks"):
        MazeRobot("not landmarks")
    with pytest.raises(ValueError, match=r"^order: got \[0, 0, 1, 2\]; expected a permutation"):
        demo_landmarks.permuted([0, 0, 1, 2])
    with pytest.raises(ValueError, match=r"^states\[0\]: got an array of shape \(2, 5\)"):
        RobotLandmarks((np.zeros((2, 5)),), (0,))
    with pytest.raises(ValueError, match=r"^names: got \['a'\]; expected one name per cluster"):
        first_landmarks_by_name(demo_landmarks, ["a"])
    wall = np.array([[2, 3, 0, 7, 5, 0], [2, 7, 0, 7, 5, 0]])  # (2, 7) is a wall
    with pytest.raises(ValueError, match=r"^landmarks: got landmark 2 of entry 0: \[2, 7, 0"):
        MazeRobot(RobotLandmarks((wall,), (0,)))


def test_robot_settings_are_checked_by_name():
    landmarks = _one_cluster(initial_state())
    for kwargs, name in [
        ({"tolerance": -1}, "tolerance"),
        ({"hysteresis": 0.5}, "hysteresis"),
        ({"pocket_wait": 1.5}, "pocket_wait"),
        ({"yield_after": 0}, "yield_after"),
        ({"prior": [0.5, 0.5]}, "prior"),
        ({"fixed": 1}, "fixed"),
        ({"beta": 0.0}, "beta"),
        ({"floor": 1.0}, "floor"),
    ]:
        with pytest.raises(ValueError, match=rf"^{name}: got .+; expected .+"):
            MazeRobot(landmarks, **kwargs)


# ---------------------------------------------------------------------------------------- likelihood
def test_eq3_on_a_hand_made_maze_example():
    # H at (4, 4) in the open middle of the maze steps right. Two candidate landmarks: the human's
    # part at (4, 6) (two steps right) or at (4, 2) (two steps left).
    state = MazeState(h=(4, 4), r=(7, 5))
    # Distances after each action (stay, up, down, left, right): to (4, 6): 2, 3, 3, 3, 1; to
    # (4, 2): 2, 3, 3, 1, 3. Rewards -d, beta = 1: both have the normaliser
    # Z = e^-2 + 3 e^-3 + e^-1, and "right" has e^-1 / Z under (4, 6), e^-3 / Z under (4, 2).
    z = math.exp(-2) + 3 * math.exp(-3) + math.exp(-1)
    lik = human_action_likelihood(state, 4, [(4, 6), (4, 2)], beta=1.0)
    np.testing.assert_allclose(lik, [math.exp(-1) / z, math.exp(-3) / z], rtol=1e-12)
    # Uniform prior: posterior (1 / (1 + e^-2), e^-2 / (1 + e^-2)) = (0.8808, 0.1192).
    posterior = update_belief([0.5, 0.5], lik, floor=1e-12)
    assert posterior[0] == pytest.approx(0.8808, abs=1e-4)


def test_likelihood_respects_walls_closed_doors_and_jewels():
    # In front of the closed door D1, "up" bumps into the door: it is as likely as staying.
    state = MazeState(h=(4, 8), r=(7, 5))
    up, stay = (human_action_likelihood(state, a, [(2, 8)], beta=2.0)[0] for a in (1, 0))
    assert up == pytest.approx(stay)
    # A part that carries J1 is reached through J1's cell: from (4, 6), toward (4, 4) holding J1,
    # "right" (toward the jewel) beats "left" (straight at the cell).
    here = MazeState(h=(4, 6), r=(7, 5))
    right, left = (human_action_likelihood(here, a, [(4, 4, 1)], beta=2.0)[0] for a in (4, 3))
    assert right > left
    # A part the human can no longer reach (it carries J2, the part J1; or the robot holds the
    # jewel) and a cluster without a landmark: every action at infinite distance, likelihood 0.
    carrying = MazeState(h=(4, 6), r=(7, 5), h_jewel=2)
    assert human_action_likelihood(carrying, 0, [(4, 4, 1)], beta=2.0).tolist() == [0.0]
    robot_has_it = MazeState(h=(4, 6), r=(7, 5), r_jewel=1)
    assert human_action_likelihood(robot_has_it, 4, [(4, 4, 1), None], beta=2.0).tolist() == [0, 0]
    with pytest.raises(ValueError, match=r"^action: got 7; expected an action in 0\.\.4"):
        human_action_likelihood(state, 7, [(2, 8)], beta=2.0)
    with pytest.raises(ValueError, match=r"^targets\[0\]: got \(0, 0\); expected a free cell"):
        human_action_likelihood(state, 0, [(0, 0)], beta=2.0)


def test_floor_when_no_cluster_explains_the_action():
    # With a near-deterministic human model, stepping away from both clusters' landmarks has
    # likelihood 0 under both (underflow): the belief stays finite, normalised and unchanged.
    start = MazeState(h=(4, 4), r=(7, 5))
    a = _lm(start, MazeState(h=(4, 6), r=(7, 5)))
    b = _lm(start, MazeState(h=(2, 4), r=(7, 5)))
    robot = MazeRobot(RobotLandmarks((a, b), (0, 1)), beta=1e4)
    robot.reset(start)
    nxt = step(start, (3, 0)).state  # a step left
    before = robot.belief.copy()
    belief = robot.observe(start, 3, nxt)
    assert np.all(np.isfinite(belief)) and belief.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(belief, before)


def test_the_belief_follows_the_cluster_whose_next_landmark_the_human_walks_to():
    start = initial_state()
    a = _lm(start, MazeState(h=(2, 6), r=(7, 5)))  # H goes right
    b = _lm(start, MazeState(h=(5, 3), r=(7, 5)))  # H goes down
    robot = MazeRobot(RobotLandmarks((a, b), (0, 1)), hysteresis=1.0)
    robot.reset(start)
    state = start
    for _ in range(3):
        nxt = step(state, (4, 0)).state
        robot.observe(state, 4, nxt)
        state = nxt
    assert robot.belief[0] > 0.95 and robot.followed == 0


# ---------------------------------------------------------------------------------------- planner
def _robot_alone(robot: MazeRobot, state: MazeState, steps: int, human: int = 0) -> MazeState:
    """Let the robot act while the human does ``human`` (stay by default); return the last state."""
    robot.reset(state)
    for _ in range(steps):
        result = step(state, (human, robot.act(state)), max_steps=10_000)
        robot.observe(state, human, result.state)
        state = result.state
        if result.success:
            break
    return state


def test_the_robot_walks_to_its_part_and_moves_on_when_both_have_reached_it():
    start = MazeState(h=(4, 4), r=(7, 5))
    first = MazeState(h=(4, 4), r=(7, 8))
    second = MazeState(h=(4, 4), r=(4, 6))
    # The human stands on its part of every landmark: the robot walks from (7, 5) toward (7, 8)
    # until it is within tolerance of it, then on to the second landmark.
    robot = MazeRobot(_one_cluster(start, first, second), fixed=0)
    robot.reset(start)
    state, cells = start, []
    for _ in range(8):
        result = step(state, (0, robot.act(state)))
        robot.observe(state, 0, result.state)
        state = result.state
        cells.append(state.r)
    near_first = [i for i, (r, c) in enumerate(cells) if abs(r - 7) + abs(c - 8) <= 1]
    near_second = [i for i, (r, c) in enumerate(cells) if abs(r - 4) + abs(c - 6) <= 1]
    assert cells[:2] == [(7, 6), (7, 7)] and near_first and near_second
    assert near_first[0] < near_second[0] and robot.pointers[0] == 2
    # With the human far from its part of the second landmark, the robot waits at its own part
    # of it, and the pointer stays.
    far = MazeState(h=(1, 1), r=(7, 5))
    robot = MazeRobot(_one_cluster(far, MazeState(h=(8, 2), r=(7, 8)), second), fixed=0)
    last = _robot_alone(robot, far, 12)
    assert last.r == (7, 8) and robot.pointers[0] == 0


def test_the_robot_waits_at_a_closed_door_and_fetches_a_jewel_its_part_carries():
    # The robot's part of the second landmark: (4, 7) carrying J1, which lies behind D1; the
    # human's: on B1 (1, 4), which opens D1.
    start = MazeState(h=(1, 3), r=(5, 8))
    goal = MazeState(h=(1, 4), r=(4, 7), r_jewel=1)
    robot = MazeRobot(_one_cluster(MazeState(h=(1, 4), r=(5, 8)), goal), fixed=0)
    robot.reset(start)
    state, trail = start, []
    for t in range(16):
        human = 4 if t == 6 else 0  # the human steps onto B1 at step 6
        result = step(state, (human, robot.act(state)))
        robot.observe(state, human, result.state)
        state = result.state
        trail.append((state.r, state.r_jewel))
    assert trail[5] == ((4, 8), 0)  # waiting in front of the closed door
    assert ((2, 8), 1) in trail and robot.pointers[0] == 1  # took J1 and reached its part


def test_without_landmarks_the_robot_heads_for_the_final_goal():
    robot = MazeRobot(RobotLandmarks.empty())
    assert robot.k == 0 and robot.followed == -1 and robot.belief.shape == (0,)
    # Both jewels carried, the human on E2: the robot walks to E1.
    state = MazeState(h=(8, 8), r=(8, 6), h_jewel=1, r_jewel=2)
    assert _robot_alone(robot, state, 40).r == (1, 1)
    # Empty-handed, it goes for the jewel the human does not carry and waits at its door.
    state = MazeState(h=(1, 2), r=(4, 6), h_jewel=1)
    assert _robot_alone(robot, state, 20).r == (5, 1)


# ---------------------------------------------------------------------------------------- doors
def test_robot_never_leaves_a_button_while_the_human_is_in_the_pocket():
    # R on B1 with the human holding J1 in the pocket; R's landmark is elsewhere.
    state = MazeState(h=(2, 8), r=(1, 4), h_jewel=1)
    robot = MazeRobot(_one_cluster(state, MazeState(h=(2, 8), r=(6, 6), h_jewel=1)), fixed=0)
    assert _robot_alone(robot, state, 20).r == (1, 4)
    assert robot.counts["holds"] >= 20


def test_robot_does_not_enter_a_pocket_before_the_human_holds_its_button():
    target = MazeState(h=(1, 4), r=(3, 8), r_jewel=1)
    robot = MazeRobot(_one_cluster(MazeState(h=(1, 3), r=(4, 8)), target), fixed=0)
    # The human has just stepped on B1: the door is open, but only for one step so far.
    robot.reset(MazeState(h=(1, 3), r=(4, 8)))
    state = MazeState(h=(1, 4), r=(4, 8))
    robot._track_buttons(state)
    assert robot.act(state) == 0 and robot.counts["pocket_waits"] == 1
    robot._track_buttons(state)  # a second step on the button
    assert robot.act(state) == 1  # up, into the doorway


def test_robot_yields_when_blocked_twice():
    # The human stands on the robot's part of the landmark and does not move.
    state = MazeState(h=(1, 4), r=(1, 5))
    robot = MazeRobot(_one_cluster(state, MazeState(h=(2, 2), r=(1, 4))), fixed=0, seed=3)
    robot.reset(state)
    moves = []
    for _ in range(4):
        a = robot.act(state)
        nxt = step(state, (0, a)).state
        robot.observe(state, 0, nxt)
        moves.append(nxt.r)
        state = nxt
    assert robot.counts["yields"] >= 1 and any(cell != (1, 5) for cell in moves)
