"""The Overcooked-AI human-human trials (Carroll et al., NeurIPS 2019) as a task of real teams.

Paper: none (beyond the paper: real teams).
Guide: docs/overcooked.md.

Examples
--------
>>> from stratexplain.tasks import get_task
>>> task = get_task("overcooked", layout="asymmetric_advantages")
>>> ds = task.dataset(10, seed=0)
>>> len(ds), ds.agents, ds.metadata["layout"]
(10, ('P1', 'P2'), 'asymmetric_advantages')
"""

from __future__ import annotations

from stratexplain.tasks.overcooked.dataset import (
    ROLE_FEATURES,
    SUMMARY_COLUMNS,
    episode_dataset,
    latent_columns,
    layout_episodes,
    role_crosstab,
    role_table,
    trial_layout,
    trial_summary,
)
from stratexplain.tasks.overcooked.encoding import AGENTS, decode_state, state_columns
from stratexplain.tasks.overcooked.env import replay_trial
from stratexplain.tasks.overcooked.episodes import SoupEpisode, role_combination, soup_episodes
from stratexplain.tasks.overcooked.events import EVENT_KINDS, trial_events
from stratexplain.tasks.overcooked.layouts import LAYOUTS, PAPER_NAMES, Layout, layout_of
from stratexplain.tasks.overcooked.sensitivity import shuffled_silhouette, weight_sensitivity
from stratexplain.tasks.overcooked.strategies import cluster_names, division_of_labour
from stratexplain.tasks.overcooked.task import JOINT_ACTIONS, OvercookedTask
from stratexplain.tasks.overcooked.teams import (
    TeamStrategies,
    compare_with_soups,
    team_crosstab,
    team_strategies,
)
from stratexplain.tasks.overcooked.trials import (
    INSTALL_HINT,
    HumanDataUnavailable,
    Trial,
    load_trials,
    parse_seconds,
    trial_cache_status,
    use_trial_cache,
)

__all__ = [
    "AGENTS",
    "EVENT_KINDS",
    "INSTALL_HINT",
    "JOINT_ACTIONS",
    "LAYOUTS",
    "PAPER_NAMES",
    "ROLE_FEATURES",
    "SUMMARY_COLUMNS",
    "HumanDataUnavailable",
    "Layout",
    "OvercookedTask",
    "SoupEpisode",
    "TeamStrategies",
    "Trial",
    "cluster_names",
    "compare_with_soups",
    "decode_state",
    "division_of_labour",
    "episode_dataset",
    "latent_columns",
    "layout_episodes",
    "layout_of",
    "load_trials",
    "parse_seconds",
    "replay_trial",
    "role_combination",
    "role_crosstab",
    "role_table",
    "shuffled_silhouette",
    "soup_episodes",
    "state_columns",
    "team_crosstab",
    "team_strategies",
    "trial_cache_status",
    "trial_events",
    "trial_layout",
    "trial_summary",
    "use_trial_cache",
    "weight_sensitivity",
]
