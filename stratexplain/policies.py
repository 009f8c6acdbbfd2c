"""Strategy-conditioned policies :math:`\\pi(\\cdot \\mid s, z_i)` for strategy-critical states (appendix A).

Paper: App. A.
Guide: docs/critical-states.md.

Examples
--------
>>> from stratexplain.clustering import cluster_strategies
>>> from stratexplain.data import TrajectoryDataset
>>> up = [np.array([[0.0], [1.0], [2.0]])] * 3
>>> down = [np.array([[0.0], [-1.0], [-2.0]])] * 3
>>> ds = TrajectoryDataset(up + down, [[1.0]] * 3 + [[-1.0]] * 3, ("A",), ("A.x",))
>>> clusters = cluster_strategies(ds, k=2)
>>> moves = lambda t: np.diff(t, axis=0)
>>> model = estimate_categorical_policies(ds, clusters, lambda s: s, moves, [[-1.0], [1.0]])
>>> model.keys.ravel().tolist(), model.n_clusters_with_data().tolist()
([-2.0, -1.0, 0.0, 1.0, 2.0], [0, 1, 2, 1, 0])
>>> model.distributions(2)[0].probs  # at x = 0, the cluster that goes up
array([0.125, 0.875])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import as_discretization

__all__ = [
    "DEFAULT_SMOOTHING",
    "Categorical",
    "Distribution",
    "Gaussian",
    "StatePolicies",
    "StrategyPolicy",
    "closed_form_policies",
    "estimate_categorical_policies",
    "CountStatistics",
    "PolicyStatistics",
    "estimate_gaussian_policies",
    "first_visits",
    "has_strategy_policies",
    "member_policies",
    "member_statistics",
    "policy_statistics",
    "task_policies",
    "visit_counts",
]

DEFAULT_SMOOTHING = 0.5
"""The default smoothing strength: Dirichlet(1/2) (Jeffreys' prior, the Krichevsky-Trofimov
estimator) for categorical policies; half a pooled sample for Gaussian ones."""


@dataclass(frozen=True, eq=False)
class Categorical:
    """A distribution over a finite set of (joint) actions.

    Parameters
    ----------
    probs : array_like of shape (a,)
        Non-negative, summing to 1 (normalised on construction).
    """

    probs: np.ndarray

    def __post_init__(self) -> None:
        p = np.asarray(self.probs, dtype=float)
        if (
            p.ndim != 1
            or p.size == 0
            or np.any(p < 0)
            or not np.all(np.isfinite(p))
            or p.sum() <= 0
        ):
            raise ValueError(f"probs: got {p}; expected a non-negative, finite, non-zero vector")
        object.__setattr__(self, "probs", p / p.sum())


@dataclass(frozen=True, eq=False)
class Gaussian:
    """A multivariate normal distribution over continuous actions.

    Parameters
    ----------
    mean : array_like of shape (m,)
    cov : array_like of shape (m, m)
        Symmetric positive definite.
    """

    mean: np.ndarray
    cov: np.ndarray

    def __post_init__(self) -> None:
        mean = np.atleast_1d(np.asarray(self.mean, dtype=float))
        cov = np.atleast_2d(np.asarray(self.cov, dtype=float))
        if mean.ndim != 1 or cov.shape != (mean.size, mean.size):
            raise ValueError(
                f"cov: got shape {cov.shape}; expected ({mean.size}, {mean.size}) for a mean of size {mean.size}"
            )
        if not np.all(np.isfinite(mean)):
            raise ValueError(f"mean: got {mean}; expected finite numbers")
        if (
            not np.all(np.isfinite(cov))
            or not np.allclose(cov, cov.T)
            or np.any(np.linalg.eigvalsh(cov) <= 0)
        ):
            raise ValueError(
                "cov: got a matrix that is not symmetric positive definite; expected a covariance"
            )
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "cov", cov)


Distribution = Categorical | Gaussian
StrategyPolicy = Callable[[np.ndarray, int], Distribution]


@dataclass(frozen=True, eq=False)
class StatePolicies:
    """Every strategy cluster's action distribution at every discretised state where it has data.

    Attributes
    ----------
    keys : ndarray of shape (n_keys, d)
        The distinct discretised states of the dataset.
    key_index : tuple of ndarray of int
        Per trajectory, the row of :attr:`keys` of each of its states, shape (T,).
    samples : ndarray of shape (n_keys, k)
        How many actions (categorical, Gaussian) or visits (closed form) of each cluster the
        distribution at each key rests on; 0 where the cluster has no data.
    source : str
        ``"categorical"``, ``"gaussian"``, ``"members"`` or ``"closed form"``.
    smoothing : float or None
        The smoothing strength of an estimate (None for closed-form policies).
    labels : ndarray of int, shape (l,)
        The cluster of each trajectory the policies were made from.
    by_key : tuple of dict
        Per key, ``{cluster: distribution}`` for the clusters with data there.
    """

    keys: np.ndarray
    key_index: tuple[np.ndarray, ...]
    samples: np.ndarray
    source: str
    smoothing: float | None
    labels: np.ndarray
    by_key: tuple[dict[int, Distribution], ...]

    @property
    def k(self) -> int:
        """Number of strategy clusters."""
        return int(self.samples.shape[1])

    def distributions(self, key: int) -> dict[int, Distribution]:
        """``{cluster: distribution}`` at row ``key`` of :attr:`keys`, for the clusters with data."""
        return self.by_key[int(key)]

    def n_clusters_with_data(self) -> np.ndarray:
        """Per key, the number of clusters with data there, shape (n_keys,)."""
        return (self.samples > 0).sum(axis=1)

    def table(self) -> pd.DataFrame:
        """One row per key: ``key`` (as text), ``n_clusters`` with data and ``samples_<i>``."""
        frame = pd.DataFrame(
            self.samples, columns=[f"samples_{i}" for i in range(self.k)], dtype=int
        )
        frame.insert(0, "n_clusters", self.n_clusters_with_data())
        frame.insert(0, "key", [_key_text(r) for r in self.keys])
        return frame


def _key_text(row: np.ndarray) -> str:
    values = np.asarray(row, dtype=float)
    if np.array_equal(values, np.round(values)):
        return str([int(v) for v in values])
    return np.array2string(values, precision=3, separator=", ", max_line_width=10_000)


def _check_inputs(dataset: TrajectoryDataset, clusters: StrategyClusters) -> None:
    if not isinstance(dataset, TrajectoryDataset):
        raise _fail("dataset", type(dataset).__name__, "a TrajectoryDataset")
    if not isinstance(clusters, StrategyClusters):
        raise _fail("clusters", type(clusters).__name__, "the StrategyClusters of the dataset")
    if len(clusters.labels) != len(dataset):
        raise _fail(
            "clusters",
            f"labels for {len(clusters.labels)} trajectories",
            f"one per trajectory of the dataset ({len(dataset)})",
        )


def _index_keys(
    dataset: TrajectoryDataset, states: Callable[[np.ndarray], np.ndarray]
) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """The distinct discretised states and, per trajectory, the key of each of its states."""
    feats = []
    for traj in dataset.trajectories:
        f = np.asarray(states(traj), dtype=float)
        if f.ndim != 2 or len(f) != len(traj):
            raise _fail(
                "policy_states",
                f"shape {f.shape} for a trajectory of {len(traj)} steps",
                f"({len(traj)}, d)",
            )
        feats.append(f)
    keys, inverse = np.unique(np.concatenate(feats), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    bounds = np.cumsum([0, *(len(f) for f in feats)])
    return keys, tuple(inverse[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True))


def _actions(
    dataset: TrajectoryDataset, actions: Callable[[np.ndarray], np.ndarray]
) -> list[np.ndarray]:
    out = []
    for traj in dataset.trajectories:
        a = np.asarray(actions(traj), dtype=float)
        if a.ndim == 1:
            a = a[:, None]
        if a.ndim != 2 or len(a) != len(traj) - 1:
            raise _fail(
                "policy_actions",
                f"shape {a.shape} for a trajectory of {len(traj)} steps",
                f"({len(traj) - 1}, m): the action between each pair of steps",
            )
        if not np.all(np.isfinite(a)):
            raise _fail("policy_actions", "non-finite actions", "finite numbers")
        out.append(a)
    return out


def estimate_categorical_policies(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    states: Callable[[np.ndarray], np.ndarray],
    actions: Callable[[np.ndarray], np.ndarray],
    action_space: Sequence[Sequence[float]] | np.ndarray,
    smoothing: float = DEFAULT_SMOOTHING,
) -> StatePolicies:
    """Each cluster's empirical action frequencies at each discretised state, smoothed.

    Parameters
    ----------
    dataset : TrajectoryDataset
    clusters : StrategyClusters
        Its strategy clusters; cluster ``i``'s policy is estimated from its members only.
    states : callable
        ``states(trajectory) -> (T, d)``, the discretisation the policies are compared on.
    actions : callable
        ``actions(trajectory) -> (T - 1, m)`` (or ``(T - 1,)``), the action at each step.
    action_space : sequence of actions
        Every possible action (rows of ``m`` values); the distributions are over these.
    smoothing : float
        ``alpha`` >= 0 of the additive smoothing; 0 gives the raw frequencies.

    Returns
    -------
    StatePolicies
        Cluster ``i`` has data at a state where its trajectories take at least one action.

    Raises
    ------
    ValueError
        For an action that is not in ``action_space``.
    """
    _check_inputs(dataset, clusters)
    alpha = check_number("smoothing", smoothing, low=0)
    space = np.asarray(action_space, dtype=float)
    if space.ndim == 1:
        space = space[:, None]
    if space.ndim != 2 or len(space) < 2:
        raise _fail("action_space", f"shape {space.shape}", "at least two actions, one per row")
    index = {tuple(r): i for i, r in enumerate(space.tolist())}
    if len(index) != len(space):
        raise _fail("action_space", "repeated actions", "distinct actions")
    keys, key_index = _index_keys(dataset, states)
    k, n_actions = clusters.k, len(space)
    counts = np.zeros((len(keys), k, n_actions))
    for traj_keys, acts, label in zip(
        key_index, _actions(dataset, actions), clusters.labels, strict=True
    ):
        if acts.shape[1] != space.shape[1]:
            raise _fail(
                "policy_actions",
                f"actions of {acts.shape[1]} values",
                f"{space.shape[1]} like the rows of action_space",
            )
        try:
            rows = [index[tuple(a)] for a in acts.tolist()]
        except KeyError as error:
            raise _fail(
                "policy_actions", f"the action {list(error.args[0])}", "one of action_space"
            ) from None
        np.add.at(counts, (traj_keys[:-1], int(label), rows), 1.0)
    samples = counts.sum(axis=2)
    dists = tuple(
        {int(i): Categorical(counts[key, i] + alpha) for i in np.flatnonzero(samples[key] > 0)}
        for key in range(len(keys))
    )
    return StatePolicies(
        keys, key_index, samples.astype(int), "categorical", alpha, clusters.labels.copy(), dists
    )


def estimate_gaussian_policies(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    states: Callable[[np.ndarray], np.ndarray],
    actions: Callable[[np.ndarray], np.ndarray],
    smoothing: float = DEFAULT_SMOOTHING,
) -> StatePolicies:
    """Per cluster, a Gaussian fitted to the actions its trajectories take in each discretised state.

    With ``n`` actions of mean :math:`\\bar a` and (biased) covariance :math:`S` in a state, the
    policy is :math:`\\mathcal N\\big((n \\bar a + \\kappa \\mu_0)/(n + \\kappa),\\;
    (n S + \\kappa \\Sigma_0)/(n + \\kappa)\\big)` with :math:`\\mu_0, \\Sigma_0` the mean and
    covariance of every action of the dataset and :math:`\\kappa` = ``smoothing``, so a state
    seen once still has a proper covariance.

    Parameters
    ----------
    dataset, clusters, states, actions
        As for :func:`estimate_categorical_policies`.
    smoothing : float
        ``kappa`` > 0, the weight of the pooled actions in pseudo-samples.

    Returns
    -------
    StatePolicies
    """
    _check_inputs(dataset, clusters)
    kappa = check_number("smoothing", smoothing, low=0, low_open=True)
    keys, key_index = _index_keys(dataset, states)
    acts = _actions(dataset, actions)
    widths = {a.shape[1] for a in acts}
    if len(widths) != 1:
        raise _fail("policy_actions", f"actions of sizes {sorted(widths)}", "one size")
    pooled = np.concatenate(acts)
    if len(pooled) < 2:
        raise _fail("dataset", f"{len(pooled)} actions", "at least 2 to fit Gaussian policies")
    mu0 = pooled.mean(axis=0)
    sigma0 = np.atleast_2d(np.cov(pooled, rowvar=False, bias=True))
    # Actions that never vary would give a singular covariance: a floor keeps it definite.
    floor = 1e-6 * max(float(np.trace(sigma0)) / len(sigma0), 1.0)
    sigma0 = sigma0 + floor * np.eye(len(sigma0))
    key_of = np.concatenate([tk[:-1] for tk in key_index])
    label_of = np.concatenate(
        [np.full(len(a), int(c)) for a, c in zip(acts, clusters.labels, strict=True)]
    )
    order = np.lexsort((label_of, key_of))
    groups = np.c_[key_of[order], label_of[order]]
    starts = np.flatnonzero(np.r_[True, np.any(groups[1:] != groups[:-1], axis=1)])
    ends = np.r_[starts[1:], len(order)]
    samples = np.zeros((len(keys), clusters.k), dtype=int)
    dists: list[dict[int, Distribution]] = [{} for _ in range(len(keys))]
    for a, b in zip(starts, ends, strict=True):
        key, c = int(groups[a, 0]), int(groups[a, 1])
        x = pooled[order[a:b]]
        n = len(x)
        mean = x.mean(axis=0)
        scatter = (x - mean).T @ (x - mean)
        cov = (scatter + kappa * sigma0) / (n + kappa)
        cov = 0.5 * (cov + cov.T)
        dists[key][c] = Gaussian((n * mean + kappa * mu0) / (n + kappa), cov)
        samples[key, c] = n
    return StatePolicies(
        keys, key_index, samples, "gaussian", kappa, clusters.labels.copy(), tuple(dists)
    )


def closed_form_policies(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    policies: Sequence[StrategyPolicy],
    states: Callable[[np.ndarray], np.ndarray] | None = None,
) -> StatePolicies:
    """Closed-form strategy policies, evaluated where the clusters' trajectories go.

    Each discretised state is represented by its first visit in the dataset (trajectory order,
    then time): its real state and step. Every cluster whose trajectories visit the discretised
    state has data there, and its policy is evaluated at that state and step.

    Parameters
    ----------
    dataset, clusters
    policies : sequence of callables
        ``policy(state, step) -> Categorical | Gaussian``, one per strategy cluster.
    states : callable, optional
        The discretisation (default: the raw states).

    Returns
    -------
    StatePolicies
        ``samples`` counts the visits of each cluster's trajectories.
    """
    _check_inputs(dataset, clusters)
    policies = list(policies)
    if len(policies) != clusters.k:
        raise _fail("policies", len(policies), f"one per strategy cluster ({clusters.k})")
    keys, key_index = _index_keys(dataset, as_discretization(states))
    samples = np.zeros((len(keys), clusters.k), dtype=int)
    first: dict[int, tuple[int, int]] = {}
    for j, (traj_keys, label) in enumerate(zip(key_index, clusters.labels, strict=True)):
        np.add.at(samples, (traj_keys, int(label)), 1)
        for t, key in enumerate(traj_keys.tolist()):
            first.setdefault(key, (j, t))
    dists: list[dict[int, Distribution]] = []
    for key in range(len(keys)):
        j, t = first[key]
        state = dataset.trajectories[j][t]
        dists.append({int(i): policies[i](state, t) for i in np.flatnonzero(samples[key] > 0)})
    return StatePolicies(
        keys, key_index, samples, "closed form", None, clusters.labels.copy(), tuple(dists)
    )


def policy_discretization(task: Any) -> Callable[[np.ndarray], np.ndarray]:
    """The discretisation a task's policies are compared on: ``policy_states``, else ``discretize``."""
    method = getattr(task, "policy_states", None)
    return method if callable(method) else as_discretization(task)


