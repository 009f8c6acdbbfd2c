"""Bring notebooks into the form they are committed in: ``python -m analysis.normalize_notebooks``.

A committed notebook carries no outputs and no execution counts, and exactly the metadata that
JupyterLab writes when it opens and saves the notebook with the project's kernel (``python3``,
registered by ``make venv`` as "Python 3 (stratexplain)"): the kernel's ``kernelspec`` and the
``language_info`` the kernel reports. So opening a notebook in Lab and saving it changes nothing,
and ``git status`` stays clean.

::

    python -m analysis.normalize_notebooks            # every notebook under notebooks/
    python -m analysis.normalize_notebooks --check    # exit 1 naming those not in canonical form
    python -m analysis.normalize_notebooks PATH ...   # only these
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import nbformat

from stratexplain._io import atomic_write_text

REPO = Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
KERNEL = "python3"
PROG = "python -m analysis.normalize_notebooks"

__all__ = ["canonical_metadata", "is_canonical", "normalize", "normalize_file"]


def canonical_metadata(kernel_name: str = KERNEL) -> dict[str, Any]:
    """The notebook metadata JupyterLab writes for a notebook on the registered kernel.

    ``kernelspec`` comes from the kernel's ``kernel.json`` (as ``make venv`` registers it) and
    ``language_info`` from the kernel itself (ipykernel's ``IPythonKernel.language_info``, what
    the kernel answers to Lab's ``kernel_info`` request; this interpreter is the kernel's).

    Raises
    ------
    ValueError
        When no kernel named ``kernel_name`` is registered.
    """
    from ipykernel.ipkernel import IPythonKernel
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    try:
        spec = KernelSpecManager().get_kernel_spec(kernel_name)
    except NoSuchKernel:
        raise ValueError(
            f"kernel_name: got {kernel_name!r}, which is not registered; expected the kernel "
            "`make venv` registers (python -m ipykernel install --sys-prefix --name python3 "
            '--display-name "Python 3 (stratexplain)")'
        ) from None
    return {
        "kernelspec": {
            "display_name": spec.display_name,
            "language": spec.language,
            "name": kernel_name,
        },
        "language_info": dict(IPythonKernel.language_info),
    }


def normalize(nb: nbformat.NotebookNode, metadata: dict[str, Any]) -> nbformat.NotebookNode:
    """``nb`` without outputs and execution counts and with ``metadata``'s kernelspec and
    language_info (other notebook metadata is kept); changes ``nb`` in place and returns it."""
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
        cell.metadata.pop("execution", None)
    nb.metadata.pop("papermill", None)
    nb.metadata.update(nbformat.from_dict(metadata))
    return nb


def _canonical_text(path: Path, metadata: dict[str, Any]) -> tuple[str, str]:
    text = path.read_text(encoding="utf-8")
    nb = normalize(nbformat.reads(text, as_version=nbformat.NO_CONVERT), metadata)
    canonical = nbformat.writes(nb)
    return text, canonical if canonical.endswith("\n") else canonical + "\n"  # as nbformat.write


def is_canonical(path: str | Path, metadata: dict[str, Any] | None = None) -> bool:
    """Whether the file at ``path`` is byte for byte its normalized form."""
    text, canonical = _canonical_text(Path(path), metadata or canonical_metadata())
    return text == canonical


def normalize_file(path: str | Path, metadata: dict[str, Any] | None = None) -> bool:
    """Rewrite ``path`` (atomically) in canonical form; whether it changed."""
    path = Path(path)
    text, canonical = _canonical_text(path, metadata or canonical_metadata())
    if text == canonical:
        return False
    atomic_write_text(path, canonical)
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns 0, or 1 when ``--check`` finds notebooks to normalize."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="*", type=Path, help="default: every notebooks/*.ipynb")
    parser.add_argument("--check", action="store_true", help="report, change nothing")
    args = parser.parse_args(argv)
    paths = args.paths or sorted(NOTEBOOKS.glob("*.ipynb"))
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        print(f"{PROG}: error: paths: no such notebook(s) {missing}", file=sys.stderr)
        return 2
    metadata = canonical_metadata()
    if args.check:
        stale = [p for p in paths if not is_canonical(p, metadata)]
        for p in stale:
            print(f"not canonical: {p} (run {PROG} {p})")
        return 1 if stale else 0
    for p in paths:
        if normalize_file(p, metadata):
            print(f"normalized {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
