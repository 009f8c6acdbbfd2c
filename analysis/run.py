"""Run a profile's notebooks with papermill: ``python -m analysis.run --profile paper``.

A profile is a YAML file under ``analysis/profiles/``::

    description: what the profile is for
    defaults:            # parameters every notebook gets (when its parameters cell declares them)
      seed: 0
    runs:
      - name: strategy_clustering          # unique; names the outputs
        notebook: strategy_clustering.ipynb  # under notebooks/
        parameters: {n_per_strategy: 40}
        cell_timeout: 600                    # optional, seconds per cell (default 1800)
        after: [maze_strategies]             # optional, runs (earlier in the list) it waits for
        sweep: {seed: "0:20"}                # optional, one run per value (see Sweeps)
    expected_seconds: {strategy_clustering: 11}  # optional, orders the runs (see Ordering)

Each run gets ``output_dir``, ``run_name`` and ``profile`` on top of its parameters, and
``cache_dir`` (``<output folder>/cache``, shared by the runs and kept between them) and
``sweeps_dir`` (``<output folder>/sweeps``) when its parameters cell declares them. ``-p key=value`` overrides a parameter (the value read as YAML) of
every selected notebook that declares it; a value of another type than the notebook's default is
refused before anything runs.

Outputs of a profile's output folder (``analysis/output/<profile>`` by default)::

    <run>.ipynb  metrics/<run>.json  figures/<run>__*  tables/<run>__*  media/<run>__*
    <run>.failed.ipynb      the executed copy of a run that failed
    attic/<run>/...         the outputs a run had before it failed (kept, not current)
    cache/                  what notebooks cache between runs (``cache_dir``)
    run_summary.json        one entry per run of the profile, the last outcome of each
    .lock                   held by the driver running here (see below)

A run writes into a staging folder (``.staging/<run>/``); only when it succeeds do its outputs
replace the run's previous ones: the previous files move aside, then the new ones in, and on any
failure (a folder this user may not write, a full disk) the new ones go back and the previous
ones stand, and the run counts as failed. When it fails, the run's previous outputs move to
``attic/<run>/`` and ``<run>.failed.ipynb`` and the summary's failed entry alone stand for it;
the other runs go on, and the command exits 1 naming every failure. A bad request (an unknown
profile, run or parameter, a ``-p`` value that is not YAML or of the wrong type, a sweep naming a
value twice, an ``--output-dir`` that is a file or cannot be written, a scheduler that does not
answer as dask) exits 2 with one line saying what was wrong. Ctrl-C exits 130 with one line; the
runs finished before it stay installed and nothing staged is left.

One driver per output folder: the driver holds an ``fcntl`` lock on ``<output folder>/.lock``
while it runs; a second driver on the same folder exits 2 naming the holder's pid and start
time, or waits for it with ``--wait``.

Sweeps
------
``--sweep seed=0:20`` (``start:stop``, stop excluded, integers) or ``--sweep key=a,b,c`` (each
value read as YAML) expands every selected run whose notebook declares ``key`` into one run per
value, named ``<run>__key=value``; several ``--sweep`` give their product
(``<run>__seed=3__scale=0.5``). A run's ``sweep:`` in the profile does the same (a value is a list
or a ``"start:stop"`` text); ``--sweep`` replaces a profile's sweep of the same key. Values are
checked like ``-p`` values and must be scalars (they name files). When every run of a sweep is
done, ``sweeps/<run>.csv`` holds one row per value: the run's name, the swept values, whether it
succeeded, and its metrics flattened to scalars (``a.b`` for nested keys), written atomically.

Ordering
--------
In-process, runs start ``--jobs N`` at a time (two by default; each notebook has its own kernel
process; a run starts when its ``after`` runs are done; ``--jobs 1`` runs them one after the
other, in the profile's order). A free slot takes the ready run at the head of the longest chain
of work: its expected seconds plus those of the longest chain of runs waiting for it, the seconds
being the last ones recorded in the output folder's ``run_summary.json``, else the profile's
optional ``expected_seconds: {run: seconds}``; ties keep the profile's order
(:mod:`analysis.scheduling`). ``after`` names runs that must be done (every
run of a sweep, and its sweep table written) before this one starts; it may name only runs
listed earlier, so the profile's order already respects it. Runs that are not selected are
taken as done. Runs only read each other's results through the cache and the sweep tables.
The cache is safe under concurrent writers (each entry is written atomically, so two runs that
compute the same entry both leave a whole file), so ``after`` only saves the duplicated work.

On a Dask cluster
-----------------
``--scheduler ADDRESS`` submits each run to a ``dask.distributed`` scheduler (``local:N``
starts a ``LocalCluster`` of N single-threaded worker processes on 127.0.0.1) and gathers the
results as they finish. The output folder must be on a file system that the driver and every
worker see under the same path. A worker executes its run into a fresh staging folder of its own
(``.staging/<run>/<attempt>/``) and returns; the driver alone moves files: it installs the
staged outputs of the attempt that succeeded, or retires the previous ones as above, so an
attempt on a worker that died or was given up never touches the outputs. A run whose worker
dies is tried once more, in the same attempt folder (the ``LocalCluster``'s scheduler allows one
worker death per run; on an external cluster, its ``distributed.scheduler.allowed-failures``
decides); if that one fails too, the run fails with the worker's death as its error and the
others go on. A worker gets ``papermill.execute_notebook`` and plain arguments, so workers started
with ``dask worker`` from this environment in any folder run the notebooks (they need not import
``analysis``); the notebooks' kernels start in the repository's root, which must be at the same
path on the workers.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import re
import shutil
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from analysis.folder_lock import holding
from analysis.scheduling import check_expected_seconds, expected_seconds, start_order
from analysis.staging import (
    ATTIC,
    CACHE,
    KERNEL,
    REPO,
    STAGING,
    SWEEPS,
    Outcome,
    Run,
    run_files,
    settle,
    short_error,
    stage,
)

__all__ = [
    "ATTIC", "CACHE", "KERNEL", "NOTEBOOKS", "OUTPUT", "PROFILES", "REPO", "STAGING", "SWEEPS",
    "Outcome", "Run", "available_profiles", "check_override", "declared_parameters", "execute",
    "expand_sweeps", "is_run_name", "load_profile", "main", "notebook_parameters", "parse_overrides",
    "parse_sweeps", "read_summary", "run_files", "run_parameters", "run_profile", "select",
    "settle", "short_error", "stage", "write_summary", "write_sweep_table",
]  # fmt: skip

PROFILES = REPO / "analysis" / "profiles"
NOTEBOOKS = REPO / "notebooks"
OUTPUT = REPO / "analysis" / "output"
RESERVED = ("output_dir", "run_name", "profile", "cache_dir", "sweeps_dir")
CELL_TIMEOUT = 1800.0
"""Seconds one notebook cell may run before the run fails (a run's ``cell_timeout`` overrides it)."""
JOBS = 2
"""Notebooks run at once in-process by default (``--jobs``). Two at a time ran four independent
smoke runs 1.76x faster than one at a time on a loaded 2-core machine
(``python -m analysis.benchmarks.driver_jobs``)."""
INTERRUPTED = 130
"""The exit status after Ctrl-C (128 + SIGINT, as a shell reports it)."""
STOP_GRACE_SECONDS = 10.0
"""Seconds the driver waits, on Ctrl-C or a run's error, for the runs still going to end."""
SUMMARY = "run_summary.json"
PROG = "python -m analysis.run"

_RUN_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_SCIENTIFIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def available_profiles() -> list[str]:
    """Names of the profiles under ``analysis/profiles/``."""
    return sorted(p.stem for p in PROFILES.glob("*.yaml"))


def _check_run_name(profile: str, index: int, name: Any) -> str:
    if (
        not isinstance(name, str)
        or not _RUN_NAME.match(name)
        or "__" in name
        or name.endswith("_")
        or name in (ATTIC, CACHE, SWEEPS)
    ):
        raise ValueError(
            f"profile {profile!r}: runs[{index}].name: got {name!r}; expected a file-name-safe "
            "name (letters, digits, '_', '-', '.'; no '__', not ending in '_', not "
            f"{ATTIC!r}, {CACHE!r} or {SWEEPS!r}), since outputs are named '<run>__<output>'"
        )
    return name


def load_profile(name: str) -> tuple[dict[str, Any], list[Run]]:
    """Read and check a profile; returns its raw content and its runs.

    Raises
    ------
    ValueError
        On an unknown profile, a file that is not YAML, no runs, a run without a notebook or with
        a notebook not under ``notebooks/``, a name used twice or unfit to name files, a parameter
        the driver sets itself, a ``cell_timeout`` that is not a positive number of seconds, an
        ``after`` that names no earlier run, a ``sweep`` that is not a mapping of lists, or an
        ``expected_seconds`` that is not a mapping of its runs to seconds >= 0.
    """
    path = PROFILES / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"profile: got {name!r}; expected one of {available_profiles()}")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as err:
        raise ValueError(
            f"profile {name!r}: got a file that is not valid YAML ({_yaml_problem(err)}); "
            "expected a mapping with 'runs'"
        ) from None
    if not isinstance(raw, dict):
        raise ValueError(f"profile {name!r}: got {type(raw).__name__}; expected a mapping")
    defaults = raw.get("defaults") or {}
    entries = raw.get("runs")
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"profile {name!r}: 'runs' must be a non-empty list of runs")
    runs, seen = [], set()
    for i, entry in enumerate(entries):
        if not isinstance(entry, dict) or "notebook" not in entry:
            raise ValueError(f"profile {name!r}: runs[{i}] must be a mapping with a 'notebook'")
        notebook = NOTEBOOKS / entry["notebook"]
        if not notebook.is_file():
            raise ValueError(
                f"profile {name!r}: runs[{i}].notebook {entry['notebook']!r} is not under notebooks/"
            )
        run_name = _check_run_name(name, i, entry.get("name", notebook.stem))
        if run_name in seen:
            raise ValueError(
                f"profile {name!r}: run name {run_name!r} appears twice; names must be unique"
            )
        seen.add(run_name)
        params = {**defaults, **(entry.get("parameters") or {})}
        clash = [k for k in RESERVED if k in params]
        if clash:
            raise ValueError(
                f"profile {name!r}: runs[{i}] sets {clash}, which the driver sets itself"
            )
        timeout = entry.get("cell_timeout", CELL_TIMEOUT)
        if isinstance(timeout, bool) or not isinstance(timeout, int | float) or timeout <= 0:
            raise ValueError(
                f"profile {name!r}: runs[{i}].cell_timeout is {timeout!r}; expected seconds > 0"
            )
        after = entry.get("after") or []
        if isinstance(after, str):
            after = [after]
        if not isinstance(after, list) or any(a not in seen - {run_name} for a in after):
            raise ValueError(
                f"profile {name!r}: runs[{i}].after is {after!r}; expected a list of the names of "
                f"runs listed before it, among {sorted(seen - {run_name})}"
            )
        sweep = _profile_sweep(name, i, entry.get("sweep"))
        runs.append(Run(run_name, notebook, params, float(timeout), tuple(after), sweep))
    check_expected_seconds(name, raw.get("expected_seconds"), [r.name for r in runs])
    return raw, runs


