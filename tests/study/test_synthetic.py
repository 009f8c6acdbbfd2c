"""Synthetic study data: seeded, labelled, the paper's group sizes, valid under the schema."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stratexplain.study import (
    FLUENCY_COLUMNS,
    analyse_measures,
    default_synthetic_model,
    is_synthetic,
    load_study_data,
    save_synthetic_study_data,
    synthetic_study_data,
    validate_study_data,
)

from .conftest import DATA


def test_same_seed_same_data_other_seed_other_data():
    a, b, c = (
        synthetic_study_data(seed=5),
        synthetic_study_data(seed=5),
        synthetic_study_data(seed=6),
    )
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(c)


def test_group_sizes_are_the_study_design():
    design = pd.read_csv(DATA / "study_design.csv")
    sizes = synthetic_study_data(seed=0).groupby(["task", "condition"]).size()
    for r in design.itertuples(index=False):
        assert sizes[(r.task, r.condition)] == r.participants_after_exclusion


def test_labelled_synthetic_and_valid():
    data = synthetic_study_data(seed=0)
    assert data.attrs["synthetic"] is True and is_synthetic(data)
    assert data["participant"].str.startswith("synthetic_p").all()
    validate_study_data(data)
    # a participant keeps their condition in both tasks
    assert (data.groupby("participant")["condition"].nunique() == 1).all()
    assert data.loc[data["condition"] == "no_explanation", "strategy_adherence"].isna().all()
    assert data.loc[data["condition"] != "no_explanation", "strategy_adherence"].notna().all()
    # counts in their possible range: maze 4 strategies (3 part-2 games), social nav 3
    maze, nav = data[data["task"] == "maze"], data[data["task"] == "socialnav"]
    assert (
        maze["strategies_explored"].between(1, 4).all()
        and nav["strategies_explored"].between(1, 3).all()
    )
    assert (
        maze["strategy_adherence"].dropna().between(0, 3).all()
        and nav["strategy_adherence"].dropna().between(0, 2).all()
    )
    assert np.isin(data[list(FLUENCY_COLUMNS)].to_numpy(), np.arange(1, 8)).all()


def test_the_shipped_synthetic_file_is_seed_0(tmp_path):
    shipped = load_study_data(DATA / "study_synthetic_seed0.csv")
    assert shipped.attrs["synthetic"] is True and is_synthetic(shipped)
    # marked by its content: under any name it loads as synthetic, and it is what the generator
    # writes, byte for byte
    regenerated = save_synthetic_study_data(tmp_path / "copy.csv", seed=0)
    assert regenerated.read_bytes() == (DATA / "study_synthetic_seed0.csv").read_bytes()
    assert load_study_data(regenerated).attrs["synthetic"] is True
    pd.testing.assert_frame_equal(
        shipped, synthetic_study_data(seed=0), check_dtype=False, check_exact=False, rtol=1e-9
    )


def test_model_parameters_drive_the_means():
    model = default_synthetic_model()
    sel = (model["task"] == "maze") & (model["measure"] == "task_duration_first_game")
    big = model.loc[sel].assign(mean=[30.0, 30.0, 30.0, 300.0], sd=1.0)
    data = synthetic_study_data(seed=1, model=big)
    means = data[data["task"] == "maze"].groupby("condition")["task_duration_first_game"].mean()
    assert means["no_explanation"] == pytest.approx(300, rel=0.02)
    assert means["videos"] == pytest.approx(30, rel=0.02)


def test_default_effects_resemble_the_reported_ones():
    """Averaged over seeds, the large reported effects come out large and the null ones small."""
    eta = np.mean(
        [analyse_measures(synthetic_study_data(seed=s))["eta2"].to_numpy() for s in range(6)],
        axis=0,
    )
    results = analyse_measures(synthetic_study_data(seed=0))[["task", "measure"]].assign(eta2=eta)
    big = results.set_index(["task", "measure"])["eta2"]
    assert big[("socialnav", "task_duration_first_game")] > 0.5
    assert big[("maze", "strategies_explored")] > 0.25
    assert big[("socialnav", "strategy_adherence")] < 0.15


def test_custom_design_and_bad_arguments():
    data = synthetic_study_data(seed=0, design={"maze": {"videos": 3, "no_explanation": 4}})
    assert data.groupby("condition").size().to_dict() == {"no_explanation": 4, "videos": 3}
    with pytest.raises(ValueError, match="design: got condition 'slides'"):
        synthetic_study_data(design={"maze": {"slides": 3}})
    with pytest.raises(ValueError, match="seed: got 1.5"):
        synthetic_study_data(seed=1.5)
    with pytest.raises(ValueError, match="model: got"):
        synthetic_study_data(model=pd.DataFrame({"mean": [1]}))
