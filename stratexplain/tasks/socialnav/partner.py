"""Social navigation's robot partners (paper Sec. VII-B) and a simulated person among them.

In social navigation, finishing does not depend on coordinated actions, so, as in the paper, the
robots do not infer anything: the two robot agents roll out the feedback strategy of the explained
strategy cluster (the equilibrium of the cluster's representative game,
:math:`u_k = u^{ref}_k - P_k (x_k - x^{ref}_k) - \\alpha_k`), whatever the person does. The person's
agent is simulated too: it plays some cluster's feedback strategy for its own controls, with
Gaussian noise on them (:data:`PARTNER_TYPES`). Whether the person adhered to the explained
strategy is decided, as in the paper, by the strategy cluster its rolled-out trajectory belongs to:
the cluster whose mean path of that agent (over the cluster's games) is nearest to the person's
path (:func:`assign_cluster`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice, check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.game import CONTROL_DIM, N_AGENTS, NOMINAL, STATE_DIM

__all__ = [
    "PARTNER_TYPES",
    "NavigationGame",
    "StrategyPolicy",
    "assign_cluster",
    "cluster_policies",
    "play_navigation",
    "simulate_navigation",
    "unicycle_step",
]

PARTNER_TYPES: tuple[str, ...] = ("follower", "random", "switcher")
"""The simulated people: ``follower`` plays the explained cluster's strategy (with control noise);
``random`` plays a randomly drawn cluster's strategy without saying which; ``switcher`` starts with
the explained one and changes to another cluster's strategy half-way through the horizon."""


def unicycle_step(x: np.ndarray, u: np.ndarray, dt: float = 0.1) -> np.ndarray:
    """One RK4 step of the three unicycles in numpy (the same equations as
    :func:`stratexplain.tasks.socialnav.game.unicycle_dynamics`): per agent
    :math:`\\dot p_x = v\\cos\\psi, \\dot p_y = v\\sin\\psi, \\dot v = a_0, \\dot\\psi = a_1`."""

    def rates(state: np.ndarray) -> np.ndarray:
        s = state.reshape(N_AGENTS, STATE_DIM)
        a = u.reshape(N_AGENTS, CONTROL_DIM)
        return np.stack(
            [s[:, 2] * np.cos(s[:, 3]), s[:, 2] * np.sin(s[:, 3]), a[:, 0], a[:, 1]], axis=1
        ).reshape(-1)

    k1 = rates(x)
    k2 = rates(x + 0.5 * dt * k1)
    k3 = rates(x + 0.5 * dt * k2)
    k4 = rates(x + dt * k3)
    return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@dataclass(frozen=True, eq=False)
class StrategyPolicy:
    """One strategy cluster's feedback strategy: the equilibrium of its representative game.

    Attributes
    ----------
    cluster : int
    game : int
        Index of the representative game in the dataset.
    xs : ndarray, shape (T + 1, 12)
    us : ndarray, shape (T, 6)
    P : ndarray, shape (T, 6, 12)
    alpha : ndarray, shape (T, 6)
    """

    cluster: int
    game: int
    xs: np.ndarray
    us: np.ndarray
    P: np.ndarray
    alpha: np.ndarray

    @property
    def horizon(self) -> int:
        """Number of steps T."""
        return len(self.us)

    def controls(self, x: np.ndarray, k: int, feedforward: bool = False) -> np.ndarray:
        """All players' controls :math:`u^{ref}_k - P_k (x - x^{ref}_k)` at step ``k``.

        With ``feedforward``, also :math:`- \\alpha_k` (the step a further solver iteration
        would take); without it (the default) the strategy reproduces the equilibrium ``xs``
        exactly from ``xs[0]``.
        """
        k = int(np.clip(k, 0, self.horizon - 1))
        u = self.us[k] - self.P[k] @ (np.asarray(x, dtype=float) - self.xs[k])
        return u - self.alpha[k] if feedforward else u


def cluster_policies(
    dataset: TrajectoryDataset, clusters: StrategyClusters
) -> tuple[StrategyPolicy, ...]:
    """The feedback strategy of every strategy cluster (from its representative game).

    Parameters
    ----------
    dataset : TrajectoryDataset
        Solved games (:func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`), whose extras hold
        ``xs``, ``us``, ``P`` and ``alpha``.
    clusters : StrategyClusters
        Their strategy clusters.
    """
    missing = [key for key in ("xs", "us", "P", "alpha") if key not in dataset.extras]
    if missing:
        raise _fail(
            "dataset",
            f"extras without {missing}",
            "solved games with their feedback strategies (solve_dataset)",
        )
    if len(clusters.labels) != len(dataset):
        raise _fail(
            "clusters",
            f"labels for {len(clusters.labels)} games",
            f"one per game of the dataset ({len(dataset)})",
        )
    out = []
    for c, i in enumerate(clusters.representatives):
        i = int(i)
        out.append(StrategyPolicy(
            cluster=c, game=i, xs=np.asarray(dataset.extras["xs"][i], dtype=float),
            us=np.asarray(dataset.extras["us"][i], dtype=float), P=np.asarray(dataset.extras["P"][i], dtype=float),
            alpha=np.asarray(dataset.extras["alpha"][i], dtype=float),
        ))  # fmt: skip
    return tuple(out)


