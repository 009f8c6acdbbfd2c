"""The explanations the study shows, made once by the package's pipeline and cached on disk.

:func:`prepare_explanations` runs :func:`~stratexplain.explain.explain_strategies` on the task's
demonstrations and writes, with :meth:`~stratexplain.explain.StrategyExplanations.save`, each
strategy's landmark figure (the ``landmark_images`` condition), landmark video
(``landmark_videos``) and video of its representative rollout (``videos``), plus a
``manifest.json`` with the strategies' names, captions, texts and landmark states (what the robot
partner is given). A task whose study module offers ``strategy_data(dataset, explanations)``
(social navigation: the clusters' feedback strategies and centres) gets it written beside, in
``strategies.json``. A later call with the same settings reads the manifest instead of running the
pipeline again.

Paper: Sec. IV-D/E and VIII.
Guide: docs/study-app.md.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

from stratexplain._io import atomic_write_text
from stratexplain._validation import check_int

__all__ = ["ExplanationMedia", "prepare_explanations"]

MANIFEST = "manifest.json"
MANIFEST_VERSION = 1


@dataclass(frozen=True)
class ExplanationMedia:
    """The cached explanations of one task.

    Attributes
    ----------
    task : str
        The task's name.
    directory : Path
        Where the files are.
    k : int
        The number of strategy clusters.
    names : list of str
        Each strategy's name.
    captions : list of list of str
        Each strategy's landmark captions.
    texts : list of list of str
        Each strategy's text explanation, one text per landmark pair.
    landmarks : list of list of list of float
        Each strategy's landmark states in order (the robot's knowledge).
    kinds : list of list of str
        Each landmark's kind (``critical`` or ``landmark``).
    files : dict
        ``files[condition][strategy]``: the file shown in that condition, relative to
        ``directory``.
    settings : dict
        The settings the explanations were made with.
    """

    task: str
    directory: Path
    k: int
    names: list[str]
    captions: list[list[str]]
    texts: list[list[str]]
    landmarks: list[list[list[float]]]
    kinds: list[list[str]]
    files: dict[str, list[str]]
    settings: dict[str, Any]
    strategy_data: dict[str, Any] | None = None

    def explanation(self, condition: str, strategy: int) -> dict[str, Any]:
        """What an explanation screen shows in ``condition`` for ``strategy``."""
        if condition == "no_explanation" or strategy < 0:
            return {"condition": condition, "media": None}
        media = self.files[condition][strategy]
        return {
            "condition": condition,
            "name": self.names[strategy],
            "media": media,
            "media_kind": "image" if media.endswith(".png") else "video",
            "captions": self.captions[strategy],
        }


def _load(directory: Path, settings: dict[str, Any]) -> ExplanationMedia | None:
    path = directory / MANIFEST
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if data.get("version") != MANIFEST_VERSION or data.get("settings") != settings:
        return None
    if not all((directory / f).is_file() for files in data["files"].values() for f in files):
        return None
    strategies = None
    if data.get("strategies"):
        try:
            strategies = json.loads((directory / data["strategies"]).read_text())
        except (OSError, ValueError):
            return None
    return ExplanationMedia(
        task=data["task"], directory=directory, k=int(data["k"]), names=data["names"],
        captions=data["captions"], texts=data["texts"], landmarks=data["landmarks"],
        kinds=data["kinds"], files=data["files"], settings=data["settings"],
        strategy_data=strategies,
    )  # fmt: skip


def _study_module(name: str) -> Any:
    from stratexplain.study.protocol import task_module

    try:
        return task_module(name)
    except ValueError:
        return None


def prepare_explanations(
    directory: str | Path,
    task: Any,
    n_demonstrations: int = 60,
    seed: int = 0,
    fps: float = 4.0,
    freeze_seconds: float = 4.0,
    frame_stride: int = 1,
    k: int | None = None,
) -> ExplanationMedia:
    """The task's explanations, made by the pipeline once and then read from ``directory``.

    Parameters
    ----------
    directory : str or Path
        The cache folder (created when absent).
    task : Task
        The task (e.g. ``get_task("maze")``).
    n_demonstrations, seed : int
        The demonstrations the strategies are found in (``task.dataset(n, seed)``).
    fps, freeze_seconds, frame_stride
        The videos' settings (:meth:`~stratexplain.explain.StrategyExplanations.save`).
    k : int, optional
        The number of strategy clusters; None (the default) chooses it by silhouette analysis.

    Returns
    -------
    ExplanationMedia
    """
    from stratexplain.explain import explain_strategies

    n = check_int("n_demonstrations", n_demonstrations, low=8)
    seed = check_int("seed", seed, low=0)
    directory = Path(directory)
    name = str(getattr(task, "name", "task"))
    settings = {
        "task": name, "n_demonstrations": n, "seed": seed, "fps": float(fps),
        "freeze_seconds": float(freeze_seconds), "frame_stride": int(frame_stride),
    }  # fmt: skip
    if k is not None:
        settings["k"] = check_int("k", k, low=1, what="a number of strategy clusters")
    cached = _load(directory, settings)
    if cached is not None:
        return cached
    matplotlib.use("Agg")
    directory.mkdir(parents=True, exist_ok=True)
    dataset = task.dataset(n, seed=seed)
    result = explain_strategies(task, dataset, k=settings.get("k"), seed=seed)
    written = result.save(
        directory, name=name, videos=True, fps=fps, freeze_seconds=freeze_seconds,
        frame_stride=frame_stride,
    )  # fmt: skip
    k = result.clusters.k
    strategies_file = None
    module = _study_module(name)
    if module is not None and hasattr(module, "strategy_data"):
        strategies_file = "strategies.json"
        atomic_write_text(
            directory / strategies_file, json.dumps(module.strategy_data(dataset, result)) + "\n"
        )

    def rel(kind: str, label: str) -> list[str]:
        found = {p.name: p for p in written[kind]}
        suffix = ".png" if kind == "figures" else ".mp4"
        return [
            str(found[f"{name}__{label}_strategy{s + 1}{suffix}"].relative_to(directory))
            for s in range(k)
        ]

    files = {
        "landmark_images": rel("figures", "landmarks"),
        "landmark_videos": rel("media", "landmark_video"),
        "videos": rel("media", "video"),
    }
    texts = [[] for _ in range(k)]
    for ex in result.explanations:
        texts[int(ex.strategy)] = [str(t) for t in ex.texts]
    chosen = [result.landmarks.for_strategy(s) for s in range(k)]
    data = {
        "version": MANIFEST_VERSION,
        "task": name,
        "k": k,
        "names": [str(x) for x in result.names],
        "captions": [[str(c) for c in result.captions[s]] for s in range(k)],
        "texts": texts,
        "landmarks": [[[float(v) for v in lm.state] for lm in lms] for lms in chosen],
        "kinds": [[str(getattr(lm, "kind", "") or "") for lm in lms] for lms in chosen],
        "files": files,
        "settings": settings,
        "strategies": strategies_file,
    }
    atomic_write_text(directory / MANIFEST, json.dumps(data, indent=1) + "\n")
    loaded = _load(directory, settings)
    assert loaded is not None
    return loaded