def has_strategy_policies(task: Any) -> bool:
    """Whether :func:`task_policies` makes policies for ``task`` (without making them)."""
    return any(
        callable(getattr(task, name, None))
        for name in ("member_actions", "strategy_policies", "policy_actions")
    )


def task_policies(
    task: Any,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    smoothing: float = DEFAULT_SMOOTHING,
) -> StatePolicies | None:
    """The strategy policies of a task: from its members' own policies, closed form, estimated
    from the clusters' actions, or none.

    - ``member_actions(dataset, states, steps)``: every trajectory's action at given states
      (each game's own strategy), Gaussian per cluster (:func:`member_policies`);
    - else ``strategy_policies(dataset, clusters)``: closed form (:func:`closed_form_policies`);
    - else ``policy_actions(trajectory)`` with a finite ``action_space``: categorical
      (:func:`estimate_categorical_policies`); without one, Gaussian
      (:func:`estimate_gaussian_policies`);
    - else None (the task has no critical states).

    The states are discretised by the task's ``policy_states`` (default: ``discretize``).
    """
    maker = getattr(task, "strategy_policies", None)
    actions = getattr(task, "policy_actions", None)
    members = getattr(task, "member_actions", None)
    if not has_strategy_policies(task):
        return None
    states = policy_discretization(task)
    if callable(members):
        return member_policies(dataset, clusters, members, states, smoothing=smoothing)
    if callable(maker):
        return closed_form_policies(dataset, clusters, list(maker(dataset, clusters)), states)
    space = getattr(task, "action_space", None)
    if space is not None:
        space = space() if callable(space) else space
        return estimate_categorical_policies(
            dataset, clusters, states, actions, space, smoothing=smoothing
        )
    return estimate_gaussian_policies(dataset, clusters, states, actions, smoothing=smoothing)


