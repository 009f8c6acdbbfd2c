"""The driver's start order: longest chain first, dependants as soon as their runs finish."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import pytest

from analysis import run as driver
from analysis.scheduling import (
    chain_seconds,
    check_expected_seconds,
    expected_seconds,
    start_order,
)
from analysis.staging import Outcome, Run


def fake(name: str, after: tuple[str, ...] = (), base: str = "") -> Run:
    return Run(name, Path(f"{name}.ipynb"), {}, after=after, base=base)


# The paper profile's shape: two runs wait for socialnav_strategies.
PAPER = [
    fake("strategy_clustering"),
    fake("study_analysis"),
    fake("maze_strategies"),
    fake("landmarks_maze"),
    fake("explanation_text"),
    fake("socialnav_strategies"),
    fake("explanation_text_socialnav", after=("socialnav_strategies",)),
    fake("robot_partner"),
    fake("landmarks_socialnav", after=("socialnav_strategies",)),
]
SECONDS = {
    "strategy_clustering": 11, "study_analysis": 9, "maze_strategies": 25, "landmarks_maze": 30,
    "explanation_text": 15, "socialnav_strategies": 119, "explanation_text_socialnav": 50,
    "robot_partner": 72, "landmarks_socialnav": 75,
}  # fmt: skip


def test_a_chain_counts_its_longest_branch():
    chain = chain_seconds(PAPER, SECONDS)
    assert chain["socialnav_strategies"] == 119 + 75
    assert chain["landmarks_socialnav"] == 75
    assert chain["robot_partner"] == 72
    order = [r.name for r in start_order(PAPER, SECONDS)]
    assert order[:3] == ["socialnav_strategies", "landmarks_socialnav", "robot_partner"]
    assert order[-1] == "study_analysis"


def test_nothing_known_keeps_the_profile_order():
    seconds = expected_seconds(PAPER)
    assert set(seconds.values()) == {0.0}
    assert start_order(PAPER, seconds) == PAPER


def test_recorded_over_declared_and_the_mean_for_the_rest():
    log = [
        {"run": "robot_partner", "seconds": 70.0},
        {"run": "landmarks_maze", "seconds": 20.0},
        {"run": "../../evil", "seconds": "x"},
    ]
    seconds = expected_seconds(PAPER, log, {"robot_partner": 5.0, "socialnav_strategies": 110.0})
    assert seconds["robot_partner"] == 70.0
    assert seconds["socialnav_strategies"] == 110.0
    assert seconds["study_analysis"] == pytest.approx((70 + 20 + 110) / 3)


def test_a_sweep_run_takes_its_entry_s_time_and_waits_as_a_whole():
    runs = [fake("k__seed=0", base="k"), fake("k__seed=1", base="k"), fake("table", after=("k",)),
            fake("short")]  # fmt: skip
    seconds = expected_seconds(runs, [{"run": "k", "seconds": 10}, {"run": "short", "seconds": 15}])
    assert seconds["k__seed=0"] == seconds["k__seed=1"] == 10
    chain = chain_seconds(runs, {**seconds, "table": 30})
    assert chain["k__seed=0"] == chain["k__seed=1"] == 40
    assert [r.name for r in start_order(runs, {**seconds, "table": 30})][:2] == [
        "k__seed=0", "k__seed=1"]  # fmt: skip


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([1, 2], "expected a mapping"),
        ({"nope": 3}, "got the run 'nope'"),
        ({"a": -1}, "expected seconds >= 0"),
        ({"a": True}, "expected seconds >= 0"),
        ({"a": float("nan")}, "expected seconds >= 0"),
    ],
)
def test_bad_expected_seconds_are_refused(value, message):
    with pytest.raises(ValueError, match=message):
        check_expected_seconds("p", value, ["a"])


def test_run_in_threads_fills_a_free_slot_with_the_longest_ready_chain():
    """Fake runs that finish when the test says: which run starts at each finish."""
    runs = [fake("c"), fake("d"), fake("a"), fake("b", after=("a",))]
    order = start_order(runs, {"a": 1, "b": 10, "c": 3, "d": 2})
    assert [r.name for r in order] == ["a", "b", "c", "d"]
    started: list[str] = []
    release = {r.name: threading.Event() for r in runs}
    lock = threading.Lock()

    def one(run: Run) -> Outcome:
        with lock:
            started.append(run.name)
        assert release[run.name].wait(10)
        return Outcome(run, True, 0.0, Path(f"{run.name}.ipynb"))

    finished: list[str] = []
    driver_thread = threading.Thread(
        target=driver.run_in_threads,
        args=(order, 2, one, lambda o: finished.append(o.run.name)),
        daemon=True,
    )
    driver_thread.start()

    def wait_started(n: int) -> list[str]:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            with lock:
                if len(started) >= n:
                    return list(started)
            time.sleep(0.005)
        raise AssertionError(f"only {started} started")

    assert sorted(wait_started(2)) == ["a", "c"]  # b waits for a; c's chain beats d's
    release["a"].set()
    assert wait_started(3)[2] == "b"  # a's dependant takes a's slot at once
    time.sleep(0.05)
    assert len(started) == 3  # both slots busy: d waits
    release["c"].set()
    assert wait_started(4)[3] == "d"
    release["b"].set()
    release["d"].set()
    driver_thread.join(10)
    assert not driver_thread.is_alive()
    assert finished[:2] == ["a", "c"] and sorted(finished) == ["a", "b", "c", "d"]


NOTE = """
from stratexplain.outputs import Outputs
Outputs(output_dir, run_name).metrics({"value": value})
"""


def test_the_driver_starts_by_the_run_log_s_durations(tmp_path, monkeypatch):
    """The runs start by the durations recorded in the output folder, not the profile's order."""
    from tests.test_run import make_sandbox

    profile = (
        "runs:\n"
        "  - {name: slow, notebook: note.ipynb}\n"
        "  - {name: quick, notebook: note.ipynb}\n"
        "  - {name: after_quick, notebook: note.ipynb, after: [quick]}\n"
        "expected_seconds: {slow: 5}\n"
    )
    make_sandbox(tmp_path, monkeypatch, {"note.ipynb": NOTE}, {"mini": profile})
    output = tmp_path / "out"
    output.mkdir()  # a run log says quick + after_quick is the longer chain
    (output / driver.SUMMARY).write_text(
        json.dumps([{"run": "quick", "seconds": 3.0}, {"run": "after_quick", "seconds": 4.0}])
    )
    order = []
    real = driver.run_in_threads

    def spy(runs, jobs, one, done):
        order.extend(r.name for r in runs)
        return real(runs, jobs, one, done)

    monkeypatch.setattr(driver, "run_in_threads", spy)
    outcomes = driver.run_profile(
        "mini", output_dir=output, progress=False, jobs=2, overrides={"value": 3}
    )
    assert all(o.ok for o in outcomes) and all(o.metrics == {"value": 3} for o in outcomes)
    assert order == ["quick", "slow", "after_quick"]  # quick's chain (7 s) over slow's 5 s
    # the run log now holds this run's own durations, in the profile's order
    assert [e["run"] for e in driver.read_summary(output)] == ["slow", "quick", "after_quick"]


def test_a_profile_s_bad_expected_seconds_is_a_bad_request(tmp_path, monkeypatch, capsys):
    from tests.test_run import make_sandbox

    profile = "runs:\n  - {name: one, notebook: note.ipynb}\nexpected_seconds: {two: 3}\n"
    make_sandbox(tmp_path, monkeypatch, {"note.ipynb": NOTE}, {"mini": profile})
    assert driver.main(["--profile", "mini", "--output-dir", str(tmp_path / "o")]) == 2
    assert "expected_seconds: got the run 'two'" in capsys.readouterr().err
