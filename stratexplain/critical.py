r"""Strategy-critical states (paper, appendix A): where the strategy clusters' policies disagree.

A state is critical when the mean pairwise KL divergence of the clusters' action distributions
there exceeds a threshold and beats a permutation null of the strategy labels (Benjamini-Hochberg
over the scored states); each strategy's critical state is its first landmark.

Paper: App. A.
Guide: docs/critical-states.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import Landmark, StrategyLandmarks, as_discretization
from stratexplain.policies import (
    DEFAULT_SMOOTHING,
    Categorical,
    CountStatistics,
    Distribution,
    Gaussian,
    PolicyStatistics,
    StatePolicies,
    StrategyPolicy,
    closed_form_policies,
    has_strategy_policies,
    policy_discretization,
    policy_statistics,
    task_policies,
    visit_counts,
)

__all__ = [
    "DEFAULT_FDR",
    "DEFAULT_STOP_AFTER",
    "DEFAULT_THRESHOLD",
    "MIN_PERMUTATIONS",
    "Categorical",
    "CriticalStates",
    "Gaussian",
    "PermutationTest",
    "benjamini_hochberg",
    "critical_state_ablation",
    "default_permutations",
    "find_critical_states",
    "kl_divergence",
    "mean_pairwise_kl",
    "permutation_test",
    "relabelled",
    "strategy_criticality",
    "with_initial_landmarks",
]

DEFAULT_THRESHOLD = math.log(2.0)
"""The default criticality threshold ``t``: one bit (ln 2 nats).

