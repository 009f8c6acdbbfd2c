"""The driver when things go wrong: outputs that survive, one driver per folder, one-line errors.

Each test's input is a reproduction from a hostile-user review of ``python -m analysis.run``.
"""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from analysis import folder_lock
from analysis import run as driver
from tests.test_run import BODY, make_sandbox

PROFILE = (
    "defaults: {value: 2}\n"
    "runs:\n"
    "  - {name: first, notebook: good.ipynb}\n"
    "  - {name: third, notebook: good.ipynb, parameters: {value: 5}}\n"
)


@pytest.fixture()
def sandbox(tmp_path, monkeypatch):
    return make_sandbox(tmp_path, monkeypatch, {"good.ipynb": BODY}, {"mini": PROFILE})


def earlier_outputs(out):
    """Outputs of ``first`` as an earlier run left them."""
    files = {
        out / "first.ipynb": "{}",
        out / "metrics" / "first.json": '{"value": 0}\n',
        out / "tables" / "first__values.csv": "value\n0\n",
        out / "figures" / "first__plot.png": "old figure",
    }
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return {path: text for path, text in files.items()}


def one_line(err: str) -> bool:
    """Whether stderr holds one line of news (besides the progress bar, when it had started)."""
    lines = [line for line in err.splitlines() if line.strip() and "notebook/s" not in line]
    return len(lines) == 1 and lines[0].startswith(driver.PROG) and "Traceback" not in err


def test_outputs_that_cannot_be_installed_leave_the_old_ones_and_a_failure(sandbox, monkeypatch):
    """tables/ read-only (another user's file on a shared file system): the rerun once deleted
    the old outputs, failed moving the new ones in, and the summary still said ok."""
    out = sandbox / "out"
    old = earlier_outputs(out)
    replace = os.replace
    tables = str(out / "tables")

    def read_only_tables(src, dst):
        if str(src).startswith(tables) or str(dst).startswith(tables):
            raise PermissionError(13, "Permission denied", str(dst))
        replace(src, dst)

    monkeypatch.setattr(os, "replace", read_only_tables)
    (outcome,) = driver.run_profile("mini", only=["first"], output_dir=out, progress=False)
    assert not outcome.ok
    assert "could not be installed" in outcome.error and "Permission denied" in outcome.error
    for path, text in old.items():
        assert path.read_text() == text, f"{path.name} is not the earlier output"
    assert not list((out / "tables").glob("*.csv.*")) and len(list(out.rglob("first__*"))) == 2
    (entry,) = json.loads((out / "run_summary.json").read_text())
    assert entry["ok"] is False and (out / entry["output"]).is_file()
    assert entry["output"] == "first.failed.ipynb"
    assert not (out / ".staging").exists()


def test_a_failed_install_midway_puts_everything_back(tmp_path, monkeypatch):
    """The new files move in one by one: when the third fails, the two moved go back out."""
    from analysis.staging import install

    out, staging = tmp_path / "out", tmp_path / "out" / ".staging" / "first"
    old = earlier_outputs(out)
    new = {"first.ipynb": "new nb", "metrics/first.json": "{}", "media/first__a.mp4": "v",
           "tables/first__values.csv": "value\n9\n"}  # fmt: skip
    for name, text in new.items():
        (staging / name).parent.mkdir(parents=True, exist_ok=True)
        (staging / name).write_text(text)
    replace, calls = os.replace, []

    def third_fails(src, dst):
        calls.append(dst)
        if len(calls) == len(old) + 3:
            raise OSError(28, "No space left on device", str(dst))
        replace(src, dst)

    monkeypatch.setattr(os, "replace", third_fails)
    with pytest.raises(OSError, match="No space left"):
        install(staging, out, "first")
    for path, text in old.items():
        assert path.read_text() == text
    assert not (out / "media").exists() or not list((out / "media").iterdir())
    assert sorted(p.relative_to(staging).as_posix() for p in staging.rglob("*") if p.is_file()) \
        == sorted(new)  # fmt: skip


