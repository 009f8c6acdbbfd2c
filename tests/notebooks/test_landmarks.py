"""The landmarks notebook in the smoke profile."""

import pytest

pytestmark = pytest.mark.notebook


def test_maze_landmarks_notebook(smoke):
    metrics = smoke.metrics("landmarks_maze")
    assert metrics["k"] == 4
    assert all(n >= 4 for n in metrics["landmarks_per_strategy"])
    assert all(row["coverage"] >= 0.95 for row in metrics["landmarks"][1:] if row["order"] > 1)
    assert all(t < 0.35 for t in metrics["critical_initial_times"])
    fps, freeze = metrics["fps"], metrics["freeze_seconds"]
    for strategy, video in metrics["videos"].items():
        n_landmarks = metrics["landmarks_per_strategy"][int(strategy)]
        assert video["landmark_frames"] == video["frames"] + n_landmarks * int(fps * freeze)
        assert (
            smoke.output_dir
            / "media"
            / f"landmarks_maze__landmark_video_strategy{int(strategy) + 1}.mp4"
        ).is_file()
    for s in range(1, metrics["k"] + 1):
        assert (
            smoke.output_dir / "figures" / f"landmarks_maze__landmarks_strategy{s}.png"
        ).is_file()


def test_socialnav_landmarks_notebook(smoke):
    metrics = smoke.metrics("landmarks_socialnav")
    assert metrics["k"] >= 2 and len(metrics["landmarks_per_strategy"]) == metrics["k"]
    assert all(n >= 2 for n in metrics["landmarks_per_strategy"])
    assert len(metrics["critical_initial_steps"]) == metrics["k"]
    assert all(0 <= t < 1 for t in metrics["critical_initial_times"])
    fps, freeze, stride = metrics["fps"], metrics["freeze_seconds"], metrics["frame_stride"]
    for strategy, video in metrics["videos"].items():
        n_landmarks = metrics["landmarks_per_strategy"][int(strategy)]
        assert video["frames"] == len(range(0, 101, stride))
        assert video["landmark_frames"] == video["frames"] + n_landmarks * int(fps * freeze)
    for captions in metrics["captions"].values():
        assert all(len(text.split()) < 15 for text in captions)
