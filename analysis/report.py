"""An HTML report of a profile's outputs: ``python -m analysis.report --profile paper``.

Writes, under the profile's output folder (``analysis/output/<profile>`` or ``--output-dir``)::

    index.html                  every run of run_summary.json: status, time, what it regenerates
    report/<run>.html           one page per run: the paper's figures or tables it regenerates
                                (:mod:`analysis.figure_map`), its figures, its explanation texts
                                beside their landmark figures, its videos, its tables (the CSV
                                files it wrote), its parameters and its metrics
    report/notebooks/<run>.html the executed notebook, rendered by nbconvert

Pages link the run's files by relative paths and carry their own style, so the report opens from
disk (``file://.../index.html``) with no server and no network. Every page is written atomically.
A run whose files cannot be read (a truncated metrics file, say) gets a page that names the file
and is marked broken in the index; the other pages are written as usual, and the command exits 1
naming each such file. Summary entries whose run is not a file-name-safe run name are left out
(and named), so no page is written outside the folder.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any
from urllib.parse import quote

from analysis import figure_map
from analysis.report_text import inline_code, markdown_math_to_html, readable_label
from analysis.run import OUTPUT, available_profiles, read_summary, run_files
from stratexplain._io import atomic_write_text

__all__ = ["build_report", "main"]

PROG = "python -m analysis.report"
TEMPLATES = Path(__file__).resolve().parent / "templates"
PAGES = "report"
IMAGES = (".png", ".svg", ".jpg", ".jpeg", ".gif")
VIDEOS = (".mp4", ".webm")
MAX_ROWS = 200
"""Rows of a table shown on a page (the page links the whole CSV)."""

_STRATEGY = re.compile(r"strategy_?(\d+)$")
_EXTERNAL_SCRIPT = re.compile(r"<script[^>]*\bsrc=\"https?://[^\"]*\"[^>]*>\s*</script>", re.S)
_MATHJAX_CONFIG = re.compile(
    r"<!-- MathJax configuration -->.*?<!-- End of mathjax configuration -->", re.S
)
_RELATIVE = re.compile(r'\b(src|href)="(?![a-z][a-z0-9+.-]*:|#|/)([^"]+)"')


@dataclass
class RunPage:
    """What one run's page shows (paths relative to the page)."""

    name: str
    notebook: str
    ok: bool
    seconds: float
    error: str
    page: str
    paper: list[figure_map.FigureMapRow]
    figures: list[dict[str, Any]] = field(default_factory=list)
    explained: list[dict[str, Any]] = field(default_factory=list)
    videos: list[dict[str, str]] = field(default_factory=list)
    tables: list[dict[str, Any]] = field(default_factory=list)
    parameters: list[tuple[str, str]] = field(default_factory=list)
    metrics: list[tuple[str, str]] = field(default_factory=list)
    notebook_html: str = ""
    ipynb: str = ""
    broken: str = ""
    """Why the page could not show the run's files (the file and its error); empty when it could."""


class UnreadableOutput(ValueError):
    """A run's output file that the report cannot read; the message names it."""


def _read(path: Path, output_dir: Path, reader: Any) -> Any:
    """``reader(path)``, or :class:`UnreadableOutput` naming ``path`` relative to ``output_dir``."""
    try:
        return reader(path)
    except Exception as err:  # JSON, CSV, notebook and file errors alike
        message = " ".join(str(err).split())[:300]
        raise UnreadableOutput(
            f"{path.relative_to(output_dir).as_posix()}: {type(err).__name__}: {message}"
        ) from None


def _href(path: Path, root: Path, up: int) -> str:
    """A relative, URL-quoted link from a page ``up`` folders below ``root`` to ``path``."""
    return "../" * up + quote(path.relative_to(root).as_posix())


def _environment() -> Any:
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        autoescape=jinja2.select_autoescape(["html"]),
        undefined=jinja2.StrictUndefined,
    )
    env.filters["inline_code"] = inline_code
    return env


