"""The study's protocol (paper Sec. VIII): the condition schedule and each participant's screens.

Conditions are assigned from a balanced, seeded schedule: blocks of the four conditions, each
block in its own random order, so after every ``4 m`` participants each condition has ``m``.

A participant's plan is the list of screens it goes through, per task (maze first):

- part 1: the explanation of one strategy (drawn at random), a game with the robot starting on
  that strategy, the fluency questionnaire;
- part 2: the remaining strategies in a random order, each with its explanation, a game and the
  questionnaire;
- part 3: a game with a robot holding to a strategy drawn at random and not announced, and the
  questionnaire.

The plan starts with the consent screen and ends with ``done``. In the ``no_explanation``
condition the explanation screens say only that a game comes next.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from stratexplain._validation import check_int
from stratexplain.study.schema import CONDITIONS, TASKS

__all__ = [
    "SCREENS",
    "condition_at",
    "condition_schedule",
    "participant_plan",
    "participant_seed",
    "task_module",
]

SCREENS: tuple[str, ...] = ("consent", "explanation", "game", "questionnaire", "done")
"""The kinds of screen a plan is made of."""


def _check_seed(seed: Any) -> int:
    return check_int("seed", seed, low=0)


def condition_at(index: int, seed: int = 0, conditions: Sequence[str] = CONDITIONS) -> str:
    """The condition of the participant at place ``index`` (0-based) of the schedule.

    Examples
    --------
    >>> sorted(condition_at(i, seed=3) for i in range(4)) == sorted(CONDITIONS)
    True
    """
    index = check_int("index", index, low=0)
    seed = _check_seed(seed)
    n = len(conditions)
    block, place = divmod(index, n)
    order = np.random.default_rng([seed, block]).permutation(n)
    return str(conditions[int(order[place])])


def condition_schedule(n: int, seed: int = 0, conditions: Sequence[str] = CONDITIONS) -> list[str]:
    """The conditions of the first ``n`` participants: balanced blocks in seeded random orders.

    Examples
    --------
    >>> schedule = condition_schedule(8, seed=0)
    >>> {c: schedule.count(c) for c in sorted(set(schedule))}
    {'landmark_images': 2, 'landmark_videos': 2, 'no_explanation': 2, 'videos': 2}
    """
    n = check_int("n", n, low=0)
    return [condition_at(i, seed, conditions) for i in range(n)]


def participant_seed(index: int, seed: int = 0) -> int:
    """The seed of everything drawn for the participant at place ``index`` of the schedule."""
    seq = np.random.SeedSequence([_check_seed(seed), check_int("index", index, low=0)])
    return int(seq.generate_state(1, dtype=np.uint32)[0])


def participant_plan(
    k: int | dict[str, int], condition: str, seed: int, tasks: Sequence[str] = ("maze",)
) -> list[dict[str, Any]]:
    """The screens of one participant.

    Parameters
    ----------
    k : int or dict of str to int
        The number of strategy clusters (per task when a dict).
    condition : str
        One of :data:`~stratexplain.study.schema.CONDITIONS`.
    seed : int
        The participant's seed (:func:`participant_seed`).
    tasks : sequence of str
        The tasks played, in order.

    Returns
    -------
    list of dict
        Each screen has ``kind`` (one of :data:`SCREENS`); explanation screens have ``task``,
        ``part`` and ``cluster``; game screens ``task``, ``part``, ``explained`` (-1 in part 3),
        ``robot_cluster``, ``robot_fixed`` and ``seed``; questionnaires ``task``, ``part`` and
        ``game`` (the position of the game they ask about).

    Examples
    --------
    >>> plan = participant_plan(4, "videos", seed=1)
    >>> [s["kind"] for s in plan][:5], len(plan)
    (['consent', 'explanation', 'game', 'questionnaire', 'explanation'], 17)
    >>> sorted(s["cluster"] for s in plan if s["kind"] == "explanation")
    [-1, 0, 1, 2, 3]
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition: got {condition!r}; expected one of {list(CONDITIONS)}")
    seed = _check_seed(seed)
    rng = np.random.default_rng(seed)
    plan: list[dict[str, Any]] = [{"kind": "consent"}]
    for task in tasks:
        if task not in TASKS:
            raise ValueError(f"tasks: got {task!r}; expected tasks among {list(TASKS)}")
        n = k[task] if isinstance(k, dict) else k
        n = check_int("k", n, low=1, what="a number of strategy clusters")
        order = [int(c) for c in rng.permutation(n)]
        for i, cluster in enumerate(order):
            part = 1 if i == 0 else 2
            plan.append({"kind": "explanation", "task": task, "part": part, "cluster": cluster})
            plan.append({
                "kind": "game", "task": task, "part": part, "explained": cluster,
                "robot_cluster": cluster, "robot_fixed": False,
                "seed": int(rng.integers(2**31 - 1)),
            })  # fmt: skip
            plan.append(
                {"kind": "questionnaire", "task": task, "part": part, "game": len(plan) - 1}
            )
        plan.append({"kind": "explanation", "task": task, "part": 3, "cluster": -1})
        plan.append({
            "kind": "game", "task": task, "part": 3, "explained": -1,
            "robot_cluster": int(rng.integers(n)), "robot_fixed": True,
            "seed": int(rng.integers(2**31 - 1)),
        })  # fmt: skip
        plan.append({"kind": "questionnaire", "task": task, "part": 3, "game": len(plan) - 1})
    plan.append({"kind": "done"})
    return plan


def task_module(task: str) -> Any:
    """The task's study module, ``stratexplain.tasks.<task>.study``: its board, games, players.

    The study app finds a task's games by the task's name, so it imports no task itself.
    """
    if not isinstance(task, str) or not task.isidentifier():
        raise ValueError(f"task: got {task!r}; expected a task name such as 'maze'")
    try:
        return importlib.import_module(f"stratexplain.tasks.{task}.study")
    except ModuleNotFoundError:
        raise ValueError(
            f"task: got {task!r}; expected a task with a study module (stratexplain.tasks.<task>.study)"
        ) from None
