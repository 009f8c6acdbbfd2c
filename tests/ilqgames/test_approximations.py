"""Closed-form approximations (the solver's hook) and the batch sharded over several devices."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import jax.numpy as jnp
import numpy as np
import pytest

from stratexplain import ilqgames
from stratexplain.ilqgames import Approximations, PlayerCosts, approximations_of, solve
from tests.ilqgames.problems import WALKERS, X0_WALKERS


def _autodiff_approximations(dynamics, costs) -> Approximations:  # noqa: ANN001
    """The hook computed by the package's own automatic derivatives (so exact)."""

    def quadratize(xs, us, ks):  # noqa: ANN001, ANN202
        quads = [ilqgames.quadratize(g, xs, us, ks) for g in costs]
        return tuple(jnp.stack(parts) for parts in zip(*quads, strict=True))

    return Approximations(
        linearize=lambda xs, us, ks: ilqgames.linearize(dynamics, xs, us, ks),
        quadratize=quadratize,
    )


def test_closed_form_approximations_are_used_and_give_the_same_solution():
    dynamics, costs = WALKERS
    default = solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20)
    hooked = solve(
        dynamics, costs, X0_WALKERS[0], (2, 2), 20,
        approximations=_autodiff_approximations(dynamics, costs),
    )  # fmt: skip
    np.testing.assert_array_equal(hooked.iterations, default.iterations)
    np.testing.assert_allclose(hooked.xs, default.xs, rtol=1e-5, atol=1e-5)

    # A wrong Hessian (the cost's curvature halved) changes the iteration: the hook is used.
    exact = _autodiff_approximations(dynamics, costs)

    def halved(xs, us, ks):  # noqa: ANN001, ANN202
        Q, N, R, q, r = exact.quadratize(xs, us, ks)
        return 0.5 * Q, N, 0.5 * R, q, r

    wrong = solve(
        dynamics, costs, X0_WALKERS[0], (2, 2), 20,
        approximations=exact._replace(quadratize=halved),
    )  # fmt: skip
    assert np.max(np.abs(wrong.P - default.P)) > 1e-3


def test_a_hook_without_cross_terms_returns_none_for_them():
    dynamics, costs = WALKERS
    exact = _autodiff_approximations(dynamics, costs)
    Q, N, *_ = exact.quadratize(jnp.ones((20, 8)), jnp.ones((20, 4)), jnp.arange(20))
    assert not np.any(N)  # these costs have no state-control cross terms

    def without(xs, us, ks):  # noqa: ANN001, ANN202
        Q, _, R, q, r = exact.quadratize(xs, us, ks)
        return Q, None, R, q, r

    zeros = solve(dynamics, costs, X0_WALKERS, (2, 2), 20, approximations=exact)
    none = solve(
        dynamics, costs, X0_WALKERS, (2, 2), 20, approximations=exact._replace(quadratize=without)
    )
    for a, b in zip(zeros, none, strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_game_s_functions_carry_their_approximations():
    dynamics, costs = WALKERS
    hooks = _autodiff_approximations(dynamics, costs)

    def carrying(x, u, k):  # noqa: ANN001, ANN202
        return dynamics(x, u, k)

    carrying.linearize = hooks.linearize
    carried = PlayerCosts(costs, quadratize=hooks.quadratize)
    found = approximations_of(carrying, carried, None)
    assert found.linearize is hooks.linearize and found.quadratize is hooks.quadratize
    assert found.quadratize_terminal is None and carried == tuple(costs)


def test_approximations_of_a_wrong_shape_name_the_hook():
    dynamics, costs = WALKERS
    bad = Approximations(linearize=lambda xs, us, ks: (xs, us))
    with pytest.raises(ValueError, match="approximations.linearize"):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, approximations=bad)
    with pytest.raises(ValueError, match="approximations"):
        solve(dynamics, costs, X0_WALKERS[0], (2, 2), 20, approximations="closed form")


_SHARDED = """
import json, sys
import jax, numpy as np
from stratexplain.ilqgames import solve
from stratexplain.ilqgames.batch import _batch_sharding, default_workers
from tests.ilqgames.problems import WALKERS, X0_WALKERS
dynamics, costs = WALKERS
x0 = np.concatenate([X0_WALKERS, X0_WALKERS[:2] + 0.1])
sol = solve(dynamics, costs, x0, (2, 2), 20, slots=3)
np.savez(sys.argv[1], xs=sol.xs, P=sol.P, iterations=sol.iterations)
print(json.dumps({"devices": jax.device_count(), "workers": default_workers(),
                  "sharded": _batch_sharding() is not None}))
"""


@pytest.mark.slow  # a second Python process with two host devices, compiling the solver
def test_a_batch_sharded_over_two_devices_gives_the_same_results(tmp_path):
    dynamics, costs = WALKERS
    x0 = np.concatenate([X0_WALKERS, X0_WALKERS[:2] + 0.1])
    here = solve(dynamics, costs, x0, (2, 2), 20, slots=3)
    env = {
        **os.environ,
        "XLA_FLAGS": "--xla_force_host_platform_device_count=2",
        "JAX_PLATFORMS": "cpu",
    }
    out = subprocess.run(
        [sys.executable, "-c", _SHARDED, str(tmp_path / "sharded.npz")],
        env=env, capture_output=True, text=True, check=True, cwd=os.getcwd(),
    )  # fmt: skip
    info = json.loads(out.stdout.strip().splitlines()[-1])
    assert info == {"devices": 2, "workers": 1, "sharded": True}
    sharded = np.load(tmp_path / "sharded.npz")
    np.testing.assert_array_equal(sharded["iterations"], here.iterations)
    np.testing.assert_allclose(sharded["xs"], here.xs, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(sharded["P"], here.P, rtol=1e-4, atol=1e-4)
