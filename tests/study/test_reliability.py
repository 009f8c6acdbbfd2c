"""Cronbach's alpha against pingouin, after reverse-coding."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pingouin as pg
import pytest

from stratexplain.study import (
    FLUENCY_COLUMNS,
    FLUENCY_REVERSED,
    cronbach_alpha,
    fluency_reliability,
    reverse_code,
    synthetic_study_data,
)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_matches_pingouin_on_the_reverse_coded_fluency_items(seed):
    data = synthetic_study_data(seed=seed)
    for task in ("maze", "socialnav"):
        items = data.loc[data["task"] == task, list(FLUENCY_COLUMNS)]
        ours = cronbach_alpha(items, reverse=FLUENCY_REVERSED).iloc[0]
        coded = reverse_code(items, FLUENCY_REVERSED)
        alpha, ci = pg.cronbach_alpha(data=coded, ci=0.95)
        assert ours["alpha"] == pytest.approx(alpha, rel=1e-10)
        # pingouin rounds its interval to 3 decimals
        assert ours["ci_low"] == pytest.approx(ci[0], abs=5e-4 + 1e-12)
        assert ours["ci_high"] == pytest.approx(ci[1], abs=5e-4 + 1e-12)
        assert ours["ci_low"] < ours["alpha"] < ours["ci_high"]
        assert (ours["n"], ours["k"]) == (len(items), 7)


def test_matches_pingouin_on_a_random_scale_and_by_hand():
    rng = np.random.default_rng(7)
    latent = rng.normal(size=30)
    items = pd.DataFrame({f"q{j}": latent + rng.normal(0, 1.0, 30) for j in range(5)})
    ours = cronbach_alpha(items, ci=0.9).iloc[0]
    alpha, ci = pg.cronbach_alpha(data=items, ci=0.9)
    assert ours["alpha"] == pytest.approx(alpha, rel=1e-10)
    assert (ours["ci_low"], ours["ci_high"]) == pytest.approx(tuple(ci), abs=5e-4 + 1e-12)
    x = items.to_numpy()
    k = x.shape[1]
    by_hand = k / (k - 1) * (1 - x.var(axis=0, ddof=1).sum() / x.sum(axis=1).var(ddof=1))
    assert ours["alpha"] == pytest.approx(by_hand, rel=1e-12)


def test_reverse_coding_is_needed_for_negatively_worded_items():
    data = synthetic_study_data(seed=0).query("task == 'maze'")
    items = data[list(FLUENCY_COLUMNS)]
    right = cronbach_alpha(items, reverse=FLUENCY_REVERSED)["alpha"].item()
    wrong = cronbach_alpha(items)["alpha"].item()
    assert right > 0.8 and wrong < right - 0.1


def test_listwise_deletion_and_errors():
    items = pd.DataFrame({"a": [1, 2, 3, np.nan, 5], "b": [1, 3, 3, 4, 5], "c": [2, 2, 4, 4, 5.0]})
    assert cronbach_alpha(items)["n"].item() == 4
    with pytest.raises(ValueError, match="items: got 1 column"):
        cronbach_alpha(items[["a"]])
    with pytest.raises(ValueError, match="ci: got 1.5"):
        cronbach_alpha(items, ci=1.5)
    with pytest.raises(ValueError, match="reverse: got 'z'"):
        cronbach_alpha(items, reverse=["z"])
    with pytest.raises(ValueError, match="items: got column 's'"):
        cronbach_alpha(items.assign(s=list("abcde")))


def test_fluency_reliability_per_task():
    rel = fluency_reliability(synthetic_study_data(seed=0))
    assert rel["task"].tolist() == ["maze", "socialnav"]
    assert list(rel.columns) == ["task", "n", "k", "alpha", "ci_low", "ci_high", "ci_level", "note"]
    assert (rel["note"] == "").all()


def test_answers_outside_the_likert_range_are_refused():
    import pandas as pd

    from stratexplain.study import cronbach_alpha

    items = pd.DataFrame({"a": [1, 2, 3, 4], "b": [2, 3, 30, 5], "c": [1, 3, 4, 5]})
    with pytest.raises(
        ValueError, match=r"row 2, column 'b'.*got 30; expected a Likert answer in 1..7"
    ):
        cronbach_alpha(items, reverse=["b"], likert_range=(1, 7))
