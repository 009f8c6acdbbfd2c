"""Videos written on worker processes are the files a serial run writes."""

from __future__ import annotations

import filecmp

import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.landmarks import find_landmarks
from stratexplain.render import VideoJob, default_workers, write_strategy_videos
from stratexplain.tasks import get_task


@pytest.fixture(scope="module")
def jobs_for(tmp_path_factory):
    task = get_task("synthetic", n_strategies=2)
    ds = task.dataset(16, seed=0, length=(12, 12))
    clusters = cluster_strategies(ds, k=2)
    found = find_landmarks(ds, clusters, discretize=task.discretize, n_state_clusters=3)

    def jobs(folder: str) -> list[VideoJob]:
        out = tmp_path_factory.mktemp(folder)
        return [
            VideoJob(
                ds.trajectories[int(clusters.representatives[s])],
                tuple(found.for_strategy(s)),
                tuple(f"step {i}" for i in range(len(found.for_strategy(s)))),
                f"Strategy {s + 1}",
                out / f"video{s}.gif",
                out / f"landmark_video{s}.gif",
            )
            for s in range(2)
        ]

    return task, jobs


def test_two_workers_write_the_same_files_as_one(jobs_for):
    task, jobs = jobs_for
    serial = write_strategy_videos(task, jobs("serial"), fps=2, freeze_seconds=1.0, workers=1)
    parallel = write_strategy_videos(task, jobs("parallel"), fps=2, freeze_seconds=1.0, workers=2)
    for a, b in zip(serial, parallel, strict=True):
        assert (a["frames"], a["landmark_frames"], a["landmark_steps"]) == (
            b["frames"],
            b["landmark_frames"],
            b["landmark_steps"],
        )
        assert a["landmark_frames"] == a["frames"] + 2 * len(a["landmark_steps"])
        for key in ("video", "landmark_video"):
            assert filecmp.cmp(a[key], b[key], shallow=False)


def test_workers_are_checked():
    assert 1 <= default_workers() <= 4
    with pytest.raises(ValueError, match="workers: got 0; expected an integer >= 1"):
        write_strategy_videos(None, [], workers=0)
