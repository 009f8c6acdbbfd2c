"""Time 10,000 steps of the maze: the pure step function, and the PettingZoo env on top of it.

Run with ``python -m analysis.benchmarks.maze_step``. Both loops replay the same seeded random
actions and restart the game when it ends; the ratio is env time over pure-step time, measured in
the same process (the best of ``--repeats`` runs each).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

import numpy as np

from stratexplain.tasks.maze.env import MazeEnv
from stratexplain.tasks.maze.game import initial_state, step


def time_pure_steps(actions: np.ndarray, max_steps: int) -> float:
    """Seconds for ``len(actions)`` calls of :func:`step`."""
    pairs = actions.tolist()
    state = initial_state()
    start = time.perf_counter()
    for pair in pairs:
        result = step(state, pair, max_steps=max_steps)
        state = initial_state() if result.success or result.truncated else result.state
    return time.perf_counter() - start


def time_env_steps(actions: np.ndarray, max_steps: int) -> float:
    """Seconds for ``len(actions)`` calls of :meth:`MazeEnv.step` (resets included)."""
    joint = [{"H": h, "R": r} for h, r in actions.tolist()]
    env = MazeEnv(max_steps=max_steps)
    env.reset(seed=0)
    start = time.perf_counter()
    for a in joint:
        env.step(a)
        if not env.agents:
            env.reset()
    return time.perf_counter() - start


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--max-steps", type=int, default=100, help="the game's step limit")
    args = parser.parse_args(argv)
    actions = np.random.default_rng(0).integers(0, 5, size=(args.steps, 2))
    pure = min(time_pure_steps(actions, args.max_steps) for _ in range(args.repeats))
    env = min(time_env_steps(actions, args.max_steps) for _ in range(args.repeats))
    print(
        f"{args.steps} pure steps:  {pure * 1e3:8.1f} ms  ({pure / args.steps * 1e6:.2f} us/step)"
    )
    print(f"{args.steps} env steps:   {env * 1e3:8.1f} ms  ({env / args.steps * 1e6:.2f} us/step)")
    print(f"ratio env / pure step: {env / pure:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
