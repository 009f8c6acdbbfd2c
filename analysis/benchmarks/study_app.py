"""Time a maze move in the study app, from key press to redraw, alone and beside 3 other players.

Run with ``python -m analysis.benchmarks.study_app``. It starts the app on a free 127.0.0.1 port
(a fresh database in a temporary folder; ``--media-dir`` reuses made explanations) and measures:

- ``game step``: :meth:`stratexplain.tasks.maze.study.StudyGame.step` in this process (the robot's
  act and belief update and the rules; no HTTP, no database): the floor under the rest;
- ``request``: a step's HTTP round trip as a script makes it (the page's own request);
- ``key to redraw``: in headless Chromium, from the ``keydown`` event to the frame after the
  canvas is drawn again (``performance.now()`` in the page), when Chromium is installed.

Each of the last two runs alone, then with 3 simulated participants playing at a person's pace
(``--pace`` seconds between moves) in the same app, and prints median and 95th percentile and
the ratio of the loaded run to the alone run.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import httpx
import numpy as np

from analysis.benchmarks.study_players import (
    add_app_arguments,
    other_players,
    start_bench_app,
    to_game,
)
from stratexplain.study.app.chromium import chromium_available, headless_chromium, wait_for
from stratexplain.study.simulate import stop_app
from stratexplain.tasks.maze import study as maze_study

KEYS = {0: "\ue00d", 1: "\ue013", 2: "\ue015", 3: "\ue012", 4: "\ue014"}  # selenium key codes


def _stats(ms: Sequence[float]) -> str:
    a = np.asarray(ms, dtype=float)
    return f"median {np.median(a):6.1f} ms  p95 {np.percentile(a, 95):6.1f} ms  (n={a.size})"


def _knowledge(url: str) -> object:
    info = httpx.get(f"{url}/api/explanations/maze").json()
    return maze_study.landmarks_from(info["landmarks"])


def time_requests(url: str, n: int, pace: float, tag: str) -> list[float]:
    """Round-trip ms of ``n`` step requests (new participants whenever a game ends)."""
    landmarks = _knowledge(url)
    out: list[float] = []
    with httpx.Client(base_url=url, timeout=30) as client:
        i = 0
        while len(out) < n:
            pid = f"bench-{tag}-{i}"
            i += 1
            screen = to_game(client, pid)
            player = maze_study.simulated_player(landmarks, 0, "random", seed=i)
            view = screen["view"]
            while not view["done"] and len(out) < n:
                action = player.act(view["state"], view["t"])
                start = time.perf_counter()
                reply = client.post(
                    f"/api/participant/{pid}/step",
                    json={"game": screen["game"], "t": view["t"], "action": action},
                ).json()
                out.append((time.perf_counter() - start) * 1000)
                player.observe(
                    reply["state"], reply["robot_action"], reply["next_state"], reply["t"]
                )
                view = reply["view"]
                time.sleep(pace)
    return out


def time_key_presses(url: str, n: int, pace: float, tag: str) -> list[float] | None:
    """Key-press-to-redraw ms of ``n`` moves in headless Chromium (None without Chromium)."""
    if not chromium_available():
        return None
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    session = headless_chromium(1000, 900)
    landmarks = _knowledge(url)
    latencies: list[float] = []

    def wait(script: str) -> object:
        return wait_for(session, script, timeout=20.0, interval=0.02)

    try:
        i = 0
        while len(latencies) < n:
            i += 1
            session.get(f"{url}/?participant=bench-{tag}-key-{i}")
            wait("return document.getElementById('agree')")
            session.find_element(By.ID, "agree").click()
            wait("return document.getElementById('next')")
            session.find_element(By.ID, "next").click()
            wait("return document.getElementById('game')")
            # A person who plays a strategy of its own: it does not look at the robot's moves.
            player = maze_study.simulated_player(landmarks, -1, "random", seed=i)
            while len(latencies) < n:
                view = session.execute_script("return window.studyApp.view")
                if (
                    session.execute_script("return window.studyApp.screen.kind") != "game"
                    or view["done"]
                ):
                    break
                count = session.execute_script("return window.studyLatencies.length")
                ActionChains(session).send_keys(
                    KEYS[player.act(view["state"], view["t"])]
                ).perform()
                wait(f"return window.studyLatencies.length > {count}")
                latencies.append(
                    float(session.execute_script("return window.studyLatencies.at(-1)"))
                )
                time.sleep(pace)
        return latencies
    finally:
        session.quit()


def time_game_steps(url: str, n: int) -> list[float]:
    """ms of ``StudyGame.step`` in this process (robot and rules only)."""
    landmarks = _knowledge(url)
    rng = np.random.default_rng(0)
    out: list[float] = []
    game = maze_study.StudyGame(landmarks, 0, False, seed=0)
    while len(out) < n:
        if game.done:
            game = maze_study.StudyGame(
                landmarks, int(rng.integers(landmarks.k)), False, seed=len(out)
            )
        start = time.perf_counter()
        game.step(int(rng.integers(5)))
        out.append((time.perf_counter() - start) * 1000)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=120, help="moves timed per measurement")
    parser.add_argument("--pace", type=float, default=0.25, help="seconds between moves")
    add_app_arguments(parser)
    args = parser.parse_args(argv)
    proc, url = start_bench_app(args, "maze")
    try:
        print(f"game step (in process):      {_stats(time_game_steps(url, 2000))}")
        results = {}
        for load in (0, 3):
            with other_players(url, load, step_seconds=args.pace):
                time.sleep(1.0 if load else 0.0)
                tag = f"l{load}"
                requests = time_requests(url, args.moves, args.pace, tag)
                keys = time_key_presses(url, args.moves, args.pace, tag)
            results[load] = (requests, keys)
            label = "alone" if load == 0 else f"with {load} others"
            print(f"request, {label:15s}       {_stats(requests)}")
            if keys is not None:
                print(f"key to redraw, {label:15s} {_stats(keys)}")
        for i, name in ((0, "request"), (1, "key to redraw")):
            alone, loaded = results[0][i], results[3][i]
            if alone and loaded:
                ratio = np.median(loaded) / np.median(alone)
                print(f"ratio {name} median, with 3 others / alone: {ratio:.2f}")
    finally:
        stop_app(proc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
