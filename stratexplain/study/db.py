"""The study's records: participants, sessions, games, steps and questionnaire answers.

A :class:`StudyDatabase` wraps any SQLAlchemy URL; a plain path is an SQLite file opened in WAL
mode (readers never wait for the writer, a killed process loses at most the transaction in
flight). Every write is its own committed transaction, so each game step is on disk before the
app answers the key press that made it.

Tables (all times are UTC seconds since the epoch, as floats):

- ``participants``: ``id`` (the participant's id), ``condition``, ``schedule_index`` (its place in
  the balanced schedule, unique), ``seed`` (of everything drawn for the participant), ``plan``
  (JSON: the screens the participant goes through), ``position`` (the screen it is on),
  ``created_at``, ``consented_at``, ``finished_at``;
- ``sessions``: one row per page load (``participant_id``, ``started_at``, ``client``);
- ``games``: one row per game (``participant_id``, ``task``, ``part`` 1-3, ``position`` in the
  plan, ``explained`` the cluster explained before it or -1, ``robot_cluster`` the cluster the
  robot started on, ``robot_fixed`` whether it held to it, ``seed``, ``started_at``,
  ``ended_at``, ``status`` ``playing``/``done``, ``success``, ``steps``);
- ``steps``: one row per game step (``game_id``, ``t``, ``state`` and ``next_state`` as JSON
  vectors, ``human_action``, ``robot_action``, ``belief`` as JSON, ``followed``, ``time`` on the
  server, ``client_time`` as the page reported it); a task with continuous controls (social
  navigation) writes ``human_action`` and ``robot_action`` as -1 and its controls as JSON
  vectors in ``human_control`` and ``robot_control``;
- ``responses``: one row per questionnaire answer (``participant_id``, ``game_id``, ``item``,
  ``value``, ``answered_at``);
- ``explanations``: one row per task, what its explanations showed (``k``, ``names``, the
  strategies' ``landmarks`` and their ``kinds`` as JSON, ``settings``): the landmarks the
  recorded games are judged by;
- ``strategy_data``: one row per task whose robots need more than the landmarks (social
  navigation: the clusters' feedback strategies and centres), as JSON.

A database made by an earlier version (``user_version`` 1, without the control columns) gets
them added when it is opened.

Paper: Sec. VIII.
Guide: docs/study-app.md.

One app process writes a database (it keeps each participant's live game in memory); any number
of readers (the export, a notebook) may read it at the same time.
"""

from __future__ import annotations

import json
import numbers
import os
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import sqlalchemy as sa
from sqlalchemy import event
from sqlalchemy.engine import Connection, Engine

__all__ = [
    "DatabaseUnavailable",
    "StudyDatabase",
    "database_url",
    "metadata",
]

metadata = sa.MetaData()
SCHEMA_VERSION = 2
"""The version of these tables (SQLite's ``user_version``)."""

participants = sa.Table(
    "participants", metadata,
    sa.Column("id", sa.String(64), primary_key=True),
    sa.Column("condition", sa.String(32), nullable=False),
    sa.Column("schedule_index", sa.Integer, nullable=False, unique=True),
    sa.Column("seed", sa.BigInteger, nullable=False),
    sa.Column("plan", sa.Text, nullable=False),
    sa.Column("position", sa.Integer, nullable=False, default=0),
    sa.Column("created_at", sa.Float, nullable=False),
    sa.Column("consented_at", sa.Float),
    sa.Column("finished_at", sa.Float),
)  # fmt: skip

sessions = sa.Table(
    "sessions", metadata,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("participant_id", sa.String(64), sa.ForeignKey("participants.id"), nullable=False),
    sa.Column("started_at", sa.Float, nullable=False),
    sa.Column("client", sa.String(256)),
)  # fmt: skip

