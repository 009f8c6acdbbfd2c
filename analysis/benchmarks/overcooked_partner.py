"""Benchmark of the Overcooked partner games' two costs (not part of the test suite).

Measured in one process over ``--rounds`` alternated rounds:

- **cloning**: fitting a kitchen's cloned human (:func:`fit_human_model`, no cache, one BLAS
  thread, with the history features) against the previous implementation's fit (the same
  ``MLPClassifier`` on the features without history, BLAS left to its default thread count);
- **a partner game**: steps per second of the landmark robot with the cloned human
  (:func:`play_game`: the robot's planning, eq. 3's belief update and the cloned human's forward
  pass at every step) against a plain baseline, a game of two of overcooked-ai's
  ``GreedyHumanModel`` planners on the same kitchen and action manager.

Times depend on the CPU and its load (on a shared machine, more BLAS threads than free cores
slow the baseline's fit most)::

    python -m analysis.benchmarks.overcooked_partner [--layout coordination_ring] [--rounds 2]
        [--steps 400]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import warnings
from typing import Any

from stratexplain.tasks.overcooked import robot
from stratexplain.tasks.overcooked.human_model import fit_human_model, training_steps


def _previous_fit(layout: str) -> float:
    from sklearn.neural_network import MLPClassifier

    x, y = training_steps(layout, "train", waits=False)
    start = time.perf_counter()
    clf = MLPClassifier(
        hidden_layer_sizes=(64,), max_iter=40, early_stopping=True, validation_fraction=0.1,
        n_iter_no_change=5, random_state=0,
    )  # fmt: skip
    clf.fit(x, y)
    return time.perf_counter() - start


def _new_fit(layout: str) -> float:
    return fit_human_model(layout, seed=0, waits=False, history=True).fit_seconds


def _game(layout: str, model: Any, strategies: list, steps: int, cache_dir: str) -> float:
    start = time.perf_counter()
    robot.play_game(layout, "landmarks", model, strategies, 0, cache_dir=cache_dir, steps=steps)
    return steps / (time.perf_counter() - start)


def _greedy_pair(layout: str, steps: int, cache_dir: str) -> float:
    import numpy as np

    from stratexplain.tasks.overcooked.env import action_manager, data_mdp, step

    mdp, mlam = data_mdp(layout), action_manager(layout, cache_dir)
    np.random.seed(0)  # noqa: NPY002 (GreedyHumanModel's unsticking)
    agents = [robot._greedy_class()(mlam, auto_unstuck=True) for _ in range(2)]
    for i, agent in enumerate(agents):
        agent.set_agent_index(i)
    state = mdp.get_standard_start_state()
    start = time.perf_counter()
    for _ in range(steps):
        joint = (agents[0].action(state)[0], agents[1].action(state)[0])
        state, _, _ = step(mdp, state, joint)
    return steps / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--layout", default="coordination_ring")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--steps", type=int, default=400)
    args = parser.parse_args(argv)
    warnings.filterwarnings("ignore", module="sklearn")
    fits = []
    for r in range(args.rounds):
        before, after = _previous_fit(args.layout), _new_fit(args.layout)
        fits.append(before / after)
        print(f"round {r + 1}: cloning, previous {before:.1f} s, now {after:.1f} s, "
              f"ratio {fits[-1]:.1f}x")  # fmt: skip
    print(
        f"cloning ratio previous / now: median {statistics.median(fits):.1f}x, min {min(fits):.1f}x"
    )
    model = fit_human_model(args.layout, seed=0, waits=False, history=True)
    with tempfile.TemporaryDirectory() as folder:
        strategies, _ = robot.kitchen_strategies(args.layout)
        robot.play_game(args.layout, "landmarks", model, strategies, 0, cache_dir=folder, steps=2)
        games, speeds = [], []
        for r in range(args.rounds):
            plain = _greedy_pair(args.layout, args.steps, folder)
            ours = _game(args.layout, model, strategies, args.steps, folder)
            games.append(ours / plain)
            speeds.append(ours)
            print(f"round {r + 1}: greedy pair {plain:.0f} steps/s, landmark robot with the "
                  f"cloned human {ours:.0f} steps/s, ratio {games[-1]:.2f}")  # fmt: skip
    print(f"game ratio landmark robot / greedy pair (steps per second): median "
          f"{statistics.median(games):.2f}, min {min(games):.2f}; a 1,200-step game "
          f"{1200 / statistics.median(speeds):.1f} s")  # fmt: skip


if __name__ == "__main__":
    main()
