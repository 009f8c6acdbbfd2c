"""The paper's figures and tables, and the notebook runs that regenerate each (the README's map).

The README's tables "What regenerates what" are this map rendered by :func:`markdown`, one per
profile (``paper``: ``make reproduce``; ``beyond``: ``make beyond``); the report
(``python -m analysis.report``) names on each run's page the rows of the paper it regenerates.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["FIGURE_MAP", "FigureMapRow", "markdown", "paper_text", "rows_for", "rows_of"]

_OVER_SEEDS = re.compile(r"over seeds 0-(\d+)")


@dataclass(frozen=True)
class FigureMapRow:
    """One row of the map: a figure, table or section of the paper and what regenerates it."""

    paper: str
    """The paper's figure, table or section, in words."""
    notebook: str
    """The notebook under ``notebooks/``."""
    runs: tuple[str, ...]
    """The runs of :attr:`profile` that regenerate it."""
    outputs: str
    """The outputs under ``analysis/output/<profile>/`` (Markdown)."""
    profile: str = "paper"
    """The profile whose runs these are: ``paper`` (``make reproduce``), or ``beyond``
    (``make beyond``) for what goes beyond the paper."""

    @property
    def seeds(self) -> int:
        """How many seeds the row's words name ("over seeds 0-19": 20); 0 when none."""
        match = _OVER_SEEDS.search(self.paper)
        return int(match[1]) + 1 if match else 0


def paper_text(row: FigureMapRow, seeds: int | None = None) -> str:
    """The row's words for a run over ``seeds`` seeds (``0 .. seeds - 1``): "over seeds 0-19"
    becomes "over seeds 0-1" for a run of two seeds, "for seed 0" for one; unchanged when
    ``seeds`` is None or the row names no seeds."""
    if seeds is None or not row.seeds or seeds == row.seeds:
        return row.paper
    words = "for seed 0" if seeds == 1 else f"over seeds 0-{seeds - 1}"
    return _OVER_SEEDS.sub(words, row.paper)


