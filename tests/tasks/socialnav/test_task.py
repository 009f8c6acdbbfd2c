"""The social navigation task: the Task interface, the registry, the package's names, the notebook."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import adjusted_rand_score

from analysis.run import load_profile
from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks import Task, get_task
from stratexplain.tasks import socialnav as sn
from stratexplain.tasks.socialnav.partner import unicycle_step


def test_task_interface(nominal):
    task = sn.SocialNavigation()
    assert isinstance(task, Task)
    cells = task.discretize(nominal.xs)
    assert cells.shape == (100, 6) and cells.dtype.kind == "i"
    with pytest.raises(ValueError, match="states"):
        task.discretize(nominal.xs[:, :4])


def test_the_registry_makes_the_task():
    task = get_task("socialnav", resolution=1.0)
    assert isinstance(task, sn.SocialNavigation) and task.resolution == 1.0


def test_the_package_exports_what_its_modules_define():
    for name in sn.__all__:
        assert getattr(sn, name) is not None, name
    assert sn.solve_dataset is sn.dataset.solve_dataset
    assert sn.strategy_policies is sn.policies.strategy_policies
    assert sn.simulate_navigation is sn.partner.simulate_navigation


def _smoke_dataset(smoke, parameters):
    """The games the smoke run solved, read back from the artefact cache of its output folder."""
    found = []
    for path in sorted((smoke.output_dir / "cache").glob("dataset-socialnav-*.npz")):
        ds = TrajectoryDataset.load(path)
        meta = ds.metadata
        # The k table's games of the other game share n, seed, latent and scale.
        if (meta["n"], meta["seed"], meta["latent"], meta["scale"], meta.get("game")) == (
            parameters["n_games"], parameters["seed"], parameters["latent"], parameters["scale"],
            parameters.get("game", sn.NOMINAL.name),
        ):  # fmt: skip
            found.append(ds)
    assert len(found) == 1, f"expected the run's one dataset in the cache, found {len(found)}"
    return found[0]


@pytest.mark.notebook
@pytest.mark.slow  # a smoke run outside DEFAULT_SMOKE_RUNS (tests/conftest.py)
def test_smoke_notebook_metrics_match_what_its_saved_games_give(smoke):
    metrics = smoke.metrics("socialnav_strategies")
    _, runs = load_profile("smoke")
    parameters = next(r for r in runs if r.name == "socialnav_strategies").parameters
    ds = _smoke_dataset(smoke, parameters)
    assert metrics["n_games"] == len(ds) == parameters["n_games"]
    converged = np.asarray(ds.extras["converged"], dtype=bool)
    assert metrics["n_converged"] == int(converged.sum())
    assert metrics["convergence_rate"] == pytest.approx(converged.mean())
    # iLQGames.jl's game takes about twice the C++ example's 12 iterations.
    assert metrics["nominal_converged"] and 5 <= metrics["nominal_iterations"] <= 40
    games = ds.subset(converged)
    e = games.extras
    # The response latent, recomputed by hand: each game's feedback strategy, no feedforward,
    # rolled out from the nominal start with the numpy integrator.
    for g in range(len(games)):
        x, path = sn.NOMINAL.x0.copy(), [sn.NOMINAL.x0.copy()]
        for k in range(sn.NOMINAL.steps):
            x = unicycle_step(x, e["us"][g][k] - e["P"][g][k] @ (x - e["xs"][g][k]))
            path.append(x)
        positions = np.array(path).reshape(-1, 3, 4)[..., :2].reshape(-1)
        np.testing.assert_allclose(games.latents[g], positions, atol=2e-3)
    # k, the clusters and their agreement with the passing modes, from those latents.
    k_range = range(2, min(parameters["k_max"], parameters["n_games"] - 1) + 1)
    clusters = cluster_strategies(games.latents, k_range=k_range, seed=parameters["seed"])
    assert metrics["k"] == clusters.k and str(clusters.k) in metrics["silhouette"]
    assert sorted(metrics["cluster_sizes"]) == sorted(clusters.sizes.tolist())
    sides = sn.passing_sides(np.asarray(e["xs"]))
    modes = [" ".join(map(str, row)) for row in sides]
    assert metrics["ari_clusters_vs_passing_modes"] == pytest.approx(
        adjusted_rand_score(modes, clusters.labels)
    )
    assert metrics["passing_modes"] == len(set(modes))
    table = pd.read_csv(smoke.output_dir / "tables" / "socialnav_strategies__passing_modes.csv")
    assert table.drop(columns=table.columns[0]).to_numpy().sum() == len(games)
    # The 500-game statistics of the solver summary, here over the smoke run's games.
    final = np.asarray(ds.extras["xs"])[:, -1].reshape(-1, 3, 4)[..., :2]
    distance = np.linalg.norm(final - sn.NOMINAL.goal_array, axis=-1).mean()
    assert metrics["mean_goal_distance_m"] == pytest.approx(distance, rel=1e-6)
    np.testing.assert_allclose(
        metrics["mean_player_costs"], np.asarray(ds.extras["player_costs"]).mean(axis=0), rtol=1e-6
    )
    assert metrics["latents"]["response"]["k"] == clusters.k
    # The k table: every cell of its games, scales, latents and rules, and the run's own
    # setting (same games, k range and rule) gives the run's k.
    k_table = pd.read_csv(smoke.output_dir / "tables" / "socialnav_strategies__k_table.csv")
    assert list(k_table.columns[:7]) == list(sn.K_TABLE_COLUMNS)
    cells = len(parameters["k_table_games"]) * len(parameters["k_table_scales"]) * 4 * 2
    assert len(k_table) == cells
    if parameters["k_table_k_max"] == parameters["k_max"]:
        own = k_table[(k_table["game"] == parameters["game"]) & (k_table["latent"] == "response")
                      & (k_table["scale"] == parameters["scale"])
                      & (k_table["min_cluster_fraction"] == 0.05)]  # fmt: skip
        assert own["k"].tolist() == [clusters.k]
    # Each game set solved once: one row per set, with its convergence and the solve's own time;
    # its cells cluster its converged games.
    sets = pd.read_csv(smoke.output_dir / "tables" / "socialnav_strategies__k_table_games.csv")
    assert len(sets) == len(parameters["k_table_games"]) * len(parameters["k_table_scales"])
    assert (sets["solve_seconds"] > 0).all() and (sets["converged"] <= sets["n_games"]).all()
    own_set = (sets["game"] == parameters["game"]) & (sets["scale"] == parameters["scale"])
    assert sets.loc[own_set, "this_run"].tolist() == ["this run's games"]
    others = parameters.get("k_table_n_games") or parameters["n_games"]
    assert (sets.loc[own_set, "n_games"] == parameters["n_games"]).all()
    assert (sets.loc[~own_set, "n_games"] == others).all()
    for row in sets.itertuples():
        cells = k_table[(k_table["game"] == row.game) & (k_table["scale"] == row.scale)]
        assert (cells["n_games"] == row.converged).all()
