"""Visual explanations (paper Sec. IV-B, IV-D, IV-E): landmark images, rollout video, landmark video.

Paper: Sec. IV-B, IV-D, IV-E.
Guide: docs/method.md.
"""

from __future__ import annotations

import html
import os
import textwrap
import urllib.parse
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from stratexplain._io import atomic_path
from stratexplain._validation import check_int
from stratexplain.landmarks import Landmark, align_landmarks

__all__ = [
    "FrameRenderer",
    "StrategyVideo",
    "landmark_figure",
    "landmark_video_frames",
    "notebook_videos",
    "render_frame",
    "rollout_frames",
    "strategy_video",
    "write_video",
]

DrawState = Callable[..., Any]
_FORMATS = (".mp4", ".gif")


def _draw_fn(task_or_draw: Any) -> DrawState:
    draw = getattr(task_or_draw, "draw_state", task_or_draw)
    if not callable(draw):
        raise ValueError(
            f"task: got {type(task_or_draw).__name__}; expected a task with draw_state(state, ax) "
            "or such a function"
        )
    return draw


def _wrap(text: str, width: int) -> str:
    return "\n".join(textwrap.wrap(text, width=width)) if text else ""


def landmark_figure(
    task: Any,
    landmarks: Sequence[Landmark] | np.ndarray,
    captions: Sequence[str] | None = None,
    title: str | None = None,
    panel_size: float = 2.0,
    caption_width: int = 26,
    max_columns: int = 4,
) -> Figure:
    """The landmark explanation of one strategy: its landmark states in order, numbered and captioned.

    The panels run left to right in rows of at most ``max_columns``, so that a strategy with many
    landmarks stays legible at a notebook's width (about 900 px: four panels of 2 inches at the
    notebook's 110 dpi).

    Parameters
    ----------
    task : Task or callable
        Draws a state: a task's ``draw_state(state, ax)`` or that function itself.
    landmarks : sequence of Landmark, or array of shape (n_landmarks, n)
        The strategy's landmarks in temporal order (or their states).
    captions : sequence of str, optional
        One caption per landmark, e.g. the narration of how the team got there. Defaults to
        "Landmark 1", "Landmark 2", ...
    title : str, optional
        Figure title, e.g. the strategy's name.
    panel_size : float
        Width and height of each panel, in inches.
    caption_width : int
        Characters per caption line.
    max_columns : int
        Panels per row.

    Returns
    -------
    matplotlib.figure.Figure
    """
    states = [lm.state if isinstance(lm, Landmark) else np.asarray(lm) for lm in landmarks]
    if not states:
        raise ValueError("landmarks: got an empty sequence; expected at least one landmark")
    if captions is not None and len(captions) != len(states):
        raise ValueError(
            f"captions: got {len(captions)}; expected one per landmark ({len(states)})"
        )
    check_int("max_columns", max_columns, low=1)
    draw = _draw_fn(task)
    n = len(states)
    texts = [
        _wrap(captions[i] if captions is not None else f"Landmark {i + 1}", caption_width)
        for i in range(n)
    ]
    columns = min(n, max_columns)
    rows = -(-n // columns)
    # Room under each row for its longest caption (9 pt lines) and above it for the numbers.
    lines = [
        max(t.count("\n") + 1 for t in texts[r * columns : (r + 1) * columns]) for r in range(rows)
    ]
    heights = [panel_size + 0.25 + 0.16 * k for k in lines]
    fig = Figure(
        figsize=(panel_size * columns, sum(heights) + (0.35 if title else 0.0)),
        layout="constrained",
    )
    axes = fig.subplots(rows, columns, squeeze=False, gridspec_kw={"height_ratios": heights})
    for i, ax in enumerate(axes.flat):
        if i >= n:
            fig.delaxes(ax)
            continue
        draw(states[i], ax)
        ax.set_title(f"{i + 1}", fontweight="bold", fontsize=11)
        ax.set_xlabel(texts[i], fontsize=9)
        ax.set_ylabel("")
    if title:
        fig.suptitle(title, fontsize=12)
    return fig


def render_frame(
    task: Any,
    state: np.ndarray,
    caption: str | None = None,
    title: str | None = None,
    size: tuple[float, float] = (4.0, 4.4),
    dpi: int = 100,
    caption_width: int = 44,
    reserve_caption: bool = True,
) -> np.ndarray:
    """Draw one state (with an on-screen caption) and return the picture as an RGB array.

    Every frame of one size has the same pixel dimensions (even numbers, as H.264 wants). With
    ``reserve_caption`` the state is drawn at the same place whether a caption is shown or not,
    so a video does not jump when it stops on a landmark.
    """
    draw = _draw_fn(task)
    fig = Figure(figsize=size, dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    bottom = 0.2 if caption or reserve_caption else 0.08
    ax = fig.add_axes((0.1, bottom, 0.85, 0.9 - bottom - (0.05 if title else 0.0)))
    draw(np.asarray(state), ax)
    if title:
        fig.suptitle(title, fontsize=10)
    if caption:
        fig.text(
            0.5, 0.02, _wrap(caption, caption_width), ha="center", va="bottom", fontsize=9,
            bbox={"boxstyle": "round", "facecolor": "#fff7d6", "edgecolor": "#b59b3b"},
        )  # fmt: skip
    canvas.draw()
    frame = np.asarray(canvas.buffer_rgba())[..., :3]
    h, w = frame.shape[:2]
    return np.ascontiguousarray(frame[: h - h % 2, : w - w % 2])


def _even(frame: np.ndarray) -> np.ndarray:
    h, w = frame.shape[:2]
    return np.ascontiguousarray(frame[: h - h % 2, : w - w % 2, :3])


class FrameRenderer:
    """Draws the frames of one video: the static background once, the moving parts per frame.

    With a task that has ``draw_background(states, ax)`` (what every frame of a video of
    ``states`` shares, e.g. the maze's walls and the axes' limits) and ``draw_moving(state, ax)``
    (what changes, e.g. the players), the figure is laid out and its background rendered once;
    each frame then restores that picture and draws only the moving artists on it (matplotlib's
    blitting), instead of building and rendering a whole figure per frame as
    :func:`render_frame` does. The frames are those of :func:`render_frame` up to antialiasing
    where a moving part overlaps a background artist drawn above it. A frame whose moving parts
    change the axes' limits is drawn whole. Tasks without the two methods get
    :func:`render_frame`'s frames exactly.

    Parameters
    ----------
    task : Task or callable
        Draws the states (see :func:`render_frame`).
    states : array of shape (T, n), optional
        Every state the video shows (its background is drawn to fit them all); None: the
        background is drawn for the first frame's state.
    title, size, dpi, caption_width, reserve_caption
        As for :func:`render_frame`.

    Examples
    --------
    >>> from stratexplain.tasks.synthetic import SyntheticTask
    >>> renderer = FrameRenderer(SyntheticTask(), size=(2.0, 2.2), dpi=50)
    >>> renderer.frame(np.zeros(4)).shape
    (110, 100, 3)
    """

    def __init__(
        self,
        task: Any,
        states: np.ndarray | None = None,
        title: str | None = None,
        size: tuple[float, float] = (4.0, 4.4),
        dpi: int = 100,
        caption_width: int = 44,
        reserve_caption: bool = True,
    ) -> None:
        self._task = task
        self._options = {
            "title": title, "size": size, "dpi": dpi, "caption_width": caption_width,
            "reserve_caption": reserve_caption,
        }  # fmt: skip
        background = getattr(task, "draw_background", None)
        moving = getattr(task, "draw_moving", None)
        # Without a reserved caption strip the state moves when a caption shows: no one layout.
        self.blits = callable(background) and callable(moving) and reserve_caption
        """Whether frames are drawn over a cached background (the task splits its picture)."""
        self._states = None if states is None else np.asarray(states)
        self._ready = False

    def _prepare(self, first: np.ndarray) -> None:
        opts = self._options
        self._fig = Figure(figsize=opts["size"], dpi=opts["dpi"])
        self._canvas = FigureCanvasAgg(self._fig)
        self._ax = self._fig.add_axes((0.1, 0.2, 0.85, 0.7 - (0.05 if opts["title"] else 0.0)))
        states = self._states if self._states is not None and len(self._states) else first[None]
        self._task.draw_background(states, self._ax)
        if opts["title"]:
            self._fig.suptitle(opts["title"], fontsize=10)
        self._canvas.draw()
        self._background = self._canvas.copy_from_bbox(self._fig.bbox)
        self._limits = (self._ax.get_xlim(), self._ax.get_ylim())
        self._ready = True

    def frame(self, state: np.ndarray, caption: str | None = None) -> np.ndarray:
        """One frame: ``state`` (with ``caption`` under it) as an RGB array of even size."""
        state = np.asarray(state)
        if not self.blits:
            return render_frame(self._task, state, caption=caption, **self._options)
        if not self._ready:
            self._prepare(state)
        ax, fig = self._ax, self._fig
        before = set(ax.get_children())
        self._task.draw_moving(state, ax)
        added = [a for a in ax.get_children() if a not in before]
        try:
            if (ax.get_xlim(), ax.get_ylim()) != self._limits:
                return render_frame(self._task, state, caption=caption, **self._options)
            self._canvas.restore_region(self._background)
            # The order a full draw uses: by zorder, ties in the order they were added.
            for artist in sorted(added, key=lambda a: a.get_zorder()):
                ax.draw_artist(artist)
            if caption:
                text = fig.text(
                    0.5, 0.02, _wrap(caption, self._options["caption_width"]), ha="center",
                    va="bottom", fontsize=9,
                    bbox={"boxstyle": "round", "facecolor": "#fff7d6", "edgecolor": "#b59b3b"},
                )  # fmt: skip
                added.append(text)
                fig.draw_artist(text)
            return _even(np.asarray(self._canvas.buffer_rgba()))
        finally:
            for artist in added:
                artist.remove()


def rollout_frames(
    task: Any,
    trajectory: np.ndarray,
    title: str | None = None,
    progress: bool = False,
    **frame_options: Any,
) -> list[np.ndarray]:
    """One frame per state of a trajectory: the video explanation baseline (Sec. IV-D)."""
    from stratexplain.progress import progress_bar as tqdm

    trajectory = np.asarray(trajectory)
    if trajectory.ndim != 2 or len(trajectory) == 0:
        raise ValueError(f"trajectory: got shape {trajectory.shape}; expected (T, n) with T >= 1")
    renderer = FrameRenderer(task, trajectory, title=title, **frame_options)
    steps = tqdm(trajectory, desc="frames", disable=not progress, leave=False)
    return [renderer.frame(s) for s in steps]


def landmark_video_frames(
    task: Any,
    trajectory: np.ndarray,
    landmark_steps: Sequence[int],
    captions: Sequence[str] | None = None,
    fps: float = 4.0,
    freeze_seconds: float = 10.0,
    title: str | None = None,
    progress: bool = False,
    frames: Sequence[np.ndarray] | None = None,
    landmark_states: Sequence[np.ndarray] | None = None,
    **frame_options: Any,
) -> list[np.ndarray]:
    """The landmark video (Sec. IV-E): the rollout, frozen on each landmark with its caption.

    After the frame of step ``landmark_steps[i]`` the video shows landmark ``i`` for
    ``freeze_seconds``: the landmark state itself (``landmark_states[i]``, the state the landmark
    figure shows) with the caption "Landmark i: ...", then the rollout goes on.

    Parameters
    ----------
    task : Task or callable
    trajectory : array of shape (T, n)
        The rollout, usually the strategy cluster's representative trajectory.
    landmark_steps : sequence of int
        Where each landmark is inserted: the step of ``trajectory`` nearest to it
        (non-decreasing), e.g. from :func:`stratexplain.landmarks.align_landmarks`.
    captions : sequence of str, optional
        One caption per landmark; defaults to "Landmark 1", ...
    fps : float
        Frames per second of the video the frames are meant for.
    freeze_seconds : float
        How long the video stays on each landmark (10 s in the paper): ``round(freeze_seconds *
        fps)`` frames, at least one.
    frames : sequence of ndarray, optional
        The rollout's frames already rendered (:func:`rollout_frames` with the same ``title``
        and options), one per state; they are reused instead of drawn again.
    landmark_states : sequence of state vectors, optional
        The state shown while frozen on each landmark; defaults to the trajectory's state at
        its step.
    """
    return _landmark_video(
        task,
        trajectory,
        landmark_steps,
        captions=captions,
        fps=fps,
        freeze_seconds=freeze_seconds,
        title=title,
        progress=progress,
        frames=frames,
        landmark_states=landmark_states,
        **frame_options,
    )[0]


def _landmark_video(
    task: Any,
    trajectory: np.ndarray,
    landmark_steps: Sequence[int],
    captions: Sequence[str] | None,
    fps: float,
    freeze_seconds: float,
    title: str | None,
    progress: bool,
    frames: Sequence[np.ndarray] | None,
    landmark_states: Sequence[np.ndarray] | None,
    renderer: FrameRenderer | None = None,
    **frame_options: Any,
) -> tuple[list[np.ndarray], np.ndarray]:
    """:func:`landmark_video_frames` and the index of each landmark's first frozen frame."""
    from stratexplain.progress import progress_bar as tqdm

    trajectory = np.asarray(trajectory)
    steps = [int(s) for s in landmark_steps]
    if any(s < 0 or s >= len(trajectory) for s in steps):
        raise ValueError(f"landmark_steps: got {steps}; expected steps in [0, {len(trajectory)})")
    if any(b < a for a, b in zip(steps, steps[1:], strict=False)):
        raise ValueError(f"landmark_steps: got {steps}; expected a non-decreasing sequence")
    if captions is not None and len(captions) != len(steps):
        raise ValueError(f"captions: got {len(captions)}; expected one per landmark ({len(steps)})")
    if landmark_states is not None and len(landmark_states) != len(steps):
        raise ValueError(
            f"landmark_states: got {len(landmark_states)}; expected one per landmark ({len(steps)})"
        )
    if fps <= 0:
        raise ValueError(f"fps: got {fps}; expected a positive number of frames per second")
    if freeze_seconds < 0:
        raise ValueError(f"freeze_seconds: got {freeze_seconds}; expected a non-negative duration")
    if frames is not None and len(frames) != len(trajectory):
        raise ValueError(
            f"frames: got {len(frames)}; expected one per state of the trajectory ({len(trajectory)})"
        )
    hold = max(int(round(freeze_seconds * fps)), 1)
    at_step: dict[int, list[int]] = {}
    for i, s in enumerate(steps):
        at_step.setdefault(s, []).append(i)
    plain = frames
    shown = [trajectory[t] if landmark_states is None else np.asarray(landmark_states[i])
             for i, t in enumerate(steps)]  # fmt: skip
    renderer = renderer or FrameRenderer(
        task, np.vstack([trajectory, *[np.atleast_2d(x) for x in shown]]), title=title,
        **frame_options,
    )  # fmt: skip
    out: list[np.ndarray] = []
    starts = np.empty(len(steps), dtype=int)
    for t in tqdm(range(len(trajectory)), desc="frames", disable=not progress, leave=False):
        out.append(renderer.frame(trajectory[t]) if plain is None else plain[t])
        for i in at_step.get(t, []):
            text = captions[i] if captions is not None else ""
            caption = f"Landmark {i + 1}: {text}" if text else f"Landmark {i + 1}"
            frozen = renderer.frame(shown[i], caption=caption)
            starts[i] = len(out)
            out.extend([frozen] * hold)
    return out, starts


def write_video(frames: Sequence[np.ndarray], path: str | os.PathLike, fps: float = 4.0) -> Path:
    """Write frames as an MP4 (H.264, yuv420p) or a GIF, by the file's suffix; atomically.

    Parameters
    ----------
    frames : sequence of arrays of shape (H, W, 3), dtype uint8
        All of one size.
    path : path-like
        Ends in ``.mp4`` or ``.gif``.
    fps : float
        Frames per second.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    if path.suffix.lower() not in _FORMATS:
        raise ValueError(
            f"path: got {str(path)!r}; expected a file name ending in {list(_FORMATS)}"
        )
    if not frames:
        raise ValueError("frames: got an empty sequence; expected at least one frame")
    shapes = {np.asarray(f).shape for f in frames}
    if len(shapes) != 1:
        raise ValueError(f"frames: got frames of shapes {sorted(shapes)}; expected one size")
    (shape,) = shapes
    if len(shape) != 3 or shape[2] != 3:
        raise ValueError(f"frames: got frames of shape {shape}; expected (H, W, 3) RGB")
    if fps <= 0:
        raise ValueError(f"fps: got {fps}; expected a positive number of frames per second")
    data = [np.asarray(f, dtype=np.uint8) for f in frames]
    with atomic_path(path) as tmp:
        if path.suffix.lower() == ".mp4":
            _encode_mp4(data, tmp, fps)
        else:
            import imageio.v2 as imageio

            imageio.mimsave(tmp, data, format="GIF", duration=1000.0 / fps, loop=0)
    return path


def _encode_mp4(frames: Sequence[np.ndarray], path: Path, fps: float) -> None:
    """Pipe RGB frames to the ``imageio-ffmpeg`` wheel's ffmpeg: H.264, yuv420p.

    imageio's own writer starts ffmpeg with ``preexec_fn=os.setpgrp``, which makes Python run its
    fork handlers, and JAX's handler warns that ``os.fork()`` is unsafe once JAX runs threads (the
    warning lands in the notebook). ``process_group=0`` puts ffmpeg in a process group of its own
    just the same (Ctrl-C in a notebook does not cut a video short) without those handlers.
    """
    import subprocess
    from fractions import Fraction

    import imageio_ffmpeg

    height, width = frames[0].shape[:2]
    command = [
        imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
        "-r", str(Fraction(fps).limit_denominator()), "-i", "-",
        "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", "25", str(path),
    ]  # fmt: skip
    process = subprocess.Popen(
        command, stdin=subprocess.PIPE, stderr=subprocess.PIPE, process_group=0
    )
    try:
        for frame in frames:
            process.stdin.write(np.ascontiguousarray(frame).tobytes())
        _, errors = process.communicate()
    except BaseException:
        process.kill()
        process.wait()
        raise
    if process.returncode != 0:
        raise RuntimeError(
            f"ffmpeg failed writing {path.name} (exit {process.returncode}): "
            f"{errors.decode(errors='replace').strip()}"
        )


def notebook_videos(
    paths: Sequence[str | os.PathLike],
    notebook_dir: str | os.PathLike = ".",
    captions: Sequence[str] | None = None,
    width: int = 380,
) -> Any:
    """Videos for a notebook's output, side by side, each linked by its path from the notebook.

    The ``<video>`` elements point at the files (``src`` relative to ``notebook_dir``, the folder
    the notebook is in) instead of embedding them: JupyterLab serves such a link from the
    notebook's folder, and its sanitizer, which cleans the output of any notebook the user has not
    marked trusted (papermill's executed copies among them), keeps a relative ``src`` on a
    ``<video>`` but drops the ``src`` of the ``<source>`` that an embedded video uses. The
    notebook stays small; keep the files beside it (the output folder's ``media/``).

    Parameters
    ----------
    paths : sequence of path-like
        The video files (MP4 plays in every browser).
    notebook_dir : path-like
        The folder of the notebook that shows them: under the batch driver the executed copy lands
        in its ``output_dir``; a notebook opened in Jupyter runs in its own folder, ``"."``.
    captions : sequence of str, optional
        A line above each video.
    width : int
        Width of each video, in CSS pixels.

    Returns
    -------
    IPython.display.HTML
        A one-row table of the videos (shown by ``display``).

    Examples
    --------
    >>> notebook_videos(["out/media/a.mp4"], notebook_dir="out").data.count("<video")
    1
    """
    from IPython.display import HTML

    paths = [Path(p) for p in paths]
    if captions is not None and len(captions) != len(paths):
        raise ValueError(f"captions: got {len(captions)}; expected one per video ({len(paths)})")
    check_int("width", width, low=1)
    cells = []
    for i, path in enumerate(paths):
        src = urllib.parse.quote(Path(os.path.relpath(path, notebook_dir)).as_posix())
        caption = f"{html.escape(captions[i])}<br>" if captions is not None else ""
        cells.append(
            f'<td style="text-align:left;vertical-align:top">{caption}<video src="{src}" '
            f'width="{width}" controls loop muted preload="metadata"></video></td>'
        )
    return HTML(f"<table><tr>{''.join(cells)}</tr></table>")


@dataclass(frozen=True, eq=False)
class StrategyVideo:
    """The two videos of one strategy, as frames.

    Attributes
    ----------
    frames : list of ndarray
        The rollout video (the baseline of Sec. IV-D): one frame per shown state.
    landmark_frames : list of ndarray
        The landmark video (Sec. IV-E): the same rollout, frozen on each landmark.
    landmark_steps : ndarray of int
        The frame index (in ``frames``) after which each landmark is shown: the shown state
        nearest to it.
    freeze_starts : ndarray of int or None
        The index in ``landmark_frames`` of each landmark's first frozen frame.
    """

    frames: list[np.ndarray]
    landmark_frames: list[np.ndarray]
    landmark_steps: np.ndarray
    freeze_starts: np.ndarray | None = None


def strategy_video(
    task: Any,
    trajectory: np.ndarray,
    landmarks: Sequence[Landmark],
    captions: Sequence[str] | None = None,
    fps: float = 4.0,
    freeze_seconds: float = 10.0,
    frame_stride: int = 1,
    title: str | None = None,
) -> StrategyVideo:
    """The rollout video and the landmark video of one strategy's representative trajectory.

    Each landmark is inserted after the step of the trajectory nearest to it
    (:func:`~stratexplain.landmarks.align_landmarks`, using ``task.discretize``), and the video
    freezes there on the landmark's own state (its ``state``, the medoid the landmark figure
    shows) with its caption; with ``frame_stride > 1`` only every ``frame_stride``-th state
    becomes a frame and each landmark moves to the nearest of those.

    Parameters
    ----------
    task : Task
        Draws the states and discretises them.
    trajectory : array of shape (T, n)
    landmarks : sequence of Landmark
        The strategy's landmarks, in order.
    captions : sequence of str, optional
        One per landmark.
    fps, freeze_seconds
        See :func:`landmark_video_frames`.
    frame_stride : int
        Keep every ``frame_stride``-th state (long rollouts).
    title : str, optional
        The title of every frame. Both videos share it (and their frames are drawn once): they
        differ only in the landmark video's pauses, as the two conditions of the study do.

    Returns
    -------
    StrategyVideo
    """
    stride = check_int("frame_stride", frame_stride, low=1)
    trajectory = np.asarray(trajectory)
    steps = align_landmarks(trajectory, list(landmarks), discretize=task.discretize)
    shown = trajectory[::stride]
    steps = np.minimum(np.round(steps / stride).astype(int), len(shown) - 1)
    states = [lm.state for lm in landmarks]
    renderer = FrameRenderer(task, np.vstack([shown, *[np.atleast_2d(x) for x in states]]),
                             title=title)  # fmt: skip
    plain = [renderer.frame(s) for s in shown]
    frozen, starts = _landmark_video(
        task,
        shown,
        steps,
        captions=captions,
        fps=fps,
        freeze_seconds=freeze_seconds,
        title=title,
        progress=False,
        frames=plain,
        landmark_states=states,
        renderer=renderer,
    )
    return StrategyVideo(plain, frozen, steps, starts)
