"""Write many strategies' videos at once, on several processes.

Paper: Sec. IV-D, IV-E.
Guide: docs/benchmarks.md.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from stratexplain._validation import check_int
from stratexplain.landmarks import Landmark
from stratexplain.media import strategy_video, write_video
from stratexplain.progress import progress as bar

__all__ = ["VideoJob", "default_workers", "write_strategy_videos"]


@dataclass(frozen=True)
class VideoJob:
    """One strategy's two videos to draw and write.

    Attributes
    ----------
    trajectory : ndarray
        The strategy's representative trajectory.
    landmarks : tuple of Landmark
        Its landmarks, in order.
    captions : tuple of str
        One per landmark.
    title : str
        The frames' title.
    video_path, landmark_video_path : Path
        Where the rollout video and the landmark video go (the suffix picks MP4 or GIF).
    """

    trajectory: np.ndarray
    landmarks: tuple[Landmark, ...]
    captions: tuple[str, ...]
    title: str
    video_path: Path
    landmark_video_path: Path


def default_workers() -> int:
    """One worker per CPU core this process may use, at most 4."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, 4))


def _write(
    task: Any, job: VideoJob, fps: float, freeze_seconds: float, frame_stride: int
) -> dict[str, Any]:
    video = strategy_video(
        task,
        job.trajectory,
        job.landmarks,
        captions=job.captions,
        fps=fps,
        freeze_seconds=freeze_seconds,
        frame_stride=frame_stride,
        title=job.title,
    )
    return {
        "video": write_video(video.frames, job.video_path, fps=fps),
        "landmark_video": write_video(video.landmark_frames, job.landmark_video_path, fps=fps),
        "frames": len(video.frames),
        "landmark_frames": len(video.landmark_frames),
        "landmark_steps": video.landmark_steps.tolist(),
        "freeze_starts": video.freeze_starts.tolist(),
    }


def write_strategy_videos(
    task: Any,
    jobs: Sequence[VideoJob],
    fps: float = 4.0,
    freeze_seconds: float = 10.0,
    frame_stride: int = 1,
    workers: int | None = None,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """Draw and write the videos of every job, ``workers`` strategies at a time.

    Parameters
    ----------
    task : Task
        Draws and discretises the states; it must be picklable when ``workers > 1``.
    jobs : sequence of VideoJob
    fps, freeze_seconds, frame_stride
        See :func:`~stratexplain.media.strategy_video`.
    workers : int, optional
        Worker processes; default :func:`default_workers`. With 1 (or a single job) everything
        runs in this process.
    progress : bool
        Show a bar of the strategies done (:func:`stratexplain.progress.progress`).

    Returns
    -------
    list of dict
        Per job, in order: ``video`` and ``landmark_video`` (the paths written), ``frames``,
        ``landmark_frames``, ``landmark_steps`` and ``freeze_starts`` (see
        :class:`~stratexplain.media.StrategyVideo`).
    """
    n = default_workers() if workers is None else check_int("workers", workers, low=1)
    n = min(n, len(jobs))
    if n <= 1:
        steps = bar(jobs, "videos", unit="strategy", disable=not progress or not jobs)
        return [_write(task, job, fps, freeze_seconds, frame_stride) for job in steps]
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=n, mp_context=context) as pool:
        futures = [
            pool.submit(_write, task, job, fps, freeze_seconds, frame_stride) for job in jobs
        ]
        done = bar(as_completed(futures), "videos", total=len(futures), unit="strategy",
                   disable=not progress)  # fmt: skip
        for _ in done:
            pass
        return [f.result() for f in futures]
