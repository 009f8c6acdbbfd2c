"""A notebook's ``profile`` parameter loads that profile's values outside the batch driver."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

from analysis import run as driver
from stratexplain.notebook_profile import find_profiles, injected_names, profile_run, use_profile

REPO = Path(__file__).resolve().parent.parent


def defaults(notebook: str) -> dict:
    """The notebook's parameters at their defaults, as its parameters cell sets them."""
    namespace: dict = {}
    nb = nbformat.read(REPO / "notebooks" / notebook, as_version=4)
    (cell,) = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    exec(cell.source, namespace)  # noqa: S102 - the committed parameters cell
    namespace.pop("__builtins__")
    return namespace


def test_the_interactive_profile_changes_nothing():
    namespace = defaults("landmarks.ipynb")
    before = dict(namespace)
    assert use_profile(namespace, "landmarks.ipynb") == {}
    assert namespace == before


def test_smoke_loads_the_runs_values_over_the_defaults(capsys):
    namespace = defaults("landmarks.ipynb")
    namespace["profile"] = "smoke"
    loaded = use_profile(namespace, "landmarks.ipynb", profiles_dir=driver.PROFILES)
    (run,) = [r for r in driver.load_profile("smoke")[1] if r.name == "landmarks_maze"]
    expected = {k: v for k, v in run.parameters.items() if k in namespace}
    assert loaded and {k: namespace[k] for k in expected} == expected
    assert namespace["n_trajectories"] == 40 != defaults("landmarks.ipynb")["n_trajectories"]
    # what the driver sets is left alone
    assert namespace["run_name"] == "landmarks" and namespace["profile"] == "smoke"
    assert capsys.readouterr().out.startswith("profile 'smoke', run 'landmarks_maze': ")


def test_the_run_is_picked_by_the_notebooks_text_parameters():
    namespace = {**defaults("landmarks.ipynb"), "profile": "smoke", "task": "socialnav"}
    name, params = profile_run("smoke", "landmarks.ipynb", namespace, driver.PROFILES)
    assert name == "landmarks_socialnav" and params["task"] == "socialnav"
    name, _ = profile_run(
        "paper", "landmarks.ipynb", {"run_name": "landmarks_socialnav"}, driver.PROFILES
    )
    assert name == "landmarks_socialnav"
    # no run agrees (the smoke profile has one kitchen): the notebook's first run
    name, params = profile_run("smoke", "overcooked_strategies.ipynb", {"layout": "random0"})
    assert name == "overcooked_cramped_room" and params["layout"] == "cramped_room"


def test_parameters_papermill_injected_win_over_the_profile():
    namespace = {**defaults("maze_strategies.ipynb"), "profile": "smoke", "k_max": 7}
    # IPython's input history: the notebook's parameters cell, then papermill's injected one
    namespace["In"] = [
        "",
        "# Parameters\nk_max: int = 8\n",
        '# Parameters\nprofile = "smoke"\nk_max = 7\n',
    ]
    assert injected_names(namespace) == {"profile", "k_max"}
    loaded = use_profile(namespace, "maze_strategies.ipynb", verbose=False)
    assert "k_max" not in loaded and namespace["k_max"] == 7
    assert namespace["n_demonstrations"] == 40  # the smoke profile's, not injected


def test_bad_requests_say_what_was_wrong(tmp_path):
    with pytest.raises(ValueError, match="profile: got 'nope'; expected 'interactive' or one of"):
        use_profile({"profile": "nope"}, "landmarks.ipynb")
    with pytest.raises(ValueError, match="notebook: got 'robustness.ipynb'; profile 'smoke' has"):
        use_profile({"profile": "smoke"}, "robustness.ipynb")
    with pytest.raises(TypeError, match="profile: got int"):
        use_profile({"profile": 3}, "landmarks.ipynb")
    assert find_profiles(REPO / "notebooks") == driver.PROFILES
    # a notebook copied out of the repository finds the profiles of the checkout it runs from
    assert find_profiles(tmp_path) == driver.PROFILES


def test_every_notebook_loads_its_profile_in_the_cell_after_its_parameters():
    for path in sorted((REPO / "notebooks").glob("*.ipynb")):
        nb = nbformat.read(path, as_version=4)
        tags = [c.get("metadata", {}).get("tags", []) for c in nb.cells]
        i = next(i for i, t in enumerate(tags) if "parameters" in t)
        source = nb.cells[i + 1].source
        assert f'use_profile(globals(), "{path.name}")' in source, path.name
        assert len(source.splitlines()) <= 4, path.name


def test_sweep_tables_are_found_where_make_beyond_writes_them(tmp_path, capsys, monkeypatch):
    from stratexplain.notebook_profile import _declared, find_sweeps

    monkeypatch.delenv("PYTHONPATH", raising=False)  # no driver importable outside the repo
    maze = _declared(REPO, driver.PROFILES / "beyond.yaml", ["robustness_maze"])
    assert {"n_demonstrations", "k_max"} <= maze and "n_games" not in maze

    names = ["robustness_maze", "robustness_socialnav"]
    beyond = tmp_path / "output" / "beyond" / "sweeps"
    beyond.mkdir(parents=True)
    for name in names:
        (beyond / f"{name}.csv").write_text("run,seed,ok\n")
    interactive = tmp_path / "output" / "interactive" / "sweeps"
    assert find_sweeps(names, interactive, fallbacks=[beyond]) == beyond
    assert "sweep tables from" in capsys.readouterr().out
    # nowhere, and no driver to make them (a folder outside the repository): a clear error
    (tmp_path / "elsewhere" / "analysis" / "profiles").mkdir(parents=True)
    with pytest.raises(ValueError, match=r"names: the sweeps \['robustness_maze'\] could not be"):
        find_sweeps(
            ["robustness_maze"],
            interactive,
            profiles_dir=tmp_path / "elsewhere" / "analysis" / "profiles",
        )
    assert "making small ones" in capsys.readouterr().out
