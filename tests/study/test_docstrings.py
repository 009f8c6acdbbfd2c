"""Every Examples section of stratexplain.study runs and shows what it says."""

from __future__ import annotations

import doctest
import importlib

import matplotlib
import pytest

matplotlib.use("Agg")

MODULES = ["analysis", "outliers", "parametric", "plotting", "posthoc", "power", "reliability",
           "reported", "schema", "synthetic"]  # fmt: skip


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    module = importlib.import_module(f"stratexplain.study.{name}")
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0


def test_flat_reexport():
    import stratexplain.study as study

    for name in (
        "remove_outliers_iqr",
        "one_way_anova",
        "posthoc_bonferroni",
        "cronbach_alpha",
        "analyse_measures",
    ):
        assert callable(getattr(study, name))
    assert set(study.__all__) == {n for n in study.__all__ if hasattr(study, n)}
