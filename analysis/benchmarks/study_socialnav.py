"""Time a social-navigation tick of the study app against its 100 ms, alone and with 4 at once.

Run with ``python -m analysis.benchmarks.study_socialnav``. It starts the app (social navigation
only) on a free 127.0.0.1 port against a fresh database in a temporary folder (``--media-dir``
reuses made explanations) and measures:

- the server's parts of a tick in this process: the robots' feedback policy
  (:meth:`stratexplain.tasks.socialnav.study.StudyGame.robot_controls`), the dynamics (the RK4
  step of :func:`~stratexplain.tasks.socialnav.partner.unicycle_step`), the whole
  ``StudyGame.step`` and the database commit of the step row
  (:meth:`stratexplain.study.db.StudyDatabase.add_step`, SQLite WAL);
- ``request``: a tick's HTTP round trip as the page makes it (all of the above and the API);
- in headless Chromium (when installed), a game played with held arrow keys: the canvas redraw
  alone (``drawNav``) and the tick from its start to the frame after the redraw;

the request and Chromium runs once alone and once while 3 simulated participants play
social navigation at the game's 10 Hz in the same app (4 at once), sampling the server's
resident memory (peak RSS). Each line gives median, 95th percentile and the share within the
100 ms tick; the loaded lines give their ratio to the alone run.
"""

from __future__ import annotations

import argparse
import tempfile
import threading
import time
from collections.abc import Sequence
from pathlib import Path

import httpx
import numpy as np

from analysis.benchmarks.study_players import (
    add_app_arguments,
    other_players,
    start_bench_app,
    to_game,
)
from stratexplain.study.app.chromium import chromium_available, headless_chromium, wait_for
from stratexplain.study.db import StudyDatabase
from stratexplain.study.simulate import sample_peak_memory, stop_app
from stratexplain.tasks.socialnav import study as sn
from stratexplain.tasks.socialnav.partner import unicycle_step

TICK_MS = 100.0


def _stats(ms: Sequence[float]) -> str:
    a = np.asarray(ms, dtype=float)
    within = float(np.mean(a <= TICK_MS)) * 100
    return (
        f"median {np.median(a):7.2f} ms  p95 {np.percentile(a, 95):7.2f} ms  "
        f"within tick {within:5.1f}%  (n={a.size})"
    )


def _knowledge(url: str) -> sn.SocialNavKnowledge:
    info = httpx.get(f"{url}/api/explanations/socialnav").json()
    return sn.landmarks_from(info["landmarks"], data=info["strategy_data"])


