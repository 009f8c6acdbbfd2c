"""Strategies of teams: who fills and who serves each pot, over a trial or a window of soups.

Paper: Sec. IV-A on real teams (beyond the paper).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from sklearn.metrics import adjusted_rand_score

from stratexplain._validation import check_int
from stratexplain.clustering import StrategyClusters, cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.overcooked.encoding import AGENTS
from stratexplain.tasks.overcooked.strategies import distinct_names

__all__ = [
    "TeamStrategies",
    "compare_with_soups",
    "label_entropy",
    "switch_rate",
    "team_columns",
    "team_crosstab",
    "team_latents",
    "team_names",
    "team_strategies",
    "trial_groups",
]

_NEEDED = ("trial", "source", "start", "pot", "onions_in_P1", "onions_in_P2", "serve_P1",
           "serve_P2")  # fmt: skip


def _check(dataset: TrajectoryDataset) -> None:
    if not isinstance(dataset, TrajectoryDataset):
        raise TypeError(
            f"dataset: got a {type(dataset).__name__}; expected a TrajectoryDataset of soup "
            "episodes (episode_dataset)"
        )
    missing = [key for key in _NEEDED if key not in dataset.extras]
    if missing:
        raise ValueError(
            f"dataset: got no extras {missing}; expected soup episodes of episode_dataset"
        )


def _pot_names(dataset: TrajectoryDataset) -> list[str]:
    names = list(dataset.metadata.get("pot_names") or [])
    n_pots = int(np.max(dataset.extras["pot"])) + 1
    return names if len(names) >= n_pots else [f"pot {j + 1}" for j in range(n_pots)]


def team_columns(pot_names: Sequence[str]) -> tuple[str, ...]:
    """The names of the team-level latent vector's entries, e.g. ``"upper pot.fill_P1"``.

    Examples
    --------
    >>> team_columns(["pot"])
    ('pot.fill_P1', 'pot.fill_P2', 'pot.serve_P1', 'pot.serve_P2')
    """
    return tuple(
        f"{pot}.{role}_{agent}"
        for pot in pot_names
        for role in ("fill", "serve")
        for agent in AGENTS
    )


def trial_groups(dataset: TrajectoryDataset) -> list[np.ndarray]:
    """The soups of each trial (indices into the dataset), each trial's in the order they began."""
    _check(dataset)
    ex = dataset.extras
    keys = pd.Series(list(zip(ex["source"].tolist(), ex["trial"].tolist(), strict=True)))
    groups = []
    for _, index in keys.groupby(keys, sort=False).groups.items():
        index = np.asarray(index, dtype=int)
        groups.append(index[np.argsort(ex["start"][index], kind="stable")])
    return groups


def _soup_roles(dataset: TrajectoryDataset, n_pots: int) -> np.ndarray:
    """Per soup: per pot, P1's and P2's onions (of 3) and serves, as in :func:`team_columns`."""
    ex = dataset.extras
    out = np.zeros((len(dataset), n_pots, 2, len(AGENTS)))
    rows = np.arange(len(dataset))
    pots = ex["pot"].astype(int)
    for p, agent in enumerate(AGENTS):
        out[rows, pots, 0, p] = ex[f"onions_in_{agent}"] / 3
        out[rows, pots, 1, p] = ex[f"serve_{agent}"]
    return out.reshape(len(dataset), -1)


def team_latents(dataset: TrajectoryDataset, window: int | None = None) -> np.ndarray:
    """The team-level latent option of every soup: who filled and who served each pot around it.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Soup episodes of :func:`~stratexplain.tasks.overcooked.dataset.episode_dataset`.
    window : int, optional
        Soups averaged per soup: those of its trial from ``(window - 1) // 2`` before it to
        ``window // 2`` after it (fewer at a trial's ends). None: every soup of its trial, so all
        soups of a trial share one vector (a per-trial option).

    Returns
    -------
    ndarray of shape (l, 4 * pots)
        Columns :func:`team_columns`; every role's entries sum to 1.

    Examples
    --------
    >>> from stratexplain.tasks.overcooked.dataset import episode_dataset
    >>> ds = episode_dataset("cramped_room", n=12, seed=0)
    >>> x = team_latents(ds)
    >>> x.shape, bool(np.allclose(x[:, :2].sum(axis=1), 1))
    ((12, 4), True)
    """
    _check(dataset)
    if window is not None:
        window = check_int("window", window, low=1)
    roles = _soup_roles(dataset, len(_pot_names(dataset)))
    out = np.empty_like(roles)
    for index in trial_groups(dataset):
        if window is None:
            out[index] = roles[index].mean(axis=0)
            continue
        before, after = (window - 1) // 2, window // 2
        for i, soup in enumerate(index):
            span = index[max(0, i - before) : i + after + 1]
            out[soup] = roles[span].mean(axis=0)
    return out