def _profile_sweep(profile: str, index: int, spec: Any) -> dict[str, list[Any]]:
    """A profile entry's ``sweep:`` as key -> values (a list, or a ``"start:stop"`` text)."""
    if spec is None:
        return {}
    where = f"profile {profile!r}: runs[{index}].sweep"
    if not isinstance(spec, dict) or not spec:
        raise ValueError(f"{where}: got {spec!r}; expected a mapping such as {{seed: '0:20'}}")
    out = {}
    for key, values in spec.items():
        if isinstance(values, str):
            values = _parse_range(f"{where}.{key}", values)
        if not isinstance(values, list) or not values:
            raise ValueError(
                f"{where}.{key}: got {values!r}; expected a non-empty list or 'start:stop'"
            )
        if all(not isinstance(v, list | dict) for v in values):
            _check_distinct(f"{where}.{key}", values, values)
        out[str(key)] = values
    return out


def _yaml_problem(err: yaml.YAMLError) -> str:
    problem = getattr(err, "problem", None) or str(err)
    return " ".join(str(problem).split())


def parse_overrides(pairs: Iterable[str]) -> dict[str, Any]:
    """Parse ``key=value`` overrides; values are read as YAML (numbers, lists, true/false).

    ``1e-3`` (which YAML 1.1 reads as text) is read as the number it looks like.

    Raises
    ------
    ValueError
        One line, ``-p <key>: got <value>; expected ...``, for a pair without ``=`` or a value
        that is not valid YAML.
    """
    overrides = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"-p: got {pair!r}; expected key=value")
        key = key.strip()
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError as err:
            raise ValueError(
                f"-p {key}: got {value!r}, which is not valid YAML ({_yaml_problem(err)}); "
                "expected a YAML value such as 3, 0.5, true, text or [1, 2]"
            ) from None
        if isinstance(parsed, str) and _SCIENTIFIC.match(parsed.strip()):
            parsed = float(parsed)
        overrides[key] = parsed
    return overrides


