"""The random LQ game solved once for the tests of the package."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.ilqgames import solve
from tests.ilqgames.problems import DIMS, EXACT, T, game_functions, random_game


@pytest.fixture(scope="package")
def lq_game():
    game = random_game()
    dynamics, costs, terminal = game_functions(game)
    x0 = np.array([2.0, -1.0, 1.5, 0.5])
    sol = solve(dynamics, costs, x0, DIMS, T, terminal_costs=terminal, **EXACT)
    return game, dynamics, costs, terminal, x0, sol
