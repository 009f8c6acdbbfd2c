"""Social navigation in the study app: the participant steers agent 1 beside two robot unicycles.

What the study app asks of a task (as :mod:`stratexplain.tasks.maze.study` offers it): the
:func:`board` the page draws, a :class:`StudyGame` stepped by the participant's controls and
replayable from the recorded steps, :func:`landmarks_from` (here with the strategies' feedback
laws, :func:`strategy_data`), :func:`played_cluster` for the measures, :func:`game_duration`
and a :func:`simulated_player`. The robots play the cluster's feedback strategy of
:class:`~stratexplain.tasks.socialnav.partner.StrategyPolicy`, without inferring anything.

Paper: Sec. VII-B and VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.style import agent_color
from stratexplain.tasks.socialnav.game import (
    AGENTS,
    CONTROL_DIM,
    N_AGENTS,
    NOMINAL,
    STATE_DIM,
    Scenario,
)
from stratexplain.tasks.socialnav.partner import StrategyPolicy, assign_cluster, unicycle_step

__all__ = [
    "ACTION_BOUNDS",
    "GOAL_RADIUS",
    "HUMAN",
    "KEY_CONTROLS",
    "MAX_STEPS",
    "SocialNavKnowledge",
    "StudyGame",
    "board",
    "check_action",
    "game_duration",
    "landmarks_from",
    "played_cluster",
    "simulated_player",
    "strategy_data",
]

HUMAN = 0
"""The participant's agent (agent 1, from the west to the east); agents 2 and 3 are robots."""

ACTION_BOUNDS: tuple[tuple[float, float], tuple[float, float]] = (
    tuple(NOMINAL.acceleration_bounds or (-9.81, 9.81)),  # type: ignore[assignment]
    tuple(NOMINAL.turn_rate_bounds or (-math.radians(10), math.radians(10))),  # type: ignore[assignment]
)
"""The bounds of the participant's acceleration (m/s^2) and turn rate (rad/s): the game's input
bounds (:data:`~stratexplain.tasks.socialnav.game.ILQGAMES_JL`)."""

KEY_CONTROLS: dict[str, float] = {"acceleration": 1.0, "turn_rate": ACTION_BOUNDS[1][1]}
"""The control a held arrow key gives: up/down +-1 m/s^2, left/right the largest turn rate
(10 deg/s) counter-clockwise/clockwise; both within :data:`ACTION_BOUNDS`."""

MAX_STEPS = 300
"""The step limit of a study game (30 s at 10 Hz): after the strategies' horizon (9.9 s) a game goes
on until agent 1 reaches its goal, at most this long."""

GOAL_RADIUS = 1.0
"""A game is a success once the participant's agent comes within this distance (m) of its goal (the
strategies' own equilibria end 0.65-1.1 m short of it at 9.9 s, so a tighter radius would call them
all failures)."""


@dataclass(frozen=True, eq=False)
class SocialNavKnowledge:
    """What the robots and the measures know of the strategies.

    Attributes
    ----------
    policies : tuple of StrategyPolicy
        Each cluster's feedback strategy (its representative game's equilibrium).
    centers : ndarray, shape (k, d)
        The strategy clusters' centres in the latent space.
    latent : str
        The kind of latent strategy vector (``"response"``, ``"positions"``, ``"states"``).
    response_start : ndarray or None
        The common start of the ``"response"`` latent.
    states : tuple of ndarray
        Each cluster's landmark states (what the explanations show).
    kinds : tuple of tuple of str
    """

    policies: tuple[StrategyPolicy, ...]
    centers: np.ndarray
    latent: str
    response_start: np.ndarray | None
    states: tuple[np.ndarray, ...] = ()
    kinds: tuple[tuple[str, ...], ...] = ()

    @property
    def k(self) -> int:
        """Number of strategy clusters."""
        return len(self.policies)

    @property
    def length(self) -> int:
        """Number of states of a game (the horizon + 1)."""
        return int(self.policies[0].xs.shape[0])


