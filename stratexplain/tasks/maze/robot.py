"""The maze's robot partner and the landmarks it follows (paper Sec. VI-B).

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
  needs of it next (the strategy planner's subgoal, :func:`~stratexplain.tasks.maze.planner.plan`),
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

The people it plays with are in :mod:`~stratexplain.tasks.maze.people`, the games themselves in
:mod:`~stratexplain.tasks.maze.episodes`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd

from stratexplain._validation import check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters, cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import StrategyLandmarks
from stratexplain.partner import (
    DEFAULT_FLOOR,
    advance_landmark,
    bayes_update,
    boltzmann_probabilities,
    check_beta,
    check_floor,
    uniform_belief,
)
from stratexplain.pipeline import task_landmarks
from stratexplain.tasks.maze.demos import demonstrations
from stratexplain.tasks.maze.game import (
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
from stratexplain.tasks.maze.planner import (
    UNREACHABLE,
    Strategy,
    available_moves,
    cached_plan,
    choose_exits,
    consistent_strategies,
    distance_field,
    plan,
)
from stratexplain.tasks.maze.task import MazeTask, cluster_strategies_followed

__all__ = [
    "MazeRobot",
    "RobotLandmarks",
    "first_landmark_cells",
    "first_landmarks_by_name",
    "human_action_likelihood",
    "landmarks_from_demonstrations",
    "planner_landmarks",
    "robot_landmarks",
]

STRATEGIES: tuple[Strategy, ...] = tuple(Strategy)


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
    (:func:`~stratexplain.tasks.maze.task.cluster_strategies_followed`); when two clusters name the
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
    for c, followed in enumerate(cluster_strategies_followed(clusters, dataset)):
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
        The demonstrations (:func:`~stratexplain.tasks.maze.demos.demonstrations`).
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
    n = check_int("n_demonstrations", n_demonstrations, low=8)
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


def first_landmarks_by_name(
    landmarks: RobotLandmarks, layout: MazeLayout = LAYOUT
) -> dict[str, Cell]:
    """:func:`first_landmark_cells` keyed by each strategy's short name (``"HJ1-RJ2"``, ...).

    Examples
    --------
    >>> first_landmarks_by_name(planner_landmarks())
    {'HJ1-RJ2': (2, 8), 'RJ2-HJ1': (8, 6), 'RJ1-HJ2': (1, 4), 'HJ2-RJ1': (7, 1)}
    """
    cells = first_landmark_cells(landmarks, layout)
    return {s.short_name: cells[s] for s in STRATEGIES}


# ---------------------------------------------------------------------------------------- belief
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
    mask = consistent_strategies(state)
    if mask is not None and len(targets) == len(STRATEGIES):
        return mask.astype(float)
    cells = tuple((int(r), int(c)) for r, c in targets)
    return _action_probabilities(state.h, doors_open(state, layout), cells, beta, layout)[
        :, action
    ].copy()


# ---------------------------------------------------------------------------------------- moving
def _distances(
    target: Cell, open_doors: tuple[bool, bool], partner: Cell, layout: MazeLayout, here: Cell
) -> Mapping[Cell, int]:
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
        self.tolerance = check_int("tolerance", tolerance, low=0)
        self.patience = check_int("patience", patience, low=0)
        self.hysteresis = check_number("hysteresis", hysteresis, low=1)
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
        if _both_carried(next_state):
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
        sub = cached_plan(strategy, state, self.exits(state), layout)["R"].subgoal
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


def _both_carried(state: MazeState) -> bool:
    """Whether both jewels are carried (the players head for the exits)."""
    return state.h_jewel != NO_JEWEL and state.r_jewel != NO_JEWEL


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
