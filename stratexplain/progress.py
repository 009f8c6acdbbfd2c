"""Progress bars for long notebook cells: a widget in JupyterLab, text elsewhere.

Paper: none (progress bars).
Guide: docs/jupyterlab.md.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from typing import Any, TypeVar

__all__ = ["in_jupyter_server", "progress"]

T = TypeVar("T")
TEXT_INTERVAL = 5.0
"""Seconds between two updates of a text bar (each one is a line of the saved notebook)."""


def in_jupyter_server() -> bool:
    """Whether this process is a kernel that a Jupyter server (JupyterLab) started for a notebook."""
    return bool(os.environ.get("JPY_SESSION_NAME")) and "ipykernel" in sys.modules


def progress(iterable: Iterable[T], desc: str, total: int | None = None, **options: Any) -> Any:
    """``iterable`` with a progress bar named ``desc``.

    Parameters
    ----------
    iterable : iterable
    desc : str
        What is counted, e.g. ``"k over seeds"``.
    total : int, optional
        Its length when ``len`` does not give it.
    **options
        More tqdm options (``unit``, ``disable``, ...).

    Examples
    --------
    >>> sum(progress(range(3), "numbers", disable=True))
    3
    """
    if in_jupyter_server():
        try:
            from tqdm.notebook import tqdm as notebook_tqdm

            return notebook_tqdm(iterable, desc=desc, total=total, **options)
        except ImportError:  # no ipywidgets: text below
            pass
    from tqdm import tqdm

    options.setdefault("mininterval", TEXT_INTERVAL)
    return tqdm(iterable, desc=desc, total=total, file=sys.stdout, ascii=True, ncols=80, **options)
