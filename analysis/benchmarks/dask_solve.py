"""Benchmark of social-navigation solves on a Dask LocalCluster (not part of the test suite), on
the benchmark game (the C++ ILQGames example, ``sn.CPP_EXAMPLE``).

Solves the same ``--n`` perturbed games (``scale = 0.3``) here, as the baseline, and on a
``LocalCluster`` of each ``--workers`` count (worker processes on 127.0.0.1, one chunk of games
per worker, :func:`stratexplain.tasks.socialnav.solve_games_on`), every solver compiled first
(here and on every worker: the jit cache lives per process), and prints games per second with
the ratio to the local solve measured in the same process, the best of ``--repeats``::

    python -m analysis.benchmarks.dask_solve [--n 200] [--workers 1 2] [--repeats 2]

The numbers depend on the CPU's cores and load: a worker process brings no speed-up on a machine
whose cores the local solve's threads already fill.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Callable

import numpy as np

from stratexplain.tasks import socialnav as sn


def _best(solve: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        solve()
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="games per solve")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--slots", type=int, default=16)
    args = parser.parse_args(argv)

    from distributed import Client, LocalCluster

    game = sn.CPP_EXAMPLE  # the benchmark game
    x0 = sn.perturbed_initial_states(args.n, seed=0, scale=0.3, scenario=game)
    warm = x0[: args.slots]
    sn.solve_games(warm, scenario=game, slots=args.slots)  # compile here
    local = _best(lambda: sn.solve_games(x0, scenario=game, slots=args.slots), args.repeats)
    rows = [("local (this process)", local)]
    for workers in args.workers:
        with (
            LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            ) as cluster,
            Client(cluster) as client,
        ):
            client.run(sn.solve_chunk, warm, game, args.slots, False, {})  # compile on each
            seconds = _best(
                lambda c=client: sn.solve_games_on(c, x0, game, slots=args.slots), args.repeats
            )
        rows.append((f"dask, {workers} worker(s)", seconds))
    print(f"{args.n} games, slots {args.slots}, best of {args.repeats}:")
    print("| solve | seconds | games/s | ratio to local |")
    print("|---|---|---|---|")
    for name, seconds in rows:
        print(f"| {name} | {seconds:.2f} | {args.n / seconds:.1f} | {local / seconds:.2f} |")
    return 0 if np.isfinite(local) else 1


if __name__ == "__main__":
    sys.exit(main())
