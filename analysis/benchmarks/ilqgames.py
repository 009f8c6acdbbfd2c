"""Benchmark of the ILQGames solver on the benchmark social-navigation game, the C++ ILQGames
example (``sn.CPP_EXAMPLE``, the game the C++ reference solves; not part of the test suite).

Prints: the compile time of the solver's jitted functions in a new process, with an empty and
with a filled persistent compilation cache; the nominal game's solve time after compilation; the
amortised time per game for batches of perturbed games (default 1, 10, 100 and 500; batch 1 is
the mean over ``--singles`` games solved one at a time) and the batching speedup against batch 1
measured in the same process, as a table; the largest batch with one worker thread against the
default workers; and where one iteration's time goes. Every time is also
given as a ratio to DESIGN.md's figure for the C++ reference (20 ms per solve, median, single
thread); ``--reference`` measures the reference itself.

Then the dataset's 500 games (``perturbed_initial_states(500, seed=0, scale=0.3)``) in one
timed solve after compilation, in games per second on the default device and, when that is an
accelerator, on the CPU too (in a new process). With ``--reference PATH`` (the executable that
``analysis/benchmarks/reference/build.sh`` builds from the ILQGames C++ code) it also runs the C++
reference on the same 500 starts, two processes of 250 games at once (one per core), and its
nominal solve, back to back with ours over ``--rounds`` alternated rounds, and prints both
times, every round's ratio with their min and median, and both solvers'
statistics (mean distance to goal at the last state, mean player costs, iterations), which say
whether the two solve the same games.

This is where the solver's speed figures come from (compile times, milliseconds per game, the
speed-ups of batching and of worker threads, the cost of each part of an iteration); they depend
on the CPU and on its load, so measure them on the machine in question::

    python -m analysis.benchmarks.ilqgames [--batches 1 10 100 500] [--slots N] [--workers 2]
        [--skip-cache-check] [--skip-workers-check] [--reference PATH] [--rounds 3]
        [--only-games]
"""

from __future__ import annotations

import argparse
import json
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
from stratexplain.ilqgames import default_slots, default_workers, iterate, lq_about
from stratexplain.tasks import socialnav as sn

GAME = sn.CPP_EXAMPLE  # the benchmark game: the C++ reference's example, which runs here
OPTIONS = sn.solver_options(GAME)

REFERENCE_MS = 20.0  # C++ reference, median per solve of the nominal game, single thread

_CHILD = """
import json, sys, time
start = time.perf_counter()
import jax, jax.numpy as jnp
from stratexplain import ilqgames
from stratexplain.tasks import socialnav as sn
slots = -(-int(sys.argv[1]) // ilqgames.default_workers())  # slots per worker thread
imported = time.perf_counter() - start
game = sn.CPP_EXAMPLE
dynamics, costs, terminal = sn.game_functions(game)
steps = game.steps
problem = ilqgames.prepare_game(
    dynamics, costs, terminal, sn.CONTROL_DIMS, steps, 12, sn.solver_options(game))
fns = ilqgames.compiled_functions(problem)
x0 = jnp.asarray(game.x0, jnp.float32)
us0 = jnp.zeros((steps, 6), jnp.float32)
out = {"import": imported}
t = time.perf_counter(); fns.one.lower(x0, us0).compile(); out["one"] = time.perf_counter() - t
state = jax.vmap(lambda x, u: ilqgames.fresh_state(x, u, sn.CONTROL_DIMS))(
    jnp.broadcast_to(x0, (slots, 12)), jnp.broadcast_to(us0, (slots, steps, 6)))
t = time.perf_counter(); fns.advance.lower(state, 1).compile(); out["advance"] = time.perf_counter() - t
t = time.perf_counter(); fns.totals.lower(state[1], state[2]).compile(); out["totals"] = time.perf_counter() - t
print(json.dumps(out))
"""


