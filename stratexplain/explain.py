"""One call that explains a task's strategies end to end (paper Sec. IV).

Paper: Sec. IV.
Guide: docs/own-task.md.

Examples
--------
>>> from stratexplain.tasks import get_task
>>> toy = get_task("synthetic", n_strategies=3)
>>> result = explain_strategies(toy, toy.dataset(30, seed=0), seed=0)
>>> result.clusters.k, list(result.texts.columns)
(3, ['strategy', 'order', 'text'])
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from stratexplain._io import atomic_write_text
from stratexplain._validation import check_choice, check_int, check_number
from stratexplain.clustering import StrategyClusters, cluster_strategies, default_k_range
from stratexplain.critical import DEFAULT_THRESHOLD, CriticalStates
from stratexplain.data import TrajectoryDataset
from stratexplain.landmarks import StrategyLandmarks, as_discretization
from stratexplain.media import StrategyVideo, landmark_figure, strategy_video, write_video
from stratexplain.narration import Backend, Explanation, explain, landmark_captions, make_backend
from stratexplain.narration.prompts import has_words
from stratexplain.outputs import Outputs
from stratexplain.pipeline import strategy_names, task_landmarks
from stratexplain.policies import DEFAULT_SMOOTHING

__all__ = ["StrategyExplanations", "explain_strategies", "landmarks_key"]

VIDEO_FORMATS = ("mp4", "gif")


@dataclass(frozen=True, eq=False)
class StrategyExplanations:
    """Everything the pipeline says about a task's strategies.

    Attributes
    ----------
    task : Task
        The task explained.
    dataset : TrajectoryDataset
        Its trajectories.
    clusters : StrategyClusters
        The strategy clusters (Sec. IV-A).
    landmarks : StrategyLandmarks
        Every strategy's landmarks in temporal order: its strategy-critical state first
        (``kind="critical"``) when it has one, then those of Definition 1 (``kind="landmark"``).
    found : StrategyLandmarks
        The landmarks as Definition 1 finds them, before the critical state is put first.
    critical : CriticalStates or None
        The strategy-critical states; None when the task has no strategy policies.
    names : list of str
        A readable name per strategy (the task's ``strategy_names`` or "Strategy i").
    explanations : list of Explanation
        The text explanation of every strategy with at least two landmarks; empty when the task
        has no words.
    captions : dict of int to list of str
        A caption per landmark (the text of the step that led to it).
    """

    task: Any
    dataset: TrajectoryDataset
    clusters: StrategyClusters
    landmarks: StrategyLandmarks
    found: StrategyLandmarks
    critical: CriticalStates | None
    names: list[str]
    explanations: list[Explanation]
    captions: dict[int, list[str]]
    n_state_clusters: int = field(default=0)

    @property
    def texts(self) -> pd.DataFrame:
        """One row per landmark reached by a text: ``strategy``, ``order`` (of the landmark the
        step leads to) and ``text``."""
        rows = [
            {"strategy": ex.strategy, "order": to_order, "text": text}
            for ex in self.explanations
            for to_order, text in zip(ex.orders[1:], ex.texts, strict=True)
        ]
        return pd.DataFrame(rows, columns=["strategy", "order", "text"])

    def landmark_table(self) -> pd.DataFrame:
        """The landmarks (:meth:`StrategyLandmarks.to_frame`) with ``strategy_name`` and ``caption``."""
        table = self.landmarks.to_frame()
        table.insert(1, "strategy_name", [self.names[int(s)] for s in table["strategy"]])
        table["caption"] = [
            self.captions[int(s)][int(o) - 1]
            for s, o in zip(table["strategy"], table["order"], strict=True)
        ]
        return table

    def figure(self, strategy: int, **options: Any) -> Figure:
        """The landmark figure of one strategy: its landmarks numbered and captioned."""
        chosen = self.landmarks.for_strategy(strategy)
        title = options.pop("title", f"{self.names[strategy]}: {len(chosen)} landmarks")
        return landmark_figure(
            self.task, chosen, captions=self.captions[strategy], title=title, **options
        )

    def video(
        self,
        strategy: int,
        fps: float = 4.0,
        freeze_seconds: float = 10.0,
        frame_stride: int = 1,
    ) -> StrategyVideo:
        """The rollout video and landmark video of one strategy's representative trajectory."""
        rep = self.dataset.trajectories[int(self.clusters.representatives[strategy])]
        return strategy_video(
            self.task,
            rep,
            self.landmarks.for_strategy(strategy),
            captions=self.captions[strategy],
            fps=fps,
            freeze_seconds=freeze_seconds,
            frame_stride=frame_stride,
            title=self.names[strategy],
        )

    def save(
        self,
        directory: str | Path,
        name: str | None = None,
        videos: bool = True,
        fps: float = 4.0,
        freeze_seconds: float = 10.0,
        frame_stride: int = 1,
        video_format: str = "mp4",
        figure_formats: Iterable[str] = ("png",),
    ) -> dict[str, list[Path]]:
        """Write the landmark figure, video and landmark video of every strategy, and the tables.

        The layout is that of :class:`~stratexplain.outputs.Outputs` with run name ``name``
        (default: the task's name): ``figures/<name>__landmarks_strategy<i>.png``,
        ``media/<name>__video_strategy<i>.mp4``, ``media/<name>__landmark_video_strategy<i>.mp4``,
        ``tables/<name>__landmarks.csv``, ``__texts.csv``, ``__clusters.csv`` (and
        ``__critical_states.csv`` when there are critical states), plus
        ``<name>__summary.json``. Every file is written atomically.

        Returns
        -------
        dict
            The written paths by kind (``figures``, ``media``, ``tables``).
        """
        check_number("fps", fps, low=0, low_open=True)
        check_number("freeze_seconds", freeze_seconds, low=0)
        check_int("frame_stride", frame_stride, low=1)
        check_choice("video_format", video_format, VIDEO_FORMATS)
        out = Outputs(directory, name or str(getattr(self.task, "name", "task")))
        written: dict[str, list[Path]] = {"figures": [], "media": [], "tables": []}
        for s in range(self.clusters.k):
            fig = self.figure(s)
            written["figures"].append(
                out.figure(fig, f"landmarks_strategy{s + 1}", formats=tuple(figure_formats))
            )
            plt.close(fig)
            if videos:
                video = self.video(
                    s, fps=fps, freeze_seconds=freeze_seconds, frame_stride=frame_stride
                )
                for label, frames in (
                    ("video", video.frames),
                    ("landmark_video", video.landmark_frames),
                ):
                    path = out.media_path(f"{label}_strategy{s + 1}", f".{video_format}")
                    written["media"].append(write_video(frames, path, fps=fps))
        written["tables"].append(out.table(self.landmark_table(), "landmarks"))
        written["tables"].append(out.table(self.texts, "texts"))
        written["tables"].append(out.table(self.clusters.silhouette, "clusters"))
        if self.critical is not None:
            written["tables"].append(out.table(self.critical.summary(), "critical_states"))
        summary = {
            "task": str(getattr(self.task, "name", "task")),
            "n_trajectories": len(self.dataset),
            "k": self.clusters.k,
            "strategy_names": self.names,
            "landmarks_per_strategy": [
                len(self.landmarks.for_strategy(s)) for s in range(self.clusters.k)
            ],
            "first_landmark_kind": [
                lms[0].kind if (lms := self.landmarks.for_strategy(s)) else None
                for s in range(self.clusters.k)
            ],
            "texts": {str(ex.strategy): list(ex.texts) for ex in self.explanations},
        }
        atomic_write_text(
            Path(directory) / f"{out.run_name}__summary.json",
            json.dumps(summary, indent=2, sort_keys=True) + "\n",
        )
        return written


MAX_SEED = 2**32 - 1
"""The largest seed: the random generators behind k-means take seeds in [0, 2**32 - 1]."""
MAX_LATENT = 1e100
"""The largest latent magnitude: squared distances between larger ones overflow float64."""


def _check_latents(dataset: TrajectoryDataset) -> None:
    latents = np.asarray(dataset.latents, dtype=float)
    if not np.all(np.isfinite(latents)):
        raise ValueError("dataset.latents: got NaN or infinite values; expected finite numbers")
    largest = float(np.max(np.abs(latents))) if latents.size else 0.0
    if largest > MAX_LATENT:
        raise ValueError(
            f"dataset.latents: got values up to {largest:.3g}; expected magnitudes of at most "
            f"{MAX_LATENT:.0e} (their squared distances overflow): rescale the latents"
        )


def _check_discretize(task: Any, dataset: TrajectoryDataset) -> None:
    """Every trajectory's discretised states are finite (landmarks cluster them)."""
    discretize = as_discretization(task)
    for j, trajectory in enumerate(dataset.trajectories):
        features = np.asarray(discretize(trajectory), dtype=float)
        bad = ~np.isfinite(features)
        if bad.any():
            step = int(np.argwhere(bad)[0][0]) if features.ndim else 0
            raise ValueError(
                f"task.discretize: returned NaN or infinite features for trajectory {j} (step "
                f"{step}); expected finite numbers for every state"
            )


def landmarks_key(task: Any, dataset: TrajectoryDataset, options: dict[str, Any]) -> dict[str, Any]:
    """What identifies the clusters and landmarks :func:`explain_strategies` finds: the task,
    the dataset's content, the options of the stages and the code (an :class:`ArtifactCache` key).
    """
    from stratexplain.artifacts import code_digest, dataset_fingerprint

    return {
        "task": str(getattr(task, "name", type(task).__name__)),
        "task_repr": repr(task),
        "dataset": dataset_fingerprint(dataset),
        "options": options,
        "code": code_digest(task),
    }


def _cached(artifacts: Any) -> Any:
    from stratexplain.artifacts import ArtifactCache

    if not isinstance(artifacts, ArtifactCache):
        raise TypeError(
            f"artifacts: got {type(artifacts).__name__}; expected a "
            "stratexplain.artifacts.ArtifactCache or None"
        )
    return artifacts


def explain_strategies(
    task: Any,
    dataset: TrajectoryDataset,
    k: int | None = None,
    seed: int = 0,
    *,
    k_range: Iterable[int] | None = None,
    min_cluster_size: int = 2,
    min_cluster_fraction: float = 0.05,
    standardize: bool = False,
    pca: int | float | None = None,
    n_state_clusters: int | None = None,
    min_coverage: float = 0.95,
    critical_threshold: float = DEFAULT_THRESHOLD,
    smoothing: float = DEFAULT_SMOOTHING,
    critical_permutations: int | None = None,
    backend: str | Backend = "template",
    start_state: Any | None = None,
    artifacts: Any | None = None,
    progress: bool = False,
    **backend_options: Any,
) -> StrategyExplanations:
    """Cluster a task's strategies, find their landmarks and put them into words (Sec. IV).

    Parameters
    ----------
    task : Task
        The task (see :class:`~stratexplain.tasks.base.Task`); a task without
        ``game_description``/``describe_state`` gets landmarks without text.
    dataset : TrajectoryDataset
        The task's trajectories and their latent strategy vectors.
    k : int, optional
        Number of strategy clusters; None chooses it by silhouette analysis.
    seed : int
        Seed of every random choice (k-means, state clusters).
    k_range, min_cluster_size, min_cluster_fraction, standardize, pca
        See :func:`~stratexplain.clustering.cluster_strategies`; ``min_cluster_size``
        defaults to 2, the fewest trajectories a strategy needs for landmarks.
    n_state_clusters, min_coverage, critical_threshold, smoothing, critical_permutations
        See :func:`~stratexplain.pipeline.task_landmarks`; a state is critical when its
        criticality is above ``critical_threshold`` and survives the permutation test of
        :func:`~stratexplain.critical.find_critical_states`.
    backend : str or Backend
        Who writes the text: ``"template"`` (the task's ``narrate``, offline) or ``"openai"``.
    start_state : state vector, optional
        A state put before each strategy's first landmark in the text (e.g. the start state).
    artifacts : ArtifactCache, optional
        Keep the strategy clusters and landmarks (the slow part: the critical states' permutation
        test) in this cache, keyed by :func:`landmarks_key`: another run on the same data and
        options reads them instead of computing them again (``artifacts.status["landmarks"]``).
    progress : bool
        Show a progress bar over the critical states' permutations (the slowest stage).
    **backend_options
        Options of the backend (``model``, ``base_url``, ``cache``, ...).

    Returns
    -------
    StrategyExplanations

    Raises
    ------
    TypeError
        When ``task`` is None.
    ValueError
        On a dataset that is not a ``TrajectoryDataset``, a seed outside [0, 2**32 - 1], latents
        that are not finite or above :data:`MAX_LATENT` in magnitude, a ``task.discretize`` that
        returns NaN or infinite features, and on bad options of the stages.
    """
    if task is None:
        raise TypeError(
            "task: got None; expected a task (e.g. stratexplain.tasks.get_task('maze')), an "
            "object with the interface of stratexplain.tasks.base.Task"
        )
    if not isinstance(dataset, TrajectoryDataset):
        raise ValueError(
            f"dataset: got {type(dataset).__name__}; expected a TrajectoryDataset "
            "(e.g. task.dataset(n, seed))"
        )
    seed = check_int("seed", seed, low=0, high=MAX_SEED)
    _check_latents(dataset)
    _check_discretize(task, dataset)
    cluster_options = {
        "k": k,
        "k_range": default_k_range(len(dataset)) if k_range is None else list(k_range),
        "seed": seed,
        "standardize": standardize,
        "pca": pca,
        "min_cluster_size": min_cluster_size,
        "min_cluster_fraction": min_cluster_fraction,
    }
    landmark_options = {
        "n_state_clusters": n_state_clusters,
        "min_coverage": min_coverage,
        "critical_threshold": critical_threshold,
        "smoothing": smoothing,
        "seed": seed,
        "critical_permutations": critical_permutations,
    }

    def strategies_and_landmarks() -> tuple[StrategyClusters, Any]:
        clusters = cluster_strategies(dataset, **cluster_options)
        return clusters, task_landmarks(
            task, dataset, clusters, progress=progress, **landmark_options
        )

    if artifacts is None:
        clusters, found = strategies_and_landmarks()
    else:
        clusters, found = _cached(artifacts).value(
            "landmarks",
            landmarks_key(task, dataset, {**cluster_options, **landmark_options}),
            strategies_and_landmarks,
        )
    names = strategy_names(task, dataset, clusters)
    engine = make_backend(backend, **backend_options)
    speaks = has_words(task) and (
        engine.name != "template" or callable(getattr(task, "narrate", None))
    )
    explanations = (
        explain(found.landmarks, task, backend=engine, start=start_state) if speaks else []
    )
    captions = landmark_captions(found.landmarks, task, backend=engine)
    return StrategyExplanations(
        task=task,
        dataset=dataset,
        clusters=clusters,
        landmarks=found.landmarks,
        found=found.found,
        critical=found.critical,
        names=names,
        explanations=explanations,
        captions=captions,
        n_state_clusters=found.n_state_clusters,
    )
