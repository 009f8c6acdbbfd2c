"""Collaborative tasks, each implementing the :class:`~stratexplain.tasks.base.Task` interface.

Paper: Sec. VI, VII.
Guide: docs/own-task.md.
"""

from __future__ import annotations

import importlib
from typing import Any

from stratexplain.tasks.base import Task

__all__ = ["TASKS", "Task", "get_task"]

# name -> (module, class); imported lazily so that, e.g., the maze does not import JAX.
TASKS: dict[str, tuple[str, str]] = {
    "maze": ("stratexplain.tasks.maze", "MazeTask"),
    "overcooked": ("stratexplain.tasks.overcooked", "OvercookedTask"),
    "socialnav": ("stratexplain.tasks.socialnav", "SocialNavigation"),
    "synthetic": ("stratexplain.tasks.synthetic", "SyntheticTask"),
}


def get_task(name: str, **options: Any) -> Task:
    """The task called ``name``, built with ``options``.

    Examples
    --------
    >>> get_task("synthetic", n_strategies=2).agents
    ('A', 'B')
    """
    if name not in TASKS:
        raise ValueError(f"task: got {name!r}; expected one of {sorted(TASKS)}")
    module, attr = TASKS[name]
    return getattr(importlib.import_module(module), attr)(**options)