_RANGE = re.compile(r"^\s*([-+]?\d+)\s*:\s*([-+]?\d+)\s*$")
_SWEEP_EXPECTED = "key=start:stop (integers, stop excluded) or key=a,b,c"


def _parse_range(where: str, text: str) -> list[int]:
    """``"0:20"`` as ``[0, ..., 19]``."""
    match = _RANGE.match(text)
    if not match or int(match[1]) >= int(match[2]):
        raise ValueError(f"{where}: got {text!r}; expected start:stop with integers start < stop")
    return list(range(int(match[1]), int(match[2])))


def parse_sweeps(pairs: Iterable[str]) -> dict[str, list[Any]]:
    """Parse ``--sweep`` values: ``key=start:stop`` (a range of integers) or ``key=a,b,c``.

    Each value of a list is read as YAML, as ``-p`` reads its value.

    Raises
    ------
    ValueError
        One line, ``--sweep <key>: got <value>; expected ...``, for a pair without ``=``, a bad
        range, an empty or non-YAML value, a non-scalar value, or a key given twice.

    Examples
    --------
    >>> parse_sweeps(["seed=0:3", "scale=0.1,0.3"])
    {'seed': [0, 1, 2], 'scale': [0.1, 0.3]}
    """
    sweeps: dict[str, list[Any]] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--sweep: got {pair!r}; expected {_SWEEP_EXPECTED}")
        where = f"--sweep {key}"
        if key in sweeps:
            raise ValueError(f"{where}: given twice; expected each key once")
        if ":" in text and _RANGE.match(text):
            sweeps[key] = _parse_range(where, text)
            continue
        if not text.strip() or (":" in text and re.match(r"^[\s\d:+-]*$", text)):
            raise ValueError(f"{where}: got {text!r}; expected {_SWEEP_EXPECTED}")
        values = []
        for part in text.split(","):
            try:
                parsed = parse_overrides([f"{key}={part}"])[key] if part.strip() else None
            except ValueError as err:
                raise ValueError(str(err).replace("-p ", "--sweep ", 1)) from None
            if part.strip() == "" or isinstance(parsed, list | dict):
                raise ValueError(
                    f"{where}: got {text!r}; expected {_SWEEP_EXPECTED}, each value a number, "
                    "true/false or text"
                )
            values.append(parsed)
        _check_distinct(where, text, values)
        sweeps[key] = values
    return sweeps


