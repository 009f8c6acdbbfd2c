"""Progress bars for long notebook cells: a widget in JupyterLab, text elsewhere.

Paper: none (progress bars).
Guide: docs/jupyterlab.md.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from typing import Any, TypeVar

__all__ = ["in_jupyter_server", "progress", "progress_bar"]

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
    return progress_bar(iterable, desc=desc, total=total, **options)


def progress_bar(*args: Any, **options: Any) -> Any:
    """A tqdm bar: a widget in JupyterLab, text elsewhere (papermill, scripts, the terminal).

    Takes tqdm's arguments. ``tqdm.auto`` would draw a widget under papermill too, and a saved
    widget makes the executed notebook's HTML fetch the widget manager from the internet; text
    bars keep executed notebooks self-contained.

    Examples
    --------
    >>> bar = progress_bar(total=2, desc="games", disable=True)
    >>> bar.update(2); bar.close()
    """
    if in_jupyter_server():
        try:
            from tqdm.notebook import tqdm as notebook_tqdm

            return notebook_tqdm(*args, **options)
        except ImportError:  # no ipywidgets: text below
            pass
    from tqdm import tqdm

    options.setdefault("mininterval", TEXT_INTERVAL)
    options.setdefault("file", sys.stdout)
    options.setdefault("ascii", True)
    options.setdefault("ncols", 80)
    return tqdm(*args, **options)
