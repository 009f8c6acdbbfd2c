"""The strategy clustering notebook in the smoke profile."""

import pytest

pytestmark = pytest.mark.notebook


def test_clustering_notebook_finds_the_synthetic_strategies(smoke):
    metrics = smoke.metrics("strategy_clustering")
    assert metrics["k"] == 3
    assert metrics["adjusted_rand_index"] == pytest.approx(1.0)
    assert set(metrics["silhouette"]) == {"2", "3", "4", "5"}
    assert max(metrics["silhouette"], key=metrics["silhouette"].get) == "3"
    assert sum(metrics["cluster_sizes"]) == metrics["n_trajectories"] == 24
    for name in ("silhouette", "tsne"):
        assert (smoke.output_dir / "figures" / f"strategy_clustering__{name}.png").is_file()
