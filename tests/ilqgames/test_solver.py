"""The solver's entry points: compiled solvers reused, outcomes reported, bad input refused."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain import ilqgames
from stratexplain.ilqgames import SolverOptions, solve
from tests.ilqgames.problems import WALKERS, X0_WALKERS


def test_compiled_solver_is_reused():
    dynamics, costs = WALKERS
    fn1 = ilqgames.make_solver(dynamics, costs, (2, 2), 20, state_dim=8, batched=True)
    fn2 = ilqgames.make_solver(dynamics, costs, (2, 2), 20, state_dim=8, batched=True)
    assert fn1 is fn2


def test_a_failing_line_search_is_reported_not_hidden():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, trust_region=1e-6, max_backtracking=2)
    assert not bool(sol.converged) and int(sol.status) == 2
    assert "line search" in sol.reason
    assert np.all(np.isfinite(sol.xs)) and np.all(np.isfinite(sol.P))


def test_max_iterations_is_reported():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, max_iterations=1, tolerance=1e-9)
    assert not bool(sol.converged) and int(sol.status) == 1 and int(sol.iterations) == 1


def test_a_diverging_game_reports_failure_without_nans():
    # The initial rollout overflows: the solver says so instead of returning non-finite arrays.
    sol = solve(
        lambda x, u, k: 10.0 * x**3 + u, [lambda x, u, k: x @ x + u @ u], np.array([3.0]), (1,), 30
    )
    assert not bool(sol.converged) and int(sol.status) == 2
    for field in (sol.xs, sol.us, sol.P, sol.alpha):
        assert np.all(np.isfinite(field))


# ---------------------------------------------------------------------------------- bad input
def _match(*words: str) -> str:
    return ".*".join(words)


@pytest.mark.parametrize(
    "x0, message",
    [
        (np.zeros((2, 3, 8)), _match("x0", r"\(2, 3, 8\)", "expected shape")),
        (np.zeros(5), _match("control_dims", "x0 of state size 5", "expected", "state size")),
        (np.array([0.0, np.nan, 0, 0, 0, 0, 0, 0]), _match("x0", "non-finite", "expected finite")),
    ],
)
def test_bad_x0_is_a_value_error(x0, message):
    dynamics, costs = WALKERS
    with pytest.raises(ValueError, match=message):
        solve(dynamics, costs, x0, (2, 2), 20)


def test_control_dims_that_do_not_add_up_are_a_value_error():
    dynamics, costs = WALKERS
    with pytest.raises(
        ValueError, match=_match("control_dims", r"\(2, 1\)", "expected sizes adding up")
    ):
        solve(dynamics, costs, X0_WALKERS[0], (2, 1), 20)
    with pytest.raises(
        ValueError, match=_match("control_dims", r"\(2, 3\)", "expected sizes adding up to 4")
    ):
        solve(dynamics, costs, X0_WALKERS[0], (2, 3), 20, initial_controls=np.zeros((20, 4)))


@pytest.mark.parametrize("horizon", [0, -3, 2.5])
def test_bad_horizon_is_a_value_error(horizon):
    dynamics, costs = WALKERS
    with pytest.raises(
        ValueError, match=_match("horizon", f"got {horizon}", "expected an integer")
    ):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), horizon)


def test_bad_costs_and_options_are_value_errors():
    dynamics, costs = WALKERS
    with pytest.raises(ValueError, match=_match("costs", "1 cost functions", "one per player")):
        solve(dynamics, costs[:1], X0_WALKERS[0], (2, 2), 20)
    with pytest.raises(ValueError, match=_match("tolerance", "-1", "expected a positive")):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, tolerance=-1)
    with pytest.raises(TypeError):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, no_such_option=1)
    with pytest.raises(ValueError, match="initial_step"):
        SolverOptions(initial_step=1.5)


@pytest.mark.parametrize(("name", "value"), [("slots", 0), ("passes", 1.0), ("workers", True)])
def test_bad_batch_settings_are_value_errors(name, value):
    dynamics, costs = WALKERS
    with pytest.raises(ValueError, match=rf"^{name}: got {value!r}; expected an integer >= 1$"):
        solve(dynamics, costs, X0_WALKERS, (2, 2), 20, **{name: value})
