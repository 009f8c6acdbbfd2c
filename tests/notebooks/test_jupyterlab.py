"""The notebooks in JupyterLab, in headless Chromium, as a newcomer meets them on a fresh clone.

The test clones the repository (its HEAD), sets up the git filter as ``make venv`` does, and
starts ``make lab`` there (127.0.0.1, a free port, a token; Jupyter's config, data and runtime
folders in a temporary folder). In Lab it sets ``profile = "smoke"`` in ``maze_strategies``'s
parameters cell and runs Run > Run All Cells: the smoke values are used, a progress bar shows
while the cells run, nothing is an error; then it takes the edit back and saves, and ``git status
--porcelain`` is empty. A second test opens an executed notebook with its videos.
"""

from __future__ import annotations

import hashlib
import os
import re
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import nbformat
import pytest

from analysis.run import NOTEBOOKS, load_profile
from tests.browser import console_errors, require_chromium

pytestmark = [
    pytest.mark.browser,
    pytest.mark.notebook,
    pytest.mark.skipif(
        shutil.which("git") is None or shutil.which("make") is None, reason="needs git and make"
    ),  # fmt: skip
]

REPO = Path(__file__).resolve().parents[2]
OVERRIDES = Path(sys.prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
NOTEBOOK = "notebooks/maze_strategies.ipynb"
RUN_ALL = "notebook:run-all-cells"
RUN_ALL_LABEL = "Run All Cells"
SMOKE_LINE = 'profile = "smoke"'


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def git(clone: Path, *args: str) -> str:
    done = subprocess.run(
        ["git", *args], cwd=clone, check=True, capture_output=True, text=True, timeout=120
    )
    return done.stdout


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """A fresh clone of this repository's HEAD with the git filter set up as ``make venv`` does."""
    clone = tmp_path_factory.mktemp("lab_clone") / "stratexplain"
    subprocess.run(
        ["git", "clone", "--quiet", "--no-hardlinks", str(REPO), str(clone)],
        check=True, capture_output=True, timeout=120,
    )  # fmt: skip
    # The clone uses this environment rather than making its own: a link git would list.
    (clone / ".venv").symlink_to(Path(sys.prefix), target_is_directory=True)
    with open(clone / ".git" / "info" / "exclude", "a", encoding="utf-8") as exclude:
        exclude.write(".venv\n")
    # Files checked out in the second the index was written are compared by content on every
    # status until the index is rewritten, through the filter (a Python process per notebook)
    # once it is set: rewrite the index a second later, before the filter is set up.
    time.sleep(1.1)
    git(clone, "update-index", "--refresh")
    subprocess.run(
        ["make", "-o", ".venv/.installed", "git-filter"], cwd=clone, check=True,
        capture_output=True, timeout=60,
    )  # fmt: skip
    assert "nbstripout" in git(clone, "config", "filter.nbstripout.clean")
    assert git(clone, "status", "--porcelain") == ""
    return clone


@contextmanager
def make_lab(clone: Path, home: Path) -> Iterator[str]:
    """``make lab`` in ``clone``; yields the URL of a path in Lab (``{path}``, with the token).

    Only the venv's steps are skipped (``-o``): the venv is this one. The server runs in a
    process group of its own, stopped by its id.
    """
    port, token = _free_port(), secrets.token_hex(16)
    env = {
        **os.environ,
        "PYTHONPATH": str(clone),
        "JUPYTER_CONFIG_DIR": str(home / "config"),
        "JUPYTER_DATA_DIR": str(home / "data"),
        "JUPYTER_RUNTIME_DIR": str(home / "runtime"),
        "IPYTHONDIR": str(home / "ipython"),
    }
    lab_args = f"--no-browser --IdentityProvider.token={token} --ServerApp.port_retries=0"
    command = [
        "make", "--no-print-directory", "-o", ".venv/.installed",
        "-o", ".venv/share/jupyter/lab/settings/overrides.json",
        "lab", f"PORT={port}", f"LAB_ARGS={lab_args}",
    ]  # fmt: skip
    log_path = home / "server.log"
    with open(log_path, "w") as log:
        server = subprocess.Popen(
            command, cwd=clone, env=env, stdout=log, stderr=subprocess.STDOUT,
            start_new_session=True,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 90
        while True:
            if server.poll() is not None:
                pytest.fail(f"make lab exited: {log_path.read_text()[-2000:]}")
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}")
                break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail(
                        f"make lab did not answer within 90 s: {log_path.read_text()[-2000:]}"
                    )
                time.sleep(0.3)
        yield f"http://127.0.0.1:{port}/lab/tree/{{path}}?token={token}"
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait()


@pytest.fixture(scope="module")
def lab(clone, tmp_path_factory) -> Iterator[str]:
    require_chromium()
    assert OVERRIDES.is_file(), "make venv installs analysis/jupyterlab/overrides.json there"
    with make_lab(clone, tmp_path_factory.mktemp("lab_home")) as url:
        yield url


def _wait(session, condition: str, timeout: float, what: str, watch=None) -> None:
    """Waits until the JavaScript expression ``condition`` is true, calling ``watch(session)``
    on every poll when given."""
    deadline = time.monotonic() + timeout
    while not session.execute_script(f"return Boolean({condition});"):
        if watch is not None:
            watch(session)
        if time.monotonic() > deadline:
            state = session.execute_script(
                "return {prompts: [...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')]"
                ".map(p => p.textContent), errors: [...document.querySelectorAll("
                "'.jp-OutputArea-output[data-mime-type=\"application/vnd.jupyter.stderr\"]')]"
                ".map(e => e.textContent.slice(-500))};"
            )
            pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}: {state}")
        time.sleep(0.25)


