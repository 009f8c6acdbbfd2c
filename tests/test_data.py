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
    with pytest.raises(ValueError, match="rows: got no row for agent 'R' at trajectory 0, t = 1"):
        TrajectoryDataset.from_long_frame(missing)
    hole = frame.assign(x=[0.0, 1.0, 0.5, np.nan, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"column 'x': got an empty or NaN cell for agent 'R' at "
                       r"trajectory 0, t = 1 \(row 3\)"):  # fmt: skip
        TrajectoryDataset.from_long_frame(hole)
    dup = pd.concat([frame, frame.iloc[[0]]])
    with pytest.raises(ValueError, match="repeated"):
        TrajectoryDataset.from_long_frame(dup)
    with pytest.raises(ValueError, match="frame: got an empty table"):
        TrajectoryDataset.from_long_frame(frame.iloc[:0])
    text = frame.assign(x=frame["x"].astype(str) + "m")
    with pytest.raises(ValueError, match=r"column 'x': got '0.0m' in row 0; expected numbers"):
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


# ---------------------------------------------------------------- CSV ingestion


def assert_same_dataset(back, ds, extras=True):
    assert back.agents == ds.agents
    assert back.state_columns == ds.state_columns
    assert back.agent_columns == ds.agent_columns
    assert len(back) == len(ds)
    for a, b in zip(back.trajectories, ds.trajectories, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.latents, ds.latents)
    if ds.labels is None:
        assert back.labels is None
    else:
        np.testing.assert_array_equal(back.labels, ds.labels)
    if extras:
        assert set(back.extras) == set(ds.extras)
        for key, value in ds.extras.items():
            assert back.extras[key].dtype == value.dtype
            np.testing.assert_array_equal(back.extras[key], value)


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_load_dataset_round_trip_keeps_states_latents_and_labels(tmp_path, suffix):
    ds = synthetic_dataset(n_per_strategy=3, n_strategies=2, seed=3)
    # latents that resampling the CSV could not recreate: the CSV must carry them
    ds = ds.with_latents(np.random.default_rng(0).normal(size=(len(ds), 3)))
    path = tmp_path / f"d{suffix}"
    ds.to_long_csv(path) if suffix == ".csv" else ds.save(path)
    back = load_dataset(path)
    assert_same_dataset(back, ds, extras=False)
    assert not any(c.endswith(".strategy") for c in back.state_columns)


def test_csv_labels_never_become_state_features(tmp_path):
    ds = synthetic_dataset(n_per_strategy=2, n_strategies=2, seed=1)
    path = ds.to_long_csv(tmp_path / "d.csv")
    unlabelled = TrajectoryDataset.from_long_csv(path, label_column=None)
    assert unlabelled.state_columns == ("A.x", "A.y", "B.x", "B.y")
    assert unlabelled.labels is None
    frame = pd.read_csv(path).rename(columns={"strategy": "group"})
    grouped = TrajectoryDataset.from_long_frame(frame, label_column="group")
    assert grouped.state_columns == ds.state_columns
    np.testing.assert_array_equal(grouped.labels, ds.labels)


def test_csv_text_cell_names_the_column_and_line(tmp_path):
    path = synthetic_dataset(n_per_strategy=2, n_strategies=1).to_long_csv(tmp_path / "d.csv")
    lines = path.read_text().splitlines()
    cells = lines[6].split(",")
    cells[3] = "3.0m"  # the x column of the sixth data row
    lines[6] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(
        ValueError, match=r"d.csv': column 'x': got '3.0m' in line 7; expected numbers"
    ):
        load_dataset(path)


def test_csv_gap_in_time_names_the_trajectory(tmp_path):
    ds = synthetic_dataset(n_per_strategy=2, n_strategies=1, seed=2)
    frame = ds.to_long_frame()
    gappy = frame[~((frame["trajectory"] == 1) & (frame["t"] == 4))]
    path = tmp_path / "gap.csv"
    gappy.to_csv(path, index=False)
    with pytest.raises(
        ValueError, match=r"t: got a gap in trajectory 1 \(t = 3 is followed by t = 5\)"
    ):
        load_dataset(path)
    with pytest.raises(ValueError, match=r"column 't': got 0.5 in row 1; expected integer"):
        TrajectoryDataset.from_long_frame(long_frame().assign(t=[0, 0.5, 1, 1, 0, 0]))


def test_long_frame_latent_and_label_errors():
    frame = long_frame().assign(**{"latent.0": [1.0, np.nan, 2.0, np.nan, 3.0, np.nan]})
    with pytest.raises(ValueError, match=r"column 'latent.0': got several values in trajectory 0"):
        TrajectoryDataset.from_long_frame(frame)
    ok = frame.assign(**{"latent.0": [1.0, np.nan, np.nan, 1.0, 3.0, np.nan]})
    assert TrajectoryDataset.from_long_frame(ok).latents.tolist() == [[1.0], [3.0]]
    with pytest.raises(ValueError, match=r"latent columns \['latent.1'\]"):
        TrajectoryDataset.from_long_frame(long_frame().assign(**{"latent.1": 1.0}))
    with pytest.raises(ValueError, match=r"column 'strategy': got several values in trajectory 0"):
        TrajectoryDataset.from_long_frame(long_frame().assign(strategy=[0, 0, 1, 1, 2, 2]))
    with pytest.raises(ValueError, match=r"column 'strategy': got 'left' in row 0"):
        TrajectoryDataset.from_long_frame(long_frame().assign(strategy="left"))


def test_shared_columns_agent_specific_features_and_odd_agent_names_survive_csv(tmp_path):
    rng = np.random.default_rng(5)
    ds = TrajectoryDataset(
        trajectories=[rng.normal(size=(4, 4)), rng.normal(size=(2, 4))],
        latents=rng.normal(size=(2, 2)),
        agents=("NA", "robot"),
        state_columns=("NA.x", "NA.grip", "robot.x", "door"),
        labels=[3, 1],
    )
    back = load_dataset(ds.to_long_csv(tmp_path / "d.csv"))
    assert_same_dataset(back, ds, extras=False)
    assert back.agent_columns == {"NA": (0, 1), "robot": (2,)}


def test_long_format_refuses_column_orders_it_cannot_read_back(tmp_path):
    interleaved = make(state_columns=("B.x", "A.x"))
    with pytest.raises(
        ValueError, match=r"state_columns: got \['B.x', 'A.x'\]; expected the order"
    ):
        interleaved.to_long_csv(tmp_path / "d.csv")
    reserved = make(state_columns=("A.t", "B.t"))
    with pytest.raises(ValueError, match="feature name 't' is reserved"):
        reserved.to_long_frame()
    assert not (tmp_path / "d.csv").exists()


# ---------------------------------------------------------------- npz files


def rewrite_npz(src, dst, **changes):
    with np.load(src) as archive:
        arrays = {k: archive[k] for k in archive.files}
    arrays.update(changes)
    np.savez(dst, **{k: v for k, v in arrays.items() if v is not None})
    return dst


def header_of(path):
    import json

    with np.load(path) as archive:
        return json.loads(str(archive["header"]))


def test_unreadable_npz_files_are_value_errors_naming_the_file(tmp_path):
    import json

    good = make(labels=[0, 1]).save(tmp_path / "good.npz")
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    text = tmp_path / "text.npz"
    text.write_text("trajectory,t,agent,x\n0,0,A,1.0\n")
    npy = tmp_path / "array.npz"
    with open(npy, "wb") as fh:
        np.save(fh, np.arange(3))
    header = header_of(good)
    no_agents = rewrite_npz(
        good, tmp_path / "no_agents.npz",
        header=np.array(json.dumps({k: v for k, v in header.items() if k != "agents"})),
    )  # fmt: skip
    future = rewrite_npz(
        good, tmp_path / "future.npz", header=np.array(json.dumps({**header, "format_version": 2}))
    )
    garbled = rewrite_npz(good, tmp_path / "garbled.npz", header=np.array("{not json"))
    no_states = rewrite_npz(good, tmp_path / "no_states.npz", states=None)
    bad_lengths = rewrite_npz(good, tmp_path / "bad_lengths.npz", lengths=np.array([3, -1, 6]))
    cases = [
        (truncated, "truncated.npz': got a truncated or corrupt archive"),
        (text, "text.npz': got content that is not a .npz archive"),
        (npy, r"array.npz': got a single .npy array of shape \(3,\)"),
        (no_agents, r"no_agents.npz': got a header without \['agents'\]"),
        (future, "future.npz': format_version: got 2; expected 1"),
        (garbled, "garbled.npz': got a header that is not a JSON object"),
        (no_states, r"no_states.npz': got an archive without the arrays \['states'\]"),
        (bad_lengths, "bad_lengths.npz': got lengths"),
    ]
    for path, message in cases:
        with pytest.raises(ValueError, match=message) as info:
            TrajectoryDataset.load(path)
        assert "expected" in str(info.value), path.name
        with pytest.raises(ValueError, match=path.name):
            load_dataset(path)


def test_invalid_dataset_in_a_file_names_the_file(tmp_path):
    good = make().save(tmp_path / "good.npz")
    wrong = rewrite_npz(good, tmp_path / "wrong.npz", latents=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="wrong.npz': latents: got 3 latent vectors"):
        TrajectoryDataset.load(wrong)


def test_save_refuses_object_extras_instead_of_writing_an_unreadable_file(tmp_path):
    ds = make(extras={"who": np.array([{"a": 1}, None], dtype=object)})
    with pytest.raises(ValueError, match=r"extras\['who'\]: got an array of dtype object"):
        ds.save(tmp_path / "d.npz")
    assert list(tmp_path.iterdir()) == []
    strings = make(extras={"who": np.array(["left", "right"])}).save(tmp_path / "s.npz")
    assert TrajectoryDataset.load(strings).extras["who"].tolist() == ["left", "right"]
