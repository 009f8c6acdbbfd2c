"""Running a profile's notebooks on a ``dask.distributed`` cluster (``run.py --scheduler``).

A worker executes a run into a staging folder of its own and returns; the driver (this process)
moves the files (:func:`analysis.staging.settle`), so only the attempt that succeeded is ever
installed. The driver and the workers must share the output folder's file system under the same
path.

The task a worker gets is ``papermill.execute_notebook`` with plain arguments (text, numbers, a
dict), so any scheduler and worker started from the project's environment (``dask scheduler``,
``dask worker`` in any folder) can unpickle and run it: neither needs to import this package.
"""

from __future__ import annotations

import contextlib
import re
import shutil
import time
import uuid
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from analysis.staging import (
    STAGING,
    Ordering,
    Outcome,
    Run,
    notebook_arguments,
    settle,
    short_error,
)

if TYPE_CHECKING:
    from distributed import Client

__all__ = ["connect", "parse_scheduler", "run_on_cluster"]

ALLOWED_FAILURES = 1
"""Worker deaths a run survives on a ``LocalCluster`` this module starts: one retry."""

_LOCAL = re.compile(r"^local:(\d+)$")
_ADDRESS = re.compile(r"^((tcp|tls|ucx|ws|wss)://)?[A-Za-z0-9_.\[\]:-]+:\d{1,5}$")
_EXPECTED = (
    "expected local:N (N >= 1 worker processes on this machine) or the address of a running "
    "scheduler such as tcp://scheduler-host:8786"
)


def parse_scheduler(text: str) -> tuple[str, int | str]:
    """``("local", N)`` for ``local:N``, ``("address", text)`` for a scheduler's address.

    Raises
    ------
    ValueError
        ``--scheduler: got ...; expected ...`` for anything else.

    Examples
    --------
    >>> parse_scheduler("local:2"), parse_scheduler("tcp://127.0.0.1:8786")
    (('local', 2), ('address', 'tcp://127.0.0.1:8786'))
    """
    if not isinstance(text, str):
        raise ValueError(f"--scheduler: got {text!r}; {_EXPECTED}")
    local = _LOCAL.match(text.strip())
    if local:
        n = int(local[1])
        if n < 1:
            raise ValueError(f"--scheduler: got {text!r}; {_EXPECTED}")
        return "local", n
    if text.startswith("local") or not _ADDRESS.match(text.strip()):
        raise ValueError(f"--scheduler: got {text!r}; {_EXPECTED}")
    return "address", text.strip()


@contextlib.contextmanager
def connect(scheduler: str, timeout: float = 10.0) -> Iterator[Client]:
    """A client of the scheduler ``scheduler`` names (starting a ``LocalCluster`` for ``local:N``).

    Raises
    ------
    ValueError
        On a value :func:`parse_scheduler` refuses, or a scheduler that does not answer within
        ``timeout`` seconds.
    """
    import logging

    from distributed import Client, LocalCluster

    kind, value = parse_scheduler(scheduler)
    if kind == "local":
        cluster = LocalCluster(
            n_workers=int(value),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
            scheduler_kwargs={"allowed_failures": ALLOWED_FAILURES},
        )
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()
        return
    try:
        client = Client(str(value), timeout=timeout)
    except (OSError, TimeoutError) as err:
        raise ValueError(
            f"--scheduler: got {scheduler!r}, which did not answer within {timeout:g} s "
            f"({type(err).__name__}); expected a running dask scheduler"
        ) from None
    except Exception as err:  # a service that is not dask (e.g. an SSH banner read as a frame)
        raise ValueError(
            f"--scheduler: got {scheduler!r}, which answered but not as a dask scheduler "
            f"({type(err).__name__}: {str(err).splitlines()[0][:200] if str(err) else ''}); "
            "expected the address of a running dask scheduler"
        ) from None
    with client:
        yield client


def _death_message(err: BaseException) -> str:
    from distributed import KilledWorker

    if isinstance(err, KilledWorker):
        return (
            f"KilledWorker: the worker running this notebook died ({ALLOWED_FAILURES + 1} "
            "attempts on a LocalCluster; the scheduler's allowed-failures elsewhere); "
            "the other runs went on"
        )
    return short_error(err)


def run_on_cluster(
    client: Client,
    runs: Sequence[Run],
    output_dir: Path,
    parameters: Callable[[Run, Path], dict[str, Any]],
    done: Callable[[Outcome], None],
) -> list[Outcome]:
    """Submit every run (each once its ``after`` runs are done), settle each as it finishes.

    Parameters
    ----------
    client : distributed.Client
    runs : sequence of Run
        The runs to execute (sweeps expanded).
    output_dir : Path
        The profile's output folder, on a file system the workers share.
    parameters : callable
        ``parameters(run, staging_root)``: the run's papermill parameters.
    done : callable
        Called with each outcome as soon as it is settled (progress, summary, sweep tables),
        before the runs waiting for it are submitted.

    Returns
    -------
    list of Outcome
        In the order of ``runs``.
    """
    import papermill
    from distributed import as_completed

    order = Ordering(runs)
    in_flight: dict[str, tuple[Run, Path, float]] = {}
    finished: dict[str, Outcome] = {}
    queue = as_completed()

    def submit_ready() -> None:
        for run in order.ready():
            staging_root = output_dir / STAGING / run.name
            attempt = staging_root / f"attempt-{uuid.uuid4().hex[:12]}"
            attempt.mkdir(parents=True)
            params = {**parameters(run, staging_root), "output_dir": str(attempt)}
            future = client.submit(
                papermill.execute_notebook,
                **notebook_arguments(run, attempt / f"{run.name}.ipynb", params),
                key=f"notebook-{run.name}-{uuid.uuid4().hex[:8]}",
                pure=False,
                retries=1,
            )
            in_flight[future.key] = (run, attempt, time.perf_counter())
            queue.add(future)

    submit_ready()
    for future in queue:
        run, attempt, start = in_flight.pop(future.key)
        staging_root = output_dir / STAGING / run.name
        try:
            future.result()
            args = (True, _duration(attempt / f"{run.name}.ipynb", start), "")
        except Exception as err:  # the notebook failed, or the worker died (KilledWorker)
            args = (False, time.perf_counter() - start, _death_message(err))
        finally:
            future.release()
        try:
            outcome = settle(run, output_dir, attempt, *args)
        finally:
            shutil.rmtree(staging_root, ignore_errors=True)
        finished[run.name] = outcome
        done(outcome)
        order.finished(run)
        submit_ready()
    return [finished[r.name] for r in runs]


def _duration(notebook: Path, start: float) -> float:
    """The executed notebook's run time as papermill recorded it (else the time since submission)."""
    import nbformat

    try:
        seconds = nbformat.read(str(notebook), as_version=4).metadata["papermill"]["duration"]
        return float(seconds)
    except (OSError, KeyError, TypeError, ValueError):
        return time.perf_counter() - start