def strategy_data(dataset: Any, explanations: Any) -> dict[str, Any]:
    """The strategies' feedback laws and cluster centres as JSON-ready lists (stored by the app).

    Parameters
    ----------
    dataset : TrajectoryDataset
        The solved games the explanations were made from.
    explanations : StrategyExplanations
        Their explanations (``clusters``).
    """
    from stratexplain.tasks.socialnav.partner import cluster_policies

    clusters = explanations.clusters
    policies = cluster_policies(dataset, clusters)
    start = dataset.metadata.get("response_start")
    return {
        "latent": str(dataset.metadata.get("latent", "positions")),
        "response_start": None if start is None else [float(v) for v in start],
        "centers": np.asarray(clusters.centers, dtype=float).tolist(),
        "policies": [
            {
                "cluster": p.cluster,
                "game": p.game,
                "xs": p.xs.tolist(),
                "us": p.us.tolist(),
                "P": p.P.tolist(),
                "alpha": p.alpha.tolist(),
            }  # fmt: skip
            for p in policies
        ],
    }


def landmarks_from(
    states: Sequence[Any],
    kinds: Sequence[Sequence[str]] = (),
    data: Mapping[str, Any] | None = None,
) -> SocialNavKnowledge:
    """The robots' and the measures' knowledge from the recorded explanations.

    Parameters
    ----------
    states : list of list of state vectors
        Each cluster's landmark states.
    kinds : list of list of str
    data : dict
        :func:`strategy_data` as recorded (required: the robots play its feedback laws).
    """
    if data is None:
        raise _fail("data", None, "the strategies' feedback laws (strategy_data) of the study")
    policies = tuple(
        StrategyPolicy(
            cluster=int(p["cluster"]),
            game=int(p["game"]),
            xs=np.asarray(p["xs"], dtype=float),
            us=np.asarray(p["us"], dtype=float),
            P=np.asarray(p["P"], dtype=float),
            alpha=np.asarray(p["alpha"], dtype=float),
        )  # fmt: skip
        for p in data["policies"]
    )
    start = data.get("response_start")
    return SocialNavKnowledge(
        policies=policies,
        centers=np.asarray(data["centers"], dtype=float),
        latent=str(data.get("latent", "positions")),
        response_start=None if start is None else np.asarray(start, dtype=float),
        states=tuple(np.asarray(s, dtype=float).reshape(-1, N_AGENTS * STATE_DIM) for s in states),
        kinds=tuple(tuple(k) for k in kinds),
    )


def board(scenario: Scenario = NOMINAL) -> dict[str, Any]:
    """What the page needs to draw the game as :func:`~stratexplain.tasks.socialnav.draw.draw_state`
    does: the goals, each agent's colour, the plane's extent, the controls of the keys.

    Examples
    --------
    >>> b = board()
    >>> b["goals"][0], b["colors"]["1"], b["dt"], b["steps"]
    ([3.0, 0.0], '#1F3A93', 0.1, 99)
    """
    return {
        "task": "socialnav",
        "agents": list(AGENTS),
        "human": HUMAN,
        "goals": [list(map(float, g)) for g in scenario.goal_array],
        "extent": [-4.0, 4.0, -4.0, 4.0],
        "dt": float(scenario.dt),
        "steps": int(scenario.steps),
        "goal_radius": GOAL_RADIUS,
        "bounds": [list(b) for b in ACTION_BOUNDS],
        "keys": dict(KEY_CONTROLS),
        "colors": {a: agent_color(a) for a in AGENTS},
    }


def check_action(action: Any) -> tuple[float, float]:
    """The participant's control ``[acceleration, turn_rate]``, checked against the bounds.

    Raises
    ------
    ValueError
        Naming the value and the bounds when it is not two finite numbers within them.

    Examples
    --------
    >>> check_action([1.0, -0.1])
    (1.0, -0.1)
    >>> check_action([20, 0])
    Traceback (most recent call last):
    ...
    ValueError: action: got [20, 0]; expected [acceleration, turn_rate] with acceleration in [-9.81, 9.81] m/s^2 and turn_rate in [-0.1745, 0.1745] rad/s
    """
    (a_lo, a_hi), (w_lo, w_hi) = ACTION_BOUNDS
    expected = (
        f"[acceleration, turn_rate] with acceleration in [{a_lo:g}, {a_hi:g}] m/s^2 and "
        f"turn_rate in [{w_lo:.4f}, {w_hi:.4f}] rad/s"
    )
    ok = (
        isinstance(action, list | tuple)
        and len(action) == CONTROL_DIM
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in action)
    )
    if not ok or not all(math.isfinite(float(v)) for v in action):
        raise _fail("action", action, expected)
    a, w = float(action[0]), float(action[1])
    tol = 1e-9
    if not (a_lo - tol <= a <= a_hi + tol and w_lo - tol <= w <= w_hi + tol):
        raise _fail("action", action, expected)
    return a, w


