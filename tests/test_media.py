"""Landmark figures and videos: sizes, the frozen frames of the landmark video, decodable files."""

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
    strategy_video,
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


def test_the_landmark_video_freezes_on_each_landmark_state(explained):
    ds, clusters, landmarks = explained
    rep = ds.trajectories[clusters.representatives[0]]
    chosen = landmarks.for_strategy(0)
    captions = [f"step {i}" for i in range(len(chosen))]
    video = strategy_video(
        TASK, rep, chosen, captions=captions, fps=3, freeze_seconds=2.0, title="Strategy 1"
    )
    steps = video.landmark_steps
    np.testing.assert_array_equal(steps, align_landmarks(rep, chosen, discretize=TASK.discretize))
    # The landmark states are medoids of other games: they are not what the rollout shows there.
    assert any(not np.array_equal(lm.state, rep[s]) for lm, s in zip(chosen, steps, strict=True))
    hold = 6  # 2 s at 3 frames a second
    frozen = set()
    for i, (lm, start) in enumerate(zip(chosen, video.freeze_starts, strict=True)):
        image = render_frame(
            TASK, lm.state, caption=f"Landmark {i + 1}: step {i}", title="Strategy 1"
        )
        block = video.landmark_frames[start : start + hold]
        assert len(block) == hold
        assert all(np.array_equal(frame, image) for frame in block), f"landmark {i + 1}"
        assert not np.array_equal(video.landmark_frames[start + hold], image)
        # Inserted right after the rollout's frame nearest to the landmark.
        assert np.array_equal(video.landmark_frames[start - 1], video.frames[steps[i]])
        frozen.update(range(start, start + hold))
    rest = [f for j, f in enumerate(video.landmark_frames) if j not in frozen]
    assert len(rest) == len(video.frames) == len(rep)
    assert all(np.array_equal(a, b) for a, b in zip(rest, video.frames, strict=True))


def test_landmark_video_frames_checks_its_arguments(explained):
    ds, clusters, landmarks = explained
    rep = ds.trajectories[clusters.representatives[0]]
    steps = [1, 3]
    frames = landmark_video_frames(TASK, rep, steps, fps=2, freeze_seconds=1.0, **SMALL)
    # Without landmark states, it freezes on the rollout's own state.
    assert np.array_equal(frames[2], render_frame(TASK, rep[1], caption="Landmark 1", **SMALL))
    assert len(frames) == len(rep) + 2 * 2
    shown = landmark_video_frames(
        TASK, rep, steps, landmark_states=[rep[0], rep[0]], freeze_seconds=0.1, fps=2, **SMALL
    )
    assert len(shown) == len(rep) + 2  # at least one frame per landmark
    assert np.array_equal(shown[2], render_frame(TASK, rep[0], caption="Landmark 1", **SMALL))
    plain = rollout_frames(TASK, rep, **SMALL)
    assert len(plain) == len(rep)
    with pytest.raises(ValueError, match="landmark_steps"):
        landmark_video_frames(TASK, rep, [3, 1], **SMALL)
    with pytest.raises(ValueError, match="fps"):
        landmark_video_frames(TASK, rep, steps, fps=0, **SMALL)
    with pytest.raises(ValueError, match="landmark_states: got 1; expected one per landmark"):
        landmark_video_frames(TASK, rep, steps, landmark_states=[rep[0]], **SMALL)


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
