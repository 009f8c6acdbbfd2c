"""The maze's robot partner (paper Sec. VI-B): it knows the strategies only through their landmarks.

Paper: Sec. VI-B.
Guide: docs/robot-partner.md.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice, check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters, cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import StrategyLandmarks
from stratexplain.partner import (
    DEFAULT_FLOOR,
    bayes_update,
    check_beta,
    check_floor,
)
from stratexplain.pipeline import TaskLandmarks, task_landmarks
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
)
from stratexplain.tasks.maze.task import MazeTask

__all__ = [
    "BELIEF_LANDMARKS",
    "UNREACHABLE",
    "MazeRobot",
    "RobotLandmarks",
    "example_landmarks",
    "first_landmark_cells",
    "first_landmarks_by_name",
    "human_action_likelihood",
    "landmarks_from_demonstrations",
    "robot_landmarks",
]

UNREACHABLE = 10_000
"""The distance the robot's geometry gives to a cell it cannot reach."""

BELIEF_LANDMARKS: tuple[str, ...] = ("next", "first")
"""Which landmark of each cluster the belief's likelihood uses (see :class:`MazeRobot`)."""


# ---------------------------------------------------------------------------------------- landmarks
@dataclass(frozen=True, eq=False)
class RobotLandmarks:
    """What the robot knows of the strategies: each strategy cluster's landmark states, in order.

    Attributes
    ----------
    states : tuple of ndarray
        ``states[i]``: cluster ``i``'s landmark states in temporal order, an int array of shape
        ``(n_i, 6)`` (maze state vectors ``H.row, H.col, H.jewel, R.row, R.col, R.jewel``).
    clusters : tuple of int
        ``clusters[i]``: the strategy cluster (of the clustering) that ``states[i]`` came from.
    kinds : tuple of tuple of str
        The pipeline's kind of each landmark (``"critical"`` or ``"landmark"``), ``""`` where the
        pipeline did not say.

    Examples
    --------
    >>> empty = RobotLandmarks.empty()
    >>> empty.k, empty.to_frame().empty
    (0, True)
    """

    states: tuple[np.ndarray, ...]
    clusters: tuple[int, ...]
    kinds: tuple[tuple[str, ...], ...] = ()

    def __post_init__(self) -> None:
        states = []
        for i, arr in enumerate(self.states):
            a = np.asarray(arr)
            if a.ndim != 2 or a.shape[1] != 6 or not np.array_equal(a, np.round(a)):
                raise _fail(
                    f"states[{i}]", f"an array of shape {a.shape}", "integer state vectors (n, 6)"
                )
            a = a.astype(np.int64)
            a.setflags(write=False)
            states.append(a)
        object.__setattr__(self, "states", tuple(states))
        clusters = tuple(int(c) for c in self.clusters)
        if len(clusters) != len(states):
            raise _fail("clusters", list(clusters), f"one cluster id per sequence ({len(states)})")
        object.__setattr__(self, "clusters", clusters)
        kinds = self.kinds or tuple(("",) * len(a) for a in states)
        kinds = tuple(tuple(str(x) for x in row) for row in kinds)
        if [len(row) for row in kinds] != [len(a) for a in states]:
            raise _fail("kinds", [len(row) for row in kinds], "one kind per landmark")
        object.__setattr__(self, "kinds", kinds)

    @property
    def k(self) -> int:
        """The number of strategy clusters."""
        return len(self.states)

    @classmethod
    def empty(cls) -> RobotLandmarks:
        """No landmarks at all: a robot given these only heads for the task's final goal."""
        return cls((), ())

    def permuted(self, order: Sequence[int]) -> RobotLandmarks:
        """The same landmarks with the clusters in another order: entry ``i`` is ``order[i]``."""
        order = [int(i) for i in order]
        if sorted(order) != list(range(self.k)):
            raise _fail("order", order, f"a permutation of 0..{self.k - 1}")
        return RobotLandmarks(
            tuple(self.states[i] for i in order),
            tuple(self.clusters[i] for i in order),
            tuple(self.kinds[i] for i in order),
        )

    def to_frame(self) -> pd.DataFrame:
        """One row per landmark: index, cluster, order, kind, each player's cell and jewel."""
        rows = [
            {
                "index": i, "cluster": self.clusters[i], "order": j + 1,
                "kind": self.kinds[i][j],
                "H": (int(v[0]), int(v[1])), "H.jewel": int(v[2]),
                "R": (int(v[3]), int(v[4])), "R.jewel": int(v[5]),
            }
            for i in range(self.k)
            for j, v in enumerate(self.states[i])
        ]  # fmt: skip
        columns = ["index", "cluster", "order", "kind", "H", "H.jewel", "R", "R.jewel"]
        return pd.DataFrame(rows, columns=columns)