def clip_action(u: Sequence[float]) -> list[float]:
    """A control clipped to :data:`ACTION_BOUNDS`."""
    return [float(np.clip(u[i], *ACTION_BOUNDS[i])) for i in range(CONTROL_DIM)]


class StudyGame:
    """One study game: the participant's controls for agent 1, the robots' feedback strategy.

    Parameters
    ----------
    knowledge : SocialNavKnowledge
        Every cluster's feedback strategy.
    robot_cluster : int
        The cluster whose feedback strategy the robots play (in every part: the robots of social
        navigation do not infer the participant's strategy, paper Sec. VII-B).
    robot_fixed : bool
        Unused here (the robots never change strategy); kept for the app's one interface.
    seed : int
        Unused (the robots and the dynamics are deterministic); recorded with the game.
    scenario : Scenario
        The game (start, time step, RK4 substeps).
    feedforward : bool
        Add the feedforward term ``-alpha`` to the robots' controls (default False: the
        equilibrium strategy itself, as :func:`~stratexplain.tasks.socialnav.partner.play_navigation`
        plays it).

    The game starts from the scenario's nominal start and runs at least the strategy's horizon
    (99 controls, 9.9 s at 10 Hz: the whole game the strategies are made for, which the cluster
    assignment reads); it ends at the first step from then on at which agent 1 has come within
    :data:`GOAL_RADIUS` of its goal (a success), or at ``max_steps``. After the horizon the
    robots, whose strategy has ended, brake to a stop.
    """

    def __init__(
        self,
        knowledge: SocialNavKnowledge,
        robot_cluster: int,
        robot_fixed: bool = False,
        seed: int = 0,
        scenario: Scenario = NOMINAL,
        feedforward: bool = False,
        max_steps: int = MAX_STEPS,
    ) -> None:
        cluster = check_int(
            "robot_cluster", robot_cluster, low=0, high=knowledge.k - 1, what="a cluster"
        )
        self.knowledge = knowledge
        self.policy = knowledge.policies[cluster]
        self.cluster = cluster
        self.scenario = scenario
        self.feedforward = bool(feedforward)
        self.horizon = self.policy.horizon
        self.max_steps = check_int("max_steps", max_steps, low=self.horizon)
        self.goal = np.asarray(scenario.goal_array[HUMAN], dtype=float)
        self.state = np.asarray(scenario.x0, dtype=float).copy()
        self.t = 0
        self.done = False
        self.success = False
        self.reached_at: int | None = None
        self._mine = slice(CONTROL_DIM * HUMAN, CONTROL_DIM * (HUMAN + 1))
        self._robots = [
            i for i in range(N_AGENTS * CONTROL_DIM) if not self._mine.start <= i < self._mine.stop
        ]

    def robot_controls(self, state: np.ndarray) -> np.ndarray:
        """The robots' controls at ``state`` (all six; the participant's two are overwritten):
        the strategy's feedback law within its horizon, then braking (``-2 v``, no turn)."""
        if self.t < self.horizon:
            return self.policy.controls(state, self.t, feedforward=self.feedforward)
        v = np.asarray(state, dtype=float).reshape(N_AGENTS, STATE_DIM)[:, 2]
        u = np.zeros(N_AGENTS * CONTROL_DIM)
        u[0::CONTROL_DIM] = np.clip(-2.0 * v, *ACTION_BOUNDS[0])
        return u

    def step(self, human_action: Sequence[float]) -> dict[str, Any]:
        """Play one tick: the robots' feedback controls and the participant's, then RK4.

        Returns
        -------
        dict
            ``t``, ``state``, ``next_state`` (12-vectors), ``human_action`` (2), ``robot_action``
            (4: agent 2's then agent 3's), ``belief`` (empty: the robots infer nothing),
            ``followed`` (the robots' cluster), ``success``, ``done``.
        """
        if self.done:
            raise _fail("action", human_action, "no more moves: the game is over")
        a, w = check_action(list(human_action))
        state = self.state
        u = self.robot_controls(state)
        u[self._mine] = (a, w)
        nxt = unicycle_step(state, u, self.scenario.dt, self.scenario.rk4_substeps)
        self.state = nxt
        pos = nxt.reshape(N_AGENTS, STATE_DIM)[HUMAN, :2]
        if self.reached_at is None and float(np.linalg.norm(pos - self.goal)) <= GOAL_RADIUS:
            self.reached_at = self.t
        out = {
            "t": self.t,
            "state": [float(v) for v in state],
            "next_state": [float(v) for v in nxt],
            "human_action": [a, w],
            "robot_action": [float(u[i]) for i in self._robots],
            "belief": [],
            "followed": self.cluster,
            "success": self.reached_at is not None,
            "done": self.t + 1 >= self.max_steps
            or (self.t + 1 >= self.horizon and self.reached_at is not None),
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
            When a recorded step does not follow from the ones before.
        """
        for row in recorded:
            if int(row["t"]) != self.t:
                raise _fail("recorded", f"step t={row['t']}", f"step t={self.t} next")
            out = self.step(row["human_control"])
            if not np.allclose(out["next_state"], row["next_state"], rtol=0, atol=1e-9):
                raise _fail(
                    "recorded", f"step t={row['t']} to {row['next_state']}",
                    f"what the dynamics and the robots give now: {out['next_state']}",
                )  # fmt: skip

    def view(self) -> dict[str, Any]:
        """What the page draws now: the joint state, the step, whether it is over."""
        return {
            "t": self.t,
            "state": [float(v) for v in self.state],
            "done": self.done,
            "success": self.success,
            "max_steps": self.max_steps,
            "time": round(self.t * float(self.scenario.dt), 3),
        }


def _trajectory(steps: Sequence[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    xs = np.array([steps[0]["state"], *(s["next_state"] for s in steps)], dtype=float)
    us = np.zeros((len(steps), N_AGENTS * CONTROL_DIM))
    mine = slice(CONTROL_DIM * HUMAN, CONTROL_DIM * (HUMAN + 1))
    robots = [i for i in range(N_AGENTS * CONTROL_DIM) if not mine.start <= i < mine.stop]
    for t, s in enumerate(steps):
        us[t, mine] = s["human_control"]
        us[t, robots] = s["robot_control"]
    return xs, us


class _Stand:
    """The few attributes of a dataset and its clusters that the cluster assignment reads."""

    def __init__(self, knowledge: SocialNavKnowledge) -> None:
        self.trajectories = (knowledge.policies[0].xs,)
        self.metadata: dict[str, Any] = {"latent": knowledge.latent}
        if knowledge.response_start is not None:
            self.metadata["response_start"] = knowledge.response_start
        self.centers = knowledge.centers


def played_cluster(
    states: Sequence[Sequence[float]],
    landmarks: SocialNavKnowledge,
    steps: Sequence[Mapping[str, Any]] | None = None,
) -> int | None:
    """The strategy cluster the participant's agent played: the nearest cluster centre to its part
    of the game's latent (:func:`~stratexplain.tasks.socialnav.partner.assign_cluster`, as the
    paper decides adherence in social navigation). None for a game shorter than the horizon.

    Parameters
    ----------
    states : array of shape (T + 1, 12)
        The game's states, the first one included (the first ``horizon + 1`` are read).
    landmarks : SocialNavKnowledge
    steps : list of dict
        The recorded steps (their controls and the robots' cluster: the ``"response"`` latent
        reads the game as a feedback strategy with the robots' gains).
    """
    length = landmarks.length
    xs = np.asarray(states, dtype=float)
    if steps is None or len(xs) < length:
        return None
    # The strategies' whole game: the first horizon of a game that went on to reach the goal.
    xs = xs[:length]
    _, us = _trajectory(steps[: length - 1])
    followed = int(steps[0]["followed"])
    stand = _Stand(landmarks)
    cluster, _ = assign_cluster(
        xs, stand, stand, agent=HUMAN, controls=us, gains=landmarks.policies[followed].P
    )  # type: ignore[arg-type]
    return int(cluster)


def game_duration(steps: Sequence[Mapping[str, Any]], scenario: Scenario = NOMINAL) -> float:
    """Game time (s) until agent 1 first came within :data:`GOAL_RADIUS` of its goal; NaN if never.

    The game runs at the game's fixed 10 Hz, so its own clock (not the wall clock of the
    requests) measures how long the team took.
    """
    goal = np.asarray(scenario.goal_array[HUMAN], dtype=float)
    for s in steps:
        pos = np.asarray(s["next_state"], dtype=float).reshape(N_AGENTS, STATE_DIM)[HUMAN, :2]
        if float(np.linalg.norm(pos - goal)) <= GOAL_RADIUS:
            return (int(s["t"]) + 1) * float(scenario.dt)
    return float("nan")


class _Player:
    """A simulated participant: a noisy follower of one cluster's feedback law for agent 1."""

    def __init__(
        self,
        knowledge: SocialNavKnowledge,
        cluster: int,
        noise: float,
        hurry: float,
        rng: np.random.Generator,
    ) -> None:
        self.policy = knowledge.policies[cluster]
        self.cluster = cluster
        self.noise = float(noise)
        self.hurry = float(hurry)
        self.rng = rng

    def act(self, state: Sequence[float], t: int) -> list[float]:
        if int(t) >= self.policy.horizon:
            return self._to_goal(np.asarray(state, dtype=float))
        u = self.policy.controls(np.asarray(state, dtype=float), int(t))
        mine = u[CONTROL_DIM * HUMAN : CONTROL_DIM * (HUMAN + 1)] + np.array([self.hurry, 0.0])
        noisy = mine + self.rng.normal(0.0, self.noise, size=CONTROL_DIM) * np.array([1.0, 0.1])
        return clip_action(noisy)

    def _to_goal(self, state: np.ndarray) -> list[float]:
        """After the strategy's horizon: head for the goal at up to 1 m/s."""
        px, py, v, psi = state.reshape(N_AGENTS, STATE_DIM)[HUMAN]
        gx, gy = NOMINAL.goal_array[HUMAN]
        bearing = math.atan2(gy - py, gx - px)
        error = (bearing - psi + math.pi) % (2 * math.pi) - math.pi
        # Slow down while facing away: the turn rate is bounded to 10 deg/s.
        # (a turning circle of v / 0.175 rad/s), and near the goal.
        speed = min(1.0, 0.1 + 0.3 * math.hypot(gx - px, gy - py)) * max(0.0, math.cos(error)) ** 4
        return clip_action([2.0 * (speed - v), 2.0 * error])

    def observe(self, *_args: Any) -> None:
        """The follower does not learn from the robots."""