The mean pairwise KL divergence bounds from above the mutual information between the strategy
(uniform over the clusters with data) and the action at the state, since
:math:`D_{KL}(\\pi_i \\| \\bar\\pi) \\le \\frac{1}{k}\\sum_j D_{KL}(\\pi_i \\| \\pi_j)` for the mixture
:math:`\\bar\\pi`. Below one bit, the action taken at a state says less about the strategy being
followed than it takes to tell two equally likely strategies apart for certain."""


DEFAULT_FDR = 0.05
"""The Benjamini-Hochberg level ``q`` over the scored states."""

MIN_PERMUTATIONS = 200
"""The fewest label permutations of the default test (:func:`default_permutations`)."""

DEFAULT_STOP_AFTER = 10
"""Exceedances after which a state is no longer permuted (Besag-Clifford, :func:`permutation_test`)."""


def kl_divergence(p: Distribution, q: Distribution, floor: float = 1e-12) -> float:
    """:math:`D_{KL}(p \\| q)` of two categorical or two Gaussian distributions.

    Parameters
    ----------
    p, q : Categorical or Gaussian
        Both of the same kind and size.
    floor : float
        Probabilities of ``q`` below this are raised to it, so that an action impossible under
        ``q`` gives a large but finite divergence.

    Notes
    -----
    Categorical: :math:`\\sum_a p_a \\log(p_a / q_a)`. Gaussian (closed form):
    :math:`\\tfrac12[\\operatorname{tr}(\\Sigma_q^{-1}\\Sigma_p) + (\\mu_q-\\mu_p)^T\\Sigma_q^{-1}(\\mu_q-\\mu_p)
    - m + \\ln(\\det\\Sigma_q / \\det\\Sigma_p)]`.

    Examples
    --------
    >>> kl_divergence(Categorical([0.5, 0.5]), Categorical([0.5, 0.5]))
    0.0
    >>> round(kl_divergence(Gaussian([0.0], [[1.0]]), Gaussian([1.0], [[1.0]])), 6)
    0.5
    """
    if isinstance(p, Categorical) and isinstance(q, Categorical):
        if p.probs.shape != q.probs.shape:
            raise ValueError(f"q: got {q.probs.size} actions; expected {p.probs.size} like p")
        mask = p.probs > 0
        qq = np.maximum(q.probs[mask], floor)
        # The floor can raise q above p for a near-impossible action; KL is never negative.
        return float(max(np.sum(p.probs[mask] * (np.log(p.probs[mask]) - np.log(qq))), 0.0))
    if isinstance(p, Gaussian) and isinstance(q, Gaussian):
        if p.mean.shape != q.mean.shape:
            raise ValueError(
                f"q: got a Gaussian of size {q.mean.size}; expected {p.mean.size} like p"
            )
        m = p.mean.size
        diff = q.mean - p.mean
        solve = np.linalg.solve(q.cov, np.c_[p.cov, diff])
        _, logdet_p = np.linalg.slogdet(p.cov)
        _, logdet_q = np.linalg.slogdet(q.cov)
        value = 0.5 * (np.trace(solve[:, :m]) + diff @ solve[:, m] - m + logdet_q - logdet_p)
        return float(max(value, 0.0))
    raise ValueError(
        f"p, q: got {type(p).__name__} and {type(q).__name__}; expected two Categorical or two Gaussian"
    )


def mean_pairwise_kl(distributions: Sequence[Distribution]) -> float:
    """:math:`\\frac{1}{k^2}\\sum_{i,j} D_{KL}(\\pi_i \\| \\pi_j)` over ``k`` distributions."""
    k = len(distributions)
    if k < 2:
        raise ValueError(f"distributions: got {k}; expected at least 2 strategies")
    total = sum(kl_divergence(p, q) for p in distributions for q in distributions if p is not q)
    return float(total / k**2)


def strategy_criticality(
    states: np.ndarray, policies: Sequence[StrategyPolicy], start_step: int = 0
) -> np.ndarray:
    """The mean pairwise KL divergence of the strategy policies at every state of a trajectory.

    Parameters
    ----------
    states : array of shape (T, n)
    policies : sequence of callables
        ``policy(state, step) -> Categorical | Gaussian``, one per strategy cluster.
    start_step : int
        The step index of ``states[0]``.

    Returns
    -------
    ndarray of shape (T,)
    """
    states = np.asarray(states, dtype=float)
    if states.ndim != 2:
        raise ValueError(f"states: got shape {states.shape}; expected (T, n)")
    return np.array(
        [mean_pairwise_kl([pi(s, start_step + t) for pi in policies]) for t, s in enumerate(states)]
    )


@dataclass(frozen=True, eq=False)
class CriticalStates:
    """The strategy-critical states of a dataset and each strategy's first one.

    Attributes
    ----------
    states : DataFrame
        One row per scored discretised state (at least ``min_clusters`` clusters with data):
        ``key`` (the discretised state as text), ``n_clusters``, ``visits`` (of all
        trajectories), ``criticality`` (the mean pairwise KL), ``null_mean`` (its mean under
        permuted labels), ``p_value`` (the permutation p-value), ``q_value`` (Benjamini-Hochberg
        over the scored states), ``n_null`` (permutations in which the state is still scored),
        ``above_threshold``, ``critical`` (above the threshold and ``q_value <= fdr``; the
        threshold alone when not tested, p and q then NaN) and ``state``, a real state of it
        (its first visit).
    scores : DataFrame
        One row per strategy and step of its representative trajectory: ``strategy``,
        ``trajectory``, ``step``, ``time`` (normalised), ``n_clusters`` (clusters with data at
        that state), ``scored``, ``common`` (the same as ``scored``), ``shared`` (before the
        trajectory first reaches a state where no other cluster has data), ``criticality`` (NaN
        where not scored) and ``critical``.
    threshold : float
        The threshold ``t`` (nats).
    initial_steps : ndarray of int, shape (k,)
        Per strategy, the first step at which its representative trajectory passes its critical
        state; -1 when it does not, or when the strategy has no critical state.
    initial_states : ndarray of shape (k, n)
        Each strategy's critical state (a real state, the first visit of its trajectory
        ``per_strategy.trajectory``); NaN for a strategy without one.
    per_strategy : DataFrame
        One row per strategy: ``strategy``, ``has_critical``, ``n_critical`` (critical states its
        trajectories pass through while they still share states with other strategies),
        ``key``, ``criticality``, ``coverage`` (the fraction of its trajectories that pass
        through its critical state), ``time`` (their mean normalised visit time), ``trajectory``
        and ``step`` (where ``initial_states`` comes from).
    policies : StatePolicies
        The policies compared.
    min_clusters : int
        The fewest clusters with data at a scored state.
    n_permutations : int
        ``B``, the label permutations of the test (0: not tested, the threshold alone decides).
    fdr : float
        The Benjamini-Hochberg level ``q``.
    """

    states: pd.DataFrame
    scores: pd.DataFrame
    threshold: float
    initial_steps: np.ndarray
    initial_states: np.ndarray
    per_strategy: pd.DataFrame
    policies: StatePolicies
    min_clusters: int = 2
    n_permutations: int = 0
    fdr: float = DEFAULT_FDR
    scoring: Any = field(default=None, repr=False)
    """What the scoring did before the threshold (reused by :func:`critical_state_ablation`)."""

    def visit_correlation(self, column: str = "criticality") -> float:
        """Spearman's correlation of ``column`` of :attr:`states` with ``visits`` (NaN if undefined)."""
        from scipy.stats import spearmanr

        table = self.states
        if len(table) < 3 or table[column].nunique() < 2 or table["visits"].nunique() < 2:
            return float("nan")
        return float(spearmanr(table[column], table["visits"]).statistic)

    @property
    def has_critical(self) -> np.ndarray:
        """Per strategy, whether it has a critical state, shape (k,)."""
        return self.per_strategy["has_critical"].to_numpy(dtype=bool)

    def critical(self) -> pd.DataFrame:
        """The rows of :attr:`states` above the threshold."""
        return self.states[self.states["critical"]].reset_index(drop=True)

    def summary(self) -> pd.DataFrame:
        """Per strategy: :attr:`per_strategy`, with ``initial_step`` (in the representative
        trajectory) and ``max_criticality`` along the representative."""
        table = self.per_strategy.copy()
        table["initial_step"] = self.initial_steps
        table["max_criticality"] = [
            float(g["criticality"].max()) if g["scored"].any() else float("nan")
            for _, g in self.scores.groupby("strategy")
        ]
        return table


