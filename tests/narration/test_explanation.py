"""Explanations per strategy: texts, prompts, backend and model, the table, the figure."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.landmarks import find_landmarks
from stratexplain.narration import (
    Explanation,
    explain,
    explain_states,
    explanations_frame,
    game_description_prompt,
    landmark_prompt,
    plot_explanation,
    word_count,
)
from stratexplain.narration.explanation import FRAME_COLUMNS
from stratexplain.tasks import maze, socialnav

MAZE = maze.TASK

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def found():
    ds = maze.TASK.dataset(16, seed=3)
    clusters = cluster_strategies(ds, k=4, seed=0)
    return find_landmarks(
        ds, clusters, discretize=maze.TASK.discretize, n_state_clusters=6, min_coverage=0.9
    )


def test_one_explanation_per_strategy_with_a_text_per_landmark_pair(found):
    explanations = explain(found, MAZE)
    assert [ex.strategy for ex in explanations] == found.strategies
    for ex in explanations:
        landmarks = found.for_strategy(ex.strategy)
        assert ex.landmarks == tuple(landmarks)
        assert len(ex.texts) == len(ex.prompts) == len(landmarks) - 1
        assert ex.orders == [lm.order for lm in landmarks]
        assert ex.game_description == game_description_prompt(MAZE)
        assert (ex.backend, ex.model, ex.task) == ("template", None, "maze")
        for k, prompt in enumerate(ex.prompts):
            assert prompt == landmark_prompt(MAZE, landmarks[k].state, landmarks[k + 1].state)
        assert all(0 < n < 15 for n in ex.word_counts)


def test_to_frame_has_a_row_per_pair(found):
    ex = explain(found, MAZE)[0]
    frame = ex.to_frame()
    assert list(frame.columns) == FRAME_COLUMNS
    assert len(frame) == len(ex.texts)
    assert frame["pair"].tolist() == list(range(1, len(ex.texts) + 1))
    assert frame["text"].tolist() == list(ex.texts)
    assert frame["n_words"].tolist() == [word_count(t) for t in ex.texts]
    assert frame["from_state"].iloc[0] == str([int(v) for v in ex.states[0]])
    assert set(frame["backend"]) == {"template"} and set(frame["model"]) == {""}
    everything = explanations_frame(explain(found, MAZE))
    assert len(everything) == sum(len(e.texts) for e in explain(found, MAZE))
    assert list(explanations_frame([]).columns) == FRAME_COLUMNS


def test_a_start_state_goes_before_the_first_landmark(found):
    start = maze.state_to_vector(maze.initial_state())
    plain = {ex.strategy: ex for ex in explain(found, MAZE)}
    for ex in explain(found, MAZE, start=start):
        first = found.for_strategy(ex.strategy)[0]
        if np.array_equal(first.state, start):
            assert ex.states == plain[ex.strategy].states
        else:
            assert (
                np.array_equal(ex.states[0], start)
                and ex.landmarks[0] is None
                and ex.orders[0] == 0
            )


def test_a_mapping_of_landmarks_and_bad_inputs(found):
    chosen = {s: found.for_strategy(s) for s in found.strategies[:2]}
    assert [ex.strategy for ex in explain(chosen, MAZE)] == found.strategies[:2]
    with pytest.raises(ValueError, match="landmarks: got list"):
        explain([1, 2], MAZE)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="states: got 1 state"):
        explain_states([[2, 3, 0, 7, 5, 0]], MAZE)
    with pytest.raises(ValueError, match="backend: got 'llm'"):
        explain(found, MAZE, backend="llm")


def test_str_lists_the_texts():
    ex = explain_states(
        [[2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1], [1, 4, 0, 2, 8, 1]], MAZE, strategy=1
    )
    assert isinstance(ex, Explanation)
    lines = str(ex).splitlines()
    assert lines[0] == "Strategy 1 (template):"
    assert (
        lines[1]
        == "  1 -> 2: H moves up to upper button; R moves up and right, collecting upper jewel."
    )
    assert lines[2].startswith("  2 -> 3: H stays on upper button; R moves up")


def test_socialnav_explanation_from_hand_made_states():
    task = socialnav.SocialNavigation()
    e, s, n = 0.0, -math.pi / 2, math.pi / 2
    states = [
        np.array([-3, 0, 0.05, e, -0.1, 3, 0.1, s, 0.1, -3, 0.1, n]),
        np.array([-1.5, 0, 0.6, e, -0.1, 1.5, 0.6, s, 0.1, -1.5, 0.6, n]),
        np.array([0.8, 0.4, 0.6, e, -0.4, 0.5, 0.2, s, 0.3, -0.9, 0.3, n]),
    ]
    ex = explain_states(states, task)
    assert ex.task == "socialnav" and len(ex.texts) == 2
    assert ex.texts[1] == "Agent 1 goes first, swerving left; agents 2 and 3 slow down and yield."
    assert ex.prompts[0].startswith(
        "State B is the following. In State B, Agent 1 is at (-3.0, 0.0)"
    )
    assert ex.to_frame()["from_state"].iloc[0].startswith("[-3.")


def test_the_figure_has_a_panel_per_landmark_and_the_texts(found):
    ex = explain(found, MAZE)[0]
    fig = plot_explanation(ex, maze.TASK.draw_state)
    try:
        assert len(fig.axes) == 2 * len(ex.states)  # the states, and their captions below
        captions = [t.get_text().replace("\n", " ") for ax in fig.axes for t in ax.texts]
        for text in ex.texts:
            assert text in captions
    finally:
        matplotlib.pyplot.close(fig)


def test_the_figure_wraps_into_rows_of_at_most_max_columns():
    states = [np.array([2, 3, 0, 7, 5, 0]), np.array([1, 4, 0, 3, 8, 1])] * 3
    ex = explain_states(states, MAZE)
    fig = plot_explanation(ex, maze.TASK.draw_state, max_columns=4)
    try:
        panels = [ax for ax in fig.axes if ax.get_title()]
        assert len(panels) == 6
        columns = {round(ax.get_position().x0, 3) for ax in panels}
        rows = {round(ax.get_position().y0, 3) for ax in panels}
        assert len(columns) == 4 and len(rows) == 2
        assert fig.get_size_inches()[0] == pytest.approx(4 * 2.4)
    finally:
        matplotlib.pyplot.close(fig)
    with pytest.raises(ValueError, match="max_columns"):
        plot_explanation(ex, maze.TASK.draw_state, max_columns=0)
