"""Simulated people: the one model of how a person plays a seat of the maze, and the partners
the robot plays with.

Paper: Sec. VI-B.
Guide: docs/robot-partner.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from stratexplain._validation import check_choice, check_int, check_number, check_probability
from stratexplain._validation import fail as _fail
from stratexplain.partner import DEFAULT_FLOOR, boltzmann_probabilities, check_beta, update_belief
from stratexplain.tasks.maze.game import (
    ACTIONS,
    AGENTS,
    LAYOUT,
    NO_JEWEL,
    Cell,
    MazeLayout,
    MazeState,
    doors_open,
    legal_move,
    state_from_vector,
)
from stratexplain.tasks.maze.planner import (
    UNREACHABLE,
    PlayerPlan,
    Subgoal,
    available_moves,
    distance_field,
    shortest_path,
)

__all__ = [
    "ADAPTIVE",
    "PARTNER_TYPES",
    "PERSON_KINDS",
    "PersonModel",
    "PersonSeat",
    "SimulatedHuman",
    "check_partner",
    "human_exits",
    "make_partner",
]

PARTNER_TYPES: tuple[str, ...] = ("follower", "random", "switcher", "pauser")
"""The simulated people of the robot's games: ``follower`` plays the explained cluster's landmarks
with the person model's noise; ``random`` plays a cluster drawn at random without saying which;
``switcher`` starts with the explained cluster and changes to another one at a step drawn from
``switch_window`` (if the jewels carried by then still fit the other one); ``pauser`` plays the
explained cluster but stops for long stretches."""

ADAPTIVE = "adaptive"
"""The person of the study's part 3: told nothing, it infers the robot's cluster (eq. 3)."""

PERSON_KINDS: tuple[str, ...] = (*PARTNER_TYPES, ADAPTIVE)
"""Every kind of simulated person."""


@lru_cache(maxsize=16_384)
def _field(
    goal: Cell, open_doors: tuple[bool, bool] | None, avoid: Cell | None, layout: MazeLayout
) -> Mapping[Cell, int]:
    """The person's distance field (breadth-first search of the maze), cached."""
    return distance_field(goal, open_doors, avoid, layout)


@lru_cache(maxsize=4096)
def _cells_near(cell: Cell, tolerance: int, layout: MazeLayout) -> frozenset[Cell]:
    """The cells at most ``tolerance`` steps from ``cell`` (every door open)."""
    return frozenset(c for c, d in _field(cell, None, None, layout).items() if d <= tolerance)


@lru_cache(maxsize=65_536)
def _path(
    here: Cell, goal: Cell, partner: Cell, open_doors: tuple[bool, bool], layout: MazeLayout
) -> tuple[Cell, ...]:
    """The person's way to ``goal``: around the partner, or queued behind it when it blocks."""
    path = shortest_path(here, goal, open_doors, partner, layout)
    if path[-1] != goal:
        direct = shortest_path(here, goal, open_doors, None, layout)
        if goal != partner and direct[-1] == goal:
            path = tuple(direct[: direct.index(partner)]) if partner in direct else direct
    return path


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
            _field(layout.exits[e], None, None, layout).get(state.position(a), UNREACHABLE)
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
    field = _field(target, open_doors, partner, layout)
    if all(cell not in field for _, cell in moves):
        field = _field(target, open_doors, None, layout)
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
            With the subgoal's name, which target the person is after: a new pair starts a new
            target (the demonstrator passes the game's stage under its strategy,
            :func:`~stratexplain.tasks.maze.planner.stage`; the robot's partners the index of
            the landmark they head for).
        player_plan : PlayerPlan
            The subgoal and the path toward it (the demonstrator's come from the strategy
            planner, the robot's partners' from their landmarks).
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
        reach = _field(here, None, None, layout)
        radius = self.person.detour_radius
        options = sorted(c for c, d in reach.items() if d <= radius and c not in avoid)
        return options[int(rng.integers(len(options)))] if options else None


def check_partner(kind: Any, kinds: Sequence[str] = PARTNER_TYPES) -> str:
    """``kind`` if it is one of ``kinds`` (default :data:`PARTNER_TYPES`), or a ValueError listing them."""
    return str(check_choice("partner", kind, tuple(kinds)))


def _check_window(name: str, window: Any, size: int) -> tuple[int, ...]:
    values = tuple(window)
    if len(values) != size:
        raise _fail(name, repr(window), f"{size} integers")
    return tuple(check_int(f"{name}[{i}]", v, low=0) for i, v in enumerate(values))


Landmark = tuple[Cell, int, Cell, int]


