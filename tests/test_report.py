"""The HTML report of a profile's outputs, opened in a real (headless) browser."""

from __future__ import annotations

import json
import re
import shutil
import time
from contextlib import nullcontext
from pathlib import Path
from urllib.parse import unquote, urlparse

import numpy as np
import pytest

from analysis import figure_map, report
from analysis import run as driver
from tests.browser import console_errors, save_screenshot

REPO = Path(__file__).resolve().parent.parent
RUNS = ("strategy_clustering", "study_analysis", "landmarks_maze")
"""Smoke runs the report is built from: figures, tables, landmark captions and videos."""
VIDEO_TIMEOUT = 60.0
"""Seconds a page's videos get to load their metadata (a loaded machine is slow at it)."""


def readme_rows() -> list[tuple[str, str, tuple[str, ...]]]:
    """The rows of the README's figure-map tables (the paper's and the beyond profile's)."""
    lines = (REPO / "README.md").read_text(encoding="utf-8").splitlines()
    heads = ("| Paper | Notebook |", "| Beyond the paper | Notebook |")
    starts = [i for i, line in enumerate(lines) if line.startswith(heads)]
    assert len(starts) == 2, "the README has a figure-map table per profile"
    rows = []
    for start in starts:
        for line in lines[start + 2 :]:
            if not line.startswith("|"):
                break
            paper, notebook, runs, _ = (c.strip() for c in line.strip("|").split(" | "))
            runs = tuple(r.strip(" `") for r in runs.split(","))
            rows.append((paper, notebook.strip("`"), runs))
    return rows


def _seeds_of(profile: str, name: str) -> int:
    """How many seeds a profile's run covers: its ``k_seeds``, its ``seed`` sweep's values, or
    those of the runs it summarises (``after``); 1 for a run of one seed."""
    runs = {r.name: r for r in driver.load_profile(profile)[1]}
    run = runs[name]
    if "seed" in run.sweep:
        return len(run.sweep["seed"])
    if run.after:
        return min(_seeds_of(profile, before) for before in run.after)
    return int(run.parameters.get("k_seeds", 1))


def test_the_figure_map_agrees_with_the_readme_and_the_profiles():
    in_code = {(r.paper, r.notebook, r.runs) for r in figure_map.FIGURE_MAP}
    missing = [row for row in readme_rows() if row not in in_code]
    assert not missing, f"README rows that analysis/figure_map.py lacks: {missing}"
    names = {}
    for profile in ("paper", "beyond"):
        names[profile] = {r.name: r.notebook.name for r in driver.load_profile(profile)[1]}
    for row in figure_map.FIGURE_MAP:
        assert (driver.NOTEBOOKS / row.notebook).is_file(), row.notebook
        for run in row.runs:
            assert names[row.profile].get(run) == row.notebook, (row.paper, row.profile, run)
    assert figure_map.rows_for("maze_strategies__seed=3") == figure_map.rows_for("maze_strategies")
    for row in figure_map.FIGURE_MAP:  # "over seeds 0-19" only of runs over 20 seeds
        if row.seeds:
            assert all(_seeds_of(row.profile, run) == row.seeds for run in row.runs), row.paper
    for profile in ("paper", "beyond"):
        rows = figure_map.rows_of(profile)
        assert rows and all(r.profile == profile for r in rows)
        assert figure_map.markdown(profile).count("\n") == len(rows) + 1
    assert figure_map.rows_of("smoke") == list(figure_map.FIGURE_MAP)
    with pytest.raises(ValueError, match="profile: got 'smoke'"):
        figure_map.markdown("smoke")


def test_a_folder_without_runs_is_refused(tmp_path, capsys):
    assert report.main(["--profile", "smoke", "--output-dir", str(tmp_path)]) == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert "holds no run_summary.json" in line and line.startswith("python -m analysis.report")


@pytest.fixture(scope="module")
def smoke_report(smoke, tmp_path_factory):
    for name in RUNS:
        smoke.metrics(name)  # executed once per test session, shared with the other tests
    out = tmp_path_factory.mktemp("report") / "smoke"
    shutil.copytree(smoke.output_dir, out, ignore=shutil.ignore_patterns("cache", "attic"))
    index = report.build_report(out, "smoke", progress=False)
    return out, index


def test_the_report_has_a_page_per_run_with_its_outputs(smoke_report):
    out, index = smoke_report
    html = index.read_text(encoding="utf-8")
    for name in RUNS:
        assert f'href="report/{name}.html"' in html
    page = (out / "report" / "landmarks_maze.html").read_text(encoding="utf-8")
    assert "Fig. 3 / Fig. 1" in page  # the paper's figure it regenerates
    assert page.count("<video") >= 2 and 'src="../media/landmarks_maze__' in page
    assert "<table" in page and "landmarks_maze__landmarks_strategy1.png" in page
    metrics = driver.read_summary(out)
    assert {e["run"] for e in metrics} >= set(RUNS)
    assert (out / "report" / "notebooks" / "landmarks_maze.html").is_file()
    assert not re.search(r'(src|href)="(/|https?:)', page), "only relative links"


