"""The solver's options and solutions: checked settings, defaults as a dict, batch accessors."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.ilqgames import STATUS_REASONS, Solution, SolverOptions, options_dict


@pytest.mark.parametrize(
    ("name", "value", "expected"),
    [
        ("max_iterations", 0, "an integer >= 1"),
        ("max_iterations", 10.0, "an integer >= 1"),
        ("max_backtracking", True, "an integer >= 0"),
        ("tolerance", 0.0, "a positive finite number"),
        ("step_decay", 1.0, "a factor in \\(0, 1\\)"),
        ("trust_region", float("nan"), "a positive number"),
    ],
)
def test_bad_options_name_the_setting_its_value_and_what_is_expected(name, value, expected):
    with pytest.raises(ValueError, match=rf"^{name}: got {value!r}; expected {expected}"):
        SolverOptions(**{name: value})


def test_options_are_normalised_and_listed_in_full():
    opts = SolverOptions(max_iterations=np.int64(5), tolerance=1)
    assert type(opts.max_iterations) is int and type(opts.tolerance) is float
    assert SolverOptions(trust_region=float("inf")).trust_region == float("inf")
    assert options_dict(tolerance=0.5) == {**options_dict(), "tolerance": 0.5}
    assert set(options_dict()) == set(SolverOptions.__dataclass_fields__)


def test_a_single_solution_is_not_a_batch():
    one = Solution(
        xs=np.zeros((3, 1)), us=np.zeros((2, 1)), P=np.zeros((2, 1, 1)), alpha=np.zeros((2, 1)),
        converged=np.bool_(True), iterations=np.int32(1), player_costs=np.zeros(1),
        status=np.int32(0),
    )  # fmt: skip
    assert one.batch_size is None and one.reason == STATUS_REASONS[0]
    with pytest.raises(ValueError, match="^index: got 0; expected a batch"):
        one.game(0)
    batch = Solution(*(np.stack([f, f]) for f in one))
    assert batch.batch_size == 2 and batch.reason == ["converged", "converged"]
    np.testing.assert_array_equal(batch.game(-1).xs, one.xs)
    with pytest.raises(
        ValueError, match=r"^index: got 2; expected an index into the batch in \[-2, 1\]"
    ):
        batch.game(2)
