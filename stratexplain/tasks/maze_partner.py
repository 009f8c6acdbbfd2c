"""The maze's robot partner and the simulated people it plays with (paper Sec. VI-B).

The robot (player ``R``) plays one of the four strategies by moving between that strategy's
consecutive landmarks, :math:`a_R^t = \\mathcal{P}(l^j, l^{j+1}, t)`, and moves on to
:math:`l^{j+2}` once both players have reached :math:`l^{j+1}`. The landmarks are those found in
the demonstrations by :func:`stratexplain.landmarks.find_landmarks`, one list per strategy cluster,
each cluster named by the strategy its representative game followed (:func:`robot_landmarks`).

Which strategy the robot plays follows its belief over the strategies' first landmarks, updated
after every step from the human's action with eq. 3 and the Boltzmann likelihood of
:func:`human_action_likelihood`: the reward of an action is minus the distance (in steps) that is
left to the human's part of :math:`l^1` after it, with rationality ``beta``. The first landmark
of a strategy, for the belief, is its first landmark at which the human's part shows the human's
role: the human stands on a button or carries a jewel (the earlier landmarks, near the start or
half-way along a walk, look alike for several strategies and are passed on the way). Once the first
jewel has been picked up, the game has passed the first landmark and shows which strategy's it
was: the likelihood becomes 1 for the strategies consistent with who picked which jewel and 0 for
the others (the belief's floor keeps those alive but low).

Landmark states are demonstrations, noisy medoids rather than exact plans, and the simulated
people do not walk through them cell by cell. The robot therefore treats a landmark as a waypoint:

- it heads for its part of :math:`l^{j+1}` only while that lies on the way to what the strategy
  needs of it next (the strategy planner's subgoal, :func:`~stratexplain.tasks.maze_planner.plan`),
  and otherwise, or after waiting ``patience`` steps at the landmark for the human, for the
  planner's subgoal itself;
- it keeps holding a button while the planner says so (the human is in, or on the way into, the
  pocket), so it never shuts the human in;
- it enters a jewel's pocket only after the human has stood on that jewel's button for two steps
  in a row, so a person passing over a button does not lure it into a pocket it cannot leave;
- when a move has been blocked by the human twice in a row (a corridor, a doorway, the human
  standing on its target), it steps aside to a random free neighbouring cell (it yields);
- it takes the exit the human is not heading for, by a second belief over the two exits with the
  same likelihood.

The simulated people (:data:`PARTNER_TYPES`) play the human's side the way the demonstrator of
:mod:`~stratexplain.tasks.maze_demos` plays a seat: Boltzmann-rational moves toward the subgoal of
their strategy, short pauses, detours and slips, and a human-like exit choice. They do not look at
the robot's belief; if the game's pickups make their strategy impossible (the robot took a jewel
they meant to take later), they go along with the strategy the game has become, as people do.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import StrategyLandmarks
from stratexplain.partner import (
    DEFAULT_FLOOR,
    PartnerEpisode,
    advance_landmark,
    bayes_update,
    boltzmann_probabilities,
    check_beta,
    check_floor,
    steps_until_identified,
    uniform_belief,
)
from stratexplain.tasks.maze_demos import human_exits
from stratexplain.tasks.maze_game import (
    ACTIONS,
    LAYOUT,
    NO_JEWEL,
    Cell,
    MazeLayout,
    MazeState,
    doors_open,
    initial_state,
    legal_move,
    state_from_vector,
    state_to_vector,
    step,
)
from stratexplain.tasks.maze_planner import (
    UNREACHABLE,
    Strategy,
    available_moves,
    choose_exits,
    distance_field,
    plan,
    stage,
    strategy_of,
)

__all__ = [
    "PARTNER_TYPES",
    "MazeRobot",
    "RobotLandmarks",
    "SimulatedHuman",
    "consistent_strategies",
    "first_landmark_cells",
    "landmarks_from_demonstrations",
    "human_action_likelihood",
    "make_partner",
    "planner_landmarks",
    "play_episode",
    "robot_landmarks",
    "simulate",
]

PARTNER_TYPES: tuple[str, ...] = ("follower", "random", "switcher", "pauser")
"""The simulated people: ``follower`` plays the explained strategy with Boltzmann noise;
``random`` plays a strategy drawn at random without saying which (part 3 of the study);
``switcher`` starts with the explained strategy and changes to another one mid-game (before the
first jewel is taken, after which the game fixes the rest); ``pauser`` plays the explained strategy
but stops for long stretches."""

STRATEGIES: tuple[Strategy, ...] = tuple(Strategy)


def _check_int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise _fail(name, repr(value), f"an integer >= {low}")
    return int(value)


def _check_strategy(value: Any, name: str = "strategy") -> Strategy:
    try:
        return Strategy.parse(value)
    except ValueError:
        raise _fail(
            name, repr(value), f"a maze strategy: one of {[s.short_name for s in Strategy]} or 0..3"
        ) from None


def _check_partner(kind: Any) -> str:
    if kind not in PARTNER_TYPES:
        raise _fail("partner", repr(kind), f"one of {list(PARTNER_TYPES)}")
    return str(kind)


def _other(agent: str) -> str:
    return "R" if agent == "H" else "H"


# ---------------------------------------------------------------------------------------- landmarks
@dataclass(frozen=True, eq=False)
class RobotLandmarks:
    """The landmarks the robot follows, one sequence per maze strategy.

    Attributes
    ----------
    states : tuple of ndarray
        ``states[s]``: the landmark states of :class:`Strategy` ``s`` in temporal order, shape
        ``(n_s, 6)`` (state vectors; empty when no strategy cluster followed ``s``).
    first : tuple of int
        ``first[s]``: the index in ``states[s]`` of the strategy's first landmark for the belief
        (the first at which the human stands on a button or carries a jewel), ``-1`` when there
        is none (the belief then uses the strategy's first subgoal for the human).
    clusters : tuple of int or None
        ``clusters[s]``: the strategy cluster the landmarks came from.
    """

    states: tuple[np.ndarray, ...]
    first: tuple[int, ...]
    clusters: tuple[int | None, ...]

    def to_frame(self) -> pd.DataFrame:
        """One row per landmark: strategy, cluster, order, the state, and whether it is the first."""
        rows = []
        for s in STRATEGIES:
            for j, vec in enumerate(self.states[s]):
                rows.append({
                    "strategy": s.short_name, "cluster": self.clusters[s], "order": j + 1,
                    "H": (int(vec[0]), int(vec[1])), "H.jewel": int(vec[2]),
                    "R": (int(vec[3]), int(vec[4])), "R.jewel": int(vec[5]),
                    "first_for_belief": j == self.first[s],
                })  # fmt: skip
        return pd.DataFrame(rows)


def _shows_strategy(vector: np.ndarray, layout: MazeLayout) -> bool:
    """Whether the human's part of a landmark shows its role: on a button, or carrying a jewel."""
    h = (int(vector[0]), int(vector[1]))
    return h in layout.buttons or int(vector[2]) != NO_JEWEL


def robot_landmarks(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    landmarks: StrategyLandmarks,
    layout: MazeLayout = LAYOUT,
) -> RobotLandmarks:
    """Give each maze strategy the landmarks of the strategy cluster that follows it.

    A cluster is named by the strategy its representative game followed
    (:func:`~stratexplain.tasks.maze.cluster_strategies_followed`); when two clusters name the
    same strategy, the larger one's landmarks are used; a strategy no cluster names gets none (the
    robot then plays it with the strategy planner alone).

    Parameters
    ----------
    dataset : TrajectoryDataset
        The maze demonstrations.
    clusters : StrategyClusters
        Their strategy clusters.
    landmarks : StrategyLandmarks
        The clusters' landmarks (:func:`~stratexplain.landmarks.find_landmarks`).
    layout : MazeLayout

    Returns
    -------
    RobotLandmarks
    """
    if len(clusters.labels) != len(dataset):
        raise _fail(
            "clusters",
            f"labels for {len(clusters.labels)} trajectories",
            f"one per game of the dataset ({len(dataset)})",
        )
    named: dict[Strategy, int] = {}
    sizes = clusters.sizes
    for c, i in enumerate(clusters.representatives):
        followed = strategy_of(dataset.trajectories[int(i)])
        if followed is None or c not in landmarks.strategies:
            continue
        if followed not in named or sizes[c] > sizes[named[followed]]:
            named[followed] = c
    states, first, owners = [], [], []
    for s in STRATEGIES:
        c = named.get(s)
        if c is None:
            arr = np.empty((0, 6), dtype=np.int64)
        else:
            arr = np.array(
                [np.round(lm.state) for lm in landmarks.for_strategy(c)], dtype=np.int64
            ).reshape(-1, 6)
        for vec in arr:
            state_from_vector(vec, layout=layout)  # a real state of the maze, or a ValueError
        shows = [j for j, vec in enumerate(arr) if _shows_strategy(vec, layout)]
        states.append(arr)
        first.append(shows[0] if shows else -1)
        owners.append(c)
    return RobotLandmarks(tuple(states), tuple(first), tuple(owners))


def landmarks_from_demonstrations(
    n_demonstrations: int = 200,
    seed: int = 0,
    k: int | None = None,
    k_range: Sequence[int] = range(2, 9),
    n_state_clusters: int | None = None,
    min_coverage: float = 0.95,
    layout: MazeLayout = LAYOUT,
) -> tuple[RobotLandmarks, TrajectoryDataset, StrategyClusters, StrategyLandmarks]:
    """The whole pipeline up to the robot: demonstrations, strategy clusters, landmarks.

    Parameters
    ----------
    n_demonstrations, seed : int
        The demonstrations (:func:`~stratexplain.tasks.maze_demos.demonstrations`).
    k, k_range
        The strategy clustering (:func:`~stratexplain.clustering.cluster_strategies`; unless
        given, the k of ``k_range`` with the best silhouette among those that leave at least two
        games in every cluster, as landmarks need).
    n_state_clusters, min_coverage
        The landmarks (:func:`~stratexplain.pipeline.task_landmarks`: the strategy-critical state
        first, then Definition 1's landmarks; ``n_state_clusters`` defaults to the task's).
    layout : MazeLayout

    Returns
    -------
    (RobotLandmarks, TrajectoryDataset, StrategyClusters, StrategyLandmarks)
    """
    from stratexplain.clustering import cluster_strategies
    from stratexplain.pipeline import task_landmarks
    from stratexplain.tasks.maze import MazeTask
    from stratexplain.tasks.maze_demos import demonstrations

    n = _check_int("n_demonstrations", n_demonstrations, 8)
    dataset = demonstrations(n=n, seed=seed, layout=layout)
    ks = [v for v in k_range if 2 <= v <= n - 1]
    # Landmarks need two games per strategy cluster.
    clusters = cluster_strategies(dataset, k=k, k_range=ks, seed=seed, min_cluster_size=2)
    found = task_landmarks(
        MazeTask(layout),
        dataset,
        clusters,
        n_state_clusters=n_state_clusters,
        min_coverage=min_coverage,
        seed=seed,
    ).landmarks
    return robot_landmarks(dataset, clusters, found, layout), dataset, clusters, found


def first_landmark_cells(
    landmarks: RobotLandmarks, layout: MazeLayout = LAYOUT
) -> tuple[Cell, ...]:
    """The human's part of each strategy's first landmark, the targets of the belief's likelihood.

    For a strategy without such a landmark, and for strategies whose first landmarks would put the
    human on the same cell (they could not be told apart), the human's first subgoal under the
    strategy planner (a different button or jewel for each strategy).
    """
    start = initial_state(layout)
    planned = [plan(s, start, layout=layout)["H"].subgoal.cell for s in STRATEGIES]
    cells: list[Cell] = []
    for s in STRATEGIES:
        j = landmarks.first[s]
        vec = landmarks.states[s][j] if j >= 0 else None
        cells.append(planned[s] if vec is None else (int(vec[0]), int(vec[1])))
    shared = {c for c in cells if cells.count(c) > 1}
    return tuple(planned[s] if cells[s] in shared else cells[s] for s in STRATEGIES)


# ---------------------------------------------------------------------------------------- belief
def consistent_strategies(state: MazeState) -> np.ndarray | None:
    """Which strategies agree with the jewels taken so far: a bool mask of shape (4,), or None.

    None while no jewel has been taken (all strategies agree). Once a jewel is carried, the
    strategies in which that player collects that jewel first (or, with both carried, in which
    each carries its own) are the consistent ones.
    """
    mask = _consistent(state.h_jewel, state.r_jewel)
    return None if mask is None else np.array(mask, dtype=bool)


@lru_cache(maxsize=16)
def _consistent(h_jewel: int, r_jewel: int) -> tuple[bool, ...] | None:
    held = {j: ("H" if h_jewel == j else "R" if r_jewel == j else None) for j in (1, 2)}
    if held[1] is None and held[2] is None:
        return None
    mask = []
    for s in STRATEGIES:
        (j_a, c_a, _), (j_b, c_b, _) = s.order
        ok = held[j_a] in (None, c_a) and held[j_b] in (None, c_b)
        # The second jewel cannot be carried while the first is still in its pocket.
        mask.append(ok and not (held[j_a] is None and held[j_b] is not None))
    return tuple(mask)


@lru_cache(maxsize=50_000)
def _action_probabilities(
    here: Cell,
    open_doors: tuple[bool, bool],
    targets: tuple[Cell, ...],
    beta: float,
    layout: MazeLayout,
) -> np.ndarray:
    """``p(a | here; target_i)`` for every target and action, shape (len(targets), 5) (read-only)."""
    cells = [legal_move(here, a, open_doors, layout) for a in sorted(ACTIONS)]
    reward = np.empty((len(targets), len(cells)))
    for i, target in enumerate(targets):
        field = distance_field(target, None, None, layout)
        reward[i] = [-(1.0 + field.get(c, UNREACHABLE)) for c in cells]
    probs = boltzmann_probabilities(reward, beta)
    probs.setflags(write=False)
    return probs


def human_action_likelihood(
    state: MazeState,
    action: int,
    targets: Sequence[Cell],
    beta: float,
    layout: MazeLayout = LAYOUT,
) -> np.ndarray:
    """:math:`p(a_H \\mid s_H; l^1_i)` for every strategy ``i``: the Boltzmann likelihood of eq. 3.

    Each action leads the human to a cell (by the walls and the doors as they are in ``state``;
    the robot is ignored). Its reward under strategy ``i`` is minus the distance travelled to the
    human's part of :math:`l^1_i`, i.e. minus (one step plus the steps that remain from that cell
    to ``targets[i]``), and :math:`p(a \\mid s; l^1_i) \\propto \\exp(\\beta\\,\\mathrm{reward})` over the
    five actions. Once a jewel has been taken, the likelihood is instead 1 for the strategies
    consistent with the pickups and 0 for the others (:func:`consistent_strategies`).

    Parameters
    ----------
    state : MazeState
        The state in which the human acted.
    action : int
        The human's action (0 stay, 1 up, 2 down, 3 left, 4 right).
    targets : sequence of Cell
        The human's part of each strategy's first landmark (:func:`first_landmark_cells`).
    beta : float
        Rationality, > 0.
    layout : MazeLayout

    Returns
    -------
    ndarray of shape (len(targets),)

    Examples
    --------
    >>> s = MazeState(h=(4, 4), r=(7, 5))
    >>> lik = human_action_likelihood(s, 4, [(4, 6), (4, 2)], beta=1.0)   # a step right
    >>> bool(lik[0] > lik[1])
    True
    """
    beta = check_beta(beta)
    if action not in ACTIONS:
        raise _fail(
            "action", repr(action), "an action in 0..4 (0 stay, 1 up, 2 down, 3 left, 4 right)"
        )
    mask = _consistent(state.h_jewel, state.r_jewel)
    if mask is not None and len(targets) == len(STRATEGIES):
        return np.array(mask, dtype=float)
    cells = tuple((int(r), int(c)) for r, c in targets)
    return _action_probabilities(state.h, doors_open(state, layout), cells, beta, layout)[
        :, action
    ].copy()


# ---------------------------------------------------------------------------------------- planning
@lru_cache(maxsize=200_000)
def _plan_cached(
    strategy: Strategy,
    h: Cell,
    r: Cell,
    h_jewel: int,
    r_jewel: int,
    exit_h: int,
    layout: MazeLayout,
) -> Any:
    exits = None if exit_h < 0 else {"H": exit_h, "R": 1 - exit_h}
    return plan(
        strategy, MazeState(h=h, r=r, h_jewel=h_jewel, r_jewel=r_jewel), exits=exits, layout=layout
    )


def _plan(
    strategy: Strategy, state: MazeState, exits: dict[str, int] | None, layout: MazeLayout
) -> Any:
    """:func:`~stratexplain.tasks.maze_planner.plan`, memoised on everything it depends on (not ``t``)."""
    return _plan_cached(
        strategy,
        state.h,
        state.r,
        state.h_jewel,
        state.r_jewel,
        -1 if not exits else exits["H"],
        layout,
    )


# ---------------------------------------------------------------------------------------- moving
def _distances(
    target: Cell, open_doors: tuple[bool, bool], partner: Cell, layout: MazeLayout, here: Cell
) -> Any:
    """A distance field to ``target`` around the partner, or through it (or with every door open)
    when ``here`` is not in it (the partner or a closed door bars the way)."""
    field = distance_field(target, open_doors, partner, layout)
    if here not in field:
        field = distance_field(target, open_doors, None, layout)
    if here not in field:
        field = distance_field(target, None, None, layout)
    return field


def _greedy_action(
    here: Cell, target: Cell, partner: Cell, open_doors: tuple[bool, bool], layout: MazeLayout
) -> int:
    """A step along a shortest path to ``target`` (stay when none gets closer)."""
    if here == target:
        return 0
    field = _distances(target, open_doors, partner, layout, here)
    best, best_d = 0, field.get(here, UNREACHABLE)
    for a, cell in available_moves(here, partner, open_doors, layout)[1:]:
        d = field.get(cell, UNREACHABLE)
        if d < best_d:
            best, best_d = a, d
    if best == 0:
        # Only the partner is in the way: try to walk into it (blocked), which marks the robot as blocked.
        for a in (1, 2, 3, 4):
            if legal_move(here, a, open_doors, layout) == partner and field.get(
                partner, UNREACHABLE
            ) < field.get(here, UNREACHABLE):
                return a
    return best


def _pocket_of(cell: Cell, layout: MazeLayout) -> int | None:
    for i, pocket in enumerate(layout.pockets):
        if cell in pocket:
            return i
    return None


# ---------------------------------------------------------------------------------------- robot
class MazeRobot:
    """The landmark-following robot partner with Bayesian strategy inference.

    Parameters
    ----------
    landmarks : RobotLandmarks
        Each strategy's landmarks (:func:`robot_landmarks`).
    beta : float
        Rationality of the human assumed by the likelihood (> 0).
    floor : float
        The belief's floor (see :func:`stratexplain.partner.update_belief`).
    prior : array of shape (4,), optional
        The belief at the start (default uniform).
    tolerance : int
        How near (in steps) a player must come to its part of a landmark to have reached it.
    patience : int
        Steps the robot waits at a landmark for the human before going on with the planner.
    hysteresis : float
        The robot changes the strategy it follows only when another one's belief exceeds the
        current one's by this factor (>= 1), so near-ties do not make it dither.
    seed : int
        Seed of the robot's own random choices (which way to yield).
    layout : MazeLayout

    Notes
    -----
    Call :meth:`act` with the state of every step, then :meth:`observe` with that state, the
    human's action and the next state. :attr:`belief` is the belief the next :meth:`act` uses.
    """

    def __init__(
        self,
        landmarks: RobotLandmarks,
        beta: float = 2.0,
        floor: float = DEFAULT_FLOOR,
        prior: Sequence[float] | None = None,
        tolerance: int = 1,
        patience: int = 3,
        hysteresis: float = 1.5,
        seed: int = 0,
        layout: MazeLayout = LAYOUT,
    ) -> None:
        if not isinstance(landmarks, RobotLandmarks):
            raise _fail(
                "landmarks", type(landmarks).__name__, "RobotLandmarks (see robot_landmarks)"
            )
        self.landmarks = landmarks
        self.beta = check_beta(beta)
        self.floor = check_floor(floor)
        self.tolerance = _check_int("tolerance", tolerance, 0)
        self.patience = _check_int("patience", patience, 0)
        if not (
            isinstance(hysteresis, int | float) and math.isfinite(hysteresis) and hysteresis >= 1.0
        ):
            raise _fail("hysteresis", repr(hysteresis), "a factor >= 1")
        self.hysteresis = float(hysteresis)
        self.layout = layout
        self.targets = first_landmark_cells(landmarks, layout)
        self._vectors = [
            [tuple(int(x) for x in vec) for vec in landmarks.states[s]] for s in STRATEGIES
        ]
        if prior is None:
            self.prior = uniform_belief(len(STRATEGIES))
        else:
            p = np.asarray(prior, dtype=float)
            if p.shape != (len(STRATEGIES),) or np.any(p < 0) or not np.isclose(p.sum(), 1.0):
                raise _fail(
                    "prior", np.round(p, 4).tolist(), "a distribution over the 4 strategies"
                )
            self.prior = p
        self.seed = int(seed)
        self.reset()

    def reset(self, state: MazeState | None = None) -> None:
        """Start a new game (belief back to the prior)."""
        state = state or initial_state(self.layout)
        self.rng = np.random.default_rng(self.seed)
        self.belief = self.prior.copy()
        self.followed = int(np.argmax(self.belief))
        self.pointers = [-1] * len(STRATEGIES)
        self.waited = [0] * len(STRATEGIES)
        self.exit_belief: np.ndarray | None = None
        self.human_on_button = [0, 0]
        self.blocked = 0
        self.last_action = 0
        self.counts = {
            "planner_steps": 0,
            "landmark_steps": 0,
            "yields": 0,
            "pocket_waits": 0,
            "switches": 0,
        }
        self._advance_pointers(state)
        self._track_buttons(state)

    # -- belief ---------------------------------------------------------------------------
    def _follow(self) -> None:
        best = int(np.argmax(self.belief))
        if (
            best != self.followed
            and self.belief[best] > self.hysteresis * self.belief[self.followed]
        ):
            self.followed = best
            self.counts["switches"] += 1

    def observe(self, state: MazeState, human_action: int, next_state: MazeState) -> np.ndarray:
        """Update the beliefs from the human's action in ``state`` (eq. 3); return the belief."""
        lik = human_action_likelihood(state, human_action, self.targets, self.beta, self.layout)
        self.belief = bayes_update(self.belief, lik, self.floor)
        self._follow()
        if stage_both_carried(next_state):
            if self.exit_belief is None:
                self.exit_belief = self._exit_prior(next_state)
            else:
                lik_e = _action_probabilities(
                    state.h,
                    doors_open(state, self.layout),
                    self.layout.exits,
                    self.beta,
                    self.layout,
                )[:, human_action]
                self.exit_belief = bayes_update(self.exit_belief, lik_e, self.floor)
        moved = next_state.r != state.r
        self.blocked = self.blocked + 1 if (self.last_action != 0 and not moved) else 0
        self._advance_pointers(next_state)
        self._track_buttons(next_state)
        return self.belief

    def _exit_prior(self, state: MazeState) -> np.ndarray:
        chosen = choose_exits(state, self.layout)["H"]
        prior = np.full(2, 0.3)
        prior[chosen] = 0.7
        return prior

    def _track_buttons(self, state: MazeState) -> None:
        for i, b in enumerate(self.layout.buttons):
            self.human_on_button[i] = self.human_on_button[i] + 1 if state.h == b else 0

    # -- landmarks ------------------------------------------------------------------------
    def _reached(self, vec: tuple[int, ...], state: MazeState) -> bool:
        if (vec[2], vec[5]) != (state.h_jewel, state.r_jewel):
            return False
        for cell, here in (((vec[0], vec[1]), state.h), ((vec[3], vec[4]), state.r)):
            if (
                distance_field(cell, None, None, self.layout).get(here, UNREACHABLE)
                > self.tolerance
            ):
                return False
        return True

    def _passed(self, vec: tuple[int, ...], state: MazeState) -> bool:
        # The game has moved beyond a landmark once more jewels are carried than in it.
        return (vec[2] > 0) + (vec[5] > 0) < (state.h_jewel > 0) + (state.r_jewel > 0)

    def _advance_pointers(self, state: MazeState) -> None:
        for s in STRATEGIES:
            lms = self._vectors[s]
            before = self.pointers[s]
            self.pointers[s] = advance_landmark(
                before,
                len(lms),
                lambda i, lms=lms: self._reached(lms[i], state) or self._passed(lms[i], state),
            )
            if self.pointers[s] != before:
                self.waited[s] = 0

    # -- acting ---------------------------------------------------------------------------
    def exits(self, state: MazeState) -> dict[str, int]:
        """The exits the robot assumes: the human's most likely one for H, the other for R."""
        if state.h in self.layout.exits:
            h = self.layout.exits.index(state.h)
        elif self.exit_belief is not None:
            h = int(np.argmax(self.exit_belief))
        else:
            h = choose_exits(state, self.layout)["H"]
        return {"H": h, "R": 1 - h}

    def act(self, state: MazeState) -> int:
        """The robot's action in ``state``."""
        layout = self.layout
        strategy = Strategy(self.followed)
        open_doors = doors_open(state, layout)
        here, human = state.r, state.h
        sub = _plan(strategy, state, self.exits(state), layout)["R"].subgoal
        target, mode = sub.cell, "planner"
        holding = sub.kind == "button" and here == sub.cell
        lms = self._vectors[strategy]
        j = self.pointers[strategy]
        if not holding and j + 1 < len(lms) and self.waited[strategy] <= self.patience:
            vec = lms[j + 1]
            cell = (vec[3], vec[4])
            field_goal = distance_field(sub.cell, None, None, layout)
            field_lm = distance_field(cell, None, None, layout)
            on_the_way = (
                field_lm.get(here, UNREACHABLE) + field_goal.get(cell, UNREACHABLE)
                <= field_goal.get(here, UNREACHABLE) + 2
            )
            if on_the_way:
                target, mode = cell, "landmark"
                if field_lm.get(here, UNREACHABLE) <= self.tolerance:
                    self.waited[strategy] += 1
                    if self.waited[strategy] > self.patience:
                        target, mode = sub.cell, "planner"
        self.counts[f"{mode}_steps"] += 1
        action = _greedy_action(here, target, human, open_doors, layout)
        nxt = legal_move(here, action, open_doors, layout)
        # Enter a pocket only while the human has held its button for two steps in a row.
        pocket = _pocket_of(nxt, layout)
        if (
            pocket is not None
            and _pocket_of(here, layout) is None
            and self.human_on_button[pocket] < 2
        ):
            action = 0
            self.counts["pocket_waits"] += 1
        if self.blocked >= 2:
            options = [
                a
                for a, c in available_moves(here, human, open_doors, layout)[1:]
                if _pocket_of(c, layout) is None
            ]
            if options:
                action = options[int(self.rng.integers(len(options)))]
                self.counts["yields"] += 1
            self.blocked = 0
        self.last_action = action
        return action


def stage_both_carried(state: MazeState) -> bool:
    """Whether both jewels are carried (the players head for the exits)."""
    return state.h_jewel != NO_JEWEL and state.r_jewel != NO_JEWEL


# ---------------------------------------------------------------------------------------- people
class SimulatedHuman:
    """A simulated person in the human's seat, playing a strategy with human-like noise.

    Parameters
    ----------
    kind : str
        One of :data:`PARTNER_TYPES`.
    strategy : Strategy, int or str
        The explained strategy.
    rng : numpy Generator
        Source of every random choice.
    rationality : float
        Inverse temperature of the Boltzmann-rational moves (per step of distance).
    pause_prob, max_pause : float, int
        Chance per step of a short pause and its longest length.
    detour_prob, detour_radius : float, int
        Chance of first wandering to a nearby cell when taking up a new subgoal, and how far.
    slip_prob : float
        Chance per step that a waiting person steps off its cell.
    exit_temperature : float
        Softness of the exit choice (see :func:`~stratexplain.tasks.maze_demos.human_exits`).
    switch_window : (int, int)
        ``switcher``: the step at which it changes strategy is drawn uniformly from this range.
    long_pauses : (int, int, int)
        ``pauser``: number of long pauses, shortest and longest length (steps); their starts are
        drawn uniformly from the first 40 steps.
    layout : MazeLayout
    """

    def __init__(
        self,
        kind: str,
        strategy: Strategy | int | str,
        rng: np.random.Generator,
        rationality: float = 3.0,
        pause_prob: float = 0.04,
        max_pause: int = 4,
        detour_prob: float = 0.3,
        detour_radius: int = 3,
        slip_prob: float = 0.03,
        exit_temperature: float = 1.5,
        switch_window: tuple[int, int] = (2, 10),
        long_pauses: tuple[int, int, int] = (2, 6, 15),
        layout: MazeLayout = LAYOUT,
    ) -> None:
        self.kind = _check_partner(kind)
        self.explained = _check_strategy(strategy)
        self.rng = rng
        self.rationality = check_beta(rationality, "rationality")
        for name, value in (
            ("pause_prob", pause_prob),
            ("detour_prob", detour_prob),
            ("slip_prob", slip_prob),
        ):
            if not 0.0 <= value < 1.0:
                raise _fail(name, value, "a probability in [0, 1)")
        self.pause_prob, self.detour_prob, self.slip_prob = pause_prob, detour_prob, slip_prob
        self.max_pause = _check_int("max_pause", max_pause, 1)
        self.detour_radius = _check_int("detour_radius", detour_radius, 1)
        self.exit_temperature = check_beta(exit_temperature, "exit_temperature")
        self.layout = layout
        self.strategy = self.explained
        self.switch_at: int | None = None
        self.pause_starts: dict[int, int] = {}
        if self.kind == "random":
            self.strategy = STRATEGIES[int(rng.integers(len(STRATEGIES)))]
        elif self.kind == "switcher":
            lo, hi = switch_window
            self.switch_at = int(rng.integers(lo, hi + 1))
        elif self.kind == "pauser":
            n, lo, hi = long_pauses
            for start in rng.integers(0, 40, size=n):
                self.pause_starts[int(start)] = int(rng.integers(lo, hi + 1))
        self.exits: dict[str, int] = {}
        self.memory: dict[str, Any] = {"key": None, "pause": 0, "detour": None, "detour_steps": 0}
        self.adapted = 0

    def _sync_strategy(self, state: MazeState) -> None:
        if self.kind == "switcher" and self.switch_at is not None and state.t >= self.switch_at:
            if consistent_strategies(state) is None:
                others = [s for s in STRATEGIES if s != self.strategy]
                self.strategy = others[int(self.rng.integers(len(others)))]
            self.switch_at = None
        mask = consistent_strategies(state)
        if mask is not None and not mask[self.strategy]:
            # The game has become another strategy: go along with it.
            self.strategy = STRATEGIES[int(np.flatnonzero(mask)[0])]
            self.adapted += 1

    def act(self, state: MazeState) -> int:
        """The person's action in ``state``."""
        layout, rng, mem = self.layout, self.rng, self.memory
        self._sync_strategy(state)
        if state.t in self.pause_starts:
            mem["pause"] = max(mem["pause"], self.pause_starts[state.t])
        current = stage(self.strategy, state)
        if current == 2 and not self.exits:
            self.exits = human_exits(state, rng, self.exit_temperature, layout)
        p = _plan(self.strategy, state, self.exits, layout)["H"]
        open_doors = doors_open(state, layout)
        here, partner = state.h, state.r
        moves = available_moves(here, partner, open_doors, layout)
        key = (current, p.subgoal.name)
        if mem["key"] != key:
            mem["key"], mem["detour"] = key, None
            if not p.reached and rng.random() < self.detour_prob:
                mem["detour"], mem["detour_steps"] = self._detour_cell(here, partner), 0
        if mem["detour"] is not None and (
            mem["detour"] == here or mem["detour_steps"] > 3 * self.detour_radius
        ):
            mem["detour"] = None
        if mem["pause"] > 0:
            mem["pause"] -= 1
            return 0
        if mem["detour"] is None and (p.reached or p.waiting):
            if rng.random() < self.slip_prob and len(moves) > 1:
                return moves[1 + int(rng.integers(len(moves) - 1))][0]
            return 0
        if rng.random() < self.pause_prob:
            mem["pause"] = int(rng.integers(self.max_pause))
            return 0
        target = mem["detour"] if mem["detour"] is not None else p.path[-1]
        if mem["detour"] is not None:
            mem["detour_steps"] += 1
        field = _distances(target, open_doors, partner, layout, here)
        dist = [field.get(c, UNREACHABLE) for _, c in moves]
        best = min(dist)
        weights = [math.exp(-self.rationality * (d - best)) for d in dist]
        u = rng.random() * sum(weights)
        for (a, _), w in zip(moves, weights, strict=True):
            u -= w
            if u <= 0:
                return a
        return moves[-1][0]

    def _detour_cell(self, here: Cell, partner: Cell) -> Cell | None:
        avoid = set().union(*self.layout.pockets) | {partner, here}
        reach = distance_field(here, None, None, self.layout)
        options = sorted(c for c, d in reach.items() if d <= self.detour_radius and c not in avoid)
        return options[int(self.rng.integers(len(options)))] if options else None


def make_partner(
    kind: str, strategy: Strategy | int | str, seed: int = 0, **options: Any
) -> SimulatedHuman:
    """A :class:`SimulatedHuman` of ``kind`` (one of :data:`PARTNER_TYPES`) with its own seeded generator."""
    return SimulatedHuman(
        _check_partner(kind), _check_strategy(strategy), np.random.default_rng(seed), **options
    )


# ---------------------------------------------------------------------------------------- games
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
        The kind of person, one of :data:`PARTNER_TYPES`.
    seed : int
        Seed of the game (the person's and the robot's random choices): the same arguments give
        the same game.
    beta : float
        The rationality the robot's likelihood assumes (> 0).
    max_steps : int
        Step limit.
    robot_options, partner_options : dict, optional
        More settings of :class:`MazeRobot` and :class:`SimulatedHuman`.
    layout : MazeLayout

    Returns
    -------
    PartnerEpisode
        With ``info``: the robot's counts (``planner_steps``, ``landmark_steps``, ``yields``,
        ``pocket_waits``, ``switches``) and the person's ``adapted`` (times it went along with a
        strategy the game had become).

    Examples
    --------
    >>> from stratexplain.tasks.maze_partner import planner_landmarks
    >>> ep = play_episode(planner_landmarks(), "HJ1-RJ2", "follower", seed=0)
    >>> ep.success, ep.realised
    (True, 0)
    """
    strategy = _check_strategy(strategy)
    partner = _check_partner(partner)
    beta = check_beta(beta)
    max_steps = _check_int("max_steps", max_steps, 1)
    seed = _check_int("seed", seed, 0)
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
    :data:`PARTNER_TYPES`), so each game can be replayed alone with :func:`play_episode`.

    Returns
    -------
    records : DataFrame
        One row per game (:meth:`PartnerEpisode.to_record`) plus ``seconds`` (wall time of the game).
    episodes : list of PartnerEpisode
        The games themselves when ``keep`` (otherwise empty).
    """
    n_episodes = _check_int("n_episodes", n_episodes, 1)
    if n_episodes > 10_000:
        raise _fail("n_episodes", n_episodes, "at most 10000 per strategy and partner kind")
    seed = _check_int("seed", seed, 0)
    chosen = (
        list(STRATEGIES)
        if strategies is None
        else [_check_strategy(s, "strategies") for s in strategies]
    )
    kinds = [_check_partner(p) for p in partners]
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