def _check_distinct(where: str, text: Any, values: Sequence[Any]) -> None:
    """Refuse a sweep that names one value twice (``1,01`` and ``1,1.0`` are both 1 twice)."""
    seen: dict[tuple[bool, Any], Any] = {}
    for value in values:
        key = (isinstance(value, bool), value)
        if key in seen:
            raise ValueError(
                f"{where}: got {text!r}, which gives the value {value!r} twice; expected "
                "distinct values (each would run the same notebook again and write a duplicate "
                "sweep row)"
            )
        seen[key] = value


def _value_name(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def expand_sweeps(runs: Sequence[Run], sweeps: Mapping[str, Sequence[Any]]) -> list[Run]:
    """Each run with a sweep (its profile's, with ``sweeps`` over it) as one run per value.

    ``sweeps`` (from ``--sweep``) applies to the runs whose notebook declares its keys; a run
    whose notebook declares none of them keeps only its profile sweep. The values are checked
    against the notebook's parameter types (as ``-p`` values are).

    Raises
    ------
    ValueError
        On a key that no run declares, a value of the wrong type, a key the driver sets, or a
        value that cannot name a file.
    """
    from itertools import product

    clash = [k for k in RESERVED if k in sweeps]
    if clash:
        raise ValueError(f"--sweep: {clash} are set by the driver; they cannot be swept")
    declared = {r.notebook: notebook_parameters(r.notebook) for r in runs}
    unknown = sorted(set(sweeps) - set().union(*(set(d) for d in declared.values())))
    if unknown:
        raise ValueError(f"--sweep: no selected notebook has the parameter(s) {unknown}")
    out: list[Run] = []
    names: set[str] = set()
    for run in runs:
        params = declared[run.notebook]
        spec = {**run.sweep, **{k: list(v) for k, v in sweeps.items() if k in params}}
        if not spec:
            out.append(run)
            continue
        for key, values in spec.items():
            option = "--sweep" if key in sweeps else f"run {run.name}: sweep"
            if key not in params:
                raise ValueError(f"{option} {key}: {run.notebook.name} has no parameter {key!r}")
            for value in values:
                check_override(key, value, run.notebook, params[key], option=option)
        for point in product(*spec.values()):
            values = dict(zip(spec, point, strict=True))
            name = "__".join([run.name, *(f"{k}={_value_name(v)}" for k, v in values.items())])
            if not _SWEPT_NAME.match(name) or any(isinstance(v, list | dict) for v in point):
                raise ValueError(
                    f"--sweep: the values {values} give the run name {name!r}; expected scalar "
                    "values of letters, digits, '_', '-', '.' (they name files)"
                )
            if name in names:
                raise ValueError(
                    f"--sweep: the values {values} give the run name {name!r} a second time; "
                    "expected values that name distinct runs"
                )
            names.add(name)
            out.append(
                Run(
                    name,
                    run.notebook,
                    run.parameters,
                    run.cell_timeout,
                    run.after,
                    values,
                    run.name,
                )
            )
    return out


_SWEPT_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.=-]*$")


def notebook_parameters(notebook: Path) -> dict[str, dict[str, Any]]:
    """A notebook's ``parameters`` cell as papermill inspects it: name -> type, default, help."""
    import papermill

    return dict(papermill.inspect_notebook(str(notebook)))


def declared_parameters(notebook: Path) -> set[str]:
    """The names in a notebook's ``parameters`` cell."""
    return set(notebook_parameters(notebook))


_TYPES: dict[str, tuple[tuple[type, ...], str]] = {
    "bool": ((bool,), "true or false"),
    "int": ((int,), "an integer"),
    "float": ((int, float), "a number"),
    "str": ((str,), "text"),
    "list": ((list,), "a list such as [a, b]"),
    "dict": ((dict,), "a mapping such as {a: 1}"),
}


