"""Solved social navigation games: the dataset, batch against one by one, latents, perturbations."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain import ilqgames
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks import socialnav as sn
from stratexplain.tasks.socialnav.dataset import _latents


@pytest.fixture(scope="module")
def small_dataset():
    return sn.solve_dataset(n=4, seed=1, scale=1.0, progress=False)


def test_dataset_holds_trajectories_strategies_and_flags(small_dataset):
    ds = small_dataset
    assert isinstance(ds, TrajectoryDataset) and len(ds) == 4
    assert ds.agents == ("1", "2", "3") and ds.state_dim == 12
    assert ds.lengths.tolist() == [100] * 4  # x_0 .. x_99
    assert ds.latents.shape == (4, 100 * 6) and ds.metadata["latent"] == "response"
    assert ds.extras["P"].shape == (4, 99, 6, 12) and ds.extras["alpha"].shape == (4, 99, 6)
    assert ds.extras["converged"].dtype == bool and ds.extras["converged"].all()
    assert ds.metadata["convergence_rate"] == 1.0 and ds.metadata["scale"] == 1.0
    np.testing.assert_allclose(ds.extras["x0"], sn.perturbed_initial_states(4, seed=1))
    pos = ds.agent_states(0, "2")[:, :2]
    positions = sn.game_latents(np.stack(ds.trajectories), "positions")
    np.testing.assert_allclose(positions[0].reshape(100, 3, 2)[:, 1], pos)


def test_the_response_latent_is_each_strategy_rolled_out_from_the_nominal_start(small_dataset):
    ds = small_dataset
    e = ds.extras
    response = sn.policy_response(e["xs"], e["us"], e["P"])
    assert response.shape == (4, 100, 12)
    np.testing.assert_allclose(response[:, 0], np.tile(sn.NOMINAL.x0, (4, 1)), atol=1e-6)
    np.testing.assert_allclose(ds.latents, sn.game_latents(response, "positions"), atol=1e-5)
    # From its own start a strategy reproduces its game; from the nominal start it does not.
    own = sn.policy_response(e["xs"][:1], e["us"][:1], e["P"][:1], start=e["xs"][0, 0])
    np.testing.assert_allclose(own[0], e["xs"][0], atol=1e-4)
    assert np.abs(response[0] - e["xs"][0]).max() > 0.1
    # The feedback steers the response back toward the game: it ends nearer than it starts.
    gap = np.abs(response - e["xs"]).reshape(4, 100, 3, 4)[..., :2].max(axis=(2, 3))
    assert np.all(gap[:, -1] < gap[:, 0])
    with pytest.raises(ValueError, match=r"^us, P: got None"):
        sn.game_latents(e["xs"], "response")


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
    strat = _latents(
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
        "policy",
    )
    assert strat.shape == (4, 99 * 6 * 12 + 99 * 6)
    with pytest.raises(ValueError, match="latent"):
        sn.solve_dataset(n=2, latent="nope")


def test_solver_statistics_are_goal_distances_and_mean_costs():
    xs = np.zeros((2, 3, 12))
    xs[:, -1, :2] = [3.0, 0.0]  # agent 1 on its goal
    stats = sn.solver_statistics(xs, np.array([[1.0, 2.0, 3.0], [3.0, 4.0, 5.0]]))
    assert stats["mean_player_costs"] == [2.0, 3.0, 4.0]
    d2, d3 = np.hypot(0.1, 3.0), np.hypot(0.1, 3.0)
    np.testing.assert_allclose(stats["mean_goal_distance_per_agent_m"], [0.0, d2, d3])
    assert stats["mean_goal_distance_m"] == pytest.approx((d2 + d3) / 3)
    with pytest.raises(ValueError, match=r"^xs, player_costs: got"):
        sn.solver_statistics(xs, np.ones((2, 2)))


def test_perturbations_are_seeded():
    a = sn.perturbed_initial_states(5, seed=3, scale=0.5)
    np.testing.assert_array_equal(a, sn.perturbed_initial_states(5, seed=3, scale=0.5))
    assert not np.allclose(a, sn.perturbed_initial_states(5, seed=4, scale=0.5))
    np.testing.assert_array_equal(
        sn.perturbed_initial_states(2, scale=0.0), np.tile(sn.NOMINAL.x0, (2, 1))
    )
    with pytest.raises(ValueError, match="scale"):
        sn.perturbed_initial_states(2, scale=-1.0)


@pytest.mark.parametrize("n", [0, 2.0, True])
def test_a_bad_number_of_games_is_a_value_error(n):
    with pytest.raises(ValueError, match=rf"^n: got {n!r}; expected an integer number of games"):
        sn.perturbed_initial_states(n)
