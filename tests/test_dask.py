"""The batch driver on a dask.distributed cluster (``--scheduler``): same outputs as in-process."""

from __future__ import annotations

import importlib.util
import json
import logging
import os
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pandas as pd
import papermill
import pytest

from analysis import cluster as dask_runs
from analysis import run as driver
from stratexplain.robustness import flatten_metrics
from tests.test_run import BODY, make_sandbox

TIMING = ("seconds", "_ms", "_s")


def untimed(metrics):
    """A run's metrics without the wall-clock timings (they differ from run to run)."""
    flat = flatten_metrics(metrics, max_items=10_000)
    return {k: v for k, v in flat.items() if not any(t in k.split(".")[-1] for t in TIMING)}


@pytest.fixture(scope="module")
def scheduler():
    """A LocalCluster of 2 worker processes on 127.0.0.1 (one retry after a worker death)."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.ERROR,
        scheduler_kwargs={"allowed_failures": dask_runs.ALLOWED_FAILURES},
    ) as cluster:
        yield cluster.scheduler_address


@pytest.mark.slow  # a LocalCluster of two processes running two smoke notebooks
def test_smoke_runs_on_the_cluster_match_the_in_process_runs(smoke, scheduler, tmp_path):
    names = ["strategy_clustering", "study_analysis"]
    out = tmp_path / "out"
    outcomes = driver.run_profile(
        "smoke", only=names, output_dir=out, progress=False, scheduler=scheduler
    )
    assert [o.run.name for o in outcomes] == names
    for outcome in outcomes:
        assert outcome.ok, outcome.error
        assert untimed(outcome.metrics) == untimed(smoke.metrics(outcome.run.name))
        local = smoke.output_dir
        # the same files, in the same places, as the in-process run wrote
        assert [p.relative_to(out) for p in driver.run_files(out, outcome.run.name)] == [
            p.relative_to(local) for p in driver.run_files(local, outcome.run.name)
        ]
    assert not (out / ".staging").exists()
    summary = json.loads((out / "run_summary.json").read_text())
    assert [e["run"] for e in summary] == names and all(e["ok"] for e in summary)


@pytest.mark.slow  # a sweep of maze notebooks on the cluster
def test_a_seed_sweep_of_the_maze_on_the_cluster(scheduler, tmp_path):
    out = tmp_path / "out"
    code = driver.main(
        ["--profile", "smoke", "--only", "maze_strategies", "--output-dir", str(out),
         "--sweep", "seed=0:3", "-p", "n_demonstrations=16", "-p", "k_seeds=1",
         "--scheduler", scheduler]
    )  # fmt: skip
    assert code == 0
    table = pd.read_csv(out / "sweeps" / "maze_strategies.csv")
    assert table["run"].tolist() == [f"maze_strategies__seed={s}" for s in range(3)]
    assert table["seed"].tolist() == [0, 1, 2] and table["ok"].all()
    for s in range(3):
        metrics = json.loads((out / "metrics" / f"maze_strategies__seed={s}.json").read_text())
        assert metrics["seed"] == s and table.loc[s, "k"] == metrics["k"]
        assert table.loc[s, "adjusted_rand_index"] == metrics["adjusted_rand_index"]
    # the robustness notebook summarises the sweep table
    papermill.execute_notebook(
        str(driver.NOTEBOOKS / "robustness.ipynb"),
        str(out / "robustness.ipynb"),
        parameters={"sweeps": ["maze_strategies"], "output_dir": str(out),
                    "sweeps_dir": str(out / "sweeps"), "figure_formats": ["png"]},
        kernel_name=driver.KERNEL, progress_bar=False, cwd=str(driver.REPO),
    )  # fmt: skip
    summary = json.loads((out / "metrics" / "robustness.json").read_text())["sweeps"]
    assert summary["maze_strategies"]["runs"] == 3
    assert summary["maze_strategies"]["k_counts"] == {
        str(k): int((table["k"] == k).sum()) for k in sorted(set(table["k"]))
    }
    assert summary["maze_strategies"]["ari_mean"] == pytest.approx(
        table["adjusted_rand_index"].mean()
    )
    assert (out / "figures" / "robustness__k_counts.png").is_file()


KILL = """
import os, signal
if value == 1:
    os.kill(os.getppid(), signal.SIGKILL)  # the kernel's parent: the dask worker