def _parameter_type(info: Mapping[str, Any]) -> str | None:
    """The type a parameter expects: its annotation, else its default's; None for any."""
    annotated = str(info.get("inferred_type_name") or "None")
    # Optional[int]: int (check_override lets None through); list[str]: list
    annotated = re.sub(r"^Optional\[(.*)\]$", r"\1", annotated).split("[", 1)[0]
    if annotated in _TYPES:
        return annotated
    if annotated != "None":
        return None  # an annotation we do not judge (unions, ...)
    try:
        default = ast.literal_eval(str(info.get("default")))
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return None  # an expression, not a literal
    for name, kind in (("bool", bool), ("int", int), ("float", float), ("str", str)):
        if type(default) is kind:
            return name
    if isinstance(default, list | tuple):
        return "list"
    if isinstance(default, dict):
        return "dict"
    return None  # None or another literal: any value


def check_override(
    name: str, value: Any, notebook: Path, info: Mapping[str, Any], option: str = "-p"
) -> Any:
    """``value`` if it fits the type of parameter ``name`` of ``notebook``, else a ValueError.

    The type is the parameter's annotation, or that of its default (a default of None accepts
    anything); an integer fits a float parameter, a boolean fits only a boolean one. ``option``
    names the command-line option in the message (``-p`` or ``--sweep``).
    """
    kind = _parameter_type(info)
    optional = str(info.get("inferred_type_name")).startswith("Optional[")
    if kind is None or (value is None and optional):
        return value
    types, wanted = _TYPES[kind]
    fits = isinstance(value, types) and (kind == "bool" or not isinstance(value, bool))
    if not fits:
        raise ValueError(
            f"{option} {name}: got {value!r}; expected {wanted}, the type of {name} in "
            f"{notebook.name} "
            f"(default {info.get('default')})"
        )
    return value


def select(runs: Sequence[Run], only: Sequence[str] | None) -> list[Run]:
    """The runs named by ``only``, in the profile's order.

    A run's name selects that run alone (``explanation_text`` is not also
    ``explanation_text_socialnav``, a run of the same notebook); a notebook's name with
    ``.ipynb``, or without it when no run has that name, selects every run of that notebook.
    """
    if not only:
        return list(runs)
    run_names = {r.name for r in runs}
    by_name = {o for o in only if not o.endswith(".ipynb") and o in run_names}
    by_notebook = {o.removesuffix(".ipynb") for o in only} - by_name
    chosen = [r for r in runs if r.name in by_name or r.notebook.stem in by_notebook]
    unknown = sorted(by_notebook - {r.notebook.stem for r in chosen})
    if unknown:
        names = sorted(run_names | {r.notebook.stem for r in runs})
        raise ValueError(f"--only: got {unknown}; expected among {names}")
    return chosen


def run_parameters(
    run: Run,
    output_dir: Path,
    profile: str,
    overrides: Mapping[str, Any],
    declared: set[str],
    staging: Path,
) -> dict[str, Any]:
    """The parameters papermill gives a run: its own, the overrides it declares, its sweep
    values, and those the driver sets (``output_dir`` is the staging folder)."""
    params = dict(run.parameters)
    params.update({k: v for k, v in overrides.items() if k in declared})
    params.update(run.sweep)
    params.update(output_dir=str(staging), run_name=run.name, profile=profile)
    if "cache_dir" in declared:
        params["cache_dir"] = str(output_dir / CACHE)
    if "sweeps_dir" in declared:
        params["sweeps_dir"] = str(output_dir / SWEEPS)
    return params


def execute(
    run: Run,
    output_dir: Path,
    profile: str,
    overrides: Mapping[str, Any],
    declared: set[str] | None = None,
) -> Outcome:
    """Execute one run with papermill in a staging folder and report what happened.

    On success the staged outputs replace the run's previous ones; on failure the previous ones
    move to ``attic/<run>/`` and the executed copy becomes ``<run>.failed.ipynb``.
    """
    declared = declared_parameters(run.notebook) if declared is None else declared
    staging = output_dir / STAGING / run.name
    params = run_parameters(run, output_dir, profile, overrides, declared, staging)
    try:
        ok, seconds, error = stage(run, staging, params)
        return settle(run, output_dir, staging, ok, seconds, error)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


# ---------------------------------------------------------------- the summary


def _entry(outcome: Outcome) -> dict[str, Any]:
    entry = {
        "run": outcome.run.name,
        "notebook": outcome.run.notebook.name,
        "ok": outcome.ok,
        "seconds": round(outcome.seconds, 2),
        "output": outcome.output.name,
        "error": outcome.error,
    }
    if outcome.cache is not None:
        entry["cache"] = outcome.cache
    return entry


def is_run_name(name: Any) -> bool:
    """Whether ``name`` can be a run's name (a profile's, or one of a sweep): a plain file name.

    Examples
    --------
    >>> is_run_name("maze_strategies__seed=3"), is_run_name("../../evil"), is_run_name("a/b")
    (True, False, False)
    """
    return isinstance(name, str) and bool(_SWEPT_NAME.match(name)) and len(name) <= 200


