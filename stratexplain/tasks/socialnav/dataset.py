"""Solved social navigation games: perturbed starts, the batched solve, the strategy latents.

Trajectories are local feedback Nash equilibria from the ILQGames solver
(:mod:`stratexplain.ilqgames`), one per perturbed initial condition.
"""

from __future__ import annotations

import functools
import time
from dataclasses import asdict
from typing import Any

import jax
import numpy as np

from stratexplain import ilqgames
from stratexplain._validation import check_choice, check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.game import (
    AGENTS,
    CONTROL_DIMS,
    CPP_EXAMPLE,
    N_AGENTS,
    NOMINAL,
    STATE_COLUMNS,
    STATE_DIM,
    Scenario,
    game_functions,
)

__all__ = [
    "LATENTS",
    "LATENT_ALIASES",
    "canonical_latent",
    "PERTURBATION_STD",
    "REFERENCE_STATISTICS",
    "SOLVER_OPTIONS",
    "game_latents",
    "perturbed_initial_states",
    "policy_response",
    "solve_chunk",
    "solve_dataset",
    "solve_games",
    "solver_options",
    "solver_statistics",
]

#: The solver settings of the C++ reference runs (DESIGN.md, "Social navigation"), used for a
#: scenario that names none; a scenario's own (:attr:`Scenario.solver_options`) come first.
SOLVER_OPTIONS: dict[str, Any] = CPP_EXAMPLE.solver_options


def solver_options(scenario: Scenario = NOMINAL, **options: Any) -> dict[str, Any]:
    """The solver settings of a game: its own (or :data:`SOLVER_OPTIONS`), then ``options``.

    Examples
    --------
    >>> solver_options(CPP_EXAMPLE)["max_iterations"], solver_options()["max_backtracking"]
    (100, 19)
    """
    return {**(scenario.solver_options or SOLVER_OPTIONS), **options}


#: Standard deviations of the initial-condition perturbation at ``scale = 1``: position (m),
#: speed (m/s), heading (rad).
PERTURBATION_STD: dict[str, float] = {"position": 0.5, "speed": 0.05, "heading": 0.2}

#: The latent strategy vectors :func:`solve_dataset` can give a game (see :func:`game_latents`).
#: ``"policy"`` and ``"policy_pca"`` are the same numbers, the solver's policy z = (P, alpha)
#: flattened; they differ in how they are clustered
#: (:func:`~stratexplain.tasks.socialnav.clusters.latent_clustering_options`: as they are, or
#: standardised and reduced by PCA).
LATENTS = ("response", "positions", "states", "policy", "policy_pca")

#: Deprecated latent names and the names that replace them.
LATENT_ALIASES: dict[str, str] = {"strategy": "policy_pca"}


def canonical_latent(latent: str) -> str:
    """The latent's name in :data:`LATENTS`; a deprecated alias warns and is translated.

    Examples
    --------
    >>> canonical_latent("policy")
    'policy'
    """
    if isinstance(latent, str) and latent in LATENT_ALIASES:
        import warnings

        new = LATENT_ALIASES[latent]
        warnings.warn(
            f"latent {latent!r} is deprecated; use {new!r} (the same numbers and scaling)",
            DeprecationWarning,
            stacklevel=3,
        )
        return new
    return check_choice("latent", latent, LATENTS)


#: What the ILQGames reference (C++) gives over the 500 games
#: ``perturbed_initial_states(500, seed=0, scale=0.3)`` (DESIGN.md, "Social navigation"): the mean
#: distance (m) of an agent to its goal at the last state, and each player's mean total cost. For
#: comparison only; nothing is computed from it.
REFERENCE_STATISTICS: dict[str, Any] = {
    "n_games": 500,
    "seed": 0,
    "scale": 0.3,
    "mean_goal_distance_m": 0.65,
    "mean_player_costs": (595.0, 579.0, 576.0),
}