def _as_policies(
    policies: Any,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    discretize: Callable[[np.ndarray], np.ndarray] | Any | None,
    smoothing: float,
) -> StatePolicies:
    if isinstance(policies, StatePolicies):
        if policies.k != clusters.k or len(policies.key_index) != len(dataset):
            raise _fail(
                "policies",
                f"policies of {policies.k} clusters over {len(policies.key_index)} trajectories",
                f"the {clusters.k} clusters of the {len(dataset)} trajectories",
            )
        return policies
    if isinstance(policies, Sequence):
        if len(policies) != clusters.k:
            raise _fail("policies", len(policies), f"one per strategy cluster ({clusters.k})")
        states = None if discretize is None else as_discretization(discretize)
        return closed_form_policies(dataset, clusters, policies, states)
    made = task_policies(policies, dataset, clusters, smoothing=smoothing)
    if made is None:
        raise _fail(
            "policies",
            type(policies).__name__,
            "a sequence of strategy policies, StatePolicies, or a task with "
            "strategy_policies(dataset, clusters) or policy_actions(trajectory)",
        )
    return made


@dataclass(frozen=True, eq=False)
class PermutationTest:
    """The permutation null of the criticality of every scored state.

    Attributes
    ----------
    observed : ndarray of shape (m,)
        The mean pairwise KL with the clusters' labels (as the permutations compute it).
    p_values : ndarray of shape (m,)
        :math:`(1 + \\#\\{b: T_b \\ge T\\}) / (1 + B_s)` over the ``B_s`` permutations in which the
        state is still scored (at least ``min_clusters`` clusters with data): the conditional
        permutation p-value; ``h / B_s`` for a state stopped at its ``h``-th exceedance.
    null_mean : ndarray of shape (m,)
        The mean criticality over those permutations.
    n_null : ndarray of int, shape (m,)
        ``B_s`` (up to the stop, for a stopped state).
    n_permutations : int
        ``B``.
    """

    observed: np.ndarray
    p_values: np.ndarray
    null_mean: np.ndarray
    n_null: np.ndarray
    n_permutations: int


def default_permutations(n_scored: int, fdr: float = DEFAULT_FDR) -> int:
    """``max(200, ceil(m / q))``: enough label permutations that a single state can pass BH.

    With ``B`` permutations the smallest p-value is ``1 / (B + 1)``; Benjamini-Hochberg at level
    ``q`` over ``m`` states needs ``p <= q / m`` for the strongest one.

    Examples
    --------
    >>> default_permutations(84)
    1680
    >>> default_permutations(3)
    200
    """
    n_scored = check_int("n_scored", n_scored, low=0)
    fdr = check_number("fdr", fdr, low=0, low_open=True, high=1)
    return max(MIN_PERMUTATIONS, math.ceil(n_scored / fdr))


def benjamini_hochberg(p_values: np.ndarray) -> np.ndarray:
    """Benjamini-Hochberg adjusted p-values (q-values) of a set of p-values.

    Examples
    --------
    >>> benjamini_hochberg(np.array([0.01, 0.04, 0.03, 0.5])).round(3).tolist()
    [0.04, 0.053, 0.053, 0.5]
    """
    p = np.asarray(p_values, dtype=float)
    if p.ndim != 1 or np.any(~np.isfinite(p)) or np.any((p < 0) | (p > 1)):
        raise _fail("p_values", "values outside [0, 1] or not a vector", "p-values in [0, 1]")
    m = len(p)
    if m == 0:
        return p.copy()
    order = np.argsort(p, kind="stable")
    ranked = p[order] * m / np.arange(1, m + 1)
    q = np.minimum.accumulate(ranked[::-1])[::-1]
    out = np.empty(m)
    out[order] = np.minimum(q, 1.0)
    return out


