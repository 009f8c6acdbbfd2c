"""A task written outside the package goes through check_task and explain_strategies.

``Relay`` is a tiny two-agent task with three strategies, defined here and nowhere in
``stratexplain/``: on a 5 x 5 grid, a courier C and a helper K each walk to a meeting cell (the
top, the middle or the bottom row: the strategy), then C walks on to the goal on the right.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from matplotlib.axes import Axes

from stratexplain import TrajectoryDataset
from stratexplain.data import resampled_latents
from stratexplain.explain import StrategyExplanations, explain_strategies
from stratexplain.narration import word_count
from stratexplain.tasks import TASKS, get_task
from stratexplain.testing import check_task

matplotlib.use("Agg")

MEETING_ROWS = (0, 2, 4)
MOVES = ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1))


def _walk(start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]]:
    """Row first, then column, one cell a step."""
    path, (r, c) = [start], start
    while (r, c) != goal:
        if r != goal[0]:
            r += 1 if goal[0] > r else -1
        else:
            c += 1 if goal[1] > c else -1
        path.append((r, c))
    return path


@dataclass(frozen=True)
class Relay:
    name: str = "relay"
    agents: tuple[str, ...] = ("C", "K")
    n_landmark_clusters: int = 4

    def dataset(self, n: int, seed: int = 0, **options) -> TrajectoryDataset:
        rng = np.random.default_rng(seed)
        trajectories, labels = [], []
        for j in range(n):
            s = j % len(MEETING_ROWS)
            meet = (MEETING_ROWS[s], 2)
            wait = int(rng.integers(0, 3))
            c_path = _walk((2, 0), (meet[0], 1)) + [(meet[0], 1)] * wait
            c_path += _walk((meet[0], 1), (2, 4))[1:]
            k_path = _walk((2, 4), meet)
            k_path += [meet] * (len(c_path) - len(k_path))
            trajectories.append(
                np.array([[*a, *b] for a, b in zip(c_path, k_path, strict=True)], float)
            )
            labels.append(s)
        latents = resampled_latents(trajectories, n_points=8)
        latents = latents + rng.normal(0.0, 0.3, latents.shape)  # people are never exact
        return TrajectoryDataset(
            trajectories=trajectories,
            latents=latents,
            agents=self.agents,
            state_columns=("C.row", "C.col", "K.row", "K.col"),
            labels=np.array(labels),
        )

    def discretize(self, states):
        return np.asarray(states, dtype=float).reshape(-1, 4).astype(int)

    def draw_state(self, state, ax: Axes, **options) -> Axes:
        s = np.asarray(state, dtype=float)
        ax.plot(s[1], s[0], "o", color="tab:blue", label="C")
        ax.plot(s[3], s[2], "s", color="tab:orange", label="K")
        ax.set_xlim(-0.5, 4.5)
        ax.set_ylim(4.5, -0.5)
        return ax

    def draw_trajectory(self, trajectory, ax: Axes, **options) -> Axes:
        t = np.asarray(trajectory, dtype=float)
        ax.plot(t[:, 1], t[:, 0], "-", color="tab:blue")
        ax.plot(t[:, 3], t[:, 2], "-", color="tab:orange")
        return ax

    def game_description(self) -> str:
        return "A courier C and a helper K meet on a 5 by 5 grid; then C carries on to the right."

    def describe_state(self, state) -> str:
        r, c, kr, kc = (int(v) for v in state)
        return f"C is at row {r}, column {c}. K is at row {kr}, column {kc}."

    def narrate(self, state_b, state_c) -> str:
        b, c = np.asarray(state_b, int), np.asarray(state_c, int)
        parts = []
        for name, (i, j) in (("C", (0, 1)), ("K", (2, 3))):
            d = c[[i, j]] - b[[i, j]]
            words = [
                w
                for w, on in (
                    ("up", d[0] < 0),
                    ("down", d[0] > 0),
                    ("left", d[1] < 0),
                    ("right", d[1] > 0),
                )
                if on
            ]
            parts.append(f"{name} moves {' and '.join(words)}" if words else f"{name} waits")
        return "; ".join(parts) + "."

    def strategy_names(self, dataset, clusters):
        rows = {0: "meet at the top", 2: "meet in the middle", 4: "meet at the bottom"}
        return [
            rows.get(int(dataset.trajectories[int(i)][-1][2]), "other")
            for i in clusters.representatives
        ]

    # What the pipeline needs to estimate each strategy's policy from its games: the joint move
    # of every step and the possible joint moves.
    action_space = tuple((*a, *b) for a in MOVES for b in MOVES)

    def policy_actions(self, trajectory):
        return np.diff(np.asarray(trajectory, dtype=float), axis=0)


def test_relay_passes_the_conformance_check():
    check_task(Relay(), n=12, seed=0)


def test_explain_strategies_on_a_task_of_our_own(tmp_path):
    task = Relay()
    result = explain_strategies(task, task.dataset(30, seed=0), seed=0)
    assert isinstance(result, StrategyExplanations)
    assert result.clusters.k == 3
    assert sorted(result.names) == ["meet at the bottom", "meet at the top", "meet in the middle"]
    # Every strategy gets landmarks and a text per landmark pair, each under 15 words.
    texts = result.texts
    assert list(texts.columns) == ["strategy", "order", "text"]
    assert set(texts["strategy"]) == {0, 1, 2}
    assert all(word_count(t) < 15 for t in texts["text"])
    for s in range(3):
        n = len(result.landmarks.for_strategy(s))
        assert n >= 2
        assert len(texts[texts["strategy"] == s]) == n - 1
        # The helper's last landmark is its meeting cell, which names the strategy.
        last = result.landmarks.for_strategy(s)[-1].state
        assert result.names[s].endswith({0: "top", 2: "middle", 4: "bottom"}[int(last[2])])
    # The strategies part where C and K first walk toward different meeting rows.
    assert result.critical is not None and result.critical.policies.source == "categorical"
    for s in range(3):
        first = result.landmarks.for_strategy(s)[0]
        assert first.kind == "critical" and first.coverage == 1.0
        assert first.state.tolist() == [2.0, 0.0, 2.0, 4.0]  # the start, both games' first state
    written = result.save(tmp_path, fps=2, freeze_seconds=1.0)
    assert len(written["figures"]) == 3
    assert len(written["media"]) == 6
    for path in [*written["figures"], *written["media"], *written["tables"]]:
        assert path.is_file() and path.stat().st_size > 0
    assert (tmp_path / "relay__summary.json").is_file()


def test_landmark_video_freezes_on_every_landmark():
    task = Relay()
    result = explain_strategies(task, task.dataset(30, seed=0), seed=0)
    video = result.video(0, fps=2, freeze_seconds=1.5)
    hold = 3  # 1.5 s at 2 fps
    n_landmarks = len(result.landmarks.for_strategy(0))
    assert len(video.landmark_frames) == len(video.frames) + hold * n_landmarks
    assert len(video.landmark_steps) == n_landmarks
    assert np.all(np.diff(video.landmark_steps) >= 0)


# -- the check names the method that breaks the interface ------------------------------------


@dataclass(frozen=True)
class _LongWinded(Relay):
    def narrate(self, state_b, state_c) -> str:
        return " ".join(["word"] * 15)


@dataclass(frozen=True)
class _Restless(Relay):
    def dataset(self, n, seed=0, **options):
        return super().dataset(n, seed=int(np.random.default_rng().integers(1000)))


@dataclass(frozen=True)
class _BadShapes(Relay):
    def discretize(self, states):
        return np.asarray(states)[:-1]


@dataclass(frozen=True)
class _BrokenDrawing(Relay):
    def draw_trajectory(self, trajectory, ax, **options):
        raise RuntimeError("no pen")


@dataclass(frozen=True)
class _Mute(Relay):
    def describe_state(self, state):
        return ""


@dataclass(frozen=True)
class _NoAgents(Relay):
    agents: tuple[str, ...] = ()


@pytest.mark.parametrize(
    "task, method",
    [
        (_LongWinded(), "narrate"),
        (_Restless(), "dataset"),
        (_BadShapes(), "discretize"),
        (_BrokenDrawing(), "draw_trajectory"),
        (_Mute(), "describe_state"),
        (_NoAgents(), "agents"),
    ],
)
def test_check_task_names_the_first_broken_method(task, method):
    with pytest.raises(AssertionError, match=rf"^relay\.{method}:"):
        check_task(task)


def test_check_task_rejects_bad_arguments():
    with pytest.raises(ValueError, match="n: got 2; expected an integer >= 4"):
        check_task(Relay(), n=2)


# -- the method's modules never import a task ----------------------------------------------


PACKAGE = Path(__file__).resolve().parents[1] / "stratexplain"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


# Command-line entry points pick a task by name, as a notebook does: the study app's.
ENTRY_POINTS = {"study/app/cli.py"}


def test_no_module_outside_tasks_imports_a_task():
    offenders = {}
    for path in PACKAGE.rglob("*.py"):
        if "tasks" in path.relative_to(PACKAGE).parts:
            continue
        if path.relative_to(PACKAGE).as_posix() in ENTRY_POINTS:
            continue
        bad = sorted(
            name
            for name in _imports(path)
            if name.startswith("stratexplain.tasks")
            and name not in ("stratexplain.tasks.base",)
            and not name.startswith("stratexplain.tasks.base.")
        )
        if bad:
            offenders[str(path.relative_to(PACKAGE))] = bad
    assert offenders == {}


@pytest.mark.parametrize("name", sorted(TASKS))
def test_every_registered_task_passes_the_conformance_check(name):
    check_task(get_task(name), n=12, seed=0)