def perturbed_initial_states(
    n: int, seed: int = 0, scale: float = 1.0, scenario: Scenario = NOMINAL
) -> np.ndarray:
    """``n`` initial joint states: the nominal one plus seeded Gaussian noise.

    Parameters
    ----------
    n : int
        Number of games.
    seed : int
        Seed of the generator (same seed, same states).
    scale : float
        Multiplies the standard deviations :data:`PERTURBATION_STD` (0.5 m on each position,
        0.05 m/s on speed, 0.2 rad on heading at ``scale = 1``); 0 gives ``n`` nominal games.
    scenario : Scenario
        The game whose nominal initial state is perturbed.

    Returns
    -------
    ndarray, shape (n, 12)

    Examples
    --------
    >>> perturbed_initial_states(4, seed=1, scale=0.3).shape
    (4, 12)
    >>> perturbed_initial_states(0)
    Traceback (most recent call last):
    ...
    ValueError: n: got 0; expected an integer number of games >= 1
    """
    n = check_int("n", n, low=1, what="an integer number of games")
    check_number("scale", scale, low=0)
    rng = np.random.default_rng(seed)
    std = np.tile(
        [PERTURBATION_STD["position"]] * 2
        + [PERTURBATION_STD["speed"], PERTURBATION_STD["heading"]],
        N_AGENTS,
    )
    noise = rng.standard_normal((n, STATE_DIM * N_AGENTS)) * std * scale
    return scenario.x0[None, :] + noise


def solve_games(
    x0: np.ndarray,
    scenario: Scenario = NOMINAL,
    slots: int | None = None,
    progress: bool = False,
    **options: Any,
) -> ilqgames.Solution:
    """Solve the game from each initial state of ``x0`` (shape (12,) or (B, 12)).

    ``options`` override :data:`SOLVER_OPTIONS`; a batch keeps ``slots`` games in flight (see
    :func:`stratexplain.ilqgames.solve`), with a tqdm bar of finished games when ``progress``.
    """
    dynamics, costs, terminal = game_functions(scenario)
    opts = solver_options(scenario, **options)
    x0 = np.asarray(x0, dtype=float)
    extra = {} if x0.ndim == 1 else {"slots": slots, "progress": progress}
    return ilqgames.solve(
        dynamics,
        costs,
        x0,
        CONTROL_DIMS,
        scenario.steps,
        terminal_costs=terminal,
        **extra,
        **opts,
    )


def solve_chunk(
    x0: np.ndarray, scenario: Scenario, slots: int | None, x64: bool, options: dict[str, Any]
) -> tuple[np.ndarray, ...]:
    """:func:`solve_games` of one chunk, its fields as numpy arrays (what a Dask worker runs for
    :func:`solve_games_on`; calling it on every worker once, ``client.run(solve_chunk, ...)``,
    compiles the solver there)."""
    with jax.enable_x64(x64):
        sol = solve_games(x0, scenario=scenario, slots=slots, progress=False, **options)
    return tuple(np.asarray(f) for f in sol)


def solve_games_on(
    client: Any,
    x0: np.ndarray,
    scenario: Scenario = NOMINAL,
    slots: int | None = None,
    chunks: int | None = None,
    progress: bool = False,
    **options: Any,
) -> ilqgames.Solution:
    """:func:`solve_games` of a batch ``x0`` (B, 12) on the workers of a Dask ``client``.

    The games are split into ``chunks`` contiguous chunks (default: one per worker), solved
    where the scheduler places them, and put back in order. Each worker process compiles the
    solver once and keeps it (JAX's jit cache lives per process), so later calls on the same
    workers reuse it. Every game runs the iterations it would alone; a chunk of at least
    ``slots`` games keeps the slots' array shape, and then the results equal a local solve's
    to the bit.
    """
    from stratexplain.progress import progress_bar as tqdm

    x0 = np.asarray(x0, dtype=float)
    if x0.ndim != 2:
        raise _fail("x0", x0.shape, "a batch of initial states, shape (B, 12)")
    workers = max(1, len(client.scheduler_info().get("workers", {})))
    chunks = check_int("chunks", workers if chunks is None else chunks, low=1)
    parts = [p for p in np.array_split(np.arange(len(x0)), min(chunks, len(x0))) if len(p)]
    x64 = bool(jax.config.read("jax_enable_x64"))
    futures = [
        client.submit(solve_chunk, x0[p], scenario, slots, x64, dict(options), pure=False)
        for p in parts
    ]
    from distributed import as_completed

    with tqdm(total=len(x0), desc="ILQGames (dask)", unit="game", disable=not progress) as bar:
        for future in as_completed(futures):
            bar.update(len(parts[futures.index(future)]))
    fields = list(zip(*client.gather(futures), strict=True))
    return ilqgames.Solution(*(np.concatenate(f) for f in fields))


