"""The study's records: WAL, one committed transaction per step, clear errors, the schedule."""

from __future__ import annotations

import sqlite3
from collections import Counter
from pathlib import Path

import pytest

from stratexplain.study.db import DatabaseUnavailable, StudyDatabase, database_url
from stratexplain.study.protocol import condition_schedule, participant_plan
from stratexplain.study.schema import CONDITIONS


def _assign(index: int):
    return "videos", 7, participant_plan(4, "videos", 7)


def test_sqlite_is_wal_and_every_table_exists(tmp_path: Path) -> None:
    db = StudyDatabase(tmp_path / "s.db")
    assert db.journal_mode() == "wal"
    assert set(db.counts()) == {
        "participants", "sessions", "games", "steps", "responses", "explanations", "strategy_data"
    }  # fmt: skip


def test_a_step_is_on_disk_when_add_step_returns(tmp_path: Path) -> None:
    db = StudyDatabase(tmp_path / "s.db")
    db.add_participant("p1", _assign)
    game = db.add_game(
        "p1", task="maze", part=1, position=2, explained=0, robot_cluster=0,
        robot_fixed=False, seed=3,
    )  # fmt: skip
    db.add_step(
        game["id"], 0, [2, 3, 0, 7, 5, 0], 4, 1, [2, 4, 0, 6, 5, 0], [0.7, 0.1, 0.1, 0.1], 0
    )
    # Another connection (another process would see the same) reads the committed step.
    other = sqlite3.connect(tmp_path / "s.db")
    assert other.execute("select t, human_action, robot_action from steps").fetchall() == [
        (0, 4, 1)
    ]
    assert other.execute("select steps, status from games").fetchall() == [(1, "playing")]
    other.close()


def test_locked_database_gives_a_clear_error_and_loses_nothing(tmp_path: Path) -> None:
    db = StudyDatabase(tmp_path / "s.db", busy_timeout=0.2)
    db.add_participant("p1", _assign)
    locker = sqlite3.connect(tmp_path / "s.db", isolation_level=None)
    locker.execute("BEGIN EXCLUSIVE")
    with pytest.raises(DatabaseUnavailable, match="locked by another program"):
        db.add_session("p1", "test")
    locker.execute("ROLLBACK")
    locker.close()
    db.add_session("p1", "test")
    assert db.counts()["participants"] == 1 and db.counts()["sessions"] == 1


def test_read_only_database_is_refused_with_a_clear_message(tmp_path: Path) -> None:
    StudyDatabase(tmp_path / "s.db").close()
    url = f"sqlite:///file:{tmp_path / 's.db'}?mode=ro&uri=true"
    with pytest.raises(DatabaseUnavailable, match="read-only"):
        StudyDatabase(url)


def test_missing_folder_and_bad_target(tmp_path: Path) -> None:
    with pytest.raises(DatabaseUnavailable, match="does not exist"):
        StudyDatabase(tmp_path / "nowhere" / "s.db")
    with pytest.raises(ValueError, match="db: got ''"):
        database_url("")


def test_a_participant_id_is_taken_once(tmp_path: Path) -> None:
    db = StudyDatabase(tmp_path / "s.db")
    db.add_participant("p1", _assign)
    with pytest.raises(ValueError, match="expected a new id"):
        db.add_participant("p1", _assign)


def test_schedule_is_balanced_in_every_block_and_seeded() -> None:
    schedule = condition_schedule(40, seed=5)
    for start in range(0, 40, 4):
        assert sorted(schedule[start : start + 4]) == sorted(CONDITIONS)
    assert schedule == condition_schedule(40, seed=5)
    assert schedule != condition_schedule(40, seed=6)
    assert Counter(schedule) == {c: 10 for c in CONDITIONS}


def test_plan_explains_every_strategy_once_then_an_unannounced_part_3() -> None:
    plan = participant_plan(4, "landmark_images", seed=2)
    games = [s for s in plan if s["kind"] == "game"]
    assert [g["part"] for g in games] == [1, 2, 2, 2, 3]
    assert sorted(g["explained"] for g in games[:4]) == [0, 1, 2, 3]
    assert games[4]["explained"] == -1 and games[4]["robot_fixed"]
    assert all(g["robot_cluster"] == g["explained"] for g in games[:4])
    for i, screen in enumerate(plan):
        if screen["kind"] == "questionnaire":
            assert plan[screen["game"]]["kind"] == "game" and screen["game"] == i - 1
    with pytest.raises(ValueError, match="condition: got 'slides'"):
        participant_plan(4, "slides", seed=2)


def test_continuous_controls_and_float_states_round_trip(tmp_path: Path) -> None:
    db = StudyDatabase(tmp_path / "s.db")
    db.add_participant("p1", _assign)
    game = db.add_game(
        "p1", task="socialnav", part=1, position=2, explained=0, robot_cluster=0,
        robot_fixed=False, seed=3,
    )  # fmt: skip
    state, nxt = [-3.0, 0.0, 0.05, 0.0] * 3, [-2.995, 0.001, 0.15, 0.0174] * 3
    db.add_step(game["id"], 0, state, [1.0, 0.17], [0.1, -0.2, 0.3, 0.0], nxt, [], 0)
    row = db.steps(game["id"])[0]
    assert row["state"] == state and row["next_state"] == nxt
    assert row["human_control"] == [1.0, 0.17] and row["robot_control"] == [0.1, -0.2, 0.3, 0.0]
    assert row["human_action"] == -1 and row["robot_action"] == -1 and row["belief"] == []
    db.record_strategy_data("socialnav", {"centers": [[0.5]]})
    db.record_strategy_data("socialnav", {"centers": [[0.5]]})  # the same again is fine
    with pytest.raises(ValueError, match="holds other strategies for 'socialnav'"):
        db.record_strategy_data("socialnav", {"centers": [[0.6]]})
    assert (
        db.strategy_data("socialnav") == {"centers": [[0.5]]} and db.strategy_data("maze") is None
    )


def test_a_database_without_the_control_columns_gets_them(tmp_path: Path) -> None:
    path = tmp_path / "old.db"
    db = StudyDatabase(path)
    db.add_participant("p1", _assign)
    game = db.add_game(
        "p1", task="maze", part=1, position=2, explained=0, robot_cluster=0,
        robot_fixed=False, seed=3,
    )  # fmt: skip
    db.add_step(game["id"], 0, [2, 3, 0, 7, 5, 0], 4, 0, [2, 4, 0, 7, 5, 0], [0.25] * 4, 0)
    db.close()
    with sqlite3.connect(path) as conn:  # the steps table of the first version of these tables
        conn.execute("ALTER TABLE steps DROP COLUMN human_control")
        conn.execute("ALTER TABLE steps DROP COLUMN robot_control")
        conn.execute("PRAGMA user_version=1")
    reopened = StudyDatabase(path)
    row = reopened.steps(game["id"])[0]
    assert row["human_action"] == 4 and row["human_control"] is None
    assert row["state"] == [2, 3, 0, 7, 5, 0]
