"""Headless Chromium for the study app's scripts: the screenshots and the latency benchmarks.

Debian's ``chromium`` and ``chromedriver`` driven through selenium, as the browser tests do.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import shutil
import time
from typing import Any

__all__ = ["chromium_available", "headless_chromium", "wait_for"]


def chromium_available() -> bool:
    """Whether ``chromium`` and ``chromedriver`` are on the ``PATH``."""
    return bool(shutil.which("chromium") and shutil.which("chromedriver"))


def headless_chromium(width: int, height: int, *arguments: str) -> Any:
    """A selenium session of headless Chromium with a ``width`` x ``height`` window.

    Parameters
    ----------
    width, height : int
        The window's size in pixels.
    *arguments : str
        More command-line switches (e.g. ``"--hide-scrollbars"``).

    Raises
    ------
    RuntimeError
        When Chromium or its driver is not installed.
    """
    if not chromium_available():
        raise RuntimeError(
            "chromium and chromedriver are needed (Debian: apt-get install chromium chromium-driver)"
        )
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = shutil.which("chromium")
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                f"--window-size={width},{height}", *arguments):  # fmt: skip
        options.add_argument(arg)
    return webdriver.Chrome(options=options, service=Service(shutil.which("chromedriver")))


def wait_for(session: Any, script: str, timeout: float = 30.0, interval: float = 0.05) -> Any:
    """Run ``script`` in the page until it returns something truthy; return that.

    Raises
    ------
    RuntimeError
        When ``timeout`` seconds pass first; the message names the script.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = session.execute_script(script)
        if value:
            return value
        time.sleep(interval)
    raise RuntimeError(f"timed out after {timeout} s waiting for: {script}")