def _check_landmarks(landmarks: Any, layout: MazeLayout) -> tuple[tuple[Landmark, ...], ...]:
    """Every cluster's landmarks as (H cell, H jewel, R cell, R jewel), checked."""
    if isinstance(landmarks, np.ndarray) or not isinstance(landmarks, Sequence) or not landmarks:
        raise _fail(
            "landmarks", type(landmarks).__name__, "a non-empty sequence of (n, 6) state arrays"
        )
    arrays = []
    for i, arr in enumerate(landmarks):
        a = np.asarray(arr)
        if a.ndim != 2 or a.shape[1] != 6:
            raise _fail(f"landmarks[{i}]", f"an array of shape {a.shape}", "shape (n, 6)")
        arrays.append(tuple(tuple(v) for v in a.tolist()))
    return _parse_landmarks(tuple(arrays), layout)


@lru_cache(maxsize=64)
def _parse_landmarks(
    arrays: tuple[tuple[tuple[float, ...], ...], ...], layout: MazeLayout
) -> tuple[tuple[Landmark, ...], ...]:
    out = []
    for seq in arrays:
        parts = []
        for vec in seq:
            s = state_from_vector(vec, layout=layout)
            parts.append((s.h, s.h_jewel, s.r, s.r_jewel))
        out.append(tuple(parts))
    return tuple(out)


def _fits(landmark: Landmark, h_jewel: int, r_jewel: int) -> bool:
    """Whether the jewels carried can still become the landmark's (jewels are never put down)."""
    return h_jewel in (NO_JEWEL, landmark[1]) and r_jewel in (NO_JEWEL, landmark[3])


def _next_phase(landmark: Landmark, now: tuple[int, int], in_phase: bool) -> bool:
    """Whether a cluster's next landmark follows on from the jewels carried ``now``: it has those
    jewels, or those and one more picked up while some landmark of the cluster has exactly the
    jewels carried now (``in_phase``)."""
    hj, rj = landmark[1], landmark[3]
    h_jewel, r_jewel = now
    if (hj, rj) == now:
        return True
    picks = (h_jewel == NO_JEWEL and hj != NO_JEWEL and rj == r_jewel) or (
        r_jewel == NO_JEWEL and rj != NO_JEWEL and hj == h_jewel
    )
    return picks and in_phase