def _mean_paths(dataset: TrajectoryDataset, clusters: StrategyClusters, agent: int) -> np.ndarray:
    paths = np.stack(
        [
            np.asarray(t, dtype=float).reshape(len(t), N_AGENTS, STATE_DIM)[:, agent, :2]
            for t in dataset.trajectories
        ]
    )
    return np.stack([paths[clusters.members(c)].mean(axis=0) for c in range(clusters.k)])


def assign_cluster(
    trajectory: np.ndarray, dataset: TrajectoryDataset, clusters: StrategyClusters, agent: int = 0
) -> tuple[int, np.ndarray]:
    """The strategy cluster a rolled-out trajectory belongs to, judged by one agent's path.

    Parameters
    ----------
    trajectory : array of shape (T + 1, 12)
    dataset, clusters
        The solved games and their strategy clusters.
    agent : int
        The agent (0, 1 or 2) whose path decides, the person's.

    Returns
    -------
    (int, ndarray)
        The nearest cluster and the root-mean-square distance (m) of the path to each cluster's
        mean path of that agent.
    """
    agent = check_int("agent", agent, low=0, high=N_AGENTS - 1, what="an agent index")
    traj = np.asarray(trajectory, dtype=float)
    means = _mean_paths(dataset, clusters, agent)
    if traj.shape != (means.shape[1], N_AGENTS * STATE_DIM):
        raise _fail(
            "trajectory",
            f"an array of shape {traj.shape}",
            f"shape ({means.shape[1]}, 12) like the dataset's games",
        )
    path = traj.reshape(len(traj), N_AGENTS, STATE_DIM)[:, agent, :2]
    rms = np.sqrt(((means - path[None]) ** 2).sum(axis=2).mean(axis=1))
    return int(np.argmin(rms)), rms


@dataclass(frozen=True, eq=False)
class NavigationGame:
    """One social navigation game of the robots with a simulated person.

    Attributes
    ----------
    partner : str
    explained : int
        The cluster whose strategy the robots play (and that was explained to the person).
    played : int
        The cluster whose strategy the person played at the end.
    assigned : int
        The cluster the person's trajectory was assigned to.
    distances : ndarray, shape (k,)
        RMS distance of the person's path to each cluster's mean path (m).
    xs : ndarray, shape (T + 1, 12)
    us : ndarray, shape (T, 6)
    closest_approach : float
        Smallest distance between any two agents over the game (m).
    goal_distance : ndarray, shape (3,)
        Each agent's final distance to its goal (m).
    seed : int
    """

    partner: str
    explained: int
    played: int
    assigned: int
    distances: np.ndarray
    xs: np.ndarray
    us: np.ndarray
    closest_approach: float
    goal_distance: np.ndarray
    seed: int

    @property
    def adhered(self) -> bool:
        """Whether the person's trajectory belongs to the explained strategy's cluster."""
        return self.assigned == self.explained

    def to_record(self) -> dict[str, Any]:
        """The game as one flat row."""
        return {
            "partner": self.partner, "explained": self.explained, "played": self.played,
            "assigned": self.assigned, "adhered": self.adhered,
            "assignment_correct": self.assigned == self.played,
            "closest_approach": self.closest_approach,
            "person_goal_distance": float(self.goal_distance[0]), "seed": self.seed,
        }  # fmt: skip


def _check_partner(kind: Any) -> str:
    return str(check_choice("partner", kind, PARTNER_TYPES))


