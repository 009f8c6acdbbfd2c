"""A participant in headless Chromium plays part 1 of the maze with key presses."""

from __future__ import annotations

import time
from contextlib import nullcontext
from pathlib import Path

import pytest

from stratexplain.study.db import StudyDatabase
from stratexplain.study.export import export_study
from stratexplain.study.schema import FLUENCY_COLUMNS, load_study_data
from stratexplain.tasks.maze import study as maze_study
from tests.browser import console_errors, save_screenshot
from tests.study.app.conftest import running_app

pytestmark = [pytest.mark.browser, pytest.mark.slow]

KEYS = {0: " ", 1: "ArrowUp", 2: "ArrowDown", 3: "ArrowLeft", 4: "ArrowRight"}


def _wait(session, script: str, timeout: float = 20.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = session.execute_script(script)
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for: {script}")


def _kind(session) -> str | None:
    return session.execute_script(
        "return window.studyApp && window.studyApp.screen && window.studyApp.screen.kind"
    )


def test_participant_plays_part_1_with_key_presses(
    tmp_path: Path, study_media, media_dir: Path, chromium
) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    key_codes = {" ": Keys.SPACE, "ArrowUp": Keys.ARROW_UP, "ArrowDown": Keys.ARROW_DOWN,
                 "ArrowLeft": Keys.ARROW_LEFT, "ArrowRight": Keys.ARROW_RIGHT}  # fmt: skip
    db = tmp_path / "study.db"
    with (
        running_app(db, media_dir) as (_proc, url),
        nullcontext(chromium.session(1100, 1000)) as session,
    ):
        session.get(f"{url}/?participant=b1")
        _wait(session, "return document.getElementById('agree')")
        session.find_element(By.ID, "agree").click()
        _wait(session, "return document.getElementById('next')")
        save_screenshot(session, tmp_path / "explanation.png")
        session.find_element(By.ID, "next").click()
        _wait(session, "return document.getElementById('game')")
        records = StudyDatabase(db)
        game = records.games("b1")[0]
        # The participant is a simulated follower of the explained strategy who reads the board
        # from the page and presses the arrow keys.
        player = maze_study.simulated_player(
            maze_study.landmarks_from(study_media.landmarks), game["explained"], "follower", seed=1
        )
        presses = 0
        while _kind(session) == "game":
            view = session.execute_script("return window.studyApp.view")
            if view["done"]:
                break
            if presses == 3:
                save_screenshot(session, tmp_path / "game.png")
            action = player.act(view["state"], view["t"])
            ActionChains(session).send_keys(key_codes[KEYS[action]]).perform()
            presses += 1
            _wait(session, f"return window.studyApp.view.t > {view['t']} || !window.studyApp.view")
            step = records.steps(game["id"])[-1]
            assert step["t"] == view["t"] and step["human_action"] == action
            player.observe(step["state"], step["robot_action"], step["next_state"], step["t"])
        _wait(session, "return document.getElementById('questionnaire')")
        answers = [6, 5, 6, 2, 5, 3, 6]
        for item, value in zip(FLUENCY_COLUMNS, answers, strict=True):
            session.find_element(By.ID, f"{item}_{value}").click()
        session.find_element(By.ID, "submit").click()
        _wait(
            session,
            "return window.studyApp.screen.kind === 'explanation' && window.studyApp.screen.part === 2",
        )
        latencies = session.execute_script("return window.studyLatencies")
        errors = console_errors(session)
    assert not errors, errors
    game = StudyDatabase(db).games("b1")[0]
    assert game["status"] == "done" and game["success"] and game["steps"] == presses
    assert len(latencies) == presses
    responses = {r["item"]: r["value"] for r in StudyDatabase(db).responses("b1")}
    assert [responses[c] for c in FLUENCY_COLUMNS] == answers
    export_study(db, tmp_path / "study.csv")
    data = load_study_data(tmp_path / "study.csv")
    assert data["participant"].tolist() == ["b1"]
    assert data["task_duration_first_game"].iloc[0] > 0
    assert data[list(FLUENCY_COLUMNS)].iloc[0].tolist() == answers
    assert (tmp_path / "game.png").stat().st_size > 10_000