def _check_page(session, path: Path) -> dict[str, int]:
    session.get(path.as_uri())
    deadline = time.monotonic() + 20
    script = "return Array.from(document.images).every(i => i.complete)"
    while not session.execute_script(script) and time.monotonic() < deadline:
        time.sleep(0.1)
    broken = session.execute_script(
        "return Array.from(document.images).filter(i => !(i.naturalWidth > 0)).map(i => i.src)"
    )
    assert not broken, f"{path.name}: images that did not load: {broken}"
    script = "return Array.from(document.querySelectorAll('video')).map(v => v.readyState)"
    states = session.execute_script(script)
    deadline = time.monotonic() + VIDEO_TIMEOUT
    while states and min(states) < 1 and time.monotonic() < deadline:
        time.sleep(0.2)
        states = session.execute_script(script)
    detail = session.execute_script(
        "return Array.from(document.querySelectorAll('video'))"
        ".map(v => [v.currentSrc, v.networkState, v.error && v.error.message])"
    )
    assert all(s >= 1 for s in states), f"{path.name}: videos without metadata: {detail}"
    links = session.execute_script(
        "return Array.from(document.querySelectorAll('a[href]')).map(a => a.href)"
    )
    for link in links:
        url = urlparse(link)
        assert url.scheme == "file", f"{path.name}: a link off the disk: {link}"
        assert Path(unquote(url.path)).exists(), f"{path.name}: a broken link: {link}"
    errors = console_errors(session)
    assert not errors, f"{path.name}: console errors: {errors}"
    images = session.execute_script("return document.images.length")
    return {"images": images, "videos": len(states), "links": len(links)}


@pytest.mark.browser
def test_the_report_opens_from_disk_in_a_browser(smoke_report, browser):
    out, index = smoke_report
    with nullcontext(browser) as session:
        seen = {"index": _check_page(session, index)}
        save_screenshot(session, out / "screenshots" / "index.png")
        for name in RUNS:
            seen[name] = _check_page(session, out / "report" / f"{name}.html")
        save_screenshot(session, out / "screenshots" / "landmarks_maze.png")
        seen["notebook"] = _check_page(
            session, out / "report" / "notebooks" / "landmarks_maze.html"
        )
    assert seen["index"]["links"] >= len(RUNS)
    assert seen["landmarks_maze"]["videos"] >= 2 and seen["landmarks_maze"]["images"] >= 4
    assert (out / "screenshots" / "index.png").stat().st_size > 10_000


def test_an_unreadable_file_is_named_and_the_other_pages_are_written(tmp_path, capsys):
    """One truncated metrics file once killed the report without naming it, leaving yesterday's
    index.html looking current; a summary run named ../../evil wrote evil.html outside."""
    out = tmp_path / "profile" / "out"
    (out / "metrics").mkdir(parents=True)
    (out / "tables").mkdir()
    (out / "metrics" / "good.json").write_text('{"value": 3}\n')
    (out / "tables" / "good__values.csv").write_text("value\n3\n")
    (out / "metrics" / "cut.json").write_text('{"value": [1, 2')
    entries = [
        {"run": name, "notebook": "x.ipynb", "ok": True, "seconds": 1.0, "output": f"{name}.ipynb",
         "error": ""} for name in ("good", "cut", "../../evil")
    ]  # fmt: skip
    (out / "run_summary.json").write_text(json.dumps(entries))
    (out / "index.html").write_text("yesterday's index")
    assert report.main(["--profile", "smoke", "--output-dir", str(out)]) == 1
    err = capsys.readouterr().err
    assert "run cut: could not read metrics/cut.json: JSONDecodeError" in err
    assert "'../../evil', which is not a file-name-safe run name" in err
    index = (out / "index.html").read_text()
    assert "yesterday" not in index and "broken: metrics/cut.json" in index
    assert "good.html" in index and "evil" not in index
    assert "3" in (out / "report" / "good.html").read_text()
    assert "metrics/cut.json: JSONDecodeError" in (out / "report" / "cut.html").read_text()
    written = {p.name for p in tmp_path.rglob("*.html")}
    assert written == {"index.html", "good.html", "cut.html"}
    assert not list(out.glob("*.tmp*")) and not list((out / "report").glob("*.tmp*"))


LATEX = (
    r"The robot acts $a_R^t = \mathcal{P}(l_i^j, l_i^{j+1}, t)$ and updates "
    r"$$b'(i) \propto b(i)$$"
)
FAKE_RUN = "maze_k_over_seeds"
"""A run whose figure-map row names files in backticks and says "over seeds 0-19"."""


