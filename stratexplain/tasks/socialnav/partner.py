"""Social navigation's robot partners (paper Sec. VII-B) and a simulated person among them.

In social navigation, finishing does not depend on coordinated actions, so, as in the paper, the
robots do not infer anything: the two robot agents roll out the feedback strategy of the explained
strategy cluster (the equilibrium of the cluster's representative game,
:math:`u_k = u^{ref}_k - P_k (x_k - x^{ref}_k) - \\alpha_k`), whatever the person does. The person's
agent is simulated too: it plays some cluster's feedback strategy for its own controls, with
Gaussian noise on them (:data:`PARTNER_TYPES`). Whether the person adhered to the explained
strategy is decided, as in the paper, by the strategy cluster its rolled-out trajectory belongs to:
the rolled-out game is given the latent strategy vector of the dataset's kind (its positions, its
states, or the closed-loop response of its feedback strategy from the common start), and the person
goes to the cluster whose centre, in the clustering's latent space and on the person's own
coordinates, is nearest (:func:`assign_cluster`).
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
from stratexplain.tasks.socialnav.dataset import game_latents, policy_response
from stratexplain.tasks.socialnav.game import CONTROL_DIM, N_AGENTS, NOMINAL, STATE_DIM

__all__ = [
    "PARTNER_TYPES",
    "NavigationGame",
    "StrategyPolicy",
    "assign_cluster",
    "cluster_policies",
    "play_navigation",
    "rollout_latent",
    "simulate_navigation",
    "unicycle_step",
]

PARTNER_TYPES: tuple[str, ...] = ("follower", "random", "switcher")
"""The simulated people: ``follower`` plays the explained cluster's strategy (with control noise);
``random`` plays a randomly drawn cluster's strategy without saying which; ``switcher`` starts with
the explained one and changes to another cluster's strategy half-way through the horizon."""


def unicycle_step(x: np.ndarray, u: np.ndarray, dt: float = 0.1, substeps: int = 2) -> np.ndarray:
    """One step of the three unicycles in numpy, ``substeps`` RK4 steps of ``dt / substeps`` (the
    same equations and integrator as :func:`stratexplain.tasks.socialnav.game.unicycle_dynamics`):
    per agent :math:`\\dot p_x = v\\cos\\psi, \\dot p_y = v\\sin\\psi, \\dot v = a_0,
    \\dot\\psi = a_1`."""
    a = np.asarray(u, dtype=float).reshape(N_AGENTS, CONTROL_DIM)

    def rates(state: np.ndarray) -> np.ndarray:
        s = state.reshape(N_AGENTS, STATE_DIM)
        return np.stack(
            [s[:, 2] * np.cos(s[:, 3]), s[:, 2] * np.sin(s[:, 3]), a[:, 0], a[:, 1]], axis=1
        ).reshape(-1)

    h = dt / substeps
    x = np.asarray(x, dtype=float)
    for _ in range(substeps):
        k1 = rates(x)
        k2 = rates(x + 0.5 * h * k1)
        k3 = rates(x + 0.5 * h * k2)
        k4 = rates(x + h * k3)
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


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


def rollout_latent(
    trajectory: np.ndarray,
    dataset: TrajectoryDataset,
    controls: np.ndarray | None = None,
    gains: np.ndarray | None = None,
) -> np.ndarray:
    """The latent strategy vector of a rolled-out game, of the kind the dataset's games have.

    Parameters
    ----------
    trajectory : array of shape (T, 12)
        The rolled-out game, as long as the dataset's games.
    dataset : TrajectoryDataset
        Solved games; ``metadata["latent"]`` names their latent (``"positions"`` when absent).
    controls : array of shape (T - 1, 6), optional
        The controls applied in the game (for the ``"response"`` latent).
    gains : array of shape (T - 1, 6, 12), optional
        Feedback gains to read the game as a feedback strategy about its own trajectory and
        controls (for ``"response"``): :func:`play_navigation` gives the explained strategy's, the
        only gains the robots know. The response then starts from ``metadata["response_start"]``.

    Returns
    -------
    ndarray, shape (d,)
    """
    kind = str(dataset.metadata.get("latent", "positions"))
    traj = np.asarray(trajectory, dtype=float)
    if kind in ("strategy", "policy", "policy_pca"):
        raise _fail(
            "dataset",
            f"games with the latent {kind!r} (raw gains)",
            "a latent that a rolled-out trajectory has: 'response', 'positions' or 'states'",
        )
    if kind != "response":
        return game_latents(traj[None], kind)[0]
    if controls is None or gains is None:
        raise _fail(
            "controls, gains",
            None,
            "the game's controls and feedback gains, to give it the 'response' latent",
        )
    start = dataset.metadata.get("response_start")
    response = policy_response(
        traj[None],
        np.asarray(controls, dtype=float)[None],
        np.asarray(gains, dtype=float)[None],
        start=None if start is None else np.asarray(start, dtype=float),
    )
    return game_latents(response, "positions")[0]


def assign_cluster(
    trajectory: np.ndarray,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    agent: int = 0,
    controls: np.ndarray | None = None,
    gains: np.ndarray | None = None,
) -> tuple[int, np.ndarray]:
    """The strategy cluster a rolled-out trajectory belongs to: the nearest cluster centre in the
    clustering's latent space, on one agent's coordinates.

    The game gets the latent of the dataset's kind (:func:`rollout_latent`); the distance to a
    centre :math:`z^*_c` is the root-mean-square over time of the agent's part of the latent
    (its position, or its state for the ``"states"`` latent), so the robots, who play the
    explained strategy by construction, do not decide.

    Parameters
    ----------
    trajectory : array of shape (T, 12)
    dataset, clusters
        The solved games and their strategy clusters (centres in the latent space).
    agent : int
        The agent (0, 1 or 2) whose part decides, the person's.
    controls, gains
        For the ``"response"`` latent, see :func:`rollout_latent`.

    Returns
    -------
    (int, ndarray)
        The nearest cluster and the root-mean-square distance of the agent's part of the latent to
        each cluster centre's (m for positions and responses).
    """
    agent = check_int("agent", agent, low=0, high=N_AGENTS - 1, what="an agent index")
    traj = np.asarray(trajectory, dtype=float)
    length = len(dataset.trajectories[0])
    if traj.shape != (length, N_AGENTS * STATE_DIM):
        raise _fail(
            "trajectory",
            f"an array of shape {traj.shape}",
            f"shape ({length}, 12) like the dataset's games",
        )
    z = rollout_latent(traj, dataset, controls=controls, gains=gains)
    centers = np.asarray(clusters.centers, dtype=float)
    if centers.shape[1] != z.size or z.size % (length * N_AGENTS):
        raise _fail(
            "clusters",
            f"centres of size {centers.shape[1]}",
            f"centres in the dataset's latent space (size {z.size})",
        )
    mine = z.reshape(length, N_AGENTS, -1)[:, agent]
    theirs = centers.reshape(len(centers), length, N_AGENTS, -1)[:, :, agent]
    rms = np.sqrt(((theirs - mine[None]) ** 2).sum(axis=2).mean(axis=1))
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
        RMS distance of the person's part of the game's latent to each cluster centre's
        (:func:`assign_cluster`).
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
    substeps: int = 2,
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
    substeps : int
        RK4 substeps per step (the game's 2).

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
        x = unicycle_step(x, u, dt, substeps)
        xs.append(x.copy())
        us.append(u)
    traj = np.array(xs)
    assigned, distances = assign_cluster(
        traj, dataset, clusters, human, controls=np.array(us), gains=robots.P
    )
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