def simulated_player(
    landmarks: SocialNavKnowledge,
    explained: int,
    kind: str,
    seed: int,
    noise: float = 0.3,
    hurry: float | None = None,
) -> _Player:
    """A simulated participant for one game: it follows a cluster's feedback law with noise, and
    after the law's horizon heads straight for its goal.

    The person also pushes a little harder than the law (``hurry``, added to its acceleration):
    the strategies' equilibria end 0.65-1.1 m short of the goals at 9.9 s, and a person wants to
    get there; a few tenths of a m/s^2 bring it within :data:`GOAL_RADIUS` while the feedback law
    keeps it on the strategy's path (a follower is still assigned to its cluster).

    Parameters
    ----------
    landmarks : SocialNavKnowledge
    explained : int
        The cluster explained before the game (-1 when none was).
    kind : str
        ``follower`` plays the explained cluster's law; ``random`` (or any kind without an
        explanation, e.g. part 3's ``adaptive``) a cluster drawn at random.
    seed : int
    noise : float
        Standard deviation of the acceleration noise (m/s^2; a tenth of it on the turn rate).
    hurry : float, optional
        The extra acceleration (m/s^2); default drawn uniformly in [0.1, 0.3] from ``seed``.
    """
    rng = np.random.default_rng(int(seed))
    hurry = float(rng.uniform(0.1, 0.3)) if hurry is None else float(hurry)
    if kind == "follower" and explained >= 0:
        cluster = int(explained)
    else:
        cluster = int(rng.integers(landmarks.k))
    return _Player(landmarks, cluster, noise, hurry, rng)
