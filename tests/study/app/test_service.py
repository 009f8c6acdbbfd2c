"""The app's API in-process: screens in order, bad input, resume, measures and export."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from starlette.testclient import TestClient

from stratexplain.study.app.server import StudyService, create_app
from stratexplain.study.db import StudyDatabase
from stratexplain.study.export import export_study
from stratexplain.study.measures import game_table
from stratexplain.study.schema import FLUENCY_COLUMNS, load_study_data
from stratexplain.tasks.maze import study as maze_study


def _to_game(client: TestClient, pid: str) -> dict:
    screen = client.post("/api/start", json={"participant": pid}).json()
    screen = client.post(
        f"/api/participant/{pid}/consent", json={"position": 0, "agree": True}
    ).json()
    assert screen["kind"] == "explanation"
    screen = client.post(f"/api/participant/{pid}/next", json={"position": 1}).json()
    assert screen["kind"] == "game"
    return screen


def _play(
    client: TestClient,
    service: StudyService,
    pid: str,
    screen: dict,
    seed: int = 0,
    steps: int | None = None,
) -> dict:
    """Play the game on ``screen`` with a simulated follower of the robot's cluster."""
    explained = service.db.game(screen["game"])["explained"]
    player = maze_study.simulated_player(service.landmarks["maze"], explained, "follower", seed)
    view, n = screen["view"], 0
    while not view["done"] and (steps is None or n < steps):
        action = player.act(view["state"], view["t"])
        reply = client.post(
            f"/api/participant/{pid}/step",
            json={"game": screen["game"], "t": view["t"], "action": action},
        ).json()
        player.observe(reply["state"], reply["robot_action"], reply["next_state"], reply["t"])
        view, n = reply["view"], n + 1
        if reply["done"]:
            return reply["screen"]
    return {"view": view}


def test_a_participant_goes_through_part_1_and_it_is_recorded(service: StudyService) -> None:
    client = TestClient(create_app(service))
    screen = _to_game(client, "p1")
    after = _play(client, service, "p1", screen)
    assert after["kind"] == "questionnaire" and set(after["items"]) == set(FLUENCY_COLUMNS)
    game = service.db.game(screen["game"])
    assert game["status"] == "done" and game["success"]
    steps = service.db.steps(screen["game"])
    assert [s["t"] for s in steps] == list(range(game["steps"]))
    # Each step's state is the previous step's next state: the records are one game.
    assert all(a["next_state"] == b["state"] for a, b in zip(steps, steps[1:], strict=False))
    answers = {c: 5 for c in FLUENCY_COLUMNS}
    nxt = client.post(
        "/api/participant/p1/answers", json={"position": after["position"], "answers": answers}
    ).json()
    assert nxt["kind"] == "explanation" and nxt["part"] == 2
    assert len(service.db.responses("p1")) == 7


def test_out_of_order_messages_are_refused_with_the_current_screen(service: StudyService) -> None:
    client = TestClient(create_app(service))
    screen = _to_game(client, "p2")
    ok = client.post("/api/participant/p2/step", json={"game": screen["game"], "t": 0, "action": 4})
    assert ok.status_code == 200
    again = client.post(
        "/api/participant/p2/step", json={"game": screen["game"], "t": 0, "action": 4}
    )
    assert again.status_code == 409
    assert "out of order" in again.json()["error"] and again.json()["screen"]["view"]["t"] == 1
    wrong_game = client.post("/api/participant/p2/step", json={"game": 999, "t": 1, "action": 4})
    assert wrong_game.status_code == 409 and "game 999" in wrong_game.json()["error"]
    stale = client.post("/api/participant/p2/next", json={"position": 1})
    assert stale.status_code == 409 and "screen 2" in stale.json()["error"]
    bad = client.post(
        "/api/participant/p2/step", json={"game": screen["game"], "t": 1, "action": 9}
    )
    assert bad.status_code == 400 and "action: got 9" in bad.json()["error"]
    assert service.db.counts()["steps"] == 1


def test_bad_answers_and_unknown_participants(service: StudyService) -> None:
    client = TestClient(create_app(service))
    assert client.post("/api/participant/nobody/next", json={"position": 0}).status_code == 404
    assert client.post("/api/start", json={"participant": "no spaces"}).status_code == 400
    client.post("/api/start", json={"participant": "p3"})
    refused = client.post("/api/participant/p3/consent", json={"position": 0, "agree": False})
    assert refused.status_code == 400 and "agree" in refused.json()["error"]


