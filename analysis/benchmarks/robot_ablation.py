"""Benchmark of the maze robot's ablation games (not part of the test suite).

Plays the ablation (:func:`stratexplain.tasks.maze.episodes.ablation`, every robot of
:data:`~stratexplain.tasks.maze.episodes.ABLATION_ROBOTS`, ``--n`` games per robot and kind of
person) on the paper profile's landmarks (200 demonstrations, seed 0), once with the robot's
caches (the landmarks both players are at per joint cell, the likelihood per step) and once
without them (the uncached functions), alternated over ``--repeats`` rounds in this process; it
prints the wall and CPU seconds of each robot and the ratio uncached / cached, and checks that
both play the same games::

    python -m analysis.benchmarks.robot_ablation [--n 50] [--repeats 2]

On a loaded machine the wall times swing; the CPU times and the ratio are steadier.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

import pandas as pd

import stratexplain.tasks.maze.robot as robot_module
from stratexplain.tasks.maze import baselines, episodes


class _NoStore(dict):
    """A dict that keeps nothing: the robot's per-cell cache switched off."""

    def __setitem__(self, key, value) -> None:  # noqa: ANN001
        return None


def _play(landmarks, shuffled, n: int) -> tuple[dict[str, tuple[float, float]], pd.DataFrame]:
    times, frames = {}, []
    for bot in episodes.ABLATION_ROBOTS:
        wall, cpu = time.perf_counter(), time.process_time()
        frame = episodes.ablation(landmarks, n_games=n, robots=[bot], seed=0, shuffled=shuffled)
        times[bot] = (time.perf_counter() - wall, time.process_time() - cpu)
        frames.append(frame)
    return times, pd.concat(frames, ignore_index=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=50, help="games per robot and kind of person")
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)

    landmarks, demos, clusters, _ = robot_module.landmarks_from_demonstrations(200, seed=0)
    shuffled, _ = baselines.shuffled_landmarks(robot_module.MazeTask(), demos, clusters, seed=0)
    cached_likelihood, cached_tables = robot_module._likelihood, robot_module._tables

    def uncached_tables(*a):  # noqa: ANN002, ANN202
        return dataclasses.replace(cached_tables(*a), reached=_NoStore())

    episodes.ablation(landmarks, n_games=4, seed=0, shuffled=shuffled)  # warm the shared caches
    best: dict[str, dict[str, list[float]]] = {"uncached": {}, "cached": {}}
    same = True
    for _ in range(args.repeats):
        robot_module._likelihood, robot_module._tables = (
            cached_likelihood.__wrapped__,
            uncached_tables,
        )
        try:
            slow, slow_games = _play(landmarks, shuffled, args.n)
        finally:
            robot_module._likelihood, robot_module._tables = cached_likelihood, cached_tables
        fast, fast_games = _play(landmarks, shuffled, args.n)
        same &= slow_games.drop(columns="seconds", errors="ignore").equals(
            fast_games.drop(columns="seconds", errors="ignore")
        )
        for name, times in (("uncached", slow), ("cached", fast)):
            for bot, (wall, cpu) in times.items():
                prev = best[name].get(bot, [float("inf"), float("inf")])
                best[name][bot] = [min(prev[0], wall), min(prev[1], cpu)]
    games = 4 * args.n
    print(
        f"{games} games per robot (best of {args.repeats}); same games cached and uncached: {same}"
    )
    print(f"{'robot':<20} {'uncached s':>11} {'cached s':>9} {'cpu ratio':>9} {'ms/game':>8}")
    total = [0.0, 0.0]
    for bot in episodes.ABLATION_ROBOTS:
        slow, fast = best["uncached"][bot], best["cached"][bot]
        total[0] += slow[1]
        total[1] += fast[1]
        print(
            f"{bot:<20} {slow[1]:>11.2f} {fast[1]:>9.2f} {slow[1] / fast[1]:>9.2f} "
            f"{1000 * fast[1] / games:>8.1f}"
        )
    print(f"{'all (CPU s)':<20} {total[0]:>11.2f} {total[1]:>9.2f} {total[0] / total[1]:>9.2f}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
