"""The study app scripts' helpers: Chromium, and the server's memory sampler."""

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


def test_the_memory_sampler_records_a_live_process_and_stops():
    import os
    import threading

    from stratexplain.study.simulate import sample_peak_memory

    stop, peak = threading.Event(), [0]
    sampler = threading.Thread(target=sample_peak_memory, args=(os.getpid(), stop, peak, 0.01))
    sampler.start()
    threading.Event().wait(0.1)
    stop.set()
    sampler.join(timeout=5)
    assert not sampler.is_alive() and peak[0] > 10 * 2**20  # this Python process's RSS