class SimulatedHuman:
    """A simulated person in the human's seat, playing a strategy cluster's landmarks.

    Parameters
    ----------
    kind : str
        One of :data:`PERSON_KINDS`.
    landmarks : sequence of array of shape (n_i, 6)
        Every strategy cluster's landmark states in order: the explanation the person was shown
        (``RobotLandmarks.states``).
    cluster : int
        The cluster explained to the person (for ``adaptive``, ignored: it is told nothing).
    rng : numpy Generator
        Source of every random choice.
    person : PersonModel, optional
        How the person moves (the demonstrator's defaults unless given).
    tolerance : int
        How near (in steps) a player must come to its part of a landmark to have reached it.
    patience : int or None
        Steps the person waits at its part of a landmark for the robot before it goes on to the
        next one (None: it waits as long as it takes).
    beta, floor, hysteresis : float
        ``adaptive``: the rationality its likelihood assumes of the robot, the belief's floor, and
        the factor by which another cluster's belief must exceed the current one's for it to
        change cluster.
    switch_window : (int, int)
        ``switcher``: the step at which it changes cluster is drawn uniformly from this range.
    long_pauses : (int, int, int)
        ``pauser``: number of long pauses, shortest and longest length (steps); their starts are
        drawn uniformly from the first 40 steps.
    layout : MazeLayout

    Attributes
    ----------
    explained : int
        The cluster explained to it.
    cluster : int
        The cluster it plays now.
    pointers : list of int
        For each cluster, the last of its landmarks the person takes as done (-1 before the first).
    belief : ndarray or None
        ``adaptive``: its belief over the robot's cluster.
    adapted : int
        How often it went along with another cluster because the jewels no longer fitted its own.
    gave_up : int
        How often it stopped waiting for the robot and went on to the next landmark.
    """

    def __init__(
        self,
        kind: str,
        landmarks: Sequence[np.ndarray],
        cluster: int,
        rng: np.random.Generator,
        person: PersonModel | None = None,
        tolerance: int = 1,
        patience: int | None = 20,
        beta: float = 2.0,
        floor: float = DEFAULT_FLOOR,
        hysteresis: float = 1.5,
        switch_window: tuple[int, int] = (2, 10),
        long_pauses: tuple[int, int, int] = (2, 6, 15),
        layout: MazeLayout = LAYOUT,
    ) -> None:
        self.kind = check_partner(kind, PERSON_KINDS)
        self.layout = layout
        self.parts = _check_landmarks(landmarks, layout)
        self.k = len(self.parts)
        self.explained = check_int("cluster", cluster, low=0, high=self.k - 1, what="a cluster")
        self.rng = rng
        self.person = PersonModel() if person is None else person
        self.seat = PersonSeat(self.person, layout)
        self.tolerance = check_int("tolerance", tolerance, low=0)
        self.patience = None if patience is None else check_int("patience", patience, low=0)
        self.beta = check_beta(beta)
        self.floor = float(floor)
        self.hysteresis = check_number("hysteresis", hysteresis, low=1)
        self.cluster = self.explained
        self.switch_at: int | None = None
        self.switch_to: int | None = None
        self.pause_starts: dict[int, int] = {}
        self.belief: np.ndarray | None = None
        if self.kind == "random":
            self.cluster = int(rng.integers(self.k))
        elif self.kind == "switcher":
            lo, hi = _check_window("switch_window", switch_window, 2)
            self.switch_at = int(rng.integers(lo, hi + 1))
            others = [c for c in range(self.k) if c != self.cluster]
            self.switch_to = others[int(rng.integers(len(others)))] if others else None
        elif self.kind == "pauser":
            n, lo, hi = _check_window("long_pauses", long_pauses, 3)
            for start in rng.integers(0, 40, size=n):
                self.pause_starts[int(start)] = int(rng.integers(lo, hi + 1))
        elif self.kind == ADAPTIVE:
            self.belief = np.full(self.k, 1.0 / self.k)
            self.cluster = int(rng.integers(self.k))
        # The cells within tolerance of each landmark's parts, to check them quickly.
        self._near = [
            [(self._around(lm[0]), self._around(lm[2])) for lm in parts] for parts in self.parts
        ]
        # For each cluster, the landmarks carrying each set of jewels, latest first.
        self._by_jewels: list[dict[tuple[int, int], list[int]]] = []
        for parts in self.parts:
            index: dict[tuple[int, int], list[int]] = {}
            for m in range(len(parts) - 1, -1, -1):
                index.setdefault((parts[m][1], parts[m][3]), []).append(m)
            self._by_jewels.append(index)
        self.pointers = [-1] * self.k
        self._left = [False] * self.k
        self.waited = 0
        self.adapted = 0
        self.gave_up = 0
        self.switched = 0

    @property
    def planned(self) -> tuple[int, ...]:
        """The clusters it means to play: the one it starts with and, for a switcher, the next."""
        return (self.cluster,) if self.switch_to is None else (self.cluster, self.switch_to)

    # -- landmarks ------------------------------------------------------------------------
    def _around(self, cell: Cell) -> frozenset[Cell]:
        return _cells_near(cell, self.tolerance, self.layout)

    def _reached(self, cell: Cell, need: int, here: Cell, carried: int) -> bool:
        return carried == need and here in self._around(cell)

    def _advance(self, state: MazeState) -> None:
        h, r, hj, rj = state.h, state.r, state.h_jewel, state.r_jewel
        for i, parts in enumerate(self.parts):
            j = self.pointers[i]
            near = self._near[i]
            for m in self._by_jewels[i].get((hj, rj), ()):
                if m <= j:
                    break
                if h in near[m][0] and r in near[m][1]:
                    j = m
                    break
            while j + 1 < len(parts) and not _fits(parts[j + 1], state.h_jewel, state.r_jewel):
                j += 1
            self.pointers[i] = j
            self._fits_cluster(i, state)

    def _next(self, cluster: int) -> Landmark | None:
        j = self.pointers[cluster] + 1
        return self.parts[cluster][j] if j < len(self.parts[cluster]) else None

    def _fits_cluster(self, cluster: int, state: MazeState) -> bool:
        """Whether the cluster's landmarks can be followed on from the jewels carried now (once
        the game has left them, it cannot come back: jewels are never put down)."""
        parts = self.parts[cluster]
        if self._left[cluster] or not parts:
            return False
        j = min(self.pointers[cluster] + 1, len(parts) - 1)
        now = (state.h_jewel, state.r_jewel)
        if not _next_phase(parts[j], now, now in self._by_jewels[cluster]):
            self._left[cluster] = True
        return not self._left[cluster]

    def _sync(self, state: MazeState) -> None:
        if self.switch_at is not None and state.t >= self.switch_at:
            if self.switch_to is not None and self._fits_cluster(self.switch_to, state):
                self.cluster, self.waited = self.switch_to, 0
                self.switched += 1
            self.switch_at = None
        if not self._fits_cluster(self.cluster, state):
            options = [c for c in range(self.k) if self._fits_cluster(c, state)]
            if options:
                self.cluster = options[int(self.rng.integers(len(options)))]
                self.waited = 0
                self.adapted += 1

    # -- acting ---------------------------------------------------------------------------
    def _goal(self, state: MazeState) -> Cell:
        """The game's goal: a jewel the robot does not carry, then an exit the robot is not on."""
        layout = self.layout
        if state.h_jewel == NO_JEWEL:
            free = [j for j in (1, 2) if state.r_jewel != j]
            return min(
                (layout.jewels[j - 1] for j in free),
                key=lambda c: _field(c, None, None, layout).get(state.h, UNREACHABLE),
            )
        options = [e for e in layout.exits if e != state.r]
        last = self.parts[self.cluster][-1] if self.parts[self.cluster] else None
        if last is not None and last[0] in options:
            return last[0]
        return min(options, key=lambda e: _field(e, None, None, layout).get(state.h, UNREACHABLE))

    def _target(self, state: MazeState) -> tuple[Cell, str]:
        layout = self.layout
        for b, pocket in enumerate(layout.pockets):
            if state.r in pocket and state.h not in pocket:
                return layout.buttons[b], f"hold B{b + 1}"
        i = self.cluster
        lm = None if self._left[i] else self._next(i)
        if lm is not None and self._reached(lm[0], lm[1], state.h, state.h_jewel):
            self.waited += 1
            if self.patience is not None and self.waited > self.patience:
                self.pointers[i] += 1
                self.waited = 0
                self.gave_up += 1
                lm = self._next(i)
        else:
            self.waited = 0
        if lm is not None:
            cell, need = lm[0], lm[1]
            tag = f"{i}:{self.pointers[i] + 1}"
            if need == state.h_jewel:
                return cell, tag
            if state.h_jewel == NO_JEWEL and state.r_jewel != need:
                return layout.jewels[need - 1], tag + ":J"
        return self._goal(state), "goal"

    def act(self, state: MazeState) -> int:
        """The person's action in ``state``."""
        layout = self.layout
        self._advance(state)
        self._sync(state)
        if state.t in self.pause_starts:
            self.seat.pause_for(self.pause_starts[state.t])
        goal, tag = self._target(state)
        open_doors = doors_open(state, layout)
        path = _path(state.h, goal, state.r, open_doors, layout)
        heading = PlayerPlan("H", Subgoal("landmark", tag, goal), path)
        return self.seat.act(
            self.pointers[self.cluster], heading, state.h, state.r, open_doors, self.rng
        )

    # -- inference (part 3) ---------------------------------------------------------------
    def observe(self, state: MazeState, robot_action: int, next_state: MazeState) -> None:
        """``adaptive``: update the belief over the robot's cluster from its action (eq. 3)."""
        if self.belief is None:
            return
        layout = self.layout
        open_doors = doors_open(state, layout)
        cells = [legal_move(state.r, a, open_doors, layout) for a in sorted(ACTIONS)]
        rewards = np.full((self.k, len(cells)), -np.inf)
        for i in range(self.k):
            lm = self._next(i) or (self.parts[i][-1] if self.parts[i] else None)
            if lm is None or self._left[i]:
                continue
            cell, need = lm[2], lm[3]
            if need == state.r_jewel:
                field = _field(cell, None, None, layout)
                rewards[i] = [-field.get(c, UNREACHABLE) for c in cells]
            elif state.r_jewel == NO_JEWEL and state.h_jewel != need:
                jewel = layout.jewels[need - 1]
                via = _field(jewel, None, None, layout)
                rest = via.get(cell, UNREACHABLE)
                rewards[i] = [-(via.get(c, UNREACHABLE) + rest) for c in cells]
        lik = boltzmann_probabilities(rewards, self.beta)[:, int(robot_action)]
        self.belief = update_belief(self.belief, lik, self.floor)
        best = int(np.argmax(self.belief))
        if best != self.cluster and self.belief[best] > self.hysteresis * self.belief[self.cluster]:
            self.cluster, self.waited = best, 0
            self.switched += 1


def make_partner(
    kind: str,
    landmarks: Sequence[np.ndarray],
    cluster: int = 0,
    seed: int = 0,
    **options: Any,
) -> SimulatedHuman:
    """A :class:`SimulatedHuman` of ``kind`` (one of :data:`PERSON_KINDS`) with its own seeded generator.

    ``options`` go to :class:`SimulatedHuman` (``person``, ``tolerance``, ``patience``,
    ``switch_window``, ``long_pauses``, ...).

    Examples
    --------
    >>> from stratexplain.tasks.maze.game import initial_state, state_to_vector
    >>> goal = MazeState(h=(1, 4), r=(4, 8))
    >>> shown = [np.array([state_to_vector(goal)])]   # one cluster, one landmark
    >>> make_partner("follower", shown, seed=1).act(initial_state()) in range(5)
    True
    """
    return SimulatedHuman(
        check_partner(kind, PERSON_KINDS),
        landmarks,
        cluster,
        np.random.default_rng(check_int("seed", seed, low=0)),
        **options,
    )
