"""What each strategy cluster of soup episodes means: its division of labour, in numbers and words.

Paper: Sec. IV-A on real teams (beyond the paper).
Guide: docs/overcooked.md.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from stratexplain.data import TrajectoryDataset

__all__ = ["cluster_names", "division_of_labour"]

_NEEDED = ("onions_in_P1", "onions_fetched_P1", "dish_P1", "plate_P1", "serve_P1", "pot",
           "role_combination")  # fmt: skip


def _check(dataset: TrajectoryDataset, labels: Sequence[int] | np.ndarray) -> np.ndarray:
    missing = [key for key in _NEEDED if key not in dataset.extras]
    if missing:
        raise ValueError(
            f"dataset: got no extras {missing}; expected soup episodes of episode_dataset"
        )
    labels = np.asarray(labels, dtype=int)
    if labels.shape != (len(dataset),):
        raise ValueError(f"labels: got shape {labels.shape}; expected ({len(dataset)},)")
    return labels


def division_of_labour(
    dataset: TrajectoryDataset, labels: Sequence[int] | np.ndarray, k: int | None = None
) -> pd.DataFrame:
    """One row per strategy cluster: how its soups divided the work between the players.

    Parameters
    ----------
    dataset : TrajectoryDataset
        Soup episodes of :func:`~stratexplain.tasks.overcooked.dataset.episode_dataset`.
    labels : sequence of int
        The strategy cluster of each episode (0-based).
    k : int, optional
        Number of clusters (default ``max(labels) + 1``).

    Returns
    -------
    DataFrame
        ``strategy`` (0-based), ``name`` (:func:`cluster_names`), ``soups``, then the shares that
        were Player 1's: ``onions_in_P1`` and ``onions_fetched_P1`` (of the onions),
        ``dish_P1``, ``plate_P1``, ``serve_P1`` (of the soups); ``second_pot`` (share of soups
        in the layout's second pot), ``top_combination`` (the most frequent role combination)
        and ``top_share`` (its share of the cluster's soups).
    """
    labels = _check(dataset, labels)
    k = int(labels.max()) + 1 if k is None else int(k)
    ex = dataset.extras
    rows = []
    for c in range(k):
        m = labels == c
        combos = pd.Series(ex["role_combination"][m]).value_counts()
        rows.append(
            {
                "strategy": c,
                "soups": int(m.sum()),
                "onions_in_P1": float(ex["onions_in_P1"][m].mean() / 3) if m.any() else np.nan,
                "onions_fetched_P1": float(ex["onions_fetched_P1"][m].mean() / 3)
                if m.any()
                else np.nan,
                "dish_P1": float(ex["dish_P1"][m].mean()) if m.any() else np.nan,
                "plate_P1": float(ex["plate_P1"][m].mean()) if m.any() else np.nan,
                "serve_P1": float(ex["serve_P1"][m].mean()) if m.any() else np.nan,
                "second_pot": float(ex["pot"][m].mean()) if m.any() else np.nan,
                "top_combination": combos.index[0] if len(combos) else "",
                "top_share": float(combos.iloc[0] / m.sum()) if len(combos) else np.nan,
            }
        )
    table = pd.DataFrame(rows)
    table.insert(1, "name", _names(table, dataset.metadata.get("pot_names", ["pot"])))
    return table


def _who(share: float) -> str | None:
    """The player who did most of a work (two thirds or more of it), or None for shared work."""
    if share >= 2 / 3:
        return "P1"
    if share <= 1 / 3:
        return "P2"
    return None


def _name(row: pd.Series) -> str:
    fetch, fill = _who(row.onions_fetched_P1), _who(row.onions_in_P1)
    dish, serve = _who(row.dish_P1), _who(row.serve_P1)
    if fetch is not None and fetch == fill == dish == serve:
        return f"{fill} alone"
    if fetch is not None and fill is not None and fetch == dish != fill == serve:
        return f"{fetch} supplies, {fill} cooks and serves"
    onions = "shared onions" if fill is None else f"{fill} onions"
    if fetch != fill and fetch is not None:
        onions = f"{fetch} fetches, {onions}"
    serves = "shared serving" if serve is None else f"{serve} serves"
    return f"{onions}, {serves}"


def distinct_names(names: Sequence[str]) -> list[str]:
    """The names, each repeated one numbered (``"P1 serves #1"``, ``"P1 serves #2"``).

    >>> distinct_names(["a", "b", "a"])
    ['a #1', 'b', 'a #2']
    """
    names = list(names)
    seen: dict[str, int] = {}
    out = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        out.append(name if names.count(name) == 1 else f"{name} #{seen[name]}")
    return out


def _names(table: pd.DataFrame, pot_names: Sequence[str]) -> list[str]:
    base = [_name(row) for row in table.itertuples()]
    names = list(base)
    if len(pot_names) == 2:
        for i, row in enumerate(table.itertuples()):
            if base.count(base[i]) > 1 and row.second_pot >= 0.75:
                names[i] += f" ({pot_names[1]})"
            elif base.count(base[i]) > 1 and row.second_pot <= 0.25:
                names[i] += f" ({pot_names[0]})"
    return distinct_names(names)


def cluster_names(
    dataset: TrajectoryDataset, labels: Sequence[int] | np.ndarray, k: int | None = None
) -> list[str]:
    """A short name per strategy cluster from its division of labour.

    Who put most onions in (two thirds or more: ``"P1 onions"``; a third or less: ``"P2
    onions"``; else ``"shared onions"``), who fetched them when that was the other player
    (``"P2 fetches, P1 onions"``), and who served most (likewise, ``"P1 serves"``); a player who
    did all of it is ``"P1 alone"``, and a team where one fetched the onions and the dish for the
    other, who filled the pot, plated and served, is ``"P2 supplies, P1 cooks and serves"``. Clusters that share a name are told apart by their pot
    (``"(left pot)"``, when three quarters of their soups were cooked in it), then numbered.
    """
    return division_of_labour(dataset, labels, k)["name"].tolist()