def robot_landmarks(
    landmarks: StrategyLandmarks | TaskLandmarks | Any, layout: MazeLayout = LAYOUT
) -> RobotLandmarks:
    """The robot's knowledge: each strategy cluster's landmark states from the pipeline.

    Parameters
    ----------
    landmarks : StrategyLandmarks, TaskLandmarks or StrategyExplanations
        The landmarks of :func:`stratexplain.pipeline.task_landmarks` (or of
        :func:`stratexplain.explain.explain_strategies`), the strategy-critical state first where
        the pipeline found one.
    layout : MazeLayout

    Returns
    -------
    RobotLandmarks
        One sequence per strategy cluster, in the clusters' order; each state rounded to the
        maze's cells and checked to be a state of the maze.
    """
    found = landmarks
    if not isinstance(found, StrategyLandmarks):
        found = getattr(landmarks, "landmarks", None)
    if not isinstance(found, StrategyLandmarks):
        raise _fail(
            "landmarks",
            type(landmarks).__name__,
            "the StrategyLandmarks of task_landmarks (or a result holding them as .landmarks)",
        )
    states, kinds, clusters = [], [], []
    for c in found.strategies:
        chosen = found.for_strategy(c)
        arr = np.array([np.round(lm.state) for lm in chosen], dtype=np.int64).reshape(-1, 6)
        for j, vec in enumerate(arr):
            try:
                state_from_vector(vec, layout=layout)
            except ValueError as error:
                raise _fail(
                    "landmarks", f"landmark {j + 1} of cluster {c}: {vec.tolist()}", str(error)
                ) from None
        states.append(arr)
        kinds.append(tuple(str(getattr(lm, "kind", "") or "") for lm in chosen))
        clusters.append(int(c))
    return RobotLandmarks(tuple(states), tuple(clusters), tuple(kinds))


def landmarks_from_demonstrations(
    n_demonstrations: int = 200,
    seed: int = 0,
    k: int | None = None,
    k_range: Sequence[int] = range(2, 9),
    n_state_clusters: int | None = None,
    min_coverage: float = 0.95,
    layout: MazeLayout = LAYOUT,
) -> tuple[RobotLandmarks, TrajectoryDataset, StrategyClusters, TaskLandmarks]:
    """The pipeline up to the robot: demonstrations, strategy clusters, landmarks.

    Parameters
    ----------
    n_demonstrations, seed : int
        The demonstrations (the maze task's ``dataset``).
    k, k_range
        The strategy clustering (:func:`~stratexplain.clustering.cluster_strategies`; unless
        given, the k of ``k_range`` with the best silhouette among those that leave at least two
        games in every cluster, as landmarks need).
    n_state_clusters, min_coverage
        The landmarks (:func:`~stratexplain.pipeline.task_landmarks`; ``n_state_clusters``
        defaults to the task's).
    layout : MazeLayout

    Returns
    -------
    (RobotLandmarks, TrajectoryDataset, StrategyClusters, TaskLandmarks)
        The robot's landmarks and what they were computed from.
    """
    n = check_int("n_demonstrations", n_demonstrations, low=8)
    task = MazeTask(layout)
    dataset = task.dataset(n, seed=seed)
    ks = [v for v in k_range if 2 <= v <= n - 1]
    clusters = cluster_strategies(dataset, k=k, k_range=ks, seed=seed, min_cluster_size=2)
    found = task_landmarks(
        task,
        dataset,
        clusters,
        n_state_clusters=n_state_clusters,
        min_coverage=min_coverage,
        seed=seed,
    )
    return robot_landmarks(found, layout), dataset, clusters, found


