"""One run of a profile: executing its notebook into a staging folder, then putting it in place.

The driver (:mod:`analysis.run`) and the cluster runner (:mod:`analysis.cluster`) both build on
this module; it imports neither. Installing a run's outputs moves its old files aside first, then
the new ones in, and puts the old ones back on any failure, so that at every moment either the old
or the new outputs stand; a failure to install is the run's failure, recorded as such.
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import shutil
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "ATTIC",
    "CACHE",
    "KERNEL",
    "KERNEL_START_ATTEMPTS",
    "REPO",
    "STAGING",
    "SWEEPS",
    "Ordering",
    "Outcome",
    "Run",
    "install",
    "kernel_never_started",
    "notebook_arguments",
    "run_files",
    "settle",
    "short_error",
    "stage",
]

REPO = Path(__file__).resolve().parent.parent
KERNEL = "python3"
STAGING = ".staging"
ATTIC = "attic"
CACHE = "cache"
SWEEPS = "sweeps"
KERNEL_LOG_LEVEL = "CRITICAL"
"""The kernel's own log: its start-up warnings and the "KeyboardInterrupt caught in kernel." it
logs (at ERROR) when the kernel manager interrupts it on shutdown are not the run's news."""


@dataclass(frozen=True)
class Run:
    """One notebook execution of a profile."""

    name: str
    notebook: Path
    parameters: Mapping[str, Any]
    cell_timeout: float = 1800.0
    after: tuple[str, ...] = ()
    """Runs that must be done before this one starts (names of profile entries)."""
    sweep: Mapping[str, Any] = field(default_factory=dict)
    """In a profile entry: its ``sweep:`` (key -> list of values). In a run of a sweep: the
    values of this run (key -> value), applied over the parameters and the overrides."""
    base: str = ""
    """The profile entry a run of a sweep comes from; empty for a run that is not swept."""

    @property
    def entry(self) -> str:
        """The name of the profile entry the run comes from."""
        return self.base or self.name


@dataclass
class Outcome:
    """What happened to one run."""

    run: Run
    ok: bool
    seconds: float
    output: Path
    error: str = ""
    metrics: dict[str, Any] | list[Any] = field(default_factory=dict)
    cache: Any = None
    """The run's ``metrics["cache"]`` (e.g. ``{"dataset": "hit"}``), None when it wrote none."""


# ---------------------------------------------------------------- a run's files


def run_files(output_dir: Path, run_name: str) -> list[Path]:
    """The current outputs of a run: its notebook, metrics and ``<kind>/<run>__*`` files.

    ``<run>.failed.ipynb``, the attic, the cache and the staging folder are not among them.
    """
    files = [output_dir / f"{run_name}.ipynb", output_dir / "metrics" / f"{run_name}.json"]
    prefix = f"{run_name}__"
    if output_dir.is_dir():
        for folder in sorted(output_dir.iterdir()):
            if folder.is_dir() and folder.name not in (ATTIC, CACHE, STAGING, SWEEPS, "metrics"):
                files.extend(
                    f
                    for f in sorted(folder.glob(f"{glob.escape(prefix)}*"))
                    # '<run>__seed=3__...' belongs to a run of a sweep (output names hold no '=')
                    if "=" not in f.name[len(prefix) :].split("__")[0]
                )
    return [f for f in files if f.is_file()]


