"""Inputs to the method that once surfaced as another library's message, or ran silently."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from stratexplain.data import TrajectoryDataset
from stratexplain.explain import explain_strategies
from stratexplain.tasks import get_task


@pytest.fixture(scope="module")
def toy():
    task = get_task("synthetic", n_strategies=3)
    return task, task.dataset(30, seed=0)


def test_no_task_is_a_type_error_naming_task(toy):
    _, dataset = toy
    with pytest.raises(TypeError, match=r"^task: got None; expected a task"):
        explain_strategies(None, dataset)


@pytest.mark.parametrize("seed", [2**40, 2**32, -1])
def test_a_seed_out_of_range_is_ours_not_scikit_learns(toy, seed):
    task, dataset = toy
    with pytest.raises(
        ValueError, match=rf"^seed: got {seed}; expected an integer in \[0, 4294967295\]"
    ):
        explain_strategies(task, dataset, seed=seed)


def test_huge_latents_are_refused_before_clustering(toy):
    task, dataset = toy
    huge = dataclasses.replace(dataset, latents=np.asarray(dataset.latents) * 1e200)
    with pytest.raises(
        ValueError, match=r"^dataset.latents: got values up to .*e\+2\d\d; expected"
    ):
        explain_strategies(task, huge)


class NaNDiscretize:
    """A task whose discretisation returns NaN for every state."""

    def __init__(self, task):
        self._task = task

    def __getattr__(self, name):
        return getattr(self._task, name)

    def discretize(self, states):
        return np.full((len(states), 2), np.nan)


def test_a_discretize_returning_nan_is_named(toy):
    task, dataset = toy
    with pytest.raises(
        ValueError, match=r"^task.discretize: returned NaN or infinite features for trajectory 0"
    ):
        explain_strategies(NaNDiscretize(task), dataset)


def test_a_semicolon_csv_shows_the_header_it_read(toy, tmp_path):
    _, dataset = toy
    path = tmp_path / "semicolons.csv"
    dataset.to_long_frame().to_csv(path, sep=";", index=False)
    with pytest.raises(ValueError) as info:
        TrajectoryDataset.from_long_csv(path)
    message = str(info.value)
    assert "a table without ['trajectory', 't', 'agent']" in message
    assert "its header: ['trajectory;t;agent" in message
    assert "this header is separated by ';'; write the file with ','" in message
