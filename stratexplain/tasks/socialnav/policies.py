"""What social navigation contributes to critical states: Gaussian strategy-conditioned policies.

The policy of a strategy cluster is the feedback Nash strategy of its representative game,
:math:`u = u^{ref}_k - P_k (x - x^{ref}_k) - \\alpha_k`, with Gaussian action noise of standard
deviation ``action_std`` on every control, so :math:`\\pi(\\cdot \\mid x, z_i) = \\mathcal{N}(u_i(x, k),
\\sigma^2 I)` and the KL divergences of appendix A have a closed form.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from stratexplain._validation import check_number
from stratexplain._validation import fail as _fail
from stratexplain.clustering import StrategyClusters
from stratexplain.critical import Gaussian
from stratexplain.data import TrajectoryDataset

__all__ = ["feedback_action", "strategy_policies"]

_REQUIRED = ("xs", "us", "P", "alpha")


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


def strategy_policies(
    dataset: TrajectoryDataset, clusters: StrategyClusters, action_std: float = 0.5
) -> list[Callable[[np.ndarray, int], Gaussian]]:
    """One Gaussian policy per strategy cluster, from its representative game's feedback strategy.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Solved games (from :func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`), whose
        ``extras`` hold the strategies ``xs``, ``us``, ``P`` and ``alpha``.
    clusters : StrategyClusters
    action_std : float
        Standard deviation of the action noise, > 0.

    Returns
    -------
    list of callables
        Per cluster, ``policy(state, step) -> Gaussian`` over all players' controls.
    """
    missing = [key for key in _REQUIRED if key not in dataset.extras]
    if missing:
        raise _fail(
            "dataset", f"extras without {missing}", "solved games with their feedback strategies"
        )
    action_std = check_number("action_std", action_std, low=0, low_open=True)
    m = np.asarray(dataset.extras["us"]).shape[-1]
    cov = action_std**2 * np.eye(m)
    extras = dict(dataset.extras)
    return [
        lambda state, step, _g=int(j): Gaussian(feedback_action(extras, _g, state, step), cov)
        for j in clusters.representatives
    ]