@functools.lru_cache(maxsize=8)
def _response_fn(scenario: Scenario, steps: int) -> Any:
    """The jitted, batched closed-loop rollout of feedback strategies of ``steps`` controls."""
    dynamics = game_functions(scenario)[0]

    def one(start, xs, us, P, alpha):  # noqa: ANN001, ANN202
        def policy(x, k):  # noqa: ANN001, ANN202
            return us[k] - P[k] @ (x - xs[k]) - alpha[k]

        return ilqgames.rollout(dynamics, start, policy, steps)[0]

    return jax.jit(jax.vmap(one))


def policy_response(
    xs: np.ndarray,
    us: np.ndarray,
    P: np.ndarray,
    alpha: np.ndarray | None = None,
    start: np.ndarray | None = None,
    scenario: Scenario = NOMINAL,
) -> np.ndarray:
    """The closed-loop response of feedback strategies: each rolled out from one common start.

    The strategy of a game is the affine feedback policy
    :math:`u_k = u^{ref}_k - P_k (x_k - x^{ref}_k) - \\alpha_k` about its equilibrium
    ``(xs, us)``; from its own start it reproduces ``xs`` (with ``alpha = 0``). Rolled out from the
    same ``start`` for every game, the responses compare the strategies themselves rather than
    the games' different starts.

    Parameters
    ----------
    xs : array, shape (B, horizon, 12)
    us : array, shape (B, steps, 6)
    P : array, shape (B, steps, 6, 12)
    alpha : array, shape (B, steps, 6), optional
        The feedforward terms; default none (the equilibrium strategy itself).
    start : array, shape (12,), optional
        The common start (default the scenario's nominal one).
    scenario : Scenario

    Returns
    -------
    ndarray, shape (B, horizon, 12)
    """
    xs, us, P = (np.asarray(a, dtype=np.float32) for a in (xs, us, P))
    if (
        xs.ndim != 3
        or us.shape[:2] != (len(xs), xs.shape[1] - 1)
        or P.shape != (*us.shape, xs.shape[2])
    ):
        raise _fail(
            "xs, us, P",
            f"arrays of shapes {xs.shape}, {us.shape}, {P.shape}",
            "(B, T + 1, n), (B, T, m) and (B, T, m, n)",
        )
    alpha = np.zeros_like(us) if alpha is None else np.asarray(alpha, dtype=np.float32)
    start = scenario.x0 if start is None else np.asarray(start, dtype=float)
    starts = np.broadcast_to(start.astype(np.float32), (len(xs), xs.shape[2]))
    return np.asarray(_response_fn(scenario, us.shape[1])(starts, xs, us, P, alpha), dtype=float)


