"""Benchmark of what made ``make reproduce`` faster (not part of the test suite).

Three parts, each against the old way in this process, alternated over ``--repeats`` rounds (the
best of each taken); each checks that the new way gives the same results:

- ``landmarks``: the work a landmark run and an explanation run on the same games did, each on
  its own (``explain_strategies`` twice, and the critical-state ablation scoring the clusters' own
  labels again), against the shared way (the second ``explain_strategies`` reads the clusters and
  landmarks from the artefact cache, the ablation reuses the critical states' test);
- ``games``: the robot's ablation games stepped by ``step``, which checks its arguments every
  step, against ``apply_step`` (the game loop's own states and moves need no check);
- ``schedule``: the wall time of the paper profile's runs on two slots, simulated from the runs'
  seconds (``--seconds``: a ``run_summary.json``, or the quiet-machine seconds below), handed out
  in the profile's order with the old ``after: [socialnav_strategies]`` of the two runs that read
  its games, against longest chain first without it (``--add RUN=SECONDS`` lengthens a run,
  e.g. ``--add socialnav_strategies=90`` for a k table).

::

    python -m analysis.benchmarks.reproduce_speed [--task maze|socialnav] [--n 200]
        [--cache-dir DIR] [--games 25] [--repeats 2] [--seconds run_summary.json]

The numbers depend on the CPU and its load; on a loaded machine the ratios are steadier than the
seconds.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import pandas as pd

QUIET_SECONDS = {
    "strategy_clustering": 11, "study_analysis": 9, "maze_strategies": 25, "landmarks_maze": 30,
    "explanation_text": 15, "socialnav_strategies": 119, "explanation_text_socialnav": 50,
    "robot_partner": 72, "landmarks_socialnav": 75,
}  # fmt: skip
"""Seconds of each paper run on a quiet 2-core machine before this work (the issue's)."""


def _best(rounds: list[dict[str, float]], name: str) -> float:
    return min(r[name] for r in rounds)


def _timed(work: Callable[[], Any]) -> tuple[float, Any]:
    start = time.perf_counter()
    out = work()
    return time.perf_counter() - start, out


def bench_landmarks(task_name: str, n: int, cache_dir: str | None, repeats: int) -> None:
    from stratexplain.artifacts import ArtifactCache
    from stratexplain.critical import critical_state_ablation
    from stratexplain.explain import explain_strategies
    from stratexplain.tasks import get_task

    task = get_task(task_name)
    games = ArtifactCache(cache_dir).dataset(task, n, seed=0)
    smoothings = [0.1, 0.5, 2.0] if task_name == "maze" else [0.5]
    thresholds = [0.25, 0.5, 0.6931471805599453, 1.0]

    def old() -> tuple[Any, pd.DataFrame, Any]:
        shown = explain_strategies(task, games, seed=0, min_cluster_fraction=0.05)
        ablation = critical_state_ablation(
            games, shown.clusters, task, smoothings=smoothings, thresholds=thresholds,
            n_shuffles=0, seed=0,
        )  # fmt: skip
        told = explain_strategies(task, games, seed=0, k_range=range(2, 9))
        return shown, ablation, told

    def new() -> tuple[Any, pd.DataFrame, Any]:
        cache = ArtifactCache(tempfile.mkdtemp(prefix="bench-landmarks-"))
        shown = explain_strategies(task, games, seed=0, min_cluster_fraction=0.05, artifacts=cache)
        ablation = critical_state_ablation(
            games, shown.clusters, task, smoothings=smoothings, thresholds=thresholds,
            n_shuffles=0, seed=0, found=shown.critical,
        )  # fmt: skip
        told = explain_strategies(task, games, seed=0, k_range=range(2, 9), artifacts=cache)
        assert cache.status["landmarks"] == "hit"
        return shown, ablation, told

    rounds = []
    for r in range(repeats):
        t_old, (a_shown, a_abl, a_told) = _timed(old)
        t_new, (b_shown, b_abl, b_told) = _timed(new)
        pd.testing.assert_frame_equal(a_abl, b_abl)
        for x, y in ((a_shown, b_shown), (a_told, b_told)):
            pd.testing.assert_frame_equal(x.landmark_table(), y.landmark_table())
            pd.testing.assert_frame_equal(x.critical.states, y.critical.states)
            pd.testing.assert_frame_equal(x.texts, y.texts)
        rounds.append({"old": t_old, "new": t_new})
        print(f"  round {r + 1}: each run on its own {t_old:.1f} s, shared {t_new:.1f} s")
    old_s, new_s = _best(rounds, "old"), _best(rounds, "new")
    print(
        f"landmarks ({task_name}, {len(games)} games): {old_s:.1f} s -> {new_s:.1f} s, "
        f"{old_s / new_s:.2f}x (same landmarks, critical states, texts and ablation rows)"
    )


def bench_games(n_games: int, repeats: int) -> None:
    from stratexplain.tasks import maze
    from stratexplain.tasks.maze import baselines, episodes, robot
    from stratexplain.tasks.maze.game import apply_step, step

    landmarks, demos, clusters, _ = robot.landmarks_from_demonstrations(200, seed=0)
    shuffled, _ = baselines.shuffled_landmarks(maze.TASK, demos, clusters, seed=0)

    def checked_step(state, a_h, a_r, max_steps, layout):  # noqa: ANN001, ANN202
        return step(state, (a_h, a_r), max_steps=max_steps, layout=layout)

    def play(stepper: Callable[..., Any]) -> tuple[float, pd.DataFrame]:
        episodes.apply_step = stepper
        try:
            start = time.process_time()
            frame = episodes.ablation(
                landmarks, n_games=n_games, seed=0, shuffled=shuffled,
                robot_options={"hysteresis": 1.5},
            )  # fmt: skip
            return time.process_time() - start, frame
        finally:
            episodes.apply_step = apply_step

    rounds = []
    for r in range(repeats):
        t_old, a = play(checked_step)
        t_new, b = play(apply_step)
        pd.testing.assert_frame_equal(a, b)
        rounds.append({"old": t_old, "new": t_new})
        print(f"  round {r + 1}: step {t_old:.2f} s CPU, apply_step {t_new:.2f} s CPU")
    old_s, new_s = _best(rounds, "old"), _best(rounds, "new")
    print(
        f"games ({len(b)} ablation games): {old_s:.2f} s -> {new_s:.2f} s CPU, "
        f"{old_s / new_s:.2f}x (the same games)"
    )


def bench_schedule(seconds_file: str | None, added: list[str]) -> None:
    from analysis.run import load_profile
    from analysis.scheduling import simulate, start_order

    seconds: dict[str, float] = dict(QUIET_SECONDS)
    if seconds_file:
        entries = json.loads(Path(seconds_file).read_text())
        seconds.update({e["run"]: float(e["seconds"]) for e in entries if e.get("seconds")})
    for pair in added:
        name, _, extra = pair.partition("=")
        seconds[name] += float(extra)
    _, runs = load_profile("paper")
    waiting = ("landmarks_socialnav", "explanation_text_socialnav")
    before = [replace(r, after=("socialnav_strategies",)) if r.name in waiting else r for r in runs]
    old = max(end for _, end in simulate(before, seconds, jobs=2).values())
    new = max(end for _, end in simulate(start_order(runs, seconds), seconds, jobs=2).values())
    print(
        f"schedule (2 slots, {sum(seconds[r.name] for r in runs):.0f} s of runs): profile order "
        f"with after {old:.0f} s -> longest chain first {new:.0f} s, {old / new:.2f}x "
        "(simulated; the runs that wait for socialnav_strategies' games wait for its solve only)"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="maze", choices=["maze", "socialnav"])
    parser.add_argument("--n", type=int, default=None, help="games (maze 200, socialnav 500)")
    parser.add_argument("--cache-dir", default=None, help="artefact cache to read the games from")
    parser.add_argument("--games", type=int, default=25, help="ablation games per robot and kind")
    parser.add_argument("--repeats", type=int, default=2, help="alternated rounds (best taken)")
    parser.add_argument("--seconds", default=None, help="a run_summary.json with run seconds")
    parser.add_argument(
        "--add", action="append", default=[], metavar="RUN=SECONDS", help="more seconds for a run"
    )
    parser.add_argument(
        "--only", choices=["landmarks", "games", "schedule"], action="append", default=None
    )
    args = parser.parse_args(argv)
    parts = args.only or ["schedule", "games", "landmarks"]
    if "schedule" in parts:
        bench_schedule(args.seconds, args.add)
    if "games" in parts:
        bench_games(args.games, args.repeats)
    if "landmarks" in parts:
        n = args.n or (200 if args.task == "maze" else 500)
        bench_landmarks(args.task, n, args.cache_dir, args.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