games = sa.Table(
    "games", metadata,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("participant_id", sa.String(64), sa.ForeignKey("participants.id"), nullable=False),
    sa.Column("task", sa.String(32), nullable=False),
    sa.Column("part", sa.Integer, nullable=False),
    sa.Column("position", sa.Integer, nullable=False),
    sa.Column("explained", sa.Integer, nullable=False),
    sa.Column("robot_cluster", sa.Integer, nullable=False),
    sa.Column("robot_fixed", sa.Boolean, nullable=False),
    sa.Column("seed", sa.BigInteger, nullable=False),
    sa.Column("started_at", sa.Float, nullable=False),
    sa.Column("ended_at", sa.Float),
    sa.Column("status", sa.String(16), nullable=False),
    sa.Column("success", sa.Boolean),
    sa.Column("steps", sa.Integer, nullable=False, default=0),
    sa.UniqueConstraint("participant_id", "position"),
)  # fmt: skip

steps = sa.Table(
    "steps", metadata,
    sa.Column("game_id", sa.Integer, sa.ForeignKey("games.id"), primary_key=True),
    sa.Column("t", sa.Integer, primary_key=True),
    sa.Column("state", sa.Text, nullable=False),
    sa.Column("human_action", sa.Integer, nullable=False),
    sa.Column("robot_action", sa.Integer, nullable=False),
    sa.Column("next_state", sa.Text, nullable=False),
    sa.Column("belief", sa.Text, nullable=False),
    sa.Column("followed", sa.Integer, nullable=False),
    sa.Column("time", sa.Float, nullable=False),
    sa.Column("client_time", sa.Float),
    sa.Column("human_control", sa.Text),
    sa.Column("robot_control", sa.Text),
)  # fmt: skip

#: Columns added after version 1, with their SQL types (added to an older database when opened).
_ADDED_COLUMNS = {"steps": (("human_control", "TEXT"), ("robot_control", "TEXT"))}

responses = sa.Table(
    "responses", metadata,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("participant_id", sa.String(64), sa.ForeignKey("participants.id"), nullable=False),
    sa.Column("game_id", sa.Integer, sa.ForeignKey("games.id"), nullable=False),
    sa.Column("item", sa.String(32), nullable=False),
    sa.Column("value", sa.Integer, nullable=False),
    sa.Column("answered_at", sa.Float, nullable=False),
    sa.UniqueConstraint("game_id", "item"),
)  # fmt: skip


explanations = sa.Table(
    "explanations", metadata,
    sa.Column("task", sa.String(32), primary_key=True),
    sa.Column("k", sa.Integer, nullable=False),
    sa.Column("names", sa.Text, nullable=False),
    sa.Column("landmarks", sa.Text, nullable=False),
    sa.Column("kinds", sa.Text, nullable=False),
    sa.Column("settings", sa.Text, nullable=False),
    sa.Column("recorded_at", sa.Float, nullable=False),
)  # fmt: skip


strategy_data_table = sa.Table(
    "strategy_data", metadata,
    sa.Column("task", sa.String(32), primary_key=True),
    sa.Column("data", sa.Text, nullable=False),
    sa.Column("recorded_at", sa.Float, nullable=False),
)  # fmt: skip


_INSERT_STEP = steps.insert()
_COUNT_STEPS = (
    games.update().where(games.c.id == sa.bindparam("gid")).values(steps=sa.bindparam("n"))
)
_END_GAME = (
    games.update()
    .where(games.c.id == sa.bindparam("gid"))
    .values(
        steps=sa.bindparam("n"), status="done", ended_at=sa.bindparam("now"),
        success=sa.bindparam("ok"),
    )
)  # fmt: skip


class DatabaseUnavailable(RuntimeError):
    """The database cannot be written (locked by another program, read-only, gone).

    The message says what happened and what the operator can do; the app shows participants a
    short version and keeps what was written before.
    """


