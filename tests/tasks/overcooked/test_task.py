"""The overcooked task through the task interface: check_task per layout, data, words, drawing."""

from __future__ import annotations

import time

import matplotlib
import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.narration import word_count
from stratexplain.narration.narrator import MAX_WORDS
from stratexplain.tasks import get_task
from stratexplain.tasks.overcooked import (
    JOINT_ACTIONS,
    LAYOUTS,
    OvercookedTask,
    division_of_labour,
    latent_columns,
    role_crosstab,
)
from stratexplain.testing import check_task

matplotlib.use("Agg")


@pytest.mark.parametrize("layout", LAYOUTS)
def test_check_task_passes_on_every_layout(layout):
    task = get_task("overcooked", layout=layout)
    assert isinstance(task, OvercookedTask) and task.layout == layout
    check_task(task, n=8)


@pytest.fixture(scope="module")
def room():
    task = get_task("overcooked", layout="cramped_room")
    return task, task.dataset(30, seed=1)


def test_dataset_keeps_episode_identity_and_is_seeded(room):
    task, ds = room
    assert len(ds) == 30 and ds.latents.shape == (30, len(latent_columns()))
    assert set(ds.extras["source"]) <= {"train", "test"}
    assert (ds.extras["end"] - ds.extras["start"] + 1 == ds.lengths).all()
    again = task.dataset(30, seed=1)
    assert all(
        np.array_equal(a, b) for a, b in zip(ds.trajectories, again.trajectories, strict=True)
    )
    other = task.dataset(30, seed=2)
    assert not np.array_equal(ds.extras["trial"], other.extras["trial"])
    # The onion shares in the latent vector are the role counts, weighted (1/sqrt(2)).
    assert np.allclose(ds.latents[:, 0] * np.sqrt(2) * 3, ds.extras["onions_in_P1"])


def test_policy_actions_are_the_recorded_joint_actions(room):
    task, ds = room
    actions = task.policy_actions(ds.trajectories[0])
    assert actions.shape == (len(ds.trajectories[0]) - 1, 2)
    rows = {tuple(a) for a in JOINT_ACTIONS.tolist()}
    assert all(tuple(a) in rows for a in actions.tolist())


def test_narration_of_every_step_fits_the_word_limit(room):
    task, ds = room
    for traj in ds.trajectories[:6]:
        for b, c in zip(traj[:-1], traj[1:], strict=True):
            text = task.narrate(b, c)
            assert 0 < word_count(text) <= MAX_WORDS, text
    first, last = ds.trajectories[0][0], ds.trajectories[0][-1]
    assert "serves" in task.narrate(ds.trajectories[0][-2], last)
    assert "first onion" in task.describe_state(first)


def test_cluster_tables_agree_with_the_labels(room):
    task, ds = room
    clusters = cluster_strategies(ds, k=2, seed=0)
    table = division_of_labour(ds, clusters.labels, clusters.k)
    assert table["soups"].tolist() == clusters.sizes.tolist()
    crosstab = role_crosstab(ds, clusters.labels)
    assert crosstab["total"].sum() == len(ds)
    assert crosstab.drop(columns="total").sum().tolist() == clusters.sizes.tolist()
    assert task.strategy_names(ds, clusters) == table["name"].tolist()


def test_drawing_is_fast_enough_for_videos(room):
    from stratexplain.media import render_frame

    task, ds = room
    render_frame(task, ds.trajectories[0][0])  # matplotlib's first-figure set-up is not timed
    start = time.perf_counter()
    frames = [render_frame(task, s) for s in ds.trajectories[0][:10]]
    assert len({f.shape for f in frames}) == 1
    assert (time.perf_counter() - start) / 10 < 0.5  # seconds a frame, with room for a busy machine


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="layout: got 'kitchen'"):
        OvercookedTask("kitchen")
    with pytest.raises(ValueError, match="pot_weight"):
        OvercookedTask("cramped_room", pot_weight=-1.0)
