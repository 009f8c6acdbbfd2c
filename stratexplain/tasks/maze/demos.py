"""Human-like demonstrations of the maze's four strategies.

Paper: Sec. VI-A.
Guide: docs/findings.md.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.data import TrajectoryDataset, resampled_latents
from stratexplain.tasks.maze.game import (
    AGENTS,
    LAYOUT,
    STATE_COLUMNS,
    MazeLayout,
    doors_open,
    initial_state,
    state_to_vector,
    step,
)
from stratexplain.tasks.maze.people import PersonModel, PersonSeat, human_exits
from stratexplain.tasks.maze.planner import Strategy, cached_plan, stage

__all__ = [
    "POSITION_COLUMNS",
    "Demonstrator",
    "Game",
    "demonstrations",
    "length_spread",
    "play_game",
]

POSITION_COLUMNS: tuple[int, ...] = (0, 1, 3, 4)
"""The state columns of the joint positions (H.row, H.col, R.row, R.col)."""


Demonstrator = PersonModel
"""The demonstrator's settings: the person model (:class:`~stratexplain.tasks.maze.people.PersonModel`),
which plays both seats of a demonstration."""


@dataclass(frozen=True)
class Game:
    """One demonstrated game.

    Attributes
    ----------
    strategy : Strategy
    states : ndarray of int, shape (T + 1, 6)
        State vectors from the start to the last state (columns :data:`STATE_COLUMNS`).
    success : bool
    exits : dict
        The exit each player chose (0: E1, 1: E2), empty if the game never got that far.
    """

    strategy: Strategy
    states: np.ndarray
    success: bool
    exits: dict[str, int]

    @property
    def length(self) -> int:
        """Number of steps T."""
        return len(self.states) - 1


def _other(agent: str) -> str:
    return "R" if agent == "H" else "H"


def play_game(
    strategy: Strategy | int | str,
    rng: np.random.Generator,
    demonstrator: Demonstrator | None = None,
    max_steps: int = 150,
    layout: MazeLayout = LAYOUT,
) -> Game:
    """Play one game of ``strategy`` with the demonstrator in both seats.

    Parameters
    ----------
    strategy : Strategy, int or str
    rng : numpy Generator
        The source of every random choice (the same generator state gives the same game).
    demonstrator : Demonstrator, optional
    max_steps : int
        Step limit; a game that reaches it unsuccessful comes back with ``success=False``.
    layout : MazeLayout

    Examples
    --------
    >>> game = play_game("HJ1-RJ2", np.random.default_rng(0))
    >>> game.success, game.states[-1][[2, 5]].tolist()
    (True, [1, 2])
    """
    strategy = Strategy.parse(strategy)
    person = demonstrator or Demonstrator()
    state = initial_state(layout)
    states = [state_to_vector(state)]
    exits: dict[str, int] = {}
    seats = {a: PersonSeat(person, layout) for a in AGENTS}
    while True:
        current = stage(strategy, state)
        if current == 2 and not exits:
            exits = human_exits(state, rng, person.exit_temperature, layout)
        plans = cached_plan(strategy, state, exits, layout)
        open_doors = doors_open(state, layout)
        actions = {
            a: seats[a].act(
                current, plans[a], state.position(a), state.position(_other(a)), open_doors, rng
            )
            for a in AGENTS
        }
        result = step(state, actions, max_steps=max_steps, layout=layout)
        state = result.state
        states.append(state_to_vector(state))
        if result.success or result.truncated:
            break
    return Game(strategy, np.array(states), bool(result.success), exits)


def _strategy_list(strategies: Iterable[Any] | None) -> list[Strategy]:
    if strategies is None:
        return list(Strategy)
    chosen = [Strategy.parse(s) for s in strategies]
    if not chosen:
        raise _fail("strategies", "an empty collection", "at least one strategy")
    if len(set(chosen)) != len(chosen):
        raise _fail("strategies", [s.short_name for s in chosen], "distinct strategies")
    return chosen


def demonstrations(
    n: int = 200,
    seed: int = 0,
    strategies: Sequence[Strategy | int | str] | None = None,
    balanced: bool = True,
    rationality: float = 3.0,
    pause_prob: float = 0.04,
    detour_prob: float = 0.3,
    max_steps: int = 150,
    n_points: int = 20,
    max_attempts: int = 50,
    demonstrator: Demonstrator | None = None,
    layout: MazeLayout = LAYOUT,
) -> TrajectoryDataset:
    """Successful human-like games of the maze's strategies, with their true strategy labels.

    Parameters
    ----------
    n : int
        Number of games (>= 1).
    seed : int
        Seed of the random generator; the same arguments give the same dataset.
    strategies : sequence of Strategy (or values, names), optional
        The strategies to demonstrate; all four by default.
    balanced : bool
        Equal numbers of games per strategy (the first ``n % len(strategies)`` strategies get one
        more); otherwise each game's strategy is drawn uniformly at random.
    rationality, pause_prob, detour_prob : float
        The demonstrator's main settings (see :class:`Demonstrator`); ignored when
        ``demonstrator`` is given.
    max_steps : int
        Step limit of a game; games that reach it are discarded and replayed.
    n_points : int
        Resampled time points of the latent strategy vectors (4 coordinates each).
    max_attempts : int
        Plays allowed per kept game before giving up with a RuntimeError.
    demonstrator : Demonstrator, optional
        Every setting of the demonstrator at once.
    layout : MazeLayout

    Returns
    -------
    TrajectoryDataset
        Agents ``("H", "R")``, state columns :data:`STATE_COLUMNS` (positions and carried jewel),
        labels the :class:`Strategy` values, latents of shape ``(n, 4 * n_points)``; extras
        ``exit_H`` (0: E1, 1: E2) and ``attempts`` (plays needed for the game); metadata with
        the settings, the strategy names and ``failures_discarded``.

    Raises
    ------
    ValueError
        ``n < 1``, an unknown strategy, or a bad demonstrator setting.

    Examples
    --------
    >>> ds = demonstrations(n=8, seed=1)
    >>> len(ds), sorted(ds.labels.tolist()), ds.latents.shape
    (8, [0, 0, 1, 1, 2, 2, 3, 3], (8, 80))
    """
    check_int("n", n, low=1, what="an integer number of games")
    check_int("max_attempts", max_attempts, low=1)
    check_int("max_steps", max_steps, low=1)
    check_int("n_points", n_points, low=2)
    chosen = _strategy_list(strategies)
    person = demonstrator or Demonstrator(
        rationality=rationality, pause_prob=pause_prob, detour_prob=detour_prob
    )
    rng = np.random.default_rng(seed)
    if balanced:
        plan_ = [chosen[i % len(chosen)] for i in range(n)]
        order = [plan_[i] for i in rng.permutation(n)]
    else:
        order = [chosen[int(i)] for i in rng.integers(len(chosen), size=n)]

    games, attempts = [], []
    for strategy in order:
        for attempt in range(1, max_attempts + 1):
            game = play_game(strategy, rng, person, max_steps=max_steps, layout=layout)
            if game.success:
                games.append(game)
                attempts.append(attempt)
                break
        else:
            raise RuntimeError(
                f"max_attempts: {max_attempts} games of strategy {strategy.short_name} in a row hit the "
                f"step limit of {max_steps}; expected a larger max_steps or a more rational demonstrator"
            )
    trajectories = [g.states for g in games]
    return TrajectoryDataset(
        trajectories=trajectories,
        latents=resampled_latents(trajectories, n_points=n_points, columns=POSITION_COLUMNS),
        agents=AGENTS,
        state_columns=STATE_COLUMNS,
        labels=np.array([int(g.strategy) for g in games]),
        extras={"exit_H": np.array([g.exits["H"] for g in games]), "attempts": np.array(attempts)},
        metadata={
            "task": "maze",
            "generator": "stratexplain.tasks.maze.demonstrations",
            "n": int(n),
            "seed": int(seed),
            "balanced": bool(balanced),
            "strategies": [s.short_name for s in chosen],
            "strategy_names": {str(int(s)): s.short_name for s in Strategy},
            "demonstrator": asdict(person),
            "max_steps": int(max_steps),
            "n_points": int(n_points),
            "latent": "time-normalised resampling of (H.row, H.col, R.row, R.col)",
            "failures_discarded": int(sum(attempts) - len(attempts)),
        },
    )


def length_spread(dataset: TrajectoryDataset) -> pd.DataFrame:
    """How much game lengths vary within each true strategy of a demonstration dataset.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Demonstrations with their true strategy labels (:func:`demonstrations`).

    Returns
    -------
    DataFrame
        One row per strategy: ``strategy`` (label), ``name`` (short name), ``n``, ``min``, ``q1``,
        ``median``, ``q3``, ``max``, ``mean`` and ``std`` of the number of steps per game.

    Examples
    --------
    >>> length_spread(demonstrations(n=8, seed=1))["name"].tolist()
    ['HJ1-RJ2', 'RJ2-HJ1', 'RJ1-HJ2', 'HJ2-RJ1']
    """
    if dataset.labels is None:
        raise _fail("dataset", "a dataset without labels", "true strategy labels")
    steps = dataset.lengths - 1
    rows = []
    for label in sorted(set(dataset.labels.tolist())):
        x = steps[dataset.labels == label]
        rows.append({
            "strategy": int(label), "name": Strategy(int(label)).short_name, "n": int(x.size),
            "min": int(x.min()), "q1": float(np.percentile(x, 25)), "median": float(np.median(x)),
            "q3": float(np.percentile(x, 75)), "max": int(x.max()), "mean": float(x.mean()),
            "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
        })  # fmt: skip
    return pd.DataFrame(rows)