def _format(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return json.dumps(value) if isinstance(value, list | dict) else str(value)


def _texts(stem: str, explanations: Any, captions: Mapping[str, Any]) -> list[str]:
    """The explanation texts of the strategy a figure named ``...strategy_<i>`` shows."""
    match = _STRATEGY.search(stem)
    if not match:
        return []
    index = int(match[1])
    if explanations is not None:  # explanation_text: rows per strategy, numbered as the figures
        rows = explanations[explanations["strategy"] == index]
        return [str(t) for t in rows.sort_values("pair")["text"]]
    captions_of = captions.get(str(index - 1))  # landmarks: figures numbered from 1
    return [str(c) for c in captions_of] if isinstance(captions_of, list) else []


MATH_STYLE = (
    ".math { font-family: 'Times New Roman', serif; font-style: italic; white-space: nowrap; }"
    " .math .math-text { font-style: normal; } .math-block { text-align: center; margin: .5em 0; }"
)
"""How the notebook pages show the math of :func:`analysis.report_text.latex_to_html`."""


def _math_as_html(nb: Any) -> None:
    """Rewrite the LaTeX of ``nb``'s Markdown cells and Markdown outputs as HTML, in place (the
    report is offline: no MathJax from the web)."""
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            cell.source = markdown_math_to_html(cell.source)
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if "text/markdown" in data:
                data["text/markdown"] = markdown_math_to_html(data["text/markdown"])


def _notebook_html(notebook: Path, target: Path, output_dir: Path) -> None:
    """Render an executed notebook to HTML, without the scripts nbconvert loads from the web.

    The notebook's own relative links (videos it shows from ``media/``) are relative to its
    folder, ``output_dir``; they are rewritten relative to the page's folder.
    """
    import os

    import nbformat
    from nbconvert import HTMLExporter

    nb = nbformat.read(str(notebook), as_version=4)
    _math_as_html(nb)
    body, _ = HTMLExporter().from_notebook_node(nb)
    body = _MATHJAX_CONFIG.sub("", body)  # MathJax is not loaded: the math is HTML already
    body = body.replace("</head>", f"<style>{MATH_STYLE}</style>\n</head>", 1)
    up = Path(os.path.relpath(notebook.parent, target.parent)).as_posix()
    body = _RELATIVE.sub(lambda m: f'{m[1]}="{up}/{m[2]}"', _EXTERNAL_SCRIPT.sub("", body))
    atomic_write_text(target, body)


def _run_page(entry: Mapping[str, Any], output_dir: Path) -> RunPage:
    import nbformat
    import pandas as pd

    from stratexplain.robustness import flatten_metrics

    name = entry["run"]
    page = RunPage(
        name=name,
        notebook=str(entry.get("notebook", "")),
        ok=bool(entry.get("ok")),
        seconds=float(entry.get("seconds") or 0.0),
        error=str(entry.get("error") or ""),
        page=f"{PAGES}/{quote(name)}.html",
        paper=figure_map.rows_for(name),
    )
    files = run_files(output_dir, name)
    metrics_path = output_dir / "metrics" / f"{name}.json"
    metrics = (
        _read(metrics_path, output_dir, lambda p: json.loads(p.read_text(encoding="utf-8")))
        if metrics_path.is_file()
        else {}
    )
    # A run's metrics are an object, or a table: a list of rows (e.g. one per robot).
    is_table = isinstance(metrics, list) and all(isinstance(row, dict) for row in metrics)
    if not (isinstance(metrics, dict) or is_table):
        raise UnreadableOutput(
            f"metrics/{name}.json: holds a {type(metrics).__name__}; expected a JSON object "
            "or a list of objects"
        )
    page.metrics = [(k, _format(v)) for k, v in flatten_metrics(metrics).items()]
    if is_table:
        metrics = {}
    explanations = None
    for path in files:
        if path.parent.name == "tables" and path.name.endswith("__explanations.csv"):
            explanations = _read(path, output_dir, pd.read_csv)
    captions = metrics.get("captions") if isinstance(metrics.get("captions"), dict) else {}
    if isinstance(metrics.get("captions"), list):
        captions = {str(i): c for i, c in enumerate(metrics["captions"])}
    for path in files:
        kind, suffix = path.parent.name, path.suffix.lower()
        label = path.stem.removeprefix(f"{name}__")
        if suffix in IMAGES and kind in ("figures", "media"):
            others = [
                {"href": _href(p, output_dir, 1), "suffix": p.suffix.lstrip(".")}
                for p in sorted(path.parent.glob(f"{path.stem}.*"))
                if p.suffix.lower() not in IMAGES
            ]
            figure = {"name": label, "src": _href(path, output_dir, 1), "others": others}
            texts = _texts(path.stem, explanations, captions)
            if texts:
                page.explained.append({"figure": figure, "texts": texts})
            else:
                page.figures.append(figure)
        elif suffix in VIDEOS:
            page.videos.append(
                {"name": readable_label(label), "file": path.name,
                 "src": _href(path, output_dir, 1)}
            )  # fmt: skip
        elif kind == "tables" and suffix == ".csv":
            frame = _read(path, output_dir, pd.read_csv)
            page.tables.append(
                {
                    "name": label,
                    "html": frame.head(MAX_ROWS).to_html(index=False, na_rep="", border=0),
                    "rows": len(frame),
                    "shown": min(len(frame), MAX_ROWS),
                    "truncated": len(frame) > MAX_ROWS,
                    "href": _href(path, output_dir, 1),
                }
            )
    executed = output_dir / (f"{name}.ipynb" if page.ok else f"{name}.failed.ipynb")
    if executed.is_file():
        nb = _read(executed, output_dir, lambda p: nbformat.read(str(p), as_version=4))
        recorded = nb.metadata.get("papermill", {})
        parameters = recorded.get("parameters", {})
        page.parameters = [(k, _format(v)) for k, v in parameters.items()]
        page.paper = _seeded(page.paper, parameters)
        target = output_dir / PAGES / "notebooks" / f"{name}.html"
        _read(executed, output_dir, lambda p: _notebook_html(p, target, output_dir))
        page.notebook_html = f"notebooks/{quote(name)}.html"
        page.ipynb = _href(executed, output_dir, 1)
    return page


def _seeded(
    rows: list[figure_map.FigureMapRow], parameters: Mapping[str, Any]
) -> list[figure_map.FigureMapRow]:
    """The rows in the words of the run's own seeds: a run with ``k_seeds: 2`` regenerates the
    k-over-seeds table "over seeds 0-1", not the map's "over seeds 0-19"."""
    seeds = parameters.get("k_seeds")
    if not _is_number(seeds) or int(seeds) != seeds or seeds < 1:
        return rows
    return [replace(row, paper=figure_map.paper_text(row, int(seeds))) for row in rows]


def _broken_page(entry: Mapping[str, Any], problem: str) -> RunPage:
    """The page of a run whose files could not be read: its summary entry and the problem."""
    name = entry["run"]
    return RunPage(
        name=name,
        notebook=str(entry.get("notebook", "")),
        ok=False,
        seconds=float(entry.get("seconds") or 0.0) if _is_number(entry.get("seconds")) else 0.0,
        error=f"the report could not read {problem}",
        page=f"{PAGES}/{quote(name)}.html",
        paper=figure_map.rows_for(name),
        broken=problem,
    )


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def build_report(
    output_dir: Path,
    profile: str,
    progress: bool = True,
    problems: list[str] | None = None,
) -> Path:
    """Write the report of the runs in ``output_dir``'s ``run_summary.json``; returns the index.

    Parameters
    ----------
    output_dir, profile, progress
        The profile's output folder, its name (for the pages), a tqdm bar.
    problems : list, optional
        Appended with one line per run whose files could not be read (its page says so and is
        marked broken) and per summary entry left out for a run name unfit to name files.

    Raises
    ------
    ValueError
        When ``output_dir`` holds no run summary (the profile has not run there).
    """
    from tqdm.auto import tqdm

    problems = [] if problems is None else problems
    output_dir = Path(output_dir).resolve()
    refused: list[Any] = []
    entries = read_summary(output_dir, refused=refused)
    problems.extend(
        f"run_summary.json: left out the entry of run {name!r}, which is not a file-name-safe "
        "run name"
        for name in refused
    )
    if not entries:
        raise ValueError(
            f"--output-dir: got {str(output_dir)!r}, which holds no run_summary.json; expected "
            f"the output folder of a profile run (python -m analysis.run --profile {profile})"
        )
    env = _environment()
    template = env.get_template("run.html")
    pages = []
    for entry in tqdm(entries, desc="report", unit="run", disable=not progress):
        try:
            page = _run_page(entry, output_dir)
        except UnreadableOutput as err:
            page = _broken_page(entry, str(err))
            problems.append(f"run {page.name}: could not read {err}")
        html = template.render(run=page, profile=profile)
        atomic_write_text(output_dir / PAGES / f"{page.name}.html", html)
        pages.append(page)
    for page in pages:  # the index shows thumbnails from its own folder, one level up
        for figure in page.figures:
            figure["src"] = figure["src"].removeprefix("../")
    by_name = {p.name: p.page for p in pages}
    ran = {(p.name, r.notebook, r.outputs): r.paper for p in pages for r in p.paper}
    rows = [
        {
            "paper": next(
                (
                    ran[(n, row.notebook, row.outputs)]
                    for n in row.runs
                    if (n, row.notebook, row.outputs) in ran
                ),
                row.paper,
            ),
            "notebook": row.notebook,
            "links": [(r, by_name.get(r, "")) for r in row.runs],
        }
        for row in figure_map.rows_of(profile)
    ]
    sweeps = [
        {"name": p.stem, "href": quote(p.relative_to(output_dir).as_posix()),
         "rows": max(len(p.read_text(encoding="utf-8").splitlines()) - 1, 0)}
        for p in sorted((output_dir / "sweeps").glob("*.csv"))
    ]  # fmt: skip
    index = env.get_template("index.html").render(
        profile=profile,
        runs=pages,
        n_ok=sum(p.ok for p in pages),
        output_name=output_dir.name,
        figure_map=rows,
        sweeps=sweeps,
    )
    return atomic_write_text(output_dir / "index.html", index)


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit status (0 written, 1 written with broken runs, 2 a bad
    request)."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="paper", help=f"one of {available_profiles()}")
    parser.add_argument("--output-dir", type=Path, help="default: analysis/output/<profile>")
    args = parser.parse_args(argv)
    if args.output_dir is None and args.profile not in available_profiles():
        print(
            f"{PROG}: error: profile: got {args.profile!r}; expected one of {available_profiles()}",
            file=sys.stderr,
        )
        return 2
    problems: list[str] = []
    try:
        index = build_report(args.output_dir or OUTPUT / args.profile, args.profile,
                             problems=problems)  # fmt: skip
    except ValueError as err:
        print(f"{PROG}: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"{PROG}: error: could not write the report ({err})", file=sys.stderr)
        return 2
    print(f"Report: file://{index}")
    for problem in problems:
        print(f"{PROG}: {problem}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
