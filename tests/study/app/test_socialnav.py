"""Social navigation in the study app: a game through the API, resume, bad input, measures, a
short browser game with held keys."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from starlette.testclient import TestClient

from stratexplain.study.app.server import StudyService, create_app
from stratexplain.study.db import StudyDatabase
from stratexplain.study.export import export_study
from stratexplain.study.measures import game_table, study_measures
from stratexplain.study.schema import FLUENCY_COLUMNS, load_study_data
from stratexplain.tasks.socialnav import study as sn
from stratexplain.tasks.socialnav.game import NOMINAL
from stratexplain.tasks.socialnav.partner import unicycle_step


@pytest.fixture
def nav_service(tmp_path: Path, socialnav_media) -> StudyService:
    return StudyService(StudyDatabase(tmp_path / "nav.db"), {"socialnav": socialnav_media}, seed=0)


def _to_game(client: TestClient, pid: str) -> dict:
    client.post("/api/start", json={"participant": pid})
    client.post(f"/api/participant/{pid}/consent", json={"position": 0, "agree": True})
    screen = client.post(f"/api/participant/{pid}/next", json={"position": 1}).json()
    assert screen["kind"] == "game" and screen["task"] == "socialnav"
    return screen


def _play(client, service, pid, screen, cluster=None, steps=None, seed=0) -> dict:
    game = service.db.game(screen["game"])
    cluster = game["explained"] if cluster is None else cluster
    player = sn.simulated_player(service.landmarks["socialnav"], cluster, "follower", seed)
    view, n = screen["view"], 0
    while not view["done"] and (steps is None or n < steps):
        reply = client.post(
            f"/api/participant/{pid}/step",
            json={"game": screen["game"], "t": view["t"], "action": player.act(view["state"], view["t"])},
        ).json()  # fmt: skip
        view, n = reply["view"], n + 1
        if reply["done"]:
            return reply["screen"]
    return {"view": view}


def test_a_socialnav_game_through_the_api_is_recorded_tick_by_tick(nav_service) -> None:
    client = TestClient(create_app(nav_service))
    screen = _to_game(client, "n1")
    assert screen["view"]["state"] == pytest.approx(list(NOMINAL.x0))
    after = _play(client, nav_service, "n1", screen)
    assert after["kind"] == "questionnaire" and after["task"] == "socialnav"
    game = nav_service.db.game(screen["game"])
    steps = nav_service.db.steps(screen["game"])
    # A follower of the robots' strategy reaches its goal: the game ends at the horizon.
    assert game["status"] == "done" and game["success"]
    assert game["steps"] == len(steps) == NOMINAL.steps
    knowledge = nav_service.landmarks["socialnav"]
    policy = knowledge.policies[game["robot_cluster"]]
    for t, s in enumerate(steps):
        assert s["t"] == t and s["human_action"] == -1 and s["belief"] == []
        assert s["followed"] == game["robot_cluster"]
        # The robots' controls are the cluster's feedback law at the recorded state ...
        u = policy.controls(np.array(s["state"]), t)
        assert s["robot_control"] == pytest.approx(np.r_[u[2:4], u[4:6]].tolist(), abs=1e-12)
        # ... and the next state is the unicycles' RK4 step with both players' controls.
        u[:2] = s["human_control"]
        assert s["next_state"] == pytest.approx(
            unicycle_step(np.array(s["state"]), u).tolist(), abs=1e-12
        )
    assert all(a["next_state"] == b["state"] for a, b in zip(steps, steps[1:], strict=False))


def test_reload_mid_game_resumes_the_same_game(nav_service, socialnav_media) -> None:
    client = TestClient(create_app(nav_service))
    screen = _to_game(client, "n2")
    left = _play(client, nav_service, "n2", screen, steps=37)
    # A reload (a new page load) and a restarted server (a new service) both continue at t=37.
    reload = client.post("/api/start", json={"participant": "n2"}).json()
    assert reload["game"] == screen["game"] and reload["view"] == left["view"]
    fresh = StudyService(StudyDatabase(nav_service.db.url), {"socialnav": socialnav_media}, seed=0)
    resumed = TestClient(create_app(fresh)).post("/api/start", json={"participant": "n2"}).json()
    assert resumed["view"]["t"] == 37 and resumed["view"]["state"] == left["view"]["state"]
    after = _play(TestClient(create_app(fresh)), fresh, "n2", resumed)
    assert after["kind"] == "questionnaire"
    n = fresh.db.game(screen["game"])["steps"]
    assert n >= NOMINAL.steps and [s["t"] for s in fresh.db.steps(screen["game"])] == list(range(n))


def test_bad_socialnav_input_gets_a_clear_message(nav_service) -> None:
    client = TestClient(create_app(nav_service))
    screen = _to_game(client, "n3")
    url, gid = "/api/participant/n3/step", screen["game"]
    too_fast = client.post(url, json={"game": gid, "t": 0, "action": [20.0, 0.0]})
    assert too_fast.status_code == 400
    assert "action: got [20.0, 0.0]; expected [acceleration, turn_rate]" in too_fast.json()["error"]
    assert "[-9.81, 9.81]" in too_fast.json()["error"]
    turn = client.post(url, json={"game": gid, "t": 0, "action": [0.0, 0.5]})
    assert turn.status_code == 400 and "turn_rate in [-0.1745, 0.1745]" in turn.json()["error"]
    for bad in (3, [1.0], [1.0, "left"], None):
        reply = client.post(url, json={"game": gid, "t": 0, "action": bad})
        assert reply.status_code == 400, bad
    nan = client.post(url, content=f'{{"game": {gid}, "t": 0, "action": [NaN, 0]}}')
    assert nan.status_code == 400 and "action: got [nan, 0]" in nan.json()["error"]
    assert nav_service.db.counts()["steps"] == 0
    ok = client.post(url, json={"game": gid, "t": 0, "action": [1.0, 0.0]})
    assert ok.status_code == 200
    late = client.post(url, json={"game": gid, "t": 0, "action": [1.0, 0.0]})
    assert (
        late.status_code == 409 and "step t=0, but the game is at step t=1" in late.json()["error"]
    )
    ahead = client.post(url, json={"game": gid, "t": 5, "action": [1.0, 0.0]})
    assert ahead.status_code == 409 and late.json()["screen"]["view"]["t"] == 1
    assert nav_service.db.counts()["steps"] == 1


def test_socialnav_measures_come_from_the_records(nav_service, tmp_path: Path) -> None:
    client = TestClient(create_app(nav_service))
    screen = _to_game(client, "n4")
    # A participant who plays another strategy than the explained one in part 1.
    explained = nav_service.db.game(screen["game"])["explained"]
    other = (explained + 1) % nav_service.media["socialnav"].k
    after = _play(client, nav_service, "n4", screen, cluster=other)
    client.post(
        "/api/participant/n4/answers",
        json={"position": after["position"], "answers": {c: 4 for c in FLUENCY_COLUMNS}},
    )
    games = game_table(nav_service.db)
    assert games["played"].tolist() == [float(other)]
    # Against robots of another strategy it takes longer than the strategy's 9.9 s, if it gets
    # there at all; after the horizon the robots brake to a stop.
    game = nav_service.db.game(screen["game"])
    assert game["steps"] > NOMINAL.steps
    last = nav_service.db.steps(screen["game"])[-1]
    assert abs(last["robot_control"][0]) < 2.0 and last["robot_control"][1] == 0.0
    steps = nav_service.db.steps(screen["game"])
    duration = sn.game_duration(steps)
    assert games["duration"].iloc[0] == pytest.approx(duration, nan_ok=True)
    reached = [
        np.linalg.norm(np.array(s["next_state"][:2]) - NOMINAL.goal_array[0]) <= sn.GOAL_RADIUS
        for s in steps
    ]
    assert bool(nav_service.db.game(screen["game"])["success"]) == any(reached)
    row = study_measures(nav_service.db).iloc[0]
    assert row["task"] == "socialnav" and row["fluency_1"] == 4
    export_study(nav_service.db, tmp_path / "study.csv")
    assert load_study_data(tmp_path / "study.csv")["task"].tolist() == ["socialnav"]


def test_a_follower_of_each_strategy_is_assigned_to_it(socialnav_media) -> None:
    knowledge = sn.landmarks_from(
        socialnav_media.landmarks, socialnav_media.kinds, data=socialnav_media.strategy_data
    )
    for cluster in range(knowledge.k):
        game = sn.StudyGame(knowledge, cluster)
        player = sn.simulated_player(knowledge, cluster, "follower", seed=cluster)
        steps = []
        while not game.done:
            out = game.step(player.act(game.view()["state"], game.t))
            steps.append(
                {**out, "human_control": out["human_action"], "robot_control": out["robot_action"]}
            )
        states = [steps[0]["state"], *(s["next_state"] for s in steps)]
        assert sn.played_cluster(states, knowledge, steps=steps) == cluster


@pytest.mark.browser
@pytest.mark.slow
def test_held_arrow_keys_steer_agent_1_in_chromium(
    tmp_path: Path, socialnav_media, media_dir
) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    from tests.browser import console_errors, headless_chromium, save_screenshot
    from tests.study.app.conftest import running_app
    from tests.study.app.test_browser import _wait

    db = tmp_path / "nav.db"
    with (
        running_app(db, media_dir, tasks=("socialnav",)) as (_p, url),
        headless_chromium(900, 900) as session,
    ):
        session.get(f"{url}/?participant=nb1")
        _wait(session, "return document.getElementById('agree')")
        session.find_element(By.ID, "agree").click()
        _wait(session, "return document.getElementById('next')")
        session.find_element(By.ID, "next").click()
        _wait(session, "return document.getElementById('game')")
        ActionChains(session).key_down(Keys.ARROW_UP).perform()
        _wait(session, "return window.studyApp.view.t >= 12")
        ActionChains(session).key_up(Keys.ARROW_UP).key_down(Keys.ARROW_LEFT).perform()
        _wait(session, "return window.studyApp.view.t >= 16")
        ActionChains(session).key_up(Keys.ARROW_LEFT).perform()
        save_screenshot(session, tmp_path / "nav.png")
        _wait(session, "return window.studyApp.screen.kind === 'questionnaire'", timeout=30)
        latencies = session.execute_script("return window.studyLatencies")
        errors = console_errors(session)
    assert not errors, errors
    records = StudyDatabase(db)
    game = records.games("nb1")[0]
    steps = records.steps(game["id"])
    # Straight on at about 1.2 m/s, agent 1 is at its goal well before 9.9 s: the game ends there.
    assert game["status"] == "done" and game["success"]
    assert len(steps) == NOMINAL.steps == len(latencies)
    controls = [tuple(s["human_control"]) for s in steps]
    up, left = sn.KEY_CONTROLS["acceleration"], sn.KEY_CONTROLS["turn_rate"]
    assert controls[0] == (up, 0.0) and (0.0, left) in controls and controls[-1] == (0.0, 0.0)
    # Held keys accelerate agent 1 and turn it counter-clockwise, as the records show.
    assert max(s["next_state"][2] for s in steps) > 0.5 and steps[-1]["next_state"][3] > 0.05
    ticks = np.diff([s["time"] for s in steps])
    assert np.median(ticks) == pytest.approx(0.1, abs=0.03)
    assert (tmp_path / "nav.png").stat().st_size > 10_000
