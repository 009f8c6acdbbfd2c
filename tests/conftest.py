"""Shared fixtures: the smoke profile's notebook runs, executed once per test session, and one
headless Chromium for the browser tests."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from analysis.run import Outcome, load_profile, run_profile
from tests.browser import SharedChromium


class SmokeRuns:
    """Executes smoke-profile runs on first use and keeps their outcomes."""

    def __init__(self, output_dir: Path) -> None:
        self.output_dir = output_dir
        self._outcomes: dict[str, Outcome] = {}

    def outcome(self, run_name: str) -> Outcome:
        if run_name not in self._outcomes:
            (result,) = run_profile(
                "smoke", only=[run_name], output_dir=self.output_dir, progress=False
            )
            self._outcomes[run_name] = result
        return self._outcomes[run_name]

    def metrics(self, run_name: str) -> dict[str, Any]:
        """The metrics JSON of a successful run (fails the test, with the error, otherwise)."""
        result = self.outcome(run_name)
        if not result.ok:
            pytest.fail(f"notebook run {run_name!r} failed: {result.error}")
        return result.metrics


@pytest.fixture(scope="session")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> SmokeRuns:
    return SmokeRuns(tmp_path_factory.mktemp("smoke_output"))


def smoke_run_names() -> list[str]:
    _, runs = load_profile("smoke")
    return [r.name for r in runs]


@pytest.fixture(scope="session")
def chromium() -> Iterator[SharedChromium]:
    """The test session's one headless Chromium (started by the first browser test)."""
    shared = SharedChromium()
    yield shared
    shared.close()


@pytest.fixture
def browser(chromium: SharedChromium):
    """The shared headless Chromium, reset for this test: a blank 1280 x 1000 window, the console
    log drained (skips, or fails under CI, without Chromium; see ``tests/browser.py``)."""
    return chromium.session()
