"""TrajectoryDataset: construction, validation, npz and CSV io."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stratexplain.data import (
    TrajectoryDataset,
    load_dataset,
    resample_trajectory,
    resampled_latents,
    synthetic_dataset,
)


def make(**overrides):
    kwargs = dict(
        trajectories=[np.arange(6.0).reshape(3, 2), np.arange(10.0).reshape(5, 2)],
        latents=np.eye(2),
        agents=("A", "B"),
        state_columns=("A.x", "B.x"),
    )
    kwargs.update(overrides)
    return TrajectoryDataset(**kwargs)


def test_views():
    ds = make(labels=[1, 0], extras={"ok": np.array([True, False])}, metadata={"task": "t"})
    assert len(ds) == 2
    assert ds.lengths.tolist() == [3, 5]
    assert ds.state_dim == 2 and ds.latent_dim == 2
    assert ds.agent_columns == {"A": (0,), "B": (1,)}
    np.testing.assert_array_equal(ds.agent_states(1, "B")[:, 0], [1, 3, 5, 7, 9])
    sub = ds.subset([1])
    assert len(sub) == 1 and sub.labels.tolist() == [0] and sub.extras["ok"].tolist() == [False]
    assert ds.summary()["length"].tolist() == [3, 5]


def test_arrays_are_read_only():
    ds = make()
    with pytest.raises(ValueError):
        ds.trajectories[0][0, 0] = 5.0
    with pytest.raises(ValueError):
        ds.latents[0, 0] = 5.0


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"trajectories": []}, "trajectories"),
        ({"trajectories": [np.zeros((3, 3)), np.zeros((2, 2))]}, r"trajectories\[0\]"),
        ({"trajectories": [np.zeros((3, 2)), np.zeros((0, 2))]}, r"trajectories\[1\]"),
        (
            {"trajectories": [np.zeros((3, 2)), np.full((2, 2), np.nan)]},
            r"trajectories\[1\].*non-finite",
        ),
        (
            {"trajectories": [np.zeros((3, 2)), np.full((2, 2), np.inf)]},
            r"trajectories\[1\].*non-finite",
        ),
        ({"latents": np.eye(3)}, "latents: got 3 latent vectors; expected one per trajectory"),
        ({"latents": np.array([[0.0, np.nan], [1, 1]])}, "latents.*non-finite"),
        ({"latents": np.zeros((2, 0))}, "latents"),
        ({"labels": [0, 1, 2]}, "labels"),
        ({"labels": [0.5, 1.0]}, "labels"),
        ({"agents": ()}, "agents"),
        ({"agents": ("A", "A")}, "agents"),
        ({"state_columns": ("A.x",)}, "trajectories"),
        ({"agent_columns": {"C": (0,)}}, "agent_columns: got unknown agent 'C'"),
        ({"agent_columns": {"A": (5,)}}, "agent_columns"),
        ({"extras": {"flag": np.zeros(3)}}, "extras"),
        ({"metadata": {"x": object()}}, "metadata"),
    ],
)
def test_validation_errors_name_field_value_and_expectation(overrides, field):
    with pytest.raises(ValueError, match=field) as info:
        make(**overrides)
    assert "expected" in str(info.value)


def test_npz_roundtrip(tmp_path):
    ds = make(labels=[1, 0], extras={"ok": np.array([True, False])}, metadata={"task": "t"})
    path = ds.save(tmp_path / "ds.npz")
    back = TrajectoryDataset.load(path)
    assert back.agents == ds.agents and back.state_columns == ds.state_columns
    for a, b in zip(back.trajectories, ds.trajectories, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.latents, ds.latents)
    np.testing.assert_array_equal(back.labels, ds.labels)
    np.testing.assert_array_equal(back.extras["ok"], [True, False])
    assert back.metadata == {"task": "t"}
    assert [p.name for p in tmp_path.iterdir()] == ["ds.npz"], "no temporary file left behind"


def test_save_refuses_other_suffix_and_load_refuses_missing(tmp_path):
    with pytest.raises(ValueError, match="path.*'.npz'"):
        make().save(tmp_path / "ds.bin")
    with pytest.raises(ValueError, match="path"):
        TrajectoryDataset.load(tmp_path / "absent.npz")


def test_failed_save_leaves_previous_file_intact(tmp_path, monkeypatch):
    path = make().save(tmp_path / "ds.npz")
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(RuntimeError):
        make(latents=np.ones((2, 2))).save(path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["ds.npz"]


def test_long_csv_roundtrip(tmp_path):
    ds = synthetic_dataset(n_per_strategy=3, n_strategies=2, seed=3)
    path = ds.to_long_csv(tmp_path / "long.csv")
    frame = pd.read_csv(path)
    assert list(frame.columns[:3]) == ["trajectory", "t", "agent"]
    back = TrajectoryDataset.from_long_csv(path, features=["x", "y"], label_column="strategy")
    assert back.state_columns == ds.state_columns
    for a, b in zip(back.trajectories, ds.trajectories, strict=True):
        np.testing.assert_allclose(a, b)
    np.testing.assert_array_equal(back.labels, ds.labels)
    np.testing.assert_allclose(back.latents, ds.latents)


def long_frame():
    return pd.DataFrame(
        {
            "trajectory": [0, 0, 0, 0, 1, 1],
            "t": [0, 0, 1, 1, 0, 0],
            "agent": ["H", "R", "H", "R", "H", "R"],
            "x": [0.0, 1.0, 0.5, 1.5, 2.0, 3.0],
        }
    )


def test_long_frame_builds_joint_states():
    ds = TrajectoryDataset.from_long_frame(long_frame(), latents=np.zeros((2, 1)))
    assert ds.agents == ("H", "R") and ds.state_columns == ("H.x", "R.x")
    np.testing.assert_array_equal(ds.trajectories[0], [[0.0, 1.0], [0.5, 1.5]])
    assert ds.lengths.tolist() == [2, 1]


def test_long_frame_errors():
    frame = long_frame()
    with pytest.raises(ValueError, match=r"agent: got unknown agent\(s\) \['R'\]"):
        TrajectoryDataset.from_long_frame(frame, agents=["H"])
    with pytest.raises(ValueError, match="columns"):
        TrajectoryDataset.from_long_frame(frame.drop(columns="agent"))
    missing = frame.drop(index=3)
    with pytest.raises(ValueError, match="R.x.*trajectory 0, t = 1"):
        TrajectoryDataset.from_long_frame(missing)
    dup = pd.concat([frame, frame.iloc[[0]]])
    with pytest.raises(ValueError, match="repeated"):
        TrajectoryDataset.from_long_frame(dup)
    with pytest.raises(ValueError, match="frame: got an empty table"):
        TrajectoryDataset.from_long_frame(frame.iloc[:0])
    text = frame.assign(x=frame["x"].astype(str) + "m")
    with pytest.raises(ValueError, match="features"):
        TrajectoryDataset.from_long_frame(text)
    with pytest.raises(ValueError, match="latents: got 1 latent vectors"):
        TrajectoryDataset.from_long_frame(frame, latents=np.zeros((1, 2)))


def test_resampling_is_time_normalised():
    traj = np.array([[0.0, 0.0], [1.0, 10.0], [2.0, 20.0]])
    np.testing.assert_allclose(resample_trajectory(traj, 5)[:, 0], [0, 0.5, 1, 1.5, 2])
    short = np.array([[0.0], [2.0]])
    latents = resampled_latents([traj, np.c_[short, short]], n_points=3, columns=[0])
    np.testing.assert_allclose(latents, [[0, 1, 2], [0, 1, 2]])
    with pytest.raises(ValueError, match="n_points"):
        resample_trajectory(traj, 1)


def test_synthetic_dataset_is_seeded():
    a, b = synthetic_dataset(seed=4), synthetic_dataset(seed=4)
    np.testing.assert_array_equal(a.latents, b.latents)
    assert not np.array_equal(a.latents, synthetic_dataset(seed=5).latents)
    assert np.bincount(a.labels).tolist() == [30, 30, 30]
    with pytest.raises(ValueError, match="n_strategies"):
        synthetic_dataset(n_strategies=0)


def test_load_dataset_dispatch(tmp_path):
    ds = synthetic_dataset(n_per_strategy=2, n_strategies=2)
    assert len(load_dataset("synthetic", n_per_strategy=2, n_strategies=2)) == 4
    assert len(load_dataset(ds.save(tmp_path / "d.npz"))) == 4
    assert len(load_dataset(ds.to_long_csv(tmp_path / "d.csv"))) == 4
    with pytest.raises(ValueError, match="source"):
        load_dataset(tmp_path / "d.parquet")