def play_navigation(
    policies: Sequence[StrategyPolicy],
    explained: int,
    partner: str = "follower",
    seed: int = 0,
    human: int = 0,
    control_noise: float = 0.3,
    start_noise: float = 0.1,
    goals: np.ndarray | None = None,
    dt: float = 0.1,
    dataset: TrajectoryDataset | None = None,
    clusters: StrategyClusters | None = None,
) -> NavigationGame:
    """Roll out one game: the robots play cluster ``explained``'s strategy, the person its own.

    Parameters
    ----------
    policies : sequence of StrategyPolicy
        Every cluster's feedback strategy (:func:`cluster_policies`).
    explained : int
        The cluster explained to the person and played by the robots.
    partner : str
        The kind of person, one of :data:`PARTNER_TYPES`.
    seed : int
        Seed of the person's choices, its control noise and the start's perturbation.
    human : int
        The person's agent (0, 1 or 2); the other two are robots.
    control_noise : float
        Standard deviation of the Gaussian noise on the person's controls (>= 0).
    start_noise : float
        Standard deviation (m) of the perturbation of the agents' start positions around the
        explained representative's start (>= 0).
    goals : array of shape (3, 2), optional
        The goals, for the final goal distances (default: the nominal scenario's).
    dt : float
        Integration step (s).
    dataset, clusters
        The solved games and their clusters, for the adherence assignment (required).

    Returns
    -------
    NavigationGame
    """
    partner = _check_partner(partner)
    k = len(policies)
    explained = check_int("explained", explained, low=0, high=k - 1, what="a strategy cluster")
    human = check_int("human", human, low=0, high=N_AGENTS - 1, what="an agent index")
    for name, value in (("control_noise", control_noise), ("start_noise", start_noise)):
        check_number(name, value, low=0)
    if dataset is None or clusters is None:
        raise _fail(
            "dataset",
            None,
            "the solved games and their clusters, to assign the person's trajectory",
        )
    if goals is None:
        goals = NOMINAL.goal_array
    rng = np.random.default_rng(seed)
    played = int(explained)
    switch_at: int | None = None
    others = [c for c in range(k) if c != explained]
    if partner == "random":
        played = int(rng.integers(k))
    elif partner == "switcher" and others:
        switch_at = policies[explained].horizon // 2
    robots = policies[explained]
    horizon = robots.horizon
    x = robots.xs[0].copy()
    x.reshape(N_AGENTS, STATE_DIM)[:, :2] += rng.normal(0.0, start_noise, size=(N_AGENTS, 2))
    noise = rng.normal(0.0, control_noise, size=(horizon, CONTROL_DIM))
    xs, us = [x.copy()], []
    mine = slice(CONTROL_DIM * human, CONTROL_DIM * (human + 1))
    for t in range(horizon):
        if switch_at is not None and t == switch_at:
            played = int(others[int(rng.integers(len(others)))])
        u = robots.controls(x, t)
        u[mine] = policies[played].controls(x, t)[mine] + noise[t]
        x = unicycle_step(x, u, dt)
        xs.append(x.copy())
        us.append(u)
    traj = np.array(xs)
    assigned, distances = assign_cluster(traj, dataset, clusters, human)
    pos = traj.reshape(len(traj), N_AGENTS, STATE_DIM)[..., :2]
    gaps = [
        np.linalg.norm(pos[:, i] - pos[:, j], axis=1).min()
        for i in range(N_AGENTS)
        for j in range(i + 1, N_AGENTS)
    ]
    order = [human] + [i for i in range(N_AGENTS) if i != human]
    goal_distance = np.linalg.norm(pos[-1] - np.asarray(goals, dtype=float), axis=1)[order]
    return NavigationGame(
        partner=partner, explained=int(explained), played=played, assigned=assigned, distances=distances,
        xs=traj, us=np.array(us), closest_approach=float(min(gaps)), goal_distance=goal_distance, seed=int(seed),
    )  # fmt: skip


def simulate_navigation(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    n_games: int = 20,
    partners: Sequence[str] = PARTNER_TYPES,
    seed: int = 0,
    keep: bool = False,
    **options: Any,
) -> tuple[pd.DataFrame, list[NavigationGame]]:
    """Play ``n_games`` seeded games for every strategy cluster and kind of person.

    Game ``i`` of cluster ``c`` and kind ``p`` is seeded with
    ``seed * 1_000_000 + 100_000 * c + 10_000 * p + i``.

    Returns
    -------
    records : DataFrame
        One row per game (:meth:`NavigationGame.to_record`).
    games : list of NavigationGame
        The games themselves when ``keep``.
    """
    check_int("n_games", n_games, low=1, high=10_000)
    kinds = [_check_partner(p) for p in partners]
    policies = cluster_policies(dataset, clusters)
    rows, kept = [], []
    for c in range(clusters.k):
        for p in kinds:
            for i in range(n_games):
                game_seed = (
                    int(seed) * 1_000_000 + 100_000 * c + 10_000 * PARTNER_TYPES.index(p) + i
                )
                game = play_navigation(
                    policies, c, p, seed=game_seed, dataset=dataset, clusters=clusters, **options
                )
                rows.append(game.to_record())
                if keep:
                    kept.append(game)
    return pd.DataFrame(rows), kept