def read_summary(output_dir: Path, refused: list[Any] | None = None) -> list[dict[str, Any]]:
    """The entries of ``run_summary.json`` (none when it is missing or unreadable).

    An entry whose ``run`` is not a run name (:func:`is_run_name`: e.g. ``../../evil``, which
    would name files outside the folder) is left out, and its ``run`` appended to ``refused``.
    """
    path = output_dir / SUMMARY
    try:
        entries = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(entries, list):
        return []
    kept = []
    for entry in entries:
        if isinstance(entry, dict) and is_run_name(entry.get("run")):
            kept.append(entry)
        elif refused is not None:
            refused.append(entry.get("run") if isinstance(entry, dict) else entry)
    return kept


def write_summary(output_dir: Path, runs: Sequence[Run], outcomes: Sequence[Outcome]) -> Path:
    """Update ``run_summary.json`` atomically: the entries of ``outcomes`` replace those runs'.

    Entries of the profile's other runs are kept; entries of runs no longer in the profile are
    dropped. Entries follow the profile's order, a sweep's runs (``<run>__key=value``) after their
    run's place, in the order of ``runs`` when they are among them.
    """
    from stratexplain._io import atomic_write_text

    by_run = {e["run"]: e for e in read_summary(output_dir)}
    by_run.update({o.run.name: _entry(o) for o in outcomes})
    rank = {}
    for r in runs:
        rank.setdefault(r.entry, len(rank))
        rank.setdefault(r.name, len(rank))

    def place(name: str) -> tuple[int, int]:
        return (rank[name], 0) if name in rank else (rank[name.split("__")[0]], 1)

    kept = [n for n in by_run if n in rank or n.split("__")[0] in rank]
    entries = [by_run[n] for n in sorted(kept, key=place)]
    return atomic_write_text(output_dir / SUMMARY, json.dumps(entries, indent=2) + "\n")


def write_sweep_table(output_dir: Path, entry: str, outcomes: Sequence[Outcome]) -> Path:
    """Write ``sweeps/<entry>.csv`` atomically: one row per run of the sweep.

    Columns: ``run``, the swept keys, ``ok``, ``run_seconds`` (the driver's), then every scalar
    of the run's metrics (nested keys joined with '.', list items by index) that is not one of
    those. A failed run's metrics are empty.
    """
    import pandas as pd

    from stratexplain._io import atomic_path
    from stratexplain.robustness import flatten_metrics

    rows = []
    for o in outcomes:
        row = {"run": o.run.name, **o.run.sweep, "ok": o.ok, "run_seconds": round(o.seconds, 2)}
        rows.append(
            {**row, **{k: v for k, v in flatten_metrics(o.metrics).items() if k not in row}}
        )
    with atomic_path(output_dir / SWEEPS / f"{entry}.csv") as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False)
    return output_dir / SWEEPS / f"{entry}.csv"


def run_profile(
    profile: str,
    only: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    output_dir: Path | None = None,
    progress: bool = True,
    sweeps: Mapping[str, Sequence[Any]] | None = None,
    scheduler: str | None = None,
    jobs: int = JOBS,
    wait: bool = False,
) -> list[Outcome]:
    """Execute a profile's runs (or those named by ``only``) and return their outcomes.

    Parameters
    ----------
    profile, only, overrides, output_dir, progress
        The profile, the runs selected, ``-p`` overrides, the output folder, a tqdm bar.
    sweeps : mapping, optional
        ``--sweep`` values (key -> values): each selected run whose notebook declares the key
        becomes one run per value (see the module's docstring).
    scheduler : str, optional
        ``local:N`` or a dask scheduler's address: run the notebooks there. None: in-process.
    jobs : int
        In-process, how many notebooks run at once (each in its own kernel), ``after`` respected.
    wait : bool
        When another driver holds the output folder, wait for it instead of refusing.

    Raises
    ------
    ValueError
        Before anything runs: on a bad profile or selection, an override of a parameter the
        driver sets, that no selected notebook declares, or whose value is not of the type of the
        notebook's parameter; on a bad sweep or scheduler; on an output folder that cannot be
        made or written, or that another driver holds (:class:`~analysis.folder_lock.FolderBusy`).
    """
    raw, runs = load_profile(profile)
    expected = check_expected_seconds(profile, raw.get("expected_seconds"), [r.name for r in runs])
    chosen = select(runs, only)
    overrides = dict(overrides or {})
    clash = [k for k in RESERVED if k in overrides]
    if clash:
        raise ValueError(f"-p: {clash} are set by the driver; choose --output-dir instead")
    parameters = {r.notebook: notebook_parameters(r.notebook) for r in chosen}
    if overrides:
        declared = set().union(*(set(p) for p in parameters.values()))
        unknown = sorted(set(overrides) - declared)
        if unknown:
            raise ValueError(f"-p: no selected notebook has the parameter(s) {unknown}")
        for key, value in overrides.items():
            for notebook, params in parameters.items():
                if key in params:
                    check_override(key, value, notebook, params[key])
    sweeps = dict(sweeps or {})
    both = sorted(set(sweeps) & set(overrides))
    if both:
        raise ValueError(f"--sweep {both[0]}: also given with -p; expected one of the two")
    expanded = expand_sweeps(chosen, sweeps)
    if scheduler is not None:
        from analysis.cluster import parse_scheduler

        parse_scheduler(scheduler)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"--jobs: got {jobs!r}; expected an integer >= 1")
    output_dir = prepare_output_dir(output_dir or OUTPUT / profile)
    try:
        with holding(output_dir, wait=wait):
            return _run_all(profile, runs, expanded, parameters, overrides, output_dir,
                            progress, scheduler, jobs, expected)  # fmt: skip
    except OSError as err:  # the lock file: a folder we may not write
        raise ValueError(_unwritable(output_dir, err)) from None


