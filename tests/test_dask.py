"""The batch driver on a dask.distributed cluster (``--scheduler``): same outputs as in-process."""

from __future__ import annotations

import json
import logging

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
