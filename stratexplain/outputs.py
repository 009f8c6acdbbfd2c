"""Where a notebook's results go: figures, tables and a JSON of its key metrics.

Paper: none (where results go).
Guide: docs/outputs.md.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._io import atomic_path, atomic_write_text

__all__ = ["Outputs", "read_metrics"]

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_RUN_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.=-]*$")
"""A run name may also hold '=': a sweep's runs are named ``<run>__seed=3``."""


def _check_name(kind: str, name: str, pattern: re.Pattern[str] = _NAME) -> str:
    if not isinstance(name, str) or not pattern.match(name):
        allowed = "'_', '-', '.', '='" if pattern is _RUN_NAME else "'_', '-', '.'"
        raise ValueError(
            f"{kind}: got {name!r}; expected a file-name-safe name (letters, digits, {allowed})"
        )
    return name


def _to_json(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _to_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_to_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return _to_json(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, pd.DataFrame):
        return _to_json(value.to_dict(orient="records"))
    if isinstance(value, pd.Series):
        return _to_json(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, str | int | float | bool) or value is None:
        return value
    raise TypeError(f"metrics: got a value of type {type(value).__name__}; expected JSON data")


class Outputs:
    """Writes one notebook run's figures, tables, media and metrics under ``output_dir``.

    Parameters
    ----------
    output_dir : path-like
        The profile's output folder (created when missing).
    run_name : str
        The run's name; prefixes every file it writes.

    Examples
    --------
    >>> import tempfile
    >>> out = Outputs(tempfile.mkdtemp(), "demo")
    >>> path = out.metrics({"k": 3, "silhouette": [0.5, 0.7]})
    >>> read_metrics(path.parent.parent, "demo")["k"]
    3
    """

    def __init__(self, output_dir: str | os.PathLike, run_name: str) -> None:
        self.root = Path(output_dir)
        self.run_name = _check_name("run_name", run_name, _RUN_NAME)
        self._metrics: dict[str, Any] = {}

    def path(self, kind: str, name: str, suffix: str) -> Path:
        """The path of an output file: ``<root>/<kind>/<run_name>__<name><suffix>``."""
        return self.root / kind / f"{self.run_name}__{_check_name('name', name)}{suffix}"

    def figure(self, fig: Any, name: str, formats: tuple[str, ...] = ("png", "pdf")) -> Path:
        """Save a matplotlib figure in each format; returns the PNG (first format) path."""
        paths = []
        for fmt in formats:
            target = self.path("figures", name, f".{fmt}")
            with atomic_path(target) as tmp:
                fig.savefig(tmp, format=fmt, bbox_inches="tight")
            paths.append(target)
        return paths[0]

    def table(
        self, frame: pd.DataFrame, name: str, markdown: bool = True, index: bool = False
    ) -> Path:
        """Save a table as CSV (and Markdown); returns the CSV path."""
        target = self.path("tables", name, ".csv")
        with atomic_path(target) as tmp:
            frame.to_csv(tmp, index=index)
        if markdown:
            atomic_write_text(
                self.path("tables", name, ".md"), _markdown(frame, index=index) + "\n"
            )
        return target

    def media_path(self, name: str, suffix: str) -> Path:
        """A path under ``media/`` for a video or animation (write it with ``atomic_path``)."""
        target = self.path("media", name, suffix)
        target.parent.mkdir(parents=True, exist_ok=True)
        return target

    def metrics(self, values: Mapping[str, Any]) -> Path:
        """Add ``values`` to the run's metrics and rewrite ``metrics/<run_name>.json``."""
        self._metrics.update(_to_json(dict(values)))
        target = self.root / "metrics" / f"{self.run_name}.json"
        atomic_write_text(target, json.dumps(self._metrics, indent=2, sort_keys=True) + "\n")
        return target


def _markdown(frame: pd.DataFrame, index: bool = False) -> str:
    """A GitHub-flavoured Markdown table (no optional dependency on ``tabulate``)."""
    table = frame.reset_index() if index else frame

    def fmt(v: Any) -> str:
        if isinstance(v, float | np.floating):
            return f"{v:.4g}"
        return str(v).replace("|", "\\|").replace("\n", " ")

    header = "| " + " | ".join(str(c) for c in table.columns) + " |"
    rule = "| " + " | ".join("---" for _ in table.columns) + " |"
    body = ["| " + " | ".join(fmt(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join([header, rule, *body])


def read_metrics(output_dir: str | os.PathLike, run_name: str) -> dict[str, Any]:
    """Read the metrics JSON a run wrote under ``output_dir``."""
    path = Path(output_dir) / "metrics" / f"{run_name}.json"
    if not path.is_file():
        raise FileNotFoundError(
            f"run_name: no metrics for {run_name!r} under {output_dir} ({path.name} missing)"
        )
    return json.loads(path.read_text(encoding="utf-8"))