CODE_PROMPTS = "[...document.querySelectorAll('.jp-CodeCell .jp-InputPrompt')]"
ALL_RAN = (
    f"{CODE_PROMPTS}.length > 0 && {CODE_PROMPTS}.every(p => /\\[\\d+\\]/.test(p.textContent))"
)
IDLE = "document.querySelector('.jp-Notebook-ExecutionIndicator[data-status=\"idle\"]') !== null"


def _open(session, url: str) -> None:
    session.get(url)
    _wait(session, "document.querySelectorAll('.jp-Notebook .jp-Cell').length > 0", 60, "cells")


def _run_all_from_the_menu(session) -> None:
    """Run > Run All Cells, clicked as a user clicks it."""
    from selenium.webdriver.common.by import By

    (menu,) = [
        m
        for m in session.find_elements(By.CSS_SELECTOR, ".lm-MenuBar-item")
        if m.text.strip() == "Run"
    ]
    menu.click()
    _wait(session, "document.querySelector('.lm-Menu .lm-Menu-item') !== null", 10, "the Run menu")
    items = [
        i
        for i in session.find_elements(By.CSS_SELECTOR, ".lm-Menu .lm-Menu-item")
        if i.get_attribute("data-command") == RUN_ALL or i.text.strip().startswith(RUN_ALL_LABEL)
    ]
    assert items, [i.text for i in session.find_elements(By.CSS_SELECTOR, ".lm-Menu-item")]
    items[0].click()


def _screenshot(session, selector: str, path: Path) -> None:
    """A screenshot of the window with the last element matching ``selector`` in view."""
    # Lab lays out the cells it scrolls past only then, so the element moves: scroll again.
    for _ in range(6):
        session.execute_script(
            f"const e = [...document.querySelectorAll('{selector}')];"
            "e[e.length - 1].scrollIntoView({block: 'center'});"
        )
        time.sleep(0.5)
    path.parent.mkdir(parents=True, exist_ok=True)
    session.save_screenshot(str(path))


CELLS = "[...document.querySelectorAll('.jp-Notebook .jp-Cell')]"
RUNNING = f"{CODE_PROMPTS}.some(p => p.textContent.includes('*'))"
PROGRESS = """
const bars = [...document.querySelectorAll('.jp-OutputArea-output .widget-hprogress')];
return bars.map(b => (b.closest('.widget-hbox') || b.parentElement).innerText.replace(/\\s+/g, ' '));
"""


def _cell_outputs(session, index: int) -> str:
    """The text of the outputs of the notebook's ``index``-th cell, scrolled into view (Lab
    renders the outputs of the cells in view only)."""
    script = (
        f"const c = {CELLS}[{index}]; c.scrollIntoView({{block: 'center'}});"
        "const o = c.querySelector('.jp-OutputArea'); return o ? o.innerText : '';"
    )
    deadline = time.monotonic() + 10
    while not (text := session.execute_script(script)).strip() and time.monotonic() < deadline:
        time.sleep(0.25)
    return text


