"""The strategy clusters of solved social navigation games: latents compared, k over data seeds.

Each latent strategy vector of :func:`~stratexplain.tasks.socialnav.dataset.game_latents` is
clustered the same way (:func:`~stratexplain.clustering.cluster_strategies`: k-means, k by
silhouette) and the clusters are compared with the games' passing modes
(:func:`~stratexplain.tasks.socialnav.metrics.passing_modes`) by the adjusted Rand index; and the
k that silhouette analysis picks is counted over datasets of several seeds.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score

from stratexplain._validation import check_choice
from stratexplain._validation import fail as _fail
from stratexplain.clustering import cluster_strategies, k_over_seeds
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.dataset import LATENTS, game_latents
from stratexplain.tasks.socialnav.metrics import passing_modes

__all__ = ["STRATEGY_PCA", "compare_latents", "k_by_seed", "latent_clustering_options"]

#: Principal components kept of the standardised raw strategy latent (``"strategy"``): its
#: 7,722 numbers per game are gains and feedforward terms of mixed scale, and a few games' gains
#: are hundreds of times the median, so k-means on them unscaled puts one game in a cluster of
#: its own.
STRATEGY_PCA = 10


def latent_clustering_options(latent: str) -> dict[str, Any]:
    """How each latent is scaled before k-means: ``standardize`` and ``pca`` of
    :func:`~stratexplain.clustering.cluster_strategies`.

    The responses, positions and states are in common units along the whole game (m, or m with
    m/s and rad) and are clustered as they are; the raw strategy is standardised and reduced to
    :data:`STRATEGY_PCA` components.

    Examples
    --------
    >>> latent_clustering_options("response"), latent_clustering_options("strategy")
    ({'standardize': False, 'pca': None}, {'standardize': True, 'pca': 10})
    """
    check_choice("latent", latent, LATENTS)
    if latent == "strategy":
        return {"standardize": True, "pca": STRATEGY_PCA}
    return {"standardize": False, "pca": None}


def _solved(dataset: TrajectoryDataset) -> dict[str, np.ndarray]:
    missing = [key for key in ("xs", "us", "P", "alpha") if key not in dataset.extras]
    if missing:
        raise _fail(
            "dataset",
            f"extras without {missing}",
            "solved games (solve_dataset) with their strategies",
        )
    return {key: np.asarray(dataset.extras[key]) for key in ("xs", "us", "P", "alpha")}


def compare_latents(
    dataset: TrajectoryDataset,
    latents: Sequence[str] = ("response", "positions", "strategy"),
    k_range: Iterable[int] | None = None,
    seed: int = 0,
    **options: Any,
) -> pd.DataFrame:
    """Cluster the games on each latent and compare the clusters with the passing modes.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Solved games (:func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`); their extras
        give every latent.
    latents : sequence of str
        Latents of :data:`~stratexplain.tasks.socialnav.dataset.LATENTS`, each scaled as
        :func:`latent_clustering_options` says.
    k_range, seed, **options
        For :func:`~stratexplain.clustering.cluster_strategies` (``min_cluster_fraction`` and the
        like).

    Returns
    -------
    DataFrame
        One row per latent: ``latent``, ``dimension``, ``standardize``, ``pca``, ``k``,
        ``silhouette`` (at that k), ``sizes``, ``ari_passing_modes`` and ``note`` (why no k was
        chosen, when none was).
    """
    extras = _solved(dataset)
    ks = None if k_range is None else list(k_range)
    start = dataset.metadata.get("response_start")
    modes = passing_modes(extras["xs"])
    rows = []
    for latent in latents:
        scaling = latent_clustering_options(latent)
        z = game_latents(
            extras["xs"], latent, us=extras["us"], P=extras["P"], alpha=extras["alpha"],
            start=None if start is None else np.asarray(start, dtype=float),
        )  # fmt: skip
        row: dict[str, Any] = {"latent": latent, "dimension": z.shape[1], **scaling}
        try:
            result = cluster_strategies(z, k_range=ks, seed=seed, **scaling, **options)
        except ValueError as err:
            rows.append({**row, "k": None, "silhouette": None, "sizes": None,
                         "ari_passing_modes": None, "note": str(err)})  # fmt: skip
            continue
        scores = result.silhouette_scores()
        rows.append({
            **row, "k": result.k, "silhouette": scores[result.k],
            "sizes": sorted(result.sizes.tolist(), reverse=True),
            "ari_passing_modes": float(adjusted_rand_score(modes, result.labels)), "note": "",
        })  # fmt: skip
    return pd.DataFrame(rows)


def k_by_seed(
    task: Any,
    seeds: Iterable[int],
    n: int = 500,
    latent: str = "response",
    k_range: Iterable[int] | None = None,
    converged_only: bool = True,
    **options: Any,
) -> pd.DataFrame:
    """The k that silhouette analysis picks for the games of each data seed.

    For each seed, ``task.dataset(n, seed=seed, latent=latent)`` solves ``n`` perturbed games,
    the converged ones (``converged_only``) are clustered as the notebook clusters them
    (:func:`latent_clustering_options`), with the same seed, by
    :func:`~stratexplain.clustering.k_over_seeds`.

    Returns
    -------
    DataFrame
        :func:`~stratexplain.clustering.k_over_seeds`' table, one row per seed, with
        ``ari_passing_modes`` (of the clusters at the picked k) and ``n_converged`` added.
    """
    check_choice("latent", latent, LATENTS)
    scaling = latent_clustering_options(latent)
    ks = None if k_range is None else list(k_range)
    datasets: dict[int, TrajectoryDataset] = {}
    converged: dict[int, int] = {}

    def make(seed: int) -> TrajectoryDataset:
        ds = task.dataset(n, seed=seed, latent=latent, progress=False)
        keep = np.asarray(ds.extras["converged"], dtype=bool)
        converged[seed] = int(keep.sum())
        if converged_only:
            ds = ds.subset(keep)
        datasets[seed] = ds
        return ds

    table = k_over_seeds(make, seeds, k_range=ks, **scaling, **options)
    aris = []
    for row in table.itertuples():
        ds = datasets[int(row.seed)]
        result = cluster_strategies(ds, k=int(row.k), k_range=[int(row.k)], seed=int(row.seed),
                                    **scaling, **options)  # fmt: skip
        modes = passing_modes(np.asarray(ds.extras["xs"]))
        aris.append(float(adjusted_rand_score(modes, result.labels)))
    table["ari_passing_modes"] = aris
    table["n_converged"] = [converged[int(s)] for s in table["seed"]]
    return table