def _who(p1: float, p2: float) -> str | None:
    """Who did most of a role at a pot (two thirds or more), ``"both"``, or None when unused."""
    total = p1 + p2
    if total < 1e-12:
        return None
    share = p1 / total
    return AGENTS[0] if share >= 2 / 3 else AGENTS[1] if share <= 1 / 3 else "both"


def team_names(
    latents: np.ndarray, labels: Sequence[int] | np.ndarray, pot_names: Sequence[str]
) -> list[str]:
    """A short name per team cluster from its mean team-level vector.

    A pot that holds less than a tenth of the cluster's onions is left out. Per pot: who fills
    and who serves (``"both"`` when neither did two thirds). Pots run alike are said once, with
    the first pot's share of the onions: ``"P1 fills and serves (upper pot 48%)"``, ``"P1 fills,
    P2 serves"`` (the vector does not say who fetched the onions: in Forced Coordination the
    other player hands them over); pots run by a player each are ``"pot each: P1 the
    upper pot, P2 the lower pot"``; else the pots one by one.
    """
    latents = np.asarray(latents, dtype=float)
    labels = np.asarray(labels, dtype=int)
    n_pots = len(pot_names)
    if latents.ndim != 2 or latents.shape[1] != 4 * n_pots or len(latents) != len(labels):
        raise ValueError(
            f"latents: got shape {latents.shape}; expected ({len(labels)}, {4 * n_pots}) "
            "(team_latents of the labelled soups)"
        )
    names = []
    for c in range(int(labels.max()) + 1):
        m = latents[labels == c].mean(axis=0).reshape(n_pots, 2, len(AGENTS))
        fill = m[:, 0, :]
        used = [j for j in range(n_pots) if fill[j].sum() >= 0.1 * fill.sum()]
        parts = {j: (_who(*m[j, 0]), _who(*m[j, 1])) for j in used}
        roles = set(parts.values())
        if len(roles) == 1:
            ((filler, server),) = roles
            name = _roles_phrase(filler, server)
            if len(used) < n_pots:
                name += f" ({pot_names[used[0]]})"
            elif n_pots > 1:
                name += f" ({pot_names[0]} {fill[0].sum() / fill.sum():.0%})"
        elif all(f == s and f in AGENTS for f, s in parts.values()) and len(
            {f for f, _ in parts.values()}
        ) == len(used):
            name = "pot each: " + ", ".join(f"{f} the {pot_names[j]}" for j, (f, _) in
                                             parts.items())  # fmt: skip
        else:
            name = "; ".join(_pot_phrase(pot_names[j], f, s) for j, (f, s) in parts.items())
        names.append(name)
    return distinct_names(names)


def _roles_phrase(filler: str | None, server: str | None) -> str:
    """``"P1 fills, P2 serves"``, ``"both fill and serve"``, ``"P1 fills and serves"``, ..."""
    fills = "fill" if filler == "both" else "fills"
    if filler == server:
        return f"{filler} {fills} and {'serve' if filler == 'both' else 'serves'}"
    serves = "serve" if server == "both" else "serves"
    return f"{filler} {fills}, {server or 'nobody'} {serves}"


def _pot_phrase(pot: str, filler: str | None, server: str | None) -> str:
    return f"{pot}: {_roles_phrase(filler, server)}"


@dataclass(frozen=True, eq=False)
class TeamStrategies:
    """Team-level strategy clusters of a kitchen's soups.

    Attributes
    ----------
    latents : ndarray of shape (l, 4 * pots)
        :func:`team_latents` of every soup.
    columns : tuple of str
        :func:`team_columns`.
    window : int or None
        The window of :func:`team_latents` (None: per trial).
    vectors : ndarray
        What k-means clustered: one vector per trial (``window`` None; a trial counts once, not
        once per soup, so that a team is not a tight cluster of its own copies) or per soup.
    clusters : StrategyClusters
        k-means on ``vectors``, k by silhouette.
    labels : ndarray of shape (l,)
        The team cluster of every soup (its trial's, for a per-trial option).
    names : list of str
        :func:`team_names` per cluster.
    """

    latents: np.ndarray
    columns: tuple[str, ...]
    window: int | None
    vectors: np.ndarray
    clusters: StrategyClusters
    labels: np.ndarray
    names: list[str]

    def table(self) -> pd.DataFrame:
        """One row per team cluster: name, soups, and its mean team vector over the soups."""
        frame = pd.DataFrame(self.latents, columns=list(self.columns))
        frame.insert(0, "team_strategy", self.labels)
        means = frame.groupby("team_strategy").mean()
        means.insert(0, "soups", np.bincount(self.labels, minlength=self.clusters.k))
        means.insert(0, "name", self.names)
        return means.reset_index()


