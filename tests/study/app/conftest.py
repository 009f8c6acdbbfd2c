"""Fixtures of the study-app tests: small cached explanations, a service, a running app."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from stratexplain.study.app.explanations import ExplanationMedia, prepare_explanations
from stratexplain.study.app.server import StudyService
from stratexplain.study.db import StudyDatabase
from stratexplain.study.simulate import start_app, stop_app
from stratexplain.tasks import get_task

#: Small explanations (fewer demonstrations, short videos) to keep the tests quick.
SETTINGS = {"n_demonstrations": 40, "seed": 0, "frame_stride": 4, "freeze_seconds": 0.5}


@pytest.fixture(scope="session")
def media_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("study_media")


@pytest.fixture(scope="session")
def study_media(media_dir: Path) -> ExplanationMedia:
    return prepare_explanations(media_dir / "maze", get_task("maze"), **SETTINGS)


def app_args(media_dir: Path, tasks: tuple[str, ...] = ("maze",)) -> list[str]:
    """The app's options that reuse the fixtures' explanations (the maze alone by default)."""
    return [
        "--media-dir", str(media_dir), "--demonstrations", str(SETTINGS["n_demonstrations"]),
        "--seed", str(SETTINGS["seed"]), "--frame-stride", str(SETTINGS["frame_stride"]),
        "--freeze-seconds", str(SETTINGS["freeze_seconds"]), "--tasks", *tasks,
        *(["--k", f"socialnav={SOCIALNAV_K}"] if "socialnav" in tasks else []),
    ]  # fmt: skip


#: Social navigation's explanations: the paper's 3 strategy clusters, so a plan stays short.
SOCIALNAV_K = 3


@pytest.fixture(scope="session")
def socialnav_media(media_dir: Path) -> ExplanationMedia:
    return prepare_explanations(
        media_dir / "socialnav", get_task("socialnav"), k=SOCIALNAV_K, **SETTINGS
    )


@pytest.fixture
def service(tmp_path: Path, study_media: ExplanationMedia) -> StudyService:
    return StudyService(StudyDatabase(tmp_path / "study.db"), {"maze": study_media}, seed=0)


@contextmanager
def running_app(
    db: Path, media_dir: Path, log: Path | None = None, tasks: tuple[str, ...] = ("maze",)
) -> Iterator[tuple[object, str]]:
    """The app as its own process on a free 127.0.0.1 port, stopped by its pid afterwards."""
    handle = open(log, "a") if log else None  # noqa: SIM115
    proc, url = start_app(str(db), extra=app_args(media_dir, tasks), log=handle)
    try:
        yield proc, url
    finally:
        stop_app(proc)
        if handle:
            handle.close()
