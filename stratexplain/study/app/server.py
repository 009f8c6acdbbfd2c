"""The study app: a small ASGI app (Starlette) with a JSON API; the page draws on a canvas.

Every screen of a participant's plan (:func:`~stratexplain.study.protocol.participant_plan`) is
served by ``GET /api/participant/{id}/screen``; the page answers each one with a POST that names
the screen it answers (its ``position``), so a message out of order, a second tab or a replayed
request is refused with the screen the participant is really on. A game step is
``POST /api/participant/{id}/step`` with the game, the step ``t`` the page is at and the action;
the step is committed to the database before the answer leaves, so a reload, a closed browser or
a killed server loses at most the step in flight: the game is rebuilt from its recorded steps.

The handlers are ``async`` and do their (millisecond) work on the event loop without awaiting,
so requests are handled one at a time and a participant's game never sees two steps at once.

A task's games come from its study module (:func:`~stratexplain.study.protocol.task_module`):
the maze's action is a move (0-4, one per key press), social navigation's a control
``[acceleration, turn_rate]`` sent once per 100 ms tick while the page holds the arrow keys; a
module's ``check_action`` says what it accepts.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import logging
import time
import uuid
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from stratexplain.study.app.explanations import ExplanationMedia
from stratexplain.study.db import DatabaseUnavailable, StudyDatabase
from stratexplain.study.protocol import (
    condition_at,
    participant_plan,
    participant_seed,
    task_module,
)
from stratexplain.study.schema import FLUENCY_ITEMS, LIKERT_RANGE

__all__ = ["CONSENT_TEXT", "StudyError", "StudyService", "consent_text", "create_app"]

log = logging.getLogger("stratexplain.study.app")
STATIC = Path(__file__).with_name("static")

CONSENT_TEXT = (
    "You are invited to take part in a study of how people work with a robot partner. You will "
    "play short games with a robot in a maze: you steer the blue player (H) with the arrow keys, "
    "one move per key press; the robot (R) moves at the same time. Together you must collect "
    "both jewels (one each: a door opens only while someone stands on its button) and stand on "
    "the two exits. Before some games you will see how the robot plays; after each game you "
    "answer seven short questions. It takes about 20 minutes. Your moves and answers are stored "
    "under a participant id, without your name. You may stop at any time."
)
"""The consent text of a study of the maze alone."""

TASK_TEXTS = {
    "maze": (
        "In the maze you steer the blue player (H) with the arrow keys, one move per key press; "
        "the robot (R) moves at the same time. Together you must collect both jewels (one each: "
        "a door opens only while someone stands on its button) and stand on the two exits."
    ),
    "socialnav": (
        "In social navigation you drive the blue vehicle (1) from the left to its blue diamond "
        "while two robot vehicles (2 and 3) cross to theirs: hold the up and down arrows to "
        "speed up or slow down, left and right to turn; the game runs for 10 seconds. Reach "
        "your goal without coming close to the robots."
    ),
}
"""What each task's game asks of the participant, for the consent text."""


def consent_text(tasks: tuple[str, ...]) -> str:
    """The consent text of a study of ``tasks`` (the maze alone: :data:`CONSENT_TEXT`)."""
    if tuple(tasks) == ("maze",):
        return CONSENT_TEXT
    games = " ".join(TASK_TEXTS[t] for t in tasks if t in TASK_TEXTS)
    return (
        "You are invited to take part in a study of how people work with robot partners. You "
        f"will play short games with robots. {games} Before some games you will see how the "
        "robots play; after each game you answer seven short questions. It takes about 30 "
        "minutes. Your moves and answers are stored under a participant id, without your name. "
        "You may stop at any time."
    )


class StudyError(Exception):
    """A request the app refuses: ``status`` (HTTP), a message for the participant, the screen."""

    def __init__(self, status: int, message: str, screen: dict[str, Any] | None = None) -> None:
        super().__init__(message)
        self.status = status
        self.message = message
        self.screen = screen


