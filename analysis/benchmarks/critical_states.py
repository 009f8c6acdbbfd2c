"""Benchmark of the critical states' permutation test (not part of the test suite).

On the maze (``get_task("maze").dataset(--n, seed=0)``, ``k = 4``) it times, alternately in one
process and the best of ``--repeats``:

- the landmarks run's work without the test (``task_landmarks`` with the task's policies judged by
  the threshold alone), as the baseline;
- the same with the test, the default (B = max(200, m / 0.05) label permutations);
- the test alone (``policy_statistics`` and ``permutation_test``), and without its sequential stop;
- the test's permutations re-estimated one by one (``estimate_categorical_policies`` and
  ``mean_pairwise_kl`` per permutation) for ``--loop`` permutations, scaled to B;

and prints the seconds of each, what the test adds, and the ratio of the looped to the batched
permutations::

    python -m analysis.benchmarks.critical_states [--n 200] [--repeats 2] [--loop 20]

The numbers depend on the CPU and its load.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from stratexplain.clustering import cluster_strategies
from stratexplain.critical import (
    default_permutations,
    find_critical_states,
    mean_pairwise_kl,
    permutation_test,
)
from stratexplain.landmarks import find_landmarks
from stratexplain.policies import estimate_categorical_policies, policy_statistics, task_policies
from stratexplain.tasks import get_task


def _timed(work: Callable[[], object]) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="maze games")
    parser.add_argument("--repeats", type=int, default=2, help="alternated rounds (best taken)")
    parser.add_argument("--loop", type=int, default=20, help="permutations of the looped baseline")
    args = parser.parse_args(argv)
    maze = get_task("maze")
    games = maze.dataset(args.n, seed=0)
    clusters = cluster_strategies(games, k=4, seed=0)

    def without_test() -> None:
        find_landmarks(games, clusters, discretize=maze, n_state_clusters=maze.n_landmark_clusters)
        find_critical_states(games, clusters, task_policies(maze, games, clusters))

    result = {}

    def with_test() -> None:
        find_landmarks(games, clusters, discretize=maze, n_state_clusters=maze.n_landmark_clusters)
        result["critical"] = find_critical_states(games, clusters, maze)

    model = task_policies(maze, games, clusters)
    rows = np.flatnonzero(model.n_clusters_with_data() >= 2)
    rng = np.random.default_rng(0)

    def test_only() -> None:
        stats = policy_statistics(maze, games, model, rows)
        permutation_test(stats, clusters.labels, clusters.k, default_permutations(len(rows)))

    def test_full() -> None:
        stats = policy_statistics(maze, games, model, rows)
        b = default_permutations(len(rows))
        permutation_test(stats, clusters.labels, clusters.k, b, stop_after=None)

    def looped() -> None:
        for _ in range(args.loop):
            labelled = replace(clusters, labels=rng.permutation(clusters.labels))
            again = estimate_categorical_policies(
                games, labelled, maze.policy_states, maze.policy_actions, maze.action_space
            )
            for r in rows:
                dists = again.distributions(int(r))
                if len(dists) >= 2:
                    mean_pairwise_kl(list(dists.values()))

    times: dict[str, list[float]] = {
        "without": [],
        "with": [],
        "test": [],
        "full": [],
        "looped": [],
    }
    for _ in range(args.repeats):
        times["without"].append(_timed(without_test))
        times["with"].append(_timed(with_test))
        times["test"].append(_timed(test_only))
        times["full"].append(_timed(test_full))
        times["looped"].append(_timed(looped))
    best = {key: min(value) for key, value in times.items()}
    b = result["critical"].n_permutations
    added = best["with"] - best["without"]
    looped_b = best["looped"] / args.loop * b
    batched = best["test"]
    print(f"maze, {args.n} games, k = 4: {len(rows)} scored states, B = {b} permutations")
    print(f"landmarks + critical states without the test: {best['without']:.2f} s")
    print(f"with the test (default):                      {best['with']:.2f} s")
    print(f"difference {added:.2f} s (ratio with/without {best['with'] / best['without']:.2f})")
    print(f"the test alone (statistics + B permutations): {batched:.2f} s")
    print(f"the same without the sequential stop (every state B times): {best['full']:.2f} s")
    print(
        f"looped re-estimation, {args.loop} permutations scaled to B: {looped_b:.1f} s; "
        f"batched test without the stop {best['full']:.2f} s: {looped_b / best['full']:.0f}x faster"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
