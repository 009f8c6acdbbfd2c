"""The landmarks notebook in the smoke profile, checked against what its saved tables imply.

Coverage, time and the number of landmarks are recomputed from the saved state assignments; the
critical states from the saved data by counting joint moves by hand; the landmark video's frozen
frames are decoded and compared with the landmark state drawn afresh.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from stratexplain.media import render_frame
from stratexplain.tasks import get_task

pytestmark = pytest.mark.notebook


def _tables(smoke, run):
    def read(name):
        return pd.read_csv(smoke.output_dir / "tables" / f"{run}__{name}.csv")

    return {
        name: read(name)
        for name in (
            "landmarks",
            "state_assignments",
            "state_clusters",
            "trajectories",
            "critical_states",
            "scored_states",
        )
    }


def _state(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.strip("[] \n").replace("\n", " ").split(",")])


def check_definition_one_landmarks(tables, min_coverage):
    """Every kept state cluster's coverage and time, recomputed from the assignments."""
    states, trajectories = tables["state_assignments"], tables["trajectories"]
    lengths = trajectories.set_index("trajectory")["length"]
    members = trajectories.groupby("strategy")["trajectory"].apply(set)
    expected = {}
    for (strategy, cluster), group in states.groupby(["strategy", "state_cluster"]):
        visitors = sorted(set(group["trajectory"]))
        coverage = len(visitors) / len(members[strategy])
        time = np.mean(
            [
                np.mean(group.loc[group["trajectory"] == j, "step"] / (lengths[j] - 1))
                for j in visitors
            ]
        )
        expected[(strategy, cluster)] = (coverage, time)
    landmarks = tables["landmarks"]
    first_time = {}
    for row in landmarks[landmarks["kind"] == "critical"].itertuples():
        first_time[row.strategy] = row.time
    for strategy, rows in landmarks.groupby("strategy"):
        plain = rows[rows["kind"] == "landmark"]
        for row in plain.itertuples():
            coverage, time = expected[(strategy, row.state_cluster)]
            assert row.coverage == pytest.approx(coverage), (strategy, row.order)
            assert row.time == pytest.approx(time), (strategy, row.order)
            here = states.query("trajectory == @row.trajectory and step == @row.step")
            assert here["state_cluster"].tolist() == [row.state_cluster]
        # Only state clusters visited by enough games (after the critical state, if any); a
        # cluster that repeats the critical state or lies before it on the representative game
        # is dropped.
        after = first_time.get(strategy, -1.0)
        wanted = sorted(
            c
            for (s, c), (coverage, time) in expected.items()
            if s == strategy and coverage >= min_coverage - 1e-12 and time > after
        )
        kept = sorted(plain["state_cluster"])
        assert set(kept) <= set(wanted), strategy
        if strategy not in first_time:
            # With no critical state nothing is dropped for coming before it or repeating it.
            assert kept == wanted, strategy
        assert rows["order"].tolist() == list(range(1, len(rows) + 1))
        assert list(rows["time"]) == sorted(rows["time"])


def maze_criticality_by_hand(trajectories, labels, alpha):
    """Per exact state: the clusters with a move there and the mean pairwise KL of their smoothed
    joint-move frequencies (25 joint moves)."""
    steps = [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]
    moves = {(*a, *b): i for i, (a, b) in enumerate((a, b) for a in steps for b in steps)}
    counts: dict[tuple, np.ndarray] = {}
    for traj, c in zip(trajectories, labels, strict=True):
        for a, b in zip(traj[:-1], traj[1:], strict=True):
            key = tuple(int(v) for v in a)
            move = tuple(int(v) for v in (b - a)[[0, 1, 3, 4]])
            counts.setdefault(key, np.zeros((4, 25)))[c, moves[move]] += 1
    scores = {}
    for key, n in counts.items():
        have = np.flatnonzero(n.sum(axis=1) > 0)
        if len(have) < 2:
            continue
        p = [(n[i] + alpha) / (n[i] + alpha).sum() for i in have]
        scores[key] = sum(stats.entropy(a, b) for a in p for b in p) / len(have) ** 2
    return scores


