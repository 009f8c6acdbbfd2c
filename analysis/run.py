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

Each run gets ``output_dir``, ``run_name`` and ``profile`` on top of its parameters, and
``cache_dir`` (``<output folder>/cache``, shared by the runs and kept between them) when its
parameters cell declares it. ``-p key=value`` overrides a parameter (the value read as YAML) of
every selected notebook that declares it; a value of another type than the notebook's default is
refused before anything runs.

Outputs of a profile's output folder (``analysis/output/<profile>`` by default)::

    <run>.ipynb  metrics/<run>.json  figures/<run>__*  tables/<run>__*  media/<run>__*
    <run>.failed.ipynb      the executed copy of a run that failed
    attic/<run>/...         the outputs a run had before it failed (kept, not current)
    cache/                  what notebooks cache between runs (``cache_dir``)
    run_summary.json        one entry per run of the profile, the last outcome of each

A run writes into a staging folder (``.staging/<run>/``); only when it succeeds do its outputs
replace the run's previous ones. When it fails, the run's previous outputs move to
``attic/<run>/`` and ``<run>.failed.ipynb`` and the summary's failed entry alone stand for it;
the other runs go on, and the command exits 1 naming every failure. A bad request (an unknown
profile, run or parameter, a ``-p`` value that is not YAML or of the wrong type) exits 2 with one
line saying what was wrong.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import json
import os
import re
import shutil
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

REPO = Path(__file__).resolve().parent.parent
PROFILES = REPO / "analysis" / "profiles"
NOTEBOOKS = REPO / "notebooks"
OUTPUT = REPO / "analysis" / "output"
KERNEL = "python3"
RESERVED = ("output_dir", "run_name", "profile", "cache_dir")
CELL_TIMEOUT = 1800.0
"""Seconds one notebook cell may run before the run fails (a run's ``cell_timeout`` overrides it)."""
STAGING = ".staging"
ATTIC = "attic"
CACHE = "cache"
SUMMARY = "run_summary.json"
PROG = "python -m analysis.run"

_RUN_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_SCIENTIFIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


@dataclass(frozen=True)
class Run:
    """One notebook execution of a profile."""

    name: str
    notebook: Path
    parameters: Mapping[str, Any]
    cell_timeout: float = 1800.0


@dataclass
class Outcome:
    """What happened to one run."""

    run: Run
    ok: bool
    seconds: float
    output: Path
    error: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)
    cache: Any = None
    """The run's ``metrics["cache"]`` (e.g. ``{"dataset": "hit"}``), None when it wrote none."""


def available_profiles() -> list[str]:
    """Names of the profiles under ``analysis/profiles/``."""
    return sorted(p.stem for p in PROFILES.glob("*.yaml"))


def _check_run_name(profile: str, index: int, name: Any) -> str:
    if (
        not isinstance(name, str)
        or not _RUN_NAME.match(name)
        or "__" in name
        or name.endswith("_")
        or name in (ATTIC, CACHE)
    ):
        raise ValueError(
            f"profile {profile!r}: runs[{index}].name: got {name!r}; expected a file-name-safe "
            "name (letters, digits, '_', '-', '.'; no '__', not ending in '_', not "
            f"{ATTIC!r} or {CACHE!r}), since outputs are named '<run>__<output>'"
        )
    return name