def permutation_test(
    statistics: PolicyStatistics | CountStatistics,
    labels: np.ndarray,
    k: int,
    n_permutations: int,
    seed: int = 0,
    min_clusters: int = 2,
    progress: bool = False,
    stop_after: int | None = DEFAULT_STOP_AFTER,
) -> PermutationTest:
    """Test the criticality of the states of ``statistics`` against permuted strategy labels.

    Every permutation re-estimates every cluster's policy at every state from the summed
    statistics of its (permuted) members, in batches (one-hot products or bincounts).

    Parameters
    ----------
    statistics : PolicyStatistics or CountStatistics
        From :func:`~stratexplain.policies.policy_statistics`.
    labels : ndarray of int, shape (l,)
        The clusters' labels.
    k : int
        Number of clusters.
    n_permutations : int
        ``B`` >= 1.
    seed : int
        Seed of the permutations.
    min_clusters : int
    progress : bool
        Show a tqdm bar.
    stop_after : int or None
        Besag and Clifford's sequential test (1991): a state whose statistic has been reached
        ``h = stop_after`` times is no longer permuted, and its p-value is ``h / L`` with ``L``
        the permutations (where it is scored) until the ``h``-th; a valid p-value that spares
        the states that are clearly not critical. None permutes every state ``B`` times.
    """
    from stratexplain.progress import progress_bar as tqdm

    n_permutations = check_int("n_permutations", n_permutations, low=1)
    if stop_after is not None:
        stop_after = check_int("stop_after", stop_after, low=1)
    rng = np.random.default_rng(check_int("seed", seed, low=0))
    labels = np.asarray(labels, dtype=int)
    n_states = statistics.n_states
    observed = statistics.criticality(labels[None], k, min_clusters)[0]
    tol = 1e-9 * np.maximum(np.abs(np.nan_to_num(observed)), 1.0)
    exceed = np.zeros(n_states)
    defined = np.zeros(n_states)
    total = np.zeros(n_states)
    p_stopped = np.full(n_states, np.nan)
    active = np.arange(n_states)
    current = statistics
    batch = int(max(1, min(n_permutations, 2_000_000 // (k * _width(statistics) + 1))))
    bar = tqdm(total=n_permutations, desc="permutations", disable=not progress, leave=False)
    done = 0
    while done < n_permutations and len(active):
        b = min(batch, n_permutations - done)
        perms = np.stack([rng.permutation(labels) for _ in range(b)])
        null = current.criticality(perms, k, min_clusters)
        ok = ~np.isnan(null)
        hit = ok & (np.nan_to_num(null, nan=-np.inf) >= observed[active] - tol[active])
        if stop_after is not None:
            reached = exceed[active][None] + np.cumsum(hit, axis=0)
            stops = (reached >= stop_after).any(axis=0)
            for i in np.flatnonzero(stops):
                at = int(np.argmax(reached[:, i] >= stop_after))  # the h-th exceedance
                state = active[i]
                used = defined[state] + ok[: at + 1, i].sum()
                p_stopped[state] = stop_after / used
                exceed[state] = stop_after
                defined[state] = used
                total[state] += np.where(ok[: at + 1, i], null[: at + 1, i], 0.0).sum()
            go = ~stops
        else:
            go = np.ones(len(active), dtype=bool)
        going = active[go]
        defined[going] += ok[:, go].sum(axis=0)
        exceed[going] += hit[:, go].sum(axis=0)
        total[going] += np.where(ok[:, go], null[:, go], 0.0).sum(axis=0)
        if not go.all():
            active = going
            current = statistics.subset(active)
        done += b
        bar.update(b)
    bar.close()
    with np.errstate(invalid="ignore"):
        null_mean = np.where(defined > 0, total / np.maximum(defined, 1), np.nan)
    p_values = np.where(np.isnan(p_stopped), (1.0 + exceed) / (1.0 + defined), p_stopped)
    return PermutationTest(
        observed=observed,
        p_values=np.minimum(p_values, 1.0),
        null_mean=null_mean,
        n_null=defined.astype(int),
        n_permutations=n_permutations,
    )


def _width(statistics: PolicyStatistics | CountStatistics) -> int:
    """Numbers per labelling and cluster that a batch of the test holds at once."""
    if isinstance(statistics, CountStatistics):
        return 4 * len(statistics.pair_state) + 4 * statistics.n_states
    return statistics.n_states * 4 * statistics.stats.shape[-1]


def relabelled(clusters: StrategyClusters, labels: np.ndarray) -> StrategyClusters:
    """``clusters`` with new labels: centres and representatives re-picked from the new members.

    Each representative is the member nearest its cluster's mean feature vector, as
    :func:`~stratexplain.clustering.cluster_strategies` picks them.
    """
    labels = np.asarray(labels, dtype=int)
    if labels.shape != clusters.labels.shape or set(np.unique(labels)) - set(range(clusters.k)):
        raise _fail(
            "labels", f"an array of shape {labels.shape}", f"{clusters.labels.shape} in 0..k-1"
        )
    x = np.asarray(clusters.features, dtype=float)
    reps = np.array(clusters.representatives, dtype=int)
    centers = np.array(clusters.feature_centers, dtype=float)
    for c in range(clusters.k):
        members = np.flatnonzero(labels == c)
        if len(members) == 0:
            continue
        centers[c] = x[members].mean(axis=0)
        reps[c] = members[int(np.argmin(np.linalg.norm(x[members] - centers[c], axis=1)))]
    return replace(clusters, labels=labels, representatives=reps, feature_centers=centers)


def _closed_form_test(
    task: Any,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    model: StatePolicies,
    rows: np.ndarray,
    n_permutations: int,
    seed: int,
    min_clusters: int,
    progress: bool,
) -> PermutationTest:
    """The permutation test of a task's closed-form policies: the task is asked again per
    permutation (representatives re-picked), a loop (slow; tasks with statistics are batched)."""
    from stratexplain.progress import progress_bar as tqdm

    rng = np.random.default_rng(seed)
    states = policy_discretization(task)

    def score(labelled: StrategyClusters) -> np.ndarray:
        again = closed_form_policies(
            dataset, labelled, list(task.strategy_policies(dataset, labelled)), states
        )
        out = np.full(len(rows), np.nan)
        for r, key in enumerate(rows):
            dists = again.distributions(int(key))
            if len(dists) >= min_clusters:
                out[r] = mean_pairwise_kl(list(dists.values()))
        return out

    observed = score(clusters)
    tol = 1e-9 * np.maximum(np.abs(np.nan_to_num(observed)), 1.0)
    nulls = np.array(
        [
            score(relabelled(clusters, rng.permutation(clusters.labels)))
            for _ in tqdm(
                range(n_permutations), desc="permutations", disable=not progress, leave=False
            )
        ]
    ).reshape(n_permutations, len(rows))
    ok = ~np.isnan(nulls)
    defined = ok.sum(axis=0)
    exceed = (ok & (np.nan_to_num(nulls, nan=-np.inf) >= observed - tol)).sum(axis=0)
    with np.errstate(invalid="ignore"):
        null_mean = np.where(
            defined > 0, np.where(ok, nulls, 0).sum(axis=0) / np.maximum(defined, 1), np.nan
        )
    return PermutationTest(
        observed, (1.0 + exceed) / (1.0 + defined), null_mean, defined, n_permutations
    )


@dataclass(frozen=True, eq=False)
class _Scored:
    """Everything of the states' scoring that does not depend on the threshold."""

    model: StatePolicies
    scored: np.ndarray
    n_with: np.ndarray
    criticality: np.ndarray
    visits: np.ndarray
    test: PermutationTest | None
    q_values: np.ndarray
    fdr: float
    signature: tuple = ()
    """What the scoring was of: the data, labels, task and settings (see :func:`_signature`)."""


def _signature(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    policies: Any,
    discretize: Any,
    smoothing: float,
    min_clusters: int,
    n_permutations: int | None,
    fdr: float,
    seed: int,
) -> tuple:
    """What a task's scoring depends on; empty for policies given as such (never reused)."""
    if isinstance(policies, StatePolicies | Sequence) or discretize is not None:
        return ()
    from stratexplain.artifacts import dataset_fingerprint

    labels = np.asarray(clusters.labels, dtype=np.int64)
    return (
        dataset_fingerprint(dataset), labels.tobytes(), int(clusters.k), repr(policies),
        float(smoothing), int(min_clusters), n_permutations, float(fdr), int(seed),
    )  # fmt: skip


def _score(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    policies: Any,
    discretize: Any,
    smoothing: float,
    min_clusters: int,
    n_permutations: int | None,
    fdr: float,
    seed: int,
    progress: bool,
) -> _Scored:
    model = _as_policies(policies, dataset, clusters, discretize, smoothing)
    n_keys = len(model.keys)
    n_with = np.array([len(model.distributions(key)) for key in range(n_keys)])
    scored = n_with >= min_clusters
    criticality = np.full(n_keys, np.nan)
    for key in np.flatnonzero(scored):
        criticality[key] = mean_pairwise_kl(list(model.distributions(key).values()))
    visits = visit_counts(model.key_index, n_keys).sum(axis=0).astype(int)
    rows = np.flatnonzero(scored)
    # Only a task can re-estimate its policies under other labels: fixed policies are not tested.
    test = None
    if not isinstance(policies, StatePolicies | Sequence) and len(rows):
        b = default_permutations(len(rows), fdr) if n_permutations is None else n_permutations
        stats = policy_statistics(policies, dataset, model, rows)
        if stats is not None:
            test = permutation_test(
                stats, clusters.labels, clusters.k, b, seed, min_clusters, progress
            )
        else:
            test = _closed_form_test(
                policies, dataset, clusters, model, rows, b, seed, min_clusters, progress
            )
    q = np.full(n_keys, np.nan)
    if test is not None:
        q[rows] = benjamini_hochberg(test.p_values)
    signature = _signature(
        dataset, clusters, policies, discretize, smoothing, min_clusters, n_permutations, fdr, seed
    )
    return _Scored(model, scored, n_with, criticality, visits, test, q, fdr, signature)


def find_critical_states(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    policies: StatePolicies | Sequence[StrategyPolicy] | Any,
    threshold: float = DEFAULT_THRESHOLD,
    discretize: Callable[[np.ndarray], np.ndarray] | Any | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    min_clusters: int = 2,
    n_permutations: int | None = None,
    fdr: float = DEFAULT_FDR,
    seed: int = 0,
    progress: bool = False,
) -> CriticalStates:
    """Score every discretised state where the strategies have data, test it against permuted
    labels and find each strategy's critical state.

    With a task, a scored state is critical when its criticality is above ``threshold`` *and*
    its permutation p-value (:func:`permutation_test`: the clusters' labels permuted ``B``
    times, every cluster policy re-estimated each time) survives Benjamini-Hochberg at level
    ``fdr`` over the scored states. Policies given as such (a :class:`StatePolicies` or a
    sequence of callables) cannot be re-estimated under other labels: they are judged by the
    threshold alone and their p-values are NaN.

    Parameters
    ----------
    dataset : TrajectoryDataset
    clusters : StrategyClusters
        Its strategy clusters.
    policies : task, StatePolicies or sequence of callables
        A task, whose policies :func:`~stratexplain.policies.task_policies` makes; or policies
        from :mod:`stratexplain.policies`; or one closed-form ``policy(state, step) ->
        distribution`` per cluster.
    threshold : float
        The criticality threshold ``t`` in nats (default :data:`DEFAULT_THRESHOLD`, one bit).
    discretize : callable or task, optional
        For a sequence of policies, the discretisation that decides which states are the same
        (default: the raw states); a task discretises with its own ``policy_states`` or
        ``discretize``.
    smoothing : float
        The smoothing strength of estimated policies (:data:`~stratexplain.policies.DEFAULT_SMOOTHING`).
    min_clusters : int
        A state is scored where at least this many clusters (>= 2) have data.
    n_permutations : int, optional
        ``B``; default :func:`default_permutations` (at least 200, and enough that one state of
        the ``m`` scored ones can pass: ``m / fdr``).
    fdr : float
        The Benjamini-Hochberg level ``q`` (default 0.05).
    seed : int
        Seed of the permutations.
    progress : bool
        Show a progress bar over the permutations.

    Returns
    -------
    CriticalStates
    """
    if not isinstance(clusters, StrategyClusters):
        raise _fail("clusters", type(clusters).__name__, "the StrategyClusters of the dataset")
    t = _check_threshold(threshold)
    min_clusters = check_int("min_clusters", min_clusters, low=2)
    if n_permutations is not None:
        n_permutations = check_int("n_permutations", n_permutations, low=1)
    fdr = check_number("fdr", fdr, low=0, low_open=True, high=1)
    seed = check_int("seed", seed, low=0)
    scored = _score(
        dataset, clusters, policies, discretize, smoothing, min_clusters, n_permutations, fdr,
        seed, progress,
    )  # fmt: skip
    return _assemble(dataset, clusters, scored, t, min_clusters)


def _check_threshold(threshold: Any) -> float:
    if isinstance(threshold, bool) or not isinstance(threshold, int | float | np.number):
        raise _fail("threshold", repr(threshold), "a finite criticality threshold in nats")
    if not np.isfinite(threshold) or threshold < 0:
        raise _fail("threshold", threshold, "a finite criticality threshold >= 0 (nats)")
    return float(threshold)


def _assemble(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    s: _Scored,
    t: float,
    min_clusters: int,
) -> CriticalStates:
    model, scored, n_with, criticality = s.model, s.scored, s.n_with, s.criticality
    above = scored & (np.nan_to_num(criticality, nan=-np.inf) > t)
    critical = above & (s.q_values <= s.fdr) if s.test is not None else above
    rows = np.flatnonzero(scored)
    first_visit: dict[int, tuple[int, int]] = {}
    for j, traj_keys in enumerate(model.key_index):
        for step, key in enumerate(traj_keys.tolist()):
            first_visit.setdefault(key, (j, step))
    nan = np.full(len(rows), np.nan)
    test = s.test
    states = pd.DataFrame(
        {
            "key": [_key_text(model.keys[key]) for key in rows],
            "n_clusters": n_with[rows],
            "visits": s.visits[rows],
            "criticality": criticality[rows],
            "null_mean": nan if test is None else test.null_mean,
            "p_value": nan if test is None else test.p_values,
            "q_value": s.q_values[rows],
            "n_null": np.zeros(len(rows), dtype=int) if test is None else test.n_null,
            "above_threshold": above[rows],
            "critical": critical[rows],
            "state": [
                _key_text(dataset.trajectories[first_visit[key][0]][first_visit[key][1]])
                for key in rows
            ],
        }
    )

    frames = []
    for strategy, j in enumerate(clusters.representatives):
        keys = model.key_index[int(j)]
        n = len(keys)
        frames.append(
            pd.DataFrame(
                {
                    "strategy": strategy,
                    "trajectory": int(j),
                    "step": np.arange(n),
                    "time": np.arange(n) / max(n - 1, 1),
                    "n_clusters": n_with[keys],
                    "scored": scored[keys],
                    "common": scored[keys],
                    "shared": np.arange(n) < _shared_prefix(scored[keys]),
                    "criticality": criticality[keys],
                    "critical": critical[keys],
                }
            )
        )
    scores = pd.concat(frames, ignore_index=True)

    k = clusters.k
    n_state = dataset.trajectories[0].shape[1]
    initial_steps = np.full(k, -1, dtype=int)
    initial_states = np.full((k, n_state), np.nan)
    summary = []
    for strategy in range(k):
        members = clusters.members(strategy)
        own = {
            int(key)
            for key in np.flatnonzero(critical)
            if strategy in model.distributions(int(key))
        }
        visits: dict[int, list[tuple[int, float]]] = {}
        for j in members:
            keys = model.key_index[int(j)]
            times = np.arange(len(keys)) / max(len(keys) - 1, 1)
            # The states before the game first goes where no other strategy has data.
            shared = _shared_prefix(scored[keys])
            for key in own.intersection(keys[:shared].tolist()):
                here = keys[:shared] == key
                visits.setdefault(key, []).append((int(j), float(times[:shared][here].mean())))
        row: dict[str, Any] = {
            "strategy": strategy,
            "has_critical": bool(visits),
            "n_critical": len(visits),
            "key": "",
            "criticality": float("nan"),
            "coverage": float("nan"),
            "time": float("nan"),
            "trajectory": -1,
            "step": -1,
        }
        if visits:
            # Most of the strategy's games pass through it; on a tie, the later: the last state
            # they share with other strategies, where they branch.
            best = max(
                visits,
                key=lambda key: (len(visits[key]), float(np.mean([v[1] for v in visits[key]]))),
            )
            visitors = [v[0] for v in visits[best]]
            rep = int(clusters.representatives[strategy])
            source = rep if rep in visitors else min(visitors)
            step = int(np.flatnonzero(model.key_index[source] == best)[0])
            if rep in visitors:
                initial_steps[strategy] = step
            initial_states[strategy] = dataset.trajectories[source][step]
            row.update(
                key=_key_text(model.keys[best]),
                criticality=float(criticality[best]),
                coverage=len(visitors) / len(members),
                time=float(np.mean([v[1] for v in visits[best]])),
                trajectory=source,
                step=step,
            )
        summary.append(row)
    return CriticalStates(
        states=states,
        scores=scores,
        threshold=t,
        initial_steps=initial_steps,
        initial_states=initial_states,
        per_strategy=pd.DataFrame(summary),
        policies=model,
        min_clusters=min_clusters,
        n_permutations=0 if s.test is None else s.test.n_permutations,
        fdr=s.fdr,
        scoring=s,
    )


def critical_state_ablation(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    task: Any,
    smoothings: Sequence[float] = (DEFAULT_SMOOTHING,),
    thresholds: Sequence[float] = (DEFAULT_THRESHOLD,),
    n_shuffles: int = 1,
    seed: int = 0,
    n_permutations: int | None = None,
    fdr: float = DEFAULT_FDR,
    progress: bool = False,
    found: CriticalStates | None = None,
) -> pd.DataFrame:
    """Critical states with the clusters' own labels and with shuffled labels, over settings.

    Shuffling the strategy labels of the trajectories (a seeded permutation, representatives
    re-picked among the new members, see :func:`relabelled`) keeps the data and the estimator
    and removes what the clusters know: states the strategies really disagree on should be
    critical with the clusters' labels and not with shuffled ones. Every labelling gets the
    permutation test of :func:`find_critical_states`.

    Parameters
    ----------
    dataset, clusters, task
        As for :func:`find_critical_states` with a task (its policies by
        :func:`~stratexplain.policies.task_policies`).
    smoothings : sequence of float
        Smoothing strengths to try (ignored for closed-form policies).
    thresholds : sequence of float
        Thresholds ``t`` to try (the permutation test does not depend on them).
    n_shuffles : int
        Number of shuffled labellings.
    seed : int
        Seed of the shuffles and of the permutation tests.
    n_permutations, fdr, progress
        See :func:`find_critical_states`.
    found : CriticalStates, optional
        Critical states already found with the clusters' own labels (``find_critical_states``
        with this task, e.g. ``explain_strategies(...).critical``): a row of the same data,
        labels and settings reuses their scoring and permutation test instead of running them
        again (the same seed gives the same test); other rows are computed.

    Returns
    -------
    DataFrame
        One row per labelling, smoothing and threshold: ``labels`` (``"clusters"`` or
        ``"shuffled <i>"``), ``smoothing``, ``threshold``, ``n_scored``, ``n_above_threshold``,
        ``n_critical`` (above the threshold and through the test), ``n_permutations``,
        ``max_criticality``, ``strategies_with_critical`` and ``mean_first_coverage`` (over the
        strategies with a critical state).
    """
    n_shuffles = check_int("n_shuffles", n_shuffles, low=0)
    seed = check_int("seed", seed, low=0)
    fdr = check_number("fdr", fdr, low=0, low_open=True, high=1)
    ts = [_check_threshold(t) for t in thresholds]
    rng = np.random.default_rng(seed)
    labellings = [("clusters", clusters)]
    for i in range(n_shuffles):
        labellings.append(
            (f"shuffled {i + 1}", relabelled(clusters, rng.permutation(clusters.labels)))
        )
    if not has_strategy_policies(task):
        raise _fail(
            "task", type(task).__name__, "a task with strategy policies (see task_policies)"
        )
    if found is not None and not isinstance(found, CriticalStates):
        raise _fail("found", type(found).__name__, "CriticalStates (find_critical_states) or None")
    known = getattr(found, "scoring", None)
    rows = []
    for name, labelled in labellings:
        for alpha in smoothings:
            if (
                known is not None
                and known.signature
                and known.signature
                == _signature(dataset, labelled, task, None, alpha, 2, n_permutations, fdr, seed)
            ):
                scored = known
            else:
                scored = _score(
                    dataset, labelled, task, None, alpha, 2, n_permutations, fdr, seed, progress
                )
            for t in ts:
                result = _assemble(dataset, labelled, scored, t, 2)
                table = result.per_strategy
                with_one = table[table["has_critical"]]
                rows.append(
                    {
                        "labels": name,
                        "smoothing": scored.model.smoothing,
                        "threshold": t,
                        "n_scored": len(result.states),
                        "n_above_threshold": int(result.states["above_threshold"].sum()),
                        "n_critical": int(result.states["critical"].sum()),
                        "n_permutations": result.n_permutations,
                        "max_criticality": float(result.states["criticality"].max())
                        if len(result.states)
                        else float("nan"),
                        "strategies_with_critical": len(with_one),
                        "mean_first_coverage": float(with_one["coverage"].mean())
                        if len(with_one)
                        else float("nan"),
                    }
                )
            if scored.model.smoothing is None:
                break  # closed-form policies: the smoothing changes nothing
    return pd.DataFrame(rows)


def with_initial_landmarks(
    landmarks: StrategyLandmarks,
    critical: CriticalStates,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    discretize: Callable[[np.ndarray], np.ndarray] | Any | None = None,
) -> StrategyLandmarks:
    """Start every strategy's landmarks at its strategy-critical state (appendix A).

    For a strategy with a critical state, that state becomes landmark 1 (``kind="critical"``,
    with its coverage and mean normalised visit time), and the Definition-1 landmarks that come
    no later (in normalised time, or, where the representative trajectory passes the critical
    state, at or before that step of it) are dropped: they are shared by the strategies and
    explain nothing about the one at hand; so is one whose state is the critical state itself. A strategy without a critical state keeps its
    Definition-1 landmarks (``kind="landmark"``), the first of them first.

    Parameters
    ----------
    landmarks : StrategyLandmarks
        From :func:`stratexplain.landmarks.find_landmarks`.
    critical : CriticalStates
        From :func:`find_critical_states` on the same clusters.
    dataset, clusters
        The data both were computed from.
    discretize : callable or task, optional
        The discretisation the landmarks were found with (default: raw states): the critical
        landmark's ``feature``, and where the representative passes each landmark.
    """
    if len(critical.initial_steps) != clusters.k:
        raise _fail(
            "critical",
            f"initial states for {len(critical.initial_steps)} strategies",
            f"one per strategy cluster ({clusters.k})",
        )
    discretize = as_discretization(discretize)
    kept: list[Landmark] = []
    for strategy in landmarks.strategies:
        found = landmarks.for_strategy(strategy)
        info = critical.per_strategy.iloc[strategy]
        if not bool(info["has_critical"]):
            kept.extend(found)
            continue
        time = float(info["time"])
        state = np.array(critical.initial_states[strategy])
        feature = np.asarray(discretize(state[None, :]), dtype=float)[0]
        rep = dataset.trajectories[int(clusters.representatives[strategy])]
        rep_step = int(critical.initial_steps[strategy])
        rep_features = np.asarray(discretize(rep), dtype=float)

        later = [
            lm
            for lm in found
            if lm.time > time
            and not np.array_equal(lm.state, state)  # the same picture twice says nothing
            and (
                rep_step < 0
                or int(np.argmin(np.linalg.norm(rep_features - lm.feature, axis=1))) > rep_step
            )
        ]
        kept.append(
            Landmark(
                strategy=strategy,
                order=1,
                coverage=float(info["coverage"]),
                time=time,
                state=state,
                feature=feature,
                trajectory=int(info["trajectory"]),
                step=int(info["step"]),
                n_states=1,
                kind="critical",
            )
        )
        kept.extend(replace(lm, order=i) for i, lm in enumerate(later, start=2))
    return replace(landmarks, landmarks=tuple(kept))


def _shared_prefix(common: np.ndarray) -> int:
    """The length of the leading run of True in ``common``."""
    return len(common) if common.all() else int(np.argmin(common))


def _key_text(row: np.ndarray) -> str:
    values = np.asarray(row, dtype=float)
    if np.array_equal(values, np.round(values)):
        return str([int(v) for v in values])
    return np.array2string(values, precision=3, separator=", ", max_line_width=10_000)
