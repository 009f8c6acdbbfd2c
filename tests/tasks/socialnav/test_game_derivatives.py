"""The social navigation game's closed-form derivatives against automatic differentiation."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from stratexplain import ilqgames
from stratexplain.tasks import socialnav as sn


def _states(seed: int, T: int) -> tuple[jax.Array, jax.Array, jax.Array]:
    """Random states with every one-sided term active somewhere: agents close to each other,
    speeds below and above the bounds."""
    rng = np.random.default_rng(seed)
    xs = np.tile(sn.NOMINAL.x0, (T, 1)) + rng.normal(size=(T, 12)) * np.tile([1.5, 1.5, 1.2, 1], 3)
    xs[:, 0:2] = xs[:, 4:6] + rng.normal(size=(T, 2)) * 0.6
    xs[:, 8:10] = xs[:, 4:6] + rng.normal(size=(T, 2)) * 0.6
    d = np.linalg.norm(xs[:, 0:2] - xs[:, 4:6], axis=1)
    v = xs[:, 2::4]
    assert (d < 1.2).sum() > 2 and (v < -0.05).any() and (v > 2).any()
    return jnp.asarray(xs), jnp.asarray(rng.normal(size=(T, 6))), jnp.arange(T)


@pytest.mark.parametrize("game", sn.GAMES)
def test_closed_forms_equal_automatic_differentiation(game):
    # The goal acts at the last 3 states.
    scenario = dataclasses.replace(sn.scenario_of(game), horizon=16, goal_window=0.35)
    dynamics, costs, terminal = sn.game_functions(scenario)
    closed = ilqgames.approximations_of(dynamics, costs, terminal)
    assert None not in closed
    with jax.enable_x64(True):
        xs, us, ks = _states(0, scenario.steps)
        A, B = jax.jit(lambda *a: ilqgames.linearize(dynamics, *a))(xs, us, ks)
        if scenario.linearization == "exact":  # else an Euler step's (test_game.py)
            for got, want in zip(closed.linearize(xs, us, ks), (A, B), strict=True):
                np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
        quads = jax.jit(lambda *a: [ilqgames.quadratize(g, *a) for g in costs])(xs, us, ks)
        auto = [np.stack(parts) for parts in zip(*quads, strict=True)]
        assert scenario.goal_active(ks).any()
        for name, got, want in zip("QNRlr", closed.quadratize(xs, us, ks), auto, strict=True):
            if name == "N":  # the closed form says "no cross terms"; autodiff finds zeros
                assert got is None and not np.any(want)
                continue
            np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10, err_msg=name)
        terminal_auto = jax.jit(
            lambda x: (
                jnp.stack([jax.hessian(g)(x) for g in terminal]),
                jnp.stack([jax.grad(g)(x) for g in terminal]),
            )
        )
        for x in xs[:3]:
            for got, want in zip(closed.quadratize_terminal(x), terminal_auto(x), strict=True):
                np.testing.assert_allclose(got, want, atol=1e-10)
