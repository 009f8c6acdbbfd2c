"""Collaborative tasks, each implementing the :class:`~stratexplain.tasks.base.Task` interface.

Four ship with the package: ``"maze"`` (the collaborative maze), ``"socialnav"`` (3-agent social
navigation), ``"overcooked"`` (the Overcooked-AI human-human trials, one kitchen per task) and
``"synthetic"`` (a minimal worked example). :func:`get_task` makes one by name, so
notebooks can take the task as a parameter.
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
