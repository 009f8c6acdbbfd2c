"""How much the per-soup clusters owe to structure, and how much to hand-set weights.

Paper: Sec. IV-A on real teams (beyond the paper).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd
from sklearn.cluster import KMeans
from sklearn.metrics import adjusted_rand_score, silhouette_score

from stratexplain._validation import check_int, check_number
from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.overcooked.dataset import QUARTERS, ROLE_FEATURES
from stratexplain.tasks.overcooked.encoding import AGENTS

__all__ = ["reweight_latents", "shuffled_silhouette", "weight_sensitivity"]


def _silhouette(x: np.ndarray, k: int, seed: int, n_init: int) -> float:
    if len(np.unique(x, axis=0)) < k:
        return float("nan")
    labels = KMeans(n_clusters=k, n_init=n_init, random_state=seed).fit_predict(x)
    if len(np.unique(labels)) < 2:
        return float("nan")
    return float(silhouette_score(x, labels))


def shuffled_silhouette(
    latents: np.ndarray | TrajectoryDataset,
    k_range: Iterable[int],
    n_shuffles: int = 20,
    seed: int = 0,
    n_init: int = 4,
) -> pd.DataFrame:
    """The mean silhouette of a column-shuffled null, per k.

    Parameters
    ----------
    latents : array of shape (l, q) or TrajectoryDataset
        The vectors the real clusters were computed on (a dataset's ``latents``).
    k_range : iterable of int
        The k of the real silhouette curve.
    n_shuffles : int
        Seeded null data sets (each column permuted on its own).
    seed : int
    n_init : int
        k-means restarts per fit.

    Returns
    -------
    DataFrame
        ``k``, ``null_silhouette`` (mean over the shuffles), ``null_low`` and ``null_high``
        (their 5% and 95% quantiles), ``n_shuffles``.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> blobs = np.r_[rng.normal(0, 0.1, (20, 2)), rng.normal(3, 0.1, (20, 2))]
    >>> table = shuffled_silhouette(blobs, [2], n_shuffles=3)
    >>> bool(table["null_silhouette"].iloc[0] < 0.8)  # shuffling x against y makes 4 blobs
    True
    """
    x = np.asarray(latents.latents if isinstance(latents, TrajectoryDataset) else latents, float)
    if x.ndim != 2 or len(x) < 3:
        raise ValueError(f"latents: got shape {x.shape}; expected (l, q) with l >= 3")
    n_shuffles = check_int("n_shuffles", n_shuffles, low=1)
    n_init = check_int("n_init", n_init, low=1)
    ks = sorted({check_int("k_range", k, low=2, high=len(x) - 1) for k in k_range})
    if not ks:
        raise ValueError("k_range: got an empty range; expected at least one k >= 2")
    rng = np.random.default_rng(seed)
    scores = np.full((n_shuffles, len(ks)), np.nan)
    for b in range(n_shuffles):
        null = np.column_stack([rng.permutation(col) for col in x.T])
        for i, k in enumerate(ks):
            scores[b, i] = _silhouette(null, k, seed + b, n_init)
    with np.errstate(all="ignore"):
        return pd.DataFrame(
            {
                "k": ks,
                "null_silhouette": np.nanmean(scores, axis=0),
                "null_low": np.nanquantile(scores, 0.05, axis=0),
                "null_high": np.nanquantile(scores, 0.95, axis=0),
                "n_shuffles": n_shuffles,
            }
        )


def reweight_latents(
    dataset: TrajectoryDataset, pot_weight: float, occupancy_weight: float
) -> np.ndarray:
    """The dataset's latent vectors with other pot and occupancy weights (the roles unchanged).

    The pot and occupancy columns are divided by the dataset's own weights and multiplied by the
    new ones, so the dataset's weights must be positive.
    """
    pot_weight = check_number("pot_weight", pot_weight, low=0)
    occupancy_weight = check_number("occupancy_weight", occupancy_weight, low=0)
    meta = dataset.metadata
    old_pot, old_occ = float(meta.get("pot_weight", 0)), float(meta.get("occupancy_weight", 0))
    if old_pot <= 0 or old_occ <= 0:
        raise ValueError(
            f"dataset: got pot_weight {old_pot} and occupancy_weight {old_occ}; expected a "
            "dataset made with positive weights (their columns are rescaled)"
        )
    n_roles = len(ROLE_FEATURES)
    width = n_roles + 1 + len(AGENTS) * len(QUARTERS)
    x = np.array(dataset.latents, dtype=float)
    if x.shape[1] != width:
        raise ValueError(
            f"dataset: got latents of width {x.shape[1]}; expected {width} (episode_dataset)"
        )
    x[:, n_roles] *= pot_weight / old_pot
    x[:, n_roles + 1 :] *= occupancy_weight / old_occ
    return x


def _grouping(dataset: TrajectoryDataset, keys: Sequence[str]) -> np.ndarray:
    ex = dataset.extras
    combos = pd.Series(list(zip(*(ex[k].tolist() for k in keys), strict=True)))
    return pd.factorize(combos)[0]


def weight_sensitivity(
    dataset: TrajectoryDataset,
    weights: Sequence[float] = (0.0, 0.1, 0.25, 0.5, 1.0),
    k_range: Iterable[int] = range(2, 9),
    seed: int = 0,
    min_cluster_fraction: float = 0.05,
    n_shuffles: int = 10,
) -> pd.DataFrame:
    """The k silhouette analysis picks as the pot and occupancy weight changes (both set alike).

    Parameters
    ----------
    dataset : TrajectoryDataset
        Soup episodes made with positive weights (:func:`reweight_latents`).
    weights : sequence of float
        The pot-and-occupancy weights to try.
    k_range, seed, min_cluster_fraction
        As for :func:`~stratexplain.clustering.cluster_strategies`.
    n_shuffles : int
        Shuffles of the column-shuffled null at the chosen k (0: none).

    Returns
    -------
    DataFrame
        One row per weight: ``weight``, ``k``, ``silhouette`` (at k), ``null_silhouette`` (the
        column-shuffled null at k), ``ari_serve_roles`` (adjusted Rand index against the grouping
        by who fetched the dish, plated and served), ``ari_role_combinations`` (against the full
        role combinations), ``ari_pot`` (against the pot), ``sizes`` (``"no eligible k"``, the
        other entries NaN, where too few distinct vectors are left at a weight).
    """
    ks = list(k_range)
    by_serving = _grouping(dataset, ["dish_P1", "plate_P1", "serve_P1"])
    combos = pd.factorize(pd.Series(dataset.extras["role_combination"]))[0]
    pots = dataset.extras["pot"].astype(int)
    rows = []
    for w in weights:
        x = reweight_latents(dataset, w, w)
        try:
            clusters = cluster_strategies(
                x, k_range=ks, seed=seed, min_cluster_fraction=min_cluster_fraction
            )
        except ValueError:
            # Too few distinct vectors at this weight (e.g. every soup the same roles, the pot
            # and occupancy weighed 0): no k is eligible, which the row says.
            rows.append({"weight": float(w), "k": np.nan, "sizes": "no eligible k"})
            continue
        k = clusters.k
        null = (
            shuffled_silhouette(x, [k], n_shuffles=n_shuffles, seed=seed)["null_silhouette"].iloc[0]
            if n_shuffles
            else np.nan
        )
        rows.append(
            {
                "weight": float(w),
                "k": k,
                "silhouette": clusters.silhouette_scores()[k],
                "null_silhouette": float(null),
                "ari_serve_roles": float(adjusted_rand_score(by_serving, clusters.labels)),
                "ari_role_combinations": float(adjusted_rand_score(combos, clusters.labels)),
                "ari_pot": float(adjusted_rand_score(pots, clusters.labels)),
                "sizes": " ".join(str(s) for s in clusters.sizes.tolist()),
            }
        )
    columns = ["weight", "k", "silhouette", "null_silhouette", "ari_serve_roles",
               "ari_role_combinations", "ari_pot", "sizes"]  # fmt: skip
    return pd.DataFrame(rows, columns=columns)
