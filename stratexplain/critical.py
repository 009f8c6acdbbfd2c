"""Strategy-critical states (paper, appendix A).

A state is strategy-critical when the strategy-conditioned policies disagree there: the mean
pairwise KL divergence between the action distributions :math:`\\pi(\\cdot \\mid s, z_i)` of the
strategy clusters exceeds a threshold ``t``,

.. math:: \\frac{1}{k_s^2} \\sum_{i, j} D_{KL}\\big(\\pi(\\cdot \\mid s, z_i) \\,\\|\\, \\pi(\\cdot \\mid s, z_j)\\big) > t.

The policies come from :mod:`stratexplain.policies`: estimated from each cluster's own
trajectories (the empirical action frequencies at each discretised state, smoothed, for a task
with discrete actions; a Gaussian of the cluster's actions there for continuous ones), or a
task's closed-form ``strategy_policies``. A state is scored only where at least two clusters have
data, and the sum runs over those ``k_s`` clusters (the paper's ``k`` when every cluster has data
there). ``t`` is an absolute divergence in nats, :data:`DEFAULT_THRESHOLD` unless given.

Such states are where the strategies branch. A strategy's critical state, its first landmark
(appendix A: "we use these strategy-critical states to determine the initial strategy
landmark"), is found among the critical states its trajectories pass through while they still
share states with other strategies (before each first reaches a state where no other cluster has
data): the one that most of them pass through, the later one on a tie (appendix A: "the last
possible common state between different strategies"). A strategy without such a state has no
critical state; its landmarks start at the first of Definition 1 (:func:`with_initial_landmarks`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_int
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import Landmark, StrategyLandmarks, as_discretization
from stratexplain.policies import (
    DEFAULT_SMOOTHING,
    Categorical,
    Distribution,
    Gaussian,
    StatePolicies,
    StrategyPolicy,
    closed_form_policies,
    task_policies,
)

__all__ = [
    "DEFAULT_THRESHOLD",
    "Categorical",
    "CriticalStates",
    "Gaussian",
    "critical_state_ablation",
    "find_critical_states",
    "kl_divergence",
    "mean_pairwise_kl",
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
        ``key`` (the discretised state as text), ``n_clusters``, ``criticality`` (the mean
        pairwise KL) and ``critical`` (above the threshold), and ``state``, a real state of it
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
    """

    states: pd.DataFrame
    scores: pd.DataFrame
    threshold: float
    initial_steps: np.ndarray
    initial_states: np.ndarray
    per_strategy: pd.DataFrame
    policies: StatePolicies
    min_clusters: int = 2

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


def find_critical_states(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    policies: StatePolicies | Sequence[StrategyPolicy] | Any,
    threshold: float = DEFAULT_THRESHOLD,
    discretize: Callable[[np.ndarray], np.ndarray] | Any | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
    min_clusters: int = 2,
) -> CriticalStates:
    """Score every discretised state where the strategies have data and find each one's critical state.

    Parameters
    ----------
    dataset : TrajectoryDataset
    clusters : StrategyClusters
        Its strategy clusters.
    policies : StatePolicies, sequence of callables, or a task
        The strategy policies: from :mod:`stratexplain.policies`; one closed-form
        ``policy(state, step) -> distribution`` per cluster; or a task, whose policies
        :func:`~stratexplain.policies.task_policies` makes (estimated from the clusters unless it
        has ``strategy_policies``).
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

    Returns
    -------
    CriticalStates
    """
    if not isinstance(clusters, StrategyClusters):
        raise _fail("clusters", type(clusters).__name__, "the StrategyClusters of the dataset")
    if isinstance(threshold, bool) or not isinstance(threshold, int | float | np.number):
        raise _fail("threshold", repr(threshold), "a finite criticality threshold in nats")
    if not np.isfinite(threshold) or threshold < 0:
        raise _fail("threshold", threshold, "a finite criticality threshold >= 0 (nats)")
    min_clusters = check_int("min_clusters", min_clusters, low=2)
    model = _as_policies(policies, dataset, clusters, discretize, smoothing)
    t = float(threshold)
    n_keys = len(model.keys)
    n_with = np.array([len(model.distributions(key)) for key in range(n_keys)])
    scored = n_with >= min_clusters
    criticality = np.full(n_keys, np.nan)
    for key in np.flatnonzero(scored):
        criticality[key] = mean_pairwise_kl(list(model.distributions(key).values()))
    critical = scored & (np.nan_to_num(criticality, nan=-np.inf) > t)

    first_visit: dict[int, tuple[int, int]] = {}
    for j, traj_keys in enumerate(model.key_index):
        for step, key in enumerate(traj_keys.tolist()):
            first_visit.setdefault(key, (j, step))
    rows = np.flatnonzero(scored)
    states = pd.DataFrame(
        {
            "key": [_key_text(model.keys[key]) for key in rows],
            "n_clusters": n_with[rows],
            "criticality": criticality[rows],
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
    )


def critical_state_ablation(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    task: Any,
    smoothings: Sequence[float] = (DEFAULT_SMOOTHING,),
    thresholds: Sequence[float] = (DEFAULT_THRESHOLD,),
    n_shuffles: int = 1,
    seed: int = 0,
) -> pd.DataFrame:
    """Critical states with the clusters' own labels and with shuffled labels, over settings.

    Shuffling the strategy labels of the trajectories (a seeded permutation) keeps the data and
    the estimator and removes what the clusters know: states the strategies really disagree on
    should be critical with the clusters' labels and not with shuffled ones.

    Parameters
    ----------
    dataset, clusters, task
        As for :func:`find_critical_states` with a task (its policies by
        :func:`~stratexplain.policies.task_policies`).
    smoothings : sequence of float
        Smoothing strengths to try (ignored for closed-form policies).
    thresholds : sequence of float
        Thresholds ``t`` to try.
    n_shuffles : int
        Number of shuffled labellings.
    seed : int
        Seed of the permutations.

    Returns
    -------
    DataFrame
        One row per labelling, smoothing and threshold: ``labels`` (``"clusters"`` or
        ``"shuffled <i>"``), ``smoothing``, ``threshold``, ``n_scored``, ``n_critical``,
        ``max_criticality``, ``strategies_with_critical`` and ``mean_first_coverage`` (over the
        strategies with a critical state).
    """
    n_shuffles = check_int("n_shuffles", n_shuffles, low=0)
    rng = np.random.default_rng(check_int("seed", seed, low=0))
    labellings = [("clusters", clusters)]
    for i in range(n_shuffles):
        labellings.append(
            (f"shuffled {i + 1}", replace(clusters, labels=rng.permutation(clusters.labels)))
        )
    rows = []
    for name, labelled in labellings:
        for alpha in smoothings:
            model = task_policies(task, dataset, labelled, smoothing=alpha)
            if model is None:
                raise _fail(
                    "task", type(task).__name__, "a task with strategy policies (see task_policies)"
                )
            for t in thresholds:
                result = find_critical_states(dataset, labelled, model, threshold=t)
                table = result.per_strategy
                with_one = table[table["has_critical"]]
                rows.append(
                    {
                        "labels": name,
                        "smoothing": model.smoothing,
                        "threshold": float(t),
                        "n_scored": len(result.states),
                        "n_critical": int(result.states["critical"].sum()),
                        "max_criticality": float(result.states["criticality"].max())
                        if len(result.states)
                        else float("nan"),
                        "strategies_with_critical": len(with_one),
                        "mean_first_coverage": float(with_one["coverage"].mean())
                        if len(with_one)
                        else float("nan"),
                    }
                )
            if model.smoothing is None:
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
