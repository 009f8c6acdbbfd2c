"""stratexplain: multi-agent strategy explanations for human-robot collaboration.

The pipeline of the paper, one module per stage: :mod:`~stratexplain.data` (trajectory datasets),
:mod:`~stratexplain.clustering` (strategy clusters), then landmarks, explanations, the robot partner
and the user-study analysis. :func:`explain_strategies` runs the stages on a task in one call and
:func:`check_task` checks a task of one's own against the interface (``docs/own-task.md``).

Paper: Sec. IV (the method), VI-VIII (the tasks, the robot, the study).
Guide: docs/own-task.md.
"""

from typing import Any

from stratexplain.clustering import StrategyClusters, cluster_strategies, embed_tsne
from stratexplain.data import TrajectoryDataset, load_dataset, synthetic_dataset
from stratexplain.outputs import Outputs, read_metrics

__all__ = [
    "Outputs",
    "StrategyClusters",
    "TrajectoryDataset",
    "check_task",
    "cluster_strategies",
    "embed_tsne",
    "explain_strategies",
    "load_dataset",
    "read_metrics",
    "synthetic_dataset",
]

__version__ = "0.1.0"

_LAZY = {"explain_strategies": "stratexplain.explain", "check_task": "stratexplain.testing"}
"""Exports imported on first use: they bring in matplotlib's pyplot, which ``import stratexplain``
alone should not."""


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'stratexplain' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
