"""Tables and figures of social navigation's robots playing with simulated people (Sec. VII-B).

The robots roll out the explained cluster's feedback strategy without inference
(:mod:`~stratexplain.tasks.socialnav.partner`); these summarise the games per explained strategy
and kind of person (:func:`navigation_summary`, :func:`navigation_metrics`) and draw one game of
each kind of person (:func:`plot_navigation_games`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.figure import Figure

from stratexplain._validation import fail as _fail
from stratexplain.style import strategy_color
from stratexplain.tasks.socialnav.draw import agent_legend_handles
from stratexplain.tasks.socialnav.partner import PARTNER_TYPES, NavigationGame
from stratexplain.tasks.socialnav.task import SocialNavigation

__all__ = ["navigation_metrics", "navigation_summary", "plot_navigation_games"]


def plot_navigation_games(
    games: Sequence[NavigationGame],
    kinds: Sequence[str] = PARTNER_TYPES,
    task: SocialNavigation | None = None,
) -> Figure:
    """One social-navigation game per kind of person, drawn with the task's ``draw_trajectory``.

    For each kind, the first game in which the person played another strategy than the robots
    (any game, for ``"follower"``), titled with the strategy the robots played, the person's and
    the cluster it was assigned to (1-based), in the colour of that cluster.

    Parameters
    ----------
    games : sequence of NavigationGame
        The games (:func:`~stratexplain.tasks.socialnav.partner.simulate_navigation` with
        ``keep=True``).
    kinds : sequence of str
        The kinds of person, one panel each.
    task : SocialNavigation, optional
        The scenario to draw the games in (default: the paper's).

    Returns
    -------
    Figure
    """
    task = SocialNavigation() if task is None else task
    kinds = list(kinds)
    if not kinds:
        raise _fail("kinds", "no kinds of person", "at least one")
    columns = min(len(kinds), 2)  # two panels a row: legible at a notebook's width
    rows = -(-len(kinds) // columns)
    fig, axes = plt.subplots(
        rows,
        columns,
        figsize=(4.1 * columns, 4.0 * rows + 0.5),
        squeeze=False,
        layout="constrained",
    )
    for ax in axes.flat[len(kinds) :]:
        fig.delaxes(ax)
    for ax, kind in zip(axes.flat, kinds, strict=False):
        game = next(
            (
                g
                for g in games
                if g.partner == kind and (kind == "follower" or g.played != g.explained)
            ),
            None,
        )
        if game is None:
            raise _fail("games", f"no game of a {kind!r} to show", "one for every kind (keep=True)")
        task.draw_trajectory(game.xs, ax=ax)
        ax.set_title(
            f"{kind}: robots play {game.explained + 1}, person {game.played + 1}\n"
            f"assigned to {game.assigned + 1}",
            fontsize=9,
            color=strategy_color(game.assigned),
        )
    fig.legend(
        handles=agent_legend_handles(),
        loc="outside lower center",
        ncol=5,
        frameon=False,
        fontsize=9,
    )
    return fig


def navigation_summary(records: pd.DataFrame) -> pd.DataFrame:
    """Social-navigation partner games per explained strategy and kind of person.

    Parameters
    ----------
    records : DataFrame
        One row per game: ``explained``, ``partner``, ``adhered``, ``assignment_correct``,
        ``closest_approach`` and ``person_goal_distance``.

    Returns
    -------
    DataFrame
        Columns ``explained``, ``partner``, ``n``, ``adherence``, ``assignment_correct``,
        ``closest_approach_m`` and ``person_goal_distance_m`` (means over the group).

    Examples
    --------
    >>> records = pd.DataFrame({"explained": [0, 0], "partner": ["follower"] * 2,
    ...     "adhered": [True, False], "assignment_correct": [True, True],
    ...     "closest_approach": [0.5, 1.5], "person_goal_distance": [0.1, 0.3]})
    >>> navigation_summary(records)[["n", "adherence", "closest_approach_m"]].values.tolist()
    [[2.0, 0.5, 1.0]]
    """
    return (
        records.groupby(["explained", "partner"])
        .agg(
            n=("adhered", "size"),
            adherence=("adhered", "mean"),
            assignment_correct=("assignment_correct", "mean"),
            closest_approach_m=("closest_approach", "mean"),
            person_goal_distance_m=("person_goal_distance", "mean"),
        )
        .reset_index()
    )


def navigation_metrics(records: pd.DataFrame, k: int) -> dict[str, Any]:
    """The key numbers of the social-navigation partner games, as JSON-ready values.

    Parameters
    ----------
    records : DataFrame
        As for :func:`navigation_summary`.
    k : int
        The number of strategy clusters the games were played with.

    Returns
    -------
    dict
        ``socialnav_games``, ``socialnav_k``, ``socialnav_adherence_by_partner``,
        ``socialnav_assignment_correct_by_partner`` and ``socialnav_closest_approach_m`` (the
        smallest distance between any two agents, over all games).
    """
    by_partner = records.groupby("partner")
    return {
        "socialnav_games": len(records),
        "socialnav_k": k,
        "socialnav_adherence_by_partner": by_partner["adhered"].mean().to_dict(),
        "socialnav_assignment_correct_by_partner": by_partner["assignment_correct"]
        .mean()
        .to_dict(),
        "socialnav_closest_approach_m": float(records["closest_approach"].min()),
    }
