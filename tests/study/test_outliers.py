"""The IQR rule: type-7 quartiles, values strictly outside the fences dropped, fences kept."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from stratexplain.study import iqr_fences, outlier_table, remove_outliers_iqr


def test_hand_made_example_with_a_value_on_the_fence():
    # 1..8: type-7 quartiles Q1 = 1 + 0.25 * 7 = 2.75, Q3 = 1 + 0.75 * 7 = 6.25, IQR = 3.5,
    # fences 2.75 - 5.25 = -2.5 and 6.25 + 5.25 = 11.5.
    assert iqr_fences([1, 2, 3, 4, 5, 6, 7, 8]) == (-2.5, 11.5)
    # [0..8, 22]: h(0.25) = 3.25 -> Q1 = 2.25, h(0.75) = 7.75 -> Q3 = 6.75, IQR = 4.5,
    # fences -4.5 and 13.5: only 22 is outside.
    y = [0, 1, 2, 3, 4, 5, 6, 7, 8, 22]
    assert iqr_fences(y) == (-4.5, 13.5)
    assert remove_outliers_iqr(pd.DataFrame({"y": y}), "y")["y"].tolist() == y[:-1]
    # [0, 0, 0, 0, 4]: IQR = 0, both fences are 0: the zeros lie on them (kept), 4 is outside.
    assert remove_outliers_iqr(pd.DataFrame({"y": [0.0, 0, 0, 0, 4]}), "y")["y"].tolist() == [
        0,
        0,
        0,
        0,
    ]
    # [1, 2, 3, 4, 7]: Q1 = 2, Q3 = 4, IQR = 2, upper fence 7: the 7 sits on it and is kept,
    # 7.01 would not be.
    assert iqr_fences([1, 2, 3, 4, 7]) == (-1.0, 7.0)
    assert remove_outliers_iqr(pd.DataFrame({"y": [1, 2, 3, 4, 7.0]}), "y")["y"].tolist() == [
        1,
        2,
        3,
        4,
        7,
    ]
    assert iqr_fences([1, 2, 3, 4, 7.01])[1] == pytest.approx(7.0)
    assert remove_outliers_iqr(pd.DataFrame({"y": [1, 2, 3, 4, 7.01]}), "y")["y"].tolist() == [
        1,
        2,
        3,
        4,
    ]


def test_quartiles_are_type_7():
    rng = np.random.default_rng(0)
    x = rng.normal(size=11)
    s = np.sort(x)

    # type 7 by hand: h = (n - 1) p, Q = s[floor h] + frac(h) (s[floor h + 1] - s[floor h])
    def q(p):
        h = (len(s) - 1) * p
        lo = int(np.floor(h))
        return s[lo] + (h - lo) * (s[min(lo + 1, len(s) - 1)] - s[lo])

    lower, upper = iqr_fences(x, k=2.0)
    assert lower == pytest.approx(q(0.25) - 2 * (q(0.75) - q(0.25)), rel=1e-12)
    assert upper == pytest.approx(q(0.75) + 2 * (q(0.75) - q(0.25)), rel=1e-12)
    pd_q = pd.Series(x).quantile([0.25, 0.75]).to_numpy()
    assert (lower, upper) == pytest.approx(
        (pd_q[0] - 2 * (pd_q[1] - pd_q[0]), pd_q[1] + 2 * (pd_q[1] - pd_q[0]))
    )


def test_per_group_fences_and_table():
    df = pd.DataFrame({
        "task": ["m"] * 9 + ["s"] * 5,
        "g": ["a"] * 5 + ["b"] * 4 + ["a"] * 5,
        "y": [1, 2, 3, 4, 20, 5, 5, 6, 6, 1, 2, 3, 4, 5],
    })  # fmt: skip
    kept = remove_outliers_iqr(df, "y", by="g")
    # pooled group a (m and s together): 1 2 3 4 20 1 2 3 4 5 -> Q1 = 2, Q3 = 4, upper 7: 20 dropped
    assert 20 not in kept["y"].tolist() and len(kept) == 13
    kept2 = remove_outliers_iqr(df, "y", by=["task", "g"])
    assert len(kept2) == 13 and list(kept2.index) == [i for i in df.index if i != 4]
    table = outlier_table(df, "y", by=["task", "g"])
    assert table[["task", "g", "n", "n_outliers"]].values.tolist() == [
        ["m", "a", 5, 1],
        ["m", "b", 4, 0],
        ["s", "a", 5, 0],
    ]
    assert table.loc[0, ["q1", "q3", "lower", "upper"]].tolist() == [2.0, 4.0, -1.0, 7.0]


def test_missing_values_are_kept_and_index_labels_may_repeat():
    df = pd.DataFrame({"y": [1, 2, 3, 4, 100, np.nan]}, index=[0, 0, 1, 1, 2, 2])
    kept = remove_outliers_iqr(df, "y")
    assert kept["y"].isna().sum() == 1 and 100 not in kept["y"].tolist() and len(kept) == 5


def test_k_changes_the_rule():
    df = pd.DataFrame({"y": [1, 2, 3, 4, 8.0]})  # upper fence 7 at k = 1.5, 10 at k = 3
    assert len(remove_outliers_iqr(df, "y", k=1.5)) == 4
    assert len(remove_outliers_iqr(df, "y", k=3)) == 5


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"dv": "z"}, "dv: got 'z'"),
        ({"dv": "s"}, "dv: got 's'; expected a numeric column of data"),
        ({"dv": "y", "by": "nope"}, "by: got 'nope'"),
        ({"dv": "y", "k": -1}, "k: got -1"),
    ],
)
def test_bad_arguments(kwargs, message):
    df = pd.DataFrame({"y": [1.0, 2, 3], "s": list("abc")})
    with pytest.raises(ValueError, match=message):
        remove_outliers_iqr(df, **kwargs)