def database_url(target: str | os.PathLike) -> str:
    """The SQLAlchemy URL of ``target``: a URL as it is, a path as an SQLite file.

    Examples
    --------
    >>> database_url("study.db")
    'sqlite:///study.db'
    >>> database_url("postgresql://localhost/study")
    'postgresql://localhost/study'
    """
    if isinstance(target, os.PathLike):
        target = os.fspath(target)
    if not isinstance(target, str) or not target.strip():
        raise ValueError(f"db: got {target!r}; expected a database file path or an SQLAlchemy URL")
    if "://" in target:
        return target
    return f"sqlite:///{target}"


def _explain(error: Exception, url: str) -> DatabaseUnavailable:
    text = str(getattr(error, "orig", error)).lower()
    where = url.replace("sqlite:///", "")
    if "locked" in text or "busy" in text:
        return DatabaseUnavailable(
            f"the study database {where} is locked by another program (it did not free it "
            "within the busy timeout); close the other program or wait, nothing written "
            "before was lost"
        )
    if "readonly" in text or "read-only" in text or "read only" in text:
        return DatabaseUnavailable(
            f"the study database {where} is read-only; make the file and its folder writable "
            "(the app writes each step as it happens), nothing written before was lost"
        )
    if "unable to open" in text:
        return DatabaseUnavailable(
            f"the study database {where} cannot be opened (does its folder exist and is it "
            "writable?)"
        )
    return DatabaseUnavailable(f"the study database {where} failed: {error}")


def _dumps(value: Any) -> str:
    return json.dumps(value, separators=(",", ":"))


def _vector(values: Sequence[Any]) -> list[int | float]:
    """A state or control vector for JSON: whole numbers stay whole (the maze), others floats."""
    return [int(v) if isinstance(v, numbers.Integral) else float(v) for v in values]