def test_finished_participant_cannot_start_again(service: StudyService) -> None:
    client = TestClient(create_app(service))
    screen = client.post("/api/start", json={"participant": "p4"}).json()
    plan = service.db.participant("p4")["plan"]
    while screen["kind"] != "done":
        pos, kind = screen["position"], screen["kind"]
        if kind == "consent":
            screen = client.post(
                "/api/participant/p4/consent", json={"position": pos, "agree": True}
            ).json()
        elif kind == "explanation":
            screen = client.post("/api/participant/p4/next", json={"position": pos}).json()
        elif kind == "game":
            screen = _play(client, service, "p4", screen, seed=pos)
        else:
            answers = {
                c: int(v) for c, v in zip(FLUENCY_COLUMNS, [6, 5, 5, 2, 6, 3, 6], strict=True)
            }
            screen = client.post(
                "/api/participant/p4/answers", json={"position": pos, "answers": answers}
            ).json()
    assert screen["position"] == len(plan) - 1
    again = client.post("/api/start", json={"participant": "p4"})
    assert again.status_code == 409 and "already finished" in again.json()["error"]


def test_a_new_service_rebuilds_the_game_from_its_steps(service: StudyService, study_media) -> None:
    client = TestClient(create_app(service))
    screen = _to_game(client, "p5")
    left = _play(client, service, "p5", screen, steps=6)
    # A new process on the same database: the game is replayed from the recorded steps.
    fresh = StudyService(StudyDatabase(service.db.url), {"maze": study_media}, seed=0)
    resumed = TestClient(create_app(fresh)).post("/api/start", json={"participant": "p5"}).json()
    assert resumed["kind"] == "game" and resumed["game"] == screen["game"]
    assert resumed["view"] == left["view"]
    original = service.live[screen["game"]]
    rebuilt = fresh.live[screen["game"]]
    np.testing.assert_allclose(rebuilt.robot.belief, original.robot.belief)
    assert rebuilt.robot.pointers == original.robot.pointers


def test_locked_database_answers_503_and_the_move_can_be_pressed_again(
    service: StudyService,
) -> None:
    import sqlite3

    service.db.close()
    service.db = StudyDatabase(service.db.url, busy_timeout=0.2)
    client = TestClient(create_app(service))
    screen = _to_game(client, "p6")
    path = service.db.url.replace("sqlite:///", "")
    locker = sqlite3.connect(path, isolation_level=None)
    locker.execute("BEGIN EXCLUSIVE")
    refused = client.post(
        "/api/participant/p6/step", json={"game": screen["game"], "t": 0, "action": 4}
    )
    locker.execute("ROLLBACK")
    locker.close()
    assert refused.status_code == 503
    assert "not saved" in refused.json()["error"] and "locked" in refused.json()["operator"]
    again = client.post(
        "/api/participant/p6/step", json={"game": screen["game"], "t": 0, "action": 4}
    )
    assert again.status_code == 200 and again.json()["t"] == 0
    assert [s["t"] for s in service.db.steps(screen["game"])] == [0]


def test_measures_and_export_follow_the_records(service: StudyService, tmp_path: Path) -> None:
    client = TestClient(create_app(service))
    screen = _to_game(client, "p7")
    after = _play(client, service, "p7", screen)
    answers = {c: v for c, v in zip(FLUENCY_COLUMNS, [7, 6, 5, 1, 6, 2, 7], strict=True)}
    client.post(
        "/api/participant/p7/answers", json={"position": after["position"], "answers": answers}
    )
    games = game_table(service.db)
    first = games.iloc[0]
    assert first["duration"] == pytest.approx(first["ended_at"] - first["started_at"])
    # The strategy a game played is read from its states and the landmarks, not from the plan.
    states = [service.db.steps(int(first["id"]))[0]["state"]]
    states += [s["next_state"] for s in service.db.steps(int(first["id"]))]
    assert first["played"] == maze_study.played_cluster(states, service.landmarks["maze"])
    data = export_study(service.db, tmp_path / "study.csv")
    loaded = load_study_data(tmp_path / "study.csv")
    assert (
        len(loaded) == 1
        and loaded["condition"].iloc[0] == service.db.participant("p7")["condition"]
    )
    assert loaded["task_duration_first_game"].iloc[0] == pytest.approx(first["duration"])
    assert loaded[list(FLUENCY_COLUMNS)].iloc[0].tolist() == [7, 6, 5, 1, 6, 2, 7]
    # Parts 2 and 3 are not played yet: their measures are empty, not zero.
    assert pd.isna(loaded["new_partner_duration"].iloc[0]) and pd.isna(
        loaded["strategies_explored"].iloc[0]
    )
    assert not data["finished"].iloc[0]


def test_export_command_line(service: StudyService, tmp_path: Path, capsys) -> None:
    from stratexplain.study.export import main

    assert main([str(tmp_path / "none.db"), "-o", str(tmp_path / "x.csv")]) == 2
    assert "expected an existing study database" in capsys.readouterr().err
    client = TestClient(create_app(service))
    _play(client, service, "p8", _to_game(client, "p8"))
    path = service.db.url.replace("sqlite:///", "")
    assert main([path, "-o", str(tmp_path / "study.csv")]) == 0
    assert load_study_data(tmp_path / "study.csv")["participant"].tolist() == ["p8"]
    assert main([path, "-o", str(tmp_path / "done.csv"), "--finished-only"]) == 0
    assert pd.read_csv(tmp_path / "done.csv").empty
