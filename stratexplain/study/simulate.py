"""Simulated participants: scripted people who take the study through the app's own HTTP API.

``python -m stratexplain.study.simulate --db study.db --participants 8 --concurrency 4 --seed 0``
starts the app on a free 127.0.0.1 port against ``--db`` (unless ``--url`` names a running one)
and sends ``--participants`` simulated participants through it, ``--concurrency`` at a time. Each
makes the calls the page makes: start, consent, Next on each explanation, one step per move,
the questionnaire's answers. In the games it plays with the package's simulated people
(:func:`stratexplain.tasks.maze.study.simulated_player`): after an explanation a ``follower`` of
the explained strategy, without one (``no_explanation``) a person playing a strategy of its own
choosing (``random``), in part 3 the ``adaptive`` person who infers the robot's strategy from its
moves. In social navigation (:func:`stratexplain.tasks.socialnav.study.simulated_player`) the
person is a seeded, noisy follower of a strategy's feedback law for its own unicycle: the explained
strategy's after an explanation, a strategy drawn at random otherwise; it sends one control per
tick, as the page does while keys are held. The questionnaires are answered with seeded variation
around a per-participant level (the negatively worded items mirrored), with no built-in effect of
the condition.

Paper: Sec. VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import argparse
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import httpx
import numpy as np

from stratexplain.study.protocol import task_module
from stratexplain.study.schema import FLUENCY_REVERSED, LIKERT_RANGE

__all__ = [
    "ParticipantRun",
    "answer_questionnaire",
    "free_port",
    "run_participant",
    "sample_peak_memory",
    "simulate_participants",
    "start_app",
    "stop_app",
]


@dataclass
class ParticipantRun:
    """What one simulated participant did: its id, condition, games, steps and request times."""

    participant: str
    condition: str = ""
    games: int = 0
    steps: int = 0
    finished: bool = False
    step_seconds: list[float] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)


def free_port() -> int:
    """A free TCP port on 127.0.0.1."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start_app(
    db: str, port: int | None = None, extra: Sequence[str] = (), timeout: float = 600.0,
    log: Any = None,
) -> tuple[subprocess.Popen, str]:  # fmt: skip
    """Start ``python -m stratexplain.study.app`` on 127.0.0.1; return the process and its URL.

    Waits until ``/api/health`` answers (the first start makes the explanations, which takes
    a while); raises RuntimeError with the app's output when it exits first.
    """
    port = port or free_port()
    cmd = [sys.executable, "-m", "stratexplain.study.app", "--db", str(db), "--port", str(port)]
    proc = subprocess.Popen(
        [*cmd, *extra], stdout=log or subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            out = proc.stdout.read() if proc.stdout else ""
            raise RuntimeError(f"the study app exited with {proc.returncode}: {out}")
        try:
            if httpx.get(f"{url}/api/health", timeout=1.0).status_code == 200:
                return proc, url
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    stop_app(proc)
    raise RuntimeError(f"the study app did not answer on {url} within {timeout} s")


def stop_app(proc: subprocess.Popen, timeout: float = 10.0) -> None:
    """Stop the app started by :func:`start_app` (by its pid)."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout)


def answer_questionnaire(
    items: Sequence[str], rng: np.random.Generator, level: float
) -> dict[str, int]:
    """Seeded Likert answers around ``level``; negatively worded items mirrored (8 - x)."""
    lo, hi = LIKERT_RANGE
    out = {}
    for item in items:
        value = level + rng.normal(0.0, 0.8)
        if item in FLUENCY_REVERSED:
            value = lo + hi - value
        out[item] = int(np.clip(np.rint(value), lo, hi))
    return out


def _post(client: httpx.Client, path: str, body: dict[str, Any]) -> dict[str, Any]:
    response = client.post(path, json=body)
    data = response.json()
    if response.status_code != 200:
        raise RuntimeError(f"{path}: {response.status_code} {data.get('error')}")
    return data


def run_participant(
    url: str,
    participant: str,
    seed: int,
    step_seconds: float = 0.0,
    stop_at: tuple[int, int] | None = None,
) -> ParticipantRun:
    """Take one simulated participant through the study at ``url``.

    With ``stop_at=(g, t)`` it leaves (as a closed browser would) after ``t`` steps of its game
    ``g`` (0-based, counted from the games it finished in this call). A participant that was
    left mid-game resumes there; without the explanation it saw, it plays that game as a person
    who chose a strategy of its own.
    """
    rng = np.random.default_rng(seed)
    level = float(np.clip(rng.normal(5.0, 0.8), 2.0, 6.5))
    run = ParticipantRun(participant)
    knowledge: dict[str, tuple[Any, Any, list[str]]] = {}
    with httpx.Client(base_url=url, timeout=60.0) as client:

        def learn(task: str) -> tuple[Any, Any, list[str]]:
            # What the explanation screens show: the strategies' names and landmark states.
            if task not in knowledge:
                info = client.get(f"/api/explanations/{task}").json()
                module = task_module(task)
                if "strategy_data" in info:
                    # Social navigation: the strategies' feedback laws, which its people follow.
                    known = module.landmarks_from(info["landmarks"], data=info["strategy_data"])
                else:
                    known = module.landmarks_from(info["landmarks"])
                knowledge[task] = (module, known, info["names"])
            return knowledge[task]

        screen = _post(client, "/api/start", {"participant": participant})
        run.condition = screen["condition"]
        explained = -1
        while screen["kind"] != "done":
            kind, pos = screen["kind"], screen["position"]
            if kind == "consent":
                screen = _post(
                    client,
                    f"/api/participant/{participant}/consent",
                    {"position": pos, "agree": True},
                )
            elif kind == "explanation":
                task = screen["task"]
                learn(task)
                name = (screen.get("explanation") or {}).get("name")
                explained = knowledge[task][2].index(name) if name else -1
                screen = _post(client, f"/api/participant/{participant}/next", {"position": pos})
            elif kind == "game":
                module, landmarks, _ = learn(screen["task"])
                person = (
                    "adaptive"
                    if screen["part"] == 3
                    else ("follower" if explained >= 0 else "random")
                )
                player = module.simulated_player(
                    landmarks, explained, person, int(rng.integers(2**31 - 1))
                )
                view = screen["view"]
                played = 0
                while True:
                    if stop_at is not None and (run.games, played) == tuple(stop_at):
                        return run
                    action = player.act(view["state"], view["t"])
                    started = time.perf_counter()
                    reply = _post(
                        client, f"/api/participant/{participant}/step",
                        {"game": screen["game"], "t": view["t"], "action": action, "client_time": time.time() * 1000},
                    )  # fmt: skip
                    run.step_seconds.append(time.perf_counter() - started)
                    run.steps += 1
                    played += 1
                    player.observe(
                        reply["state"], reply["robot_action"], reply["next_state"], reply["t"]
                    )
                    view = reply["view"]
                    if step_seconds:
                        time.sleep(step_seconds)
                    if reply["done"]:
                        run.games += 1
                        screen = reply["screen"]
                        break
                explained = -1
            elif kind == "questionnaire":
                answers = answer_questionnaire(list(screen["items"]), rng, level)
                screen = _post(
                    client,
                    f"/api/participant/{participant}/answers",
                    {"position": pos, "answers": answers},
                )
            else:
                raise RuntimeError(f"unknown screen {kind!r}")
        run.finished = True
    return run


def sample_peak_memory(
    pid: int, stop: threading.Event, peak: list[int], interval: float = 0.2
) -> None:
    """Keep ``peak[0]`` at the largest resident memory (bytes) of process ``pid`` until ``stop``.

    Meant for a thread beside a running server; it returns early when the process is gone. It
    samples at least once, even when ``stop`` is set before it starts.
    """
    import psutil

    try:
        process = psutil.Process(pid)
        while True:
            peak[0] = max(peak[0], process.memory_info().rss)
            if stop.wait(interval):
                return
    except psutil.Error:
        return


def simulate_participants(
    url: str,
    participants: int,
    concurrency: int = 1,
    seed: int = 0,
    step_seconds: float = 0.0,
    server_pid: int | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run ``participants`` simulated participants against ``url``, ``concurrency`` at a time.

    Returns
    -------
    dict
        ``runs`` (one :class:`ParticipantRun` each), ``seconds`` (wall time), ``steps``,
        ``step_median_ms`` and ``step_p95_ms`` (request times of the steps) and, with
        ``server_pid``, ``server_peak_rss_mib`` (the server's largest resident memory).
    """
    from stratexplain.progress import progress_bar as tqdm

    if participants < 1 or concurrency < 1:
        raise ValueError(
            f"participants, concurrency: got {participants}, {concurrency}; expected >= 1 each"
        )
    seeds = np.random.SeedSequence(seed).spawn(participants)
    stop, peak = threading.Event(), [0]
    sampler = None
    if server_pid is not None:
        sampler = threading.Thread(
            target=sample_peak_memory, args=(server_pid, stop, peak), daemon=True
        )
        sampler.start()
    started = time.perf_counter()
    runs: list[ParticipantRun] = []
    with ThreadPoolExecutor(max_workers=concurrency) as pool:
        futures = [
            pool.submit(run_participant, url, f"sim{seed}-{i:03d}", int(s.generate_state(1)[0]), step_seconds)
            for i, s in enumerate(seeds)
        ]  # fmt: skip
        for future in tqdm(futures, desc="participants", disable=not progress):
            runs.append(future.result())
    seconds = time.perf_counter() - started
    stop.set()
    if sampler is not None:
        sampler.join()
    times = np.array([t for r in runs for t in r.step_seconds]) * 1000
    out = {
        "runs": runs,
        "seconds": seconds,
        "steps": int(times.size),
        "step_median_ms": float(np.median(times)) if times.size else float("nan"),
        "step_p95_ms": float(np.percentile(times, 95)) if times.size else float("nan"),
    }
    if server_pid is not None:
        out["server_peak_rss_mib"] = peak[0] / 2**20
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """The command line."""
    p = argparse.ArgumentParser(
        prog="python -m stratexplain.study.simulate",
        description="Send simulated participants through the study app's API.",
    )
    p.add_argument("--db", help="the study database (the app is started against it)")
    p.add_argument("--url", help="a running app instead (e.g. http://127.0.0.1:8000)")
    p.add_argument("--participants", type=int, default=8)
    p.add_argument("--concurrency", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--step-seconds", type=float, default=0.0, help="pause after each move")
    p.add_argument("--app-args", default="", help="more options of the app (a quoted string)")
    args = p.parse_args(argv)
    if not args.url and not args.db:
        p.error("give --db (to start the app) or --url (of a running app)")
    proc = None
    try:
        url = args.url
        if not url:
            proc, url = start_app(args.db, extra=args.app_args.split())
        result = simulate_participants(
            url, args.participants, args.concurrency, args.seed, args.step_seconds,
            server_pid=None if proc is None else proc.pid,
        )  # fmt: skip
    except (RuntimeError, ValueError, httpx.HTTPError) as error:
        print(f"simulate: {error}", file=sys.stderr)
        return 2
    finally:
        if proc is not None:
            stop_app(proc)
    runs = result["runs"]
    memory = (
        f", server peak memory {result['server_peak_rss_mib']:.0f} MiB"
        if "server_peak_rss_mib" in result
        else ""
    )
    print(
        f"simulate: {sum(r.finished for r in runs)}/{len(runs)} participants finished, "
        f"{sum(r.games for r in runs)} games, {result['steps']} steps in {result['seconds']:.1f} s; "
        f"step request median {result['step_median_ms']:.1f} ms, p95 {result['step_p95_ms']:.1f} ms"
        f"{memory}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
