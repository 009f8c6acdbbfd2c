"""The study's measures (paper Sec. VIII) computed from the app's records.

From the games, steps and answers of :class:`~stratexplain.study.db.StudyDatabase`, one row per
participant and task in the schema of :mod:`~stratexplain.study.schema`:

- ``task_duration_first_game``: seconds from the moment the part-1 game was shown to its last
  step, when the team finished it (empty when it ran into the step limit);
- ``strategy_adherence``: part-2 games in which the team played the strategy explained before
  the game (empty in the ``no_explanation`` condition);
- ``strategies_explored``: distinct strategies the team played in parts 1 and 2;
- ``new_partner_duration``: as the first duration, for the part-3 game;
- ``fluency_1`` ... ``fluency_7``: the answers after the part-1 game.

Which strategy a game played is read from its records by the task's study module: in the maze
(:func:`stratexplain.tasks.maze.study.played_cluster`) the cluster whose landmarks the game
passed through most, or none; in social navigation
(:func:`stratexplain.tasks.socialnav.study.played_cluster`) the cluster whose centre is nearest
to the participant's part of the game's latent, as the paper decides it. A task whose module has
``game_duration(steps)`` measures a game by its own clock (social navigation: game time until the
participant's agent reached its goal, at the fixed 10 Hz), others by the wall clock. A measure
whose games were not played yet is an empty cell.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np
import pandas as pd

from stratexplain.study.db import StudyDatabase
from stratexplain.study.protocol import task_module
from stratexplain.study.schema import FLUENCY_COLUMNS, ID_COLUMNS, MEASURES

__all__ = [
    "EXPORT_COLUMNS",
    "game_durations",
    "game_table",
    "new_partner_duration",
    "strategies_explored",
    "strategy_adherence",
    "study_measures",
    "task_duration_first_game",
]

EXPORT_COLUMNS: tuple[str, ...] = (
    *ID_COLUMNS,
    *(m for m in MEASURES if m != "subjective_fluency"),
    *FLUENCY_COLUMNS,
    "finished",
)
"""The columns :func:`study_measures` returns: the schema's, and whether the participant finished."""


def game_durations(games: pd.DataFrame) -> pd.Series:
    """Seconds each finished game took (shown to last step); NaN unless it ended in success."""
    done = (games["status"] == "done") & games["success"].fillna(False).astype(bool)
    seconds = games["ended_at"].astype(float) - games["started_at"].astype(float)
    return seconds.where(done)


def game_table(db: StudyDatabase, modules: dict[str, Any] | None = None) -> pd.DataFrame:
    """One row per recorded game, with ``duration`` and ``played`` (the strategy it played).

    Parameters
    ----------
    db : StudyDatabase
    modules : dict of str to module, optional
        Each task's study module (default: ``stratexplain.tasks.<task>.study``).
    """
    rows = db.games()
    columns = [
        "id", "participant_id", "task", "part", "position", "explained", "robot_cluster",
        "robot_fixed", "seed", "started_at", "ended_at", "status", "success", "steps",
    ]  # fmt: skip
    games = pd.DataFrame(rows, columns=columns)
    games["duration"] = game_durations(games) if len(games) else pd.Series(dtype=float)
    played: list[float] = []
    landmarks: dict[str, Any] = {}
    for i, game in enumerate(rows):
        task = game["task"]
        module = (modules or {}).get(task) or task_module(task)
        if task not in landmarks:
            landmarks[task] = _knowledge(db, task, module)
        if game["status"] != "done":
            played.append(np.nan)
            continue
        recorded_steps = db.steps(game["id"])
        states = [recorded_steps[0]["state"], *(s["next_state"] for s in recorded_steps)]
        if "steps" in inspect.signature(module.played_cluster).parameters:
            cluster = module.played_cluster(states, landmarks[task], steps=recorded_steps)
        else:
            cluster = module.played_cluster(states, landmarks[task])
        played.append(np.nan if cluster is None else float(cluster))
        if hasattr(module, "game_duration"):
            games.loc[games.index[i], "duration"] = float(module.game_duration(recorded_steps))
    games["played"] = pd.Series(played, index=games.index, dtype=float)
    return games