class StudyService:
    """What the app does, without HTTP: participants, screens, games, answers.

    Parameters
    ----------
    db : StudyDatabase
    media : dict of str to ExplanationMedia
        Each task's explanations (and landmarks), in the order the tasks are played.
    seed : int
        Seed of the condition schedule and of every participant's draws.
    """

    def __init__(
        self, db: StudyDatabase, media: dict[str, ExplanationMedia], seed: int = 0
    ) -> None:
        self.db = db
        self.media = media
        self.tasks = tuple(media)
        self.seed = int(seed)
        self.modules = {t: task_module(t) for t in self.tasks}
        self.landmarks = {t: _knowledge(self.modules[t], m) for t, m in media.items()}
        self.live: dict[int, Any] = {}
        self.current: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {}
        for task, m in media.items():
            db.record_explanations(task, m.k, m.names, m.landmarks, m.kinds, m.settings)
            if m.strategy_data is not None:
                db.record_strategy_data(task, m.strategy_data)

    # -- participants ----------------------------------------------------------------------
    def _assign(self, index: int) -> tuple[str, int, list[dict[str, Any]]]:
        condition = condition_at(index, self.seed)
        seed = participant_seed(index, self.seed)
        k = {t: m.k for t, m in self.media.items()}
        return condition, seed, participant_plan(k, condition, seed, self.tasks)

    def start(self, participant: str | None, client: str | None = None) -> dict[str, Any]:
        """Start or resume a participant; return its current screen."""
        if participant is None or participant == "":
            participant = uuid.uuid4().hex[:10]
        if (
            not isinstance(participant, str)
            or not participant.replace("-", "").replace("_", "").isalnum()
            or len(participant) > 64
        ):
            raise StudyError(
                400, f"participant: got {participant!r}; expected letters, digits, - or _ "
                "(at most 64)",
            )  # fmt: skip
        row = self.db.participant(participant)
        if row is None:
            row = self.db.add_participant(participant, self._assign)
        elif row["finished_at"] is not None:
            when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(row["finished_at"]))
            raise StudyError(
                409, f"participant {participant} already finished the study ({when}); "
                "each participant takes part once: ask the experimenter for a new id",
            )  # fmt: skip
        self.db.add_session(participant, client)
        return self.screen(participant)

    def _row(self, participant: str) -> dict[str, Any]:
        row = self.db.participant(participant)
        if row is None:
            raise StudyError(404, f"participant {participant!r} is not in the study; start first")
        return row

    def _check_position(self, row: dict[str, Any], position: Any) -> None:
        if not isinstance(position, int) or isinstance(position, bool):
            raise StudyError(400, f"position: got {position!r}; expected the screen's position")
        if position != row["position"]:
            raise StudyError(
                409, f"out of order: the message answers screen {position}, but participant "
                f"{row['id']} is on screen {row['position']}",
                self.screen(row["id"]),
            )  # fmt: skip

    def screen(self, participant: str) -> dict[str, Any]:
        """The participant's current screen (a game is created or rebuilt as needed)."""
        row = self._row(participant)
        plan, pos = row["plan"], int(row["position"])
        spec = plan[pos]
        out: dict[str, Any] = {
            "participant": participant, "condition": row["condition"], "position": pos,
            "of": len(plan), "kind": spec["kind"],
        }  # fmt: skip
        kind = spec["kind"]
        if kind == "consent":
            out["text"] = consent_text(self.tasks)
        elif kind == "explanation":
            task, cluster = spec["task"], int(spec["cluster"])
            media = self.media[task]
            out.update(task=task, part=spec["part"])
            if spec["part"] == 3:
                out["explanation"] = {"condition": row["condition"], "media": None}
                out["text"] = (
                    "Part 3: a new robot partner. It plays one of the strategies, but you are "
                    "not told which. Press Next to play."
                )
            else:
                out["explanation"] = media.explanation(row["condition"], cluster)
                if out["explanation"].get("media"):
                    out["explanation"]["url"] = f"/media/{task}/{out['explanation']['media']}"
                    out["text"] = (
                        f"Part {spec['part']}: the robot will play the strategy "
                        f'"{media.names[cluster]}". Study how it goes, then press Next.'
                    )
                else:
                    out["text"] = f"Part {spec['part']}: a game with the robot. Press Next to play."
        elif kind == "game":
            game_row = self.db.game_at(participant, pos)
            if game_row is None:
                game_row = self.db.add_game(
                    participant, task=spec["task"], part=spec["part"], position=pos,
                    explained=spec["explained"], robot_cluster=spec["robot_cluster"],
                    robot_fixed=spec["robot_fixed"], seed=spec["seed"],
                )  # fmt: skip
            if game_row["status"] == "done":
                # The game ended but the move on was not written (killed in between).
                self.db.update_participant(participant, position=pos + 1)
                return self.screen(participant)
            game = self._game(game_row)
            out.update(task=spec["task"], part=spec["part"], game=game_row["id"], view=game.view())
        elif kind == "questionnaire":
            lo, hi = LIKERT_RANGE
            game_row = self.db.game_at(participant, int(spec["game"]))
            out.update(
                task=spec["task"], part=spec["part"], game=None if game_row is None else game_row["id"],
                items=FLUENCY_ITEMS, scale=[lo, hi],
                anchors={str(lo): "strongly disagree", str(hi): "strongly agree"},
            )  # fmt: skip
        return out

    # -- games -----------------------------------------------------------------------------
    def _game(self, game_row: dict[str, Any]) -> Any:
        gid = int(game_row["id"])
        game = self.live.get(gid)
        if game is None:
            module = self.modules[game_row["task"]]
            game = module.StudyGame(
                self.landmarks[game_row["task"]], robot_cluster=game_row["robot_cluster"],
                robot_fixed=bool(game_row["robot_fixed"]), seed=game_row["seed"],
            )  # fmt: skip
            game.replay(self.db.steps(gid))
            self.live[gid] = game
        return game

    def step(self, participant: str, message: dict[str, Any]) -> dict[str, Any]:
        """Play one step of the participant's current game."""
        game_id, t, action = message.get("game"), message.get("t"), message.get("action")
        current = self.current.get(participant)
        if current is not None and current[1]["id"] == game_id:
            # The participant's row and game as this process wrote them (it is their only writer).
            row, game_row = current
        else:
            row = self._row(participant)
            game_row = self.db.game_at(participant, row["position"])
        spec = row["plan"][row["position"]]
        if spec["kind"] != "game":
            raise StudyError(
                409, f"out of order: a move, but participant {participant} is on a "
                f"{spec['kind']} screen", self.screen(participant),
            )  # fmt: skip
        if game_row is None or game_id != game_row["id"]:
            raise StudyError(
                409, f"out of order: a move in game {game_id!r}, but the current game is "
                f"{None if game_row is None else game_row['id']}", self.screen(participant),
            )  # fmt: skip
        if game_row["status"] == "done":
            raise StudyError(409, "out of order: the game is over", self.screen(participant))
        game = self._game(game_row)
        self.current[participant] = (row, game_row)
        if not isinstance(t, int) or isinstance(t, bool) or t != game.t:
            raise StudyError(
                409, f"out of order: move for step t={t!r}, but the game is at step t={game.t}",
                self.screen(participant),
            )  # fmt: skip
        check = getattr(self.modules[game_row["task"]], "check_action", None)
        if check is not None:
            try:
                check(action)
            except (TypeError, ValueError) as error:
                raise StudyError(400, str(error)) from None
        elif not isinstance(action, int) or isinstance(action, bool) or not 0 <= action <= 4:
            raise StudyError(
                400, f"action: got {action!r}; expected 0 stay, 1 up, 2 down, 3 left, 4 right"
            )
        client_time = message.get("client_time")
        client_time = float(client_time) if isinstance(client_time, int | float) else None
        out = game.step(action)
        try:
            self.db.add_step(
                game_row["id"], out["t"], out["state"], out["human_action"], out["robot_action"],
                out["next_state"], out["belief"], out["followed"], client_time=client_time,
                end={"success": out["success"]} if out["done"] else None,
            )  # fmt: skip
        except DatabaseUnavailable:
            # Not recorded, so not played: rebuild the game from what is on disk.
            self.live.pop(int(game_row["id"]), None)
            self.current.pop(participant, None)
            raise
        reply: dict[str, Any] = {
            "t": out["t"], "robot_action": out["robot_action"], "state": out["state"],
            "next_state": out["next_state"], "belief": out["belief"], "done": out["done"],
            "success": out["success"], "view": game.view(),
        }  # fmt: skip
        if out["done"]:
            self.live.pop(int(game_row["id"]), None)
            self.current.pop(participant, None)
            self.db.update_participant(participant, position=row["position"] + 1)
            reply["screen"] = self.screen(participant)
        return reply

    # -- the other screens -----------------------------------------------------------------
    def consent(self, participant: str, message: dict[str, Any]) -> dict[str, Any]:
        row = self._row(participant)
        self._check_position(row, message.get("position"))
        if row["plan"][row["position"]]["kind"] != "consent":
            raise StudyError(
                409, "out of order: not on the consent screen", self.screen(participant)
            )
        if message.get("agree") is not True:
            raise StudyError(400, "consent: the study starts only after you agree")
        self.db.update_participant(
            participant, position=row["position"] + 1, consented_at=time.time()
        )
        return self.screen(participant)

    def next(self, participant: str, message: dict[str, Any]) -> dict[str, Any]:
        row = self._row(participant)
        self._check_position(row, message.get("position"))
        if row["plan"][row["position"]]["kind"] != "explanation":
            raise StudyError(
                409, "out of order: not on an explanation screen", self.screen(participant)
            )
        self.db.update_participant(participant, position=row["position"] + 1)
        return self.screen(participant)

    def answers(self, participant: str, message: dict[str, Any]) -> dict[str, Any]:
        row = self._row(participant)
        self._check_position(row, message.get("position"))
        spec = row["plan"][row["position"]]
        if spec["kind"] != "questionnaire":
            raise StudyError(409, "out of order: not on a questionnaire", self.screen(participant))
        answers = message.get("answers")
        lo, hi = LIKERT_RANGE
        if not isinstance(answers, dict) or set(answers) != set(FLUENCY_ITEMS):
            raise StudyError(400, f"answers: expected one answer for each of {list(FLUENCY_ITEMS)}")
        for item, value in answers.items():
            if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
                raise StudyError(
                    400, f"answers: {item} got {value!r}; expected a whole number {lo}..{hi}"
                )
        game_row = self.db.game_at(participant, int(spec["game"]))
        if game_row is None:
            raise StudyError(
                409, "out of order: the game this questionnaire asks about was not played"
            )
        pos = row["position"] + 1
        then: dict[str, Any] = {"position": pos}
        if row["plan"][pos]["kind"] == "done":
            then["finished_at"] = time.time()
        self.db.add_responses(participant, game_row["id"], answers, then)
        return self.screen(participant)


