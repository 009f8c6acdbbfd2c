"""The study app's command line: open the database, make (or read) the explanations, serve.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from stratexplain.study.db import DatabaseUnavailable, StudyDatabase

__all__ = ["build_service", "main", "parser"]


def parser() -> argparse.ArgumentParser:
    """The command line's options."""
    p = argparse.ArgumentParser(
        prog="python -m stratexplain.study.app",
        description="Run the user study in the browser: consent, explanations, games with the "
        "robot partner and the fluency questionnaires, every step recorded in the database.",
    )
    p.add_argument("--db", required=True, help="SQLite file (WAL mode) or SQLAlchemy URL")
    p.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the condition schedule and draws")
    p.add_argument(
        "--media-dir",
        default=None,
        help="cache of the explanations (default: study_media beside an SQLite file, else "
        "./study_media)",
    )
    p.add_argument("--demonstrations", type=int, default=60, help="demonstrations explained")
    p.add_argument("--frame-stride", type=int, default=1, help="video frame stride")
    p.add_argument("--freeze-seconds", type=float, default=4.0, help="landmark video freeze")
    p.add_argument(
        "--busy-timeout", type=float, default=5.0, help="seconds a locked DB is waited for"
    )
    p.add_argument(
        "--tasks", nargs="+", default=["maze", "socialnav"],
        help="tasks played, in order (default: maze socialnav)",
    )  # fmt: skip
    p.add_argument(
        "--k", action="append", default=[], metavar="TASK=K",
        help="the number of strategy clusters of a task (e.g. socialnav=3); default: chosen by "
        "silhouette analysis of the demonstrations",
    )  # fmt: skip
    return p


def _ks(values: Sequence[str]) -> dict[str, int]:
    out = {}
    for value in values:
        task, _, k = value.partition("=")
        if not task or not k.isdigit() or int(k) < 1:
            raise ValueError(f"--k: got {value!r}; expected TASK=K with K a whole number >= 1")
        out[task] = int(k)
    return out


def _media_dir(args: argparse.Namespace) -> Path:
    if args.media_dir:
        return Path(args.media_dir)
    if "://" not in args.db:
        return Path(args.db).resolve().parent / "study_media"
    return Path("study_media")


def build_service(args: argparse.Namespace):  # noqa: ANN201
    """The :class:`~stratexplain.study.app.server.StudyService` the options describe."""
    from stratexplain.study.app.explanations import prepare_explanations
    from stratexplain.study.app.server import StudyService
    from stratexplain.tasks import get_task

    ks = _ks(args.k)
    unknown = sorted(set(ks) - set(args.tasks))
    if unknown:
        raise ValueError(f"--k: got tasks {unknown}; expected tasks among --tasks {args.tasks}")
    db = StudyDatabase(args.db, busy_timeout=args.busy_timeout)
    media = {}
    for task in args.tasks:
        media[task] = prepare_explanations(
            _media_dir(args) / task, get_task(task), n_demonstrations=args.demonstrations,
            seed=args.seed, frame_stride=args.frame_stride, freeze_seconds=args.freeze_seconds,
            k=ks.get(task),
        )  # fmt: skip
    return StudyService(db, media, seed=args.seed)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the app until interrupted; 2 when the database cannot be used."""
    args = parser().parse_args(argv)
    try:
        service = build_service(args)
    except DatabaseUnavailable as error:
        print(f"study app: {error}", file=sys.stderr)
        return 2
    except ValueError as error:
        print(f"study app: {error}", file=sys.stderr)
        return 2
    import uvicorn

    from stratexplain.study.app.server import create_app

    print(f"study app: http://{args.host}:{args.port}/ (database {service.db.url})", flush=True)
    uvicorn.run(create_app(service), host=args.host, port=args.port, log_level="warning")
    return 0