"""


def test_a_worker_that_dies_fails_its_run_only(scheduler, tmp_path, monkeypatch):
    deadly = (
        "runs:\n"
        "  - {name: dies, notebook: kill.ipynb, parameters: {value: 1}}\n"
        "  - {name: lives, notebook: good.ipynb, parameters: {value: 3}}\n"
    )
    notebooks = {"good.ipynb": BODY, "kill.ipynb": KILL + BODY}
    make_sandbox(tmp_path, monkeypatch, notebooks, {"deadly": deadly})
    out = tmp_path / "out"
    (out / "metrics").mkdir(parents=True)
    (out / "metrics" / "dies.json").write_text('{"value": 0}\n')  # from an earlier run
    dies, lives = driver.run_profile("deadly", output_dir=out, progress=False, scheduler=scheduler)
    assert lives.ok and lives.metrics["value"] == 3
    assert not dies.ok
    assert dies.error.startswith("KilledWorker: the worker running this notebook died")
    assert not (out / "metrics" / "dies.json").exists()
    assert json.loads((out / "attic" / "dies" / "metrics" / "dies.json").read_text()) == {
        "value": 0
    }
    assert not (out / ".staging").exists()


@pytest.mark.slow  # solves social-navigation games on the cluster's workers and here
def test_solve_dataset_on_the_cluster_equals_the_local_solve(scheduler):
    from distributed import Client

    from stratexplain.tasks.socialnav import solve_dataset

    settings = {"n": 32, "seed": 3, "scale": 0.3, "progress": False}
    local = solve_dataset(**settings)
    with Client(scheduler) as client:
        client.wait_for_workers(2, timeout=120)  # a worker killed by another test restarts
        spread = solve_dataset(**settings, client=client)
        assert len(client.scheduler_info()["workers"]) == 2
    np.testing.assert_array_equal(np.asarray(spread.latents), np.asarray(local.latents))
    for key in ("xs", "us", "P", "alpha", "iterations", "status", "converged", "player_costs"):
        np.testing.assert_array_equal(spread.extras[key], local.extras[key], err_msg=key)
    assert [t.tolist() for t in spread.trajectories] == [t.tolist() for t in local.trajectories]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(process: subprocess.Popen) -> None:
    """End a process this test started, by its pid (its session, should it leave children)."""
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)


@pytest.fixture(scope="module")
def cli_scheduler(tmp_path_factory):
    """``dask scheduler`` and ``dask worker`` started from the venv's CLI, as anyone deploys Dask:
    in a folder of their own, without this repository on the path."""
    dask = Path(sys.executable).with_name("dask")
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(elsewhere / "dask.log", "w")  # noqa: SIM115 - closed below
    common = {"cwd": elsewhere, "env": env, "stdout": log, "stderr": subprocess.STDOUT,
              "start_new_session": True}  # fmt: skip
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **common
    )
    worker = subprocess.Popen(
        [dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--host", "127.0.0.1",
         "--no-dashboard", "--local-directory", str(elsewhere)], **common,
    )  # fmt: skip
    try:
        from distributed import Client

        with Client(address, timeout=120) as client:
            client.wait_for_workers(1, timeout=120)
            # the worker indeed cannot import this repository's driver
            assert client.run(importlib.util.find_spec, "analysis") == {
                w: None for w in client.scheduler_info()["workers"]
            }
        yield address
    finally:
        stop(worker)
        stop(scheduler)
        log.close()


def test_runs_work_on_a_cluster_started_with_the_dask_cli(cli_scheduler, tmp_path, monkeypatch):
    profile = (
        "runs:\n"
        "  - {name: first, notebook: good.ipynb, parameters: {value: 4}}\n"
        "  - {name: broken, notebook: good.ipynb, parameters: {fail: true}}\n"
        "  - {name: later, notebook: good.ipynb, parameters: {value: 6}, after: [first]}\n"
    )
    make_sandbox(tmp_path, monkeypatch, {"good.ipynb": BODY}, {"cli": profile})
    out = tmp_path / "out"
    first, broken, later = driver.run_profile(
        "cli", output_dir=out, progress=False, scheduler=cli_scheduler
    )
    assert first.ok and first.metrics["value"] == 4, first.error
    assert later.ok and later.metrics["value"] == 6, later.error
    assert not broken.ok and broken.error == "RuntimeError: asked to fail"
    assert (out / "broken.failed.ipynb").is_file()
    assert json.loads((out / "metrics" / "first.json").read_text())["value"] == 4
    assert first.seconds > 0 and not (out / ".staging").exists()


@pytest.mark.notebook
@pytest.mark.slow  # a smoke notebook on the CLI cluster (test_runs_work_on_... covers the CLI)
def test_a_smoke_run_works_on_a_cluster_started_with_the_dask_cli(cli_scheduler, tmp_path):
    (outcome,) = driver.run_profile(
        "smoke", only=["study_analysis"], output_dir=tmp_path, progress=False,
        scheduler=cli_scheduler,
    )  # fmt: skip
    assert outcome.ok, outcome.error
    assert (tmp_path / "metrics" / "study_analysis.json").is_file()


@pytest.fixture
def banner_port():
    """A TCP service on 127.0.0.1 that speaks first, as SSH does."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    stopping = threading.Event()

    def serve():
        server.settimeout(0.2)
        held = []
        while not stopping.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            conn.sendall(b"SSH-2.0-OpenSSH_9.6p1 Ubuntu-3ubuntu13.5\r\n")
            held.append(conn)
        for conn in held:
            conn.close()

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield server.getsockname()[1]
    stopping.set()
    thread.join(timeout=5)
    server.close()


def test_a_scheduler_address_that_is_not_dask_is_one_line(banner_port, tmp_path, capsys):
    code = driver.main(
        ["--profile", "smoke", "--only", "study_analysis", "--output-dir", str(tmp_path),
         "--scheduler", f"tcp://127.0.0.1:{banner_port}"]
    )  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("python -m analysis.run: error: --scheduler:")
    assert "expected" in err and "Traceback" not in err