def _knowledge(module: Any, media: ExplanationMedia) -> Any:
    """What a task's robots know: its landmarks, and the strategy data when the task has some."""
    if media.strategy_data is None:
        return module.landmarks_from(media.landmarks, media.kinds)
    return module.landmarks_from(media.landmarks, media.kinds, data=media.strategy_data)


def _json_body(request_body: bytes) -> dict[str, Any]:
    import json

    try:
        body = json.loads(request_body or b"{}")
    except ValueError:
        raise StudyError(400, "the request is not JSON") from None
    if not isinstance(body, dict):
        raise StudyError(400, "the request is not a JSON object")
    return body


def create_app(service: StudyService) -> Starlette:
    """The ASGI app of ``service``: the page, its script, the explanation media and the API."""

    def handle(fn: Any) -> Any:
        async def endpoint(request: Request) -> JSONResponse:
            try:
                body = _json_body(await request.body()) if request.method == "POST" else {}
                return JSONResponse(fn(request, body))
            except StudyError as error:
                return JSONResponse(
                    {"error": error.message, "screen": error.screen}, status_code=error.status
                )
            except DatabaseUnavailable as error:
                log.error("database unavailable: %s", error)
                return JSONResponse(
                    {
                        "error": "The study database cannot be written just now, so your last "
                        "action was not saved (nothing before it was lost). Please tell the "
                        "experimenter, then try again.",
                        "operator": str(error),
                    },
                    status_code=503,
                )

        return endpoint

    def pid(request: Request) -> str:
        return str(request.path_params["participant"])

    async def index(_request: Request) -> FileResponse:
        return FileResponse(STATIC / "index.html")

    routes = [
        Route("/", index),
        Route(
            "/api/start",
            handle(lambda r, b: service.start(b.get("participant"), r.headers.get("user-agent"))),
            methods=["POST"],
        ),
        Route("/api/board/{task}", handle(lambda r, b: _board(service, r.path_params["task"]))),
        Route("/api/participant/{participant}/screen", handle(lambda r, b: service.screen(pid(r)))),
        Route("/api/participant/{participant}/consent", handle(lambda r, b: service.consent(pid(r), b)), methods=["POST"]),
        Route("/api/participant/{participant}/next", handle(lambda r, b: service.next(pid(r), b)), methods=["POST"]),
        Route("/api/participant/{participant}/step", handle(lambda r, b: service.step(pid(r), b)), methods=["POST"]),
        Route("/api/participant/{participant}/answers", handle(lambda r, b: service.answers(pid(r), b)), methods=["POST"]),
        Route("/api/health", handle(lambda r, b: {"ok": True, "tasks": list(service.tasks)})),
        Route("/api/explanations/{task}", handle(lambda r, b: _explanations(service, r.path_params["task"]))),
        Mount("/static", app=StaticFiles(directory=STATIC), name="static"),
    ]  # fmt: skip
    for task, media in service.media.items():
        routes.append(Mount(f"/media/{task}", app=StaticFiles(directory=media.directory)))
    return Starlette(routes=routes)


def _board(service: StudyService, task: str) -> dict[str, Any]:
    if task not in service.modules:
        raise StudyError(404, f"task: got {task!r}; expected one of {list(service.modules)}")
    return service.modules[task].board()


def _explanations(service: StudyService, task: str) -> dict[str, Any]:
    """The strategies' names, captions and landmark states: what the explanation screens show."""
    if task not in service.media:
        raise StudyError(404, f"task: got {task!r}; expected one of {list(service.media)}")
    m = service.media[task]
    out = {
        "task": task,
        "k": m.k,
        "names": m.names,
        "captions": m.captions,
        "landmarks": m.landmarks,
    }
    if m.strategy_data is not None:
        out["strategy_data"] = m.strategy_data
    return out