FIGURE_MAP: tuple[FigureMapRow, ...] = (
    FigureMapRow(
        (
            "Fig. 4, left and right: the maze's clustered latent strategy space and each "
            "cluster's strategy"
        ),
        "maze_strategies.ipynb",
        ("maze_strategies",),
        "`figures/maze_strategies__fig4_strategy_clusters.png`",
    ),
    FigureMapRow(
        "Sec. IV-A, silhouette analysis and t-SNE of the maze's strategies",
        "maze_strategies.ipynb",
        ("maze_strategies",),
        (
            "`figures/maze_strategies__silhouette.png`, `__tsne.png`; "
            "`tables/maze_strategies__silhouette.csv`"
        ),
    ),
    FigureMapRow(
        "Fig. 7, left: t-SNE of the social-navigation strategies",
        "socialnav_strategies.ipynb",
        ("socialnav_strategies",),
        "`figures/socialnav_strategies__tsne.png`",
    ),
    FigureMapRow(
        "Fig. 7, right: the representative game of each cluster",
        "socialnav_strategies.ipynb",
        ("socialnav_strategies",),
        "`figures/socialnav_strategies__strategies.png`",
    ),
    FigureMapRow(
        (
            "Sec. VII, the k table: both games x perturbation scales 0.3, 0.6, 1.0 x four "
            "latents x the 5% rule (48 cells), each game set's convergence"
        ),
        "socialnav_strategies.ipynb",
        ("socialnav_strategies",),
        (
            "`figures/socialnav_strategies__k_curves.png`; "
            "`tables/socialnav_strategies__k_table.csv`, `__k_table_games.md`"
        ),
    ),
    FigureMapRow(
        (
            "Sec. VII, silhouette analysis, solver convergence and statistics against the "
            "reference, passing modes, the latents compared"
        ),
        "socialnav_strategies.ipynb",
        ("socialnav_strategies",),
        (
            "`figures/socialnav_strategies__silhouette.png`; "
            "`tables/socialnav_strategies__passing_modes.md`, `__solver_summary.md`, "
            "`__reference_comparison.md`, `__latent_comparison.md`"
        ),
    ),
    FigureMapRow(
        "Fig. 3 / Fig. 1: a strategy's landmark explanation, images and text",
        "landmarks.ipynb",
        ("landmarks_maze",),
        "`figures/landmarks_maze__landmarks_strategy<i>.png`",
    ),
    FigureMapRow(
        "Sec. IV-B, the landmarks of every strategy (kind, coverage, order, state)",
        "landmarks.ipynb",
        ("landmarks_maze", "landmarks_socialnav"),
        (
            "`tables/landmarks_<task>__landmarks.md`; `__state_assignments.csv` (the state "
            "cluster of every state, from which each coverage can be recomputed)"
        ),
    ),
    FigureMapRow(
        (
            "App. A, strategy-critical states: each cluster's policy estimated from its games, "
            "the scored states, what each part contributes (shuffled labels, smoothing, "
            "threshold)"
        ),
        "landmarks.ipynb",
        ("landmarks_maze", "landmarks_socialnav"),
        (
            "`figures/landmarks_<task>__criticality.png`; "
            "`tables/landmarks_<task>__critical_states.md`, `__scored_states.md`, "
            "`__critical_ablation.md`"
        ),
    ),
    FigureMapRow(
        "Sec. IV-D, video explanation (baseline)",
        "landmarks.ipynb",
        ("landmarks_maze", "landmarks_socialnav"),
        "`media/landmarks_<task>__video_strategy<i>.mp4`",
    ),
    FigureMapRow(
        "Sec. IV-E, landmark video (frozen on each landmark state)",
        "landmarks.ipynb",
        ("landmarks_maze", "landmarks_socialnav"),
        "`media/landmarks_<task>__landmark_video_strategy<i>.mp4`",
    ),
    FigureMapRow(
        "App. B, the game description and landmark description prompts, word for word",
        "explanation_text.ipynb",
        ("explanation_text",),
        "`tables/explanation_text__game_description.md`, `__explanations.md` (every prompt)",
    ),
    FigureMapRow(
        "Sec. IV-C, text of every landmark pair",
        "explanation_text.ipynb",
        ("explanation_text", "explanation_text_socialnav"),
        (
            "`tables/explanation_text*__explanations.md`; "
            "`figures/explanation_text*__strategy_<i>.png`"
        ),
    ),
    FigureMapRow(
        "Sec. VI-B, robot partner: success, steps, belief (eq. 3)",
        "robot_partner.ipynb",
        ("robot_partner",),
        (
            "`figures/robot_partner__success_steps_identification.png`, "
            "`__belief_over_time.png`, `__frames.png`; `tables/robot_partner__success_rate.md`, "
            "`__summary.md`, `__landmarks.md`"
        ),
    ),
    FigureMapRow(
        (
            "Sec. VI-B, the ablation: the robot with its landmarks, with the wrong landmarks, "
            "with shuffled landmarks, with eq. 3 over the first landmark l^1 only, and a "
            "reactive robot without landmarks"
        ),
        "robot_partner.ipynb",
        ("robot_partner",),
        (
            "`figures/robot_partner__ablation.png`; `tables/robot_partner__ablation.md`; "
            "`metrics/robot_partner.json` (`ablation`)"
        ),
    ),
    FigureMapRow(
        "Sec. VIII, study part 3: a robot that does not say its strategy, a person who adapts",
        "robot_partner.ipynb",
        ("robot_partner",),
        "`tables/robot_partner__part3.md`; `metrics/robot_partner.json` (`part3`)",
    ),
    FigureMapRow(
        "Sec. VII-B, robots' feedback strategies with a simulated person",
        "robot_partner.ipynb",
        ("robot_partner",),
        (
            "`figures/robot_partner__socialnav_games.png`; "
            "`tables/robot_partner__socialnav_summary.md`"
        ),
    ),
    FigureMapRow(
        (
            "Sec. VIII, box plots of task duration, fluency, adherence, strategies explored, "
            "new-partner duration (synthetic data)"
        ),
        "study_analysis.ipynb",
        ("study_analysis",),
        "`figures/study_analysis__synthetic_<measure>.png`",
    ),
    FigureMapRow(
        "Sec. VIII, ANOVA, Bonferroni post hoc, Cronbach's alpha (synthetic data)",
        "study_analysis.ipynb",
        ("study_analysis",),
        (
            "`tables/study_analysis__synthetic_results.md`, `__synthetic_posthoc.md`, "
            "`__synthetic_fluency_alpha.md`"
        ),
    ),
    FigureMapRow(
        "Sec. VIII, the reported statistics checked for consistency; power analysis",
        "study_analysis.ipynb",
        ("study_analysis",),
        (
            "`tables/study_analysis__reported_consistency.md`, `__reported_disagreements.md`, "
            "`__power_analysis.md`"
        ),
    ),
    FigureMapRow(
        "Sec. IV-A on any dataset (default: a synthetic one)",
        "strategy_clustering.ipynb",
        ("strategy_clustering",),
        "`figures/strategy_clustering__silhouette.png`, `__tsne.png`",
    ),
    FigureMapRow(
        (
            "How often the maze's silhouette analysis picks each k over seeds 0-19, with and "
            "without the smallest-cluster rule"
        ),
        "maze_strategies.ipynb",
        ("maze_k_over_seeds",),
        "`tables/maze_k_over_seeds__k_over_seeds.md`, `__k_counts.md`",
        "beyond",
    ),
    FigureMapRow(
        (
            "Robustness over seeds 0-19: how often each k is picked, the ARI against the true "
            "strategies, the landmarks and their coverage per strategy (maze and social "
            "navigation)"
        ),
        "robustness.ipynb",
        ("robustness",),
        (
            "`figures/robustness__k_counts.png`, `__over_seeds.png`, `__landmarks.png`; "
            "`tables/robustness__k_counts.md`, `__summary.md`, `__landmarks.md`; "
            "`sweeps/<run>.csv`"
        ),
        "beyond",
    ),
    FigureMapRow(
        (
            "Sec. IV on real teams, the Overcooked-AI human-human trials "
            "(Carroll et al. 2019): trials, silhouette analysis, t-SNE, each cluster's division "
            "of labour checked against the count of role combinations, landmarks, critical "
            "states, texts, videos"
        ),
        "overcooked_strategies.ipynb",
        (
            "overcooked_cramped_room",
            "overcooked_asymmetric_advantages",
            "overcooked_coordination_ring",
            "overcooked_random3",
            "overcooked_random0",
        ),
        (
            "`figures/overcooked_<layout>__kitchen.png`, `__silhouette.png`, `__tsne.png`, "
            "`__landmarks_strategy<i>.png`; `tables/overcooked_<layout>__trials.md`, "
            "`__division_of_labour.md`, `__role_combinations.md`, `__clusters_vs_roles.md`, "
            "`__landmarks.md`, `__texts.md`, `__critical_states.md`; "
            "`media/overcooked_<layout>__landmark_video_strategy<i>.mp4`"
        ),
        "beyond",
    ),
    FigureMapRow(
        (
            "Sec. VI on real teams: the recorded trials replayed, a cloned human per kitchen, "
            "the landmark robot and its baselines playing with it"
        ),
        "overcooked_partner.ipynb",
        (
            "overcooked_partner_cramped_room",
            "overcooked_partner_asymmetric_advantages",
            "overcooked_partner_coordination_ring",
            "overcooked_partner_random3",
            "overcooked_partner_random0",
        ),
        (
            "`figures/overcooked_partner_<layout>__soups.png`; "
            "`tables/overcooked_partner_<layout>__partner_table.md`, `__replay.md`, "
            "`__human_model.md`; `metrics/overcooked_partner_<layout>.json` (a row per robot)"
        ),
        "beyond",
    ),
)


