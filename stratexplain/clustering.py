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
    "SilhouetteSweep",
    "StrategyClusters",
    "cluster_strategies",
    "default_k_range",
    "embed_tsne",
    "isometric_embedding",
    "k_over_seeds",
    "prepare_latents",
    "silhouette_sweep",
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


def default_k_range(n: int) -> list[int]:
    """The k :func:`cluster_strategies` tries for ``n`` trajectories when not told: 2..min(8, n-1)."""
    return list(range(2, min(8, n - 1) + 1))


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
    ks = default_k_range(n) if k_range is None else list(k_range)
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


def isometric_embedding(x: np.ndarray) -> np.ndarray:
    """The vectors ``x`` centred and rotated onto their nonzero principal axes.

    With ``l`` vectors in ``d`` dimensions the result has ``r <= min(l - 1, d)`` columns (the rank
    of the centred vectors) and the same pairwise Euclidean distances, so every k-means objective
    and every silhouette value is the same on it; k-means on 500 policies of 7,722 numbers runs
    on 499 instead.

    Parameters
    ----------
    x : array of shape (l, d)

    Returns
    -------
    ndarray of shape (l, r)
        ``U S`` of the thin SVD of the centred ``x``, the components of singular values below
        numpy's rank tolerance (``S.max() * max(l, d) * eps``) left out.

    Examples
    --------
    >>> from scipy.spatial.distance import pdist
    >>> x = np.random.default_rng(0).normal(size=(5, 40))
    >>> y = isometric_embedding(x)
    >>> y.shape, bool(np.allclose(pdist(x), pdist(y)))
    ((5, 4), True)
    """
    x = _as_latents(x)
    centred = x - x.mean(axis=0)
    u, s, _ = np.linalg.svd(centred, full_matrices=False)
    if s.size == 0 or s[0] == 0.0:
        return np.zeros((len(x), 1))
    keep = s > s[0] * max(centred.shape) * np.finfo(float).eps
    return u[:, keep] * s[keep]


@dataclass(frozen=True, eq=False)
class SilhouetteSweep:
    """k-means and silhouette analysis at every k of a range, as :func:`cluster_strategies`
    computes them, before any k is chosen (:func:`silhouette_sweep`).

    Attributes
    ----------
    table : DataFrame
        One row per k: ``k``, ``silhouette`` (mean silhouette score; NaN when there are fewer
        distinct vectors than k), ``inertia`` and ``min_size`` (the smallest cluster).
    labels : dict of int to ndarray
        The labels at each k with distinct clusters, numbered as :class:`StrategyClusters`
        numbers them (by first appearance).
    n : int
        Number of vectors clustered.
    """

    table: pd.DataFrame
    labels: dict[int, np.ndarray]
    n: int

    def pick(self, min_cluster_fraction: float = 0.05, min_cluster_size: int = 1) -> int | None:
        """The k :func:`cluster_strategies` picks: the best silhouette among the k whose
        smallest cluster holds at least ``min_cluster_size`` vectors and
        ``min_cluster_fraction`` of them (the smallest k on a tie); ``None`` when no k does.

        Examples
        --------
        >>> from stratexplain.data import synthetic_dataset
        >>> sweep = silhouette_sweep(synthetic_dataset(10, 3), range(2, 6))
        >>> sweep.pick(), sweep.pick(0.0)
        (3, 3)
        """
        if (
            isinstance(min_cluster_fraction, bool)
            or not isinstance(min_cluster_fraction, int | float | np.number)
            or not 0.0 <= min_cluster_fraction <= 0.5
        ):
            raise ValueError(
                f"min_cluster_fraction: got {min_cluster_fraction!r}; expected a fraction in "
                "[0, 0.5]"
            )
        smallest = max(int(min_cluster_size), int(np.ceil(min_cluster_fraction * self.n - 1e-9)))
        table = self.table
        valid = table[table["silhouette"].notna() & (table["min_size"] >= smallest)]
        if valid.empty:
            return None
        return int(valid.loc[valid["silhouette"].idxmax(), "k"])


