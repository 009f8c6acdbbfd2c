"""The strategy clusters of solved social navigation games: latents compared, k over data seeds.

Each latent strategy vector of :func:`~stratexplain.tasks.socialnav.dataset.game_latents` is
clustered the same way (:func:`~stratexplain.clustering.cluster_strategies`: k-means, k by
silhouette) and the clusters are compared with the games' passing modes
(:func:`~stratexplain.tasks.socialnav.metrics.passing_modes`) by the adjusted Rand index; and the
k that silhouette analysis picks is counted over datasets of several seeds.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score

from stratexplain._validation import fail as _fail
from stratexplain.clustering import cluster_strategies, k_over_seeds
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.dataset import canonical_latent, game_latents
from stratexplain.tasks.socialnav.metrics import passing_modes

__all__ = [
    "K_TABLE_COLUMNS",
    "K_TABLE_LATENTS",
    "STRATEGY_PCA",
    "compare_latents",
    "k_by_seed",
    "k_table",
    "label_agreement",
    "latent_clustering_options",
]

#: Principal components kept of the standardised policy latent (``"policy_pca"``): its 7,722
#: numbers per game are gains and feedforward terms of mixed scale, and a few games' gains are
#: hundreds of times the median, so k-means on them unscaled (``"policy"``) tends to put a few
#: games in clusters of their own.
STRATEGY_PCA = 10


def latent_clustering_options(latent: str) -> dict[str, Any]:
    """How each latent is scaled before k-means: ``standardize`` and ``pca`` of
    :func:`~stratexplain.clustering.cluster_strategies`.

    The responses, positions and states are in common units along the whole game (m, or m with
    m/s and rad) and are clustered as they are, and so is ``"policy"``, the literal z = (P,
    alpha); ``"policy_pca"`` (deprecated name ``"strategy"``) is the same z standardised and
    reduced to :data:`STRATEGY_PCA` components.

    Examples
    --------
    >>> latent_clustering_options("policy"), latent_clustering_options("policy_pca")
    ({'standardize': False, 'pca': None}, {'standardize': True, 'pca': 10})
    """
    latent = canonical_latent(latent)
    if latent == "policy_pca":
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
    latents: Sequence[str] = ("response", "positions", "policy", "policy_pca"),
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
    for latent in [canonical_latent(name) for name in latents]:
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
    latent = canonical_latent(latent)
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


#: The columns of :func:`k_table`.
K_TABLE_COLUMNS = (
    "game",
    "scale",
    "latent",
    "min_cluster_fraction",
    "k",
    "silhouette",
    "sizes",
)

#: The latents of the k table, in its order.
K_TABLE_LATENTS = ("response", "positions", "policy", "policy_pca")


def label_agreement(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    """How two partitions of the same games agree: the adjusted Rand index, and the fraction of
    games with the same label once the labels are matched one-to-one (Hungarian matching on the
    contingency table, so a relabelled copy agrees fully).

    Examples
    --------
    >>> label_agreement(np.array([0, 0, 1, 1]), np.array([1, 1, 0, 0]))
    {'ari': 1.0, 'matched_fraction': 1.0}
    >>> label_agreement(np.array([0, 0, 1, 1]), np.array([0, 1, 0, 1]))["matched_fraction"]
    0.5
    """
    from scipy.optimize import linear_sum_assignment

    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.ndim != 1 or len(a) == 0:
        raise _fail("a, b", f"arrays of shapes {a.shape}, {b.shape}", "two equal 1-D label arrays")
    table = pd.crosstab(a, b).to_numpy()
    rows, cols = linear_sum_assignment(-table)
    return {
        "ari": float(adjusted_rand_score(a, b)),
        "matched_fraction": float(table[rows, cols].sum() / len(a)),
    }


def _cell_rows(
    z: np.ndarray, latent: str, ks: list[int], fractions: Sequence[float], seed: int
) -> tuple[list[dict[str, Any]], pd.DataFrame, dict[float, np.ndarray]]:
    """One latent of one game set: the k of each rule, the silhouette curve, the labels."""
    scaling = latent_clustering_options(latent)
    free = cluster_strategies(z, k_range=ks, seed=seed, min_cluster_fraction=0.0, **scaling)
    curve = free.silhouette[["k", "silhouette", "min_size"]].copy()
    rows, labels = [], {}
    n = len(z)
    for fraction in fractions:
        smallest = max(1, int(np.ceil(fraction * n - 1e-9)))
        eligible = curve[curve["silhouette"].notna() & (curve["min_size"] >= smallest)]
        if eligible.empty:
            rows.append({"min_cluster_fraction": fraction, "k": None, "silhouette": None,
                         "sizes": None})  # fmt: skip
            continue
        k = int(eligible.loc[eligible["silhouette"].idxmax(), "k"])
        fit = free if k == free.k else cluster_strategies(
            z, k=k, k_range=[k], seed=seed, min_cluster_fraction=0.0, **scaling
        )  # fmt: skip
        labels[fraction] = fit.labels
        rows.append({
            "min_cluster_fraction": fraction, "k": k,
            "silhouette": float(curve.loc[curve["k"] == k, "silhouette"].iloc[0]),
            "sizes": " ".join(str(s) for s in sorted(fit.sizes.tolist(), reverse=True)),
        })  # fmt: skip
    return rows, curve, labels


def k_table(
    datasets: Mapping[tuple[str, float], TrajectoryDataset],
    latents: Sequence[str] = K_TABLE_LATENTS,
    k_range: Iterable[int] = range(2, 13),
    min_cluster_fractions: Sequence[float] = (0.05, 0.0),
    seed: int = 0,
    converged_only: bool = True,
    progress: bool = True,
) -> tuple[pd.DataFrame, pd.DataFrame, dict[tuple[str, float, str, float], np.ndarray]]:
    """The k silhouette analysis picks in every cell of games x latents x the 5% rule.

    Parameters
    ----------
    datasets : mapping of (game, scale) to TrajectoryDataset
        Solved games (:func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`) of each game
        and perturbation scale; every latent is computed from their extras, so each set is
        solved once.
    latents : sequence of str
        Latents (:data:`K_TABLE_LATENTS`), each scaled as :func:`latent_clustering_options` says.
    k_range : iterable of int
        The k tried (2..12).
    min_cluster_fractions : sequence of float
        The rules: a k is eligible when its smallest cluster holds at least this fraction of the
        games (0.05, the notebooks' rule, and 0: silhouette alone). One k-means fit per k serves
        every rule.
    seed : int
        k-means' seed.
    converged_only : bool
        Cluster the converged games alone.

    Returns
    -------
    table : DataFrame
        One row per cell, the columns :data:`K_TABLE_COLUMNS` plus ``n_games`` (games
        clustered); ``sizes`` the cluster sizes, largest first, space-separated.
    curves : DataFrame
        The silhouette curve of every (game, scale, latent): ``k``, ``silhouette``,
        ``min_size``.
    labels : dict
        The cluster labels of each cell, keyed ``(game, scale, latent, min_cluster_fraction)``.
    """
    from tqdm.auto import tqdm

    ks = list(k_range)
    latents = [canonical_latent(latent) for latent in latents]
    rows, curves, labels = [], [], {}
    cells = [(key, latent) for key in datasets for latent in latents]
    for (game, scale), latent in tqdm(cells, desc="k table", unit="cell", disable=not progress):
        ds = datasets[(game, scale)]
        if converged_only:
            ds = ds.subset(np.asarray(ds.extras["converged"], dtype=bool))
        extras = _solved(ds)
        start = ds.metadata.get("response_start")
        z = game_latents(
            extras["xs"], latent, us=extras["us"], P=extras["P"], alpha=extras["alpha"],
            start=None if start is None else np.asarray(start, dtype=float),
        )  # fmt: skip
        head = {"game": game, "scale": float(scale), "latent": latent}
        cell_rows, curve, cell_labels = _cell_rows(z, latent, ks, min_cluster_fractions, seed)
        rows += [{**head, **row, "n_games": len(z)} for row in cell_rows]
        curves.append(curve.assign(**head)[["game", "scale", "latent", "k", "silhouette",
                                            "min_size"]])  # fmt: skip
        labels.update({(game, float(scale), latent, f): lab for f, lab in cell_labels.items()})
    table = pd.DataFrame(rows, columns=[*K_TABLE_COLUMNS, "n_games"])
    return table, pd.concat(curves, ignore_index=True), labels
