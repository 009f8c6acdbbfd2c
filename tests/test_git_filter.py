"""Running a notebook never shows up as a change: nbstripout is the notebooks' git filter."""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

REPO = Path(__file__).resolve().parent.parent
NOTEBOOK = "notebooks/strategy_clustering.ipynb"

pytestmark = [
    pytest.mark.notebook,
    pytest.mark.slow,  # a clone, a kernel and a filter run per notebook
    pytest.mark.skipif(
        shutil.which("git") is None or shutil.which("make") is None, reason="needs git and make"
    ),  # fmt: skip
    pytest.mark.skipif(
        importlib.util.find_spec("nbstripout") is None, reason="nbstripout is not installed"
    ),  # fmt: skip
]


def git(clone: Path, *args: str) -> str:
    done = subprocess.run(
        ["git", *args], cwd=clone, check=True, capture_output=True, text=True, timeout=900
    )
    return done.stdout


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """A fresh clone of this repository's HEAD with the filter set up as ``make venv`` does."""
    clone = tmp_path_factory.mktemp("clone") / "stratexplain"
    subprocess.run(
        ["git", "clone", "--quiet", "--no-hardlinks", str(REPO), str(clone)],
        check=True, capture_output=True, timeout=120,
    )  # fmt: skip
    (clone / ".venv").symlink_to(Path(sys.prefix), target_is_directory=True)
    # the venv exists: only the filter's step of `make venv` runs
    subprocess.run(
        ["make", "-o", ".venv/.installed", "git-filter"], cwd=clone, check=True,
        capture_output=True, timeout=60,
    )  # fmt: skip
    # Files checked out in the second the index was written are compared through the filter on
    # every status until the index is rewritten: once here, not in the timed steps.
    git(clone, "update-index", "--refresh")
    return clone


def test_make_venv_sets_up_the_filter(clone):
    assert "nbstripout --keep-id" in git(clone, "config", "filter.nbstripout.clean")
    assert git(clone, "check-attr", "filter", "--", NOTEBOOK).strip().endswith("nbstripout")


def test_a_notebook_executed_in_place_is_no_change_to_git(clone, monkeypatch):
    from nbclient import NotebookClient

    path = clone / NOTEBOOK
    nb = nbformat.read(path, as_version=4)
    (params,) = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    committed = params.source
    # run it small (the smoke profile, through its profile parameter), then save it as Lab
    # would: outputs and all, the parameters cell as it was
    params.source = committed.replace('profile: str = "interactive"', 'profile: str = "smoke"')
    assert params.source != committed
    monkeypatch.setenv("PYTHONPATH", str(clone))
    NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    params.source = committed
    nbformat.write(nb, path)
    saved = nbformat.read(path, as_version=4)
    assert any(c.get("outputs") for c in saved.cells if c.cell_type == "code"), "no outputs saved"
    # git diff compares through the filter: no change
    assert git(clone, "diff", "--stat") == ""
    # git status lists a file whose size changed without comparing contents (git's fast path),
    # until it is staged; staging it stages nothing new
    git(clone, "add", "-A", "notebooks")
    assert git(clone, "status", "--porcelain", "--untracked-files=no") == ""
    assert git(clone, "diff", "--cached", "--stat") == ""
    # the filter strips outputs only: a real edit still shows
    params.source = committed + "\n# an edit"
    nbformat.write(nb, path)
    assert git(clone, "diff", "--stat").split()[:1] == [NOTEBOOK]