class StudyDatabase:
    """The study's database: create the tables, write each event as it happens, read them back.

    Parameters
    ----------
    target : str or path
        An SQLAlchemy URL, or the path of an SQLite file (created when absent).
    busy_timeout : float
        Seconds an SQLite write waits for a lock held by another connection before it fails
        with :class:`DatabaseUnavailable`.
    create : bool
        Create the tables when they are missing.

    Raises
    ------
    DatabaseUnavailable
        When the database cannot be opened or written (a read-only file, a missing folder).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> db = StudyDatabase(pathlib.Path(tempfile.mkdtemp()) / "study.db")
    >>> db.journal_mode()
    'wal'
    """

    def __init__(
        self, target: str | os.PathLike, busy_timeout: float = 5.0, create: bool = True
    ) -> None:
        self.url = database_url(target)
        self.is_sqlite = self.url.startswith("sqlite")
        if self.is_sqlite:
            path = self.url.replace("sqlite:///", "", 1)
            if path and path != ":memory:" and not path.startswith("file:"):
                folder = Path(path).resolve().parent
                if not folder.is_dir():
                    raise DatabaseUnavailable(
                        f"db: the folder {folder} of the study database does not exist"
                    )
                if Path(path).exists() and not os.access(path, os.W_OK):
                    raise DatabaseUnavailable(
                        f"db: the study database {path} is read-only; make it writable "
                        "(the app writes each step as it happens)"
                    )
                if not os.access(folder, os.W_OK):
                    raise DatabaseUnavailable(
                        f"db: the folder {folder} of the study database is not writable "
                        "(SQLite needs it for its write-ahead log)"
                    )
            self.engine: Engine = sa.create_engine(
                self.url, connect_args={"timeout": float(busy_timeout)}
            )

            @event.listens_for(self.engine, "connect")
            def _pragmas(dbapi_connection: Any, _record: Any) -> None:
                cursor = dbapi_connection.cursor()
                cursor.execute("PRAGMA journal_mode=WAL")
                # In WAL mode NORMAL keeps every committed transaction across a killed process.
                cursor.execute("PRAGMA synchronous=NORMAL")
                cursor.execute("PRAGMA foreign_keys=ON")
                cursor.close()
        else:
            self.engine = sa.create_engine(self.url)
        if create:
            try:
                metadata.create_all(self.engine)
                self._add_columns()
                if self.is_sqlite:
                    # A write at opening: a read-only database is found before the first step.
                    with self.engine.begin() as conn:
                        conn.exec_driver_sql(f"PRAGMA user_version={SCHEMA_VERSION}")
            except sa.exc.OperationalError as error:
                raise _explain(error, self.url) from None

    def _add_columns(self) -> None:
        inspector = sa.inspect(self.engine)
        for table, columns in _ADDED_COLUMNS.items():
            have = {c["name"] for c in inspector.get_columns(table)}
            missing = [(name, kind) for name, kind in columns if name not in have]
            if missing:
                with self.engine.begin() as conn:
                    for name, kind in missing:
                        conn.exec_driver_sql(f"ALTER TABLE {table} ADD COLUMN {name} {kind}")

    # -- plumbing --------------------------------------------------------------------------
    @contextmanager
    def _write(self) -> Iterator[Connection]:
        try:
            with self.engine.begin() as conn:
                yield conn
        except sa.exc.OperationalError as error:
            raise _explain(error, self.url) from None

    def _read(self, query: Any) -> list[dict[str, Any]]:
        try:
            with self.engine.connect() as conn:
                return [dict(row._mapping) for row in conn.execute(query)]
        except sa.exc.OperationalError as error:
            raise _explain(error, self.url) from None

    def journal_mode(self) -> str | None:
        """SQLite's journal mode (``'wal'``); None for other databases."""
        if not self.is_sqlite:
            return None
        with self.engine.connect() as conn:
            return str(conn.exec_driver_sql("PRAGMA journal_mode").scalar())

    def close(self) -> None:
        """Release every connection."""
        self.engine.dispose()

    # -- explanations ----------------------------------------------------------------------
    def record_explanations(
        self,
        task: str,
        k: int,
        names: Sequence[str],
        landmarks: Sequence[Any],
        kinds: Sequence[Any],
        settings: Mapping[str, Any],
    ) -> None:
        """Store what a task's explanations showed (the landmarks the games are judged by).

        Raises
        ------
        ValueError
            When the database already holds other landmarks for ``task``: games recorded with
            one set of strategy clusters cannot be analysed with another.
        """
        known = self.explanations(task)
        record = {
            "k": int(k), "names": list(names), "landmarks": json.loads(_dumps(landmarks)),
            "kinds": [list(x) for x in kinds],
        }  # fmt: skip
        if known is not None:
            if {key: known[key] for key in record} != record:
                raise ValueError(
                    f"explanations: the database holds other strategy landmarks for {task!r} "
                    f"(made with {known['settings']}); start with the same settings or a new "
                    "database"
                )
            return
        with self._write() as conn:
            conn.execute(
                explanations.insert().values(
                    task=task, k=int(k), names=_dumps(list(names)), landmarks=_dumps(landmarks),
                    kinds=_dumps([list(x) for x in kinds]), settings=_dumps(dict(settings)),
                    recorded_at=time.time(),
                )
            )  # fmt: skip

    def record_strategy_data(self, task: str, data: Mapping[str, Any]) -> None:
        """Store what a task's robots and measures need beyond the landmarks (once per task).

        Raises
        ------
        ValueError
            When the database already holds other data for ``task``.
        """
        text = _dumps(data)
        known = self._read(sa.select(strategy_data_table).where(strategy_data_table.c.task == task))
        if known:
            if json.loads(known[0]["data"]) != json.loads(text):
                raise ValueError(
                    f"strategy_data: the database holds other strategies for {task!r}; start "
                    "with the same settings or a new database"
                )
            return
        with self._write() as conn:
            conn.execute(
                strategy_data_table.insert().values(task=task, data=text, recorded_at=time.time())
            )

    def strategy_data(self, task: str) -> dict[str, Any] | None:
        """A task's recorded strategy data, or None."""
        rows = self._read(sa.select(strategy_data_table).where(strategy_data_table.c.task == task))
        return json.loads(rows[0]["data"]) if rows else None

    def explanations(self, task: str) -> dict[str, Any] | None:
        """A task's recorded explanations (``k``, ``names``, ``landmarks``, ``kinds``,
        ``settings``), or None."""
        rows = self._read(sa.select(explanations).where(explanations.c.task == task))
        if not rows:
            return None
        row = rows[0]
        for key in ("names", "landmarks", "kinds", "settings"):
            row[key] = json.loads(row[key])
        return row

    # -- participants ----------------------------------------------------------------------
    def participant(self, participant_id: str) -> dict[str, Any] | None:
        """The participant's row (``plan`` parsed), or None."""
        rows = self._read(sa.select(participants).where(participants.c.id == participant_id))
        if not rows:
            return None
        row = rows[0]
        row["plan"] = json.loads(row["plan"])
        return row

    def participants(self) -> list[dict[str, Any]]:
        """Every participant's row, in schedule order (``plan`` parsed)."""
        rows = self._read(sa.select(participants).order_by(participants.c.schedule_index))
        for row in rows:
            row["plan"] = json.loads(row["plan"])
        return rows

    def add_participant(
        self,
        participant_id: str,
        assign: Any,
    ) -> dict[str, Any]:
        """Add a participant at the next place of the schedule.

        Parameters
        ----------
        participant_id : str
        assign : callable
            ``assign(schedule_index) -> (condition, seed, plan)``: what the participant at that
            place of the schedule gets.

        Returns
        -------
        dict
            The new row. The place is taken inside the same transaction that writes the row,
            and a clash of two participants taking the same place is retried.
        """
        for _ in range(20):
            try:
                with self._write() as conn:
                    taken = conn.execute(
                        sa.select(sa.func.max(participants.c.schedule_index))
                    ).scalar()
                    index = 0 if taken is None else int(taken) + 1
                    condition, seed, plan = assign(index)
                    conn.execute(
                        participants.insert().values(
                            id=participant_id, condition=condition, schedule_index=index,
                            seed=int(seed), plan=_dumps(plan), position=0,
                            created_at=time.time(),
                        )
                    )  # fmt: skip
                row = self.participant(participant_id)
                assert row is not None
                return row
            except sa.exc.IntegrityError:
                if self.participant(participant_id) is not None:
                    raise ValueError(
                        f"participant: got {participant_id!r}; expected a new id (it exists)"
                    ) from None
                continue
        raise DatabaseUnavailable("could not take a place in the schedule after 20 tries")

    def update_participant(self, participant_id: str, **values: Any) -> None:
        """Set columns of a participant's row (``position``, ``consented_at``, ``finished_at``)."""
        with self._write() as conn:
            conn.execute(
                participants.update().where(participants.c.id == participant_id).values(**values)
            )

    def add_session(self, participant_id: str, client: str | None = None) -> int:
        """Record a page load; return the session's id."""
        with self._write() as conn:
            result = conn.execute(
                sessions.insert().values(
                    participant_id=participant_id, started_at=time.time(),
                    client=(client or "")[:256],
                )
            )  # fmt: skip
            return int(result.inserted_primary_key[0])

    # -- games -----------------------------------------------------------------------------
    def add_game(self, participant_id: str, **values: Any) -> dict[str, Any]:
        """Start a game (``task``, ``part``, ``position``, ``explained``, ``robot_cluster``,
        ``robot_fixed``, ``seed``); return its row."""
        with self._write() as conn:
            result = conn.execute(
                games.insert().values(
                    participant_id=participant_id, started_at=time.time(), status="playing",
                    steps=0, **values,
                )
            )  # fmt: skip
            game_id = int(result.inserted_primary_key[0])
        game = self.game(game_id)
        assert game is not None
        return game

    def game(self, game_id: int) -> dict[str, Any] | None:
        """A game's row, or None."""
        rows = self._read(sa.select(games).where(games.c.id == int(game_id)))
        return rows[0] if rows else None

    def game_at(self, participant_id: str, position: int) -> dict[str, Any] | None:
        """The participant's game at ``position`` of its plan, or None."""
        rows = self._read(
            sa.select(games).where(
                (games.c.participant_id == participant_id) & (games.c.position == int(position))
            )
        )
        return rows[0] if rows else None

    def games(self, participant_id: str | None = None) -> list[dict[str, Any]]:
        """Every game (of one participant), in order."""
        query = sa.select(games).order_by(games.c.participant_id, games.c.position)
        if participant_id is not None:
            query = query.where(games.c.participant_id == participant_id)
        return self._read(query)

    def add_step(
        self,
        game_id: int,
        t: int,
        state: Sequence[float],
        human_action: int | Sequence[float],
        robot_action: int | Sequence[float],
        next_state: Sequence[float],
        belief: Sequence[float],
        followed: int,
        client_time: float | None = None,
        end: Mapping[str, Any] | None = None,
    ) -> None:
        """Write one step (and, with ``end``, the game's end: ``success``) in one transaction.

        An action is a whole number (a discrete move) or a vector of controls; controls go to
        ``human_control`` and ``robot_control``, with -1 in the action columns.
        """
        now = time.time()
        controls = not isinstance(human_action, numbers.Integral)
        row = {
            "game_id": int(game_id), "t": int(t), "state": _dumps(_vector(state)),
            "human_action": -1 if controls else int(human_action),
            "robot_action": -1 if controls else int(robot_action),
            "next_state": _dumps(_vector(next_state)),
            "belief": _dumps([round(float(b), 6) for b in belief]), "followed": int(followed),
            "time": now, "client_time": client_time,
            "human_control": _dumps(_vector(human_action)) if controls else None,
            "robot_control": _dumps(_vector(robot_action)) if controls else None,
        }  # fmt: skip
        with self._write() as conn:
            # Statements built once and bound per step: building them costs more than the write.
            conn.execute(_INSERT_STEP, row)
            if end is None:
                conn.execute(_COUNT_STEPS, {"gid": int(game_id), "n": int(t) + 1})
            else:
                conn.execute(
                    _END_GAME,
                    {"gid": int(game_id), "n": int(t) + 1, "now": now, "ok": bool(end["success"])},
                )

    def steps(self, game_id: int) -> list[dict[str, Any]]:
        """A game's steps in order (``state``, ``next_state``, ``belief`` and the controls parsed)."""
        rows = self._read(
            sa.select(steps).where(steps.c.game_id == int(game_id)).order_by(steps.c.t)
        )
        for row in rows:
            for key in ("state", "next_state", "belief", "human_control", "robot_control"):
                if row[key] is not None:
                    row[key] = json.loads(row[key])
        return rows

    # -- questionnaires --------------------------------------------------------------------
    def add_responses(
        self, participant_id: str, game_id: int, answers: Mapping[str, int], then: Mapping[str, Any]
    ) -> None:
        """Write a questionnaire's answers and move the participant on, in one transaction."""
        now = time.time()
        with self._write() as conn:
            for item, value in answers.items():
                conn.execute(
                    responses.insert().values(
                        participant_id=participant_id, game_id=int(game_id), item=str(item),
                        value=int(value), answered_at=now,
                    )
                )  # fmt: skip
            conn.execute(
                participants.update().where(participants.c.id == participant_id).values(**then)
            )

    def responses(self, participant_id: str | None = None) -> list[dict[str, Any]]:
        """Every questionnaire answer (of one participant)."""
        query = sa.select(responses).order_by(responses.c.id)
        if participant_id is not None:
            query = query.where(responses.c.participant_id == participant_id)
        return self._read(query)

    def counts(self) -> dict[str, int]:
        """Rows per table."""
        out = {}
        for table in (
            participants,
            sessions,
            games,
            steps,
            responses,
            explanations,
            strategy_data_table,
        ):
            rows = self._read(sa.select(sa.func.count()).select_from(table))
            out[table.name] = int(next(iter(rows[0].values())))
        return out
