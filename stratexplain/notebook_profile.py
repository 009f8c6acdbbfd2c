"""A notebook's run of a named profile, loaded when the notebook runs outside the batch driver.

Paper: none (running the notebooks).
Guide: docs/jupyterlab.md.
"""

from __future__ import annotations

import ast
from collections.abc import MutableMapping
from pathlib import Path
from typing import Any

import yaml

__all__ = ["find_profiles", "find_sweeps", "injected_names", "profile_run", "use_profile"]

INTERACTIVE = "interactive"
"""The profile of a notebook opened by hand: its defaults, nothing loaded."""
PROFILES = Path("analysis") / "profiles"


def find_profiles(start: str | Path | None = None) -> Path:
    """The folder of the profiles: ``analysis/profiles`` in ``start`` (default: the working
    directory) or the nearest folder above it that has one; else the one of the checkout this
    package is installed from (``make venv`` installs it editable), so that a notebook copied out
    of the repository still finds its profiles.

    Raises
    ------
    ValueError
        When no such folder is found.
    """
    here = Path(start or Path.cwd()).resolve()
    checkout = Path(__file__).resolve().parents[1]
    for folder in (here, *here.parents, checkout):
        if (folder / PROFILES).is_dir():
            return folder / PROFILES
    raise ValueError(
        f"start: no {PROFILES.as_posix()} folder in {str(here)!r} or above it; expected to run "
        "inside the repository (or pass profiles_dir)"
    )


def profile_run(
    profile: str,
    notebook: str,
    namespace: MutableMapping[str, Any] | None = None,
    profiles_dir: str | Path | None = None,
) -> tuple[str, dict[str, Any]]:
    """The name and parameters of the run of ``notebook`` in ``profile``.

    The run named by ``namespace["run_name"]`` when there is one; else the first run of the
    notebook whose text parameters (``task``, ``layout``, ...) agree with ``namespace``; else the
    notebook's first run. Parameters are the profile's ``defaults`` under the run's own.

    Raises
    ------
    ValueError
        On an unknown profile, or a profile without a run of ``notebook``.
    """
    folder = Path(profiles_dir) if profiles_dir is not None else find_profiles()
    path = folder / f"{profile}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.yaml"))
        raise ValueError(f"profile: got {profile!r}; expected {INTERACTIVE!r} or one of {known}")
    raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    defaults = raw.get("defaults") or {}
    runs = [r for r in raw.get("runs") or [] if r.get("notebook") == notebook]
    if not runs:
        raise ValueError(
            f"notebook: got {notebook!r}; profile {profile!r} has no run of it (its runs: "
            f"{sorted({r.get('notebook') for r in raw.get('runs') or []})})"
        )
    namespace = namespace or {}

    def agrees(run: dict[str, Any]) -> bool:
        params = run.get("parameters") or {}
        return all(namespace.get(k, v) == v for k, v in params.items() if isinstance(v, str))

    named = [r for r in runs if r.get("name") == namespace.get("run_name")]
    run = (named or [r for r in runs if agrees(r)] or runs)[0]
    name = run.get("name", Path(notebook).stem)
    return name, {**defaults, **(run.get("parameters") or {})}


def injected_names(namespace: MutableMapping[str, Any]) -> set[str]:
    """The parameters papermill injected into this kernel (none outside papermill).

    Papermill runs its parameters as a cell of plain assignments under a ``# Parameters`` line;
    the kernel's input history (IPython's ``In``) holds it. The notebooks' own parameters cells
    annotate their assignments, so they do not count.
    """
    names: set[str] = set()
    for source in namespace.get("In") or []:
        if not isinstance(source, str) or not source.startswith("# Parameters\n"):
            continue
        try:
            body = ast.parse(source).body
        except SyntaxError:
            continue
        plain = [
            s for s in body if isinstance(s, ast.Assign) and len(s.targets) == 1
            and isinstance(s.targets[0], ast.Name)
        ]  # fmt: skip
        if body and len(plain) == len(body):
            names.update(s.targets[0].id for s in plain)
    return names


