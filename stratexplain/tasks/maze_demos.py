"""Human-like demonstrations of the maze's four strategies.

Co-GAIL's dataset of people playing the maze is not available, so we make our own with a noisy,
strategy-conditioned demonstrator that plays both players. Each player follows the subgoals of
:func:`~stratexplain.tasks.maze_planner.plan` the way people do rather than the way a planner does:

- moves are Boltzmann-rational: the probability of a move grows as ``exp(rationality * -d)``, with
  ``d`` the number of steps from the cell it leads to to the player's current target, so good moves
  are likely and detours by a step or two happen;
- players sometimes pause for a few steps;
- on taking up a new subgoal, a player sometimes wanders to a nearby cell first (a detour);
- a player waiting (on a button, in front of a door, on an exit) mostly stays, but sometimes steps
  off and comes back;
- once both jewels are carried, the player closer to an exit picks one, usually the nearer, with
  some randomness; the partner takes the other.

Only successful games are kept: a game that hits the step limit is discarded and replayed (the
count of discarded games is kept in the dataset's metadata). The latent strategy vector of a game
is a time-normalised resampling of the joint positions (:func:`stratexplain.data.resampled_latents`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from stratexplain._validation import fail as _fail
from stratexplain.data import TrajectoryDataset, resampled_latents
from stratexplain.tasks.maze_game import (
    AGENTS,
    LAYOUT,
    STATE_COLUMNS,
    Cell,
    MazeLayout,
    MazeState,
    doors_open,
    initial_state,
    state_to_vector,
    step,
)
from stratexplain.tasks.maze_planner import (
    UNREACHABLE,
    Strategy,
    available_moves,
    distance_field,
    plan,
    stage,
)

__all__ = ["POSITION_COLUMNS", "Demonstrator", "Game", "demonstrations", "human_exits", "play_game"]

POSITION_COLUMNS: tuple[int, ...] = (0, 1, 3, 4)
"""The state columns of the joint positions (H.row, H.col, R.row, R.col)."""


@dataclass(frozen=True)
class Demonstrator:
    """How a simulated person plays.

    Parameters
    ----------
    rationality : float
        Inverse temperature of the Boltzmann-rational moves (per step of distance); large values
        play like the planner, small ones wander.
    pause_prob : float
        Chance per step that a moving player stops for a while.
    max_pause : int
        Longest pause, in steps (a pause lasts 1..max_pause steps, uniformly).
    detour_prob : float
        Chance, on taking up a new subgoal, of first wandering to a random cell nearby.
    detour_radius : int
        How far (Manhattan distance) a detour reaches.
    slip_prob : float
        Chance per step that a waiting player steps off its cell.
    exit_temperature : float
        Softness of the exit choice: the nearer exit is chosen with probability
        ``1 / (1 + exp(-(d_far - d_near) / exit_temperature))``.
    """

    rationality: float = 3.0
    pause_prob: float = 0.04
    max_pause: int = 4
    detour_prob: float = 0.3
    detour_radius: int = 3
    slip_prob: float = 0.03
    exit_temperature: float = 1.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rationality) and self.rationality > 0):
            raise _fail("rationality", self.rationality, "a positive finite number")
        for name in ("pause_prob", "detour_prob", "slip_prob"):
            value = getattr(self, name)
            if not 0.0 <= value < 1.0:
                raise _fail(name, value, "a probability in [0, 1)")
        for name in ("max_pause", "detour_radius"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise _fail(name, value, "an integer >= 1")
        if not (math.isfinite(self.exit_temperature) and self.exit_temperature > 0):
            raise _fail("exit_temperature", self.exit_temperature, "a positive finite number")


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


def human_exits(
    state: MazeState,
    rng: np.random.Generator,
    temperature: float = 1.5,
    layout: MazeLayout = LAYOUT,
) -> dict[str, int]:
    """Each player's exit (0: E1, 1: E2), chosen as people would.

    The player closer to an exit chooses first: the nearer exit with probability
    ``1 / (1 + exp(-(d_far - d_near) / temperature))``; its partner takes the other exit.
    """
    dist = {
        a: [
            distance_field(layout.exits[e], None, None, layout).get(state.position(a), UNREACHABLE)
            for e in (0, 1)
        ]
        for a in AGENTS
    }
    first = min(AGENTS, key=lambda a: min(dist[a]))
    d_e1, d_e2 = dist[first]
    p_e1 = 1.0 / (1.0 + math.exp(max(min((d_e1 - d_e2) / temperature, 50.0), -50.0)))
    choice = 0 if rng.random() < p_e1 else 1
    other = "R" if first == "H" else "H"
    return {first: choice, other: 1 - choice}


def _boltzmann(
    moves: list[tuple[int, Cell]],
    target: Cell,
    open_doors: tuple[bool, bool],
    partner: Cell,
    rationality: float,
    rng: np.random.Generator,
    layout: MazeLayout,
) -> int:
    field = distance_field(target, open_doors, partner, layout)
    if all(cell not in field for _, cell in moves):
        field = distance_field(target, open_doors, None, layout)
    dist = np.array([field.get(cell, UNREACHABLE) for _, cell in moves], dtype=float)
    logits = -rationality * (dist - dist.min())
    p = np.exp(logits)
    p /= p.sum()
    return moves[int(rng.choice(len(moves), p=p))][0]


def _detour_cell(
    here: Cell, partner: Cell, radius: int, rng: np.random.Generator, layout: MazeLayout
) -> Cell | None:
    avoid = set().union(*layout.pockets) | {partner, here}
    reach = distance_field(here, None, None, layout)
    options = sorted(c for c, d in reach.items() if d <= radius and c not in avoid)
    return options[int(rng.integers(len(options)))] if options else None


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
    memory = {a: {"key": None, "pause": 0, "detour": None, "detour_steps": 0} for a in AGENTS}
    success = False
    while True:
        current = stage(strategy, state)
        if current == 2 and not exits:
            exits = human_exits(state, rng, person.exit_temperature, layout)
        plans = plan(strategy, state, exits=exits or None, layout=layout)
        open_doors = doors_open(state, layout)
        actions = {}
        for agent in AGENTS:
            p, mem = plans[agent], memory[agent]
            here = state.position(agent)
            partner = state.position("R" if agent == "H" else "H")
            moves = available_moves(here, partner, open_doors, layout)
            key = (current, p.subgoal.name)
            if mem["key"] != key:
                mem["key"], mem["detour"] = key, None
                if not p.reached and rng.random() < person.detour_prob:
                    mem["detour"] = _detour_cell(here, partner, person.detour_radius, rng, layout)
                    mem["detour_steps"] = 0
            if mem["detour"] is not None and (
                mem["detour"] == here or mem["detour_steps"] > 3 * person.detour_radius
            ):
                mem["detour"] = None
            if mem["pause"] > 0:
                mem["pause"] -= 1
                actions[agent] = 0
            elif mem["detour"] is None and (p.reached or p.waiting):
                # Waiting on a button, an exit or in front of a door: mostly stand still.
                if rng.random() < person.slip_prob and len(moves) > 1:
                    actions[agent] = moves[1 + int(rng.integers(len(moves) - 1))][0]
                else:
                    actions[agent] = 0
            elif rng.random() < person.pause_prob:
                mem["pause"] = int(rng.integers(person.max_pause))
                actions[agent] = 0
            else:
                target = mem["detour"] if mem["detour"] is not None else p.path[-1]
                if mem["detour"] is not None:
                    mem["detour_steps"] += 1
                actions[agent] = _boltzmann(
                    moves, target, open_doors, partner, person.rationality, rng, layout
                )
        result = step(state, actions, max_steps=max_steps, layout=layout)
        state = result.state
        states.append(state_to_vector(state))
        if result.success or result.truncated:
            success = result.success
            break
    return Game(strategy, np.array(states), success, exits)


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
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise _fail("n", repr(n), "an integer number of games >= 1")
    if (
        isinstance(max_attempts, bool)
        or not isinstance(max_attempts, int | np.integer)
        or max_attempts < 1
    ):
        raise _fail("max_attempts", repr(max_attempts), "an integer >= 1")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 1:
        raise _fail("max_steps", repr(max_steps), "an integer >= 1")
    if isinstance(n_points, bool) or not isinstance(n_points, int | np.integer) or n_points < 2:
        raise _fail("n_points", repr(n_points), "an integer >= 2")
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
