"""Batches of games: the same results as one game at a time, deterministic, one Solution of all."""

from __future__ import annotations

import jax
import numpy as np
import pytest

from stratexplain.ilqgames import Solution, feedback_policy, solve
from stratexplain.ilqgames.batch import default_slots
from tests.ilqgames.problems import WALKERS, X0_WALKERS


def test_batch_equals_one_by_one():
    # In float64: in float32 the batch's and a single game's dot kernels round differently on
    # some CPUs, and this game amplifies rounding into another iteration count.
    dynamics, costs = WALKERS
    batch = solve(dynamics, costs, X0_WALKERS, (2, 2), 20, x64=True)
    assert batch.batch_size == 3 and batch.xs.shape == (3, 21, 8) and batch.P.shape == (3, 20, 4, 8)
    for b in range(3):
        one = solve(dynamics, costs, X0_WALKERS[b], (2, 2), 20, x64=True)
        got = batch.game(b)
        assert bool(got.converged) == bool(one.converged)
        assert int(got.iterations) == int(one.iterations)
        for name in ("xs", "us", "P", "alpha", "player_costs"):
            np.testing.assert_allclose(
                getattr(got, name), getattr(one, name), rtol=1e-4, atol=1e-4, err_msg=name
            )


def test_same_inputs_give_identical_outputs():
    dynamics, costs = WALKERS
    first = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    second = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


def test_solution_accessors():
    dynamics, costs = WALKERS
    sol = solve(dynamics, costs, X0_WALKERS, (2, 2), 20)
    assert isinstance(sol, Solution) and sol.reason == ["converged"] * 3
    with pytest.raises(ValueError, match="index"):
        sol.game(5)
    with pytest.raises(ValueError, match="solution"):
        feedback_policy(sol)


def test_default_slots_are_sixteen_per_cpu_worker():
    if jax.default_backend() != "cpu" or jax.device_count() > 1:
        pytest.skip("the CPU default; accelerators and several devices get 1024")
    assert [default_slots(w) for w in (1, 2)] == [16, 32]
    dynamics, costs = WALKERS
    default = solve(dynamics, costs, X0_WALKERS, (2, 2), 20, workers=2)
    explicit = solve(dynamics, costs, X0_WALKERS, (2, 2), 20, workers=2, slots=32)
    for a, b in zip(default, explicit, strict=True):
        np.testing.assert_array_equal(a, b)


def test_batch_does_not_import_the_solver_and_benchmarks_use_public_names():
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    batch = ast.parse((root / "stratexplain/ilqgames/batch.py").read_text())
    modules = {n.module for n in ast.walk(batch) if isinstance(n, ast.ImportFrom)}
    assert "stratexplain.ilqgames.solver" not in modules  # solver imports batch, not back
    for name in ("ilqgames.py", "dask_solve.py"):
        tree = ast.parse((root / "analysis/benchmarks" / name).read_text())
        private = [
            a.name
            for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and (n.module or "").startswith("stratexplain")
            for a in n.names
            if a.name.startswith("_")
        ]
        private += [
            n.attr
            for n in ast.walk(tree)
            if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name)
            and n.value.id in ("sn", "ilqgames") and n.attr.startswith("_")
        ]  # fmt: skip
        assert private == [], (name, private)
