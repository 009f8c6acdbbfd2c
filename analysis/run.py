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

Each run gets ``output_dir`` (the profile's output folder), ``run_name`` and ``profile`` on top of
its parameters, and writes its executed copy to ``<output_dir>/<run_name>.ipynb``. A failed run's
copy goes to ``<run_name>.failed.ipynb``; the other runs go on, and the command exits non-zero
naming every failure.
"""

from __future__ import annotations

import argparse
import json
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
RESERVED = ("output_dir", "run_name", "profile")
CELL_TIMEOUT = 1800.0
"""Seconds one notebook cell may run before the run fails (a run's ``cell_timeout`` overrides it)."""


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


def available_profiles() -> list[str]:
    """Names of the profiles under ``analysis/profiles/``."""
    return sorted(p.stem for p in PROFILES.glob("*.yaml"))


def load_profile(name: str) -> tuple[dict[str, Any], list[Run]]:
    """Read and check a profile; returns its raw content and its runs."""
    path = PROFILES / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"profile: got {name!r}; expected one of {available_profiles()}")
    raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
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
        run_name = entry.get("name", notebook.stem)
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


def parse_overrides(pairs: Iterable[str]) -> dict[str, Any]:
    """Parse ``key=value`` overrides; values are read as YAML (numbers, lists, true/false)."""
    overrides = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"-p: got {pair!r}; expected key=value")
        overrides[key.strip()] = yaml.safe_load(value)
    return overrides


def declared_parameters(notebook: Path) -> set[str]:
    """The names in a notebook's ``parameters`` cell."""
    import papermill

    return set(papermill.inspect_notebook(str(notebook)))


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


def execute(run: Run, output_dir: Path, profile: str, overrides: Mapping[str, Any]) -> Outcome:
    """Execute one run with papermill and report what happened."""
    import papermill

    declared = declared_parameters(run.notebook)
    params = {k: v for k, v in run.parameters.items()}
    params.update({k: v for k, v in overrides.items() if k in declared})
    params.update(output_dir=str(output_dir), run_name=run.name, profile=profile)
    final = output_dir / f"{run.name}.ipynb"
    failed = output_dir / f"{run.name}.failed.ipynb"
    partial = output_dir / f".{run.name}.partial.ipynb"
    start = time.perf_counter()
    try:
        papermill.execute_notebook(
            str(run.notebook),
            str(partial),
            parameters=params,
            kernel_name=KERNEL,
            cwd=str(REPO),
            progress_bar=False,
            log_output=False,
            execution_timeout=run.cell_timeout,
        )
    except Exception as err:  # papermill's execution error, or a kernel that died
        seconds = time.perf_counter() - start
        if partial.exists():
            partial.replace(failed)
        message = _short_error(err)
        return Outcome(run, False, seconds, failed, error=message)
    seconds = time.perf_counter() - start
    partial.replace(final)
    failed.unlink(missing_ok=True)
    metrics_path = output_dir / "metrics" / f"{run.name}.json"
    metrics = json.loads(metrics_path.read_text()) if metrics_path.is_file() else {}
    return Outcome(run, True, seconds, final, metrics=metrics)


def _short_error(err: Exception) -> str:
    ename = getattr(err, "ename", type(err).__name__)
    evalue = getattr(err, "evalue", str(err))
    return f"{ename}: {evalue}".strip().splitlines()[0][:500]


def run_profile(
    profile: str,
    only: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    output_dir: Path | None = None,
    progress: bool = True,
) -> list[Outcome]:
    """Execute a profile's runs (or those named by ``only``) and return their outcomes."""
    from tqdm.auto import tqdm

    _, runs = load_profile(profile)
    chosen = select(runs, only)
    overrides = dict(overrides or {})
    clash = [k for k in RESERVED if k in overrides]
    if clash:
        raise ValueError(f"-p: {clash} are set by the driver; choose --output-dir instead")
    if overrides:
        declared = set().union(*(declared_parameters(r.notebook) for r in chosen))
        unknown = sorted(set(overrides) - declared)
        if unknown:
            raise ValueError(f"-p: no selected notebook has the parameter(s) {unknown}")
    output_dir = (output_dir or OUTPUT / profile).resolve()
    output_dir.mkdir(parents=True, exist_ok=True)
    outcomes = []
    bar = tqdm(chosen, desc=f"profile {profile}", unit="notebook", disable=not progress)
    for run in bar:
        bar.set_postfix_str(run.name)
        outcomes.append(execute(run, output_dir, profile, overrides))
    summary = [
        {"run": o.run.name, "notebook": o.run.notebook.name, "ok": o.ok,
         "seconds": round(o.seconds, 2), "output": o.output.name, "error": o.error}
        for o in outcomes
    ]  # fmt: skip
    (output_dir / "run_summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return outcomes


def _print_summary(outcomes: Sequence[Outcome], output_dir: Path) -> None:
    width = max(len(o.run.name) for o in outcomes)
    print(f"\nOutputs under {output_dir}:")
    for o in outcomes:
        status = "ok    " if o.ok else "FAILED"
        print(f"  {status} {o.run.name:<{width}}  {o.seconds:7.1f} s  {o.output.name}")
        if not o.ok:
            print(f"         {o.error}")
    print("  figures/, tables/, media/, metrics/ hold what the notebooks wrote")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m analysis.run", description=__doc__.splitlines()[0]
    )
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
        parser.error(str(err))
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
