"""The social navigation task: the Task interface, the registry, the package's names, the notebook."""

from __future__ import annotations

import pytest

from stratexplain.tasks import Task, get_task
from stratexplain.tasks import socialnav as sn


def test_task_interface(nominal):
    task = sn.SocialNavigation()
    assert isinstance(task, Task)
    cells = task.discretize(nominal.xs)
    assert cells.shape == (101, 6) and cells.dtype.kind == "i"
    with pytest.raises(ValueError, match="states"):
        task.discretize(nominal.xs[:, :4])


def test_the_registry_makes_the_task():
    task = get_task("socialnav", resolution=1.0)
    assert isinstance(task, sn.SocialNavigation) and task.resolution == 1.0


def test_the_package_exports_what_its_modules_define():
    for name in sn.__all__:
        assert getattr(sn, name) is not None, name
    assert sn.solve_dataset is sn.dataset.solve_dataset
    assert sn.strategy_policies is sn.policies.strategy_policies
    assert sn.simulate_navigation is sn.partner.simulate_navigation


@pytest.mark.notebook
def test_smoke_notebook_records_solver_and_cluster_metrics(smoke):
    metrics = smoke.metrics("socialnav_strategies")
    assert metrics["nominal_converged"] and 5 <= metrics["nominal_iterations"] <= 20
    assert metrics["convergence_rate"] >= 0.9
    assert 2 <= metrics["k"] <= 6 and str(metrics["k"]) in metrics["silhouette"]
    assert metrics["solve_seconds_total"] > 0 and metrics["n_games"] == 12
