"""Simulated people: the one model of how a person plays a seat of the maze, and the partners
the robot plays with.

The person model (:class:`PersonModel`) follows the subgoals of the strategy planner
(:func:`~stratexplain.tasks.maze.planner.plan`) the way people do rather than the way a planner
does:

- moves are Boltzmann-rational: the probability of a move grows as ``exp(rationality * -d)``, with
  ``d`` the number of steps from the cell it leads to to the player's current target, so good moves
  are likely and detours by a step or two happen;
- players sometimes pause for a few steps;
- on taking up a new subgoal, a player sometimes wanders to a nearby cell first (a detour);
- a player waiting (on a button, in front of a door, on an exit) mostly stays, but sometimes steps
  off and comes back;
- once both jewels are carried, the player closer to an exit picks one, usually the nearer, with
  some randomness; the partner takes the other (:func:`human_exits`).

A :class:`PersonSeat` plays one seat with this model and remembers what a person remembers (the
current subgoal, a pause, a detour). The demonstrator of :mod:`~stratexplain.tasks.maze.demos`
puts the model in both seats; the robot's partners (:class:`SimulatedHuman`, :data:`PARTNER_TYPES`)
put it in the human's seat, with the robot in the other. They do not look at the robot's belief;
if the game's pickups make their strategy impossible (the robot took a jewel they meant to take
later), they go along with the strategy the game has become, as people do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from stratexplain._validation import check_choice, check_int, check_number, check_probability
from stratexplain._validation import fail as _fail
from stratexplain.tasks.maze.game import (
    AGENTS,
    LAYOUT,
    Cell,
    MazeLayout,
    MazeState,
    doors_open,
)
from stratexplain.tasks.maze.planner import (
    UNREACHABLE,
    PlayerPlan,
    Strategy,
    available_moves,
    cached_plan,
    consistent_strategies,
    distance_field,
    stage,
)

__all__ = [
    "PARTNER_TYPES",
    "PersonModel",
    "PersonSeat",
    "SimulatedHuman",
    "check_partner",
    "human_exits",
    "make_partner",
]

PARTNER_TYPES: tuple[str, ...] = ("follower", "random", "switcher", "pauser")
"""The simulated people: ``follower`` plays the explained strategy with Boltzmann noise;
``random`` plays a strategy drawn at random without saying which (part 3 of the study);
``switcher`` starts with the explained strategy and changes to another one mid-game (before the
first jewel is taken, after which the game fixes the rest); ``pauser`` plays the explained strategy
but stops for long stretches."""


@dataclass(frozen=True)
class PersonModel:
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

    Examples
    --------
    >>> PersonModel(rationality=2.0).pause_prob
    0.04
    >>> PersonModel(slip_prob=1.0)
    Traceback (most recent call last):
    ...
    ValueError: slip_prob: got 1.0; expected a finite number >= 0 and < 1
    """

    rationality: float = 3.0
    pause_prob: float = 0.04
    max_pause: int = 4
    detour_prob: float = 0.3
    detour_radius: int = 3
    slip_prob: float = 0.03
    exit_temperature: float = 1.5

    def __post_init__(self) -> None:
        check_number("rationality", self.rationality, low=0, low_open=True)
        for name in ("pause_prob", "detour_prob", "slip_prob"):
            check_probability(name, getattr(self, name), open_high=True)
        for name in ("max_pause", "detour_radius"):
            check_int(name, getattr(self, name), low=1)
        check_number("exit_temperature", self.exit_temperature, low=0, low_open=True)