def team_strategies(
    dataset: TrajectoryDataset,
    window: int | None = None,
    k_range: Sequence[int] | range | None = None,
    seed: int = 0,
    min_cluster_fraction: float = 0.05,
    min_cluster_size: int = 2,
) -> TeamStrategies:
    """Cluster a kitchen's team-level latent options: per trial, or per soup over a window.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Soup episodes of :func:`~stratexplain.tasks.overcooked.dataset.episode_dataset`.
    window : int, optional
        See :func:`team_latents`. None: one vector per trial is clustered (a team strategy is
        then a group of teams).
    k_range, seed, min_cluster_fraction, min_cluster_size
        As for :func:`~stratexplain.clustering.cluster_strategies`; ``min_cluster_size`` (2 by
        default) counts trials for a per-trial option, soups else: a strategy of one team is not
        a strategy of teams. ``k_range`` defaults to 2 to 8, at most one less than the number of
        vectors clustered.

    Returns
    -------
    TeamStrategies
    """
    latents = team_latents(dataset, window)
    if window is None:
        groups = trial_groups(dataset)
        vectors = np.array([latents[g[0]] for g in groups])
    else:
        groups, vectors = None, latents
    distinct = len(np.unique(vectors.round(12), axis=0))
    if distinct < 3 or len(vectors) < 2 * min_cluster_size + 1:
        raise ValueError(
            f"dataset: got {distinct} distinct team vectors of {len(vectors)}; expected at least "
            f"3 and {2 * min_cluster_size + 1} to cluster (more trials, or a window)"
        )
    ks = range(2, min(8, distinct - 1, len(vectors) - 1) + 1) if k_range is None else k_range
    clusters = cluster_strategies(
        vectors,
        k_range=ks,
        seed=seed,
        min_cluster_fraction=min_cluster_fraction,
        min_cluster_size=min_cluster_size,
    )
    if groups is None:
        labels = clusters.labels
    else:
        labels = np.empty(len(dataset), dtype=int)
        for g, label in zip(groups, clusters.labels, strict=True):
            labels[g] = label
    pots = _pot_names(dataset)
    return TeamStrategies(
        latents=latents,
        columns=team_columns(pots),
        window=window,
        vectors=vectors,
        clusters=clusters,
        labels=labels,
        names=team_names(latents, labels, pots),
    )


def label_entropy(labels: Sequence[int] | np.ndarray, groups: Sequence[np.ndarray]) -> np.ndarray:
    """Entropy (bits) of the cluster labels within each group (a trial's soups).

    Examples
    --------
    >>> label_entropy([0, 0, 1, 1, 2, 2], [np.array([0, 1]), np.array([2, 3, 4, 5])]).tolist()
    [0.0, 1.0]
    """
    labels = np.asarray(labels, dtype=int)
    out = []
    for index in groups:
        counts = np.bincount(labels[np.asarray(index, dtype=int)])
        share = counts[counts > 0] / counts.sum()
        out.append(float(-(share * np.log2(share)).sum()) + 0.0)
    return np.array(out)


def switch_rate(labels: Sequence[int] | np.ndarray, groups: Sequence[np.ndarray]) -> float:
    """Share of consecutive soup pairs of a trial whose labels differ (NaN without pairs).

    Examples
    --------
    >>> switch_rate([0, 1, 0, 1, 1], [np.array([0, 1, 2, 3, 4])])
    0.75
    """
    labels = np.asarray(labels, dtype=int)
    changes = pairs = 0
    for index in groups:
        seq = labels[np.asarray(index, dtype=int)]
        changes += int(np.sum(seq[1:] != seq[:-1]))
        pairs += max(len(seq) - 1, 0)
    return changes / pairs if pairs else float("nan")


