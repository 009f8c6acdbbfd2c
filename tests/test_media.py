"""Landmark figures and videos: sizes, frame counts, decodable files."""

from __future__ import annotations

import imageio.v2 as imageio
import imageio_ffmpeg
import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.landmarks import align_landmarks, find_landmarks
from stratexplain.media import (
    landmark_figure,
    landmark_video_frames,
    render_frame,
    rollout_frames,
    write_video,
)
from stratexplain.tasks.synthetic import SyntheticTask

TASK = SyntheticTask(n_strategies=2)
SMALL = {"size": (2.0, 2.2), "dpi": 50}


@pytest.fixture(scope="module")
def explained():
    ds = TASK.dataset(20, seed=0, noise=0.05, length=(10, 14))
    clusters = cluster_strategies(ds, k=2)
    landmarks = find_landmarks(ds, clusters, discretize=TASK.discretize, n_state_clusters=4)
    return ds, clusters, landmarks


def test_landmark_figure_has_a_numbered_captioned_panel_per_landmark(explained):
    _, _, landmarks = explained
    chosen = landmarks.for_strategy(0)
    captions = [f"step {i}" for i in range(len(chosen))]
    fig = landmark_figure(TASK, chosen, captions=captions, title="Strategy 1")
    axes = fig.get_axes()
    assert len(axes) == len(chosen)
    assert [ax.get_title() for ax in axes] == [str(i + 1) for i in range(len(chosen))]
    assert [ax.get_xlabel() for ax in axes] == captions
    with pytest.raises(ValueError, match="captions: got 1; expected one per landmark"):
        landmark_figure(TASK, chosen, captions=["only one"])
    with pytest.raises(ValueError, match="landmarks: got an empty sequence"):
        landmark_figure(TASK, [])


def test_frames_share_an_even_size():
    a = render_frame(TASK, np.zeros(4), **SMALL)
    b = render_frame(TASK, np.ones(4), caption="a long caption " * 5, title="t", **SMALL)
    assert a.shape == b.shape and a.dtype == np.uint8
    assert a.shape[0] % 2 == 0 and a.shape[1] % 2 == 0
    assert not np.array_equal(a, b)


def test_landmark_video_freezes_on_each_landmark(explained):
    ds, clusters, landmarks = explained
    rep = ds.trajectories[clusters.representatives[0]]
    chosen = landmarks.for_strategy(0)
    steps = align_landmarks(rep, chosen, discretize=TASK.discretize)
    assert np.all(np.diff(steps) >= 0) and steps[-1] < len(rep)
    fps, freeze = 3, 2.0
    frames = landmark_video_frames(TASK, rep, steps, fps=fps, freeze_seconds=freeze, **SMALL)
    assert len(frames) == len(rep) + len(chosen) * int(fps * freeze)
    plain = rollout_frames(TASK, rep, **SMALL)
    assert len(plain) == len(rep)
    with pytest.raises(ValueError, match="landmark_steps"):
        landmark_video_frames(TASK, rep, [3, 1], **SMALL)
    with pytest.raises(ValueError, match="fps"):
        landmark_video_frames(TASK, rep, steps, fps=0, **SMALL)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_write_video_roundtrip(tmp_path, suffix):
    frames = [render_frame(TASK, np.full(4, v), **SMALL) for v in np.linspace(-1, 1, 6)]
    path = write_video(frames, tmp_path / f"clip{suffix}", fps=5)
    if suffix == ".gif":
        read = imageio.mimread(path)
        assert read[0].shape[:2] == frames[0].shape[:2]
    else:
        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        read = list(reader)
        assert meta["codec"] == "h264"
        assert tuple(meta["size"]) == (frames[0].shape[1], frames[0].shape[0])
    assert len(read) == 6
    assert [p.name for p in tmp_path.iterdir()] == [f"clip{suffix}"]


def test_write_video_errors(tmp_path):
    frame = np.zeros((4, 4, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match=r"path: got .*clip.avi"):
        write_video([frame], tmp_path / "clip.avi")
    with pytest.raises(ValueError, match="frames: got an empty sequence"):
        write_video([], tmp_path / "clip.mp4")
    with pytest.raises(ValueError, match="one size"):
        write_video([frame, np.zeros((6, 4, 3), dtype=np.uint8)], tmp_path / "clip.gif")
    assert list(tmp_path.iterdir()) == []
