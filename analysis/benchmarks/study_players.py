"""What the study app's benchmarks share: the app's options, its start, a participant's first
game, and simulated participants playing in the background.

Used by :mod:`analysis.benchmarks.study_app` (the maze) and
:mod:`analysis.benchmarks.study_socialnav` (social navigation).
"""

from __future__ import annotations

import argparse
import contextlib
import subprocess
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

import httpx

from stratexplain.study.simulate import run_participant, start_app


def add_app_arguments(parser: argparse.ArgumentParser) -> None:
    """The app's options that the benchmarks pass through (see ``stratexplain.study.app``)."""
    parser.add_argument("--media-dir", default=None, help="explanations cache to reuse")
    parser.add_argument("--demonstrations", type=int, default=60)
    parser.add_argument("--frame-stride", type=int, default=1)
    parser.add_argument("--freeze-seconds", type=float, default=4.0)


def start_bench_app(
    args: argparse.Namespace, task: str, more: Sequence[str] = ()
) -> tuple[subprocess.Popen, str]:
    """Start the app for ``task`` alone on a fresh database in a temporary folder.

    Returns the process and its URL; the explanations go to ``args.media_dir`` when given (made
    once, then read), else into the temporary folder.
    """
    folder = Path(tempfile.mkdtemp(prefix=f"study_{task}_bench_"))
    extra = [
        "--media-dir", args.media_dir or str(folder / "media"), "--tasks", task,
        "--demonstrations", str(args.demonstrations), "--frame-stride", str(args.frame_stride),
        "--freeze-seconds", str(args.freeze_seconds), *more,
    ]  # fmt: skip
    return start_app(str(folder / "bench.db"), extra=extra)


def to_game(client: httpx.Client, pid: str) -> dict:
    """Start participant ``pid``, consent, and return the screen of its first game."""
    client.post("/api/start", json={"participant": pid})
    client.post(f"/api/participant/{pid}/consent", json={"position": 0, "agree": True})
    return client.post(f"/api/participant/{pid}/next", json={"position": 1}).json()


@contextlib.contextmanager
def other_players(
    url: str, count: int, step_seconds: float, join_seconds: float = 120.0
) -> Iterator[None]:
    """``count`` simulated participants playing whole sessions at ``url`` while the block runs.

    Each plays one session after another (``step_seconds`` between moves) until the block ends;
    the block's exit waits up to ``join_seconds`` for the sessions in flight to finish. A
    participant whose app went away stops quietly.
    """
    stop = threading.Event()

    def play(j: int) -> None:
        k = 0
        while not stop.is_set():
            try:
                run_participant(url, f"load{j}-{k}", seed=100 * j + k, step_seconds=step_seconds)
            except (httpx.HTTPError, RuntimeError):
                return  # the app was stopped under a participant in flight
            k += 1

    threads = [threading.Thread(target=play, args=(j,), daemon=True) for j in range(count)]
    for thread in threads:
        thread.start()
    try:
        yield
    finally:
        stop.set()
        for thread in threads:
            thread.join(timeout=join_seconds)
