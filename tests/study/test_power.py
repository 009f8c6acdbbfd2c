"""Power analysis: eta squared to Cohen's f, sample sizes from statsmodels' FTestAnovaPower."""

from __future__ import annotations

import numpy as np
import pytest
from statsmodels.stats.power import FTestAnovaPower

from stratexplain.study import (
    anova_sample_size,
    eta2_to_cohens_f,
    load_reported_statistics,
    power_table,
)

from .conftest import DATA


def test_cohens_f():
    assert eta2_to_cohens_f(0.2) == pytest.approx(0.5)
    assert eta2_to_cohens_f(0.0) == 0.0
    np.testing.assert_allclose(eta2_to_cohens_f(np.array([0.5, 0.1])), [1.0, np.sqrt(1 / 9)])
    with pytest.raises(ValueError, match="eta2: got 1.0"):
        eta2_to_cohens_f(1.0)


def test_sample_size_is_the_smallest_equal_group_size_with_enough_power():
    engine = FTestAnovaPower()
    for eta2, k in [(0.25, 4), (0.30, 3), (0.14, 4), (0.67, 4)]:
        res = anova_sample_size(eta2, k)
        f = np.sqrt(eta2 / (1 - eta2))
        n = res["n_per_group"]
        assert engine.power(effect_size=f, nobs=n * k, alpha=0.05, k_groups=k) >= 0.8
        assert engine.power(effect_size=f, nobs=(n - 1) * k, alpha=0.05, k_groups=k) < 0.8
        assert res["n_total"] == pytest.approx(
            engine.solve_power(effect_size=f, nobs=None, alpha=0.05, power=0.8, k_groups=k),
            rel=1e-8,
        )


def test_power_table_of_the_reported_effects():
    table = power_table(load_reported_statistics(DATA / "reported_statistics.csv")).set_index(
        ["task", "measure"]
    )
    assert len(table) == 10
    assert table.loc[("maze", "task_duration_first_game"), "n_per_group"] == 10
    assert table.loc[("maze", "strategy_adherence"), "k_groups"] == 3
    # the smallest effect (eta2 = 0.003) needs far more people than any study could recruit
    assert table["n_per_group"].idxmax() == ("socialnav", "strategy_adherence")
    assert table.loc[("socialnav", "strategy_adherence"), "n_per_group"] > 1000
    assert (table["achieved_power"] >= 0.8).all()
    np.testing.assert_allclose(table["cohens_f"], np.sqrt(table["eta2"] / (1 - table["eta2"])))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"k_groups": 1}, "k_groups"), ({"power": 1.2}, "power"), ({"alpha": 0}, "alpha")],
)
def test_bad_arguments(kwargs, name):
    with pytest.raises(ValueError, match=f"{name}: got"):
        anova_sample_size(0.2, **{"k_groups": 4, **kwargs})