def _knowledge(db: StudyDatabase, task: str, module: Any) -> Any:
    """The task's landmarks (and strategy data) as the database recorded them."""
    recorded = db.explanations(task)
    if recorded is None:
        raise ValueError(
            f"db: no explanations recorded for task {task!r}; expected the database of a study "
            "app run"
        )
    data = db.strategy_data(task)
    if data is None:
        return module.landmarks_from(recorded["landmarks"], recorded["kinds"])
    return module.landmarks_from(recorded["landmarks"], recorded["kinds"], data=data)


def _part(games: pd.DataFrame, part: int) -> pd.DataFrame:
    return games[games["part"] == part].sort_values("position")


def task_duration_first_game(games: pd.DataFrame) -> float:
    """The part-1 game's duration (one participant's games of one task)."""
    first = _part(games, 1)
    return float(first["duration"].iloc[0]) if len(first) else np.nan


def new_partner_duration(games: pd.DataFrame) -> float:
    """The part-3 game's duration (one participant's games of one task)."""
    last = _part(games, 3)
    return float(last["duration"].iloc[0]) if len(last) else np.nan


def strategy_adherence(games: pd.DataFrame, condition: str, n_part2: int) -> float:
    """Part-2 games that played the explained strategy; NaN for ``no_explanation`` or unfinished.

    ``n_part2`` is the number of part-2 games of the plan: adherence is counted once all of them
    are done.
    """
    if condition == "no_explanation":
        return np.nan
    part2 = _part(games, 2)
    part2 = part2[part2["status"] == "done"]
    if len(part2) < n_part2:
        return np.nan
    return float((part2["played"] == part2["explained"]).sum())


def strategies_explored(games: pd.DataFrame, n_games: int) -> float:
    """Distinct strategies played in parts 1 and 2 (once all ``n_games`` of them are done)."""
    before = games[games["part"].isin([1, 2]) & (games["status"] == "done")]
    if len(before) < n_games:
        return np.nan
    return float(before["played"].dropna().nunique())


def study_measures(db: StudyDatabase, modules: dict[str, Any] | None = None) -> pd.DataFrame:
    """The study data of every participant who played at least one game, in the schema.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`EXPORT_COLUMNS`, one row per participant and task played.
    """
    games = game_table(db, modules)
    answers = pd.DataFrame(
        db.responses(), columns=["id", "participant_id", "game_id", "item", "value", "answered_at"]
    )
    out = []
    for person in db.participants():
        mine = games[games["participant_id"] == person["id"]]
        for task in pd.unique(mine["task"]):
            g = mine[mine["task"] == task]
            plan = [s for s in person["plan"] if s.get("task") == task and s["kind"] == "game"]
            n_part2 = sum(1 for s in plan if s["part"] == 2)
            row: dict[str, Any] = {
                "participant": person["id"], "task": task, "condition": person["condition"],
                "task_duration_first_game": task_duration_first_game(g),
                "strategy_adherence": strategy_adherence(g, person["condition"], n_part2),
                "strategies_explored": strategies_explored(g, n_part2 + 1),
                "new_partner_duration": new_partner_duration(g),
                "finished": person["finished_at"] is not None,
            }  # fmt: skip
            first = _part(g, 1)
            given = (
                answers[answers["game_id"] == int(first["id"].iloc[0])]
                if len(first)
                else answers.iloc[:0]
            )
            values = dict(zip(given["item"], given["value"], strict=True))
            for item in FLUENCY_COLUMNS:
                row[item] = float(values[item]) if item in values else np.nan
            out.append(row)
    return pd.DataFrame(out, columns=list(EXPORT_COLUMNS))