@lru_cache(maxsize=8)
def example_landmarks(n_demonstrations: int = 40, seed: int = 0) -> RobotLandmarks:
    """The landmarks of a small seeded demonstration set, for examples and quick checks (cached).

    :func:`landmarks_from_demonstrations` with ``n_demonstrations`` games.
    """
    return landmarks_from_demonstrations(n_demonstrations, seed=seed)[0]


def first_landmark_cells(landmarks: RobotLandmarks) -> tuple[Cell | None, ...]:
    """The human's cell in each cluster's first landmark (None for a cluster without landmarks)."""
    return tuple((int(arr[0, 0]), int(arr[0, 1])) if len(arr) else None for arr in landmarks.states)


def first_landmarks_by_name(
    landmarks: RobotLandmarks, names: Sequence[str] | None = None
) -> dict[str, Cell | None]:
    """:func:`first_landmark_cells` keyed by each cluster's name (default ``"cluster <id>"``)."""
    if names is None:
        names = [f"cluster {c}" for c in landmarks.clusters]
    if len(names) != landmarks.k:
        raise _fail("names", list(names), f"one name per cluster ({landmarks.k})")
    return dict(zip(names, first_landmark_cells(landmarks), strict=True))


# ---------------------------------------------------------------------------------------- geometry
@dataclass(frozen=True, eq=False)
class _Geometry:
    """The maze as the robot sees it: free cells, all-pairs distances, where each action leads."""

    layout: MazeLayout
    cells: tuple[Cell, ...]
    index: dict[Cell, int]
    dist: np.ndarray  # (n, n) steps with every door open (the doors are the humans' to open)
    moves: dict[tuple[bool, bool], np.ndarray]  # (n, 5): the cell index each action leads to
    neighbours: tuple[tuple[int, ...], ...]
    pocket_of: np.ndarray  # (n,): the pocket a cell belongs to, -1 outside
    jewels: tuple[int, int]
    buttons: tuple[int, int]
    exits: tuple[int, int]

    def bfs(self, goal: int, avoid: int | None = None) -> np.ndarray:
        """Steps from every cell to ``goal`` (every door open), keeping out of ``avoid``."""
        out = np.full(len(self.cells), UNREACHABLE, dtype=np.int64)
        out[goal] = 0
        queue = deque([goal])
        while queue:
            c = queue.popleft()
            for nb in self.neighbours[c]:
                if nb != avoid and out[nb] == UNREACHABLE:
                    out[nb] = out[c] + 1
                    queue.append(nb)
        return out


@lru_cache(maxsize=8)
def _geometry(layout: MazeLayout) -> _Geometry:
    cells = tuple(sorted(layout.free_cells))
    index = {c: i for i, c in enumerate(cells)}
    neighbours = tuple(
        tuple(
            index[(r + dr, c + dc)]
            for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1))
            if (r + dr, c + dc) in index
        )
        for r, c in cells
    )
    moves = {}
    for d1 in (False, True):
        for d2 in (False, True):
            arr = np.array(
                [
                    [index[legal_move(c, a, (d1, d2), layout)] for a in sorted(ACTIONS)]
                    for c in cells
                ],
                dtype=np.int64,
            )
            arr.setflags(write=False)
            moves[(d1, d2)] = arr
    pocket_of = np.full(len(cells), -1, dtype=np.int64)
    for p, pocket in enumerate(layout.pockets):
        for c in pocket:
            pocket_of[index[c]] = p
    geo = _Geometry(
        layout=layout,
        cells=cells,
        index=index,
        dist=np.empty((0, 0)),
        moves=moves,
        neighbours=neighbours,
        pocket_of=pocket_of,
        jewels=(index[layout.jewels[0]], index[layout.jewels[1]]),
        buttons=(index[layout.buttons[0]], index[layout.buttons[1]]),
        exits=(index[layout.exits[0]], index[layout.exits[1]]),
    )
    dist = np.stack([geo.bfs(g) for g in range(len(cells))], axis=1)  # dist[x, g]
    dist.setflags(write=False)
    object.__setattr__(geo, "dist", dist)
    return geo