def member_policies(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    member_actions: Callable[[TrajectoryDataset, np.ndarray, np.ndarray], np.ndarray],
    states: Callable[[np.ndarray], np.ndarray],
    smoothing: float = DEFAULT_SMOOTHING,
    chunk: int = 2048,
) -> StatePolicies:
    """Gaussian policies from every member game's own strategy evaluated at each state.

    Where every trajectory carries its own policy (a solved game's feedback strategy), the
    policy of cluster ``i`` at a discretised state is the distribution of its members' actions
    there: each member's action at the state's first visit (state and step), with mean
    :math:`\\bar u_i` and (biased) covariance :math:`S_i` over the ``n_i`` members, shrunk toward
    the mean :math:`\\mu_s` and covariance :math:`\\Sigma_s` of all games' actions at that state
    with the weight of ``smoothing`` pseudo-members:
    :math:`\\mathcal N\\big((n_i \\bar u_i + \\kappa \\mu_s)/(n_i + \\kappa),\\;
    (n_i S_i + \\kappa \\Sigma_s)/(n_i + \\kappa)\\big)`.
    A cluster has data at a state its trajectories visit.

    Parameters
    ----------
    dataset, clusters
    member_actions : callable
        ``member_actions(dataset, states, steps) -> (l, K, m)``: every trajectory's action at each
        of ``K`` states (rows of ``states``, shape (K, n)) and steps (shape (K,)).
    states : callable
        The discretisation.
    smoothing : float
        ``kappa`` > 0.
    chunk : int
        States evaluated at a time (memory).

    Returns
    -------
    StatePolicies
        ``source`` ``"members"``; ``samples`` counts the visits of each cluster's trajectories.
    """
    _check_inputs(dataset, clusters)
    kappa = check_number("smoothing", smoothing, low=0, low_open=True)
    keys, key_index = _index_keys(dataset, as_discretization(states))
    visits = visit_counts(key_index, len(keys))
    samples = np.zeros((len(keys), clusters.k), dtype=int)
    for c in range(clusters.k):
        samples[:, c] = visits[clusters.labels == c].sum(axis=0)
    onehot = np.eye(clusters.k)[clusters.labels]
    dists: list[dict[int, Distribution]] = [{} for _ in range(len(keys))]
    first_states, first_steps = first_visits(dataset, key_index, len(keys))
    for a in range(0, len(keys), chunk):
        rows = np.arange(a, min(a + chunk, len(keys)))
        u = _member_actions(member_actions, dataset, first_states[rows], first_steps[rows])
        stats = member_statistics(u, rows, visits[:, rows], kappa)
        mean, cov = stats.gaussians(onehot.T[None])
        for r, key in enumerate(rows):
            for c in np.flatnonzero(samples[key] > 0):
                dists[key][int(c)] = Gaussian(mean[0, c, r], cov[0, c, r])
    return StatePolicies(
        keys, key_index, samples, "members", kappa, clusters.labels.copy(), tuple(dists)
    )