def silhouette_sweep(
    latents: np.ndarray | TrajectoryDataset,
    k_range: Iterable[int],
    seed: int = 0,
    standardize: bool = False,
    pca: int | float | None = None,
    n_init: int = 10,
    threads: int | None = 1,
) -> SilhouetteSweep:
    """k-means and silhouette scores at every k of ``k_range``, the numbers of
    :func:`cluster_strategies`' silhouette table computed once for several rules.

    The vectors are prepared as :func:`cluster_strategies` prepares them
    (:func:`prepare_latents`), then clustered on their :func:`isometric_embedding` (every
    distance and k-means objective kept; k-means' relative tolerance rescaled so that its
    absolute tolerance is the same), and the silhouettes are computed from one distance matrix
    shared by every k. The labels and scores equal :func:`cluster_strategies`' up to rounding
    (a test checks this); it is faster where the vectors have more dimensions than there are
    vectors.

    Parameters
    ----------
    latents : array of shape (l, q) or TrajectoryDataset
    k_range : iterable of int
        The k tried, each in ``[2, l - 1]``.
    seed, standardize, pca, n_init
        As for :func:`cluster_strategies`.
    threads : int or None
        Threads of k-means' and BLAS' thread pools during the sweep (threadpoolctl); 1 by
        default, because on small problems and a busy machine more threads cost more in
        waiting than they gain. ``None`` leaves the pools as they are.

    Returns
    -------
    SilhouetteSweep
    """
    from scipy.spatial.distance import pdist, squareform
    from threadpoolctl import threadpool_limits

    x_raw = _as_latents(latents)
    n = len(x_raw)
    if n < 3:
        raise ValueError(
            f"latents: got {n} trajectories; expected at least 3 for silhouette analysis"
        )
    if isinstance(n_init, bool) or not isinstance(n_init, int | np.integer) or n_init < 1:
        raise ValueError(f"n_init: got {n_init!r}; expected an integer >= 1")
    if threads is not None and (
        isinstance(threads, bool) or not isinstance(threads, int | np.integer) or threads < 1
    ):
        raise ValueError(f"threads: got {threads!r}; expected an integer >= 1 or None")
    ks = sorted({_check_k(v, n, "k_range") for v in k_range})
    if not ks:
        raise ValueError("k_range: got an empty range; expected at least one k in [2, l - 1]")
    limits = threadpool_limits(int(threads)) if threads is not None else None
    try:
        x, _, _ = prepare_latents(x_raw, standardize=standardize, pca=pca, seed=seed)
        n_distinct = len(np.unique(x, axis=0))
        y = isometric_embedding(x)
        spread_x, spread_y = float(np.var(x, axis=0).mean()), float(np.var(y, axis=0).mean())
        # KMeans stops when the centres move less than tol times the mean variance per
        # dimension; the embedding has fewer dimensions, so the same absolute tolerance is
        # a smaller relative one.
        tol = 1e-4 * spread_x / spread_y if spread_y > 0 else 1e-4
        distances = squareform(pdist(y))
        rows, labels = [], {}
        for value in ks:
            if value > n_distinct:
                rows.append({"k": value, "silhouette": np.nan, "inertia": np.nan})
                continue
            model = KMeans(n_clusters=value, n_init=n_init, random_state=seed, tol=tol).fit(y)
            samples = silhouette_samples(distances, model.labels_, metric="precomputed")
            labels[value] = _canonical_order(model.labels_, value)[model.labels_]
            rows.append(
                {
                    "k": value,
                    "silhouette": float(samples.mean()),
                    "inertia": float(model.inertia_),
                    "min_size": int(np.bincount(model.labels_).min()),
                }
            )
    finally:
        if limits is not None:
            limits.restore_original_limits()
    table = pd.DataFrame(rows, columns=["k", "silhouette", "inertia", "min_size"])
    return SilhouetteSweep(table=table, labels=labels, n=n)
