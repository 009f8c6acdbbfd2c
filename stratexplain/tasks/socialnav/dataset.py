"""Solved social navigation games: perturbed starts, the batched solve, the strategy latents.

Trajectories are local feedback Nash equilibria from the ILQGames solver
(:mod:`stratexplain.ilqgames`), one per perturbed initial condition.
"""

from __future__ import annotations

import time
from dataclasses import asdict
from typing import Any

import numpy as np

from stratexplain import ilqgames
from stratexplain._validation import check_choice, check_int, check_number
from stratexplain._validation import fail as _fail
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.game import (
    AGENTS,
    CONTROL_DIMS,
    N_AGENTS,
    NOMINAL,
    STATE_COLUMNS,
    STATE_DIM,
    Scenario,
    game_functions,
)

__all__ = [
    "LATENTS",
    "PERTURBATION_STD",
    "SOLVER_OPTIONS",
    "perturbed_initial_states",
    "solve_dataset",
    "solve_games",
]

#: The solver settings of the reference runs (DESIGN.md, "Social navigation").
SOLVER_OPTIONS: dict[str, Any] = {
    "max_iterations": 100,
    "tolerance": 0.1,
    "state_regularization": 5.0,
    "control_regularization": 5.0,
    "initial_step": 0.75,
    "step_decay": 0.5,
    "max_backtracking": 10,
    "trust_region": 2.0,
}

#: Standard deviations of the initial-condition perturbation at ``scale = 1``: position (m),
#: speed (m/s), heading (rad).
PERTURBATION_STD: dict[str, float] = {"position": 0.5, "speed": 0.05, "heading": 0.2}

#: The latent strategy vectors :func:`solve_dataset` can give a game.
LATENTS = ("positions", "states", "strategy")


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
    slots: int = 16,
    progress: bool = False,
    **options: Any,
) -> ilqgames.Solution:
    """Solve the game from each initial state of ``x0`` (shape (12,) or (B, 12)).

    ``options`` override :data:`SOLVER_OPTIONS`; a batch keeps ``slots`` games in flight (see
    :func:`stratexplain.ilqgames.solve`), with a tqdm bar of finished games when ``progress``.
    """
    dynamics, costs, terminal = game_functions(scenario)
    opts = {**SOLVER_OPTIONS, **options}
    x0 = np.asarray(x0, dtype=float)
    extra = {} if x0.ndim == 1 else {"slots": slots, "progress": progress}
    return ilqgames.solve(
        dynamics,
        costs,
        x0,
        CONTROL_DIMS,
        scenario.horizon,
        terminal_costs=terminal,
        **extra,
        **opts,
    )


def _latents(solution: ilqgames.Solution, latent: str) -> np.ndarray:
    """The latent strategy vector of every game of a batch of solutions, shape (B, d)."""
    check_choice("latent", latent, LATENTS)
    xs = np.asarray(solution.xs)
    b = xs.shape[0]
    if latent == "positions":
        pos = xs.reshape(b, xs.shape[1], N_AGENTS, STATE_DIM)[..., :2]
        return pos.reshape(b, -1)
    if latent == "states":
        return xs.reshape(b, -1)
    return np.concatenate(
        [np.asarray(solution.P).reshape(b, -1), np.asarray(solution.alpha).reshape(b, -1)],
        axis=1,
    )


def solve_dataset(
    n: int = 500,
    seed: int = 0,
    scale: float = 1.0,
    latent: str = "positions",
    scenario: Scenario = NOMINAL,
    slots: int = 16,
    progress: bool = True,
    drop_failed: bool = False,
    **options: Any,
) -> TrajectoryDataset:
    """Solve ``n`` perturbed games and collect them as a :class:`TrajectoryDataset`.

    Parameters
    ----------
    n, seed, scale
        The initial states, see :func:`perturbed_initial_states`.
    latent : {"positions", "states", "strategy"}
        The latent strategy vector of a game: its flattened agent positions (default, the paper's
        footnote), its flattened joint states, or its feedback strategy (``P`` and ``alpha``
        flattened).
    scenario : Scenario
    slots : int
        Games in flight at once in the batched solver.
    progress : bool
        Show a tqdm bar of finished games.
    drop_failed : bool
        Keep only the games that converged (``extras["game"]`` keeps their original indices).
    **options
        Override :data:`SOLVER_OPTIONS`.

    Returns
    -------
    TrajectoryDataset
        Trajectories of shape (horizon + 1, 12). ``extras``: ``game`` (index), ``x0``,
        ``converged``, ``iterations``, ``status``, ``player_costs``, ``xs``, ``us``, ``P``,
        ``alpha``. ``metadata`` records the settings, the convergence rate and the solve time.
    """
    check_choice("latent", latent, LATENTS)
    x0 = perturbed_initial_states(n, seed=seed, scale=scale, scenario=scenario)
    start = time.perf_counter()
    sol = solve_games(x0, scenario=scenario, slots=slots, progress=progress, **options)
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
        latents=_latents(sol_kept, latent),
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
            "scenario": _jsonable(asdict(scenario)),
            "solver_options": ilqgames.options_dict(**{**SOLVER_OPTIONS, **options}),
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
