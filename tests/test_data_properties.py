"""Property-based round trips of TrajectoryDataset through .npz and long-format CSV files.

Random ragged datasets (random agents, features per agent, shared columns, labels, latents and
extras) must come back from both formats unchanged: bit for bit for every number, with the same
state columns, agent columns, labels and latents; from ``.npz`` also the extras (values and
dtypes) and the metadata. The long CSV holds no extras (see ``TrajectoryDataset.to_long_frame``).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from stratexplain.data import TrajectoryDataset, load_dataset

RESERVED = {"trajectory", "t", "agent", "strategy"}
FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
NAME = st.from_regex(r"[A-Za-z0-9][A-Za-z0-9_]{0,4}", fullmatch=True)
FEATURE = st.from_regex(r"[a-z][a-z0-9_]{0,4}", fullmatch=True).filter(lambda s: s not in RESERVED)
SETTINGS = settings(
    max_examples=50,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def extra_arrays(n: int) -> st.SearchStrategy[np.ndarray]:
    dtype = st.sampled_from(["bool", "int64", "float64", "U"])

    def array(kind: str) -> st.SearchStrategy[np.ndarray]:
        shape = hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=3).map(
            lambda s: (n, *s)
        )
        if kind == "U":
            text = st.text(alphabet=st.characters(codec="utf-8", exclude_characters="\x00"))
            return hnp.arrays(np.dtype("U6"), shape, elements=text.map(lambda s: s[:6]))
        elements = FINITE if kind == "float64" else None
        return hnp.arrays(np.dtype(kind), shape, elements=elements)

    return dtype.flatmap(array)


@st.composite
def datasets(draw: st.DrawFn) -> TrajectoryDataset:
    agents = draw(st.lists(NAME, min_size=1, max_size=3, unique=True))
    features = draw(st.lists(FEATURE, min_size=1, max_size=3, unique=True))
    # each agent has a subset of the features, in their shared order
    owned = [[f for f in features if draw(st.booleans())] for _ in agents]
    shared = draw(st.lists(FEATURE, max_size=2, unique=True))
    columns = [f"{a}.{f}" for a, fs in zip(agents, owned, strict=True) for f in fs] + shared
    if not columns:
        columns = [f"{agents[0]}.{features[0]}"]
    n = draw(st.integers(1, 5))
    lengths = draw(st.lists(st.integers(1, 6), min_size=n, max_size=n))
    trajectories = [
        draw(hnp.arrays(np.float64, (length, len(columns)), elements=FINITE)) for length in lengths
    ]
    q = draw(st.integers(1, 3))
    latents = draw(hnp.arrays(np.float64, (n, q), elements=FINITE))
    labels = draw(st.none() | st.lists(st.integers(-3, 10**6), min_size=n, max_size=n))
    keys = draw(st.lists(FEATURE, max_size=2, unique=True))
    extras = {key: draw(extra_arrays(n)) for key in keys}
    metadata = draw(st.dictionaries(FEATURE, st.integers() | st.text(max_size=5), max_size=2))
    return TrajectoryDataset(
        trajectories=trajectories,
        latents=latents,
        agents=agents,
        state_columns=columns,
        labels=labels,
        extras=extras,
        metadata=metadata,
    )


def assert_same(back: TrajectoryDataset, ds: TrajectoryDataset) -> None:
    assert back.agents == ds.agents
    assert back.state_columns == ds.state_columns
    assert back.agent_columns == ds.agent_columns
    assert back.lengths.tolist() == ds.lengths.tolist()
    for a, b in zip(back.trajectories, ds.trajectories, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(back.latents, ds.latents)
    assert (back.labels is None) == (ds.labels is None)
    if ds.labels is not None:
        np.testing.assert_array_equal(back.labels, ds.labels)


@SETTINGS
@given(ds=datasets())
def test_npz_round_trip_keeps_everything(ds: TrajectoryDataset) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        back = load_dataset(ds.save(Path(tmp) / "d.npz"))
    assert_same(back, ds)
    assert set(back.extras) == set(ds.extras)
    for key, value in ds.extras.items():
        assert back.extras[key].dtype == value.dtype and back.extras[key].shape == value.shape
        np.testing.assert_array_equal(back.extras[key], value)
    assert back.metadata == ds.metadata


# found by this test: the first agent has only a later feature, so the features' shared order
# is not their order of first appearance
AGENT_WITH_A_LATER_FEATURE = TrajectoryDataset(
    trajectories=[np.zeros((1, 3))],
    latents=np.zeros((1, 1)),
    agents=("0", "1", "2"),
    state_columns=("1.a0", "2.a", "2.a0"),
)


@SETTINGS
@given(ds=datasets())
@example(ds=AGENT_WITH_A_LATER_FEATURE)
def test_long_csv_round_trip_keeps_states_latents_and_labels(ds: TrajectoryDataset) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        back = load_dataset(ds.to_long_csv(Path(tmp) / "d.csv"))
    assert_same(back, ds)
    assert back.metadata["trajectory_ids"] == list(range(len(ds)))
