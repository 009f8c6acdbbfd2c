"""The strategy clusters of solved social navigation games: the latents compared, k over data
seeds, and the k table (both games x perturbation scales x latents x the 5% rule).

Paper: Sec. VII.
Guide: docs/social-navigation.md.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score

from stratexplain._validation import fail as _fail
from stratexplain.clustering import (
    SilhouetteSweep,
    cluster_strategies,
    k_over_seeds,
    silhouette_sweep,
)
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
    "latent_sweeps",
    "restrict_sweep",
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


def _latent_vectors(dataset: TrajectoryDataset, latent: str) -> np.ndarray:
    """The latent strategy vectors of a dataset's solved games (from their extras)."""
    extras = _solved(dataset)
    start = dataset.metadata.get("response_start")
    return game_latents(
        extras["xs"], latent, us=extras["us"], P=extras["P"], alpha=extras["alpha"],
        start=None if start is None else np.asarray(start, dtype=float),
    )  # fmt: skip


def latent_sweeps(
    dataset: TrajectoryDataset,
    latents: Sequence[str] = ("response", "positions", "policy", "policy_pca"),
    k_range: Iterable[int] = range(2, 13),
    seed: int = 0,
    n_init: int = 10,
    threads: int | None = 1,
) -> dict[str, SilhouetteSweep]:
    """k-means and silhouette at every k of ``k_range`` on each latent of the dataset's games.

    Each latent is computed from the games' extras and scaled as
    :func:`latent_clustering_options` says, then swept once
    (:func:`~stratexplain.clustering.silhouette_sweep`): every rule (the 5% rule or none) and
    every narrower k range (:func:`restrict_sweep`) is then read from the same fits, with the
    numbers :func:`~stratexplain.clustering.cluster_strategies` gives.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Solved games (:func:`~stratexplain.tasks.socialnav.dataset.solve_dataset`), all of
        which are clustered (subset the converged ones first).
    latents : sequence of str
    k_range : iterable of int
    seed, n_init, threads
        As for :func:`~stratexplain.clustering.silhouette_sweep`.

    Returns
    -------
    dict of str to SilhouetteSweep
        Keyed by the latents' canonical names.
    """
    ks = list(k_range)
    sweeps = {}
    for latent in [canonical_latent(name) for name in latents]:
        z = _latent_vectors(dataset, latent)
        sweeps[latent] = silhouette_sweep(
            z, ks, seed=seed, n_init=n_init, threads=threads, **latent_clustering_options(latent)
        )
    return sweeps


def restrict_sweep(sweep: SilhouetteSweep, k_range: Iterable[int]) -> SilhouetteSweep:
    """The part of a sweep at the k of ``k_range`` (each one the sweep tried).

    Examples
    --------
    >>> from stratexplain.clustering import silhouette_sweep
    >>> from stratexplain.data import synthetic_dataset
    >>> sweep = silhouette_sweep(synthetic_dataset(10, 3), range(2, 7))
    >>> restrict_sweep(sweep, [2, 3]).table["k"].tolist()
    [2, 3]
    """
    ks = sorted({int(k) for k in k_range})
    missing = sorted(set(ks) - set(sweep.table["k"].astype(int)))
    if missing or not ks:
        raise _fail(
            "k_range", ks, f"a nonempty subset of the sweep's k {sweep.table['k'].tolist()}"
        )
    table = sweep.table[sweep.table["k"].isin(ks)].reset_index(drop=True)
    labels = {k: v for k, v in sweep.labels.items() if k in ks}
    return SilhouetteSweep(table=table, labels=labels, n=sweep.n)


