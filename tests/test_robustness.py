"""Summaries of a sweep's runs: flattened metrics, k counts, landmarks per strategy, figures."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from stratexplain import robustness as rb  # noqa: E402


def landmark_sweep() -> pd.DataFrame:
    """Two runs of a landmarks sweep, flattened as the driver writes them."""
    rows = []
    for seed, coverages in ((0, [[1.0, 0.9], [1.0]]), (1, [[1.0, 0.96, 0.98], [0.99]])):
        metrics = {
            "k": 2,
            "landmarks": [
                {"strategy": s, "strategy_name": f"S{s}", "coverage": c, "order": i + 1}
                for s, cs in enumerate(coverages)
                for i, c in enumerate(cs)
            ],
        }
        rows.append({"run": f"lm__seed={seed}", "seed": seed, "ok": True,
                     **rb.flatten_metrics(metrics)})  # fmt: skip
    return pd.DataFrame(rows)


def test_flatten_metrics():
    flat = rb.flatten_metrics(
        {"a": {"b": 1, "c": [True, None]}, "long": list(range(5)), "x": "t"}, max_items=3
    )
    assert flat == {"a.b": 1, "a.c.0": True, "a.c.1": None, "x": "t"}
    # Metrics written as a table (a list of rows) are keyed by row.
    assert rb.flatten_metrics([{"robot": "r", "ci": [1, 2]}]) == {
        "0.robot": "r", "0.ci.0": 1, "0.ci.1": 2,
    }  # fmt: skip
    with pytest.raises(ValueError, match="metrics: got int"):
        rb.flatten_metrics(1)


def test_landmark_table_counts_landmarks_and_coverage_per_strategy():
    table = rb.landmark_table(landmark_sweep())
    assert table[["run", "strategy", "strategy_name", "landmarks"]].values.tolist() == [
        ["lm__seed=0", 0, "S0", 2], ["lm__seed=0", 1, "S1", 1],
        ["lm__seed=1", 0, "S0", 3], ["lm__seed=1", 1, "S1", 1],
    ]  # fmt: skip
    assert table["mean_coverage"].tolist() == pytest.approx([0.95, 1.0, 0.98, 0.99])
    assert table["min_coverage"].tolist() == pytest.approx([0.9, 1.0, 0.96, 0.99])
    with pytest.raises(ValueError, match="no landmarks"):
        rb.landmark_table(pd.DataFrame({"run": ["a"], "k": [3]}))


def test_k_counts_summary_and_figures(tmp_path):
    table = pd.DataFrame({"run": list("abcd"), "seed": [0, 1, 2, 3], "ok": [True] * 4,
                          "k": [4, 4, 5, 4], "ari": [1.0, 0.5, 0.8, 0.7]})  # fmt: skip
    counts = rb.k_counts(table)
    assert counts[["k", "runs"]].values.tolist() == [[4, 3], [5, 1]]
    summary = rb.metric_summary(table, ["ari", "absent"]).iloc[0]
    assert summary["metric"] == "ari" and summary["runs"] == 4
    assert summary["mean"] == pytest.approx(0.75) and summary["min"] == 0.5
    fig, axes = plt.subplots(1, 3)
    rb.plot_k_counts(counts, ax=axes[0])
    rb.plot_over_values(table, "ari", ax=axes[1])
    rb.plot_landmarks(rb.landmark_table(landmark_sweep()), ax=axes[2])
    assert [p.get_height() for p in axes[0].patches] == [3, 1]
    assert len(axes[2].get_xticklabels()) == 2
    plt.close(fig)
    path = tmp_path / "sweeps" / "x.csv"
    path.parent.mkdir()
    table.assign(ok=[True, False, True, True]).to_csv(path, index=False)
    assert rb.read_sweep(path)["run"].tolist() == ["a", "c", "d"]
    with pytest.raises(ValueError, match="not a file"):
        rb.read_sweep(tmp_path / "missing.csv")


def test_robustness_figures_speak_words_and_count_in_integers():
    import matplotlib

    matplotlib.use("Agg")
    from stratexplain.robustness import plot_k_counts, plot_over_values, readable

    table = pd.DataFrame({"seed": [0, 1, 2], "adjusted_rand_index": [1.0, 0.98, 1.0]})
    ax = plot_over_values(table, "adjusted_rand_index", title="robustness_maze")
    assert ax.get_title() == "Maze strategies" and ax.get_ylabel() == readable(
        "adjusted_rand_index"
    )
    ax.figure.canvas.draw()
    ticks = ax.get_xticks()
    assert all(float(t).is_integer() for t in ticks), ticks
    ax = plot_k_counts(pd.DataFrame({"k": [4, 5], "runs": [1, 2], "share": [1 / 3, 2 / 3]}))
    ax.figure.canvas.draw()
    assert all(float(t).is_integer() for t in ax.get_yticks())
    assert readable("unknown_metric") == "unknown_metric"
