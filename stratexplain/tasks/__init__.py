"""Collaborative tasks, each a module that implements the :class:`~stratexplain.tasks.base.Task` interface.

Two ship with the package: :mod:`~stratexplain.tasks.maze` (the collaborative maze) and
:mod:`~stratexplain.tasks.socialnav` (3-agent social navigation).
"""

from stratexplain.tasks.base import Task

__all__ = ["Task"]