@lru_cache(maxsize=20_000)
def _avoiding(layout: MazeLayout, goal: int, avoid: int) -> np.ndarray:
    field = _geometry(layout).bfs(goal, avoid)
    field.setflags(write=False)
    return field


@lru_cache(maxsize=4096)
def _part_field(layout: MazeLayout, cell: int, need: int, carried: int) -> np.ndarray | None:
    """Steps from every cell to a part ``(cell, need)`` for a player carrying ``carried``.

    Through the jewel's cell first when the part carries a jewel the player does not hold yet;
    None when the player can no longer get there (it carries another jewel, or one the part
    does not carry). Whether the partner holds that jewel is checked by the caller.
    """
    geo = _geometry(layout)
    if carried == need:
        return geo.dist[:, cell]
    if carried == NO_JEWEL and need != NO_JEWEL:
        j = geo.jewels[need - 1]
        field = geo.dist[:, j] + geo.dist[j, cell]
        field.setflags(write=False)
        return field
    return None


def _parts(states: np.ndarray, geo: _Geometry) -> tuple[tuple[int, int, int, int], ...]:
    """Each landmark as (H cell index, H jewel, R cell index, R jewel)."""
    return tuple(
        (geo.index[(int(v[0]), int(v[1]))], int(v[2]), geo.index[(int(v[3]), int(v[4]))], int(v[5]))
        for v in states
    )


def _continues(hj: int, rj: int, h_jewel: int, r_jewel: int, in_phase: bool) -> bool:
    """Whether a cluster's next landmark, with jewels ``(hj, rj)``, follows on from the jewels
    carried now: it carries them, or them and one more picked up while some landmark of the
    cluster carries exactly the jewels carried now (``in_phase``)."""
    if (hj, rj) == (h_jewel, r_jewel):
        return True
    h_picks = h_jewel == NO_JEWEL and hj != NO_JEWEL and rj == r_jewel
    r_picks = r_jewel == NO_JEWEL and rj != NO_JEWEL and hj == h_jewel
    return (h_picks or r_picks) and in_phase


def _part_target(
    layout: MazeLayout, cell: int, need: int, carried: int, partner_carries: int
) -> np.ndarray | None:
    if need != NO_JEWEL and partner_carries == need:
        return None
    return _part_field(layout, cell, need, carried)


# ---------------------------------------------------------------------------------------- belief
def _as_part(target: Any, carried: int, layout: MazeLayout, name: str) -> tuple[int, int] | None:
    if target is None:
        return None
    values = tuple(int(v) for v in target)
    if len(values) == 2:
        cell, need = values, carried
    elif len(values) == 3:
        cell, need = values[:2], values[2]
    else:
        raise _fail(name, repr(target), "a cell (row, col), a part (row, col, jewel) or None")
    geo = _geometry(layout)
    if cell not in geo.index or need not in (0, 1, 2):
        raise _fail(name, repr(target), "a free cell of the maze (and a jewel 0, 1 or 2)")
    return geo.index[cell], need


@lru_cache(maxsize=200_000)
def _likelihood(
    layout: MazeLayout,
    here: int,
    carried: int,
    partner_carries: int,
    open_doors: tuple[bool, bool],
    action: int,
    parts: tuple[tuple[int, int] | None, ...],
    beta: float,
) -> np.ndarray:
    """``p(action | here; part_i)`` for every part: Boltzmann over minus the steps left.

    The same numbers as :func:`stratexplain.partner.boltzmann_probabilities` of the rewards
    ``-distance`` (every action of a part that cannot be reached at ``-inf``: 0), in plain floats
    for the five actions of one step. Cached (the maze has few states): the array is read-only.
    """
    geo = _geometry(layout)
    nxt = geo.moves[open_doors][here]
    out = np.zeros(len(parts))
    for i, part in enumerate(parts):
        field = None if part is None else _part_target(layout, *part, carried, partner_carries)
        if field is None:
            continue
        dist = field[nxt].tolist()
        best = min(dist)
        weights = [math.exp(-beta * (d - best)) for d in dist]
        out[i] = weights[action] / math.fsum(weights)
    out.setflags(write=False)
    return out


