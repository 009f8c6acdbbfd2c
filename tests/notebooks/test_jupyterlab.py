"""The notebooks in JupyterLab, in headless Chromium: Run All through Lab's own menu, then an
executed notebook's videos.

JupyterLab runs from this environment on 127.0.0.1 (a free port, a token) with its config, data
and runtime folders in the test's temporary folder, and serves a temporary folder: copies of the
notebooks, nothing of the repository.
"""

from __future__ import annotations

import hashlib
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from analysis.run import NOTEBOOKS, load_profile
from tests.browser import console_errors, headless_chromium, require_chromium

pytestmark = [pytest.mark.browser, pytest.mark.notebook]

JUPYTER = Path(sys.executable).parent / "jupyter"
OVERRIDES = Path(sys.prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.json"
RUN_ALL = "notebook:run-all-cells"
RUN_ALL_LABEL = "Run All Cells"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def jupyterlab(root: Path, home: Path) -> Iterator[str]:
    """A JupyterLab server on ``root``; yields its base URL (with ``?token=``)."""
    port, token = _free_port(), secrets.token_hex(16)
    env = {
        **os.environ,
        "JUPYTER_CONFIG_DIR": str(home / "config"),
        "JUPYTER_DATA_DIR": str(home / "data"),
        "JUPYTER_RUNTIME_DIR": str(home / "runtime"),
        "IPYTHONDIR": str(home / "ipython"),
    }
    command = [
        str(JUPYTER), "lab", "--no-browser", "--ServerApp.ip=127.0.0.1",
        f"--ServerApp.port={port}", f"--IdentityProvider.token={token}",
        f"--ServerApp.root_dir={root}", "--ServerApp.allow_root=True",
    ]  # fmt: skip
    with open(home / "server.log", "w") as log:
        server = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while True:
            if server.poll() is not None:
                pytest.fail(f"JupyterLab exited: {(home / 'server.log').read_text()[-2000:]}")
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}")
                break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail("JupyterLab did not answer within 60 s")
                time.sleep(0.3)
        yield f"http://127.0.0.1:{port}/lab/tree/{{path}}?token={token}"
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


def _wait(session, condition: str, timeout: float, what: str) -> None:
    """Waits until the JavaScript expression ``condition`` is true."""
    deadline = time.monotonic() + timeout
    while not session.execute_script(f"return Boolean({condition});"):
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


def _prepared_notebook(root: Path) -> Path:
    """``maze_strategies`` with the smoke profile's parameters injected (papermill, not run)."""
    import papermill

    (run,) = [r for r in load_profile("smoke")[1] if r.name == "maze_strategies"]
    target = root / "maze_strategies.ipynb"
    parameters = {
        **run.parameters,
        "output_dir": str(root / "output"),
        "run_name": run.name,
        "profile": "smoke",
    }
    papermill.execute_notebook(
        str(run.notebook), str(target), parameters=parameters, prepare_only=True,
        kernel_name="python3", progress_bar=False,
    )  # fmt: skip
    return target


def _digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in folder.glob("*.ipynb")}


def test_run_all_in_jupyterlab_and_play_the_executed_videos(smoke, tmp_path):
    require_chromium()
    assert OVERRIDES.is_file(), "make venv installs analysis/jupyterlab/overrides.json there"
    before = _digest(NOTEBOOKS)
    smoke.metrics("landmarks_maze")
    root, home = tmp_path / "lab", tmp_path / "home"
    root.mkdir()
    home.mkdir()
    notebook = _prepared_notebook(root)
    # The executed landmarks notebook with its videos, laid out as in the output folder.
    executed = root / "executed"
    (executed / "media").mkdir(parents=True)
    shutil.copy(smoke.output_dir / "landmarks_maze.ipynb", executed)
    for video in (smoke.output_dir / "media").glob("landmarks_maze__*.mp4"):
        shutil.copy(video, executed / "media")

    with jupyterlab(root, home) as url, headless_chromium(width=1280, height=1000) as session:
        _open(session, url.format(path=notebook.name))
        _wait(session, IDLE, 60, "the kernel to start")
        _run_all_from_the_menu(session)
        _wait(session, ALL_RAN, 420, "every cell to run")  # a loaded 2-core machine: minutes
        _wait(session, IDLE, 60, "the kernel to go idle")
        outputs = session.execute_script(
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
        _screenshot(session, ".jp-OutputArea-output img", tmp_path / "maze_strategies.png")

        _open(session, url.format(path="executed/landmarks_maze.ipynb"))
        _wait(session, "document.querySelectorAll('video').length > 0", 30, "the videos")
        _wait(
            session,
            "[...document.querySelectorAll('video')].every(v => v.readyState >= 1)",
            30,
            "every video's metadata (a playable source)",
        )
        videos = session.execute_script(
            "return [...document.querySelectorAll('video')].map(v => [v.currentSrc, v.duration]);"
        )
        assert len(videos) == 2 * smoke.metrics("landmarks_maze")["k"]
        assert all(src and duration > 0 for src, duration in videos)
        _screenshot(session, "video", tmp_path / "landmarks_videos.png")
        severe = [e for e in console_errors(session) if "favicon" not in e]
        assert not [e for e in severe if ".mp4" in e], severe
    assert _digest(NOTEBOOKS) == before, "the test changed a notebook of the repository"
