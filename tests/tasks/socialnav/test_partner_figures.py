"""Tables and figures of social navigation's robots with simulated people."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from stratexplain.tasks.socialnav import SocialNavigation
from stratexplain.tasks.socialnav.partner_figures import (
    navigation_metrics,
    navigation_summary,
    plot_navigation_games,
)


def _records() -> pd.DataFrame:
    return pd.DataFrame({
        "explained": [0, 0, 0, 1],
        "partner": ["follower", "follower", "random", "random"],
        "adhered": [True, True, False, True],
        "assignment_correct": [True, False, True, True],
        "closest_approach": [0.8, 0.6, 1.0, 0.4],
        "person_goal_distance": [0.1, 0.3, 0.2, 0.5],
    })  # fmt: skip


def test_navigation_summary_by_hand():
    table = navigation_summary(_records())
    assert list(table.columns) == [
        "explained", "partner", "n", "adherence", "assignment_correct", "closest_approach_m",
        "person_goal_distance_m",
    ]  # fmt: skip
    first = table.iloc[0]
    assert (first["explained"], first["partner"], first["n"]) == (0, "follower", 2)
    assert first["adherence"] == 1.0 and first["assignment_correct"] == 0.5
    assert first["closest_approach_m"] == pytest.approx(0.7)
    assert first["person_goal_distance_m"] == pytest.approx(0.2)
    assert len(table) == 3


def test_navigation_metrics_by_hand():
    m = navigation_metrics(_records(), k=2)
    assert m == {
        "socialnav_games": 4,
        "socialnav_k": 2,
        "socialnav_adherence_by_partner": {"follower": 1.0, "random": 0.5},
        "socialnav_assignment_correct_by_partner": {"follower": 0.5, "random": 1.0},
        "socialnav_closest_approach_m": 0.4,
    }


def _game(partner: str, explained: int, played: int, assigned: int) -> SimpleNamespace:
    x0 = SocialNavigation().scenario.x0
    xs = np.stack([x0 + 0.1 * t for t in range(5)])
    return SimpleNamespace(
        partner=partner, explained=explained, played=played, assigned=assigned, xs=xs
    )


def test_navigation_games_draw_one_game_per_kind():
    games = [
        _game("follower", 0, 0, 0),
        _game("random", 1, 1, 1),  # played the explained strategy: not the one shown
        _game("random", 1, 0, 2),
    ]
    fig = plot_navigation_games(games, ["follower", "random"])
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert fig.axes[0].get_title() == "follower: robots play 1, person 1\nassigned to 1"
    assert fig.axes[1].get_title() == "random: robots play 2, person 1\nassigned to 3"
    plt.close(fig)
    with pytest.raises(ValueError, match=r"^games: got no game of a 'switcher' to show"):
        plot_navigation_games(games, ["switcher"])