def planner_landmarks(layout: MazeLayout = LAYOUT) -> RobotLandmarks:
    """Landmarks without data: each strategy's milestones when the strategy planner plays both seats.

    For examples and quick checks; the paper's robot uses the demonstrations' landmarks
    (:func:`robot_landmarks`). The states kept are the start and every state at which a player
    picks up a jewel, steps on a button or arrives on an exit.
    """
    states, first = [], []
    for s in STRATEGIES:
        state = initial_state(layout)
        kept = [state_to_vector(state)]
        for _ in range(200):
            plans = plan(s, state, layout=layout)
            result = step(
                state, (plans["H"].action, plans["R"].action), max_steps=1000, layout=layout
            )
            state = result.state
            kept.append(state_to_vector(state))
            if result.success:
                break
        traj = np.array(kept, dtype=np.int64)
        arr = traj[_milestones(traj, layout)]
        shows = [j for j, v in enumerate(arr) if _shows_strategy(v, layout)]
        states.append(arr)
        first.append(shows[0] if shows else -1)
    return RobotLandmarks(tuple(states), tuple(first), (None,) * len(STRATEGIES))


def _milestones(trajectory: np.ndarray, layout: MazeLayout) -> list[int]:
    """Step 0 and every step at which a player picks up a jewel or steps onto a button or an exit."""
    places = set(layout.buttons) | set(layout.exits)
    times = [0]
    for t in range(1, len(trajectory)):
        prev, now = trajectory[t - 1], trajectory[t]
        for rc, cc, jc in ((0, 1, 2), (3, 4, 5)):
            cell, before = (int(now[rc]), int(now[cc])), (int(prev[rc]), int(prev[cc]))
            if (now[jc] and not prev[jc]) or (cell in places and cell != before):
                times.append(t)
                break
    return times
