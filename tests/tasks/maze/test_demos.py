"""Human-like demonstrations: all successes, legal under the rules, labelled, varied, seeded, and
clustered back into the four strategies."""

from __future__ import annotations

import time

import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score

from analysis.run import load_profile
from stratexplain.clustering import cluster_strategies
from stratexplain.tasks import maze
from stratexplain.tasks.maze.demos import Demonstrator, demonstrations
from stratexplain.tasks.maze.game import is_success, state_from_vector, step
from stratexplain.tasks.maze.people import PersonModel
from stratexplain.tasks.maze.planner import Strategy, strategy_of


def paper_parameters() -> dict:
    _, runs = load_profile("paper")
    (run,) = [r for r in runs if r.name == "maze_strategies"]
    return dict(run.parameters)


def test_every_demonstration_is_a_success_that_ends_at_once(ds):
    for traj in ds.trajectories:
        states = [state_from_vector(v) for v in traj]
        assert is_success(states[-1])
        assert not any(is_success(s) for s in states[:-1])


def test_every_demonstration_follows_the_rules(ds):
    # Each consecutive pair of states is reachable by one joint action under the step function.
    joint = [(a, b) for a in range(5) for b in range(5)]
    for traj in ds.trajectories[:20]:
        states = [state_from_vector(v, t=t) for t, v in enumerate(traj)]
        for s, nxt in zip(states, states[1:], strict=False):
            assert any(step(s, ab, max_steps=1000).state == nxt for ab in joint), (s, nxt)


def test_labels_are_the_strategies_played_and_balanced(ds):
    assert [strategy_of(t) for t in ds.trajectories] == [Strategy(int(x)) for x in ds.labels]
    assert np.bincount(ds.labels, minlength=4).tolist() == [15, 15, 15, 15]
    unbalanced = demonstrations(n=7, seed=2)
    assert np.bincount(unbalanced.labels, minlength=4).tolist() == [2, 2, 2, 1]


def test_dataset_shape_columns_and_metadata(ds):
    assert ds.agents == ("H", "R")
    assert ds.state_columns == ("H.row", "H.col", "H.jewel", "R.row", "R.col", "R.jewel")
    assert ds.latents.shape == (60, 80)
    assert ds.metadata["failures_discarded"] == int(ds.extras["attempts"].sum() - len(ds))
    assert set(ds.extras["exit_H"].tolist()) <= {0, 1}
    # The latent vector is the resampled joint positions: its first point is both start cells.
    assert ds.latents[0, :4].tolist() == [2, 3, 7, 5]


def test_games_of_one_strategy_differ_in_length(ds):
    spread = maze.length_spread(ds)
    assert len(spread) == 4
    assert (spread["max"] - spread["min"] >= 6).all(), spread
    assert (spread["std"] > 1.5).all(), spread
    # Nobody plays perfectly: the planner's games take 24-28 steps.
    assert (spread["median"] > 28).all(), spread


def test_strategies_subset_and_unbalanced_draws():
    sub = demonstrations(n=10, seed=3, strategies=["HJ1-RJ2", 3])
    assert set(sub.labels.tolist()) == {0, 3}
    drawn = demonstrations(n=12, seed=3, balanced=False)
    assert set(drawn.labels.tolist()) <= {0, 1, 2, 3}


def test_same_seed_same_dataset_other_seed_other_dataset():
    a, b, c = (
        demonstrations(n=12, seed=4),
        demonstrations(n=12, seed=4),
        demonstrations(n=12, seed=5),
    )
    assert all(np.array_equal(x, y) for x, y in zip(a.trajectories, b.trajectories, strict=True))
    assert np.array_equal(a.latents, b.latents) and np.array_equal(a.labels, b.labels)
    assert not all(
        len(x) == len(y) and np.array_equal(x, y)
        for x, y in zip(a.trajectories, c.trajectories, strict=True)
    )