def load_profile(name: str) -> tuple[dict[str, Any], list[Run]]:
    """Read and check a profile; returns its raw content and its runs.

    Raises
    ------
    ValueError
        On an unknown profile, a file that is not YAML, no runs, a run without a notebook or with
        a notebook not under ``notebooks/``, a name used twice or unfit to name files, a parameter
        the driver sets itself, or a ``cell_timeout`` that is not a positive number of seconds.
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
        runs.append(Run(run_name, notebook, params, float(timeout)))
    return raw, runs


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
    if annotated in _TYPES:
        return annotated
    if annotated != "None":
        return None  # an annotation we do not judge (Optional[...], unions, ...)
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


def check_override(name: str, value: Any, notebook: Path, info: Mapping[str, Any]) -> Any:
    """``value`` if it fits the type of parameter ``name`` of ``notebook``, else a ValueError.

    The type is the parameter's annotation, or that of its default (a default of None accepts
    anything); an integer fits a float parameter, a boolean fits only a boolean one.
    """
    kind = _parameter_type(info)
    if kind is None:
        return value
    types, wanted = _TYPES[kind]
    fits = isinstance(value, types) and (kind == "bool" or not isinstance(value, bool))
    if not fits:
        raise ValueError(
            f"-p {name}: got {value!r}; expected {wanted}, the type of {name} in {notebook.name} "
            f"(default {info.get('default')})"
        )
    return value


def select(runs: Sequence[Run], only: Sequence[str] | None) -> list[Run]:
    """The runs named by ``only`` (run names or notebook names, with or without .ipynb)."""
    if not only:
        return list(runs)
    wanted = {o.removesuffix(".ipynb") for o in only}
    chosen = [r for r in runs if r.name in wanted or r.notebook.stem in wanted]
    matched = {r.name for r in chosen} | {r.notebook.stem for r in chosen}
    unknown = sorted(wanted - matched)
    if unknown:
        names = sorted({r.name for r in runs} | {r.notebook.stem for r in runs})
        raise ValueError(f"--only: got {unknown}; expected among {names}")
    return chosen


# ---------------------------------------------------------------- a run's files


def run_files(output_dir: Path, run_name: str) -> list[Path]:
    """The current outputs of a run: its notebook, metrics and ``<kind>/<run>__*`` files.

    ``<run>.failed.ipynb``, the attic, the cache and the staging folder are not among them.
    """
    files = [output_dir / f"{run_name}.ipynb", output_dir / "metrics" / f"{run_name}.json"]
    if output_dir.is_dir():
        for folder in sorted(output_dir.iterdir()):
            if folder.is_dir() and folder.name not in (ATTIC, CACHE, STAGING, "metrics"):
                files.extend(sorted(folder.glob(f"{run_name}__*")))
    return [f for f in files if f.is_file()]


def _move(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    os.replace(src, dst)


def _retire(output_dir: Path, run_name: str) -> Path | None:
    """Move a run's current outputs to ``attic/<run>/`` (replacing an older attic); its path."""
    current = run_files(output_dir, run_name)
    if not current:
        return None
    attic = output_dir / ATTIC / run_name
    shutil.rmtree(attic, ignore_errors=True)
    for path in current:
        _move(path, attic / path.relative_to(output_dir))
    return attic


def _install(staging: Path, output_dir: Path, run_name: str) -> None:
    """Replace a run's outputs by the staged ones (every file under ``staging``)."""
    for path in run_files(output_dir, run_name):
        path.unlink()
    (output_dir / f"{run_name}.failed.ipynb").unlink(missing_ok=True)
    for path in sorted(p for p in staging.rglob("*") if p.is_file()):
        _move(path, output_dir / path.relative_to(staging))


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
    import papermill

    declared = declared_parameters(run.notebook) if declared is None else declared
    staging = output_dir / STAGING / run.name
    shutil.rmtree(staging, ignore_errors=True)
    staging.mkdir(parents=True)
    params = dict(run.parameters)
    params.update({k: v for k, v in overrides.items() if k in declared})
    params.update(output_dir=str(staging), run_name=run.name, profile=profile)
    if "cache_dir" in declared:
        params["cache_dir"] = str(output_dir / CACHE)
    staged = staging / f"{run.name}.ipynb"
    final = output_dir / f"{run.name}.ipynb"
    failed = output_dir / f"{run.name}.failed.ipynb"
    start = time.perf_counter()
    try:
        try:
            papermill.execute_notebook(
                str(run.notebook),
                str(staged),
                parameters=params,
                kernel_name=KERNEL,
                cwd=str(REPO),
                progress_bar=False,
                log_output=False,
                execution_timeout=run.cell_timeout,
            )
        except Exception as err:  # papermill's execution error, or a kernel that died
            seconds = time.perf_counter() - start
            _retire(output_dir, run.name)
            if staged.is_file():
                _point_at(staged, staging, output_dir)
                _move(staged, failed)
            else:
                failed.unlink(missing_ok=True)
            return Outcome(run, False, seconds, failed, error=_short_error(err))
        seconds = time.perf_counter() - start
        _point_at(staged, staging, output_dir)
        _install(staging, output_dir, run.name)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    metrics_path = output_dir / "metrics" / f"{run.name}.json"
    metrics = json.loads(metrics_path.read_text()) if metrics_path.is_file() else {}
    return Outcome(run, True, seconds, final, metrics=metrics, cache=metrics.get("cache"))