def _entropy_null(labels: np.ndarray, groups: list[np.ndarray], n: int, seed: int) -> np.ndarray:
    """Mean per-trial entropy with the kitchen's soups in a random order, cut back into trials of
    the same sizes (``n`` seeded shuffles)."""
    rng = np.random.default_rng(seed)
    sizes = np.cumsum([len(g) for g in groups])[:-1]
    order = np.concatenate(groups)
    out = np.empty(n)
    for b in range(n):
        shuffled = labels.copy()
        shuffled[order] = labels[rng.permutation(order)]
        out[b] = label_entropy(shuffled, np.split(order, sizes)).mean()
    return out


def _switch_null(labels: np.ndarray, groups: list[np.ndarray], n: int, seed: int) -> np.ndarray:
    """Switch rate with each trial's soups in a random order (``n`` seeded shuffles)."""
    rng = np.random.default_rng(seed)
    out = np.empty(n)
    for b in range(n):
        out[b] = switch_rate(labels, [rng.permutation(g) for g in groups])
    return out


def compare_with_soups(
    dataset: TrajectoryDataset,
    soup_labels: Sequence[int] | np.ndarray,
    teams: TeamStrategies,
    n_shuffles: int = 200,
    seed: int = 0,
) -> pd.DataFrame:
    """Per-soup and team-level clusters side by side, each against a shuffled-order null.

    Parameters
    ----------
    dataset : TrajectoryDataset
        The soup episodes both labellings are of.
    soup_labels : sequence of int
        The per-soup strategy clusters.
    teams : TeamStrategies
        :func:`team_strategies` of the same dataset.
    n_shuffles : int
        Seeded shuffles of each null (>= 1).
    seed : int

    Returns
    -------
    DataFrame
        One row per labelling (``"per-soup clusters"``, ``"team clusters"``): ``k``, ``ari``
        (adjusted Rand index between the two labellings, the same in both rows), ``entropy``
        (mean per-trial label entropy, bits), ``entropy_null`` (its mean under the shuffled-order
        null), ``entropy_p`` (one-sided: the share of shuffles at most as low, with the
        observed counted in), ``switch_rate``, ``switch_null``, ``switch_p_high`` (the share of
        within-trial shuffles with at least as many switches: small when a team alternates),
        ``trials`` and ``soups``. A per-trial team labelling (``window`` None) has entropy 0 and
        no switches by construction.
    """
    _check(dataset)
    n_shuffles = check_int("n_shuffles", n_shuffles, low=1)
    soup_labels = np.asarray(soup_labels, dtype=int)
    if soup_labels.shape != (len(dataset),):
        raise ValueError(f"soup_labels: got shape {soup_labels.shape}; expected ({len(dataset)},)")
    if len(teams.labels) != len(dataset):
        raise ValueError(
            f"teams: got {len(teams.labels)} soups; expected the dataset's {len(dataset)}"
        )
    groups = trial_groups(dataset)
    ari = float(adjusted_rand_score(soup_labels, teams.labels))
    rows = []
    for what, labels in (
        ("per-soup clusters", soup_labels),
        ("team clusters", teams.labels),
    ):
        entropy = float(label_entropy(labels, groups).mean())
        null = _entropy_null(labels, groups, n_shuffles, seed)
        switches = switch_rate(labels, groups)
        switch_null = _switch_null(labels, groups, n_shuffles, seed)
        rows.append(
            {
                "labels": what,
                "k": int(labels.max()) + 1,
                "ari": ari,
                "entropy": entropy,
                "entropy_null": float(null.mean()),
                "entropy_p": float((1 + np.sum(null <= entropy + 1e-12)) / (n_shuffles + 1)),
                "switch_rate": switches,
                "switch_null": float(np.nanmean(switch_null)),
                "switch_p_high": float(
                    (1 + np.sum(switch_null >= switches - 1e-12)) / (n_shuffles + 1)
                ),
                "trials": len(groups),
                "soups": len(dataset),
            }
        )
    return pd.DataFrame(rows)


def team_crosstab(
    soup_labels: Sequence[int] | np.ndarray,
    soup_names: Sequence[str],
    teams: TeamStrategies,
) -> pd.DataFrame:
    """Per-soup clusters (rows) against team clusters (columns): how many soups in each."""
    soup_labels = np.asarray(soup_labels, dtype=int)
    rows = pd.Series([soup_names[i] for i in soup_labels], name="per-soup cluster")
    cols = pd.Series([teams.names[i] for i in teams.labels], name="team cluster")
    table = pd.crosstab(rows, cols)
    table["total"] = table.sum(axis=1)
    return table
