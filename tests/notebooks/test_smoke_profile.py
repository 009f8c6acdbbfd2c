"""Every run of the smoke profile executes under papermill and records metrics."""

from __future__ import annotations

import json
import re

import nbformat
import pytest

from analysis.run import NOTEBOOKS, load_profile
from tests.conftest import smoke_run_params

pytestmark = pytest.mark.notebook


@pytest.mark.parametrize("run_name", smoke_run_params())
def test_smoke_run_succeeds_and_writes_metrics(smoke, run_name):
    metrics = smoke.metrics(run_name)
    on_disk = json.loads((smoke.output_dir / "metrics" / f"{run_name}.json").read_text())
    assert on_disk == metrics
    # The executed notebook ran every code cell, without an error, on the profile's parameters.
    nb = nbformat.read(smoke.output_dir / f"{run_name}.ipynb", as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.execution_count is not None for c in code), "a cell did not run"
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert errors == []
    (run,) = [r for r in load_profile("smoke")[1] if r.name == run_name]
    injected = nb.metadata["papermill"]["parameters"]
    for name, value in run.parameters.items():
        assert injected[name] == value, name
    assert injected["run_name"] == run_name and injected["profile"] == "smoke"
    if isinstance(metrics, dict) and "seed" in metrics:
        assert metrics["seed"] == injected["seed"]


def test_every_notebook_is_in_both_profiles():
    notebooks = {p.name for p in NOTEBOOKS.glob("*.ipynb")}
    # what goes beyond the paper (the robustness study, the Overcooked kitchens) is the beyond
    # profile's; the two together run every notebook
    runs = load_profile("paper")[1] + load_profile("beyond")[1]
    assert notebooks == {r.notebook.name for r in runs}, "paper and beyond"
    # The summary of seed sweeps needs a sweep's table; tests/test_dask.py runs it on a sweep of
    # the smoke profile's maze run.
    _, runs = load_profile("smoke")
    assert notebooks - {"robustness.ipynb"} == {r.notebook.name for r in runs}, "smoke"


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.name)
def test_notebook_is_committed_clean_with_a_parameters_cell(path):
    nb = nbformat.read(path, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "outputs committed"
    tagged = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, "exactly one cell tagged 'parameters'"
    source = tagged[0].source
    for name in ("output_dir", "run_name", "profile", "seed"):
        assert re.search(rf"^{name}(: [^=]+)? = ", source, re.M), f"parameters cell lacks {name}"
    assert nb.metadata["kernelspec"]["name"] == "python3"
