"""Strategy clustering (paper Sec. IV-A): k-means on the latent strategy vectors, k by silhouette.

Paper: Sec. IV-A.
Guide: docs/method.md.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.cluster import KMeans
from sklearn.decomposition import PCA
from sklearn.manifold import TSNE
from sklearn.metrics import silhouette_samples
from sklearn.preprocessing import StandardScaler

from stratexplain.data import TrajectoryDataset

__all__ = [
    "StrategyClusters",
    "cluster_strategies",
    "embed_tsne",
    "k_over_seeds",
    "prepare_latents",
]


@dataclass(frozen=True, eq=False)
class StrategyClusters:
    """The strategy clusters of a set of latent strategy vectors.

    Attributes
    ----------
    k : int
        Number of strategy clusters.
    labels : ndarray of int, shape (l,)
        Strategy cluster of each trajectory, numbered ``0..k-1`` in order of first appearance in the
        data (so the numbering does not depend on k-means' internal order).
    centers : ndarray, shape (k, q)
        The cluster centres :math:`z^*_i` in the latent space (mapped back through the
        standardisation and PCA when those were used).
    representatives : ndarray of int, shape (k,)
        For each cluster, the index of the member trajectory nearest to its centre.
    silhouette : DataFrame
        One row per k tried: ``k``, ``silhouette`` (mean silhouette score), ``inertia``,
        ``min_size`` (the smallest cluster), ``eligible`` (its smallest cluster is large enough
        to be chosen) and ``selected`` (the chosen k).
    sample_silhouette : ndarray, shape (l,)
        The silhouette value of every trajectory at the chosen k.
    features : ndarray, shape (l, d)
        The vectors k-means clustered (after standardisation and PCA).
    feature_centers : ndarray, shape (k, d)
        The centres in that feature space.
    seed : int
        The seed used.
    """

    k: int
    labels: np.ndarray
    centers: np.ndarray
    representatives: np.ndarray
    silhouette: pd.DataFrame
    sample_silhouette: np.ndarray
    features: np.ndarray
    feature_centers: np.ndarray
    seed: int

    @property
    def sizes(self) -> np.ndarray:
        """Number of trajectories in each strategy cluster, shape (k,)."""
        return np.bincount(self.labels, minlength=self.k)

    def members(self, cluster: int) -> np.ndarray:
        """Indices of the trajectories in strategy cluster ``cluster``."""
        if (
            isinstance(cluster, bool)
            or not isinstance(cluster, int | np.integer)
            or not 0 <= cluster < self.k
        ):
            raise ValueError(f"cluster: got {cluster}; expected an index in [0, {self.k})")
        return np.flatnonzero(self.labels == cluster)

    def silhouette_scores(self) -> dict[int, float]:
        """Mean silhouette score of every k tried, ``{k: score}``."""
        return {
            int(k): float(s)
            for k, s in zip(self.silhouette["k"], self.silhouette["silhouette"], strict=True)
        }

    def to_frame(self) -> pd.DataFrame:
        """One row per strategy cluster: size, representative, mean silhouette of its members."""
        return pd.DataFrame(
            {
                "strategy": np.arange(self.k),
                "size": self.sizes,
                "representative": self.representatives,
                "mean_silhouette": [
                    float(self.sample_silhouette[self.labels == c].mean()) for c in range(self.k)
                ],
            }
        )


def _as_latents(latents: np.ndarray | TrajectoryDataset) -> np.ndarray:
    if isinstance(latents, TrajectoryDataset):
        return np.asarray(latents.latents, dtype=float)
    arr = np.asarray(latents, dtype=float)
    if arr.ndim != 2:
        raise ValueError(f"latents: got an array of shape {arr.shape}; expected shape (l, q)")
    if not np.all(np.isfinite(arr)):
        raise ValueError("latents: got non-finite values; expected finite numbers only")
    return arr


def prepare_latents(
    latents: np.ndarray | TrajectoryDataset,
    standardize: bool = False,
    pca: int | float | None = None,
    seed: int = 0,
) -> tuple[np.ndarray, StandardScaler | None, PCA | None]:
    """Standardise and/or reduce the latent strategy vectors as :func:`cluster_strategies` does.

    Parameters
    ----------
    latents : array of shape (l, q) or TrajectoryDataset
    standardize : bool
        Scale every latent dimension to zero mean and unit variance first.
    pca : int or float, optional
        Keep this many principal components (int), or enough to explain this fraction of the
        variance (float in (0, 1)).
    seed : int
        Seed of the (randomised) PCA solver.

    Returns
    -------
    features, scaler, pca_model
        The transformed vectors and the fitted transforms (``None`` where not used).
    """
    x = _as_latents(latents)
    scaler = pca_model = None
    if standardize:
        scaler = StandardScaler().fit(x)
        x = scaler.transform(x)
    if pca is not None:
        if isinstance(pca, bool) or not (
            (isinstance(pca, int | np.integer) and 1 <= pca <= min(x.shape))
            or (isinstance(pca, float) and 0.0 < pca < 1.0)
        ):
            raise ValueError(
                f"pca: got {pca!r}; expected a number of components in [1, {min(x.shape)}] "
                "or a variance fraction in (0, 1)"
            )
        pca_model = PCA(n_components=pca, random_state=seed).fit(x)
        x = pca_model.transform(x)
    return x, scaler, pca_model


def _check_k(k: int, n: int, name: str) -> int:
    if isinstance(k, bool) or not isinstance(k, int | np.integer):
        raise ValueError(f"{name}: got {k!r}; expected an integer number of clusters")
    if not 2 <= k <= n - 1:
        raise ValueError(
            f"{name}: got k = {k}; expected 2 <= k <= {n - 1} (silhouette analysis needs at least "
            f"2 clusters and fewer clusters than the {n} trajectories)"
        )
    return int(k)


def _canonical_order(labels: np.ndarray, k: int) -> np.ndarray:
    """Renumber clusters by the position of their first member."""
    first = [int(np.flatnonzero(labels == c)[0]) for c in range(k)]
    rank = np.empty(k, dtype=int)
    rank[np.argsort(first)] = np.arange(k)
    return rank


def cluster_strategies(
    latents: np.ndarray | TrajectoryDataset,
    k: int | None = None,
    k_range: Iterable[int] | None = None,
    seed: int = 0,
    standardize: bool = False,
    pca: int | float | None = None,
    n_init: int = 10,
    min_cluster_size: int = 1,
    min_cluster_fraction: float = 0.05,
) -> StrategyClusters:
    """Cluster latent strategy vectors with k-means, choosing k by silhouette analysis.

    Parameters
    ----------
    latents : array of shape (l, q) or TrajectoryDataset
        The latent strategy vectors (a dataset's ``latents`` are used).
    k : int, optional
        Number of strategy clusters. ``None`` picks the k of ``k_range`` with the best mean
        silhouette score (the smallest such k on a tie).
    k_range : iterable of int, optional
        The numbers of clusters to try (default 2 to 8, fewer for fewer than 9 trajectories); with ``k`` given, ``k`` is added to the sweep so the
        silhouette table always holds it.
    seed : int
        Seed of k-means (and PCA); the same seed gives the same labels.
    standardize, pca
        Optional standardisation and PCA of the latents first (see :func:`prepare_latents`).
    n_init : int
        k-means restarts per k; the run of lowest inertia is kept.
    min_cluster_size : int
        With ``k=None``, only a k whose every cluster has at least this many trajectories may be
        chosen (landmarks need 2 per strategy); the table's ``min_size`` column shows each k's
        smallest cluster.
    min_cluster_fraction : float
        With ``k=None``, nor a k whose smallest cluster holds less than this fraction of the
        trajectories (default 5%: a handful of odd trajectories is not a strategy of its own);
        0 turns the rule off. The table's ``eligible`` column says which k passed both rules.

    Returns
    -------
    StrategyClusters

    Raises
    ------
    ValueError
        Fewer than 3 trajectories, k outside ``[2, l - 1]``, or an empty ``k_range`` or one with a
        value outside ``[2, l - 1]``.

    Notes
    -----
    The silhouette of a trajectory is :math:`(b - a) / \\max(a, b)` with :math:`a` its mean
    Euclidean distance to the other members of its cluster and :math:`b` the smallest mean distance
    to the members of another cluster (Rousseeuw, 1987); the mean over all trajectories scores a
    clustering.

    Examples
    --------
    >>> from stratexplain.data import synthetic_dataset
    >>> result = cluster_strategies(synthetic_dataset(n_per_strategy=10, n_strategies=3))
    >>> result.k, result.sizes.tolist()
    (3, [10, 10, 10])
    """
    x_raw = _as_latents(latents)
    n = len(x_raw)
    if n < 3:
        raise ValueError(
            f"latents: got {n} trajectories; expected at least 3 for silhouette analysis"
        )
    if isinstance(n_init, bool) or not isinstance(n_init, int | np.integer) or n_init < 1:
        raise ValueError(f"n_init: got {n_init!r}; expected an integer >= 1")
    if (
        isinstance(min_cluster_size, bool)
        or not isinstance(min_cluster_size, int | np.integer)
        or not 1 <= min_cluster_size <= n // 2
    ):
        raise ValueError(
            f"min_cluster_size: got {min_cluster_size!r}; expected an integer in [1, {n // 2}]"
        )
    if (
        isinstance(min_cluster_fraction, bool)
        or not isinstance(min_cluster_fraction, int | float | np.number)
        or not 0.0 <= min_cluster_fraction <= 0.5
    ):
        raise ValueError(
            f"min_cluster_fraction: got {min_cluster_fraction!r}; expected a fraction in [0, 0.5]"
        )
    smallest = max(int(min_cluster_size), int(np.ceil(min_cluster_fraction * n - 1e-9)))
    ks = list(range(2, min(8, n - 1) + 1)) if k_range is None else list(k_range)
    if k is not None:
        k = _check_k(k, n, "k")
        ks = sorted(set(ks) | {k})
    if not ks:
        raise ValueError("k_range: got an empty range; expected at least one k in [2, l - 1]")
    for value in ks:
        _check_k(value, n, "k_range")
    ks = sorted(set(int(v) for v in ks))

    x, scaler, pca_model = prepare_latents(x_raw, standardize=standardize, pca=pca, seed=seed)
    n_distinct = len(np.unique(x, axis=0))
    rows, fits = [], {}
    for value in ks:
        if value > n_distinct:
            # Fewer distinct vectors than clusters: some clusters would be empty.
            rows.append({"k": value, "silhouette": np.nan, "inertia": np.nan})
            continue
        model = KMeans(n_clusters=value, n_init=n_init, random_state=seed).fit(x)
        samples = silhouette_samples(x, model.labels_)
        fits[value] = (model, samples)
        rows.append(
            {
                "k": value,
                "silhouette": float(samples.mean()),
                "inertia": float(model.inertia_),
                "min_size": int(np.bincount(model.labels_).min()),
            }
        )
    table = pd.DataFrame(rows, columns=["k", "silhouette", "inertia", "min_size"])
    table["eligible"] = table["silhouette"].notna() & (table["min_size"] >= smallest)
    if k is None:
        valid = table[table["eligible"]]
        if valid.empty:
            raise ValueError(
                f"latents: no k in {ks} gives distinct clusters of at least {smallest} "
                f"trajectories (min_cluster_size = {min_cluster_size}, min_cluster_fraction = "
                f"{min_cluster_fraction}); expected more (or more distinct) latent vectors"
            )
        k = int(valid.loc[valid["silhouette"].idxmax(), "k"])
    if k not in fits:
        raise ValueError(f"k: got k = {k}, which leaves empty clusters; expected fewer clusters")
    table["selected"] = table["k"] == k

    model, samples = fits[k]
    rank = _canonical_order(model.labels_, k)
    labels = rank[model.labels_]
    feature_centers = np.empty_like(model.cluster_centers_)
    feature_centers[rank] = model.cluster_centers_
    centers = feature_centers
    if pca_model is not None:
        centers = pca_model.inverse_transform(centers)
    if scaler is not None:
        centers = scaler.inverse_transform(centers)
    representatives = np.empty(k, dtype=int)
    for c in range(k):
        members = np.flatnonzero(labels == c)
        dist = np.linalg.norm(x[members] - feature_centers[c], axis=1)
        representatives[c] = members[int(np.argmin(dist))]
    return StrategyClusters(
        k=k,
        labels=labels,
        centers=centers,
        representatives=representatives,
        silhouette=table,
        sample_silhouette=samples,
        features=x,
        feature_centers=feature_centers,
        seed=seed,
    )


def k_over_seeds(
    make_latents: Callable[[int], np.ndarray | TrajectoryDataset],
    seeds: Iterable[int],
    k_range: Iterable[int] | None = None,
    min_cluster_size: int = 1,
    min_cluster_fraction: float = 0.05,
    **options: object,
) -> pd.DataFrame:
    """The k that silhouette analysis picks for datasets of several seeds, with and without the size rule.

    For each seed, ``make_latents(seed)`` makes a dataset (or latent vectors), and
    :func:`cluster_strategies` clusters it with the same ``seed``; the k it picks, and the k the
    best silhouette would give without ``min_cluster_fraction`` (the same sweep), are recorded.

    Parameters
    ----------
    make_latents : callable
        ``seed -> TrajectoryDataset or array``.
    seeds : iterable of int
    k_range, min_cluster_size, min_cluster_fraction, **options
        As for :func:`cluster_strategies`.

    Returns
    -------
    DataFrame
        One row per seed: ``seed``, ``n``, ``k`` (picked), ``min_size`` (its smallest cluster),
        ``silhouette`` (its score), ``k_without_fraction`` and ``min_size_without_fraction`` (the
        k of the best silhouette when the fraction rule is off, and its smallest cluster).

    Examples
    --------
    >>> from stratexplain.data import synthetic_dataset
    >>> table = k_over_seeds(lambda s: synthetic_dataset(10, 3, seed=s), range(2))
    >>> table["k"].tolist()
    [3, 3]
    """
    rows = []
    for seed in seeds:
        latents = make_latents(int(seed))
        result = cluster_strategies(
            latents,
            k_range=k_range,
            seed=int(seed),
            min_cluster_size=min_cluster_size,
            min_cluster_fraction=min_cluster_fraction,
            **options,  # type: ignore[arg-type]
        )
        table = result.silhouette
        chosen = table[table["selected"]].iloc[0]
        free = table[table["silhouette"].notna() & (table["min_size"] >= min_cluster_size)]
        best = free.loc[free["silhouette"].idxmax()]
        rows.append(
            {
                "seed": int(seed),
                "n": len(result.labels),
                "k": result.k,
                "min_size": int(chosen["min_size"]),
                "silhouette": float(chosen["silhouette"]),
                "k_without_fraction": int(best["k"]),
                "min_size_without_fraction": int(best["min_size"]),
            }
        )
    return pd.DataFrame(rows)


def embed_tsne(
    latents: np.ndarray | TrajectoryDataset,
    seed: int = 0,
    perplexity: float = 30.0,
    standardize: bool = False,
    pca: int | float | None = None,
) -> np.ndarray:
    """A 2-D t-SNE embedding of the latent strategy vectors, for the paper's scatter plots.

    The perplexity is lowered to ``(l - 1) / 3`` for small datasets (t-SNE needs it below ``l``).

    Returns
    -------
    ndarray of shape (l, 2)
    """
    x, _, _ = prepare_latents(latents, standardize=standardize, pca=pca, seed=seed)
    n = len(x)
    if n < 3:
        raise ValueError(f"latents: got {n} trajectories; expected at least 3 for t-SNE")
    if perplexity <= 0:
        raise ValueError(f"perplexity: got {perplexity}; expected a positive number")
    perplexity = min(float(perplexity), max((n - 1) / 3.0, 1.0))
    tsne = TSNE(n_components=2, perplexity=perplexity, init="pca", random_state=seed)
    return tsne.fit_transform(x)
