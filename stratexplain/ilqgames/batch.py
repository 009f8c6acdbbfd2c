"""Solving a batch of games: a fixed number of slots in flight, refilled, split among threads.

A batch (:func:`~stratexplain.ilqgames.solve` with ``x0`` of shape ``(B, n)``) advances ``slots``
games at once with one vmapped, jitted iteration (:func:`_advance_slots`). When a game finishes,
the next game of the batch takes its place, so no game waits for the slowest one, and every game
runs exactly the iterations it would alone; the compiled function always sees the same shape, so
one compilation serves every batch of at least ``slots`` games.

On an accelerator, or with several devices, the batch runs where JAX puts it: the default
device, and with more than one device (``jax.devices()``) the slots are sharded over a 1-D mesh of
the batch axis (:func:`_batch_sharding`), so every device advances its part of the slots in one
SPMD call; no code change is needed.

On a single CPU device the slots are split among ``workers`` threads (default one per CPU core, at
most 2, :func:`default_workers`). Worker ``w`` takes games ``w, w + workers, ...``, a fixed split, so the
results do not depend on thread timing; the workers call the same compiled function from their own
threads, and XLA runs the calls concurrently on separate cores.

On CPU, small games are dominated by XLA's fixed cost per operation on tiny matrices (the
coupled-Riccati backward pass is a sequence of small operations and small linear solves per step),
which vmapping over the slots amortises; with too many slots the arrays no longer fit the CPU's
caches, hence a moderate default (16 slots per worker). ``python -m analysis.benchmarks.ilqgames``
measures the trade-offs on the social navigation game.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax
from jax.sharding import Mesh, NamedSharding, PartitionSpec

from stratexplain.ilqgames.iteration import _EMPTY, _FRESH, _is_active, iterate
from stratexplain.ilqgames.problem import _CONVERGED, Array, Game

__all__ = ["default_slots", "default_workers"]


def _advance_slots(game: Game, state: tuple[Array, ...], passes: int) -> tuple[Array, ...]:
    """Up to ``passes`` iterations of every active game in a batch of slots (vmapped)."""
    body = jax.vmap(lambda s: iterate(game, s))

    def cond(c):
        j, st = c
        return (j < passes) & jnp.any(_is_active(st[-1]))

    _, state = lax.while_loop(cond, lambda c: (c[0] + 1, body(c[1])), (0, state))
    return state


def default_workers() -> int:
    """Worker threads of a batch solve: one per CPU core, at most 2, on a single CPU device;
    one on an accelerator or with several devices (the devices share the work instead)."""
    if jax.default_backend() != "cpu" or jax.device_count() > 1:
        return 1
    return max(1, min(2, os.cpu_count() or 1))


def default_slots(workers: int) -> int:
    """Games in flight by default: 16 per worker thread on a single CPU device; 1024 on an
    accelerator or with several devices."""
    if jax.default_backend() != "cpu" or jax.device_count() > 1:
        return 1024
    return 16 * workers


def _batch_sharding() -> NamedSharding | None:
    """The sharding of a batch's leading axis over all devices (a 1-D mesh ``"batch"``), or
    ``None`` with a single device."""
    devices = jax.devices()
    if len(devices) < 2:
        return None
    return NamedSharding(Mesh(np.asarray(devices), ("batch",)), PartitionSpec("batch"))


def _solve_slots(
    advance: Callable[..., tuple[Any, ...]],
    totals: Callable[[Any, Any], Any],
    x0: np.ndarray,
    us0: np.ndarray,
    slots: int,
    passes: int,
    progress: bool,
    workers: int = 1,
    sharding: NamedSharding | None = None,
) -> tuple[np.ndarray, ...]:
    """Solve a batch with ``slots`` games in flight, split among ``workers`` threads, by the
    compiled functions ``advance(state, passes)`` (:func:`_advance_slots`) and ``totals(xs,
    us)`` (every game's player costs); a finished
    game's place takes the next one of that worker's share. With a ``sharding`` (see
    :func:`_batch_sharding`) each worker's slots, rounded up to a multiple of the devices, are
    sharded over the devices.

    Every game runs exactly the iterations it would alone; the compiled function sees one shape.
    Worker ``w`` takes games ``w, w + workers, ...`` (a fixed split, so results do not depend on
    thread timing); the workers call the same compiled function from their own threads, which
    XLA runs concurrently on separate cores.

    Returns
    -------
    tuple of ndarray
        The fields of :class:`~stratexplain.ilqgames.Solution`, each with a leading axis ``B``.
    """
    from stratexplain.progress import progress_bar as tqdm

    n_games, n = x0.shape
    horizon, m = us0.shape[1:]
    dtype = np.dtype(jnp.result_type(float))
    workers = max(1, min(workers, n_games, slots))
    shares = [np.arange(w, n_games, workers) for w in range(workers)]
    c = min(-(-slots // workers), max(len(share) for share in shares))  # slots per worker
    if sharding is not None:
        parts = len(sharding.mesh.devices.flat)
        c = -(-c // parts) * parts
    out = {
        "xs": np.zeros((n_games, horizon + 1, n), dtype), "us": np.zeros((n_games, horizon, m), dtype),
        "P": np.zeros((n_games, horizon, m, n), dtype), "alpha": np.zeros((n_games, horizon, m), dtype),
        "iterations": np.zeros(n_games, np.int32), "status": np.zeros(n_games, np.int32),
    }  # fmt: skip
    lock = threading.Lock()
    errors: list[BaseException] = []

    def run(share: np.ndarray, bar: Any) -> None:
        it = np.zeros(c, np.int32)
        xs = np.zeros((c, horizon + 1, n), dtype)
        us = np.zeros((c, horizon, m), dtype)
        P = np.zeros((c, horizon, m, n), dtype)
        alpha = np.zeros((c, horizon, m), dtype)
        status = np.full(c, _EMPTY, np.int32)
        owner = np.full(c, -1)

        def load(slot: int, g: int) -> None:
            it[slot], xs[slot], us[slot], P[slot], alpha[slot] = 0, x0[g], us0[g], 0.0, 0.0
            status[slot], owner[slot] = _FRESH, g

        for slot, g in enumerate(share[:c]):
            load(slot, g)
        queue = min(c, len(share))
        while (owner >= 0).any():
            state = (it, xs, us, P, alpha, status)
            if sharding is not None:
                state = jax.device_put(state, sharding)
            state = advance(state, passes)
            it, xs, us, P, alpha, status = (np.array(a) for a in state)
            done = np.flatnonzero((owner >= 0) & (status >= 0))
            for slot in done:
                g = owner[slot]
                out["xs"][g], out["us"][g], out["P"][g], out["alpha"][g] = (
                    xs[slot], us[slot], P[slot], alpha[slot],
                )  # fmt: skip
                out["iterations"][g], out["status"][g] = it[slot], status[slot]
                owner[slot] = -1
                if queue < len(share):
                    load(slot, share[queue])
                    queue += 1
                else:
                    status[slot] = _EMPTY
            with lock:
                bar.update(len(done))

    x64 = dtype == np.float64  # JAX's precision setting is per thread: carry the caller's over

    def guarded(share: np.ndarray, bar: Any) -> None:
        try:
            with jax.enable_x64(x64):
                run(share, bar)
        except BaseException as err:  # re-raised in the calling thread
            errors.append(err)

    with tqdm(total=n_games, desc="ILQGames", unit="game", disable=not progress) as bar:
        if workers == 1:
            run(shares[0], bar)
        else:
            threads = [threading.Thread(target=guarded, args=(share, bar)) for share in shares]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
            if errors:
                raise errors[0]
    # Each game's costs, once at the end, in chunks of the slots' shape (one compiled function).
    chunks = []
    for start in range(0, n_games, c):
        chunk = slice(start, start + c)
        pad = c - len(out["xs"][chunk])
        xs_c, us_c = (
            np.concatenate([a, np.repeat(a[-1:], pad, 0)])
            for a in (out["xs"][chunk], out["us"][chunk])
        )
        chunks.append(np.asarray(totals(xs_c, us_c))[: c - pad])
    out["player_costs"] = np.concatenate(chunks)
    return (
        out["xs"], out["us"], out["P"], out["alpha"], out["status"] == _CONVERGED,
        out["iterations"], out["player_costs"], out["status"],
    )  # fmt: skip
