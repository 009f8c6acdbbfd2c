"""Strategy-conditioned policies :math:`\\pi(\\cdot \\mid s, z_i)` for strategy-critical states (appendix A).

Appendix A compares, at a state ``s``, the action distributions of the ``k`` strategy clusters.
Unless a task has closed-form policies (a solver's feedback strategies), they are estimated here
from each cluster's own trajectories, for any task, from two things the task provides:

- a discretisation of states, ``policy_states(states) -> (T, d)`` (default: the task's
  ``discretize``): the states at which the policies are compared;
- the action taken at every step, ``policy_actions(trajectory) -> (T - 1, m)``; for the maze, the
  change of both players' positions between two steps.

A task with a finite ``action_space`` (a sequence of the possible actions, rows like those of
``policy_actions``) gets categorical policies: the action frequencies of cluster ``i`` at each
discretised state, with additive (Dirichlet) smoothing of strength ``smoothing``,

.. math:: \\hat\\pi(a \\mid s, z_i) = \\frac{n_i(s, a) + \\alpha}{n_i(s) + \\alpha |A|}.

A task without one gets Gaussian policies: the mean and covariance of the actions that cluster
``i``'s trajectories take in the discretised state, shrunk toward the pooled actions of all
clusters with the weight of ``smoothing`` samples. Either way a cluster *has data* at ``s`` when
its trajectories take at least one action there; a state is scored only where at least two
clusters have data.

A task with ``strategy_policies(dataset, clusters)`` (one callable ``(state, step) ->
distribution`` per cluster) keeps them: each is evaluated at the first visit of every
discretised state by the clusters whose trajectories visit it.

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
from dataclasses import dataclass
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
    "estimate_gaussian_policies",
    "task_policies",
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
        ``"categorical"``, ``"gaussian"`` or ``"closed form"``.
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


def task_policies(
    task: Any,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    smoothing: float = DEFAULT_SMOOTHING,
) -> StatePolicies | None:
    """The strategy policies of a task: closed form, estimated from the clusters, or none.

    - ``strategy_policies(dataset, clusters)``: closed form (:func:`closed_form_policies`);
    - else ``policy_actions(trajectory)`` with a finite ``action_space``: categorical
      (:func:`estimate_categorical_policies`); without one, Gaussian
      (:func:`estimate_gaussian_policies`);
    - else None (the task has no critical states).

    The states are discretised by the task's ``policy_states`` (default: ``discretize``).
    """
    maker = getattr(task, "strategy_policies", None)
    actions = getattr(task, "policy_actions", None)
    if not (callable(maker) or callable(actions)):
        return None
    states = policy_discretization(task)
    if callable(maker):
        return closed_form_policies(dataset, clusters, list(maker(dataset, clusters)), states)
    space = getattr(task, "action_space", None)
    if space is not None:
        space = space() if callable(space) else space
        return estimate_categorical_policies(
            dataset, clusters, states, actions, space, smoothing=smoothing
        )
    return estimate_gaussian_policies(dataset, clusters, states, actions, smoothing=smoothing)