def game_latents(
    xs: np.ndarray,
    latent: str,
    us: np.ndarray | None = None,
    P: np.ndarray | None = None,
    alpha: np.ndarray | None = None,
    scenario: Scenario = NOMINAL,
    start: np.ndarray | None = None,
) -> np.ndarray:
    """The latent strategy vector of every game, shape (B, d).

    Parameters
    ----------
    xs : array, shape (B, horizon, 12)
        The games' trajectories.
    latent : {"response", "positions", "states", "policy", "policy_pca"}
        ``"response"``: the agents' positions along the closed-loop response of the game's
        feedback strategy from the nominal start (:func:`policy_response`, without the
        feedforward term), flattened (m); ``"positions"``: the agents' positions along the game
        itself, flattened (m); ``"states"``: the joint states, flattened; ``"policy"`` (and
        ``"policy_pca"``, the same numbers): the solver's policy z itself, the raw gains and
        feedforward terms ``P`` and ``alpha`` flattened (mixed units, a few games' gains
        hundreds of times the median). ``"strategy"`` is a deprecated name of ``"policy_pca"``.
    us, P, alpha : arrays, optional
        The games' controls, gains and feedforward terms (``us`` and ``P`` for ``"response"``,
        ``P`` and ``alpha`` for the policy).
    scenario : Scenario
    start : array, shape (12,), optional
        The common start of the ``"response"`` (default the scenario's nominal one).

    Returns
    -------
    ndarray, shape (B, d)
        ``"response"`` and ``"positions"`` in the layout (step, agent, x/y).
    """
    latent = canonical_latent(latent)
    xs = np.asarray(xs, dtype=float)
    b = xs.shape[0]
    if latent == "states":
        return xs.reshape(b, -1)
    if latent == "positions":
        return xs.reshape(b, xs.shape[1], N_AGENTS, STATE_DIM)[..., :2].reshape(b, -1)
    needed = {"response": ("us", "P"), "policy": ("P", "alpha"), "policy_pca": ("P", "alpha")}[
        latent
    ]
    given = {"us": us, "P": P, "alpha": alpha}
    missing = [name for name in needed if given[name] is None]
    if missing:
        raise _fail(
            ", ".join(missing), None, f"the games' {' and '.join(needed)} for latent {latent!r}"
        )
    if latent in ("policy", "policy_pca"):
        return np.concatenate(
            [
                np.asarray(P, dtype=float).reshape(b, -1),
                np.asarray(alpha, dtype=float).reshape(b, -1),
            ],
            axis=1,
        )
    response = policy_response(xs, us, P, start=start, scenario=scenario)
    return game_latents(response, "positions")


def _latents(solution: ilqgames.Solution, latent: str, scenario: Scenario = NOMINAL) -> np.ndarray:
    """The latent strategy vector of every game of a batch of solutions, shape (B, d)."""
    return game_latents(
        solution.xs, latent, us=solution.us, P=solution.P, alpha=solution.alpha, scenario=scenario
    )


def solver_statistics(
    xs: np.ndarray, player_costs: np.ndarray, scenario: Scenario = NOMINAL
) -> dict[str, Any]:
    """What the reference reports over a batch of solved games, to put beside
    :data:`REFERENCE_STATISTICS`: the mean distance of an agent to its goal at the last state
    (overall and per agent) and each player's mean total cost.

    Parameters
    ----------
    xs : array, shape (B, horizon, 12)
    player_costs : array, shape (B, 3)
    scenario : Scenario

    Examples
    --------
    >>> xs = np.zeros((1, 2, 12))
    >>> stats = solver_statistics(xs, np.ones((1, 3)))
    >>> stats["mean_goal_distance_m"] > 2.9, stats["mean_player_costs"]
    (True, [1.0, 1.0, 1.0])
    """
    xs = np.asarray(xs, dtype=float)
    costs = np.asarray(player_costs, dtype=float)
    if xs.ndim != 3 or costs.shape != (len(xs), N_AGENTS):
        raise _fail(
            "xs, player_costs",
            f"arrays of shapes {xs.shape}, {costs.shape}",
            f"(B, T, 12) and (B, {N_AGENTS})",
        )
    final = xs[:, -1].reshape(len(xs), N_AGENTS, STATE_DIM)[..., :2]
    distance = np.linalg.norm(final - scenario.goal_array, axis=-1)
    return {
        "n_games": len(xs),
        "mean_goal_distance_m": float(distance.mean()),
        "mean_goal_distance_per_agent_m": distance.mean(axis=0).tolist(),
        "mean_player_costs": costs.mean(axis=0).tolist(),
    }


