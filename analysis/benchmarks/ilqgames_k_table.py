"""Benchmark of the social-navigation k table's two costs: solving a game set and clustering it.

Not part of the test suite. In one process it prints:

1. **Solving** ``--games`` perturbed games of ``--game`` at ``--scale`` (float64, as the k table
   does) with each of ``--slots`` games in flight per worker thread and the default workers, and
   with one worker thread, after one untimed solve that compiles; the time per game and its
   ratio to the default (16 slots per worker), and the float32 time for the precision's cost.
2. **Clustering** the converged games on every latent over k = 2..``--k-max`` with both rules
   (5% and none): the previous computation (``cluster_strategies`` with the thread pools as they
   are, once for the silhouette curve and once more for a rule's k when it differs), the same
   with one thread, and :func:`stratexplain.tasks.socialnav.latent_sweeps` (isometric embedding,
   one distance matrix, one fit per k, one thread); seconds per latent, the ratio to the
   previous computation, and whether the three pick the same k.

Times depend on the machine and its load; rounds alternate the variants so that a change of load
falls on all of them::

    python -m analysis.benchmarks.ilqgames_k_table [--games 500] [--game ilqgames_jl]
        [--scale 0.3] [--slots 8 16 24] [--rounds 2] [--skip-solve] [--skip-cluster]
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from stratexplain.clustering import cluster_strategies
from stratexplain.tasks import socialnav as sn


def _solve_seconds(task: Any, x0: np.ndarray, **options: Any) -> tuple[float, Any]:
    start = time.perf_counter()
    sol = sn.solve_games(x0, scenario=task.scenario, **options)
    return time.perf_counter() - start, sol


def _solving(args: argparse.Namespace) -> Any:
    from stratexplain.ilqgames import default_workers

    task = sn.SocialNavigation(game=args.game, perturbation_scale=args.scale)
    x0 = sn.perturbed_initial_states(args.games, seed=0, scale=args.scale, scenario=task.scenario)
    workers = default_workers()
    default = f"16 slots/worker x {workers}"
    variants: dict[str, dict[str, Any]] = {
        f"{c} slots/worker x {workers}": {"slots": c * workers, "x64": True} for c in args.slots
    }
    variants[default] = {"slots": 16 * workers, "x64": True}
    variants["16 slots, 1 worker"] = {"slots": 16, "workers": 1, "x64": True}
    variants["float32, 16 slots/worker"] = {"slots": 16 * workers, "x64": False}
    for options in variants.values():  # compile every shape first (not timed)
        sn.solve_games(x0[: options["slots"]], scenario=task.scenario, **options)
    times: dict[str, list[float]] = {name: [] for name in variants}
    games: dict[str, np.ndarray] = {}
    for _ in range(args.rounds):
        for name, options in variants.items():
            seconds, sol = _solve_seconds(task, x0, **options)
            times[name].append(seconds)
            games.setdefault(name, np.asarray(sol.xs))
    base = statistics.median(times[default])
    print(f"\nSolving {args.games} games of {args.game} (scale {args.scale}), median of "
          f"{args.rounds} rounds:")  # fmt: skip
    print(f"{'variant':32s} {'s':>8s} {'ms/game':>9s} {'ratio to default':>17s}  same games")
    for name, options in variants.items():
        med = statistics.median(times[name])
        same = np.array_equal(games[name], games[default]) if options["x64"] else None
        flag = "" if same is None else ("yes" if same else "NO")
        print(f"{name:32s} {med:8.1f} {1000 * med / args.games:9.1f} {med / base:17.2f}  {flag}")
    return sn.solve_dataset(args.games, seed=0, scale=args.scale, scenario=task.scenario,
                            x64=True, progress=False)  # fmt: skip


def _previous(z: np.ndarray, ks: list[int], scaling: dict[str, Any]) -> list[int | None]:
    """The k table's computation before the sweep: the curve without the rule, then a refit."""
    free = cluster_strategies(z, k_range=ks, min_cluster_fraction=0.0, **scaling)
    curve = free.silhouette
    picks = []
    for fraction in (0.05, 0.0):
        smallest = max(1, int(np.ceil(fraction * len(z) - 1e-9)))
        ok = curve[curve["silhouette"].notna() & (curve["min_size"] >= smallest)]
        if ok.empty:
            picks.append(None)
            continue
        k = int(ok.loc[ok["silhouette"].idxmax(), "k"])
        if k != free.k:
            cluster_strategies(z, k=k, k_range=[k], min_cluster_fraction=0.0, **scaling)
        picks.append(k)
    return picks