def human_action_likelihood(
    state: MazeState,
    action: int,
    targets: Sequence[Any],
    beta: float,
    layout: MazeLayout = LAYOUT,
) -> np.ndarray:
    """:math:`p(a_H \\mid s_H; l_i)` for every cluster ``i``: the Boltzmann likelihood of eq. 3.

    Each action leads the human to a cell (walls and doors as they are in ``state``; the robot is
    ignored). Its reward under cluster ``i`` is minus the number of steps that cell leaves to the
    human's part of the cluster's landmark, with every door open (the partner opens them),
    through the jewel's cell first when the part carries a jewel the human does not hold yet;
    :math:`p(a \\mid s; l_i) \\propto \\exp(\\beta\\, \\mathrm{reward})` over the five actions.
    A part the human can no longer reach (it carries another jewel, or the robot holds the part's
    jewel) is at an infinite distance from every cell: likelihood 0 for every action.

    Parameters
    ----------
    state : MazeState
        The state in which the human acted.
    action : int
        The human's action (0 stay, 1 up, 2 down, 3 left, 4 right).
    targets : sequence
        The human's part of each cluster's landmark: a cell ``(row, col)`` (with the jewel the
        human carries now), ``(row, col, jewel)``, or None for a cluster without one (every
        action then has likelihood 0).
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
    if isinstance(action, bool) or action not in ACTIONS:
        raise _fail(
            "action", repr(action), "an action in 0..4 (0 stay, 1 up, 2 down, 3 left, 4 right)"
        )
    geo = _geometry(layout)
    parts = [_as_part(t, state.h_jewel, layout, f"targets[{i}]") for i, t in enumerate(targets)]
    return _likelihood(
        layout,
        geo.index[state.h],
        state.h_jewel,
        state.r_jewel,
        doors_open(state, layout),
        int(action),
        tuple(parts),
        beta,
    ).copy()


# ---------------------------------------------------------------------------------------- robot
@dataclass(frozen=True, eq=False)
class _Tables:
    """A robot's landmarks as it uses them at every step (shared by robots with the same ones)."""

    parts: list[
        tuple[tuple[int, int, int, int], ...]
    ]  # per cluster: (H cell, H jewel, R cell, R jewel)
    phases: list[set[tuple[int, int]]]  # per cluster: the jewels carried in its landmarks
    rank: list[int]  # per cluster: its place when the landmark sequences are sorted
    near_h: np.ndarray  # (cells, landmarks): whether a cell is within tolerance of the H part
    near_r: np.ndarray
    lm_hj: np.ndarray  # (landmarks,): the jewels of every landmark of every cluster
    lm_rj: np.ndarray
    lm_of: list[tuple[int, int]]  # per landmark: (cluster, index in the cluster)
    # (H cell, R cell, H jewel, R jewel) -> per cluster, its last landmark both players are at
    reached: dict[tuple[int, int, int, int], tuple[int, ...]]


@lru_cache(maxsize=32)
def _tables(landmarks: RobotLandmarks, tolerance: int, layout: MazeLayout) -> _Tables:
    geo = _geometry(layout)
    for i, arr in enumerate(landmarks.states):
        for j, vec in enumerate(arr):
            try:
                state_from_vector(vec, layout=layout)
            except ValueError as error:
                raise _fail(
                    "landmarks", f"landmark {j + 1} of entry {i}: {vec.tolist()}", str(error)
                ) from None
    parts = [_parts(arr, geo) for arr in landmarks.states]
    table = np.array([lm for seq in parts for lm in seq], dtype=np.int64).reshape(-1, 4)
    near = geo.dist <= tolerance
    keys = [(len(a), tuple(a.ravel().tolist())) for a in landmarks.states]
    order = sorted(range(len(keys)), key=lambda i: keys[i])
    rank = [order.index(i) for i in range(len(keys))]
    return _Tables(
        parts=parts,
        phases=[{(lm[1], lm[3]) for lm in seq} for seq in parts],
        rank=rank,
        near_h=near[:, table[:, 0]],
        near_r=near[:, table[:, 2]],
        lm_hj=table[:, 1],
        lm_rj=table[:, 3],
        lm_of=[(i, m) for i, seq in enumerate(parts) for m in range(len(seq))],
        reached={},
    )


