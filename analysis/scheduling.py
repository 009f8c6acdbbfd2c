"""Which of a profile's ready runs starts first: the one at the head of the longest chain of work.

A run's priority is its expected seconds plus the longest chain of runs waiting for it
(``after``), so that with two slots the long chains start first and the slots stay balanced;
ties, and runs with no expected time at all, keep the profile's order. Expected seconds come from
the output folder's run log (``run_summary.json``, the last recorded duration of each run), else
from the profile's ``expected_seconds`` mapping, else they are the mean of the known ones (zero
when none is known, which leaves the profile's order).

Paper: none (the batch driver). Guide: docs/outputs.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from analysis.staging import Ordering, Run

__all__ = [
    "chain_seconds", "check_expected_seconds", "expected_seconds", "simulate", "start_order",
]  # fmt: skip


def check_expected_seconds(profile: str, value: Any, names: Sequence[str]) -> dict[str, float]:
    """A profile's ``expected_seconds`` (run name -> seconds), checked.

    Raises
    ------
    ValueError
        When it is not a mapping of the profile's run names to numbers >= 0.
    """
    if value is None:
        return {}
    where = f"profile {profile!r}: expected_seconds"
    if not isinstance(value, Mapping):
        raise ValueError(f"{where}: got {value!r}; expected a mapping of run names to seconds >= 0")
    out = {}
    for name, seconds in value.items():
        if name not in names:
            raise ValueError(f"{where}: got the run {name!r}; expected one of {sorted(names)}")
        if (
            isinstance(seconds, bool)
            or not isinstance(seconds, int | float)
            or not math.isfinite(seconds)
            or seconds < 0
        ):
            raise ValueError(f"{where}.{name}: got {seconds!r}; expected seconds >= 0")
        out[str(name)] = float(seconds)
    return out


def expected_seconds(
    runs: Sequence[Run],
    recorded: Sequence[Mapping[str, Any]] = (),
    declared: Mapping[str, float] | None = None,
) -> dict[str, float]:
    """Each run's expected seconds: recorded, else declared, else the mean of the known ones.

    Parameters
    ----------
    runs : sequence of Run
        The runs to start.
    recorded : sequence of mapping
        Entries of the run log (``{"run": name, "seconds": s, ...}``); a run of a sweep without
        an entry of its own takes its profile entry's (``<run>`` for ``<run>__seed=3``).
    declared : mapping, optional
        The profile's ``expected_seconds`` (by run or profile entry name).

    Examples
    --------
    >>> a, b, c = Run("a", None, {}), Run("b", None, {}), Run("c", None, {})
    >>> expected_seconds([a, b, c], [{"run": "a", "seconds": 30.0}], {"b": 10.0})
    {'a': 30.0, 'b': 10.0, 'c': 20.0}
    """
    log = {}
    for entry in recorded:
        seconds = entry.get("seconds")
        if isinstance(seconds, int | float) and not isinstance(seconds, bool) and seconds >= 0:
            log[entry.get("run")] = float(seconds)
    declared = dict(declared or {})
    known: dict[str, float] = {}
    for run in runs:
        for source in (log, declared):
            hit = source.get(run.name, source.get(run.entry))
            if hit is not None:
                known[run.name] = hit
                break
    fill = sum(known.values()) / len(known) if known else 0.0
    return {run.name: known.get(run.name, fill) for run in runs}


def chain_seconds(runs: Sequence[Run], seconds: Mapping[str, float]) -> dict[str, float]:
    """Each run's seconds plus the longest chain of the runs that wait for it (``after``).

    A run waits for every run of the profile entries it names in ``after``; the profile lists a
    run after those it waits for, so one pass from the end gives every chain.

    Examples
    --------
    >>> a, b = Run("a", None, {}), Run("b", None, {}, after=("a",))
    >>> chain_seconds([a, b, Run("c", None, {})], {"a": 10, "b": 50, "c": 40})
    {'a': 60.0, 'b': 50.0, 'c': 40.0}
    """
    tail: dict[str, float] = {}  # profile entry -> longest chain of its waiting runs
    chain: dict[str, float] = {}
    for run in reversed(runs):
        chain[run.name] = float(seconds.get(run.name, 0.0)) + tail.get(run.entry, 0.0)
        for entry in run.after:
            tail[entry] = max(tail.get(entry, 0.0), chain[run.name])
    return {run.name: chain[run.name] for run in runs}


def start_order(runs: Sequence[Run], seconds: Mapping[str, float]) -> list[Run]:
    """``runs`` by their chain's seconds, longest first; ties in the order of ``runs``.

    :class:`~analysis.staging.Ordering` hands the ready runs out in this order, so a run whose
    ``after`` runs are done starts at the first free slot ahead of shorter chains.
    """
    chain = chain_seconds(runs, seconds)
    rank = {run.name: i for i, run in enumerate(runs)}
    return sorted(runs, key=lambda r: (-chain[r.name], rank[r.name]))


def simulate(
    runs: Sequence[Run], seconds: Mapping[str, float], jobs: int = 2
) -> dict[str, tuple[float, float]]:
    """When each run would start and end with ``jobs`` slots, handed out as the driver does.

    The runs take ``seconds`` each; a free slot takes the first ready run in the order of
    ``runs`` (:class:`~analysis.staging.Ordering`, as :func:`analysis.run.run_in_threads`).
    Returns run name -> (start, end); the largest end is the wall time.

    Examples
    --------
    >>> a, b, c = Run("a", None, {}), Run("b", None, {}, after=("a",)), Run("c", None, {})
    >>> simulate([a, b, c], {"a": 1, "b": 5, "c": 3}, jobs=2)
    {'a': (0.0, 1.0), 'c': (0.0, 3.0), 'b': (1.0, 6.0)}
    """
    order = Ordering(runs)
    clock, running, out = 0.0, {}, {}
    while True:
        for run in order.ready(limit=jobs - len(running)):
            end = clock + float(seconds.get(run.name, 0.0))
            running[run.name] = (run, end)
            out[run.name] = (clock, end)
        if not running:
            return out
        name = min(running, key=lambda n: (running[n][1], list(running).index(n)))
        run, clock = running.pop(name)
        order.finished(run)
