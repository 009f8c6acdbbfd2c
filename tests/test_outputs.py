"""Outputs: figures, tables and metrics land where the README says, atomically."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from stratexplain.outputs import Outputs, read_metrics


def test_layout_and_metrics_merge(tmp_path):
    out = Outputs(tmp_path, "demo")
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    png = out.figure(fig, "line")
    plt.close(fig)
    assert png == tmp_path / "figures" / "demo__line.png" and png.stat().st_size > 0
    assert (tmp_path / "figures" / "demo__line.pdf").is_file()
    csv = out.table(pd.DataFrame({"a": [1, 2], "b": [0.5, np.nan]}), "tab")
    assert pd.read_csv(csv)["a"].tolist() == [1, 2]
    md = (tmp_path / "tables" / "demo__tab.md").read_text()
    assert md.splitlines()[0] == "| a | b |" and "| 2 | nan |" in md
    out.metrics({"k": np.int64(3), "scores": np.array([0.1, 0.2])})
    out.metrics({"ari": float("nan")})
    metrics = read_metrics(tmp_path, "demo")
    assert metrics == {"k": 3, "scores": [0.1, 0.2], "ari": None}
    json.loads((tmp_path / "metrics" / "demo.json").read_text())
    leftovers = [p for p in tmp_path.rglob(".*") if p.is_file()]
    assert leftovers == []


@pytest.mark.parametrize("bad", ["", "../x", "a b", "a/b"])
def test_unsafe_names_are_refused(tmp_path, bad):
    with pytest.raises(ValueError, match="expected a file-name-safe name"):
        Outputs(tmp_path, bad)
    with pytest.raises(ValueError, match="name"):
        Outputs(tmp_path, "ok").path("figures", bad, ".png")


def test_unserialisable_metric_is_an_error(tmp_path):
    with pytest.raises(TypeError, match="metrics"):
        Outputs(tmp_path, "demo").metrics({"x": object()})
    assert not (tmp_path / "metrics" / "demo.json").exists()


def test_missing_metrics_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="absent"):
        read_metrics(tmp_path, "absent")
