"""The study-data schema: every validation error names the row and the column."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stratexplain.study import (
    FLUENCY_COLUMNS,
    FLUENCY_REVERSED,
    MEASURES,
    STUDY_DESIGN,
    fluency_score,
    is_synthetic,
    load_study_data,
    study_design,
    study_schema,
    synthetic_study_data,
    validate_study_data,
)

from .conftest import DATA


@pytest.fixture(scope="module")
def good() -> pd.DataFrame:
    return synthetic_study_data(seed=3)


def test_valid_data_passes_and_keeps_attrs(good):
    clean = validate_study_data(good)
    assert clean.attrs["synthetic"] is True
    assert clean.shape == good.shape
    assert clean["strategy_adherence"].isna().sum() == 15  # the no-explanation rows


@pytest.mark.parametrize(
    ("column", "value", "expected"),
    [
        ("condition", "slides", "one of \\['landmark_images'"),
        ("task", "kitchen", "one of \\['maze', 'socialnav'\\]"),
        ("task_duration_first_game", "fast", "a number or an empty cell"),
        ("strategies_explored", "3 or 4", "a number or an empty cell"),
        ("new_partner_duration", -4.0, "a non-negative number"),
        ("fluency_3", 8, "a Likert answer in 1..7"),
        ("fluency_5", 0, "a Likert answer in 1..7"),
        ("fluency_2", 4.5, "a whole Likert answer"),
        ("fluency_7", "agree", "a number or an empty cell"),
        ("participant", "", "a non-empty participant id"),
        ("task_duration_first_game", np.inf, "a finite number"),
    ],
)
def test_each_bad_value_names_row_and_column(good, column, value, expected):
    bad = good.copy()
    bad[column] = bad[column].astype(object)
    bad.at[17, column] = value
    with pytest.raises(
        ValueError, match=f"data: row 17, column '{column}': got .*; expected {expected}"
    ):
        validate_study_data(bad)


@pytest.mark.parametrize(
    "column", ["condition", "task", "participant", "strategy_adherence", "fluency_4"]
)
def test_missing_column(good, column):
    with pytest.raises(ValueError, match=f"data: missing column\\(s\\) \\['{column}'\\]"):
        validate_study_data(good.drop(columns=column))


def test_duplicate_participant_in_a_task(good):
    bad = pd.concat([good, good.iloc[[5]]])
    with pytest.raises(
        ValueError, match="row 5, column 'participant'.*listed twice for task 'maze'"
    ):
        validate_study_data(bad)


def test_not_a_frame():
    with pytest.raises(ValueError, match="data: got 'list'"):
        validate_study_data([1, 2])


def test_fluency_score_reverse_codes_the_negative_items(good):
    items = good[list(FLUENCY_COLUMNS)].to_numpy(float)
    coded = items.copy()
    for col in FLUENCY_REVERSED:
        j = FLUENCY_COLUMNS.index(col)
        coded[:, j] = 8 - coded[:, j]
    np.testing.assert_allclose(fluency_score(good).to_numpy(), coded.mean(axis=1))
    np.testing.assert_allclose(
        validate_study_data(good.drop(columns="subjective_fluency"))["subjective_fluency"],
        coded.mean(axis=1),
    )
    assert set(FLUENCY_REVERSED) == {"fluency_4", "fluency_6"}


def test_a_given_fluency_score_must_be_on_the_scale(good):
    bad = good.copy()
    bad.at[2, "subjective_fluency"] = 7.5
    with pytest.raises(ValueError, match="row 2, column 'subjective_fluency'"):
        validate_study_data(bad)


def test_load_reports_rows_and_reads_the_synthetic_marker(tmp_path, good):
    path = tmp_path / "study.csv"  # the name says nothing: the content marks it synthetic
    good.to_csv(path, index=False)
    loaded = load_study_data(path)
    assert loaded.attrs["synthetic"] is True and loaded["synthetic"].all()
    pd.testing.assert_frame_equal(
        loaded.reset_index(drop=True), good.reset_index(drop=True), check_dtype=False
    )
    real = tmp_path / "real.csv"
    frame = pd.read_csv(path)
    frame.loc[9, "fluency_1"] = 9
    frame.to_csv(real, index=False)
    with pytest.raises(ValueError, match="row 9, column 'fluency_1': got 9.0"):
        load_study_data(real)
    with pytest.raises(ValueError, match="path: got"):
        load_study_data(tmp_path / "absent.csv")


def real_study(good):
    """Study data as a lab would collect it: its own ids, no synthetic marker."""
    ids = {p: f"P{i:03d}" for i, p in enumerate(good["participant"].unique())}
    return good.drop(columns="synthetic").assign(participant=good["participant"].map(ids))


@pytest.mark.parametrize("name", ["study_synthetic.csv", "synthetic.csv", "SYNTHETIC_pilot.csv"])
def test_a_real_file_named_synthetic_is_not_marked_synthetic(tmp_path, good, name):
    path = tmp_path / name
    real_study(good).to_csv(path, index=False)
    loaded = load_study_data(path)
    assert loaded.attrs["synthetic"] is False
    assert not is_synthetic(loaded)


def test_the_synthetic_column_must_be_one_boolean(tmp_path, good):
    real = real_study(good)
    marked = real.assign(synthetic=False)
    assert validate_study_data(marked).attrs.get("synthetic") is False
    mixed = real.assign(synthetic=[True] * 10 + [False] * (len(real) - 10))
    with pytest.raises(
        ValueError, match=r"row 10, column 'synthetic': got False; expected True, as on the first"
    ):
        validate_study_data(mixed)
    odd = real.assign(synthetic="maybe")
    odd.to_csv(tmp_path / "odd.csv", index=False)
    with pytest.raises(ValueError, match=r"row 0, column 'synthetic': got 'maybe'; expected True"):
        load_study_data(tmp_path / "odd.csv")


def test_schema_documents_every_column():
    schema = study_schema()
    for column in ["participant", "task", "condition", *MEASURES, *FLUENCY_COLUMNS]:
        assert column in set(schema["column"]), column
    assert set(schema["part"]) >= {"P1", "P2", "P3"}


def test_design_constant_matches_the_shipped_reference_copy():
    shipped = pd.read_csv(DATA / "study_design.csv")
    pd.testing.assert_frame_equal(study_design(), shipped)
    assert sum(STUDY_DESIGN["maze"].values()) == sum(STUDY_DESIGN["socialnav"].values()) == 43
