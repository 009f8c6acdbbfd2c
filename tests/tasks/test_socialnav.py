"""Social navigation: the unicycle game, its nominal equilibrium, the Nash property, the dataset."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import jax
import jax.numpy as jnp
import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.optimize import minimize

from stratexplain import ilqgames
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks import Task
from stratexplain.tasks import socialnav as sn


@pytest.fixture(scope="module")
def nominal():
    return sn.SocialNavigation().solve()


@pytest.fixture(scope="module")
def tight():
    """The nominal game solved to a tight tolerance: a local Nash equilibrium to check."""
    return sn.SocialNavigation().solve(tolerance=1e-3, max_iterations=200)


def test_unicycle_rk4_follows_a_circle():
    # Constant speed and turn rate: the exact path is a circle of radius v / omega.
    v, omega, steps = 1.0, 0.5, 40
    x = jnp.array([0.0, 0.0, v, 0.0] * 3)
    u = jnp.array([0.0, omega] * 3)
    for k in range(steps):
        x = sn.unicycle_dynamics(x, u, k, 0.1)
    t = 0.1 * steps
    exact = np.array([v / omega * math.sin(omega * t), v / omega * (1 - math.cos(omega * t))])
    np.testing.assert_allclose(np.asarray(x[:2]), exact, atol=1e-4)
    assert float(x[3]) == pytest.approx(omega * t, abs=1e-5)


def test_cost_terms_are_one_sided_and_the_goal_acts_only_at_the_end():
    _, costs, terminal = sn.game_functions()
    far = np.array([-3.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, -3.0, 0.0, 0.0])
    x, u = jnp.asarray(far), jnp.zeros(6)
    # Agent 1 is 3 m from its goal, at rest, far from the others: cost only from the goal term.
    assert float(costs[0](x, u, 10)) == pytest.approx(0.0)
    assert float(costs[0](x, u, 99)) == pytest.approx(0.5 * 300 * 36.0)
    assert float(terminal[0](x)) == pytest.approx(0.5 * 300 * 36.0)
    assert sn.NOMINAL.goal_steps().tolist() == [99, 100]
    close = far.copy()
    close[4:6] = [-3.0, 0.7]  # agent 2 at 0.7 m from agent 1
    assert float(costs[0](jnp.asarray(close), u, 10)) == pytest.approx(0.5 * 50 * 0.5**2, rel=1e-5)
    fast = far.copy()
    fast[2] = 2.5  # above the 2 m/s bound
    assert float(costs[0](jnp.asarray(fast), u, 10)) == pytest.approx(
        0.5 * 30 * 6.25 + 0.5 * 50 * 0.25, rel=1e-5
    )
    assert float(costs[0](x, jnp.array([1.0, 2.0, 5, 5, 5, 5]), 10)) == pytest.approx(
        0.5 * 10 * 5.0
    )


def test_nominal_game_converges_like_the_reference(nominal):
    assert bool(nominal.converged), nominal.reason
    # The reference solver takes 12 iterations from zero controls.
    assert 5 <= int(nominal.iterations) <= 20
    speeds = sn.speeds(nominal.xs)
    assert np.all((speeds[-1] > 0.3) & (speeds[-1] < 1.0)), speeds[-1]
    assert np.all(speeds.max(axis=0) < 1.2)
    assert sn.min_pairwise_distance(nominal.xs) > 0.5
    final = nominal.xs[-1].reshape(3, 4)[:, :2]
    to_goal = np.linalg.norm(final - sn.NOMINAL.goal_array, axis=1)
    assert np.all(to_goal > 0.05) and np.all(to_goal < 1.0), to_goal  # close to, short of the goals
    assert np.all(np.isfinite(nominal.P)) and np.abs(nominal.alpha).max() < 0.5


def _deviation_cost(solution, player):
    """Player's cost when it adds ``delta`` to its controls, the others playing their strategies."""
    dynamics, costs, terminal = sn.game_functions()
    pi = ilqgames.feedback_policy(solution, feedforward=False)
    x0 = jnp.asarray(solution.xs[0])
    own = slice(2 * player, 2 * player + 2)

    def cost(own_controls):
        def policy(x, k):
            return pi(x, k).at[own].set(own_controls[k])

        xs, us = ilqgames.rollout(dynamics, x0, policy, sn.NOMINAL.horizon)
        return ilqgames.player_costs(costs, terminal, xs, us)[player]

    return jax.jit(jax.value_and_grad(cost)), np.asarray(solution.us[:, own])


@pytest.mark.parametrize("player", [0, 1, 2])
def test_no_player_gains_by_deviating_alone(tight, player):
    assert bool(tight.converged)
    value_and_grad, u_eq = _deviation_cost(tight, player)
    base = float(value_and_grad(jnp.asarray(u_eq))[0])
    assert base == pytest.approx(float(tight.player_costs[player]), rel=1e-5)
    rng = np.random.default_rng(player)
    for _ in range(4):
        delta = rng.normal(size=u_eq.shape) * 0.05
        for sign in (1.0, -1.0):
            assert float(value_and_grad(jnp.asarray(u_eq + sign * delta))[0]) >= base - 1e-3
    # Re-optimising its whole control sequence alone (L-BFGS from the equilibrium) gains ~nothing.
    result = minimize(
        lambda z: tuple(np.asarray(a, float) for a in value_and_grad(jnp.asarray(z.reshape(u_eq.shape), jnp.float32))),
        u_eq.ravel(), jac=True, method="L-BFGS-B", options={"maxiter": 100},
    )  # fmt: skip
    assert result.fun >= base * (1 - 1e-4), (result.fun, base)


