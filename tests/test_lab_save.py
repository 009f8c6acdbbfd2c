"""The save hook of ``make lab``: a notebook of ``notebooks/`` is saved as it is committed."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import nbformat
import pytest
from traitlets.config.loader import PyFileConfigLoader

from analysis.lab_save import strip_outputs_on_save
from analysis.normalize_notebooks import canonical_metadata, is_canonical

REPO = Path(__file__).resolve().parent.parent
NOTEBOOK = REPO / "notebooks" / "maze_strategies.ipynb"
CONFIG = REPO / "analysis" / "jupyterlab" / "jupyter_server_config.py"


def _as_run_in_lab(path: Path) -> dict:
    """The committed notebook as Lab sends it after Run All: outputs, counts, other metadata."""
    nb = nbformat.read(path, as_version=nbformat.NO_CONVERT)
    for n, cell in enumerate(c for c in nb.cells if c.cell_type == "code"):
        cell.execution_count = n + 1
        cell.outputs = [
            nbformat.v4.new_output("stream", name="stdout", text=f"cell {n}\n"),
            nbformat.v4.new_output(
                "display_data", {"text/plain": "<Figure>", "image/png": "iVBORw0KGgo="}
            ),
        ]
        cell.metadata["execution"] = {"iopub.status.busy": "2026-01-01T00:00:00Z"}
    nb.metadata["papermill"] = {"parameters": {"profile": "smoke"}}
    nb.metadata["language_info"] = {"name": "python", "version": "3.11.0"}
    return copy.deepcopy(dict(nb))


def test_a_saved_notebook_is_byte_for_byte_the_committed_file():
    model = {"type": "notebook", "format": "json", "content": _as_run_in_lab(NOTEBOOK)}
    assert any(c.get("outputs") for c in model["content"]["cells"])
    strip_outputs_on_save()(
        model=model, path="notebooks/maze_strategies.ipynb", contents_manager=None
    )
    # what the contents manager then writes (nbformat.write: the JSON and a final newline)
    written = nbformat.writes(nbformat.from_dict(model["content"]), version=nbformat.NO_CONVERT)
    assert written + "\n" == NOTEBOOK.read_text(encoding="utf-8")


def test_only_notebooks_under_the_folders_are_stripped():
    hook = strip_outputs_on_save(["notebooks"])
    for path in ("analysis/output/smoke/maze_strategies.ipynb", "maze_strategies.ipynb",
                 "notebooks_old/maze_strategies.ipynb", "notebooks"):  # fmt: skip
        model = {"type": "notebook", "content": _as_run_in_lab(NOTEBOOK)}
        before = copy.deepcopy(model)
        hook(model=model, path=path, contents_manager=None)
        assert model == before, path
    # a text file in the folder is left alone, a notebook deeper in it is stripped
    text = {"type": "file", "format": "text", "content": '{"cells": []}'}
    hook(model=text, path="notebooks/a.ipynb", contents_manager=None)
    assert text["content"] == '{"cells": []}'
    deep = {"type": "notebook", "content": _as_run_in_lab(NOTEBOOK)}
    hook(model=deep, path="/notebooks/drafts/maze.ipynb", contents_manager=None)
    assert not any(c.get("outputs") for c in deep["content"]["cells"])
    assert deep["content"]["metadata"] == canonical_metadata()


@pytest.mark.parametrize(
    ("folders", "error", "match"),
    [
        ("notebooks", TypeError, "folders: got the string 'notebooks'"),
        ([3], TypeError, "folders: got 3"),
        (["/notebooks"], ValueError, "relative to the server's root"),
        (["../notebooks"], ValueError, "relative to the server's root"),
        ([""], ValueError, "relative to the server's root"),
    ],
)
def test_bad_folders_are_refused_by_name(folders, error, match):
    with pytest.raises(error, match=match):
        strip_outputs_on_save(folders)


def test_the_contents_manager_writes_the_committed_bytes(tmp_path):
    from jupyter_server.services.contents.filemanager import FileContentsManager

    (tmp_path / "notebooks").mkdir()
    target = tmp_path / "notebooks" / NOTEBOOK.name
    shutil.copy(NOTEBOOK, target)
    manager = FileContentsManager(root_dir=str(tmp_path))
    manager.pre_save_hook = strip_outputs_on_save()
    content = _as_run_in_lab(NOTEBOOK)
    manager.save({"type": "notebook", "content": content}, f"notebooks/{NOTEBOOK.name}")
    assert target.read_bytes() == NOTEBOOK.read_bytes()
    assert is_canonical(target)
    # outside the folder the outputs are kept
    manager.save({"type": "notebook", "content": content}, "executed.ipynb")
    kept = nbformat.read(tmp_path / "executed.ipynb", as_version=4)
    assert any(c.get("outputs") for c in kept.cells if c.cell_type == "code")


def test_the_lab_config_installs_the_hook():
    config = PyFileConfigLoader(CONFIG.name, path=str(CONFIG.parent)).load_config()
    hook = config.FileContentsManager.pre_save_hook
    model = {"type": "notebook", "content": _as_run_in_lab(NOTEBOOK)}
    hook(model=model, path=f"notebooks/{NOTEBOOK.name}", contents_manager=None)
    assert not any(c.get("outputs") for c in model["content"]["cells"])