@contextlib.contextmanager
def _pools(threads: int | None) -> Iterator[None]:
    if threads is None:
        yield
    else:
        with threadpool_limits(threads):
            yield


def _clustering(args: argparse.Namespace, ds: Any) -> None:
    games = ds.subset(np.asarray(ds.extras["converged"], dtype=bool))
    ks = list(range(2, args.k_max + 1))
    print(f"\nClustering {len(games)} games on each latent, k = 2..{args.k_max}, both rules "
          f"(median of {args.rounds} rounds; seconds, ratio to the previous computation):")  # fmt: skip
    print(f"{'latent':12s} {'previous':>9s} {'1 thread':>9s} {'sweep':>9s} {'ratio':>7s}  same k")
    total = {"previous": 0.0, "one": 0.0, "sweep": 0.0}
    for latent in sn.K_TABLE_LATENTS:
        scaling = sn.latent_clustering_options(latent)
        z = sn.game_latents(games.extras["xs"], latent, us=games.extras["us"],
                            P=games.extras["P"], alpha=games.extras["alpha"])  # fmt: skip
        times: dict[str, list[float]] = {"previous": [], "one": [], "sweep": []}
        picks: dict[str, Any] = {}
        for _ in range(args.rounds):
            for name, threads in (("previous", None), ("one", 1)):
                start = time.perf_counter()
                with _pools(threads):
                    picks[name] = _previous(z, ks, scaling)
                times[name].append(time.perf_counter() - start)
            start = time.perf_counter()
            sweep = sn.latent_sweeps(games, [latent], k_range=ks)[latent]
            picks["sweep"] = [sweep.pick(0.05), sweep.pick(0.0)]
            times["sweep"].append(time.perf_counter() - start)
        med = {name: statistics.median(t) for name, t in times.items()}
        for name in total:
            total[name] += med[name]
        same = picks["previous"] == picks["one"] == picks["sweep"]
        print(f"{latent:12s} {med['previous']:9.1f} {med['one']:9.1f} {med['sweep']:9.1f} "
              f"{med['previous'] / med['sweep']:7.1f}  {'yes' if same else 'NO'} {picks['sweep']}")  # fmt: skip
    print(f"{'all four':12s} {total['previous']:9.1f} {total['one']:9.1f} {total['sweep']:9.1f} "
          f"{total['previous'] / total['sweep']:7.1f}")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", type=int, default=500)
    parser.add_argument("--game", default="ilqgames_jl", choices=sn.GAMES)
    parser.add_argument("--scale", type=float, default=0.3)
    parser.add_argument("--slots", type=int, nargs="+", default=[8, 16, 24],
                        help="games in flight per worker thread")  # fmt: skip
    parser.add_argument("--k-max", type=int, default=12)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--skip-solve", action="store_true", help="solve once, untimed")
    parser.add_argument("--skip-cluster", action="store_true")
    args = parser.parse_args(argv)
    if args.skip_solve:
        task = sn.SocialNavigation(game=args.game, perturbation_scale=args.scale)
        ds = task.dataset(args.games, seed=0, progress=False)
    else:
        ds = _solving(args)
    if not args.skip_cluster:
        _clustering(args, ds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
