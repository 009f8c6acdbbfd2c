"""Shared fixtures: the smoke profile's notebook runs, executed once per test session, and one
headless Chromium for the browser tests."""

from __future__ import annotations

import os

# One thread per BLAS and OpenMP pool, for this process and the notebooks, servers and workers it
# starts (unless set already): the tests' inputs are small, and on a busy 2-core machine threads
# that spin waiting for a core made a t-SNE of 120 points take seconds (docs/development.md).
# Set before numpy, scipy or scikit-learn load their thread pools.
for _pool in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_pool, "1")

from collections.abc import Iterator  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import pytest  # noqa: E402

from analysis.run import Outcome, load_profile, run_profile  # noqa: E402
from tests.browser import SharedChromium  # noqa: E402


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


DEFAULT_SMOKE_RUNS = ("strategy_clustering", "study_analysis", "landmarks_maze")
"""The smoke runs ``make test`` executes (the report's and the JupyterLab test's): the method on
synthetic data, the study's statistics, the maze's landmarks and videos. Tests of the other runs
are marked ``slow`` (``make test-all`` and CI run them)."""


def smoke_run_params() -> list:
    """The smoke runs' names for ``parametrize``, those not in :data:`DEFAULT_SMOKE_RUNS` slow."""
    return [
        name if name in DEFAULT_SMOKE_RUNS else pytest.param(name, marks=pytest.mark.slow)
        for name in smoke_run_names()
    ]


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