@pytest.fixture(scope="module")
def fake_report(tmp_path_factory):
    """A report of one run's output folder written by hand (no notebook is executed): a notebook
    with LaTeX in Markdown, a two-seed k_seeds, a landmark video."""
    import nbformat

    from stratexplain.media import write_video

    out = tmp_path_factory.mktemp("fake") / "smoke"
    (out / "metrics").mkdir(parents=True)
    (out / "metrics" / f"{FAKE_RUN}.json").write_text('{"k": 3}\n')
    frames = [np.full((32, 32, 3), shade, dtype=np.uint8) for shade in (0, 120, 240)]
    write_video(frames, out / "media" / f"{FAKE_RUN}__landmark_video_strategy2.mp4", fps=2)
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell(LATEX + "; run `echo $HOME` in a shell."),
        nbformat.v4.new_code_cell("k_seeds = 2", execution_count=1),
    ]
    nb.metadata["papermill"] = {"parameters": {"k_seeds": 2, "profile": "smoke"}}
    nbformat.write(nb, str(out / f"{FAKE_RUN}.ipynb"))
    entry = {"run": FAKE_RUN, "notebook": "maze_strategies.ipynb", "ok": True, "seconds": 1.5,
             "output": f"{FAKE_RUN}.ipynb", "error": ""}  # fmt: skip
    (out / "run_summary.json").write_text(json.dumps([entry]))
    index = report.build_report(out, "smoke", progress=False)
    return out, index


def test_the_report_shows_code_math_labels_and_the_run_s_seeds(fake_report):
    out, index = fake_report
    page = (out / "report" / f"{FAKE_RUN}.html").read_text(encoding="utf-8")
    regenerates = page.split("What it regenerates", 1)[1].split("</table>", 1)[0]
    assert "`" not in regenerates, "Markdown backticks in the table"
    assert f"<code>tables/{FAKE_RUN}__k_over_seeds.md</code>" in regenerates
    assert "over seeds 0-1," in regenerates and "0-19" not in regenerates  # k_seeds: 2
    assert "<figcaption>Landmark video, strategy 2</figcaption>" in page
    html = index.read_text(encoding="utf-8")
    assert "`" not in html.split("The paper's figures and tables", 1)[1]
    assert "over seeds 0-1," in html  # the row of the run that ran, in its words
    assert "over seeds 0-19" in html  # the robustness row, not run here, as in the map
    notebook = (out / "report" / "notebooks" / f"{FAKE_RUN}.html").read_text(encoding="utf-8")
    assert "\\mathcal" not in notebook and "a_R^t" not in notebook and "$$" not in notebook
    assert "MathJax" not in notebook  # no configuration of a script that is not loaded
    assert "<sub>R</sub><sup>t</sup>" in notebook and "∝" in notebook
    assert "$HOME" in notebook  # a code span keeps its dollar


@pytest.mark.browser
def test_the_fake_report_reads_as_words_in_a_browser(fake_report, browser):
    out, index = fake_report
    page = out / "report" / f"{FAKE_RUN}.html"
    with nullcontext(browser) as session:
        _check_page(session, index)
        seen = _check_page(session, page)
        assert seen["videos"] == 1
        cells = session.execute_script(
            "const t = document.querySelector('h2 + table');"
            "return Array.from(t.querySelectorAll('td')).map(c => [c.innerText, "
            "c.querySelectorAll('code').length])"
        )
        assert cells and all("`" not in text for text, _ in cells), cells
        assert any(codes >= 1 for _, codes in cells), cells
        assert "over seeds 0-1," in cells[0][0] and "0-19" not in cells[0][0]
        captions = session.execute_script(
            "return Array.from(document.querySelectorAll('.videos figcaption'))"
            ".map(c => c.innerText)"
        )
        assert captions == ["Landmark video, strategy 2"]
        _check_page(session, out / "report" / "notebooks" / f"{FAKE_RUN}.html")
        text = session.execute_script("return document.body.innerText")
        assert "\\mathcal" not in text and "$" not in text.replace("$HOME", "")
        assert "aRt=P(lij,lij+1,t)" in text.replace(" ", "")  # sub- and superscripts
        save_screenshot(session, out / "screenshots" / "notebook.png")


def test_a_run_whose_metrics_are_a_table_gets_its_page(tmp_path):
    """A run may write its metrics as a list of rows (one per robot, say); a list of numbers is
    not a table and marks the run broken."""
    out = tmp_path / "out"
    (out / "metrics").mkdir(parents=True)
    rows = [{"robot": "landmarks", "soups": 3.5}, {"robot": "greedy", "soups": 11.25}]
    (out / "metrics" / "table.json").write_text(json.dumps(rows))
    (out / "metrics" / "numbers.json").write_text("[1, 2]")
    entries = [
        {"run": name, "notebook": "x.ipynb", "ok": True, "seconds": 1.0, "output": f"{name}.ipynb",
         "error": ""} for name in ("table", "numbers")
    ]  # fmt: skip
    (out / "run_summary.json").write_text(json.dumps(entries))
    assert report.main(["--profile", "smoke", "--output-dir", str(out)]) == 1
    page = (out / "report" / "table.html").read_text()
    assert "greedy" in page and "11.25" in page
    assert (
        "expected a JSON object or a list of objects"
        in (out / "report" / "numbers.html").read_text()
    )