def time_server_parts(url: str, folder: Path, n: int) -> dict[str, list[float]]:
    """ms of the robots' policy, the dynamics, the game step and the step's commit."""
    knowledge = _knowledge(url)
    db = StudyDatabase(folder / "parts.db")
    db.add_participant("parts", lambda i: ("videos", 0, [{"kind": "done"}]))
    rng = np.random.default_rng(0)
    out: dict[str, list[float]] = {"policy": [], "dynamics": [], "step": [], "commit": []}
    game_row, game = None, None
    while len(out["step"]) < n:
        if game is None or game.done:
            cluster = int(rng.integers(knowledge.k))
            game = sn.StudyGame(knowledge, cluster)
            game_row = db.add_game(
                "parts", task="socialnav", part=1, position=len(db.games("parts")),
                explained=cluster, robot_cluster=cluster, robot_fixed=False, seed=0,
            )  # fmt: skip
        action = [float(rng.uniform(-1, 1)), float(rng.uniform(-0.17, 0.17))]
        t0 = time.perf_counter()
        u = game.robot_controls(game.state)
        t1 = time.perf_counter()
        unicycle_step(game.state, u)
        t2 = time.perf_counter()
        step = game.step(action)
        t3 = time.perf_counter()
        db.add_step(
            game_row["id"], step["t"], step["state"], step["human_action"], step["robot_action"],
            step["next_state"], step["belief"], step["followed"],
            end={"success": step["success"]} if step["done"] else None,
        )  # fmt: skip
        t4 = time.perf_counter()
        for key, dt in zip(out, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
            out[key].append(dt * 1000)
    db.close()
    return out


def time_requests(url: str, n: int, tag: str) -> list[float]:
    """Round-trip ms of ``n`` tick requests at 10 Hz (new participants when a game ends)."""
    knowledge = _knowledge(url)
    out: list[float] = []
    with httpx.Client(base_url=url, timeout=30) as client:
        i = 0
        while len(out) < n:
            pid = f"bench-{tag}-{i}"
            i += 1
            screen = to_game(client, pid)
            player = sn.simulated_player(knowledge, -1, "random", seed=i)
            view = screen["view"]
            while not view["done"] and len(out) < n:
                action = player.act(view["state"], view["t"])
                start = time.perf_counter()
                reply = client.post(
                    f"/api/participant/{pid}/step",
                    json={"game": screen["game"], "t": view["t"], "action": action},
                ).json()
                ms = (time.perf_counter() - start) * 1000
                out.append(ms)
                view = reply["view"]
                time.sleep(max(0.0, TICK_MS - ms) / 1000)
    return out


def time_browser(url: str, games: int, tag: str) -> tuple[list[float], list[float]] | None:
    """Redraw ms and tick-to-frame ms of ``games`` games with held keys (None without Chromium)."""
    if not chromium_available():
        return None
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    session = headless_chromium(900, 900)

    def wait(script: str) -> object:
        return wait_for(session, script, timeout=40.0, interval=0.02)

    draws: list[float] = []
    ticks: list[float] = []
    try:
        for i in range(games):
            session.get(f"{url}/?participant=bench-{tag}-key-{i}")
            wait("return document.getElementById('agree')")
            session.find_element(By.ID, "agree").click()
            wait("return document.getElementById('next')")
            session.find_element(By.ID, "next").click()
            wait("return document.getElementById('game')")
            session.execute_script("window.studyApp.drawTimes.length = 0")
            ActionChains(session).key_down(Keys.ARROW_UP).perform()
            wait("return window.studyApp.view.t >= 15")
            ActionChains(session).key_up(Keys.ARROW_UP).key_down(Keys.ARROW_RIGHT).perform()
            wait("return window.studyApp.view.t >= 40")
            ActionChains(session).key_up(Keys.ARROW_RIGHT).perform()
            wait("return window.studyApp.screen.kind !== 'game'")
            draws += session.execute_script("return window.studyApp.drawTimes")
            ticks += session.execute_script("return window.studyLatencies.splice(0)")
        return draws, ticks
    finally:
        session.quit()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=300, help="requests timed per measurement")
    parser.add_argument("--games", type=int, default=2, help="Chromium games per measurement")
    add_app_arguments(parser)
    parser.add_argument(
        "--k", type=int, default=None, help="social navigation's k (default: silhouette)"
    )
    args = parser.parse_args(argv)
    folder = Path(tempfile.mkdtemp(prefix="study_socialnav_parts_"))
    proc, url = start_bench_app(
        args, "socialnav", more=["--k", f"socialnav={args.k}"] if args.k else []
    )
    try:
        parts = time_server_parts(url, folder, 2000)
        for key, label in (("policy", "robots' policy"), ("dynamics", "dynamics (RK4)"),
                           ("step", "StudyGame.step"), ("commit", "DB commit of the step")):  # fmt: skip
            print(f"{label:28s} {_stats(parts[key])}")
        results = {}
        peak = [0]
        for load in (0, 3):
            sampler_stop = threading.Event()
            sampler = threading.Thread(
                target=sample_peak_memory, args=(proc.pid, sampler_stop, peak, 0.1)
            )
            # the players' sessions in flight end with the app
            with other_players(url, load, step_seconds=0.1, join_seconds=0.0):
                sampler.start()
                time.sleep(1.0 if load else 0.0)
                tag = f"l{load}"
                requests = time_requests(url, args.ticks, tag)
                browser = time_browser(url, args.games, tag)
                sampler_stop.set()
                sampler.join()
            results[load] = (requests, browser)
            label = "alone" if load == 0 else f"{load + 1} at once"
            print(f"request, {label:19s} {_stats(requests)}")
            if browser is None:
                print("chromium not installed: no redraw timing")
            else:
                print(f"redraw (canvas), {label:11s} {_stats(browser[0])}")
                print(f"tick to frame, {label:13s} {_stats(browser[1])}")
            print(f"server peak RSS so far: {peak[0] / 2**20:.0f} MiB")
        for i, name in ((0, "request"),):
            ratio = np.median(results[3][i]) / np.median(results[0][i])
            print(f"{name}: 4 at once / alone, median ratio {ratio:.2f}")
        if results[0][1] is not None and results[3][1] is not None:
            ratio = np.median(results[3][1][1]) / np.median(results[0][1][1])
            print(f"tick to frame: 4 at once / alone, median ratio {ratio:.2f}")
    finally:
        stop_app(proc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