def compare_latents(
    dataset: TrajectoryDataset,
    latents: Sequence[str] = ("response", "positions", "policy", "policy_pca"),
    k_range: Iterable[int] | None = None,
    seed: int = 0,
    min_cluster_fraction: float = 0.05,
    min_cluster_size: int = 1,
    n_init: int = 10,
    sweeps: Mapping[str, SilhouetteSweep] | None = None,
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
    k_range : iterable of int, optional
        The k tried (default 2..8, as :func:`~stratexplain.clustering.cluster_strategies`).
    seed, min_cluster_fraction, min_cluster_size, n_init
        As for :func:`~stratexplain.clustering.cluster_strategies`, whose k and labels each row
        gives.
    sweeps : mapping of str to SilhouetteSweep, optional
        The latents' sweeps of these games (:func:`latent_sweeps`) over at least ``k_range``,
        to read instead of clustering again.

    Returns
    -------
    DataFrame
        One row per latent: ``latent``, ``dimension``, ``standardize``, ``pca``, ``k``,
        ``silhouette`` (at that k), ``sizes``, ``ari_passing_modes`` and ``note`` (why no k was
        chosen, when none was).
    """
    extras = _solved(dataset)
    n = len(extras["xs"])
    ks = list(range(2, min(8, n - 1) + 1)) if k_range is None else list(k_range)
    modes = passing_modes(extras["xs"])
    rows = []
    for latent in [canonical_latent(name) for name in latents]:
        scaling = latent_clustering_options(latent)
        z = _latent_vectors(dataset, latent)
        row: dict[str, Any] = {"latent": latent, "dimension": z.shape[1], **scaling}
        if sweeps is not None and latent in sweeps:
            sweep = restrict_sweep(sweeps[latent], ks)
        else:
            sweep = silhouette_sweep(z, ks, seed=seed, n_init=n_init, **scaling)
        k = sweep.pick(min_cluster_fraction, min_cluster_size)
        if k is None:
            rows.append({**row, "k": None, "silhouette": None, "sizes": None,
                         "ari_passing_modes": None,
                         "note": f"no k in {ks} gives clusters of at least "
                                 f"max({min_cluster_size}, {min_cluster_fraction} of {n}) games"})  # fmt: skip
            continue
        labels = sweep.labels[k]
        rows.append({
            **row, "k": k, "silhouette": float(sweep.table.set_index("k").loc[k, "silhouette"]),
            "sizes": sorted(np.bincount(labels).tolist(), reverse=True),
            "ari_passing_modes": float(adjusted_rand_score(modes, labels)), "note": "",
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
    sweep: SilhouetteSweep, fractions: Sequence[float]
) -> tuple[list[dict[str, Any]], pd.DataFrame, dict[float, np.ndarray]]:
    """One latent of one game set: the k of each rule, the silhouette curve, the labels."""
    curve = sweep.table[["k", "silhouette", "min_size"]].copy()
    rows, labels = [], {}
    for fraction in fractions:
        k = sweep.pick(fraction)
        if k is None:
            rows.append({"min_cluster_fraction": fraction, "k": None, "silhouette": None,
                         "sizes": None})  # fmt: skip
            continue
        labels[fraction] = sweep.labels[k]
        rows.append({
            "min_cluster_fraction": fraction, "k": k,
            "silhouette": float(curve.loc[curve["k"] == k, "silhouette"].iloc[0]),
            "sizes": " ".join(
                str(v) for v in sorted(np.bincount(sweep.labels[k]).tolist(), reverse=True)
            ),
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
    sweeps: Mapping[tuple[str, float], Mapping[str, SilhouetteSweep]] | None = None,
    threads: int | None = 1,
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
    progress : bool
        Show a tqdm bar of the (game set, latent) sweeps.
    sweeps : mapping, optional
        Sweeps already computed (:func:`latent_sweeps` of the same games, converged ones alone
        when ``converged_only``, over at least ``k_range``), keyed by (game, scale) and then
        latent; those found are read instead of clustering again.
    threads : int or None
        For :func:`~stratexplain.clustering.silhouette_sweep`.

    Returns
    -------
    table : DataFrame
        One row per cell, the columns :data:`K_TABLE_COLUMNS` plus ``n_games`` (games
        clustered); ``k`` a nullable integer, missing (and ``silhouette``, ``sizes`` too) where
        no k passes the cell's rule; ``sizes`` the cluster sizes, largest first,
        space-separated.
    curves : DataFrame
        The silhouette curve of every (game, scale, latent): ``k``, ``silhouette``,
        ``min_size``.
    labels : dict
        The cluster labels of each cell, keyed ``(game, scale, latent, min_cluster_fraction)``.

    Notes
    -----
    Every cell's numbers are those of
    :func:`~stratexplain.clustering.cluster_strategies` on the same vectors and k range, with
    ``min_cluster_fraction`` the cell's rule; they are computed by
    :func:`~stratexplain.clustering.silhouette_sweep` (an isometric embedding, one distance
    matrix per latent, one fit per k for both rules).
    """
    from stratexplain.progress import progress_bar as tqdm

    ks = list(k_range)
    latents = [canonical_latent(latent) for latent in latents]
    given = {} if sweeps is None else sweeps
    rows, curves, labels = [], [], {}
    cells = [(key, latent) for key in datasets for latent in latents]
    for (game, scale), latent in tqdm(cells, desc="k table", unit="sweep", disable=not progress):
        found = given.get((game, scale), {}).get(latent)
        if found is not None:
            sweep = restrict_sweep(found, ks)
        else:
            ds = datasets[(game, scale)]
            if converged_only:
                ds = ds.subset(np.asarray(ds.extras["converged"], dtype=bool))
            sweep = silhouette_sweep(
                _latent_vectors(ds, latent), ks, seed=seed, threads=threads,
                **latent_clustering_options(latent),
            )  # fmt: skip
        head = {"game": game, "scale": float(scale), "latent": latent}
        cell_rows, curve, cell_labels = _cell_rows(sweep, min_cluster_fractions)
        rows += [{**head, **row, "n_games": sweep.n} for row in cell_rows]
        curves.append(curve.assign(**head)[["game", "scale", "latent", "k", "silhouette",
                                            "min_size"]])  # fmt: skip
        labels.update({(game, float(scale), latent, f): lab for f, lab in cell_labels.items()})
    table = pd.DataFrame(rows, columns=[*K_TABLE_COLUMNS, "n_games"])
    table["k"] = table["k"].astype("Int64")  # integers, empty where no k passes the rule
    return table, pd.concat(curves, ignore_index=True), labels
