"""What social navigation contributes to critical states: every game's feedback strategy.

Each solved game carries its feedback Nash strategy, the affine law
:math:`u = u^{ref}_k - P_k (x - x^{ref}_k) - \\alpha_k` of all players' controls at step ``k``.
The policy of a strategy cluster at a state is the distribution of its member games' laws
evaluated there: :func:`feedback_actions` gives every game's action at given states, and
:func:`~stratexplain.policies.member_policies` turns the members' actions into a Gaussian per
cluster (their mean and covariance, shrunk toward all games'), so the policies and the
permutation null of :mod:`stratexplain.critical` come from all of a cluster's games, not from one
representative.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from stratexplain._validation import check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.critical import Gaussian
from stratexplain.data import TrajectoryDataset
from stratexplain.policies import DEFAULT_SMOOTHING, member_statistics

__all__ = ["feedback_action", "feedback_actions", "strategy_policies"]

_REQUIRED = ("xs", "us", "P", "alpha")


def _check_extras(dataset: TrajectoryDataset) -> None:
    missing = [key for key in _REQUIRED if key not in dataset.extras]
    if missing:
        raise _fail(
            "dataset", f"extras without {missing}", "solved games with their feedback strategies"
        )


def feedback_action(
    extras: dict[str, np.ndarray], game: int, state: np.ndarray, step: int
) -> np.ndarray:
    """All players' controls of game ``game``'s feedback strategy at ``state`` and ``step``.

    Parameters
    ----------
    extras : dict of arrays
        The extras of solved games (``xs``, ``us``, ``P``, ``alpha``).
    game : int
        Index of the game.
    state : array, shape (12,)
    step : int
        Clipped to the horizon.

    Examples
    --------
    >>> extras = {"xs": np.zeros((1, 3, 2)), "us": np.ones((1, 2, 1)),
    ...           "P": np.ones((1, 2, 1, 2)), "alpha": np.zeros((1, 2, 1))}
    >>> feedback_action(extras, 0, np.array([1.0, 2.0]), 7).tolist()
    [-2.0]
    """
    xs, us, P, alpha = (np.asarray(extras[key][game]) for key in _REQUIRED)
    k = int(np.clip(step, 0, len(us) - 1))
    return us[k] - P[k] @ (np.asarray(state, dtype=float) - xs[k]) - alpha[k]


def feedback_actions(
    dataset: TrajectoryDataset, states: np.ndarray, steps: np.ndarray
) -> np.ndarray:
    """Every game's feedback strategy at each of ``K`` states and steps.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Solved games, whose ``extras`` hold ``xs``, ``us``, ``P`` and ``alpha``.
    states : array, shape (K, n)
    steps : array of int, shape (K,)
        Clipped to the horizon.

    Returns
    -------
    ndarray of shape (l, K, m)
        ``[g, r]`` is :func:`feedback_action` of game ``g`` at ``states[r]``, ``steps[r]``.
    """
    _check_extras(dataset)
    states = np.asarray(states, dtype=float)
    xs, us, P, alpha = (np.asarray(dataset.extras[key]) for key in _REQUIRED)
    steps = np.asarray(steps, dtype=int)
    if states.ndim != 2 or states.shape[1] != xs.shape[-1] or steps.shape != (len(states),):
        raise _fail(
            "states",
            f"states of shape {states.shape} and steps of shape {steps.shape}",
            f"(K, {xs.shape[-1]}) states and (K,) steps",
        )
    k = np.clip(steps, 0, us.shape[1] - 1)
    dx = states[None] - xs[:, k]
    return us[:, k] - np.einsum("gKmn,gKn->gKm", P[:, k], dx) - alpha[:, k]


def strategy_policies(
    dataset: TrajectoryDataset,
    clusters: StrategyClusters,
    smoothing: float = DEFAULT_SMOOTHING,
) -> list[Callable[[np.ndarray, int], Gaussian]]:
    """One Gaussian policy per strategy cluster, from all its member games' feedback strategies.

    At ``(state, step)`` cluster ``i``'s policy has the mean and (biased) covariance of its
    members' actions there, shrunk toward all games' actions with the weight of ``smoothing``
    pseudo-games (:func:`~stratexplain.policies.member_policies`, which evaluates the same laws
    for every state at once).

    Parameters
    ----------
    dataset : TrajectoryDataset
        Solved games (from :func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`), whose
        ``extras`` hold the strategies ``xs``, ``us``, ``P`` and ``alpha``.
    clusters : StrategyClusters
    smoothing : float
        ``kappa`` > 0.

    Returns
    -------
    list of callables
        Per cluster, ``policy(state, step) -> Gaussian`` over all players' controls.
    """
    _check_extras(dataset)
    kappa = check_number("smoothing", smoothing, low=0, low_open=True)
    onehot = np.eye(clusters.k)[np.asarray(clusters.labels)].T[None]

    def policy(cluster: int) -> Callable[[np.ndarray, int], Gaussian]:
        def at(state: np.ndarray, step: int) -> Gaussian:
            u = feedback_actions(dataset, np.asarray(state, dtype=float)[None], np.array([step]))
            stats = member_statistics(u, np.arange(1), np.ones((len(dataset), 1)), kappa)
            mean, cov = stats.gaussians(onehot)
            return Gaussian(mean[0, cluster, 0], cov[0, cluster, 0])

        return at

    return [policy(c) for c in range(clusters.k)]