def _unwritable(output_dir: Path, err: OSError) -> str:
    return (
        f"--output-dir: got {str(output_dir)!r}, which cannot be written "
        f"({type(err).__name__}: {err.strerror or err}); expected a folder this user can write"
    )


def prepare_output_dir(output_dir: Path) -> Path:
    """``output_dir`` resolved and made (with its parents).

    Raises
    ------
    ValueError
        One line when it names a file, or cannot be made or written.
    """
    output_dir = Path(output_dir).expanduser().resolve()
    if output_dir.exists() and not output_dir.is_dir():
        raise ValueError(
            f"--output-dir: got {str(output_dir)!r}, which is a file; expected a folder "
            "(existing or to be made)"
        )
    try:
        output_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(_unwritable(output_dir, err)) from None
    return output_dir


def _run_all(
    profile: str,
    runs: Sequence[Run],
    expanded: Sequence[Run],
    parameters: Mapping[Path, Mapping[str, Any]],
    overrides: Mapping[str, Any],
    output_dir: Path,
    progress: bool,
    scheduler: str | None,
    jobs: int,
    expected: Mapping[str, float] | None = None,
) -> list[Outcome]:
    """Run ``expanded`` (the lock held), writing the summary and sweep tables as runs finish.

    Runs start longest chain first (:mod:`analysis.scheduling`): by the durations of the run log
    already in ``output_dir``, else ``expected`` (the profile's ``expected_seconds``).
    """
    from tqdm.auto import tqdm

    ordered = list(runs) + [r for r in expanded if r.base]
    size = {r.entry: sum(x.entry == r.entry for x in expanded) for r in expanded}
    by_entry: dict[str, list[Outcome]] = {}
    outcomes: list[Outcome] = []
    first = start_order(expanded, expected_seconds(expanded, read_summary(output_dir), expected))

    def done(outcome: Outcome) -> None:
        outcomes.append(outcome)
        bar.update(1)
        bar.set_postfix_str(outcome.run.name)
        write_summary(output_dir, ordered, outcomes)
        group = by_entry.setdefault(outcome.run.entry, [])
        group.append(outcome)
        if outcome.run.base and len(group) == size[outcome.run.entry]:
            order = [r.name for r in expanded]
            group.sort(key=lambda o: order.index(o.run.name))
            write_sweep_table(output_dir, outcome.run.entry, group)

    def one(run: Run) -> Outcome:
        return execute(run, output_dir, profile, overrides, set(parameters[run.notebook]))

    def params(run: Run, staging: Path) -> dict[str, Any]:
        declared = set(parameters[run.notebook])
        return run_parameters(run, output_dir, profile, overrides, declared, staging)

    with contextlib.ExitStack() as stack:
        client = None
        if scheduler is not None:  # connected before the progress bar: a refusal is one line
            from analysis.cluster import connect, run_on_cluster

            client = stack.enter_context(connect(scheduler))
        bar = tqdm(total=len(expanded), desc=f"profile {profile}", unit="notebook",
                   disable=not progress)  # fmt: skip
        try:
            if client is not None:
                run_on_cluster(client, first, output_dir, params, done)
            elif jobs == 1:
                for run in expanded:
                    bar.set_postfix_str(run.name)
                    done(one(run))
            else:
                run_in_threads(first, jobs, one, done)
        finally:
            bar.close()
            # the lock is held: whatever is staged here is this driver's (or a dead one's)
            shutil.rmtree(output_dir / STAGING, ignore_errors=True)
    order = [r.name for r in expanded]
    return sorted(outcomes, key=lambda o: order.index(o.run.name))


