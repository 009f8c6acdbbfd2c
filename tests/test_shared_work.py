"""Work computed once and shared: cache entries made once by processes side by side, a run that
waits for another's games, landmarks read back from the cache, the critical states' test reused
by the ablation. Each reuse must give what computing again gives."""

from __future__ import annotations

import multiprocessing
import threading
import time

import numpy as np
import pandas as pd
import pytest

from stratexplain import critical as critical_module
from stratexplain.artifacts import ArtifactCache, dataset_fingerprint
from stratexplain.clustering import cluster_strategies
from stratexplain.critical import critical_state_ablation, find_critical_states
from stratexplain.explain import explain_strategies
from stratexplain.tasks import get_task
from tests.test_artifacts import CountingTask, same


def _slow_value(directory: str, log: str) -> int:
    def compute() -> int:
        with open(log, "a") as f:
            f.write("computed\n")
        time.sleep(1.0)
        return 42

    return ArtifactCache(directory).value("answer", {"task": "t", "n": 1}, compute)


def test_two_processes_asking_at_once_compute_a_value_once(tmp_path):
    log = tmp_path / "log.txt"
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        results = pool.starmap(_slow_value, [(str(tmp_path / "c"), str(log))] * 2)
    assert results == [42, 42]
    assert log.read_text().splitlines() == ["computed"]


def test_a_value_is_read_back_and_a_new_key_recomputes(tmp_path):
    calls = []
    cache = ArtifactCache(tmp_path)
    assert cache.value("answer", {"task": "t", "n": 1}, lambda: calls.append(1) or [1, 2]) == [1, 2]
    assert cache.status == {"answer": "miss"}
    again = ArtifactCache(tmp_path)
    assert again.value("answer", {"task": "t", "n": 1}, lambda: calls.append(1) or "x") == [1, 2]
    assert again.status == {"answer": "hit"}
    assert again.value("answer", {"task": "t", "n": 2}, lambda: calls.append(1) or "y") == "y"
    assert len(calls) == 2
    off = ArtifactCache(None)
    assert off.value("answer", {"task": "t"}, lambda: 5) == 5 and off.status == {"answer": "off"}
    with pytest.raises(ValueError, match="key: got"):
        cache.value("answer", {"n": 1}, lambda: 0)
    with pytest.raises(ValueError, match="kind: got"):
        cache.value("no/good", {"task": "t"}, lambda: 0)


def test_a_run_waits_for_the_games_another_run_is_solving(tmp_path):
    solver, reader = CountingTask(), CountingTask()

    def solve_later() -> None:
        time.sleep(0.6)
        ArtifactCache(tmp_path).dataset(solver, 10, seed=1)

    thread = threading.Thread(target=solve_later)
    thread.start()
    cache = ArtifactCache(tmp_path)
    ds = cache.dataset(reader, 10, seed=1, wait=30.0)
    thread.join()
    assert cache.status == {"dataset": "hit"}
    assert len(solver.calls) == 1 and reader.calls == []
    assert same(ds, solver.dataset(10, seed=1))


def test_waiting_in_vain_computes_here(tmp_path):
    task = CountingTask()
    cache = ArtifactCache(tmp_path)
    start = time.monotonic()
    cache.dataset(task, 10, seed=1, wait=0.3)
    assert time.monotonic() - start >= 0.3
    assert cache.status == {"dataset": "miss"} and len(task.calls) == 1
    for bad in (-1, True, float("nan"), "5"):
        with pytest.raises(ValueError, match="wait: got"):
            cache.dataset(task, 10, seed=1, wait=bad)


def test_the_fingerprint_follows_the_data_not_the_metadata():
    task = CountingTask()
    a, b = task.dataset(10, seed=1), task.dataset(10, seed=1)
    assert dataset_fingerprint(a) == dataset_fingerprint(b)
    from dataclasses import replace

    assert dataset_fingerprint(replace(a, metadata={"note": 1})) == dataset_fingerprint(a)
    assert dataset_fingerprint(a) != dataset_fingerprint(task.dataset(10, seed=2))


@pytest.fixture(scope="module")
def maze_games():
    task = get_task("maze")
    return task, task.dataset(40, seed=0)


def test_landmarks_read_from_the_cache_are_those_computed(tmp_path, maze_games):
    task, ds = maze_games
    fresh = explain_strategies(task, ds, seed=0)
    cache = ArtifactCache(tmp_path)
    first = explain_strategies(task, ds, seed=0, artifacts=cache)
    assert cache.status == {"landmarks": "miss"}
    again_cache = ArtifactCache(tmp_path)
    again = explain_strategies(task, ds, seed=0, artifacts=again_cache)
    assert again_cache.status == {"landmarks": "hit"}
    for result in (first, again):
        pd.testing.assert_frame_equal(result.landmark_table(), fresh.landmark_table())
        pd.testing.assert_frame_equal(result.critical.states, fresh.critical.states)
        assert np.array_equal(result.clusters.labels, fresh.clusters.labels)
        assert result.names == fresh.names
    # the explanation run names the k range the landmark run leaves to the default
    named = ArtifactCache(tmp_path)
    explain_strategies(task, ds, seed=0, k_range=range(2, 9), min_cluster_fraction=0.05,
                       artifacts=named)  # fmt: skip
    assert named.status == {"landmarks": "hit"}
    other = ArtifactCache(tmp_path)
    explain_strategies(task, ds, seed=1, artifacts=other)
    assert other.status == {"landmarks": "miss"}  # another seed, another entry
    with pytest.raises(TypeError, match="artifacts: got"):
        explain_strategies(task, ds, seed=0, artifacts=str(tmp_path))


def test_the_ablation_reuses_the_test_already_run_and_gives_the_same_rows(maze_games, monkeypatch):
    task, ds = maze_games
    clusters = cluster_strategies(ds, seed=0)
    found = find_critical_states(ds, clusters, task, smoothing=0.5, seed=0)
    settings = {"smoothings": [0.5, 2.0], "thresholds": [0.25, 0.69], "n_shuffles": 1, "seed": 0}
    computed = critical_state_ablation(ds, clusters, task, **settings)
    calls = []
    real = critical_module._score
    monkeypatch.setattr(
        critical_module, "_score", lambda *a, **k: calls.append(a[4]) or real(*a, **k)
    )
    reused = critical_state_ablation(ds, clusters, task, found=found, **settings)
    pd.testing.assert_frame_equal(reused, computed)
    assert calls == [2.0, 0.5, 2.0]  # the clusters' own 0.5 row came from ``found``
    other = find_critical_states(ds, clusters, task, smoothing=0.5, seed=1)  # another test
    calls.clear()
    critical_state_ablation(ds, clusters, task, found=other, **settings)
    assert calls == [0.5, 2.0, 0.5, 2.0]
    with pytest.raises(ValueError, match="found"):
        critical_state_ablation(ds, clusters, task, found="no", **settings)