def test_maze_landmarks_notebook(smoke):
    metrics = smoke.metrics("landmarks_maze")
    run = "landmarks_maze"
    tables = _tables(smoke, run)
    assert metrics["k"] == 4 and metrics["policies"] == "categorical"
    maze = get_task("maze")
    ds = maze.dataset(metrics["n_trajectories"], seed=0)
    trajectories = tables["trajectories"]
    assert trajectories["length"].tolist() == [len(t) for t in ds.trajectories]
    labels = trajectories["strategy"].to_numpy()
    check_definition_one_landmarks(tables, metrics["min_coverage"])

    # The scored states and their criticality, counted by hand from the games.
    by_hand = maze_criticality_by_hand(ds.trajectories, labels, metrics["smoothing"])
    scored = {
        tuple(int(v) for v in _state(s)): c
        for s, c in zip(
            tables["scored_states"]["state"], tables["scored_states"]["criticality"], strict=True
        )
    }
    assert scored.keys() == by_hand.keys()
    for key, value in by_hand.items():
        assert scored[key] == pytest.approx(value, rel=1e-9), key
    threshold = metrics["critical_threshold"]
    assert threshold == pytest.approx(np.log(2))
    q_values = {
        tuple(int(v) for v in _state(s)): q
        for s, q in zip(
            tables["scored_states"]["state"], tables["scored_states"]["q_value"], strict=True
        )
    }
    # Critical: above the threshold and through the permutation test (BH at 0.05).
    critical = {
        key for key, value in by_hand.items() if value > threshold and q_values[key] <= 0.05
    }
    # A strategy has a critical state exactly when its games pass one before they first reach a
    # state no other strategy has data at.
    summary = tables["critical_states"]
    landmarks = tables["landmarks"]
    for strategy in range(4):
        games = [ds.trajectories[j] for j in np.flatnonzero(labels == strategy)]
        passing = {}
        for j, game in enumerate(games):
            keys = [tuple(int(v) for v in s) for s in game]
            for key in keys:
                if key not in by_hand:
                    break
                if key in critical:
                    passing.setdefault(key, set()).add(j)
        row = summary[summary["strategy"] == strategy].iloc[0]
        first = landmarks[(landmarks["strategy"] == strategy) & (landmarks["order"] == 1)].iloc[0]
        assert bool(row["has_critical"]) == bool(passing)
        assert (first["kind"] == "critical") == bool(passing)
        if passing:
            key = tuple(int(v) for v in _state(first["state"]))
            assert len(passing[key]) / len(games) == pytest.approx(first["coverage"])
            assert len(passing[key]) == max(len(v) for v in passing.values())
        assert set(landmarks.loc[landmarks["strategy"] == strategy, "kind"][1:]) <= {"landmark"}

    # The landmark video: the rollout's frames, and after each landmark's step its own state,
    # frozen for 1 s at 2 frames a second, captioned.
    import imageio_ffmpeg

    assert metrics["fps"] == 2 and metrics["freeze_seconds"] == 1.0
    hold = 2
    names = metrics["strategy_names"]
    reps = trajectories.loc[trajectories["representative"], "trajectory"].tolist()
    for strategy, video in metrics["videos"].items():
        s = int(strategy)
        rows = landmarks[landmarks["strategy"] == s].sort_values("order")
        assert video["landmark_frames"] == video["frames"] + hold * len(rows)
        path = smoke.output_dir / "media" / f"{run}__landmark_video_strategy{s + 1}.mp4"
        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        w, h = meta["size"]
        frames = [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3).astype(float) for f in reader]
        assert len(frames) == video["landmark_frames"]
        rep = next(ds.trajectories[j] for j in reps if labels[j] == s)
        for i, (row, start, step) in enumerate(
            zip(rows.itertuples(), video["freeze_starts"], video["landmark_steps"], strict=True)
        ):
            caption = f"Landmark {i + 1}: {row.caption}"
            image = render_frame(maze, _state(row.state), caption=caption, title=names[s])
            wrong = render_frame(maze, rep[step], caption=caption, title=names[s])
            for frame in frames[start : start + hold]:
                error = np.abs(frame - image).mean()
                assert error < 2.0, (s, i, error)  # H.264 is lossy
                if not np.array_equal(image, wrong):
                    assert error < np.abs(frame - wrong).mean()
    for s in range(1, metrics["k"] + 1):
        assert (smoke.output_dir / "figures" / f"{run}__landmarks_strategy{s}.png").is_file()
    # The ablation's first row is the notebook's own setting.
    ablation = pd.DataFrame(metrics["ablation"])
    own = ablation[(ablation["labels"] == "clusters") & (ablation["smoothing"] == 0.5)]
    assert own["n_critical"].tolist() == [len(critical)]


@pytest.mark.slow  # a smoke run outside DEFAULT_SMOKE_RUNS (tests/conftest.py)
def test_socialnav_landmarks_notebook(smoke):
    metrics = smoke.metrics("landmarks_socialnav")
    tables = _tables(smoke, "landmarks_socialnav")
    assert metrics["policies"] == "members" and metrics["smoothing"] == 0.5
    assert metrics["k"] >= 2 and len(metrics["landmarks_per_strategy"]) == metrics["k"]
    check_definition_one_landmarks(tables, metrics["min_coverage"])
    summary, landmarks = tables["critical_states"], tables["landmarks"]
    scored = tables["scored_states"]
    above = scored["criticality"] > metrics["critical_threshold"]
    assert (scored["critical"] == (above & (scored["q_value"] <= 0.05))).all()
    assert (scored["n_clusters"] >= 2).all()
    for row in summary.itertuples():
        first = landmarks[(landmarks["strategy"] == row.strategy) & (landmarks["order"] == 1)]
        assert (first["kind"].iloc[0] == "critical") == bool(row.has_critical)
        if row.has_critical:
            assert row.criticality > metrics["critical_threshold"]
            assert first["coverage"].iloc[0] == pytest.approx(row.coverage)
    fps, freeze, stride = metrics["fps"], metrics["freeze_seconds"], metrics["frame_stride"]
    assert (fps, freeze, stride) == (2, 1.0, 5)
    trajectories = tables["trajectories"]
    for strategy, video in metrics["videos"].items():
        n_landmarks = metrics["landmarks_per_strategy"][int(strategy)]
        rep = trajectories[
            trajectories["representative"] & (trajectories["strategy"] == int(strategy))
        ]
        assert video["frames"] == len(range(0, int(rep["length"].iloc[0]), 5))  # every 5th state
        assert video["landmark_frames"] == video["frames"] + 2 * n_landmarks  # 1 s at 2 fps
    for captions in metrics["captions"].values():
        assert all(len(text.split()) < 15 for text in captions)