def use_profile(
    namespace: MutableMapping[str, Any],
    notebook: str,
    profiles_dir: str | Path | None = None,
    verbose: bool = True,
) -> dict[str, Any]:
    """Load the profile named by ``namespace["profile"]`` for this notebook's run.

    Call it in the cell after the parameters cell: ``use_profile(globals(), "landmarks.ipynb")``.
    With ``profile = "interactive"`` (the default) it changes nothing. Otherwise each parameter of
    the profile's run (see :func:`profile_run`) that the parameters cell declares and papermill
    did not inject replaces the default; the names the batch driver sets (``output_dir``,
    ``run_name``, ``profile``, ``cache_dir``, ``sweeps_dir``) are left as they are.

    Parameters
    ----------
    namespace : mutable mapping
        The notebook's globals.
    notebook : str
        The notebook's file name, e.g. ``"landmarks.ipynb"``.
    profiles_dir : path-like, optional
        Default: :func:`find_profiles` from the working directory.
    verbose : bool
        Print one line naming the run and the values loaded (when it loaded any).

    Returns
    -------
    dict
        The values it set.

    Raises
    ------
    ValueError
        On an unknown profile or a profile without a run of ``notebook``.

    Examples
    --------
    >>> use_profile({"profile": "interactive", "fps": 4.0}, "landmarks.ipynb")
    {}
    """
    profile = namespace.get("profile", INTERACTIVE)
    if not isinstance(profile, str):
        raise TypeError(f"profile: got {type(profile).__name__}; expected a profile's name (str)")
    if profile == INTERACTIVE:
        return {}
    name, params = profile_run(profile, notebook, namespace, profiles_dir)
    kept = injected_names(namespace) | {
        "output_dir", "run_name", "profile", "cache_dir", "sweeps_dir",
    }  # fmt: skip
    values = {k: v for k, v in params.items() if k in namespace and k not in kept}
    namespace.update(values)
    if verbose and values:
        shown = ", ".join(f"{k}={v!r}" for k, v in values.items()) or "nothing to change"
        print(f"profile {profile!r}, run {name!r}: {shown}")
    return values


def _declared(repo: Path, profile: Path, names: list[str]) -> set[str]:
    """The parameters the notebooks of a profile's runs ``names`` declare."""
    import json
    import re

    if not profile.is_file():
        return set()
    runs = (yaml.safe_load(profile.read_text(encoding="utf-8")) or {}).get("runs") or []
    declared: set[str] = set()
    for run in runs:
        path = repo / "notebooks" / str(run.get("notebook", ""))
        if run.get("name") not in names or not path.is_file():
            continue
        for cell in json.loads(path.read_text(encoding="utf-8")).get("cells", []):
            if "parameters" in cell.get("metadata", {}).get("tags", []):
                source = "".join(cell["source"])
                declared.update(re.findall(r"^([A-Za-z_]\w*)\s*(?::[^=]+)?=", source, re.M))
    return declared


SMALL_SWEEP = {"n_demonstrations": 40, "n_trajectories": 40, "n_games": 12, "k_max": 6}
"""The sizes of the small seed sweeps that :func:`find_sweeps` makes (the smoke profile's)."""


def find_sweeps(
    names: list[str],
    folder: str | Path,
    fallbacks: list[str | Path] = (),
    make_seeds: int = 3,
    profiles_dir: str | Path | None = None,
) -> Path:
    """The folder holding the sweep tables ``<name>.csv`` of ``names``: found, or made small.

    ``folder`` first, then each of ``fallbacks`` (e.g. the ``beyond`` profile's ``sweeps/``). When
    none holds them all, the batch driver runs the ``beyond`` profile's runs ``names`` over seeds
    ``0 .. make_seeds - 1`` at the smoke profile's sizes (:data:`SMALL_SWEEP`) into the folder
    above ``folder``, and prints what it does; that takes minutes.

    Raises
    ------
    ValueError
        When the tables are nowhere and the driver could not make them.
    """
    import subprocess
    import sys

    def complete(path: Path) -> bool:
        return all((path / f"{n}.csv").is_file() for n in names)

    folder = Path(folder)
    for candidate in (folder, *map(Path, fallbacks)):
        if complete(candidate):
            if candidate != folder:
                print(f"sweep tables from {candidate.as_posix()}")
            return candidate
    profiles = Path(profiles_dir) if profiles_dir is not None else find_profiles()
    repo = profiles.parent.parent
    command = [sys.executable, "-m", "analysis.run", "--profile", "beyond",
               "--output-dir", str(folder.parent.resolve()), "--sweep", f"seed=0:{make_seeds}"]  # fmt: skip
    for name in names:
        command += ["--only", name]
    declared = _declared(repo, profiles / "beyond.yaml", names)
    for key, value in SMALL_SWEEP.items():
        if key in declared:  # the driver refuses a -p that no selected notebook declares
            command += ["-p", f"{key}={value}"]
    print(
        f"No sweep tables for {names} (make beyond writes them); making small ones: seeds "
        f"0-{make_seeds - 1} at the smoke profile's sizes, {len(names) * make_seeds} runs"
    )
    done = subprocess.run(command, cwd=repo, capture_output=True, text=True)
    if done.returncode != 0 or not complete(folder):
        last = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
        raise ValueError(
            f"names: the sweeps {names} could not be made (driver exit {done.returncode}: "
            f"{last[0]}); expected their tables in {folder.as_posix()}"
        )
    return folder
