"""The maze in the study app: one game of a participant with the robot partner, and its players.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.style import agent_color
from stratexplain.tasks.maze import draw as _draw
from stratexplain.tasks.maze.episodes import realised_cluster
from stratexplain.tasks.maze.game import (
    ACTION_NAMES,
    LAYOUT,
    MazeLayout,
    doors_open,
    initial_state,
    state_from_vector,
    state_to_vector,
    step,
)
from stratexplain.tasks.maze.people import ADAPTIVE, SimulatedHuman
from stratexplain.tasks.maze.robot import MazeRobot, RobotLandmarks

__all__ = [
    "MAX_STEPS",
    "PRIOR_WEIGHT",
    "StudyGame",
    "board",
    "landmarks_from",
    "played_cluster",
    "simulated_player",
]

MAX_STEPS = 150
"""Step limit of a study game (the robot partner's games use the same)."""

PRIOR_WEIGHT = 0.7
"""Prior belief of the robot on the explained cluster in parts 1 and 2 (the rest spread evenly)."""


def board(layout: MazeLayout = LAYOUT) -> dict[str, Any]:
    """What the page needs to draw the maze as :func:`~stratexplain.tasks.maze.draw.draw_state` does.

    Examples
    --------
    >>> b = board()
    >>> b["rows"], b["cols"], b["jewels"][0], b["colors"]["H"]
    (10, 10, [2, 8], '#1F3A93')
    """
    rows, cols = layout.shape
    return {
        "task": "maze",
        "rows": rows,
        "cols": cols,
        "walls": layout.walls.astype(int).tolist(),
        "jewels": [list(c) for c in layout.jewels],
        "doors": [list(c) for c in layout.doors],
        "buttons": [list(c) for c in layout.buttons],
        "exits": [list(c) for c in layout.exits],
        "actions": {name: a for a, name in ACTION_NAMES.items()},
        "colors": {
            "wall": _draw.WALL, "floor": _draw.FLOOR, "grid": _draw.GRID, "exit": _draw.EXIT,
            "jewel": _draw.JEWEL, "jewel_edge": _draw.JEWEL_EDGE, "door": _draw.DOOR,
            "button": _draw.BUTTON, "button_pressed": _draw.BUTTON_PRESSED,
            "H": agent_color("H"), "R": agent_color("R"),
        },
    }  # fmt: skip


def landmarks_from(
    states: Sequence[Sequence[Sequence[float]]], kinds: Sequence[Sequence[str]] = ()
) -> RobotLandmarks:
    """The robot's landmarks from the explanation's landmark states (one list per cluster)."""
    arrays = tuple(
        np.rint(np.asarray(s, dtype=float)).astype(np.int64).reshape(-1, 6) for s in states
    )
    return RobotLandmarks(arrays, tuple(range(len(arrays))), tuple(tuple(k) for k in kinds))


def played_cluster(states: Sequence[Sequence[int]], landmarks: RobotLandmarks) -> int | None:
    """The strategy cluster a recorded game played: the one whose landmarks it passed through most
    (:func:`~stratexplain.tasks.maze.episodes.realised_cluster`), None when none has more than
    half of its landmarks passed.

    Parameters
    ----------
    states : array of shape (T + 1, 6)
        The game's states, the first one included.
    landmarks : RobotLandmarks
    """
    return realised_cluster(np.asarray(states, dtype=np.int64).reshape(-1, 6), landmarks)


class StudyGame:
    """One study game: the participant in H's seat, the robot partner in R's.

    Parameters
    ----------
    landmarks : RobotLandmarks
        What the robot knows: every cluster's landmarks (the same the explanations show).
    robot_cluster : int
        The cluster the robot starts on (the explained one in parts 1 and 2).
    robot_fixed : bool
        Hold the belief on ``robot_cluster`` (part 3) instead of updating it.
    seed : int
        Seed of the robot's own random choices.
    max_steps : int
        Step limit.
    layout : MazeLayout

    Examples
    --------
    >>> from stratexplain.tasks.maze.robot import example_landmarks
    >>> game = StudyGame(example_landmarks(), robot_cluster=0, robot_fixed=False, seed=1)
    >>> out = game.step(4)
    >>> out["t"], out["state"][:2], len(out["belief"]), game.done
    (0, [2, 3], 4, False)
    """

    def __init__(
        self,
        landmarks: RobotLandmarks,
        robot_cluster: int,
        robot_fixed: bool,
        seed: int,
        max_steps: int = MAX_STEPS,
        layout: MazeLayout = LAYOUT,
    ) -> None:
        k = landmarks.k
        cluster = check_int("robot_cluster", robot_cluster, low=0, high=k - 1, what="a cluster")
        self.max_steps = check_int("max_steps", max_steps, low=1)
        self.layout = layout
        if robot_fixed:
            self.robot = MazeRobot(landmarks, fixed=cluster, seed=int(seed), layout=layout)
        else:
            prior = np.full(k, (1.0 - PRIOR_WEIGHT) / max(k - 1, 1))
            prior[cluster] = PRIOR_WEIGHT if k > 1 else 1.0
            self.robot = MazeRobot(landmarks, prior=prior, seed=int(seed), layout=layout)
        self.state = initial_state(layout)
        self.robot.reset(self.state)
        self.t = 0
        self.done = False
        self.success = False

    def step(self, human_action: int) -> dict[str, Any]:
        """Play one step: the robot acts, both move, the robot updates its belief.

        Returns
        -------
        dict
            ``t`` (the step played), ``state`` (before) and ``next_state`` (after) as vectors,
            ``human_action``, ``robot_action``, ``belief`` (after the step), ``followed`` (the
            cluster the robot played), ``success``, ``done``.
        """
        if self.done:
            raise _fail("action", human_action, "no more moves: the game is over")
        a_h = int(human_action)
        if a_h not in ACTION_NAMES:
            raise _fail("action", human_action, f"one of {sorted(ACTION_NAMES)} ({ACTION_NAMES})")
        state = self.state
        followed = int(self.robot.followed)
        a_r = int(self.robot.act(state))
        result = step(state, (a_h, a_r), max_steps=self.max_steps, layout=self.layout)
        self.robot.observe(state, a_h, result.state)
        self.state = result.state
        out = {
            "t": self.t,
            "state": state_to_vector(state).tolist(),
            "next_state": state_to_vector(result.state).tolist(),
            "human_action": a_h,
            "robot_action": a_r,
            "belief": [float(b) for b in self.robot.belief],
            "followed": followed,
            "success": bool(result.success),
            "done": bool(result.success or result.truncated),
        }
        self.t += 1
        self.done = out["done"]
        self.success = out["success"]
        return out

    def replay(self, recorded: Sequence[Mapping[str, Any]]) -> None:
        """Play the recorded steps again (after a reload or a restart), checking each one.

        Raises
        ------
        ValueError
            When a recorded step does not follow from the ones before (the robot would have
            moved otherwise): the records and the robot disagree.
        """
        for row in recorded:
            if int(row["t"]) != self.t:
                raise _fail("recorded", f"step t={row['t']}", f"step t={self.t} next")
            out = self.step(int(row["human_action"]))
            if out["robot_action"] != int(row["robot_action"]) or out["next_state"] != list(
                row["next_state"]
            ):
                raise _fail(
                    "recorded",
                    f"step t={row['t']}: robot {row['robot_action']} to {row['next_state']}",
                    f"what the robot plays now: {out['robot_action']} to {out['next_state']}",
                )

    def view(self) -> dict[str, Any]:
        """What the page draws now: the state vector, the doors, the step, whether it is over."""
        return {
            "t": self.t,
            "state": state_to_vector(self.state).tolist(),
            "doors_open": [bool(d) for d in doors_open(self.state, self.layout)],
            "done": self.done,
            "success": self.success,
            "max_steps": self.max_steps,
        }


class _Player:
    """A simulated participant's seat, on state vectors."""

    def __init__(self, human: SimulatedHuman, layout: MazeLayout) -> None:
        self.human = human
        self.layout = layout

    def act(self, state: Sequence[int], t: int) -> int:
        s = state_from_vector(np.asarray(state), t=t, layout=self.layout)
        return int(self.human.act(s))

    def observe(
        self, state: Sequence[int], robot_action: int, next_state: Sequence[int], t: int
    ) -> None:
        s = state_from_vector(np.asarray(state), t=t, layout=self.layout)
        n = state_from_vector(np.asarray(next_state), t=t + 1, layout=self.layout)
        self.human.observe(s, int(robot_action), n)


def simulated_player(
    landmarks: RobotLandmarks, explained: int, kind: str, seed: int, layout: MazeLayout = LAYOUT
) -> _Player:
    """A simulated participant for one game.

    Parameters
    ----------
    landmarks : RobotLandmarks
        The landmarks the explanations show (every cluster's).
    explained : int
        The cluster explained before the game (-1 when none was: part 3, or no explanation).
    kind : str
        A kind of :data:`~stratexplain.tasks.maze.people.PERSON_KINDS`; with ``explained`` -1
        a ``follower`` plays as ``random`` (it was told nothing) and part 3 is ``adaptive``.
    seed : int
    """
    if explained < 0 and kind not in ("random", ADAPTIVE):
        kind = "random"
    human = SimulatedHuman(
        kind, landmarks.states, max(int(explained), 0), np.random.default_rng(int(seed)),
        layout=layout,
    )  # fmt: skip
    return _Player(human, layout)
