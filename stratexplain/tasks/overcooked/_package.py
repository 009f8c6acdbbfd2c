"""Importing overcooked-ai without gym's end-of-support notice on stderr.

Paper: none (importing overcooked-ai quietly).
Guide: docs/overcooked-data.md.
"""

from __future__ import annotations

import contextlib
import io
import sys

__all__ = ["import_overcooked"]


def import_overcooked() -> None:
    """Import ``overcooked_ai_py`` once, keeping gym's notice off stderr.

    The package's ``__init__`` imports gym 0.26, which prints a notice that gym is unmaintained to
    stderr on import; in a notebook that lands in an output cell as an error-coloured stream.
    Anything else written to stderr during the import is passed on.
    """
    if "overcooked_ai_py" in sys.modules:
        return
    captured = io.StringIO()
    with contextlib.redirect_stderr(captured):
        import overcooked_ai_py  # noqa: F401
    rest = [
        line
        for line in captured.getvalue().splitlines(keepends=True)
        if "Gym" not in line and "gym" not in line and line.strip()
    ]
    if rest:
        sys.stderr.write("".join(rest))