def _median_seconds(fn: Callable[[], Any], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _child_compile(cache_dir: str, slots: int) -> dict[str, float]:
    """Seconds to compile (or load from ``cache_dir``) each jitted function, in a new process."""
    env = {**os.environ, "STRATEXPLAIN_JAX_CACHE": cache_dir}
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, str(slots)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def _pieces(x0: np.ndarray, batch: int) -> dict[str, float]:
    """Milliseconds per game of each part of one iteration, for a vmapped batch."""
    dynamics, costs, terminal = sn.game_functions(GAME)
    horizon = GAME.steps  # the solver's horizon: the number of controls
    game = ilqgames.prepare_game(dynamics, costs, terminal, sn.CONTROL_DIMS, horizon, 12, OPTIONS)
    ks = jnp.arange(horizon)
    x0 = jnp.asarray(x0[:batch], jnp.float32)
    us = jnp.zeros((batch, horizon, 6), jnp.float32)

    def roll(x: jax.Array, u: jax.Array) -> jax.Array:
        return ilqgames.rollout(dynamics, x, lambda xx, k: u[k], horizon)[0]

    xs = jax.jit(jax.vmap(roll))(x0, us)
    approx = game.approximations  # the task's closed forms where it gives them, else autodiff
    if approx.linearize is None:
        lin = jax.jit(jax.vmap(lambda a, b: ilqgames.linearize(dynamics, a[:-1], b, ks)))
    else:
        lin = jax.jit(jax.vmap(lambda a, b: approx.linearize(a[:-1], b, ks)))
    if approx.quadratize is None:
        quad = jax.jit(
            jax.vmap(lambda a, b: [ilqgames.quadratize(g, a[:-1], b, ks) for g in costs])
        )
    else:
        quad = jax.jit(jax.vmap(lambda a, b: approx.quadratize(a[:-1], b, ks)))
    lq = jax.jit(jax.vmap(lambda a, b: lq_about(game, a, b)))
    P, alpha = lq(xs, us)

    def trial(x, a, b, p, al):  # noqa: ANN001, ANN202
        return ilqgames.rollout(
            dynamics, x, lambda xx, k: b[k] - p[k] @ (xx - a[k]) - 0.75 * al[k], horizon
        )

    tr = jax.jit(jax.vmap(trial))
    it = jax.jit(jax.vmap(lambda s: iterate(game, s)))
    state = jax.vmap(lambda x, u: ilqgames.fresh_state(x, u, sn.CONTROL_DIMS))(x0, us)
    state = it(state)  # the first operating point and the LQ game about it
    jax.block_until_ready(it(state))

    def ms(fn: Callable[[], Any]) -> float:
        jax.block_until_ready(fn())
        return _median_seconds(fn, 7) * 1000 / batch

    lin_ms, quad_ms, lq_ms = (
        ms(lambda: lin(xs, us)),
        ms(lambda: quad(xs, us)),
        ms(lambda: lq(xs, us)),
    )
    return {
        "linearize": lin_ms,
        "quadratize (3 players)": quad_ms,
        "backward (coupled Riccati)": max(lq_ms - lin_ms - quad_ms, 0.0),
        "one line-search rollout": ms(lambda: tr(x0, xs, us, P, alpha)),
        "whole iteration": ms(lambda: it(state)),
    }


def _statistics(sol: ilqgames.Solution) -> dict[str, Any]:
    """Mean distance to goal at the last state, mean player costs, iterations, converged."""
    last = np.asarray(sol.xs)[:, -1].reshape(-1, sn.N_AGENTS, sn.STATE_DIM)[:, :, :2]
    distance = np.linalg.norm(last - GAME.goal_array, axis=-1).mean()
    return {
        "mean_goal_distance": float(distance),
        "mean_player_costs": [float(c) for c in np.asarray(sol.player_costs).mean(axis=0)],
        "mean_iterations": float(np.mean(sol.iterations)),
        "converged": float(np.mean(sol.converged)),
    }


def _write_states(path: str, states: np.ndarray) -> None:
    """The reference's input: the number of games, then one joint state a line (our order)."""
    with open(path, "w") as out:
        out.write(f"{len(states)}\n")
        for row in states:
            out.write(" ".join(repr(float(v)) for v in row) + "\n")


def _run_reference(path: str, games: np.ndarray, processes: int, repeats: int) -> dict[str, Any]:
    """The C++ reference: its nominal solve ``repeats`` times, then ``games`` split among
    ``processes`` processes run at once; seconds and statistics."""
    with tempfile.TemporaryDirectory() as tmp:
        empty = os.path.join(tmp, "none.txt")
        _write_states(empty, games[:0])
        nominal = json.loads(
            subprocess.run(
                [path, empty, str(repeats)], capture_output=True, text=True, check=True
            ).stdout
        )
        files = []
        for p, part in enumerate(np.array_split(games, processes)):
            files.append(os.path.join(tmp, f"games{p}.txt"))
            _write_states(files[-1], part)
        start = time.perf_counter()
        procs = [subprocess.Popen([path, f], stdout=subprocess.PIPE, text=True) for f in files]
        outs = [json.loads(proc.communicate()[0]) for proc in procs]
        wall = time.perf_counter() - start
        if any(proc.returncode for proc in procs):
            raise RuntimeError(f"reference {path} failed")
    n = sum(o["games"] for o in outs)
    mean = lambda key: sum(o[key] * o["games"] for o in outs) / n  # noqa: E731
    return {
        "nominal_min_s": min(nominal["nominal_s"]),
        "nominal_median_s": statistics.median(nominal["nominal_s"]),
        "nominal_iterations": nominal["nominal_iterations"],
        "batch_s": max(o["batch_s"] for o in outs),  # the slower process, solving alone
        "batch_wall_s": wall,  # with the processes' start
        "mean_goal_distance": mean("mean_goal_distance"),
        "mean_player_costs": [
            sum(o["mean_player_costs"][i] * o["games"] for o in outs) / n for i in range(3)
        ],
        "mean_iterations": mean("mean_iterations"),
        "converged": mean("converged"),
    }


def _games_per_second(games: np.ndarray, slots: int, workers: int | None) -> tuple[float, Any]:
    """Seconds of one solve of ``games`` after compilation, and its solution."""
    sn.solve_games(games[: slots + 1], scenario=GAME, slots=slots, workers=workers)  # compile
    start = time.perf_counter()
    sol = sn.solve_games(games, scenario=GAME, slots=slots, workers=workers)
    return time.perf_counter() - start, sol


_CPU_CHILD = """
import json, sys
from analysis.benchmarks.ilqgames import _games_per_second
from stratexplain.tasks import socialnav as sn
games = sn.perturbed_initial_states(500, seed=0, scale=0.3, scenario=sn.CPP_EXAMPLE)
seconds, _ = _games_per_second(games, int(sys.argv[1]), None)
print(json.dumps({"seconds": seconds}))
"""


def _nominal_seconds(repeats: int) -> list[float]:
    """Seconds of ``repeats`` solves of the nominal game (after one to compile)."""
    task = sn.SocialNavigation(game=GAME.name)
    task.solve()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        task.solve()
        times.append(time.perf_counter() - start)
    return times


def _dataset_games(args: argparse.Namespace) -> None:
    """The 500 games of the dataset: ours (and the C++ reference), games per second, ratios.

    With a reference, ours and the reference's run back to back ``args.rounds`` times (each
    round: the reference's nominal solves and its two processes, then our batch and our nominal
    solves), so that both see the same drift in the machine's load; every round's ratio is
    printed, then their min and median.
    """
    games = sn.perturbed_initial_states(500, seed=0, scale=0.3, scenario=GAME)
    platform = jax.devices()[0].platform
    print(f"\nthe dataset's {len(games)} games (seed 0, scale 0.3), one solve after compilation:")
    rounds = args.rounds if args.reference else 1
    batch_ratios, nominal_ratios = [], []
    for r in range(rounds):
        reference = None
        if args.reference:
            reference = _run_reference(args.reference, games, args.reference_processes, 20)
        seconds, sol = _games_per_second(games, args.slots, args.workers)
        nominal = _nominal_seconds(20)
        ours = {**_statistics(sol), "batch_s": seconds}
        label = f"  round {r + 1}: " if rounds > 1 else "  "
        print(
            f"{label}ours on {platform} ({len(jax.devices())} device(s), {args.slots} slots, "
            f"workers {args.workers or default_workers()}): {seconds:.2f} s = "
            f"{len(games) / seconds:.1f} games/s; nominal solve {1000 * min(nominal):.1f} / "
            f"{1000 * statistics.median(nominal):.1f} ms (min / median of 20)"
        )
        if reference is not None:
            batch_ratios.append(seconds / reference["batch_s"])
            nominal_ratios.append(statistics.median(nominal) / reference["nominal_median_s"])
            print(
                f"{' ' * len(label)}C++ reference, {args.reference_processes} processes at once: "
                f"{reference['batch_s']:.2f} s (slower process; {reference['batch_wall_s']:.2f} s "
                f"with their start) = {len(games) / reference['batch_s']:.1f} games/s; nominal "
                f"solve {1000 * reference['nominal_min_s']:.1f} / "
                f"{1000 * reference['nominal_median_s']:.1f} ms"
            )
            print(
                f"{' ' * len(label)}ratio ours / reference: batch {batch_ratios[-1]:.2f}x, "
                f"nominal median {nominal_ratios[-1]:.2f}x"
            )
    if platform != "cpu":
        env = {**os.environ, "JAX_PLATFORMS": "cpu"}
        out = subprocess.run(
            [sys.executable, "-c", _CPU_CHILD, str(args.slots)],
            env=env, capture_output=True, text=True, check=True,
        )  # fmt: skip
        cpu_s = json.loads(out.stdout.strip().splitlines()[-1])["seconds"]
        print(f"  ours on cpu: {cpu_s:.2f} s = {len(games) / cpu_s:.1f} games/s")
    if batch_ratios:
        print(
            f"  ratio ours / reference over {rounds} round(s), min / median: batch "
            f"{min(batch_ratios):.2f}x / {statistics.median(batch_ratios):.2f}x (goal <= 0.5), "
            f"nominal {min(nominal_ratios):.2f}x / {statistics.median(nominal_ratios):.2f}x "
            "(goal <= 1)"
        )
    rows = [("ours", ours)] + ([("C++ reference", reference)] if reference is not None else [])
    print(
        f"  {'':<14} {'goal dist m':>11} {'mean player costs':>26} {'mean it':>8} {'converged':>9}"
    )
    for name, st in rows:
        costs = ", ".join(f"{c:.0f}" for c in st["mean_player_costs"])
        print(
            f"  {name:<14} {st['mean_goal_distance']:>11.3f} {costs:>26} "
            f"{st['mean_iterations']:>8.2f} {st['converged']:>9.3f}"
        )
    if reference is not None:
        same = abs(ours["mean_goal_distance"] - reference["mean_goal_distance"]) < 0.05 and all(
            abs(a - b) < 0.05 * b
            for a, b in zip(ours["mean_player_costs"], reference["mean_player_costs"], strict=True)
        )
        print(f"  same games solved (goal distance within 0.05 m, costs within 5%): {same}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, nargs="+", default=[1, 10, 100, 500])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--slots", type=int, default=None, help="games in flight (default: the solver's)"
    )
    parser.add_argument(
        "--singles", type=int, default=20, help="games solved one at a time for batch 1"
    )
    parser.add_argument(
        "--workers", type=int, default=None, help="worker threads (default: the solver's)"
    )
    parser.add_argument(
        "--skip-workers-check", action="store_true", help="skip the one-worker comparison"
    )
    parser.add_argument("--skip-cache-check", action="store_true")
    parser.add_argument(
        "--reference", default=None, help="the C++ reference executable (reference/build.sh)"
    )
    parser.add_argument(
        "--reference-processes", type=int, default=2, help="reference processes run at once"
    )
    parser.add_argument(
        "--rounds", type=int, default=3, help="alternated rounds of ours and the reference"
    )
    parser.add_argument(
        "--only-games", action="store_true", help="only the dataset's 500 games (and reference)"
    )
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds: got {args.rounds}; expected an integer >= 1")
    if args.slots is None:
        args.slots = default_slots(args.workers or default_workers())
    if args.reference and not os.access(args.reference, os.X_OK):
        parser.error(f"--reference: {args.reference!r} is not an executable file")

    print(
        f"jax {jax.__version__} on {jax.devices()[0].platform}, {os.cpu_count()} CPU(s), "
        f"XLA_FLAGS={os.environ.get('XLA_FLAGS', '')!r}; C++ reference {REFERENCE_MS:.0f} ms/solve"
    )
    if args.only_games:
        _dataset_games(args)
        return 0
    if not args.skip_cache_check:
        with tempfile.TemporaryDirectory() as cache:
            cold = _child_compile(cache, args.slots)
            warm = _child_compile(cache, args.slots)
        print("\ncompile in a new process, s (empty persistent cache / the cache it left):")
        for key, label in (
            ("one", "single-game solver"),
            ("advance", "batched iteration (slots of one worker)"),
            ("totals", "player costs"),
        ):
            print(f"  {label:<34} {cold[key]:6.2f} / {warm[key]:6.2f}")
        total_cold = sum(cold[k] for k in ("one", "advance", "totals"))
        total_warm = sum(warm[k] for k in ("one", "advance", "totals"))
        print(
            f"  {'all':<34} {total_cold:6.2f} / {total_warm:6.2f}   (import of jax and the package: {cold['import']:.1f} s)"
        )

    task = sn.SocialNavigation(game=GAME.name)
    sol = task.solve()
    single_s = _median_seconds(task.solve, max(args.repeats, 9))
    print(
        f"\nnominal game after compile: {int(sol.iterations)} iterations (reference 12), "
        f"{1000 * single_s:.1f} ms per solve (median) = {1000 * single_s / REFERENCE_MS:.2f} x the reference"
    )

    games = sn.perturbed_initial_states(
        max(max(args.batches), args.singles), seed=0, scale=1.0, scenario=GAME
    )
    rows = []
    for b in args.batches:
        if b == 1:  # one game at a time through the batched path, averaged over several games
            batches = [games[i : i + 1] for i in range(args.singles)]
        else:
            batches = [games[:b]]
        sn.solve_games(
            batches[0], scenario=GAME, slots=args.slots, workers=args.workers
        )  # compile for this shape
        repeats = 1 if b >= 100 else 3
        start = time.perf_counter()
        for _ in range(repeats):
            sols = [
                sn.solve_games(x, scenario=GAME, slots=args.slots, workers=args.workers)
                for x in batches
            ]
        total = (time.perf_counter() - start) / repeats
        iters = np.concatenate([s.iterations for s in sols])
        conv = np.concatenate([s.converged for s in sols])
        rows.append((b, total, 1000 * total / len(iters), iters, conv))
    base = next((r[2] for r in rows if r[0] == 1), None)
    print(
        f"\nbatches of perturbed games (slots = {args.slots}; batch 1: mean of {args.singles} games solved one at a time):"
    )
    print(
        f"{'B':>5} {'total s':>8} {'ms/game':>8} {'speedup vs B=1':>15} {'vs C++ 20 ms':>13} {'mean it':>8} {'max it':>7} {'converged':>10}"
    )
    for b, total, per, iters, conv in rows:
        speed = f"{base / per:14.2f}x" if base else f"{'-':>15}"
        print(
            f"{b:>5} {(total if b > 1 else total / args.singles):>8.2f} {per:>8.1f} {speed} {per / REFERENCE_MS:>12.2f}x "
            f"{np.mean(iters):>8.1f} {np.max(iters):>7d} {np.mean(conv):>10.3f}"
        )

    if not args.skip_workers_check:
        big = games[: max(args.batches)]
        workers = args.workers or default_workers()
        timing: dict[int, list[float]] = {}
        for w in (1, workers, 1, workers):  # alternated, against drift in the machine's load
            sn.solve_games(big[: args.slots + 1], scenario=GAME, slots=args.slots, workers=w)
            start = time.perf_counter()
            sol_w = sn.solve_games(big, scenario=GAME, slots=args.slots, workers=w)
            timing.setdefault(w, []).append(time.perf_counter() - start)
            if w == 1:
                sol_one = sol_w
        same = all(np.array_equal(a, b) for a, b in zip(sol_one, sol_w, strict=True))
        print(
            f"\n{len(big)} games, {args.slots} slots: 1 worker {min(timing[1]):.2f} s, {workers} workers "
            f"{min(timing[workers]):.2f} s (best of 2 each; {min(timing[1]) / min(timing[workers]):.2f}x); "
            f"identical results: {same}"
        )

    print(
        f"\nwhere one iteration's time goes (ms per game; vmapped batch of {args.slots} / single game):"
    )
    batch_p = _pieces(games, args.slots)
    single_p = _pieces(games, 1)
    for name in batch_p:
        print(f"  {name:<28} {batch_p[name]:7.3f} / {single_p[name]:7.3f}")
    _dataset_games(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
