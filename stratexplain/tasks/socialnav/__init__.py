"""Social navigation (paper Sec. VII): three unicycle agents cross paths to their goals.

Trajectories are local feedback Nash equilibria from our ILQGames solver
(:mod:`stratexplain.ilqgames`), one per perturbed initial condition. One module per job:

* :mod:`~stratexplain.tasks.socialnav.game`: the games (:data:`SCENARIOS`: the paper's
  iLQGames.jl game :data:`ILQGAMES_JL`, the default :data:`NOMINAL`, and the C++ example
  :data:`CPP_EXAMPLE`, the benchmark game), the unicycle dynamics and the players' costs
  (:func:`game_functions`);
* :mod:`~stratexplain.tasks.socialnav.dataset`: perturbed starts, batched solves, datasets of
  solved games with their latent strategies (:func:`solve_dataset`; by default the closed-loop
  response of each game's feedback strategy from the nominal start, :func:`policy_response`),
  the statistics the reference reports (:func:`solver_statistics`);
* :mod:`~stratexplain.tasks.socialnav.metrics`: closest approach, passing sides and modes, speeds;
* :mod:`~stratexplain.tasks.socialnav.clusters`: the latents' clusters against the passing modes
  (:func:`compare_latents`), the k picked over data seeds (:func:`k_by_seed`), the k table over
  games, scales, latents and the 5% rule (:func:`k_table`);
* :mod:`~stratexplain.tasks.socialnav.draw`: agents, goals and paths on the plane;
* :mod:`~stratexplain.tasks.socialnav.policies`: the strategies' Gaussian policies, for
  strategy-critical states;
* :mod:`~stratexplain.tasks.socialnav.partner`: robots that roll out an explained strategy, with
  simulated people, and their adherence;
* :mod:`~stratexplain.tasks.socialnav.words`: the game and its states in words, and the template
  narrator (who goes first, who yields, the passing side);
* :mod:`~stratexplain.tasks.socialnav.task`: :class:`SocialNavigation`, the
  :class:`~stratexplain.tasks.base.Task`.

Examples
--------
>>> task = SocialNavigation()
>>> task.name, task.agents, task.scenario.x0.shape
('socialnav', ('1', '2', '3'), (12,))
"""

from __future__ import annotations

from stratexplain.tasks.socialnav.clusters import (
    K_TABLE_COLUMNS,
    K_TABLE_LATENTS,
    STRATEGY_PCA,
    compare_latents,
    k_by_seed,
    k_table,
    label_agreement,
    latent_clustering_options,
    latent_sweeps,
    restrict_sweep,
)
from stratexplain.tasks.socialnav.dataset import (
    LATENT_ALIASES,
    LATENTS,
    PERTURBATION_STD,
    REFERENCE_STATISTICS,
    SOLVER_OPTIONS,
    canonical_latent,
    game_latents,
    perturbed_initial_states,
    policy_response,
    solve_chunk,
    solve_dataset,
    solve_games,
    solve_games_on,
    solver_options,
    solver_statistics,
)
from stratexplain.tasks.socialnav.game import (
    AGENTS,
    CONTROL_DIM,
    CONTROL_DIMS,
    CPP_EXAMPLE,
    FEATURES,
    GAMES,
    ILQGAMES_JL,
    JL_RELEASE_SOLVER,
    N_AGENTS,
    NOMINAL,
    SCENARIOS,
    STATE_COLUMNS,
    STATE_DIM,
    Scenario,
    game_functions,
    scenario_of,
    unicycle_dynamics,
)
from stratexplain.tasks.socialnav.metrics import (
    PAIRS,
    min_pairwise_distance,
    passing_modes,
    passing_sides,
    speeds,
)
from stratexplain.tasks.socialnav.partner import (
    PARTNER_TYPES,
    NavigationGame,
    StrategyPolicy,
    assign_cluster,
    cluster_policies,
    play_navigation,
    rollout_latent,
    simulate_navigation,
    unicycle_step,
)
from stratexplain.tasks.socialnav.policies import feedback_action, strategy_policies
from stratexplain.tasks.socialnav.task import SocialNavigation
from stratexplain.tasks.socialnav.words import SocialNavWords, compass, narrate_socialnav

__all__ = [
    "CPP_EXAMPLE",
    "GAMES",
    "ILQGAMES_JL",
    "JL_RELEASE_SOLVER",
    "SCENARIOS",
    "K_TABLE_COLUMNS",
    "K_TABLE_LATENTS",
    "LATENT_ALIASES",
    "canonical_latent",
    "k_table",
    "label_agreement",
    "latent_sweeps",
    "restrict_sweep",
    "scenario_of",
    "solve_chunk",
    "solver_options",
    "SocialNavWords",
    "compass",
    "narrate_socialnav",
    "AGENTS",
    "CONTROL_DIM",
    "CONTROL_DIMS",
    "FEATURES",
    "LATENTS",
    "NOMINAL",
    "N_AGENTS",
    "PAIRS",
    "PARTNER_TYPES",
    "PERTURBATION_STD",
    "REFERENCE_STATISTICS",
    "SOLVER_OPTIONS",
    "STATE_COLUMNS",
    "STRATEGY_PCA",
    "STATE_DIM",
    "NavigationGame",
    "Scenario",
    "SocialNavigation",
    "StrategyPolicy",
    "assign_cluster",
    "cluster_policies",
    "compare_latents",
    "feedback_action",
    "game_functions",
    "game_latents",
    "k_by_seed",
    "latent_clustering_options",
    "min_pairwise_distance",
    "passing_modes",
    "passing_sides",
    "perturbed_initial_states",
    "play_navigation",
    "policy_response",
    "rollout_latent",
    "simulate_navigation",
    "solve_dataset",
    "solve_games",
    "solve_games_on",
    "solver_statistics",
    "speeds",
    "strategy_policies",
    "unicycle_dynamics",
    "unicycle_step",
]
