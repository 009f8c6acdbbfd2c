"""Games of the maze's robot partner with simulated people, one at a time or as a seeded sweep.

:func:`play_episode` plays one game of :class:`~stratexplain.tasks.maze.robot.MazeRobot` with a
:class:`~stratexplain.tasks.maze.people.SimulatedHuman` and returns a
:class:`~stratexplain.partner.PartnerEpisode`; :func:`simulate` plays every explained strategy with
every kind of person, each game seeded so it can be replayed alone. Their records are summarised by
:func:`stratexplain.partner.summarize_episodes` and :func:`stratexplain.partner.partner_metrics`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.partner import PartnerEpisode, check_beta, steps_until_identified
from stratexplain.tasks.maze.game import LAYOUT, MazeLayout, initial_state, state_to_vector, step
from stratexplain.tasks.maze.people import PARTNER_TYPES, SimulatedHuman, check_partner
from stratexplain.tasks.maze.planner import Strategy, strategy_of
from stratexplain.tasks.maze.robot import MazeRobot, RobotLandmarks

__all__ = ["play_episode", "simulate"]


def play_episode(
    landmarks: RobotLandmarks,
    strategy: Strategy | int | str,
    partner: str = "follower",
    seed: int = 0,
    beta: float = 2.0,
    max_steps: int = 150,
    robot_options: dict[str, Any] | None = None,
    partner_options: dict[str, Any] | None = None,
    layout: MazeLayout = LAYOUT,
) -> PartnerEpisode:
    """Play one game of the robot partner with a simulated person.

    Parameters
    ----------
    landmarks : RobotLandmarks
    strategy : Strategy, int or str
        The strategy explained to the person.
    partner : str
        The kind of person, one of :data:`~stratexplain.tasks.maze.people.PARTNER_TYPES`.
    seed : int
        Seed of the game (the person's and the robot's random choices): the same arguments give
        the same game.
    beta : float
        The rationality the robot's likelihood assumes (> 0).
    max_steps : int
        Step limit.
    robot_options, partner_options : dict, optional
        More settings of :class:`~stratexplain.tasks.maze.robot.MazeRobot` and of
        :class:`~stratexplain.tasks.maze.people.SimulatedHuman` (``person``, a
        :class:`~stratexplain.tasks.maze.people.PersonModel`; ``switch_window``; ``long_pauses``).
    layout : MazeLayout

    Returns
    -------
    PartnerEpisode
        With ``info``: the robot's counts (``planner_steps``, ``landmark_steps``, ``yields``,
        ``pocket_waits``, ``switches``) and the person's ``adapted`` (times it went along with a
        strategy the game had become).

    Examples
    --------
    >>> from stratexplain.tasks.maze.robot import planner_landmarks
    >>> ep = play_episode(planner_landmarks(), "HJ1-RJ2", "follower", seed=0)
    >>> ep.success, ep.realised
    (True, 0)
    """
    strategy = Strategy.parse(strategy)
    partner = check_partner(partner)
    beta = check_beta(beta)
    max_steps = check_int("max_steps", max_steps, low=1)
    seed = check_int("seed", seed, low=0)
    seq = np.random.SeedSequence(seed)
    human_seed, robot_seed = (int(s.generate_state(1)[0]) for s in seq.spawn(2))
    human = SimulatedHuman(
        partner,
        strategy,
        np.random.default_rng(human_seed),
        layout=layout,
        **(partner_options or {}),
    )
    robot = MazeRobot(landmarks, beta=beta, seed=robot_seed, layout=layout, **(robot_options or {}))
    state = initial_state(layout)
    robot.reset(state)
    states, actions, beliefs, followed = [state_to_vector(state)], [], [robot.belief.copy()], []
    success = False
    while True:
        followed.append(robot.followed)
        a_r = robot.act(state)
        a_h = human.act(state)
        result = step(state, (a_h, a_r), max_steps=max_steps, layout=layout)
        robot.observe(state, a_h, result.state)
        state = result.state
        states.append(state_to_vector(state))
        actions.append((a_h, a_r))
        beliefs.append(robot.belief.copy())
        if result.success or result.truncated:
            success = result.success
            break
    traj = np.array(states)
    realised = strategy_of(traj)
    played = int(human.strategy)
    b = np.array(beliefs)
    return PartnerEpisode(
        partner=partner,
        explained=int(strategy),
        played=played,
        realised=None if realised is None else int(realised),
        success=bool(success),
        steps=len(actions),
        states=traj,
        actions=np.array(actions, dtype=np.int64).reshape(-1, 2),
        beliefs=b,
        followed=np.array(followed, dtype=np.int64),
        identified_at=steps_until_identified(b, played),
        seed=seed,
        info={**robot.counts, "adapted": human.adapted},
    )


def simulate(
    landmarks: RobotLandmarks,
    n_episodes: int = 200,
    strategies: Sequence[Strategy | int | str] | None = None,
    partners: Sequence[str] = PARTNER_TYPES,
    seed: int = 0,
    beta: float = 2.0,
    max_steps: int = 150,
    keep: bool = False,
    **options: Any,
) -> tuple[pd.DataFrame, list[PartnerEpisode]]:
    """Play ``n_episodes`` seeded games for every strategy and kind of person.

    Episode ``i`` of strategy ``s`` and partner kind ``p`` is seeded with
    ``seed * 1_000_000 + 100_000 * s + 10_000 * p + i`` (``p`` the kind's index in
    :data:`~stratexplain.tasks.maze.people.PARTNER_TYPES`), so each game can be replayed alone with
    :func:`play_episode`.

    Parameters
    ----------
    landmarks : RobotLandmarks
    n_episodes : int
        Games per strategy and kind of person, 1..10000.
    strategies : sequence of Strategy (or values, names), optional
        The explained strategies; all four by default.
    partners : sequence of str
        The kinds of person.
    seed : int
        Seed of the sweep (>= 0).
    beta, max_steps
        See :func:`play_episode`.
    keep : bool
        Return the episodes themselves too.
    **options
        ``robot_options``, ``partner_options``, ``layout`` of :func:`play_episode`.

    Returns
    -------
    records : DataFrame
        One row per game (:meth:`PartnerEpisode.to_record`) plus ``seconds`` (wall time of the game).
    episodes : list of PartnerEpisode
        The games themselves when ``keep`` (otherwise empty).
    """
    n_episodes = check_int(
        "n_episodes", n_episodes, low=1, high=10_000, what="a number of games per strategy and kind"
    )
    seed = check_int("seed", seed, low=0)
    chosen = (
        list(Strategy)
        if strategies is None
        else [Strategy.parse(s, "strategies") for s in strategies]
    )
    kinds = [check_partner(p) for p in partners]
    if not kinds:
        raise _fail("partners", "an empty list", f"some of {list(PARTNER_TYPES)}")
    rows, kept = [], []
    for s in chosen:
        for p in kinds:
            for i in range(n_episodes):
                episode_seed = (
                    seed * 1_000_000 + 100_000 * int(s) + 10_000 * PARTNER_TYPES.index(p) + i
                )
                start = time.perf_counter()
                ep = play_episode(
                    landmarks, s, p, seed=episode_seed, beta=beta, max_steps=max_steps, **options
                )
                rows.append({**ep.to_record(), "seconds": time.perf_counter() - start})
                if keep:
                    kept.append(ep)
    return pd.DataFrame(rows), kept