def solve_dataset(
    n: int = 500,
    seed: int = 0,
    scale: float = 1.0,
    latent: str = "response",
    scenario: Scenario = NOMINAL,
    slots: int | None = None,
    progress: bool = True,
    drop_failed: bool = False,
    client: Any = None,
    chunks: int | None = None,
    x64: bool = False,
    **options: Any,
) -> TrajectoryDataset:
    """Solve ``n`` perturbed games and collect them as a :class:`TrajectoryDataset`.

    Parameters
    ----------
    n, seed, scale
        The initial states, see :func:`perturbed_initial_states`.
    latent : {"response", "positions", "states", "policy", "policy_pca"}
        The latent strategy vector of a game (:func:`game_latents`): the closed-loop response of
        its feedback strategy from the nominal start (default), its own flattened agent positions
        (the paper's footnote), its flattened joint states, or its raw feedback strategy (``P``
        and ``alpha`` flattened; ``"policy_pca"`` the same, clustered after standardisation and
        PCA).
    scenario : Scenario
    slots : int, optional
        Games in flight at once in the batched solver (default: the solver's, 16 per CPU
        worker thread; see :func:`stratexplain.ilqgames.solve`).
    progress : bool
        Show a tqdm bar of finished games.
    drop_failed : bool
        Keep only the games that converged (``extras["game"]`` keeps their original indices).
    client : distributed.Client, optional
        Solve on a Dask cluster: the games are split into ``chunks`` contiguous chunks, each
        solved by :func:`solve_games` on a worker (see :func:`solve_games_on`). None: here.
    chunks : int, optional
        With ``client``: how many chunks (default one per worker).
    x64 : bool
        Solve in float64 (:func:`stratexplain.ilqgames.solve`'s ``x64``): slower, and games that
        no longer depend on float32 rounding, which differs between machines and batch shapes.
    **options
        Override the scenario's solver options (:func:`solver_options`).

    Returns
    -------
    TrajectoryDataset
        Trajectories of shape (horizon, 12) (the states :math:`x_0, \\ldots, x_{99}`). ``extras``: ``game`` (index), ``x0``,
        ``converged``, ``iterations``, ``status``, ``player_costs``, ``xs``, ``us``, ``P``,
        ``alpha``. ``metadata`` records the settings, the convergence rate and the solve time.
    """
    latent = canonical_latent(latent)
    x0 = perturbed_initial_states(n, seed=seed, scale=scale, scenario=scenario)
    start = time.perf_counter()
    precision = {"x64": True} if x64 else {}
    if client is None:
        sol = solve_games(
            x0, scenario=scenario, slots=slots, progress=progress, **precision, **options
        )
    else:
        sol = solve_games_on(client, x0, scenario, slots, chunks, progress, **precision, **options)
    seconds = time.perf_counter() - start
    converged = np.asarray(sol.converged, dtype=bool)
    keep = converged if drop_failed else np.ones(len(x0), dtype=bool)
    if not keep.any():
        raise _fail("n", n, "at least one converged game to keep (none converged)")
    index = np.flatnonzero(keep)
    sol_kept = ilqgames.Solution(*(np.asarray(f)[index] for f in sol))
    extras = {
        "game": index,
        "x0": x0[index],
        "converged": converged[index],
        "iterations": np.asarray(sol.iterations)[index],
        "status": np.asarray(sol.status)[index],
        "player_costs": np.asarray(sol.player_costs)[index],
        "xs": np.asarray(sol.xs)[index],
        "us": np.asarray(sol.us)[index],
        "P": np.asarray(sol.P)[index],
        "alpha": np.asarray(sol.alpha)[index],
    }
    for key in ("P", "alpha", "us"):
        if not np.all(np.isfinite(extras[key])):
            raise _fail(f"extras[{key!r}]", "non-finite values", "finite solver output")
    return TrajectoryDataset(
        trajectories=list(np.asarray(sol.xs)[index]),
        latents=_latents(sol_kept, latent, scenario),
        agents=AGENTS,
        state_columns=STATE_COLUMNS,
        extras=extras,
        metadata={
            "task": "socialnav",
            "generator": "stratexplain.tasks.socialnav.solve_dataset",
            "n": int(n),
            "seed": int(seed),
            "scale": float(scale),
            "perturbation_std": dict(PERTURBATION_STD),
            "latent": latent,
            "response_start": scenario.x0.tolist(),
            "scenario": _jsonable(asdict(scenario)),
            "solver_options": ilqgames.options_dict(**solver_options(scenario, **options)),
            "game": scenario.name,
            "x64": bool(x64),
            "converged": int(converged.sum()),
            "convergence_rate": float(converged.mean()),
            "solve_seconds": float(seconds),
            "dropped_failed": bool(drop_failed),
        },
    )


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value
