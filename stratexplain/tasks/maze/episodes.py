"""Games of the maze's robot partner with simulated people: one game, a seeded sweep, the ablation
and the study's part 3.

Paper: Sec. VI-B.
Guide: docs/robot.md.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice, check_int
from stratexplain._validation import fail as _fail
from stratexplain.partner import (
    PartnerEpisode,
    ablation_contrasts,
    ablation_summary,
    check_beta,
    steps_until_identified,
)
from stratexplain.progress import progress as progress_bar
from stratexplain.tasks.maze.baselines import ReactiveRobot
from stratexplain.tasks.maze.game import (
    LAYOUT,
    MazeLayout,
    apply_step,
    initial_state,
    state_to_vector,
)
from stratexplain.tasks.maze.people import (
    ADAPTIVE,
    PARTNER_TYPES,
    SimulatedHuman,
    check_partner,
)
from stratexplain.tasks.maze.robot import MazeRobot, RobotLandmarks

__all__ = [
    "ABLATION_ROBOTS",
    "ROBOT_TYPES",
    "ablation",
    "part3",
    "patience_sensitivity",
    "play_episode",
    "realised_cluster",
    "simulate",
]

ROBOT_TYPES: tuple[str, ...] = (
    "landmarks",
    "wrong_landmarks",
    "shuffled_landmarks",
    "eq3_first_landmark",
    "reactive",
    "no_landmarks",
)
"""Every robot of the ablation (see the module's docstring)."""

ABLATION_ROBOTS: tuple[str, ...] = ROBOT_TYPES[:5]
"""The robots the ablation plays by default: all but the ``no_landmarks`` floor."""


def _check_robot(kind: Any) -> str:
    return str(check_choice("robot", kind, ROBOT_TYPES))


def _check_shuffled(shuffled: Any) -> RobotLandmarks:
    if not isinstance(shuffled, RobotLandmarks) or shuffled.k == 0:
        raise _fail(
            "shuffled",
            type(shuffled).__name__ if not isinstance(shuffled, RobotLandmarks) else "no clusters",
            "the RobotLandmarks of shuffled-label clusters (baselines.shuffled_landmarks) for the "
            "shuffled_landmarks robot",
        )
    return shuffled


def _check_cluster(cluster: Any, landmarks: RobotLandmarks, name: str = "cluster") -> int:
    if not isinstance(landmarks, RobotLandmarks):
        raise _fail("landmarks", type(landmarks).__name__, "RobotLandmarks (see robot_landmarks)")
    if landmarks.k == 0:
        raise _fail("landmarks", "no clusters", "the landmarks of at least one strategy cluster")
    return check_int(name, cluster, low=0, high=landmarks.k - 1, what="a cluster index")


def realised_cluster(
    states: np.ndarray, landmarks: RobotLandmarks, tolerance: int = 1, layout: MazeLayout = LAYOUT
) -> int | None:
    """The cluster whose landmarks a game passed through most, in their order.

    A landmark counts as passed when, at some step after the previous passed one, both players
    were within ``tolerance`` steps (Manhattan) of their cells and carried its jewels. The cluster
    with the largest share of passed landmarks wins (ties: the smaller index); None when no
    cluster had more than half of its landmarks passed.

    Parameters
    ----------
    states : array of shape (T + 1, 6)
        The game's states.
    landmarks : RobotLandmarks
    tolerance : int
    layout : MazeLayout

    Returns
    -------
    int or None
    """
    s = np.asarray(states, dtype=np.int64)
    best, best_share = None, 0.5
    for i, arr in enumerate(landmarks.states):
        if not len(arr):
            continue
        t, passed = 0, 0
        for vec in arr:
            near = (
                (np.abs(s[t:, 0] - vec[0]) + np.abs(s[t:, 1] - vec[1]) <= tolerance)
                & (np.abs(s[t:, 3] - vec[3]) + np.abs(s[t:, 4] - vec[4]) <= tolerance)
                & (s[t:, 2] == vec[2])
                & (s[t:, 5] == vec[5])
            )
            hit = np.flatnonzero(near)
            if hit.size:
                passed += 1
                t += int(hit[0])
        share = passed / len(arr)
        if share > best_share:
            best, best_share = i, share
    return best


def _seeds(seed: int) -> tuple[int, int, int]:
    human, robot, game = np.random.SeedSequence(seed).spawn(3)
    return tuple(int(s.generate_state(1)[0]) for s in (human, robot, game))  # type: ignore[return-value]


def _play(
    robot: MazeRobot,
    human: SimulatedHuman,
    landmarks: RobotLandmarks,
    partner: str,
    seed: int,
    max_steps: int,
    layout: MazeLayout,
    info: dict[str, Any],
) -> PartnerEpisode:
    state = initial_state(layout)
    robot.reset(state)
    states, actions, beliefs, followed = [state_to_vector(state)], [], [robot.belief.copy()], []
    person_beliefs = [] if human.belief is None else [human.belief.copy()]
    while True:
        followed.append(robot.followed)
        a_r = robot.act(state)
        a_h = human.act(state)
        result = apply_step(state, a_h, a_r, max_steps, layout)  # states and moves are valid
        robot.observe(state, a_h, result.state)
        human.observe(state, a_r, result.state)
        state = result.state
        states.append(state_to_vector(state))
        actions.append((a_h, a_r))
        beliefs.append(robot.belief.copy())
        if human.belief is not None:
            person_beliefs.append(human.belief.copy())
        if result.success or result.truncated:
            break
    traj = np.array(states)
    b = np.array(beliefs).reshape(len(beliefs), robot.k)
    played = int(human.cluster)
    identified = steps_until_identified(b, played) if robot.k else None
    extra = {
        **info,
        "has_belief": bool(robot.k),
        **robot.counts,
        "adapted": human.adapted,
        "gave_up": human.gave_up,
        "person_switches": human.switched,
    }
    if person_beliefs:
        extra["person_identified_at"] = steps_until_identified(
            np.array(person_beliefs), int(info["robot_cluster"])
        )
        extra["person_beliefs"] = np.array(person_beliefs)
    return PartnerEpisode(
        partner=partner,
        explained=int(human.explained),
        played=played,
        realised=realised_cluster(traj, landmarks, robot.tolerance, layout),
        success=bool(result.success),
        steps=len(actions),
        states=traj,
        actions=np.array(actions, dtype=np.int64).reshape(-1, 2),
        beliefs=b,
        followed=np.array(followed, dtype=np.int64),
        identified_at=identified,
        seed=seed,
        info=extra,
    )


def play_episode(
    landmarks: RobotLandmarks,
    cluster: int,
    partner: str = "follower",
    seed: int = 0,
    robot: str = "landmarks",
    beta: float = 2.0,
    max_steps: int = 150,
    robot_options: dict[str, Any] | None = None,
    partner_options: dict[str, Any] | None = None,
    shuffled: RobotLandmarks | None = None,
    layout: MazeLayout = LAYOUT,
) -> PartnerEpisode:
    """Play one game of a robot with a simulated person.

    Parameters
    ----------
    landmarks : RobotLandmarks
        Every cluster's landmarks: what the person is shown, and what the ``"landmarks"`` and
        ``"wrong_landmarks"`` robots know.
    cluster : int
        The cluster explained to the person (an index into ``landmarks.states``).
    partner : str
        The kind of person, one of :data:`~stratexplain.tasks.maze.people.PARTNER_TYPES`.
    seed : int
        Seed of the game (the person's and the robot's random choices, and which wrong cluster
        the ``"wrong_landmarks"`` robot holds to): the same arguments give the same game.
    robot : str
        One of :data:`ROBOT_TYPES`.
    beta : float
        The rationality the robot's likelihood assumes (> 0).
    max_steps : int
        Step limit.
    robot_options, partner_options : dict, optional
        More settings of :class:`~stratexplain.tasks.maze.robot.MazeRobot` (of
        :class:`~stratexplain.tasks.maze.baselines.ReactiveRobot` for ``"reactive"``) and of
        :class:`~stratexplain.tasks.maze.people.SimulatedHuman`.
    shuffled : RobotLandmarks, optional
        The landmarks of the ``"shuffled_landmarks"`` robot (needed for it, and only for it).
    layout : MazeLayout

    Returns
    -------
    PartnerEpisode
        ``identified_at`` is None for the ``"no_landmarks"`` and ``"reactive"`` robots (they have
        no belief over clusters); for ``"shuffled_landmarks"`` it compares the shuffled cluster
        of highest belief with the person's cluster by index, a chance-level null; for the
        ``"wrong_landmarks"`` robot, None unless its cluster is the one played. ``info`` holds
        ``robot`` and ``robot_cluster`` (the cluster it held to, -1 if none), ``person_started``
        (the cluster the person started with), ``has_belief``, the robot's counts
        (``landmark_steps``, ``goal_steps``, ``holds``, ``pocket_waits``, ``yields``,
        ``switches``) and the person's (``adapted``, ``gave_up``, ``person_switches``).

    Examples
    --------
    >>> from stratexplain.tasks.maze.robot import example_landmarks
    >>> ep = play_episode(example_landmarks(), 0, "follower", seed=0)
    >>> ep.success, ep.played, ep.realised
    (True, 0, 0)
    """
    cluster = _check_cluster(cluster, landmarks)
    partner = check_partner(partner)
    robot = _check_robot(robot)
    beta = check_beta(beta)
    max_steps = check_int("max_steps", max_steps, low=1)
    seed = check_int("seed", seed, low=0)
    human_seed, robot_seed, game_seed = _seeds(seed)
    human = SimulatedHuman(
        partner,
        landmarks.states,
        cluster,
        np.random.default_rng(human_seed),
        layout=layout,
        **(partner_options or {}),
    )
    options = {"beta": beta, "seed": robot_seed, "layout": layout, **(robot_options or {})}
    robot_cluster = -1
    if robot == "no_landmarks":
        bot = MazeRobot(RobotLandmarks.empty(), **options)
    elif robot == "reactive":
        bot = ReactiveRobot(**options)
    elif robot == "eq3_first_landmark":
        bot = MazeRobot(landmarks, **{"belief_landmark": "first", **options})
    elif robot == "shuffled_landmarks":
        bot = MazeRobot(_check_shuffled(shuffled), **options)
    elif robot == "wrong_landmarks":
        others = [c for c in range(landmarks.k) if c not in human.planned]
        if not others:
            others = [c for c in range(landmarks.k) if c != human.cluster] or [human.cluster]
        robot_cluster = others[int(np.random.default_rng(game_seed).integers(len(others)))]
        bot = MazeRobot(landmarks, fixed=robot_cluster, **options)
    else:
        bot = MazeRobot(landmarks, **options)
    info = {"robot": robot, "robot_cluster": robot_cluster, "person_started": human.cluster}
    return _play(bot, human, landmarks, partner, seed, max_steps, layout, info)


def _game_seed(seed: int, cluster: int, partner_index: int, i: int) -> int:
    return seed * 1_000_000 + 100_000 * cluster + 10_000 * partner_index + i


def simulate(
    landmarks: RobotLandmarks,
    n_episodes: int = 200,
    clusters: Sequence[int] | None = None,
    partners: Sequence[str] = PARTNER_TYPES,
    seed: int = 0,
    robot: str = "landmarks",
    beta: float = 2.0,
    max_steps: int = 150,
    keep: bool = False,
    **options: Any,
) -> tuple[pd.DataFrame, list[PartnerEpisode]]:
    """Play ``n_episodes`` seeded games for every explained cluster and kind of person.

    Game ``i`` of cluster ``c`` and partner kind ``p`` is seeded with
    ``seed * 1_000_000 + 100_000 * c + 10_000 * p + i`` (``p`` the kind's index in
    :data:`~stratexplain.tasks.maze.people.PARTNER_TYPES`), so each game can be replayed alone with
    :func:`play_episode`.

    Parameters
    ----------
    landmarks : RobotLandmarks
    n_episodes : int
        Games per cluster and kind of person, 1..10000.
    clusters : sequence of int, optional
        The explained clusters (at most 10); all by default.
    partners : sequence of str
        The kinds of person.
    seed : int
        Seed of the sweep (>= 0).
    robot, beta, max_steps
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
        "n_episodes", n_episodes, low=1, high=10_000, what="a number of games per cluster and kind"
    )
    seed = check_int("seed", seed, low=0)
    if clusters is None:
        _check_cluster(0, landmarks)
        chosen = list(range(min(landmarks.k, 10)))
    else:
        chosen = [_check_cluster(c, landmarks, "clusters") for c in clusters]
    if not chosen or len(chosen) > 10:
        raise _fail("clusters", chosen, "1 to 10 cluster indices")
    kinds = [check_partner(p) for p in partners]
    if not kinds:
        raise _fail("partners", "an empty list", f"some of {list(PARTNER_TYPES)}")
    rows, kept = [], []
    for c in chosen:
        for p in kinds:
            for i in range(n_episodes):
                game_seed = _game_seed(seed, c, PARTNER_TYPES.index(p), i)
                start = time.perf_counter()
                ep = play_episode(
                    landmarks,
                    c,
                    p,
                    seed=game_seed,
                    robot=robot,
                    beta=beta,
                    max_steps=max_steps,
                    **options,
                )
                rows.append({**ep.to_record(), "seconds": time.perf_counter() - start})
                if keep:
                    kept.append(ep)
    return pd.DataFrame(rows), kept


def ablation(
    landmarks: RobotLandmarks,
    n_games: int = 200,
    partners: Sequence[str] = PARTNER_TYPES,
    robots: Sequence[str] = ABLATION_ROBOTS,
    seed: int = 0,
    beta: float = 2.0,
    max_steps: int = 150,
    shuffled: RobotLandmarks | None = None,
    progress: bool = False,
    **options: Any,
) -> pd.DataFrame:
    """The same seeded games with each kind of robot: do the landmarks matter?

    For every robot of ``robots`` and kind of person, ``n_games`` games; game ``i`` explains
    cluster ``i % k`` and is seeded as game ``i // k`` of that cluster in :func:`simulate`, so every
    robot meets the same people (and the ``"landmarks"`` robot's games are games of the sweep).

    Parameters
    ----------
    landmarks : RobotLandmarks
    n_games : int
        Games per robot and kind of person, 1..10000.
    partners, robots : sequence of str
        The kinds of person and of robot (:data:`ROBOT_TYPES`; by default
        :data:`ABLATION_ROBOTS`).
    seed, beta, max_steps, **options
        See :func:`simulate`.
    shuffled : RobotLandmarks, optional
        The ``"shuffled_landmarks"`` robot's landmarks (needed when it is among ``robots``).
    progress : bool
        Show a progress bar over the games (:func:`stratexplain.progress.progress`).

    Returns
    -------
    DataFrame
        One row per game: ``robot`` and the episode's record.
    """
    n_games = check_int("n_games", n_games, low=1, high=10_000, what="a number of games")
    seed = check_int("seed", seed, low=0)
    _check_cluster(0, landmarks)
    kinds = [check_partner(p) for p in partners]
    bots = [_check_robot(r) for r in robots]
    if not kinds or not bots:
        raise _fail("partners" if not kinds else "robots", "an empty list", "at least one kind")
    if "shuffled_landmarks" in bots:
        _check_shuffled(shuffled)
    k = min(landmarks.k, 10)
    games = [(bot, p, i) for bot in bots for p in kinds for i in range(n_games)]
    rows = []
    for bot, p, i in progress_bar(games, "games", unit="game", disable=not progress):
        c = i % k
        ep = play_episode(
            landmarks,
            c,
            p,
            seed=_game_seed(seed, c, PARTNER_TYPES.index(p), i // k),
            robot=bot,
            beta=beta,
            max_steps=max_steps,
            shuffled=shuffled,
            **options,
        )
        rows.append({"robot": bot, **ep.to_record()})
    return pd.DataFrame(rows)


def part3(
    landmarks: RobotLandmarks,
    n_games: int = 200,
    seed: int = 0,
    beta: float = 2.0,
    max_steps: int = 150,
    keep: bool = False,
    robot_options: dict[str, Any] | None = None,
    partner_options: dict[str, Any] | None = None,
    layout: MazeLayout = LAYOUT,
) -> tuple[pd.DataFrame, list[PartnerEpisode]]:
    """The study's part 3: the robot plays a random cluster without saying which; the person adapts.

    In game ``i`` (seed ``seed * 1_000_000 + 900_000 + i``) the robot holds to a cluster drawn at
    random (its belief is fixed on it) and the person, an
    :data:`~stratexplain.tasks.maze.people.ADAPTIVE` one, is told nothing: it infers the robot's
    cluster from the robot's moves with eq. 3 and plays the cluster of highest belief.

    Parameters
    ----------
    landmarks : RobotLandmarks
    n_games : int
        Number of games, 1..10000.
    seed, beta, max_steps, keep, robot_options, partner_options, layout
        See :func:`simulate` and :func:`play_episode`; ``beta`` is the robot's and the person's.

    Returns
    -------
    records : DataFrame
        One row per game; ``explained`` and ``robot_cluster`` are the robot's cluster, ``played``
        the cluster the person ended with, ``person_identified_at`` the step from which the
        person's belief named the robot's cluster for good.
    episodes : list of PartnerEpisode
        The games when ``keep``.
    """
    n_games = check_int("n_games", n_games, low=1, high=10_000, what="a number of games")
    seed = check_int("seed", seed, low=0)
    _check_cluster(0, landmarks)
    beta = check_beta(beta)
    max_steps = check_int("max_steps", max_steps, low=1)
    rows, kept = [], []
    for i in range(n_games):
        game = seed * 1_000_000 + 900_000 + i
        human_seed, robot_seed, game_seed = _seeds(game)
        cluster = int(np.random.default_rng(game_seed).integers(landmarks.k))
        human = SimulatedHuman(
            ADAPTIVE,
            landmarks.states,
            cluster,
            np.random.default_rng(human_seed),
            beta=beta,
            layout=layout,
            **(partner_options or {}),
        )
        human.explained = cluster  # the robot's cluster: what the person should find
        bot = MazeRobot(
            landmarks,
            beta=beta,
            fixed=cluster,
            seed=robot_seed,
            layout=layout,
            **(robot_options or {}),
        )
        info = {"robot": "part3", "robot_cluster": cluster}
        ep = _play(bot, human, landmarks, ADAPTIVE, game, max_steps, layout, info)
        rows.append(ep.to_record())
        if keep:
            kept.append(ep)
    return pd.DataFrame(rows), kept


def patience_sensitivity(
    landmarks: RobotLandmarks,
    patience: Sequence[int],
    n_games: int = 200,
    partners: Sequence[str] = PARTNER_TYPES,
    robots: Sequence[str] = ("landmarks", "reactive"),
    seed: int = 0,
    beta: float = 2.0,
    max_steps: int = 150,
    n_boot: int = 2000,
    **options: Any,
) -> pd.DataFrame:
    """The ablation's first robot against the others, replayed with people of other patience.

    The simulated people wait at their part of each landmark until the robot reaches its part,
    at most ``patience`` steps (:class:`~stratexplain.tasks.maze.people.SimulatedHuman`); a
    robot that does not know the landmarks leaves them waiting. For every value of ``patience``
    the same seeded games (:func:`ablation`) are played with people who wait that long.

    Parameters
    ----------
    landmarks : RobotLandmarks
    patience : sequence of int
        The people's patience values (steps, >= 0).
    n_games, partners, robots, seed, beta, max_steps, **options
        As for :func:`ablation` (``partner_options`` may not set ``patience``).
    n_boot : int
        Bootstrap resamples of the intervals.

    Returns
    -------
    DataFrame
        One row per patience value, robot other than ``robots[0]`` and kind of person: both
        robots' success rate and mean steps, and
        :func:`~stratexplain.partner.ablation_contrasts`' ``steps_diff``, ``steps_diff_ci``,
        ``steps_clear`` and ``success_diff``.
    """
    values = [check_int(f"patience[{i}]", p, low=0) for i, p in enumerate(patience)]
    partner_options = dict(options.pop("partner_options", None) or {})
    if "patience" in partner_options:
        raise _fail("partner_options", partner_options, "no patience (it is what varies)")
    bots = [_check_robot(r) for r in robots]
    if len(bots) < 2:
        raise _fail("robots", list(robots), "a baseline robot and at least one other")
    rows = []
    for p in values:
        games = ablation(
            landmarks,
            n_games=n_games,
            partners=partners,
            robots=bots,
            seed=seed,
            beta=beta,
            max_steps=max_steps,
            partner_options={**partner_options, "patience": p},
            **options,
        )
        cells = {
            (c["robot"], c["partner"]): c for c in ablation_summary(games, n_boot=n_boot, seed=seed)
        }
        for row in ablation_contrasts(games, bots[0], n_boot=n_boot, seed=seed):
            base, other = cells[bots[0], row["partner"]], cells[row["robot"], row["partner"]]
            rows.append({
                "patience": p,
                "robot": row["robot"],
                "partner": row["partner"],
                f"{bots[0]}_success": base["success_rate"],
                "success": other["success_rate"],
                f"{bots[0]}_steps": base["mean_steps"],
                "steps": other["mean_steps"],
                "success_diff": row["success_diff"],
                "steps_diff": row["steps_diff"],
                "steps_diff_ci": row["steps_diff_ci"],
                "steps_clear": row["steps_clear"],
            })  # fmt: skip
    return pd.DataFrame(rows)
