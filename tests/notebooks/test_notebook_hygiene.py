"""Notebooks as a newcomer meets them: opening one changes nothing, every parameter is typed and
described, and the executed smoke runs show no warnings and no stderr."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from analysis.normalize_notebooks import canonical_metadata, is_canonical, normalize
from analysis.run import NOTEBOOKS
from tests.conftest import smoke_run_params

ALL_NOTEBOOKS = sorted(NOTEBOOKS.glob("*.ipynb"))
_PARAMETER = re.compile(r"^  (\w+): (.+?) \(default (.*?)\)(?:\s{2,}(.*))?$")


@pytest.mark.parametrize("path", ALL_NOTEBOOKS, ids=lambda p: p.name)
def test_opening_and_saving_a_notebook_changes_nothing(path):
    # What JupyterLab does on open and autosave: the registered kernel's kernelspec and
    # language_info in the metadata, written by nbformat.
    metadata = canonical_metadata()
    assert metadata["kernelspec"]["display_name"] == "Python 3 (stratexplain)"
    text = path.read_text(encoding="utf-8")
    nb = nbformat.reads(text, as_version=nbformat.NO_CONVERT)
    nb.metadata.update(nbformat.from_dict(metadata))
    assert nbformat.writes(nb) + "\n" == text, (
        f"{path.name} is not as JupyterLab saves it; run python -m analysis.normalize_notebooks"
    )
    assert is_canonical(path, metadata)


def test_normalize_strips_outputs_and_writes_the_kernel_metadata():
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    cell = nbformat.v4.new_code_cell("1 + 1", execution_count=3)
    cell.outputs = [
        nbformat.v4.new_output("execute_result", {"text/plain": "2"}, execution_count=3)
    ]
    nb.cells = [cell]
    out = normalize(nb, canonical_metadata())
    assert out.cells[0].outputs == [] and out.cells[0].execution_count is None
    assert out.metadata["language_info"]["name"] == "python"
    assert out.metadata["kernelspec"]["display_name"] == "Python 3 (stratexplain)"


def _help_parameters(path: Path) -> dict[str, tuple[str, str]]:
    """name -> (type, help) as ``papermill --help-notebook`` prints them (help may wrap).

    The command line runs in this process (click's runner: the same command and output as the
    ``papermill`` executable, without a process start per notebook)."""
    from click.testing import CliRunner
    from papermill.__main__ import papermill as papermill_cli  # the executable's command

    result = CliRunner().invoke(papermill_cli, ["--help-notebook", str(path)])
    assert result.exit_code == 0, result.output
    params: dict[str, list[str]] = {}
    last = None
    for line in result.stdout.splitlines():
        match = _PARAMETER.match(line)
        if match:
            last = match[1]
            params[last] = [match[2], (match[4] or "").strip()]
        elif last and line.startswith(" " * 10) and line.strip():
            params[last][1] = f"{params[last][1]} {line.strip()}".strip()
        elif not line.strip():
            last = None
    return {k: (v[0], v[1]) for k, v in params.items()}


@pytest.mark.parametrize("path", ALL_NOTEBOOKS, ids=lambda p: p.name)
def test_every_parameter_is_typed_and_described_for_papermill(path):
    import papermill

    declared = papermill.inspect_notebook(str(path))
    shown = _help_parameters(path)
    assert set(shown) == set(declared), "papermill --help-notebook drops a parameter"
    untyped = [k for k, (kind, _) in shown.items() if kind == "Unknown type"]
    undescribed = [k for k, (_, text) in shown.items() if not text]
    assert untyped == [], f"parameters without a type: {untyped}"
    assert undescribed == [], f"parameters without a description: {undescribed}"


_WARNING = re.compile(r"\b\w*Warning\b|os\.fork\(\)|IProgress not found")


@pytest.mark.notebook
@pytest.mark.parametrize("run_name", smoke_run_params())
def test_executed_notebooks_show_no_warning_and_no_stderr(smoke, run_name):
    smoke.metrics(run_name)  # executes the run (once per test session)
    nb = nbformat.read(smoke.output_dir / f"{run_name}.ipynb", as_version=4)
    problems = []
    for i, cell in enumerate(nb.cells):
        for output in cell.get("outputs", []):
            text = output.get("text", "")
            if output.get("output_type") == "stream" and output.get("name") == "stderr":
                problems.append(f"cell {i}: stderr: {text[:200]!r}")
            elif _WARNING.search(text):
                problems.append(f"cell {i}: {text[:200]!r}")
            plain = output.get("data", {}).get("text/plain", "")
            if "PosixPath(" in plain:
                problems.append(f"cell {i} echoes a path: {plain[:100]!r}")
    assert problems == []
