"""The study app scripts' Chromium helpers."""

from __future__ import annotations

import pytest

from stratexplain.study.app.chromium import wait_for


class _Page:
    """A session whose script returns the next of ``values`` each time it is run."""

    def __init__(self, *values: object) -> None:
        self.values = list(values)
        self.runs = 0

    def execute_script(self, script: str) -> object:
        self.runs += 1
        return self.values.pop(0) if self.values else None


def test_wait_for_returns_the_first_truthy_value():
    page = _Page(None, 0, "", "ready", "later")
    assert wait_for(page, "return x", timeout=5, interval=0) == "ready"
    assert page.runs == 4


def test_wait_for_names_the_script_when_it_times_out():
    with pytest.raises(RuntimeError, match=r"timed out after 0.05 s waiting for: return x"):
        wait_for(_Page(), "return x", timeout=0.05, interval=0.01)