def run_in_threads(
    runs: Sequence[Run],
    jobs: int,
    one: Callable[[Run], Outcome],
    done: Callable[[Outcome], None],
) -> None:
    """Run ``one(run)`` for every run, ``jobs`` at a time, each once its ``after`` runs are done.

    A free slot takes the first ready run in the order of ``runs`` (the driver passes them longest
    chain first, :func:`analysis.scheduling.start_order`); a run's dependants are ready as soon as
    it finishes. ``done`` is called in this thread, as each finishes. The threads are daemons: on
    Ctrl-C (or a run's error) this function waits up to :data:`STOP_GRACE_SECONDS` for the runs
    still going to end, so that none writes into the staging folder after the driver removed it,
    then raises; the notebooks' kernels end with this process.
    """
    import queue

    from analysis.staging import Ordering

    order = Ordering(runs)
    results: queue.Queue[tuple[Run, Outcome | None, BaseException | None]] = queue.Queue()
    threads: list[threading.Thread] = []
    running = 0

    def work(run: Run) -> None:
        try:
            results.put((run, one(run), None))
        except BaseException as err:  # handed to the main thread
            results.put((run, None, err))

    def start_ready() -> None:
        nonlocal running
        for run in order.ready(limit=jobs - running):
            thread = threading.Thread(target=work, args=(run,), name=f"run {run.name}", daemon=True)
            thread.start()
            threads.append(thread)
            running += 1

    try:
        start_ready()
        while running:
            run, outcome, err = results.get()
            running -= 1
            if err is not None:
                raise err
            done(outcome)
            order.finished(run)
            start_ready()
    except BaseException:
        deadline = time.monotonic() + STOP_GRACE_SECONDS
        for thread in threads:
            thread.join(timeout=max(0.0, deadline - time.monotonic()))
        raise


def _cache_words(cache: Any) -> str:
    if cache is None:
        return ""
    if not isinstance(cache, Mapping):
        return f"cache: {cache}"
    hits = [str(k) for k, v in cache.items() if v == "hit"]
    misses = [str(k) for k, v in cache.items() if v != "hit"]
    words = []
    if hits:
        words.append(f"read cache: {', '.join(hits)}")
    if misses:
        words.append(f"cache miss: {', '.join(misses)}")
    return "; ".join(words)


def _print_summary(outcomes: Sequence[Outcome], output_dir: Path) -> None:
    width = max(len(o.run.name) for o in outcomes)
    print(f"\nOutputs under {output_dir}:")
    for o in outcomes:
        status = "ok    " if o.ok else "FAILED"
        cache = _cache_words(o.cache)
        line = f"  {status} {o.run.name:<{width}}  {o.seconds:7.1f} s  {o.output.name}"
        print(f"{line}  {cache}" if cache else line)
        if not o.ok:
            print(f"         {o.error}")
            if (output_dir / ATTIC / o.run.name).is_dir():
                print(f"         its earlier outputs: {ATTIC}/{o.run.name}/")
    print("  figures/, tables/, media/, metrics/ hold what the notebooks wrote")


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit status (0 ok, 1 a run failed, 2 a bad request, 130
    interrupted)."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="paper", help=f"one of {available_profiles()}")
    parser.add_argument(
        "--only",
        action="append",
        metavar="NAME",
        help="run only the run NAME, or every run of notebook NAME.ipynb (repeatable)",
    )
    parser.add_argument(
        "-p",
        "--parameter",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a parameter of every selected notebook that declares it",
    )
    parser.add_argument(
        "--sweep",
        action="append",
        default=[],
        metavar="KEY=VALUES",
        help="one run per value: key=start:stop or key=a,b,c (repeatable: their product)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the notebooks on a dask.distributed scheduler; local:N starts N workers here",
    )
    parser.add_argument("--output-dir", type=Path, help="default: analysis/output/<profile>")
    parser.add_argument(
        "--jobs",
        type=int,
        default=JOBS,
        metavar="N",
        help=f"in-process, run up to N independent notebooks at once (default {JOBS})",
    )
    parser.add_argument(
        "--wait",
        action="store_true",
        help="when another driver uses the output folder, wait for it instead of exiting",
    )
    parser.add_argument("--list", action="store_true", help="list the profile's runs and exit")
    args = parser.parse_args(argv)
    try:
        if args.list:
            _, runs = load_profile(args.profile)
            for r in runs:
                extra = "".join(
                    f" {word} {value}" for word, value in (("after", list(r.after)),
                                                          ("sweep", dict(r.sweep))) if value
                )  # fmt: skip
                print(f"{r.name}: notebooks/{r.notebook.name} {dict(r.parameters)}{extra}")
            return 0
        overrides = parse_overrides(args.parameter)
        sweeps = parse_sweeps(args.sweep)
        if args.scheduler is not None:
            from analysis.cluster import parse_scheduler

            parse_scheduler(args.scheduler)
        output_dir = (args.output_dir or OUTPUT / args.profile).expanduser().resolve()
        outcomes = run_profile(
            args.profile, args.only, overrides, output_dir, sweeps=sweeps,
            scheduler=args.scheduler, jobs=args.jobs, wait=args.wait,
        )  # fmt: skip
    except ValueError as err:
        print(f"{PROG}: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"{PROG}: interrupted; the runs that finished before are installed and in "
            f"{SUMMARY}, the one(s) running were not (their earlier outputs stand)",
            file=sys.stderr,
        )
        return INTERRUPTED
    _print_summary(outcomes, output_dir)
    failures = [o.run.name for o in outcomes if not o.ok]
    if failures:
        print(
            f"\n{len(failures)} of {len(outcomes)} notebook(s) failed: {', '.join(failures)}",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
