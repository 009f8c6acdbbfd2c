"""Time a video's frames: each drawn whole (the baseline) against a cached background.

Run with ``python -m analysis.benchmarks.video_frames``. For the maze (a demonstration game) and
social navigation (the nominal game's start, moved along a line), it draws every state of the game
with :func:`stratexplain.media.render_frame` (a new figure per frame, everything rendered) and
with one :class:`stratexplain.media.FrameRenderer` (the background rendered once, the moving parts
per frame), alternating the two ``--rounds`` times in this process, and prints each round's
milliseconds per frame and the ratio, then the median ratio. Frames are at the landmark video's
size (4 x 4.4 in, 100 dpi).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Sequence

import numpy as np

from stratexplain.media import FrameRenderer, render_frame
from stratexplain.tasks import maze
from stratexplain.tasks.socialnav.game import NOMINAL
from stratexplain.tasks.socialnav.task import SocialNavigation

TITLE = "Strategy 1"


def games() -> dict[str, tuple[object, np.ndarray]]:
    """The tasks and the game whose frames are timed."""
    steps = np.linspace(0.0, 1.0, 40)[:, None]
    return {
        "maze": (maze.TASK, maze.TASK.dataset(4, seed=0).trajectories[0]),
        "socialnav": (SocialNavigation(), NOMINAL.x0 + steps * np.tile([0.8, -0.3, 0.0, 0.4], 3)),
    }


def seconds_per_frame(draw: Callable[[], list[np.ndarray]], n: int) -> float:
    start = time.perf_counter()
    draw()
    return (time.perf_counter() - start) / n


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="alternated rounds (default 3)")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds: got {args.rounds}; expected at least 1")
    for name, (task, game) in games().items():
        ratios = []
        print(f"{name}: {len(game)} frames per round")
        for r in range(args.rounds):
            whole = seconds_per_frame(
                lambda task=task, game=game: [render_frame(task, s, title=TITLE) for s in game],
                len(game),
            )

            def cached(task=task, game=game) -> list[np.ndarray]:
                renderer = FrameRenderer(task, game, title=TITLE)
                return [renderer.frame(s) for s in game]

            fast = seconds_per_frame(cached, len(game))
            ratios.append(whole / fast)
            print(
                f"  round {r + 1}: whole {whole * 1e3:.1f} ms/frame, cached background "
                f"{fast * 1e3:.1f} ms/frame, speed-up {whole / fast:.1f}x"
            )
        print(f"  median speed-up {statistics.median(ratios):.1f}x (min {min(ratios):.1f}x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
