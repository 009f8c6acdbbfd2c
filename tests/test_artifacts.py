"""The artefact cache: computed once, read back, invalidated when anything that makes the data changes."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from stratexplain.artifacts import ArtifactCache, dataset_key
from stratexplain.data import TrajectoryDataset, synthetic_dataset


@dataclass(frozen=True)
class CountingTask:
    """Makes the synthetic dataset and counts how often it is asked to."""

    noise: float = 0.15
    name: str = "counting"
    agents: tuple[str, ...] = ("A", "B")
    calls: list = field(default_factory=list, compare=False, repr=False)

    def dataset(self, n: int, seed: int = 0, length: int = 20, progress: bool = False):
        self.calls.append((n, seed, length, progress))
        return synthetic_dataset(
            n_per_strategy=n // 2,
            n_strategies=2,
            length=(length, length),
            noise=self.noise,
            seed=seed,
        )


def same(a: TrajectoryDataset, b: TrajectoryDataset) -> bool:
    return (
        len(a) == len(b)
        and all(np.array_equal(x, y) for x, y in zip(a.trajectories, b.trajectories, strict=True))
        and np.array_equal(a.latents, b.latents)
        and np.array_equal(a.labels, b.labels)
    )


def test_computed_once_then_read_back(tmp_path):
    task = CountingTask()
    first = ArtifactCache(tmp_path).dataset(task, 10, seed=3)
    cache = ArtifactCache(tmp_path)
    second = cache.dataset(task, 10, seed=3)
    assert len(task.calls) == 1
    assert cache.status == {"dataset": "hit"}
    assert same(first, second)
    assert same(second, task.dataset(10, seed=3))


@pytest.mark.parametrize(
    "change",
    [
        {"n": 12},
        {"seed": 4},
        {"length": 25},
        {"task": CountingTask(noise=0.3)},
    ],
)
def test_any_change_of_what_makes_the_data_is_a_new_entry(tmp_path, change):
    task = CountingTask()
    ArtifactCache(tmp_path).dataset(task, 10, seed=3)
    args = {"task": task, "n": 10, "seed": 3, **change}
    other = args.pop("task")
    cache = ArtifactCache(tmp_path)
    ds = cache.dataset(other, args.pop("n"), seed=args.pop("seed"), **args)
    assert cache.status == {"dataset": "miss"}
    assert same(ds, other.dataset(len(ds), seed=ds.metadata["cache_key"]["seed"], **args))


def test_a_default_given_explicitly_and_run_options_hit_the_same_entry(tmp_path):
    task = CountingTask()
    ArtifactCache(tmp_path).dataset(task, 10, seed=0)
    cache = ArtifactCache(tmp_path)
    cache.dataset(task, 10, seed=0, length=20, run_options={"progress": True})
    assert cache.status == {"dataset": "hit"}
    assert len(task.calls) == 1


def test_a_change_of_the_code_invalidates(tmp_path, monkeypatch):
    task = CountingTask()
    ArtifactCache(tmp_path).dataset(task, 10, seed=0)
    monkeypatch.setattr("stratexplain.artifacts._code_digest", lambda task: "edited")
    cache = ArtifactCache(tmp_path)
    cache.dataset(task, 10, seed=0)
    assert cache.status == {"dataset": "miss"}
    assert len(task.calls) == 2


def test_an_unreadable_entry_is_recomputed(tmp_path):
    task = CountingTask()
    cache = ArtifactCache(tmp_path)
    cache.dataset(task, 10, seed=0)
    path = cache.path(dataset_key(task, 10, 0, {}))
    path.write_bytes(b"not a zip")
    again = ArtifactCache(tmp_path)
    ds = again.dataset(task, 10, seed=0)
    assert again.status == {"dataset": "miss"}
    assert same(ds, task.dataset(10, seed=0))
    assert ArtifactCache(tmp_path).dataset(task, 10, seed=0) is not None


def test_no_directory_computes_every_time():
    task = CountingTask()
    cache = ArtifactCache(None)
    cache.dataset(task, 10)
    cache.dataset(task, 10)
    assert cache.status == {"dataset": "off"}
    assert len(task.calls) == 2


def test_bad_input_names_the_parameter(tmp_path):
    with pytest.raises(ValueError, match="directory: got int"):
        ArtifactCache(3)
    with pytest.raises(ValueError, match=r"run_options: got \['length'\]"):
        ArtifactCache(tmp_path).dataset(CountingTask(), 10, length=20, run_options={"length": 20})