def test_a_second_driver_on_the_folder_exits_2_naming_the_holder(sandbox, capsys):
    """Two drivers (or --only X beside make reproduce) once both failed and sent good outputs to
    the attic, the summary naming a .failed.ipynb that did not exist."""
    out = sandbox / "out"
    out.mkdir()
    old = earlier_outputs(out)
    with folder_lock.holding(out):
        code = driver.main(["--profile", "mini", "--output-dir", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and one_line(err)
    assert f"pid {os.getpid()}, started " in err and "--wait" in err
    for path, text in old.items():
        assert path.read_text() == text
    assert not (out / "run_summary.json").exists() and not (out / "attic").exists()


def test_wait_waits_for_the_holder(sandbox):
    out = sandbox / "out"
    out.mkdir()
    released = []

    def hold_a_while():
        with folder_lock.holding(out):
            held.set()
            time.sleep(2)
            released.append(time.monotonic())

    held = threading.Event()
    holder = threading.Thread(target=hold_a_while)
    holder.start()
    assert held.wait(60)
    (outcome,) = driver.run_profile("mini", only=["first"], output_dir=out, progress=False,
                                    wait=True)  # fmt: skip
    holder.join()
    assert outcome.ok and released and out.joinpath("metrics", "first.json").is_file()


def test_an_output_dir_that_is_a_file_is_one_line(sandbox, capsys):
    path = sandbox / "a_file"
    path.write_text("not a folder")
    assert driver.main(["--profile", "mini", "--output-dir", str(path)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "which is a file; expected a folder" in err


def test_an_output_dir_that_cannot_be_written_is_one_line(sandbox, capsys, monkeypatch):
    out = sandbox / "out"
    out.mkdir()

    def refused(path, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(folder_lock, "open", refused, raising=False)
    assert driver.main(["--profile", "mini", "--output-dir", str(out)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "cannot be written (PermissionError: Permission denied)" in err


def test_ctrl_c_is_one_line_and_leaves_no_staging(sandbox, capsys, monkeypatch):
    out = sandbox / "out"
    old = earlier_outputs(out)

    def interrupted(run, staging, params):
        if run.name != "first":  # a run still going when the first is interrupted
            time.sleep(0.5)
        staging.mkdir(parents=True, exist_ok=True)
        (staging / f"{run.name}.ipynb").write_text("{}")
        raise KeyboardInterrupt

    monkeypatch.setattr(driver, "stage", interrupted)
    code = driver.main(["--profile", "mini", "--output-dir", str(out)])
    err = capsys.readouterr().err
    assert code == driver.INTERRUPTED == 130
    assert one_line(err) and "interrupted" in err
    time.sleep(1.0)  # what a run still going would write has been written by now
    assert not (out / ".staging").exists()
    for path, text in old.items():
        assert path.read_text() == text


KERNEL_LOGS = (
    """
get_ipython().kernel.log.error("KeyboardInterrupt caught in kernel.")
"""
    + BODY
)


def test_the_kernels_own_log_stays_out_of_the_drivers_output(tmp_path, monkeypatch, capfd):
    """make reproduce printed '[IPKernelApp] ERROR | KeyboardInterrupt caught in kernel.' (the
    kernel manager interrupts a kernel as it shuts it down) on a run that succeeded."""
    profile = "runs:\n  - {name: logs, notebook: logs.ipynb}\n"
    make_sandbox(tmp_path, monkeypatch, {"logs.ipynb": KERNEL_LOGS}, {"logs": profile})
    (outcome,) = driver.run_profile("logs", output_dir=tmp_path / "out", progress=False)
    assert outcome.ok, outcome.error
    captured = capfd.readouterr()
    assert "KeyboardInterrupt caught" not in captured.err + captured.out


@pytest.mark.parametrize("values", ["1,01", "1,1", "1,1.0", "a,b,a"])
def test_a_sweep_naming_one_value_twice_is_one_line(sandbox, capsys, values):
    code = driver.main(["--profile", "mini", "--output-dir", str(sandbox / "o"),
                        "--sweep", f"seed={values}"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and one_line(err) and "twice; expected distinct values" in err
    assert not (sandbox / "o").exists()


def test_a_profile_sweep_naming_one_value_twice_is_refused(tmp_path, monkeypatch):
    profile = "runs:\n  - {name: s, notebook: good.ipynb, sweep: {seed: [1, 2, 1]}}\n"
    make_sandbox(tmp_path, monkeypatch, {"good.ipynb": BODY}, {"dup": profile})
    with pytest.raises(ValueError, match=r"runs\[0\].sweep.seed: got \[1, 2, 1\].*twice"):
        driver.load_profile("dup")


def test_jobs_must_be_a_positive_integer(sandbox, capsys):
    assert driver.main(["--profile", "mini", "--jobs", "0"]) == 2
    assert one_line(capsys.readouterr().err)


def test_a_kernel_that_dies_before_starting_is_started_again(tmp_path, monkeypatch):
    import papermill

    from analysis import staging

    calls = []

    def execute(**arguments):
        calls.append(arguments["output_path"])
        if len(calls) < staging.KERNEL_START_ATTEMPTS:
            raise RuntimeError("Kernel died before replying to kernel_info")
        Path(arguments["output_path"]).write_text("{}")

    monkeypatch.setattr(papermill, "execute_notebook", execute)
    monkeypatch.setattr(
        staging, "notebook_arguments", lambda run, out, params: {"output_path": out}
    )
    ok, _, error = staging.stage(SimpleNamespace(name="run"), tmp_path / "staging", {})
    assert (ok, error) == (True, "")
    assert len(calls) == staging.KERNEL_START_ATTEMPTS


def test_a_kernel_that_keeps_dying_or_a_failing_cell_is_a_failure(tmp_path, monkeypatch):
    import papermill

    from analysis import staging

    calls = []

    def dies(**arguments):
        calls.append(1)
        raise RuntimeError("Kernel died before replying to kernel_info")

    monkeypatch.setattr(papermill, "execute_notebook", dies)
    monkeypatch.setattr(
        staging, "notebook_arguments", lambda run, out, params: {"output_path": out}
    )
    ok, _, error = staging.stage(SimpleNamespace(name="run"), tmp_path / "staging", {})
    assert not ok and "kernel_info" in error
    assert len(calls) == staging.KERNEL_START_ATTEMPTS

    calls.clear()

    def cell_fails(**arguments):
        calls.append(1)
        raise RuntimeError("a cell raised")

    monkeypatch.setattr(papermill, "execute_notebook", cell_fails)
    ok, _, error = staging.stage(SimpleNamespace(name="run"), tmp_path / "staging", {})
    assert not ok and len(calls) == 1  # a run that started is never run twice
