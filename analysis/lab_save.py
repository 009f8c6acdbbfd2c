"""JupyterLab saves the repository's notebooks in the form they are committed in.

A ``pre_save_hook`` for Jupyter's contents manager: a notebook saved under one of the given folders
(``notebooks/`` for ``make lab``) is written without outputs and execution counts and with the
registered kernel's metadata, byte for byte what ``analysis.normalize_notebooks`` writes, so that
Run All and save leaves the committed file unchanged. ``make lab`` configures it through
``analysis/jupyterlab/jupyter_server_config.py``.

Paper: none (tooling).
Guide: docs/jupyterlab.md.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, MutableMapping
from pathlib import PurePosixPath
from typing import Any

import nbformat

from analysis.normalize_notebooks import KERNEL, canonical_metadata, normalize

__all__ = ["STRIPPED_FOLDERS", "strip_outputs_on_save"]

STRIPPED_FOLDERS = ("notebooks",)
"""The folders, relative to the server's root (the repository for ``make lab``), whose notebooks
are saved stripped; the executed copies under ``analysis/output/`` keep their outputs."""

SaveHook = Callable[..., None]


def strip_outputs_on_save(
    folders: Iterable[str] = STRIPPED_FOLDERS, kernel_name: str = KERNEL
) -> SaveHook:
    """A ``ContentsManager.pre_save_hook`` that normalizes the notebooks saved under ``folders``.

    Parameters
    ----------
    folders : iterable of str
        API paths (``/``-separated, relative to the server's ``root_dir``) of the folders whose
        notebooks, at any depth, are saved stripped.
    kernel_name : str
        The registered kernel whose ``kernelspec`` and ``language_info`` the saved notebooks
        carry (see :func:`analysis.normalize_notebooks.canonical_metadata`).

    Returns
    -------
    callable
        ``hook(model, path, contents_manager, **kwargs)``, which replaces ``model["content"]`` of
        a notebook model under ``folders`` by its normalized form and leaves every other model
        alone.

    Raises
    ------
    TypeError
        When ``folders`` is a single string rather than an iterable of them.
    ValueError
        When a folder is empty, absolute or climbs out of the root (``..``).
    """
    if isinstance(folders, str):
        raise TypeError(f"folders: got the string {folders!r}; expected an iterable of folders")
    parts = []
    for folder in folders:
        if not isinstance(folder, str):
            raise TypeError(f"folders: got {folder!r}; expected folder paths (str)")
        path = PurePosixPath(folder.strip("/"))
        if folder.startswith("/") or not path.parts or ".." in path.parts:
            raise ValueError(
                f"folders: got {folder!r}; expected a folder relative to the server's root, "
                "e.g. 'notebooks'"
            )
        parts.append(path.parts)
    metadata: dict[str, Any] = {}

    def strip_outputs(
        model: MutableMapping[str, Any], path: str = "", contents_manager: Any = None, **kwargs: Any
    ) -> None:
        if model.get("type") != "notebook" or not isinstance(model.get("content"), dict):
            return
        where = PurePosixPath(str(path).strip("/")).parts
        if not any(where[: len(p)] == p and len(where) > len(p) for p in parts):
            return
        if not metadata:
            metadata.update(canonical_metadata(kernel_name))
        nb = nbformat.from_dict(model["content"])
        model["content"] = normalize(nb, metadata)

    return strip_outputs
