"""The maze strategies notebook in the smoke profile: the k picked over seeds."""

import pandas as pd
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.tasks import maze

pytestmark = [pytest.mark.notebook, pytest.mark.slow]  # a smoke run outside DEFAULT_SMOKE_RUNS


def test_k_over_seeds_table(smoke):
    metrics = smoke.metrics("maze_strategies")
    tables = smoke.output_dir / "tables"
    by_seed = pd.read_csv(tables / "maze_strategies__k_over_seeds.csv")
    assert by_seed["seed"].tolist() == [0, 1]  # k_seeds = 2 in the smoke profile
    # Seed 0 is the notebook's own run.
    assert by_seed.loc[0, "k"] == metrics["k"]
    # Seed 1, clustered afresh with the notebook's settings.
    games = maze.TASK.dataset(metrics["n_demonstrations"], seed=1)
    again = cluster_strategies(games, k_range=range(2, 7), seed=1)
    assert by_seed.loc[1, "k"] == again.k and by_seed.loc[1, "min_size"] == again.sizes.min()
    assert by_seed.loc[1, "min_size"] >= 0.05 * metrics["n_demonstrations"]
    counts = pd.read_csv(tables / "maze_strategies__k_counts.csv").set_index("k")
    assert counts.iloc[:, 0].to_dict() == by_seed["k"].value_counts().to_dict()
    assert counts["without"].sum() == 2