def _edit_cell_end(session, index: int, keys) -> None:
    """Clicks into the ``index``-th cell's editor, goes to its end, types ``keys``, then Escape."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    editor = session.execute_script(f"return {CELLS}[{index}].querySelector('.cm-content');")
    editor.click()
    _wait(session, "document.activeElement.classList.contains('cm-content')", 10, "the editor")
    chain = ActionChains(session).key_down(Keys.CONTROL).send_keys(Keys.END).key_up(Keys.CONTROL)
    for key in keys:  # a key, or (modifier, key) pressed together
        if isinstance(key, tuple):
            chain = chain.key_down(key[0]).send_keys(key[1]).key_up(key[0])
        else:
            chain = chain.send_keys(key)
    chain.send_keys(Keys.ESCAPE).perform()


def _save(session) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    ActionChains(session).key_down(Keys.CONTROL).send_keys("s").key_up(Keys.CONTROL).perform()
    _wait(session, "document.querySelector('.lm-TabBar-tab.jp-mod-dirty') === null", 30, "the save")


def _digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.glob("*.ipynb")}


def test_the_smoke_profile_in_lab_shows_progress_and_leaves_git_status_clean(
    clone, lab, browser, tmp_path
):
    from selenium.webdriver.common.keys import Keys

    before = _digest(NOTEBOOKS)
    path = clone / NOTEBOOK
    committed = path.read_bytes()
    cells = nbformat.reads(committed.decode("utf-8"), as_version=4).cells
    (params,) = [i for i, c in enumerate(cells) if "parameters" in c.metadata.get("tags", [])]
    (games,) = [
        i for i, c in enumerate(cells) if "task.dataset(" in c.source and "games in" in c.source
    ]
    (k_cell,) = [i for i, c in enumerate(cells) if '"k over seeds"' in c.source]
    (smoke_run,) = [r for r in load_profile("smoke")[1] if r.name == "maze_strategies"]
    smoke = smoke_run.parameters

    _open(browser, lab.format(path=NOTEBOOK))
    _wait(browser, IDLE, 90, "the kernel to start")
    _wait(browser, f"{CELLS}.length === {len(cells)}", 60, f"the {len(cells)} cells")
    # the newcomer's one line: the last line of the parameters cell
    _edit_cell_end(browser, params, [Keys.ENTER, SMOKE_LINE])
    _run_all_from_the_menu(browser)
    seen: list[str] = []

    def progress_while_running(session) -> None:
        if session.execute_script(f"return {RUNNING};"):
            seen.extend(session.execute_script(PROGRESS))

    _wait(browser, ALL_RAN, 420, "every cell to run", watch=progress_while_running)
    _wait(browser, IDLE, 60, "the kernel to go idle")

    # progress: the k-over-seeds bar (a widget in Lab) showed while cells ran, and ends full
    assert any("k over seeds" in text for text in seen), f"no progress bar seen: {seen[-3:]}"
    final = _cell_outputs(browser, k_cell)
    assert f"{smoke['k_seeds']}/{smoke['k_seeds']}" in final, (final, seen[-3:])
    # the profile switch: the cell after the parameters names the smoke values it loaded, and
    # the games cell made the smoke profile's number of games
    loaded = _cell_outputs(browser, params + 1)
    assert "profile 'smoke', run 'maze_strategies'" in loaded, loaded
    for name, value in smoke.items():
        assert f"{name}={value!r}" in loaded, (name, loaded)
    made = _cell_outputs(browser, games)
    assert re.search(rf"^{smoke['n_demonstrations']} games in ", made, re.M), made
    outputs = browser.execute_script(
        """
        const q = s => [...document.querySelectorAll(s)];
        return {
          stderr: q('.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]')
            .map(e => e.textContent.slice(0, 300)),
          images: q('.jp-OutputArea-output img').map(i => [i.complete, i.naturalWidth]),
          toasts: q('.Toastify__toast').map(t => t.textContent.slice(0, 200)),
        };
        """
    )
    assert outputs["stderr"] == [], "error or stderr output in JupyterLab"
    assert len(outputs["images"]) >= 4
    assert all(complete and width > 0 for complete, width in outputs["images"])
    assert outputs["toasts"] == [], "a notification pops up (news?)"
    _screenshot(browser, ".jp-OutputArea-output img", tmp_path / "maze_strategies.png")

    # take the edit back (select the added line, delete it and its line break) and save: the
    # file is the committed one, byte for byte, outputs and all stripped by make lab's save hook
    _edit_cell_end(browser, params, [(Keys.SHIFT, Keys.HOME), Keys.BACKSPACE, Keys.BACKSPACE])
    _save(browser)
    deadline = time.monotonic() + 30
    while path.read_bytes() != committed and time.monotonic() < deadline:
        time.sleep(0.25)
    saved = nbformat.read(path, as_version=4)
    assert not any(c.get("outputs") for c in saved.cells if c.cell_type == "code")
    assert path.read_bytes() == committed
    assert git(clone, "status", "--porcelain") == ""
    assert _digest(NOTEBOOKS) == before, "the test changed a notebook of the repository"


def test_an_executed_notebook_plays_its_videos_in_lab(smoke, clone, lab, browser, tmp_path):
    # The smoke run's executed landmarks notebook and its videos, laid out as the driver writes
    # them (analysis/output/, which git ignores and the save hook leaves alone).
    metrics = smoke.metrics("landmarks_maze")
    executed = clone / "analysis" / "output" / "smoke"
    (executed / "media").mkdir(parents=True, exist_ok=True)
    shutil.copy(smoke.output_dir / "landmarks_maze.ipynb", executed)
    for video in (smoke.output_dir / "media").glob("landmarks_maze__*.mp4"):
        shutil.copy(video, executed / "media")

    _open(browser, lab.format(path="analysis/output/smoke/landmarks_maze.ipynb"))
    _wait(browser, "document.querySelectorAll('video').length > 0", 30, "the videos")
    _wait(
        browser,
        "[...document.querySelectorAll('video')].every(v => v.readyState >= 1)",
        30,
        "every video's metadata (a playable source)",
    )
    videos = browser.execute_script(
        "return [...document.querySelectorAll('video')].map(v => [v.currentSrc, v.duration]);"
    )
    assert len(videos) == 2 * metrics["k"]
    assert all(src and duration > 0 for src, duration in videos)
    _screenshot(browser, "video", tmp_path / "landmarks_videos.png")
    severe = [e for e in console_errors(browser) if "favicon" not in e]
    assert not [e for e in severe if ".mp4" in e], severe
    assert git(clone, "status", "--porcelain") == ""