def _move(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    os.replace(src, dst)


def _move_all(moves: list[tuple[Path, Path]]) -> None:
    """Do every move (src, dst), or none: on a failure the moves done are undone, then it raises."""
    done: list[tuple[Path, Path]] = []
    try:
        for src, dst in moves:
            _move(src, dst)
            done.append((src, dst))
    except BaseException:
        for src, dst in reversed(done):
            with contextlib.suppress(OSError):
                _move(dst, src)
        raise


def _aside(output_dir: Path, run_name: str) -> Path:
    """A fresh folder beside the staging ones (same file system) to hold a run's old files."""
    path = output_dir / STAGING / f"{run_name}.old-{os.getpid()}-{time.monotonic_ns()}"
    return path


def install(staging: Path, output_dir: Path, run_name: str) -> None:
    """Replace a run's outputs by the staged ones (every file under ``staging``).

    The old outputs (and a ``<run>.failed.ipynb``) move aside first, then the new ones in; on
    any failure the new ones move back to ``staging`` and the old ones back in place before the
    error is raised, so either the old or the new outputs stand.

    Raises
    ------
    OSError
        When a file cannot be moved (e.g. a folder this user may not write).
    """
    old = run_files(output_dir, run_name)
    failed = output_dir / f"{run_name}.failed.ipynb"
    if failed.is_file():
        old.append(failed)
    aside = _aside(output_dir, run_name)
    away = [(p, aside / p.relative_to(output_dir)) for p in old]
    new = [
        (p, output_dir / p.relative_to(staging))
        for p in sorted(p for p in staging.rglob("*") if p.is_file())
    ]
    _move_all(away)
    try:
        _move_all(new)
    except BaseException:
        _move_all([(dst, src) for src, dst in away])
        raise
    finally:
        shutil.rmtree(aside, ignore_errors=True)  # empty unless the new outputs stand


def _retire(output_dir: Path, run_name: str) -> Path | None:
    """Move a run's current outputs to ``attic/<run>/`` (replacing an older attic); its path.

    All of them or none: when one cannot move, the others stay (or go back) in place and the
    error is raised.
    """
    current = run_files(output_dir, run_name)
    if not current:
        return None
    attic = output_dir / ATTIC / run_name
    shutil.rmtree(attic, ignore_errors=True)
    _move_all([(p, attic / p.relative_to(output_dir)) for p in current])
    return attic


def _point_at(notebook: Path, staging: Path, output_dir: Path) -> None:
    """Make an executed notebook's recorded ``output_dir`` the final folder, not the staging one."""
    import nbformat

    nb = nbformat.read(str(notebook), as_version=4)
    old, new = str(staging), str(output_dir)
    for cell in nb.cells:
        if "injected-parameters" in cell.get("metadata", {}).get("tags", []):
            cell.source = cell.source.replace(old, new)
    recorded = nb.metadata.get("papermill", {}).get("parameters", {})
    if recorded.get("output_dir") == old:
        recorded["output_dir"] = new
    nbformat.write(nb, str(notebook))


# ---------------------------------------------------------------- executing


def notebook_arguments(run: Run, output: Path, params: Mapping[str, Any]) -> dict[str, Any]:
    """The keyword arguments of ``papermill.execute_notebook`` for ``run``, all plain values.

    Plain values (text, numbers, a dict) so that a task made of ``papermill.execute_notebook``
    and these arguments can be unpickled by any dask scheduler or worker with papermill, without
    importing this package.
    """
    return {
        "input_path": str(run.notebook),
        "output_path": str(output),
        "parameters": dict(params),
        "kernel_name": KERNEL,
        "cwd": str(REPO),
        "progress_bar": False,
        "log_output": False,
        "execution_timeout": float(run.cell_timeout),
        "extra_arguments": [f"--IPKernelApp.log_level={KERNEL_LOG_LEVEL}"],
    }


KERNEL_START_ATTEMPTS = 3
"""How many times a run is started when its kernel dies before running anything."""


def stage(run: Run, staging: Path, params: Mapping[str, Any]) -> tuple[bool, float, str]:
    """Execute a run with papermill into ``staging`` (emptied first); moves nothing else.

    Returns
    -------
    ok, seconds, error
        Whether the notebook ran through, how long it took, and the short error when it did not.
    """
    import papermill

    start = time.perf_counter()
    attempt = 1
    while True:
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir(parents=True)
        try:
            arguments = notebook_arguments(run, staging / f"{run.name}.ipynb", params)
            papermill.execute_notebook(**arguments)
        except Exception as err:  # papermill's execution error, or a kernel that died
            if kernel_never_started(err) and attempt < KERNEL_START_ATTEMPTS:
                attempt += 1
                continue
            return False, time.perf_counter() - start, short_error(err)
        return True, time.perf_counter() - start, ""


def kernel_never_started(err: BaseException) -> bool:
    """Whether ``err`` says the notebook's kernel died before it ran anything.

    Two kernels starting at once can pick the same free port (jupyter_client chooses the ports
    before the kernel binds them); the loser dies before it answers ``kernel_info``. No cell has
    run then, so the run is started again.
    """
    return isinstance(err, RuntimeError) and "before replying to kernel_info" in str(err)


def settle(
    run: Run, output_dir: Path, staging: Path, ok: bool, seconds: float, error: str
) -> Outcome:
    """Move a staged run into place: its outputs on success, else retire the previous ones.

    On success the staged outputs replace the run's previous ones; on failure the previous ones
    move to ``attic/<run>/`` and the executed copy (when there is one) becomes
    ``<run>.failed.ipynb``. A success whose outputs cannot be installed is a failure: the
    previous outputs stand, and the executed copy becomes ``<run>.failed.ipynb`` where it can.
    """
    staged = staging / f"{run.name}.ipynb"
    final = output_dir / f"{run.name}.ipynb"
    failed = output_dir / f"{run.name}.failed.ipynb"
    if not ok:
        try:
            _retire(output_dir, run.name)
        except OSError as err:
            error = f"{error}; its earlier outputs could not move to the attic ({short_error(err)})"
        if staged.is_file():
            _point_at(staged, staging, output_dir)
            with contextlib.suppress(OSError):
                _move(staged, failed)
        else:
            with contextlib.suppress(OSError):
                failed.unlink(missing_ok=True)
        return Outcome(run, False, seconds, failed if failed.is_file() else final, error=error)
    _point_at(staged, staging, output_dir)
    try:
        install(staging, output_dir, run.name)
    except OSError as err:
        with contextlib.suppress(OSError):
            _move(staged, failed)
        reason = (
            f"the run succeeded but its outputs could not be installed ({short_error(err)}); "
            "its earlier outputs stand"
        )
        return Outcome(run, False, seconds, failed if failed.is_file() else final, error=reason)
    metrics_path = output_dir / "metrics" / f"{run.name}.json"
    metrics = json.loads(metrics_path.read_text()) if metrics_path.is_file() else {}
    # A run's metrics are a mapping, or a table (a list of rows) with no cache status.
    cache = metrics.get("cache") if isinstance(metrics, dict) else None
    return Outcome(run, True, seconds, final, metrics=metrics, cache=cache)


def short_error(err: BaseException) -> str:
    """One line: the exception's name and message (a notebook's ``ename: evalue``)."""
    ename = getattr(err, "ename", type(err).__name__)
    evalue = getattr(err, "evalue", str(err))
    if isinstance(err, OSError) and err.filename and str(err.filename) not in str(evalue):
        evalue = f"{evalue}: {err.filename}"
    return f"{ename}: {evalue}".strip().splitlines()[0][:500]


class Ordering:
    """Which runs may start: those whose ``after`` entries are done (every run of a sweep).

    Runs that are not among ``runs`` count as done. :meth:`ready` hands each run out once, in
    the order of ``runs``.
    """

    def __init__(self, runs: Sequence[Run]) -> None:
        self.pending = list(runs)
        self.remaining: dict[str, int] = {}
        for run in runs:
            self.remaining[run.entry] = self.remaining.get(run.entry, 0) + 1

    def ready(self, limit: int | None = None) -> list[Run]:
        """The pending runs that may start now (at most ``limit``), taken off the pending list."""
        out = []
        for run in list(self.pending):
            if limit is not None and len(out) >= limit:
                break
            if all(self.remaining.get(d, 0) == 0 for d in run.after):
                self.pending.remove(run)
                out.append(run)
        return out

    def finished(self, run: Run) -> None:
        """Count ``run`` as done."""
        self.remaining[run.entry] -= 1