@pytest.fixture(scope="module")
def small_dataset():
    return sn.solve_dataset(n=4, seed=1, scale=1.0, progress=False)


def test_dataset_holds_trajectories_strategies_and_flags(small_dataset):
    ds = small_dataset
    assert isinstance(ds, TrajectoryDataset) and len(ds) == 4
    assert ds.agents == ("1", "2", "3") and ds.state_dim == 12
    assert ds.lengths.tolist() == [101] * 4
    assert ds.latents.shape == (4, 101 * 6)
    assert ds.extras["P"].shape == (4, 100, 6, 12) and ds.extras["alpha"].shape == (4, 100, 6)
    assert ds.extras["converged"].dtype == bool and ds.extras["converged"].all()
    assert ds.metadata["convergence_rate"] == 1.0 and ds.metadata["scale"] == 1.0
    np.testing.assert_allclose(ds.extras["x0"], sn.perturbed_initial_states(4, seed=1))
    pos = ds.agent_states(0, "2")[:, :2]
    np.testing.assert_allclose(ds.latents[0].reshape(101, 3, 2)[:, 1], pos)


def test_dataset_batch_equals_one_by_one():
    # In float64 the batched solve and one-by-one solves agree; in float32 a game near a strategy
    # branch can take a different path (rounding differs between batch sizes), see solve(x64=...).
    x0 = sn.perturbed_initial_states(3, seed=1)
    batch = sn.solve_games(x0, x64=True)
    assert batch.xs.dtype == np.float64
    for b in range(3):
        one = sn.solve_games(x0[b], x64=True)
        assert int(one.iterations) == int(batch.iterations[b])
        np.testing.assert_allclose(one.xs, batch.xs[b], atol=1e-4)
        np.testing.assert_allclose(one.P, batch.P[b], atol=1e-3, rtol=1e-4)


def test_strategy_latents(small_dataset):
    strat = sn._latents(
        ilqgames.Solution(
            *(
                small_dataset.extras[k]
                for k in (
                    "xs",
                    "us",
                    "P",
                    "alpha",
                    "converged",
                    "iterations",
                    "player_costs",
                    "status",
                )
            )
        ),
        "strategy",
    )
    assert strat.shape == (4, 100 * 6 * 12 + 100 * 6)
    with pytest.raises(ValueError, match="latent"):
        sn.solve_dataset(n=2, latent="nope")


def test_perturbations_are_seeded():
    a = sn.perturbed_initial_states(5, seed=3, scale=0.5)
    np.testing.assert_array_equal(a, sn.perturbed_initial_states(5, seed=3, scale=0.5))
    assert not np.allclose(a, sn.perturbed_initial_states(5, seed=4, scale=0.5))
    np.testing.assert_array_equal(
        sn.perturbed_initial_states(2, scale=0.0), np.tile(sn.NOMINAL.x0, (2, 1))
    )
    with pytest.raises(ValueError, match="scale"):
        sn.perturbed_initial_states(2, scale=-1.0)


def test_task_interface_and_drawing(nominal):
    task = sn.SocialNavigation()
    assert isinstance(task, Task)
    cells = task.discretize(nominal.xs)
    assert cells.shape == (101, 6) and cells.dtype.kind == "i"
    fig, (a, b) = plt.subplots(1, 2)
    task.draw_trajectory(nominal.xs, ax=a)
    task.draw_state(nominal.xs[50], ax=b)
    assert len(a.lines) == 3 + 3 + 3  # per agent its path and start triangle, then the goals
    markers = {line.get_marker() for line in a.lines[1::2]}
    assert "D" in markers and any(isinstance(m, tuple) and m[0] == 3 for m in markers)
    paths = a.lines[0:6:2]
    assert [line.get_color() for line in paths] == [sn.agent_color(x) for x in sn.AGENTS]
    plt.close(fig)
    with pytest.raises(ValueError, match="trajectory"):
        task.draw_trajectory(np.zeros((5, 4)))


def test_passing_sides():
    # Agent 1 moves along +x; agent 2 passes above it (on its left), agent 3 far below.
    t = np.linspace(-2, 2, 21)
    xs = np.zeros((21, 12))
    xs[:, 0] = t  # agent 1: x = t, y = 0, heading 0
    xs[:, 4], xs[:, 5], xs[:, 7] = -t, 1.0, math.pi  # agent 2 at y = 1 moving along -x
    xs[:, 8], xs[:, 9], xs[:, 11] = 0.0, -2.0 - t, -math.pi / 2  # agent 3 below, moving down
    sides = sn.passing_sides(xs)
    assert sides.tolist() == [1, -1, 1]
    assert sn.passing_sides(np.stack([xs, xs])).shape == (2, 3)


@pytest.mark.notebook
def test_smoke_notebook_records_solver_and_cluster_metrics(smoke):
    metrics = smoke.metrics("socialnav_strategies")
    assert metrics["nominal_converged"] and 5 <= metrics["nominal_iterations"] <= 20
    assert metrics["convergence_rate"] >= 0.9
    assert 2 <= metrics["k"] <= 6 and str(metrics["k"]) in metrics["silhouette"]
    assert metrics["solve_seconds_total"] > 0 and metrics["n_games"] == 12