class MazeRobot:
    """The landmark-following robot partner with Bayesian inference over the strategy clusters.

    Parameters
    ----------
    landmarks : RobotLandmarks
        Each strategy cluster's landmarks (:func:`robot_landmarks`); :meth:`RobotLandmarks.empty`
        gives a robot that only heads for the task's final goal.
    beta : float
        Rationality of the human assumed by the likelihood (> 0).
    floor : float
        The belief's floor (see :func:`stratexplain.partner.update_belief`).
    prior : array of shape (k,), optional
        The belief at the start (default uniform).
    tolerance : int
        How near (in steps) a player must come to its part of a landmark to have reached it.
    hysteresis : float
        The robot changes the cluster it plays only when another one's belief exceeds the
        current one's by this factor (>= 1).
    pocket_wait : int
        Steps the human must have stood on a pocket's button before the robot enters the pocket.
    yield_after : int
        Blocked moves in a row after which the robot steps aside.
    fixed : int, optional
        Hold the belief on this cluster and never update it.
    belief_landmark : {"next", "first"}
        Which landmark of each cluster the likelihood measures the human's action against:
        ``"next"`` (default) the cluster's first landmark :math:`l_i^1` until both players have
        reached it, then its next one; ``"first"`` eq. 3 as the paper writes it, the first
        landmark :math:`l_i^1` for the whole game.
    seed : int
        Seed of the robot's own random choices (which way to step aside).
    layout : MazeLayout

    Notes
    -----
    Call :meth:`reset` with the first state, then at every step :meth:`act` with the state and
    :meth:`observe` with that state, the human's action and the next state. :attr:`belief` is the
    belief the next :meth:`act` uses and :attr:`followed` the cluster it plays (-1 without
    landmarks).
    """

    def __init__(
        self,
        landmarks: RobotLandmarks,
        beta: float = 2.0,
        floor: float = DEFAULT_FLOOR,
        prior: Sequence[float] | None = None,
        tolerance: int = 1,
        hysteresis: float = 1.5,
        pocket_wait: int = 2,
        yield_after: int = 2,
        fixed: int | None = None,
        belief_landmark: str = "next",
        seed: int = 0,
        layout: MazeLayout = LAYOUT,
    ) -> None:
        if not isinstance(landmarks, RobotLandmarks):
            raise _fail(
                "landmarks", type(landmarks).__name__, "RobotLandmarks (see robot_landmarks)"
            )
        self.landmarks = landmarks
        self.k = landmarks.k
        self.beta = check_beta(beta)
        self.floor = check_floor(floor)
        self.tolerance = check_int("tolerance", tolerance, low=0)
        self.hysteresis = check_number("hysteresis", hysteresis, low=1)
        self.pocket_wait = check_int("pocket_wait", pocket_wait, low=0)
        self.yield_after = check_int("yield_after", yield_after, low=1)
        self.belief_landmark = str(
            check_choice("belief_landmark", belief_landmark, BELIEF_LANDMARKS)
        )
        self.layout = layout
        self._geo = _geometry(layout)
        tables = _tables(landmarks, self.tolerance, layout)
        self._parts, self._phases, self._rank = tables.parts, tables.phases, tables.rank
        self._near_h, self._near_r = tables.near_h, tables.near_r
        self._lm_hj, self._lm_rj, self._lm_of = tables.lm_hj, tables.lm_rj, tables.lm_of
        self._reached = tables.reached
        if fixed is not None:
            fixed = check_int("fixed", fixed, low=0, high=max(self.k - 1, 0), what="a cluster")
            if self.k == 0:
                raise _fail("fixed", fixed, "no fixed cluster for a robot without landmarks")
        self.fixed = fixed
        if prior is None:
            self.prior = np.full(self.k, 1.0 / self.k) if self.k else np.empty(0)
        else:
            p = np.asarray(prior, dtype=float)
            if p.shape != (self.k,) or np.any(p < 0) or not np.isclose(p.sum(), 1.0):
                raise _fail(
                    "prior", np.round(p, 4).tolist(), f"a distribution over the {self.k} clusters"
                )
            self.prior = p
        if fixed is not None:
            self.prior = np.eye(self.k)[fixed]
        self.seed = int(seed)
        self.reset()

    # -- state ----------------------------------------------------------------------------
    def reset(self, state: MazeState | None = None) -> None:
        """Start a new game: the belief back to the prior, every pointer before the first landmark."""
        state = state or initial_state(self.layout)
        self.rng = np.random.default_rng(self.seed)
        self.belief = self.prior.copy()
        self.followed = self._top() if self.k else -1
        self.pointers = [-1] * self.k
        self._on_track = [True] * self.k
        self.human_on_button = [0, 0]
        self.blocked = 0
        self.last_action = 0
        self.counts = {
            "landmark_steps": 0,
            "goal_steps": 0,
            "holds": 0,
            "pocket_waits": 0,
            "yields": 0,
            "switches": 0,
        }
        self._advance(state)
        self._track_buttons(state)

    def _top(self) -> int:
        return max(range(self.k), key=lambda i: (self.belief[i], -self._rank[i]))

    def _follow(self) -> None:
        best = self._top()
        if (
            best != self.followed
            and self.belief[best] > self.hysteresis * self.belief[self.followed]
        ):
            self.followed = best
            self.counts["switches"] += 1

    def _track_buttons(self, state: MazeState) -> None:
        for i, b in enumerate(self.layout.buttons):
            self.human_on_button[i] = self.human_on_button[i] + 1 if state.h == b else 0

    # -- landmarks ------------------------------------------------------------------------
    def _advance(self, state: MazeState) -> None:
        """Move every cluster's pointer on: past the last landmark both players are at, then past
        the landmarks whose jewels the game can no longer have."""
        if not self.k:
            return
        geo = self._geo
        hj, rj = state.h_jewel, state.r_jewel
        key = (geo.index[state.h], geo.index[state.r], hj, rj)
        last = self._reached.get(key)
        if last is None:
            done = (
                self._near_h[key[0]]
                & self._near_r[key[1]]
                & (self._lm_hj == hj)
                & (self._lm_rj == rj)
            )
            found = [-1] * self.k
            for g in np.flatnonzero(done).tolist():
                c, m = self._lm_of[g]
                found[c] = max(found[c], m)
            last = self._reached[key] = tuple(found)
        for i, parts in enumerate(self._parts):
            if not parts:
                self._on_track[i] = False
                continue
            j = max(self.pointers[i], last[i])
            while j + 1 < len(parts) and not (
                hj in (NO_JEWEL, parts[j + 1][1]) and rj in (NO_JEWEL, parts[j + 1][3])
            ):
                j += 1
            self.pointers[i] = j
            nxt = parts[min(j + 1, len(parts) - 1)]
            # The game leaves a cluster's landmarks for good: jewels are never put down.
            self._on_track[i] = self._on_track[i] and _continues(
                nxt[1], nxt[3], hj, rj, (hj, rj) in self._phases[i]
            )

    def next_landmark(self, cluster: int) -> tuple[int, int, int, int] | None:
        """Cluster ``cluster``'s next landmark (cell indices and jewels).

        None after its last landmark, and when the cluster's landmarks cannot be followed from
        the jewels carried now (its next landmark is more than one pickup away).
        """
        j = self.pointers[cluster] + 1
        if j >= len(self._parts[cluster]):
            return None
        return self._parts[cluster][j] if self._on_track[cluster] else None

    def finished(self, cluster: int) -> bool:
        """Whether both players have reached cluster ``cluster``'s last landmark."""
        return self.pointers[cluster] == len(self._parts[cluster]) - 1 and self._on_track[cluster]

    # -- inference ------------------------------------------------------------------------
    def observe(self, state: MazeState, human_action: int, next_state: MazeState) -> np.ndarray:
        """Update the belief from the human's action in ``state`` (eq. 3); return the belief."""
        if self.k and self.fixed is None:
            parts = []
            for i, seq in enumerate(self._parts):
                if self.belief_landmark == "first":
                    lm = seq[0] if seq else None
                else:
                    lm = seq[-1] if self.finished(i) else self.next_landmark(i)
                parts.append(None if lm is None else (lm[0], lm[1]))
            lik = self._action_likelihood(state, human_action, parts)
            self.belief = bayes_update(self.belief, lik, self.floor)
            self._follow()
        moved = next_state.r != state.r
        self.blocked = self.blocked + 1 if (self.last_action != 0 and not moved) else 0
        self._advance(next_state)
        self._track_buttons(next_state)
        return self.belief

    def _action_likelihood(
        self, state: MazeState, human_action: int, parts: Sequence[tuple[int, int] | None]
    ) -> np.ndarray:
        """:math:`p(a_H \\mid s_H; \\text{part})` of the human's action for every human part
        ``(cell index, jewel)`` (None: likelihood 0), as :func:`human_action_likelihood`."""
        return _likelihood(
            self.layout,
            self._geo.index[state.h],
            state.h_jewel,
            state.r_jewel,
            doors_open(state, self.layout),
            int(human_action),
            tuple(parts),
            self.beta,
        )

    # -- acting ---------------------------------------------------------------------------
    def _goal_cell(self, state: MazeState) -> int:
        """The task's final goal: a jewel the human does not carry, then a free exit."""
        geo = self._geo
        here = geo.index[state.r]
        if state.r_jewel == NO_JEWEL:
            free = [j for j in (1, 2) if state.h_jewel != j]
            best = min(free, key=lambda j: (geo.dist[here, geo.jewels[j - 1]], j))
            return geo.jewels[best - 1]
        human = geo.index[state.h]
        options = [e for e in geo.exits if e != human]
        if self.followed >= 0 and len(self._parts[self.followed]):
            mine = self._parts[self.followed][-1][2]
            if mine in options:
                return mine
        return min(options, key=lambda e: (geo.dist[here, e], e))

    def _target_cell(self, state: MazeState) -> tuple[int, str]:
        if self.followed >= 0:
            lm = self.next_landmark(self.followed)
            if lm is not None:
                _, _, cell, need = lm
                if need == state.r_jewel:
                    return cell, "landmark"
                if state.r_jewel == NO_JEWEL and state.h_jewel != need:
                    return self._geo.jewels[need - 1], "landmark"
        return self._goal_cell(state), "goal"

    def act(self, state: MazeState) -> int:
        """The robot's action in ``state``."""
        geo, layout = self._geo, self.layout
        here, human = geo.index[state.r], geo.index[state.h]
        open_doors = doors_open(state, layout)
        for b in (0, 1):
            if here == geo.buttons[b] and geo.pocket_of[human] == b:
                self.counts["holds"] += 1
                self.last_action = 0
                return 0
        goal, mode = self._target_cell(state)
        self.counts[f"{mode}_steps"] += 1
        action = self._step_towards(here, goal, human, open_doors)
        nxt = int(geo.moves[open_doors][here, action])
        pocket = int(geo.pocket_of[nxt])
        if (
            pocket >= 0
            and geo.pocket_of[here] != pocket
            and self.human_on_button[pocket] < self.pocket_wait
        ):
            action = 0
            self.counts["pocket_waits"] += 1
        if self.blocked >= self.yield_after:
            moves = geo.moves[open_doors][here]
            options = [
                a for a in (1, 2, 3, 4)
                if moves[a] != here and moves[a] != human and geo.pocket_of[moves[a]] < 0
            ]  # fmt: skip
            if options:
                action = options[int(self.rng.integers(len(options)))]
                self.counts["yields"] += 1
            self.blocked = 0
        self.last_action = action
        return action

    def _step_towards(self, here: int, goal: int, human: int, open_doors: tuple[bool, bool]) -> int:
        """A step along a shortest path to ``goal`` around the human (stay when none is closer)."""
        geo = self._geo
        if here == goal:
            return 0
        field = _avoiding(self.layout, goal, human)
        if field[here] >= UNREACHABLE:
            field = geo.dist[:, goal]
        moves = geo.moves[open_doors][here]
        best, best_d = 0, field[here]
        for a in (1, 2, 3, 4):
            c = moves[a]
            if c != here and c != human and field[c] < best_d:
                best, best_d = a, field[c]
        if best == 0:
            # Only the human is in the way: walk into it (blocked), so the robot knows to yield.
            for a in (1, 2, 3, 4):
                if moves[a] == human and geo.dist[human, goal] < geo.dist[here, goal]:
                    return a
        return best
