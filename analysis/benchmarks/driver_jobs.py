"""Time a small profile's notebooks run one at a time and two at a time (``--jobs``).

Run with ``python -m analysis.benchmarks.driver_jobs``. The same runs (independent smoke runs by
default) execute with ``--jobs 1`` and ``--jobs 2``, alternately for ``--rounds`` rounds, each into
a fresh output folder (an empty cache each time), in this process; it prints every wall time and the ratio of the medians
(jobs 1 over jobs N). A notebook's kernel is its own process, so two at a time can use two cores.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from analysis.run import run_profile

RUNS = ("strategy_clustering", "study_analysis", "explanation_text", "maze_strategies")


def time_profile(profile: str, runs: Sequence[str], jobs: int, root: Path) -> float:
    """Wall seconds of ``run_profile`` for ``runs`` with ``jobs``; every run must succeed."""
    out = Path(tempfile.mkdtemp(prefix=f"jobs{jobs}-", dir=root))
    start = time.perf_counter()
    outcomes = run_profile(profile, only=list(runs), output_dir=out, progress=False, jobs=jobs)
    seconds = time.perf_counter() - start
    failed = [o.run.name for o in outcomes if not o.ok]
    if failed:
        raise SystemExit(f"runs failed with --jobs {jobs}: {failed}")
    return seconds


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", default="smoke")
    parser.add_argument("--runs", nargs="+", default=list(RUNS))
    parser.add_argument("--jobs", type=int, default=2, help="compared with 1")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args(argv)
    times: dict[int, list[float]] = {1: [], args.jobs: []}
    with tempfile.TemporaryDirectory() as root:
        for round_ in range(args.rounds):
            for jobs in (1, args.jobs) if round_ % 2 == 0 else (args.jobs, 1):
                seconds = time_profile(args.profile, args.runs, jobs, Path(root))
                times[jobs].append(seconds)
                print(f"round {round_ + 1}: --jobs {jobs}: {seconds:.1f} s", flush=True)
    one, many = statistics.median(times[1]), statistics.median(times[args.jobs])
    print(f"{len(args.runs)} runs of profile {args.profile}: median --jobs 1 {one:.1f} s, "
          f"--jobs {args.jobs} {many:.1f} s, ratio {one / many:.2f}x")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
