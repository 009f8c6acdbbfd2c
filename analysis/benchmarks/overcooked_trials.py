"""Benchmark of the Overcooked trial cache (not part of the test suite).

What an Overcooked notebook pays to get a kitchen's trials, measured in one process over
``--rounds`` alternated rounds, each from a cleared in-process memo:

- ``parse``: without a trial cache, reading the two pickled recordings and parsing every trial of
  the kitchen through overcooked-ai's classes (what every notebook process did before);
- ``cache hit``: with a filled trial cache folder, reading the kitchen's ``.npz`` entry;

and the ratio of the two per round (median and min). The first round also fills the cache, and
prints that miss's time (parse plus write). Times depend on the CPU and its load::

    python -m analysis.benchmarks.overcooked_trials [--layout cramped_room] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from stratexplain.tasks.overcooked import trials


def _timed(layout: str, directory: Path | None) -> float:
    trials.clear_cache()
    trials.use_trial_cache(directory)
    start = time.perf_counter()
    loaded = trials.load_trials(layout)
    seconds = time.perf_counter() - start
    assert loaded, "no trials read"
    return seconds


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--layout", default="cramped_room")
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        directory = Path(folder)
        miss = _timed(args.layout, directory)
        print(f"{args.layout}: cache miss (parse and write) {miss:.2f} s")
        ratios = []
        for r in range(args.rounds):
            parse = _timed(args.layout, None)
            hit = _timed(args.layout, directory)
            assert trials.trial_cache_status(args.layout)[args.layout] == "hit"
            ratios.append(parse / hit)
            print(
                f"round {r + 1}: parse {parse:.2f} s, cache hit {hit:.3f} s, ratio {ratios[-1]:.0f}x"
            )
        print(
            f"ratio parse / cache hit: median {statistics.median(ratios):.0f}x, min {min(ratios):.0f}x"
        )
    trials.use_trial_cache(None)


if __name__ == "__main__":
    main()
