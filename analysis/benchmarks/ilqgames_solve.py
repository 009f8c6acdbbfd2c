"""Benchmark of the ILQGames solver on the nominal social navigation game.

Prints a table of: compile time (and a first-process vs second-process comparison with a fresh
persistent compilation cache), the nominal game's solve time after compilation, the amortised time
per game for batches, the batching speedup against one-by-one solves in the same process, where the
time of one iteration goes, and every figure as a ratio to the C++ reference (about 20 ms per
solve, median, single thread). Not part of the test suite::

    python -m analysis.benchmarks.ilqgames_solve [--batches 1 10 32 100 500] [--repeats 5] [--skip-cache-check]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from stratexplain import ilqgames
from stratexplain.tasks import socialnav as sn

REFERENCE_MS = 20.0  # C++ reference, median per solve of the nominal game, single thread


def _median_seconds(fn: Callable[[], Any], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _child_first_solve(cache_dir: str) -> float:
    """Time of the first nominal solve in a new process using ``cache_dir`` as its cache."""
    code = (
        "import time; t = time.perf_counter();"
        "from stratexplain.tasks import socialnav as sn; sn.SocialNavigation().solve();"
        "print(time.perf_counter() - t)"
    )
    env = {**os.environ, "STRATEXPLAIN_JAX_CACHE": cache_dir}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def _pieces(x0: np.ndarray, batch: int) -> dict[str, float]:
    """Milliseconds per game of each part of one iteration, for a vmapped batch."""
    dynamics, costs, terminal = sn.game_functions()
    horizon = sn.NOMINAL.horizon
    game = ilqgames._game(dynamics, costs, terminal, sn.CONTROL_DIMS, horizon, 12, sn.SOLVER_OPTIONS)
    ks = jnp.arange(horizon)
    x0 = jnp.asarray(x0[:batch], jnp.float32)
    us = jnp.zeros((batch, horizon, 6), jnp.float32)

    def roll(x, u):
        return ilqgames.rollout(dynamics, x, lambda xx, k: u[k], horizon)[0]

    xs = jax.jit(jax.vmap(roll))(x0, us)
    lin = jax.jit(jax.vmap(lambda a, b: ilqgames.linearize(dynamics, a[:-1], b, ks)))
    quad = jax.jit(jax.vmap(lambda a, b: [ilqgames.quadratize(g, a[:-1], b, ks) for g in costs]))
    lq = jax.jit(jax.vmap(lambda a, b: ilqgames._lq_about(game, a, b)))
    P, alpha = lq(xs, us)

    def trial(x, a, b, p, al):
        return ilqgames.rollout(dynamics, x, lambda xx, k: b[k] - p[k] @ (xx - a[k]) - 0.75 * al[k], horizon)

    tr = jax.jit(jax.vmap(trial))
    lin_ms = _median_seconds(lambda: lin(xs, us), 5) * 1000 / batch
    quad_ms = _median_seconds(lambda: quad(xs, us), 5) * 1000 / batch
    lq_ms = _median_seconds(lambda: lq(xs, us), 5) * 1000 / batch
    roll_ms = _median_seconds(lambda: tr(x0, xs, us, P, alpha), 5) * 1000 / batch
    return {
        "linearize": lin_ms,
        "quadratize": quad_ms,
        "backward (coupled Riccati)": max(lq_ms - lin_ms - quad_ms, 0.0),
        "line-search rollout": roll_ms,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, nargs="+", default=[1, 10, 32, 100, 500])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--slots", type=int, default=16)
    parser.add_argument("--sequential", type=int, default=32, help="games solved one by one for the baseline")
    parser.add_argument("--skip-cache-check", action="store_true")
    args = parser.parse_args(argv)

    print(f"jax {jax.__version__} on {jax.devices()[0].platform}, {os.cpu_count()} CPU(s); C++ reference {REFERENCE_MS:.0f} ms/solve")
    if not args.skip_cache_check:
        with tempfile.TemporaryDirectory() as cache:
            first = _child_first_solve(cache)
            second = _child_first_solve(cache)
        print(f"first nominal solve in a new process: {first:.1f} s with an empty cache, {second:.1f} s with the cache it left")

    dynamics, costs, terminal = sn.game_functions()
    horizon = sn.NOMINAL.horizon
    x0 = sn.NOMINAL.x0
    game = ilqgames._game(dynamics, costs, terminal, sn.CONTROL_DIMS, horizon, 12, sn.SOLVER_OPTIONS)
    fns = ilqgames._compiled(game)
    args0 = (jnp.asarray(x0, jnp.float32), jnp.zeros((horizon, 6), jnp.float32))
    start = time.perf_counter()
    lowered = fns.one.lower(*args0)
    trace_s = time.perf_counter() - start
    start = time.perf_counter()
    lowered.compile()
    compile_s = time.perf_counter() - start
    print(f"single-game solver: trace + lower {trace_s:.2f} s, compile {compile_s:.2f} s (persistent cache: {ilqgames._CACHE_STATE.get('dir')})")

    sol = sn.SocialNavigation().solve()
    single_s = _median_seconds(lambda: sn.SocialNavigation().solve(), args.repeats)
    print(
        f"nominal game: {int(sol.iterations)} iterations (reference 12), {1000 * single_s:.1f} ms per solve "
        f"= {1000 * single_s / REFERENCE_MS:.2f} x the reference"
    )

    games = sn.perturbed_initial_states(max(max(args.batches), args.sequential), seed=0, scale=1.0)
    seq = games[: args.sequential]
    start = time.perf_counter()
    seq_iters = [int(sn.solve_games(x).iterations) for x in seq]
    seq_ms = (time.perf_counter() - start) * 1000 / len(seq)
    print(f"one by one ({len(seq)} perturbed games, mean {np.mean(seq_iters):.1f} iterations): {seq_ms:.1f} ms per game")

    rows = []
    for b in args.batches:
        batch = games[:b]
        start = time.perf_counter()
        sn.solve_games(batch, slots=args.slots)
        first_s = time.perf_counter() - start
        t = _median_seconds(lambda batch=batch: sn.solve_games(batch, slots=args.slots), 1 if b >= 100 else 3)
        sol = sn.solve_games(batch, slots=args.slots)
        rows.append((b, first_s, t, sol))
    print(f"\nbatched (slots = {args.slots}; the first call of a new batch size compiles):")
    print(f"{'B':>5} {'first call s':>12} {'total s':>8} {'ms/game':>8} {'vs one-by-one':>14} {'vs C++ 20 ms':>13} {'mean it':>8} {'converged':>10}")
    for b, first_s, t, sol in rows:
        per = 1000 * t / b
        print(
            f"{b:>5} {first_s:>12.2f} {t:>8.2f} {per:>8.1f} {seq_ms / per:>13.2f}x {per / REFERENCE_MS:>12.2f}x "
            f"{np.mean(sol.iterations):>8.1f} {np.mean(sol.converged):>10.3f}"
        )
    vmap_b = min(32, max(args.batches))
    many = ilqgames.make_solver(dynamics, costs, sn.CONTROL_DIMS, horizon, state_dim=12, terminal_costs=terminal, batched=True, **sn.SOLVER_OPTIONS)
    xb = jnp.asarray(games[:vmap_b], jnp.float32)
    ub = jnp.zeros((vmap_b, horizon, 6), jnp.float32)
    jax.block_until_ready(many(xb, ub))
    vm = _median_seconds(lambda: many(xb, ub), 3) * 1000 / vmap_b
    print(f"plain jit(vmap(solve)) of {vmap_b} games (the batch waits for its slowest game): {vm:.1f} ms per game")

    print("\nwhere one iteration's time goes (ms per game, vmapped batch of 16 / single game):")
    batch_p = _pieces(games, 16)
    single_p = _pieces(games, 1)
    for name in batch_p:
        print(f"  {name:<28} {batch_p[name]:7.2f} / {single_p[name]:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