def human_exits(
    state: MazeState,
    rng: np.random.Generator,
    temperature: float = 1.5,
    layout: MazeLayout = LAYOUT,
) -> dict[str, int]:
    """Each player's exit (0: E1, 1: E2), chosen as people would.

    The player closer to an exit chooses first: the nearer exit with probability
    ``1 / (1 + exp(-(d_far - d_near) / temperature))``; its partner takes the other exit.

    Parameters
    ----------
    state : MazeState
    rng : numpy Generator
        One uniform number is drawn from it.
    temperature : float
        Softness of the choice (:attr:`PersonModel.exit_temperature`).
    layout : MazeLayout

    Returns
    -------
    dict
        ``{"H": e, "R": 1 - e}``.

    Examples
    --------
    >>> human_exits(MazeState(h=(1, 2), r=(8, 7), h_jewel=1, r_jewel=2), np.random.default_rng(0))
    {'H': 0, 'R': 1}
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


def _boltzmann_move(
    moves: list[tuple[int, Cell]],
    target: Cell,
    open_doors: tuple[bool, bool],
    partner: Cell,
    rationality: float,
    rng: np.random.Generator,
    layout: MazeLayout,
) -> int:
    """A Boltzmann-rational choice among ``moves`` by the steps left from each to ``target``."""
    field = distance_field(target, open_doors, partner, layout)
    if all(cell not in field for _, cell in moves):
        field = distance_field(target, open_doors, None, layout)
    dist = np.array([field.get(cell, UNREACHABLE) for _, cell in moves], dtype=float)
    logits = -rationality * (dist - dist.min())
    p = np.exp(logits)
    p /= p.sum()
    return moves[int(rng.choice(len(moves), p=p))][0]


class PersonSeat:
    """One seat of the maze played with a :class:`PersonModel`, and what the person remembers.

    Parameters
    ----------
    person : PersonModel
    layout : MazeLayout

    Attributes
    ----------
    pause : int
        Steps of the current pause still to come.
    detour : Cell or None
        The cell the person wanders to before going on with its subgoal.

    Examples
    --------
    >>> from stratexplain.tasks.maze.game import initial_state
    >>> from stratexplain.tasks.maze.planner import plan
    >>> state, rng = initial_state(), np.random.default_rng(0)
    >>> seat = PersonSeat(PersonModel())
    >>> seat.pause_for(2)
    >>> p = plan("HJ1-RJ2", state)["H"]
    >>> [seat.act(0, p, state.h, state.r, doors_open(state), rng) for _ in range(2)]
    [0, 0]
    """

    def __init__(self, person: PersonModel, layout: MazeLayout = LAYOUT) -> None:
        if not isinstance(person, PersonModel):
            raise _fail("person", type(person).__name__, "a PersonModel")
        self.person = person
        self.layout = layout
        self.key: tuple[int, str] | None = None
        self.pause = 0
        self.detour: Cell | None = None
        self.detour_steps = 0

    def pause_for(self, steps: int) -> None:
        """Stand still for (at least) the next ``steps`` steps."""
        self.pause = max(self.pause, int(steps))

    def act(
        self,
        current_stage: int,
        player_plan: PlayerPlan,
        here: Cell,
        partner: Cell,
        open_doors: tuple[bool, bool],
        rng: np.random.Generator,
    ) -> int:
        """The person's action in this seat.

        Parameters
        ----------
        current_stage : int
            The game's stage under the person's strategy (:func:`~stratexplain.tasks.maze.planner.stage`).
        player_plan : PlayerPlan
            The strategy planner's plan for this seat.
        here, partner : Cell
            The cells of this seat's player and of the other player.
        open_doors : (bool, bool)
            Which doors are open during the step.
        rng : numpy Generator
            The source of every random choice.

        Returns
        -------
        int
            An action in 0..4.
        """
        person, layout = self.person, self.layout
        moves = available_moves(here, partner, open_doors, layout)
        key = (current_stage, player_plan.subgoal.name)
        if self.key != key:
            self.key, self.detour = key, None
            if not player_plan.reached and rng.random() < person.detour_prob:
                self.detour = self._detour_cell(here, partner, rng)
                self.detour_steps = 0
        if self.detour is not None and (
            self.detour == here or self.detour_steps > 3 * person.detour_radius
        ):
            self.detour = None
        if self.pause > 0:
            self.pause -= 1
            return 0
        if self.detour is None and (player_plan.reached or player_plan.waiting):
            # Waiting on a button, an exit or in front of a door: mostly stand still.
            if rng.random() < person.slip_prob and len(moves) > 1:
                return moves[1 + int(rng.integers(len(moves) - 1))][0]
            return 0
        if rng.random() < person.pause_prob:
            self.pause = int(rng.integers(person.max_pause))
            return 0
        target = self.detour if self.detour is not None else player_plan.path[-1]
        if self.detour is not None:
            self.detour_steps += 1
        return _boltzmann_move(moves, target, open_doors, partner, person.rationality, rng, layout)

    def _detour_cell(self, here: Cell, partner: Cell, rng: np.random.Generator) -> Cell | None:
        layout = self.layout
        avoid = set().union(*layout.pockets) | {partner, here}
        reach = distance_field(here, None, None, layout)
        radius = self.person.detour_radius
        options = sorted(c for c, d in reach.items() if d <= radius and c not in avoid)
        return options[int(rng.integers(len(options)))] if options else None


def check_partner(kind: Any) -> str:
    """``kind`` if it is one of :data:`PARTNER_TYPES`, or a ValueError listing them."""
    return str(check_choice("partner", kind, PARTNER_TYPES))


def _check_window(name: str, window: Any, size: int) -> tuple[int, ...]:
    values = tuple(window)
    if len(values) != size:
        raise _fail(name, repr(window), f"{size} integers")
    return tuple(check_int(f"{name}[{i}]", v, low=0) for i, v in enumerate(values))


class SimulatedHuman:
    """A simulated person in the human's seat, playing a strategy with the person model.

    Parameters
    ----------
    kind : str
        One of :data:`PARTNER_TYPES`.
    strategy : Strategy, int or str
        The explained strategy.
    rng : numpy Generator
        Source of every random choice.
    person : PersonModel, optional
        How the person plays (the demonstrator's defaults unless given).
    switch_window : (int, int)
        ``switcher``: the step at which it changes strategy is drawn uniformly from this range.
    long_pauses : (int, int, int)
        ``pauser``: number of long pauses, shortest and longest length (steps); their starts are
        drawn uniformly from the first 40 steps.
    layout : MazeLayout

    Attributes
    ----------
    strategy : Strategy
        The strategy it plays now.
    adapted : int
        How often it went along with a strategy the game had become.
    """

    def __init__(
        self,
        kind: str,
        strategy: Strategy | int | str,
        rng: np.random.Generator,
        person: PersonModel | None = None,
        switch_window: tuple[int, int] = (2, 10),
        long_pauses: tuple[int, int, int] = (2, 6, 15),
        layout: MazeLayout = LAYOUT,
    ) -> None:
        self.kind = check_partner(kind)
        self.explained = Strategy.parse(strategy)
        self.rng = rng
        self.person = PersonModel() if person is None else person
        self.seat = PersonSeat(self.person, layout)
        self.layout = layout
        self.strategy = self.explained
        self.switch_at: int | None = None
        self.pause_starts: dict[int, int] = {}
        if self.kind == "random":
            self.strategy = tuple(Strategy)[int(rng.integers(len(Strategy)))]
        elif self.kind == "switcher":
            lo, hi = _check_window("switch_window", switch_window, 2)
            self.switch_at = int(rng.integers(lo, hi + 1))
        elif self.kind == "pauser":
            n, lo, hi = _check_window("long_pauses", long_pauses, 3)
            for start in rng.integers(0, 40, size=n):
                self.pause_starts[int(start)] = int(rng.integers(lo, hi + 1))
        self.exits: dict[str, int] = {}
        self.adapted = 0

    def _sync_strategy(self, state: MazeState) -> None:
        if self.kind == "switcher" and self.switch_at is not None and state.t >= self.switch_at:
            if consistent_strategies(state) is None:
                others = [s for s in Strategy if s != self.strategy]
                self.strategy = others[int(self.rng.integers(len(others)))]
            self.switch_at = None
        mask = consistent_strategies(state)
        if mask is not None and not mask[self.strategy]:
            # The game has become another strategy: go along with it.
            self.strategy = Strategy(int(np.flatnonzero(mask)[0]))
            self.adapted += 1

    def act(self, state: MazeState) -> int:
        """The person's action in ``state``."""
        layout = self.layout
        self._sync_strategy(state)
        if state.t in self.pause_starts:
            self.seat.pause_for(self.pause_starts[state.t])
        current = stage(self.strategy, state)
        if current == 2 and not self.exits:
            self.exits = human_exits(state, self.rng, self.person.exit_temperature, layout)
        player_plan = cached_plan(self.strategy, state, self.exits, layout)["H"]
        return self.seat.act(
            current, player_plan, state.h, state.r, doors_open(state, layout), self.rng
        )


def make_partner(
    kind: str, strategy: Strategy | int | str, seed: int = 0, **options: Any
) -> SimulatedHuman:
    """A :class:`SimulatedHuman` of ``kind`` (one of :data:`PARTNER_TYPES`) with its own seeded generator.

    ``options`` go to :class:`SimulatedHuman` (``person``, ``switch_window``, ``long_pauses``,
    ``layout``).

    Examples
    --------
    >>> from stratexplain.tasks.maze.game import initial_state
    >>> make_partner("follower", "HJ1-RJ2", seed=1).act(initial_state()) in range(5)
    True
    """
    return SimulatedHuman(
        check_partner(kind), Strategy.parse(strategy), np.random.default_rng(seed), **options
    )
