"""One driver per output folder: an ``fcntl`` lock on ``<output folder>/.lock``.

Two drivers writing one folder (or ``--only X`` while a whole profile runs there) would move each
other's outputs; the second one to start is refused (or waits with ``--wait``). The lock is the
kernel's (``flock``), so it goes with the process that holds it, also when that process is
killed; the file's text (pid, start time) only names the holder in the message.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import time
from collections.abc import Iterator
from pathlib import Path

__all__ = ["LOCK", "FolderBusy", "holding"]

LOCK = ".lock"


class FolderBusy(ValueError):
    """Another driver holds the output folder (a ``ValueError``: the command exits 2)."""


def _holder(handle) -> str:
    with contextlib.suppress(OSError):
        handle.seek(0)
        text = " ".join(handle.read().split())
        if text:
            return text
    return "a process that left no name"


@contextlib.contextmanager
def holding(output_dir: Path, wait: bool = False) -> Iterator[Path]:
    """Hold the lock of ``output_dir`` (which must exist) for the ``with`` block.

    Parameters
    ----------
    output_dir : Path
        The output folder.
    wait : bool
        Wait for the holder to finish instead of refusing.

    Raises
    ------
    FolderBusy
        When another process holds it and ``wait`` is False: one line naming the holder's pid
        and start time.
    OSError
        When the lock file cannot be created (the caller turns it into one line).
    """
    path = Path(output_dir) / LOCK
    handle = open(path, "a+", encoding="utf-8")  # noqa: SIM115 - held for the whole block
    try:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if not wait:
                raise FolderBusy(
                    f"--output-dir: {str(output_dir)!r} is in use by another driver "
                    f"({_holder(handle)}); expected one driver per output folder: wait for it "
                    "to finish, pass --wait, or choose another --output-dir"
                ) from None
            fcntl.flock(handle, fcntl.LOCK_EX)
        handle.seek(0)
        handle.truncate()
        started = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
        handle.write(f"pid {os.getpid()}, started {started}\n")
        handle.flush()
        try:
            yield path
        finally:
            with contextlib.suppress(OSError):
                handle.seek(0)
                handle.truncate()
            fcntl.flock(handle, fcntl.LOCK_UN)
    finally:
        handle.close()