def visit_counts(key_index: Sequence[np.ndarray], n_keys: int) -> np.ndarray:
    """How often each trajectory visits each key, shape (l, n_keys)."""
    out = np.zeros((len(key_index), n_keys))
    for j, keys in enumerate(key_index):
        np.add.at(out[j], keys, 1.0)
    return out


def first_visits(
    dataset: TrajectoryDataset, key_index: Sequence[np.ndarray], n_keys: int
) -> tuple[np.ndarray, np.ndarray]:
    """The real state and step of each key's first visit (trajectory order, then time)."""
    n_state = dataset.trajectories[0].shape[1]
    states = np.full((n_keys, n_state), np.nan)
    steps = np.full(n_keys, -1, dtype=int)
    for j, keys in enumerate(key_index):
        new = np.flatnonzero(steps[keys] < 0)
        if len(new) == 0:
            continue
        # The first step of each key not yet seen in this trajectory.
        uniq, first = np.unique(keys[new], return_index=True)
        steps[uniq] = new[first]
        states[uniq] = dataset.trajectories[j][new[first]]
    return states, steps


def _member_actions(
    member_actions: Callable[..., np.ndarray],
    dataset: TrajectoryDataset,
    states: np.ndarray,
    steps: np.ndarray,
) -> np.ndarray:
    u = np.asarray(member_actions(dataset, states, steps), dtype=float)
    if u.ndim != 3 or u.shape[:2] != (len(dataset), len(states)):
        raise _fail(
            "member_actions",
            f"an array of shape {u.shape}",
            f"({len(dataset)}, {len(states)}, m): every trajectory's action at every state",
        )
    if not np.all(np.isfinite(u)):
        raise _fail("member_actions", "non-finite actions", "finite numbers")
    return u


