"""Strategy-critical states (paper, appendix A).

A state is strategy-critical when the strategy-conditioned policies disagree there: the mean pairwise
KL divergence between the action distributions :math:`\\pi(\\cdot \\mid s, z_i)` of the ``k`` strategy
clusters exceeds a threshold ``t``,

.. math:: \\frac{1}{k^2} \\sum_{i, j} D_{KL}\\big(\\pi(\\cdot \\mid s, z_i) \\,\\|\\, \\pi(\\cdot \\mid s, z_j)\\big) > t.

Such states are where the strategies branch; along each strategy's representative trajectory the
first of them (the last state the strategies still share) becomes its initial landmark.

A task provides the policies through ``strategy_policies(dataset, clusters)``: one callable per
strategy cluster, mapping ``(state, step)`` to a :class:`Categorical` or a :class:`Gaussian`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.clustering import StrategyClusters
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import Landmark, StrategyLandmarks, as_discretization

__all__ = [
    "Categorical",
    "CriticalStates",
    "Gaussian",
    "find_critical_states",
    "kl_divergence",
    "mean_pairwise_kl",
    "strategy_criticality",
    "with_initial_landmarks",
]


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
    """Strategy-critical states along each strategy's representative trajectory.

    Attributes
    ----------
    scores : DataFrame
        One row per strategy and step of its representative trajectory: ``strategy``,
        ``trajectory`` (dataset index), ``step``, ``time`` (normalised), ``criticality`` (the mean
        pairwise KL) and ``critical`` (above the threshold).
    threshold : float
        The threshold ``t``.
    initial_steps : ndarray of int, shape (k,)
        Per strategy, the step of its initial landmark in its representative trajectory (see
        :func:`find_critical_states`).
    initial_states : ndarray of shape (k, n)
        Those states.
    """

    scores: pd.DataFrame
    threshold: float
    initial_steps: np.ndarray
    initial_states: np.ndarray

    def critical(self) -> pd.DataFrame:
        """The rows of :attr:`scores` above the threshold."""
        return self.scores[self.scores["critical"]].reset_index(drop=True)

    def summary(self) -> pd.DataFrame:
        """Per strategy: number of critical states, first critical step and its normalised time."""
        rows = []
        for strategy, group in self.scores.groupby("strategy"):
            step = int(self.initial_steps[strategy])
            rows.append(
                {
                    "strategy": strategy,
                    "n_critical": int(group["critical"].sum()),
                    "initial_step": step,
                    "initial_time": float(group.loc[group["step"] == step, "time"].iloc[0]),
                    "max_criticality": float(group["criticality"].max()),
                }
            )
        return pd.DataFrame(rows)


def find_critical_states(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    policies: Sequence[StrategyPolicy] | Any,
    threshold: float | None = None,
    quantile: float = 0.9,
    discretize: Callable[[np.ndarray], np.ndarray] | Any | None = None,
) -> CriticalStates:
    """Score the states of every representative trajectory and mark the strategy-critical ones.

    Parameters
    ----------
    dataset : TrajectoryDataset
    clusters : StrategyClusters
        Its strategy clusters; the representative trajectory of each is scored.
    policies : sequence of callables, or a task
        One strategy-conditioned policy per cluster (``policy(state, step) -> distribution``), or
        a task whose ``strategy_policies(dataset, clusters)`` gives them.
    threshold : float, optional
        The criticality threshold ``t``. Defaults to the ``quantile`` of all scores.
    quantile : float
        Used when ``threshold`` is None.
    discretize : callable or task, optional
        With a discretisation, a state counts as strategy-critical only if it is also a *common*
        state: its discretised form occurs in a trajectory of another strategy cluster. The
        strategies part where the representative first leaves the common states; its initial
        landmark is the last critical state before that (the last common state when none is
        critical). Without it, every state may be critical and the initial landmark is the first
        critical state (the state of highest criticality when none passes the threshold).

    Returns
    -------
    CriticalStates
    """
    if not isinstance(policies, Sequence):
        maker = getattr(policies, "strategy_policies", None)
        if maker is None:
            raise ValueError(
                f"policies: got {type(policies).__name__}; expected a sequence of strategy policies "
                "or a task with strategy_policies(dataset, clusters)"
            )
        policies = maker(dataset, clusters)
    if len(policies) != clusters.k:
        raise ValueError(
            f"policies: got {len(policies)}; expected one per strategy cluster ({clusters.k})"
        )
    if not 0.0 < quantile < 1.0:
        raise ValueError(f"quantile: got {quantile}; expected a fraction in (0, 1)")
    if threshold is not None and not np.isfinite(threshold):
        raise ValueError(f"threshold: got {threshold}; expected a finite criticality threshold")
    if discretize is not None:
        discretize = as_discretization(discretize)
    visited = None
    if discretize is not None:
        visited = [
            {tuple(row) for row in np.asarray(discretize(t)).tolist()} for t in dataset.trajectories
        ]
    frames = []
    for strategy, j in enumerate(clusters.representatives):
        traj = dataset.trajectories[int(j)]
        score = strategy_criticality(traj, policies)
        if visited is None:
            common = np.ones(len(traj), dtype=bool)
        else:
            others = set().union(*(visited[i] for i in np.flatnonzero(clusters.labels != strategy)))
            common = np.array(
                [tuple(row) in others for row in np.asarray(discretize(traj)).tolist()]
            )
        frames.append(
            pd.DataFrame(
                {
                    "strategy": strategy,
                    "trajectory": int(j),
                    "step": np.arange(len(traj)),
                    "time": np.arange(len(traj)) / max(len(traj) - 1, 1),
                    "criticality": score,
                    "common": common,
                }
            )
        )
    scores = pd.concat(frames, ignore_index=True)
    t = (
        float(np.quantile(scores["criticality"], quantile))
        if threshold is None
        else float(threshold)
    )
    scores["critical"] = (scores["criticality"] > t) & scores["common"]
    initial_steps = np.empty(clusters.k, dtype=int)
    for strategy, group in scores.groupby("strategy"):
        steps = group["step"].to_numpy()
        critical = group["critical"].to_numpy()
        peak = int(steps[np.argmax(group["criticality"].to_numpy())])
        if visited is None:
            initial_steps[strategy] = int(steps[critical][0]) if critical.any() else peak
            continue
        common = group["common"].to_numpy()
        # The leading run of common states: the strategies have not parted yet.
        shared = len(common) if common.all() else int(np.argmin(common))
        if shared == 0:
            initial_steps[strategy] = peak
        elif critical[:shared].any():
            initial_steps[strategy] = int(steps[:shared][critical[:shared]][-1])
        else:
            initial_steps[strategy] = int(steps[shared - 1])
    initial_states = np.stack(
        [
            dataset.trajectories[int(j)][s]
            for j, s in zip(clusters.representatives, initial_steps, strict=True)
        ]
    )
    return CriticalStates(scores, t, initial_steps, initial_states)


def with_initial_landmarks(
    landmarks: StrategyLandmarks,
    critical: CriticalStates,
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    discretize: Callable[[np.ndarray], np.ndarray] | Any | None = None,
) -> StrategyLandmarks:
    """Start every strategy's landmarks at its strategy-critical state (appendix A).

    The landmarks that come before the branching point (in normalised time, or in the
    representative trajectory, where a landmark is placed at its nearest state) are shared by the
    strategies and explain nothing about the one at hand; they are replaced by the critical state,
    which becomes landmark 1. Its coverage is the fraction of the strategy's trajectories that pass
    through the same discretised state.

    Parameters
    ----------
    landmarks : StrategyLandmarks
        From :func:`stratexplain.landmarks.find_landmarks`.
    critical : CriticalStates
        From :func:`find_critical_states` on the same clusters.
    dataset, clusters
        The data both were computed from.
    discretize : callable or task, optional
        The discretisation for the coverage of the initial landmark (default: raw states).
    """
    if len(critical.initial_steps) != clusters.k:
        raise ValueError(
            f"critical: got initial states for {len(critical.initial_steps)} strategies; expected {clusters.k}"
        )
    discretize = as_discretization(discretize)
    kept: list[Landmark] = []
    for strategy in landmarks.strategies:
        j = int(clusters.representatives[strategy])
        step = int(critical.initial_steps[strategy])
        traj = dataset.trajectories[j]
        time = step / max(len(traj) - 1, 1)
        feature = np.asarray(discretize(traj[step : step + 1]), dtype=float)[0]
        members = clusters.members(strategy)
        visits = [
            np.any(
                np.all(
                    np.asarray(discretize(dataset.trajectories[i]), dtype=float) == feature, axis=1
                )
            )
            for i in members
        ]
        # A landmark the representative has already passed when the strategies part is dropped.
        rep_features = np.asarray(discretize(traj), dtype=float)
        later = [
            lm
            for lm in landmarks.for_strategy(strategy)
            if lm.time > time
            and int(np.argmin(np.linalg.norm(rep_features - lm.feature, axis=1))) > step
        ]
        initial = Landmark(
            strategy,
            1,
            float(np.mean(visits)),
            float(time),
            np.array(traj[step]),
            feature,
            j,
            step,
            1,
        )
        kept.append(initial)
        kept.extend(replace(lm, order=i) for i, lm in enumerate(later, start=2))
    return StrategyLandmarks(
        tuple(kept), landmarks.candidates, landmarks.min_coverage, landmarks.n_state_clusters
    )
