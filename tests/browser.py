"""Headless Chromium for the tests marked ``browser``.

The browser is Debian's ``chromium`` with ``chromium-driver``, driven by selenium. Where they
are missing the tests are skipped with the command that installs them, except under CI
(``CI=true``), where a missing browser is a failure: ``.ci/run`` installs it.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from selenium import webdriver

INSTALL = "apt-get install -y chromium chromium-driver"


def _binaries() -> tuple[str, str] | None:
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    return (browser, driver) if browser and driver else None


def require_chromium() -> tuple[str, str]:
    """Paths of the browser and its driver; skips (fails under CI) when either is missing."""
    found = _binaries()
    if found is None:
        message = f"headless Chromium not found; install it with `{INSTALL}`"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(message)
        pytest.skip(message)
    return found


@contextmanager
def headless_chromium(width: int = 1280, height: int = 1000) -> Iterator[webdriver.Chrome]:
    """A headless Chromium session that records the console; quits on exit."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser, driver = require_chromium()
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for arg in (
        "--headless=new",
        "--no-sandbox",
        "--disable-dev-shm-usage",
        "--disable-gpu",
        f"--window-size={width},{height}",
        "--allow-file-access-from-files",
        "--autoplay-policy=no-user-gesture-required",
    ):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    session = webdriver.Chrome(options=options, service=Service(executable_path=driver))
    try:
        yield session
    finally:
        session.quit()


class SharedChromium:
    """One headless Chromium for every browser test of a test session, started on first use.

    :meth:`session` hands it out reset (a blank page, the window at ``width`` x ``height``, the
    console log drained), and starts a new one when the last test left it dead.
    """

    def __init__(self) -> None:
        self._stack: ExitStack | None = None
        self._session: webdriver.Chrome | None = None

    def session(self, width: int = 1280, height: int = 1000) -> webdriver.Chrome:
        if self._session is not None:
            try:
                self._session.get("about:blank")
            except Exception:  # a crashed browser or driver: start a new one
                self.close()
        if self._session is None:
            self._stack = ExitStack()
            self._session = self._stack.enter_context(headless_chromium(width, height))
        self._session.set_window_size(width, height)
        self._session.get_log("browser")
        return self._session

    def close(self) -> None:
        stack, self._stack, self._session = self._stack, None, None
        if stack is not None:
            try:
                stack.close()
            except Exception:  # quitting a browser that is already gone
                pass


def console_errors(session) -> list[str]:
    """The console's SEVERE entries since the last call."""
    return [e["message"] for e in session.get_log("browser") if e.get("level") == "SEVERE"]


def save_screenshot(session, path: Path) -> Path:
    """Saves a PNG screenshot of the page (the whole page's height) and returns its path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    height = session.execute_script("return document.documentElement.scrollHeight")
    width = session.get_window_size()["width"]
    session.set_window_size(width, min(max(int(height), 600), 8000))
    session.save_screenshot(str(path))
    return path