def _gaussian_floor(cov: np.ndarray) -> np.ndarray:
    """``1e-6`` times the mean variance (at least 1e-6) on the diagonal, per covariance."""
    m = cov.shape[-1]
    scale = np.maximum(np.trace(cov, axis1=-2, axis2=-1) / m, 1.0)
    return cov + 1e-6 * scale[..., None, None] * np.eye(m)


@dataclass(frozen=True, eq=False)
class PolicyStatistics:
    """Additive statistics of every trajectory at some discretised states (Gaussian policies).

    Each cluster's policy at a state is a function of the sum of its members' statistics
    there, so the policies of every labelling of the trajectories (a permutation of the strategy
    labels, say) come from one matrix product of the labellings' one-hot matrices with
    :attr:`stats`: the policies are re-estimated from scratch, not re-used.

    Attributes
    ----------
    kind : str
        ``"gaussian"``: the count, the sum and the sum of outer products of the actions, taken
        about :attr:`center`.
    rows : ndarray of int, shape (K,)
        The rows of :attr:`StatePolicies.keys` the statistics are of.
    stats : ndarray of shape (l, K, d)
        Per trajectory and state: ``d = 1 + m + m^2`` moments.
    support : ndarray of shape (l, K)
        Positive where the trajectory gives its cluster data at the state.
    smoothing : float
        ``kappa``.
    prior_cov : ndarray of shape (K, m, m) or None
        The covariance the Gaussian policies are shrunk toward (their mean is shrunk toward the
        centre, 0 after centring).
    center : ndarray of shape (K, m) or None
        What the actions were centred on (no effect on the divergences).
    """

    kind: str
    rows: np.ndarray
    stats: np.ndarray
    support: np.ndarray
    smoothing: float
    prior_cov: np.ndarray | None = None
    center: np.ndarray | None = None

    @property
    def n_states(self) -> int:
        """``K``, the number of states."""
        return int(self.stats.shape[1])

    def subset(self, states: np.ndarray) -> PolicyStatistics:
        """The statistics of some of the states (positions ``0..K-1``)."""
        states = np.asarray(states, dtype=int)
        return replace(
            self,
            rows=self.rows[states],
            stats=self.stats[:, states],
            support=self.support[:, states],
            prior_cov=None if self.prior_cov is None else self.prior_cov[states],
            center=None if self.center is None else self.center[states],
        )

    def _sums(self, onehot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per labelling, cluster and state: the summed statistics and support."""
        b, k, n = onehot.shape
        flat = onehot.reshape(b * k, n)
        sums = (flat @ self.stats.reshape(n, -1)).reshape(b, k, self.n_states, -1)
        support = (flat @ self.support).reshape(b, k, self.n_states)
        return sums, support

    def gaussians(self, onehot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Means (b, k, K, m), about :attr:`center`, and covariances (b, k, K, m, m)."""
        if self.kind != "gaussian":
            raise _fail("kind", self.kind, "gaussian statistics")
        sums, _ = self._sums(onehot)
        return self._gaussian_params(sums, centered=False)

    def _gaussian_params(
        self, sums: np.ndarray, centered: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        assert self.prior_cov is not None
        m = self.prior_cov.shape[-1]
        n = sums[..., 0]
        s1 = sums[..., 1 : 1 + m]
        s2 = sums[..., 1 + m :].reshape(*sums.shape[:-1], m, m)
        kappa = self.smoothing
        denom = (n + kappa)[..., None]
        mean = s1 / denom
        safe_n = np.where(n > 0, n, 1.0)[..., None, None]
        scatter = s2 - s1[..., :, None] * s1[..., None, :] / safe_n
        cov = (scatter + kappa * self.prior_cov) / denom[..., None]
        cov = 0.5 * (cov + np.swapaxes(cov, -1, -2))
        if not centered and self.center is not None:
            mean = mean + self.center
        return mean, cov

    def criticality(self, labels: np.ndarray, k: int, min_clusters: int = 2) -> np.ndarray:
        """The mean pairwise KL divergence at every state, for each labelling.

        Parameters
        ----------
        labels : ndarray of int, shape (b, l)
            ``b`` labellings of the ``l`` trajectories into ``k`` clusters.
        k : int
        min_clusters : int
            Fewer clusters with data give NaN.

        Returns
        -------
        ndarray of shape (b, K)
            :math:`\\frac{1}{k_s^2}\\sum_{i,j} D_{KL}(\\pi_i \\| \\pi_j)` over the ``k_s`` clusters
            with data, as :func:`stratexplain.critical.mean_pairwise_kl` computes it.
        """
        onehot = np.swapaxes(np.eye(k)[np.asarray(labels, dtype=int)], 1, 2)
        sums, support = self._sums(onehot)
        w = (support > 0).astype(float)
        ks = w.sum(axis=1)
        total = self._gaussian_total(sums, w, ks)
        with np.errstate(invalid="ignore", divide="ignore"):
            value = np.maximum(total, 0.0) / ks**2
        return np.where(ks >= min_clusters, value, np.nan)

    def _gaussian_total(self, sums: np.ndarray, w: np.ndarray, ks: np.ndarray) -> np.ndarray:
        # sum_ij KL(N_i || N_j) = 1/2 [tr(sum_j P_j sum_i S_i) + sum_ij (mu_j - mu_i)' P_j (mu_j - mu_i)
        # - k_s^2 m]: the log-determinants cancel in the double sum.
        mean, cov = self._gaussian_params(sums)
        m = mean.shape[-1]
        prec = np.linalg.inv(cov)
        wm = w[..., None]
        p_sum = (wm[..., None] * prec).sum(axis=1)
        s_sum = (wm[..., None] * cov).sum(axis=1)
        m_sum = (wm * mean).sum(axis=1)
        c_sum = np.einsum("bkK,bkKi,bkKj->bKij", w, mean, mean)
        p_mu = np.einsum("bkKij,bkKj->bkKi", prec, mean)
        quad = (
            ks[:, None] * np.einsum("bkKi,bkKi->bkK", mean, p_mu)
            - 2.0 * np.einsum("bkKi,bKi->bkK", p_mu, m_sum)
            + np.einsum("bkKij,bKji->bkK", prec, c_sum)
        )
        trace = np.einsum("bKij,bKji->bK", p_sum, s_sum)
        return 0.5 * (trace + (w * quad).sum(axis=1) - ks**2 * m)


@dataclass(frozen=True, eq=False)
class CountStatistics:
    """Every trajectory's action counts at some discretised states (categorical policies).

    Only the (state, action) pairs some trajectory takes are stored; the actions no trajectory
    takes at a state all have the same smoothed probability in every cluster and enter the
    divergences in closed form. The counts of each cluster under any labelling are a
    ``bincount`` of the stored entries, so re-estimating the policies of thousands of labellings
    costs about the number of stored entries per labelling.

    Attributes
    ----------
    rows : ndarray of int, shape (K,)
        The rows of :attr:`StatePolicies.keys` the statistics are of.
    pair_state : ndarray of int, shape (P,)
        The state (``0..K-1``) of every stored pair, sorted.
    trajectory, pair, count : ndarray, shape (nnz,)
        The non-zero counts: trajectory, pair and how often.
    n_actions : int
        ``|A|``.
    smoothing : float
        ``alpha``.
    """

    rows: np.ndarray
    pair_state: np.ndarray
    trajectory: np.ndarray
    pair: np.ndarray
    count: np.ndarray
    n_actions: int
    smoothing: float
    kind: str = "categorical"

    @property
    def n_states(self) -> int:
        """``K``, the number of states."""
        return len(self.rows)

    def subset(self, states: np.ndarray) -> CountStatistics:
        """The statistics of some of the states (positions ``0..K-1``, ascending)."""
        states = np.asarray(states, dtype=int)
        new = np.full(self.n_states, -1)
        new[states] = np.arange(len(states))
        keep = new[self.pair_state] >= 0
        pair_new = np.cumsum(keep) - 1
        entry = keep[self.pair]
        return replace(
            self,
            rows=self.rows[states],
            pair_state=new[self.pair_state[keep]],
            trajectory=self.trajectory[entry],
            pair=pair_new[self.pair[entry]],
            count=self.count[entry],
        )

    def criticality(self, labels: np.ndarray, k: int, min_clusters: int = 2) -> np.ndarray:
        """The mean pairwise KL divergence at every state, for each labelling, shape (b, K).

        See :meth:`PolicyStatistics.criticality`.
        """
        labels = np.asarray(labels, dtype=int)
        b = len(labels)
        n_pairs = len(self.pair_state)
        flat = (np.arange(b)[:, None] * k + labels[:, self.trajectory]) * n_pairs + self.pair
        counts = np.bincount(
            flat.ravel(), weights=np.tile(self.count, b), minlength=b * k * n_pairs
        ).reshape(b, k, n_pairs)
        starts = np.flatnonzero(np.r_[True, self.pair_state[1:] != self.pair_state[:-1]])
        n = np.add.reduceat(counts, starts, axis=-1)  # (b, k, K)
        n_pairs_at = np.diff(np.r_[starts, n_pairs])
        rest = self.n_actions - n_pairs_at  # actions no trajectory takes there
        w = (n > 0).astype(float)
        ks = w.sum(axis=1)
        alpha, size = self.smoothing, self.n_actions
        denom = np.where(n > 0, n + alpha * size, 1.0)
        p = np.where(
            (n > 0)[..., self.pair_state], (counts + alpha) / denom[..., self.pair_state], 1 / size
        )
        p0 = np.where(n > 0, alpha / denom, 1 / size)

        def plogp(x: np.ndarray) -> np.ndarray:
            return np.where(x > 0, x * np.log(np.where(x > 0, x, 1.0)), 0.0)

        def logq(x: np.ndarray) -> np.ndarray:
            return np.log(np.maximum(x, 1e-12))

        # sum_ij KL(p_i || p_j) = k_s sum_i sum_a p_ia log p_ia - sum_a (sum_i p_ia)(sum_j log q_ja)
        own = np.add.reduceat(plogp(p), starts, axis=-1) + rest * plogp(p0)
        wp = w[..., self.pair_state]
        cross_pairs = (wp * p).sum(axis=1) * (wp * logq(p)).sum(axis=1)
        cross = np.add.reduceat(cross_pairs, starts, axis=-1) + rest * (w * p0).sum(axis=1) * (
            w * logq(p0)
        ).sum(axis=1)
        total = ks * (w * own).sum(axis=1) - cross
        with np.errstate(invalid="ignore", divide="ignore"):
            value = np.maximum(total, 0.0) / ks**2
        return np.where(ks >= min_clusters, value, np.nan)


def member_statistics(
    actions: np.ndarray, rows: np.ndarray, visits: np.ndarray, smoothing: float
) -> PolicyStatistics:
    """:class:`PolicyStatistics` of every trajectory's own action at ``K`` states.

    Parameters
    ----------
    actions : ndarray of shape (l, K, m)
        Every trajectory's action at each state.
    rows : ndarray of int, shape (K,)
    visits : ndarray of shape (l, K)
        A cluster has data where its trajectories visit.
    smoothing : float
        ``kappa``; the prior is all trajectories' actions at the state.
    """
    center = actions.mean(axis=0)
    x = actions - center
    n_traj, n_states, m = x.shape
    prior = _gaussian_floor(np.einsum("lKi,lKj->Kij", x, x) / n_traj)
    stats = np.concatenate(
        [
            np.ones((n_traj, n_states, 1)),
            x,
            (x[..., :, None] * x[..., None, :]).reshape(n_traj, n_states, -1),
        ],
        axis=-1,
    )
    return PolicyStatistics(
        "gaussian", np.asarray(rows), stats, np.asarray(visits, dtype=float), float(smoothing),
        prior, center,
    )  # fmt: skip


def policy_statistics(
    task: Any,
    dataset: TrajectoryDataset,
    model: StatePolicies,
    rows: np.ndarray,
) -> PolicyStatistics | CountStatistics | None:
    """The additive statistics behind a task's policies at ``rows`` of ``model.keys``.

    None for closed-form policies (``strategy_policies``), which carry no statistics: those are
    re-estimated by calling the task again.
    """
    rows = np.asarray(rows, dtype=int)
    n_traj = len(dataset)
    index = np.full(len(model.keys), -1)
    index[rows] = np.arange(len(rows))
    if model.source == "members":
        states, steps = first_visits(dataset, model.key_index, len(model.keys))
        u = _member_actions(task.member_actions, dataset, states[rows], steps[rows])
        visits = visit_counts(model.key_index, len(model.keys))[:, rows]
        return member_statistics(u, rows, visits, float(model.smoothing))
    if model.source not in ("categorical", "gaussian"):
        return None
    acts = _actions(dataset, task.policy_actions)
    if model.source == "categorical":
        space = task.action_space
        space = np.asarray(space() if callable(space) else space, dtype=float)
        if space.ndim == 1:
            space = space[:, None]
        lookup = {tuple(r): i for i, r in enumerate(space.tolist())}
        at_traj, at_state, at_action = [], [], []
        for j, (keys, a) in enumerate(zip(model.key_index, acts, strict=True)):
            at = index[keys[:-1]]
            keep = at >= 0
            at_traj.append(np.full(int(keep.sum()), j))
            at_state.append(at[keep])
            at_action.append(np.array([lookup[tuple(v)] for v in a[keep].tolist()], dtype=int))
        traj, state, action = (
            np.concatenate(x).astype(int) for x in (at_traj, at_state, at_action)
        )
        code = state * len(space) + action
        pairs, pair_of = np.unique(code, return_inverse=True)  # sorted by state, then action
        cell, count = np.unique(traj * len(pairs) + pair_of.ravel(), return_counts=True)
        return CountStatistics(
            rows=rows,
            pair_state=pairs // len(space),
            trajectory=cell // len(pairs),
            pair=cell % len(pairs),
            count=count.astype(float),
            n_actions=len(space),
            smoothing=float(model.smoothing),
        )
    pooled = np.concatenate(acts)
    mu0 = pooled.mean(axis=0)
    sigma0 = np.atleast_2d(np.cov(pooled, rowvar=False, bias=True))
    floor = 1e-6 * max(float(np.trace(sigma0)) / len(sigma0), 1.0)
    sigma0 = sigma0 + floor * np.eye(len(sigma0))
    m = len(mu0)
    stats = np.zeros((n_traj, len(rows), 1 + m + m * m))
    for j, (keys, a) in enumerate(zip(model.key_index, acts, strict=True)):
        at = index[keys[:-1]]
        keep = at >= 0
        x = a[keep] - mu0
        moments = np.c_[np.ones(len(x)), x, (x[:, :, None] * x[:, None, :]).reshape(len(x), -1)]
        np.add.at(stats[j], at[keep], moments)
    return PolicyStatistics(
        "gaussian", rows, stats, stats[..., 0], float(model.smoothing),
        np.broadcast_to(sigma0, (len(rows), m, m)).copy(), np.broadcast_to(mu0, (len(rows), m)).copy(),
    )  # fmt: skip
