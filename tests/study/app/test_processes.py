"""The app as a process: simulated participants under load, a server killed mid-game."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from stratexplain.study.analysis import analyse_measures
from stratexplain.study.db import StudyDatabase
from stratexplain.study.export import export_study
from stratexplain.study.schema import load_study_data
from stratexplain.study.simulate import run_participant, simulate_participants
from tests.study.app.conftest import app_args, running_app


@pytest.mark.slow
def test_simulate_8_participants_4_at_once(
    tmp_path: Path, study_media, socialnav_media, media_dir: Path
) -> None:
    db = tmp_path / "study.db"
    with running_app(db, media_dir, tasks=("maze", "socialnav")) as (proc, url):
        started = time.perf_counter()
        result = simulate_participants(
            url, 8, concurrency=4, seed=0, server_pid=proc.pid, progress=False
        )
        seconds = time.perf_counter() - started
    print(
        f"\nsimulate 8 x 4: {seconds:.1f} s, {result['steps']} steps, step median "
        f"{result['step_median_ms']:.1f} ms, p95 {result['step_p95_ms']:.1f} ms, server peak "
        f"{result['server_peak_rss_mib']:.0f} MiB"
    )
    assert all(r.finished for r in result["runs"])
    assert seconds < 600
    assert result["server_peak_rss_mib"] < 4 * 1024
    data = export_study(db, tmp_path / "study.csv")
    loaded = load_study_data(tmp_path / "study.csv")
    assert len(loaded) == 16 and loaded["finished"].all()
    assert loaded.groupby("task").size().to_dict() == {"maze": 8, "socialnav": 8}
    # The schedule's first two blocks: two participants in each condition.
    assert loaded["condition"].value_counts().tolist() == [4, 4, 4, 4]
    assert (
        loaded["strategy_adherence"].isna().tolist()
        == (loaded["condition"] == "no_explanation").tolist()
    )
    counts = StudyDatabase(db).counts()
    n_games = 8 * (study_media.k + 1 + socialnav_media.k + 1)
    assert counts["games"] == n_games and counts["responses"] == n_games * 7
    assert counts["steps"] == result["steps"]
    analyse_measures(loaded)
    assert set(data["task"]) == {"maze", "socialnav"}
    # The analysis notebook runs unchanged on the export.
    import json

    import papermill

    notebooks = Path(__file__).resolve().parents[3] / "notebooks"
    papermill.execute_notebook(
        str(notebooks / "study_analysis.ipynb"), str(tmp_path / "analysis.ipynb"),
        parameters={"data": str(tmp_path / "study.csv"), "output_dir": str(tmp_path / "out"),
                    "figure_formats": ["png"]},
        cwd=str(notebooks), progress_bar=False,
    )  # fmt: skip
    metrics = json.loads((tmp_path / "out" / "metrics" / "study_analysis.json").read_text())
    assert metrics["synthetic"] is False and metrics["n_rows"] == 16


def test_killed_server_keeps_completed_games_and_the_participant_resumes(
    tmp_path: Path, study_media, media_dir: Path
) -> None:
    db = tmp_path / "study.db"
    with running_app(db, media_dir) as (proc, url):
        left = run_participant(url, "k1", seed=3, stop_at=(1, 5))
        assert left.games == 1 and not left.finished
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    records = StudyDatabase(db)
    games = records.games("k1")
    assert [g["status"] for g in games] == ["done", "playing"]
    first_steps = records.steps(games[0]["id"])
    assert len(first_steps) == games[0]["steps"] and games[0]["success"]
    assert [s["t"] for s in records.steps(games[1]["id"])] == list(range(5))
    assert len(records.responses("k1")) == 7
    with running_app(db, media_dir) as (_proc, url):
        screen = httpx.post(f"{url}/api/start", json={"participant": "k1"}, timeout=60).json()
        assert screen["kind"] == "game" and screen["game"] == games[1]["id"]
        assert screen["view"]["t"] == 5
        rest = run_participant(url, "k1", seed=4)
    assert rest.finished
    after = StudyDatabase(db)
    assert after.steps(games[0]["id"]) == first_steps
    assert [g["status"] for g in after.games("k1")] == ["done"] * 5


def test_app_refuses_a_read_only_database(tmp_path: Path, media_dir: Path) -> None:
    StudyDatabase(tmp_path / "s.db").close()
    url = f"sqlite:///file:{tmp_path / 's.db'}?mode=ro&uri=true"
    cmd = [
        sys.executable,
        "-m",
        "stratexplain.study.app",
        "--db",
        url,
        "--port",
        "1",
        *app_args(media_dir),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "read-only" in done.stderr