def _short_error(err: Exception) -> str:
    ename = getattr(err, "ename", type(err).__name__)
    evalue = getattr(err, "evalue", str(err))
    return f"{ename}: {evalue}".strip().splitlines()[0][:500]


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


def read_summary(output_dir: Path) -> list[dict[str, Any]]:
    """The entries of ``run_summary.json`` (none when it is missing or unreadable)."""
    path = output_dir / SUMMARY
    try:
        entries = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    if not isinstance(entries, list):
        return []
    return [e for e in entries if isinstance(e, dict) and isinstance(e.get("run"), str)]


def write_summary(output_dir: Path, runs: Sequence[Run], outcomes: Sequence[Outcome]) -> Path:
    """Update ``run_summary.json`` atomically: the entries of ``outcomes`` replace those runs'.

    Entries of the profile's other runs are kept; entries of runs no longer in the profile are
    dropped. Entries follow the profile's order.
    """
    from stratexplain._io import atomic_write_text

    by_run = {e["run"]: e for e in read_summary(output_dir)}
    by_run.update({o.run.name: _entry(o) for o in outcomes})
    entries = [by_run[r.name] for r in runs if r.name in by_run]
    return atomic_write_text(output_dir / SUMMARY, json.dumps(entries, indent=2) + "\n")


def run_profile(
    profile: str,
    only: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    output_dir: Path | None = None,
    progress: bool = True,
) -> list[Outcome]:
    """Execute a profile's runs (or those named by ``only``) and return their outcomes.

    Raises
    ------
    ValueError
        Before anything runs: on a bad profile or selection, an override of a parameter the
        driver sets, that no selected notebook declares, or whose value is not of the type of the
        notebook's parameter.
    """
    from tqdm.auto import tqdm

    _, runs = load_profile(profile)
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
    output_dir = (output_dir or OUTPUT / profile).resolve()
    output_dir.mkdir(parents=True, exist_ok=True)
    outcomes = []
    bar = tqdm(chosen, desc=f"profile {profile}", unit="notebook", disable=not progress)
    for run in bar:
        bar.set_postfix_str(run.name)
        outcomes.append(execute(run, output_dir, profile, overrides, set(parameters[run.notebook])))
        write_summary(output_dir, runs, outcomes)
    with contextlib.suppress(OSError):  # other runs' staging folders (interrupted) stay
        (output_dir / STAGING).rmdir()
    return outcomes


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
    """The command line; returns the exit status (0 ok, 1 a run failed, 2 a bad request)."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="paper", help=f"one of {available_profiles()}")
    parser.add_argument(
        "--only",
        action="append",
        metavar="NOTEBOOK",
        help="run only this notebook or run name (repeatable)",
    )
    parser.add_argument(
        "-p",
        "--parameter",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a parameter of every selected notebook that declares it",
    )
    parser.add_argument("--output-dir", type=Path, help="default: analysis/output/<profile>")
    parser.add_argument("--list", action="store_true", help="list the profile's runs and exit")
    args = parser.parse_args(argv)
    try:
        if args.list:
            _, runs = load_profile(args.profile)
            for r in runs:
                print(f"{r.name}: notebooks/{r.notebook.name} {dict(r.parameters)}")
            return 0
        overrides = parse_overrides(args.parameter)
        output_dir = (args.output_dir or OUTPUT / args.profile).resolve()
        outcomes = run_profile(args.profile, args.only, overrides, output_dir)
    except ValueError as err:
        print(f"{PROG}: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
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