def test_failures_are_discarded_and_counted():
    # A tight step limit makes some games fail; those are replayed, never kept.
    tight = demonstrations(n=12, seed=0, max_steps=36, max_attempts=200)
    assert tight.metadata["failures_discarded"] > 0
    assert all(is_success(state_from_vector(t[-1])) for t in tight.trajectories)
    assert tight.lengths.max() <= 37
    with pytest.raises(RuntimeError, match="max_attempts"):
        demonstrations(n=2, seed=0, max_steps=10, max_attempts=3)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"n": 0}, r"n: got 0; expected an integer number of games >= 1"),
        ({"n": -3}, r"n: got -3; expected an integer"),
        ({"n": 2.5}, r"n: got 2\.5; expected an integer"),
        ({"strategies": ["HJ9"]}, r"strategy: got 'HJ9'; expected a Strategy"),
        ({"strategies": []}, r"strategies: got an empty collection"),
        ({"rationality": 0.0}, r"rationality: got 0\.0; expected a finite number > 0"),
        ({"pause_prob": 1.5}, r"pause_prob: got 1\.5; expected a finite number >= 0 and < 1"),
        ({"max_steps": 0}, r"max_steps: got 0; expected an integer >= 1"),
        ({"n_points": 1}, r"n_points: got 1; expected an integer >= 2"),
    ],
)
def test_bad_arguments_are_value_errors_naming_them(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        demonstrations(**{"n": 4, **kwargs})


def test_bad_demonstrator_setting():
    with pytest.raises(ValueError, match=r"max_pause: got 0; expected an integer >= 1"):
        Demonstrator(max_pause=0)


def test_the_demonstrator_is_the_person_model():
    assert Demonstrator is PersonModel
    ds = demonstrations(n=4, seed=0, demonstrator=PersonModel(rationality=2.5))
    assert ds.metadata["demonstrator"]["rationality"] == 2.5


@pytest.mark.slow  # the paper profile's 200 games, three seeds: a reference check
def test_paper_profile_clusters_are_the_four_strategies_for_three_seeds():
    """Must show: silhouette analysis picks k = 4 on the paper profile's demonstrations and the
    clusters match the true strategies (adjusted Rand index >= 0.9), for seeds 0, 1 and 2."""
    params = paper_parameters()
    k_range = range(2, params.get("k_max", 8) + 1)
    start = time.perf_counter()
    for seed in (0, 1, 2):
        data = demonstrations(
            n=params["n_demonstrations"], seed=seed, rationality=params["rationality"],
            pause_prob=params["pause_prob"], detour_prob=params["detour_prob"],
            max_steps=params["max_steps"], n_points=params["n_points"],
        )  # fmt: skip
        assert len(data) == 200
        clusters = cluster_strategies(data, k_range=k_range, seed=seed)
        ari = adjusted_rand_score(data.labels, clusters.labels)
        assert clusters.k == 4, (seed, clusters.silhouette)
        assert ari >= 0.9, (seed, ari)
    assert time.perf_counter() - start < 300  # minutes would mean a regression, not load


@pytest.mark.notebook
@pytest.mark.slow  # a smoke run outside DEFAULT_SMOKE_RUNS (tests/conftest.py)
def test_smoke_notebook_records_the_maze_metrics(smoke):
    metrics = smoke.metrics("maze_strategies")
    assert metrics["n_demonstrations"] == 40
    assert metrics["k"] == 4 and metrics["adjusted_rand_index"] >= 0.9
    assert sorted(metrics["cluster_strategies"]) == sorted(s.short_name for s in Strategy)
    assert set(metrics["length_spread"]) == {s.short_name for s in Strategy}
    assert metrics["failures_discarded"] >= 0 and metrics["generation_seconds"] > 0
    for name in ("fig4_strategy_clusters", "silhouette", "tsne", "layout"):
        assert (smoke.output_dir / "figures" / f"maze_strategies__{name}.png").is_file()
