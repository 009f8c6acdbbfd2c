"""The papermill batch driver: profiles, selection, overrides, failures."""

from __future__ import annotations

import json

import nbformat
import pytest

from analysis import run as driver


def write_notebook(path, body):
    nb = nbformat.v4.new_notebook()
    params = nbformat.v4.new_code_cell(
        "fail = False\nvalue = 1\nseed = 0\noutput_dir = '.'\nrun_name = 'x'\nprofile = 'x'",
        metadata={"tags": ["parameters"]},
    )
    nb.cells = [params, nbformat.v4.new_code_cell(body)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


BODY = """
from stratexplain.outputs import Outputs
if fail:
    raise RuntimeError("asked to fail")
Outputs(output_dir, run_name).metrics({"value": value, "profile": profile})
"""


@pytest.fixture()
def sandbox(tmp_path, monkeypatch):
    profiles, notebooks = tmp_path / "profiles", tmp_path / "notebooks"
    profiles.mkdir()
    notebooks.mkdir()
    write_notebook(notebooks / "good.ipynb", BODY)
    write_notebook(notebooks / "other.ipynb", BODY)
    (profiles / "mini.yaml").write_text(
        "defaults: {value: 2}\n"
        "runs:\n"
        "  - {name: first, notebook: good.ipynb}\n"
        "  - {name: broken, notebook: good.ipynb, parameters: {fail: true}}\n"
        "  - {name: third, notebook: other.ipynb, parameters: {value: 5}}\n"
    )
    monkeypatch.setattr(driver, "PROFILES", profiles)
    monkeypatch.setattr(driver, "NOTEBOOKS", notebooks)
    return tmp_path


def test_failure_is_reported_and_other_runs_complete(sandbox, capsys):
    out = sandbox / "out"
    code = driver.main(["--profile", "mini", "--output-dir", str(out)])
    assert code == 1
    captured = capsys.readouterr()
    assert "broken" in captured.err and "asked to fail" in captured.out
    assert json.loads((out / "metrics" / "first.json").read_text()) == {
        "value": 2,
        "profile": "mini",
    }
    assert json.loads((out / "metrics" / "third.json").read_text())["value"] == 5
    assert (out / "first.ipynb").is_file() and (out / "third.ipynb").is_file()
    assert (out / "broken.failed.ipynb").is_file() and not (out / "broken.ipynb").exists()
    summary = json.loads((out / "run_summary.json").read_text())
    assert [s["ok"] for s in summary] == [True, False, True]


def test_only_and_overrides(sandbox):
    out = sandbox / "out"
    outcomes = driver.run_profile(
        "mini", only=["third", "first"], overrides={"value": 9}, output_dir=out, progress=False
    )
    assert [o.run.name for o in outcomes] == ["first", "third"]
    assert all(o.ok for o in outcomes)
    assert [o.metrics["value"] for o in outcomes] == [9, 9]
    (by_notebook,) = driver.run_profile(
        "mini", only=["other.ipynb"], output_dir=out, progress=False
    )
    assert by_notebook.run.name == "third"


def test_bad_requests_are_clear(sandbox):
    with pytest.raises(ValueError, match=r"profile: got 'nope'; expected one of \['mini'\]"):
        driver.load_profile("nope")
    with pytest.raises(ValueError, match=r"--only: got \['ghost'\]"):
        driver.run_profile("mini", only=["ghost"], progress=False)
    with pytest.raises(
        ValueError, match=r"no selected notebook has the parameter\(s\) \['colour'\]"
    ):
        driver.run_profile("mini", overrides={"colour": 1}, progress=False)
    with pytest.raises(ValueError, match="set by the driver"):
        driver.run_profile("mini", overrides={"run_name": "x"}, progress=False)
    with pytest.raises(ValueError, match="key=value"):
        driver.parse_overrides(["novalue"])
    assert driver.parse_overrides(["a=3", "b=[1, 2]", "c=text"]) == {
        "a": 3,
        "b": [1, 2],
        "c": "text",
    }


def test_profile_errors(sandbox):
    (driver.PROFILES / "dup.yaml").write_text(
        "runs:\n  - {name: a, notebook: good.ipynb}\n  - {name: a, notebook: other.ipynb}\n"
    )
    with pytest.raises(ValueError, match="appears twice"):
        driver.load_profile("dup")
    (driver.PROFILES / "missing.yaml").write_text("runs:\n  - {notebook: absent.ipynb}\n")
    with pytest.raises(ValueError, match="absent.ipynb"):
        driver.load_profile("missing")
    (driver.PROFILES / "empty.yaml").write_text("description: nothing\n")
    with pytest.raises(ValueError, match="non-empty list"):
        driver.load_profile("empty")


def test_shipped_profiles_load():
    for name in ("smoke", "paper"):
        _, runs = driver.load_profile(name)
        assert runs


def test_a_cell_past_its_timeout_fails_the_run(sandbox):
    write_notebook(driver.NOTEBOOKS / "slow.ipynb", "import time\ntime.sleep(30)")
    (driver.PROFILES / "slow.yaml").write_text(
        "runs:\n  - {name: slow, notebook: slow.ipynb, cell_timeout: 2}\n"
    )
    (outcome,) = driver.run_profile("slow", output_dir=sandbox / "out", progress=False)
    assert not outcome.ok and outcome.seconds < 25
    assert "Timeout" in outcome.error or "timed out" in outcome.error.lower()
    (driver.PROFILES / "bad.yaml").write_text(
        "runs:\n  - {notebook: good.ipynb, cell_timeout: 0}\n"
    )
    with pytest.raises(ValueError, match="cell_timeout"):
        driver.load_profile("bad")