def rows_for(run: str) -> list[FigureMapRow]:
    """The rows a run regenerates; a run of a sweep (``<run>__seed=3``) counts as its run."""
    entry = run.split("__")[0]
    return [row for row in FIGURE_MAP if entry in row.runs]


def rows_of(profile: str) -> list[FigureMapRow]:
    """The rows of a profile (``paper`` or ``beyond``); every row for any other profile (the
    ``smoke`` profile runs small copies of both)."""
    rows = [row for row in FIGURE_MAP if row.profile == profile]
    return rows or list(FIGURE_MAP)


def markdown(profile: str = "paper") -> str:
    """The map's rows of one profile (``paper`` or ``beyond``) as the README's Markdown table.

    Raises
    ------
    ValueError
        When no row of the map belongs to ``profile``.
    """
    rows = [row for row in FIGURE_MAP if row.profile == profile]
    if not rows:
        known = sorted({row.profile for row in FIGURE_MAP})
        raise ValueError(f"profile: got {profile!r}; expected one of {known}")
    first = "Paper" if profile == "paper" else "Beyond the paper"
    lines = [
        f"| {first} | Notebook | Profile run | Output under `analysis/output/{profile}/` |",
        "|---|---|---|---|",
    ]
    for row in rows:
        runs = ", ".join(f"`{r}`" for r in row.runs)
        lines.append(f"| {row.paper} | `{row.notebook}` | {runs} | {row.outputs} |")
    return "\n".join(lines)
