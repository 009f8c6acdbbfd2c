"""The papermill batch driver: profiles, selection, overrides, failures, staging, the summary."""

from __future__ import annotations

import json
import re

import nbformat
import pandas as pd
import pytest

from analysis import run as driver

PARAMETERS = "fail = False\nvalue = 1\nseed = 0\noutput_dir = '.'\nrun_name = 'x'\nprofile = 'x'"


def write_notebook(path, body, parameters=PARAMETERS):
    nb = nbformat.v4.new_notebook()
    params = nbformat.v4.new_code_cell(parameters, metadata={"tags": ["parameters"]})
    nb.cells = [params, nbformat.v4.new_code_cell(body)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


BODY = """
import pandas as pd
from stratexplain.outputs import Outputs
out = Outputs(output_dir, run_name)
out.table(pd.DataFrame({"value": [value]}), "values", markdown=False)
if fail:
    raise RuntimeError("asked to fail")
out.metrics({"value": value, "profile": profile})
"""


def make_sandbox(tmp_path, monkeypatch, notebooks, profiles):
    """Point the driver at profiles and notebooks of the test's own under ``tmp_path``.

    ``notebooks`` maps file names to notebook bodies; ``profiles`` maps profile names to YAML.
    """
    profile_dir, notebook_dir = tmp_path / "profiles", tmp_path / "notebooks"
    profile_dir.mkdir()
    notebook_dir.mkdir()
    for name, body in notebooks.items():
        write_notebook(notebook_dir / name, body)
    for name, text in profiles.items():
        (profile_dir / f"{name}.yaml").write_text(text)
    monkeypatch.setattr(driver, "PROFILES", profile_dir)
    monkeypatch.setattr(driver, "NOTEBOOKS", notebook_dir)
    return tmp_path


@pytest.fixture()
def sandbox(tmp_path, monkeypatch):
    mini = (
        "defaults: {value: 2}\n"
        "runs:\n"
        "  - {name: first, notebook: good.ipynb}\n"
        "  - {name: broken, notebook: good.ipynb, parameters: {fail: true}}\n"
        "  - {name: third, notebook: other.ipynb, parameters: {value: 5}}\n"
    )
    notebooks = {"good.ipynb": BODY, "other.ipynb": BODY}
    return make_sandbox(tmp_path, monkeypatch, notebooks, {"mini": mini})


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


def test_a_run_name_selects_that_run_alone_and_a_notebook_name_all_its_runs(sandbox):
    (driver.PROFILES / "twins.yaml").write_text(
        "runs:\n"
        "  - {name: good, notebook: good.ipynb}\n"
        "  - {name: good_again, notebook: good.ipynb}\n"
        "  - {name: third, notebook: other.ipynb}\n"
    )
    runs = driver.load_profile("twins")[1]

    def names(only):
        return [r.name for r in driver.select(runs, only)]

    assert names(["good"]) == ["good"]  # not also good_again, a run of the same notebook
    assert names(["good.ipynb"]) == ["good", "good_again"]
    assert names(["other"]) == names(["other.ipynb"]) == ["third"]
    assert names(["third", "good_again"]) == ["good_again", "third"]
    with pytest.raises(ValueError, match=r"--only: got \['ghost'\]"):
        driver.select(runs, ["good", "ghost"])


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
    names = {}
    for name in ("smoke", "paper", "beyond"):
        _, runs = driver.load_profile(name)
        names[name] = [r.name for r in runs]
        for run in runs:
            declared = driver.notebook_parameters(run.notebook)
            # every parameter a profile sets is one its notebook declares, of the same type
            assert set(run.parameters) <= set(declared), (name, run.name)
            for key, value in run.parameters.items():
                driver.check_override(key, value, run.notebook, declared[key])
            assert {"output_dir", "run_name", "profile"} <= set(declared), (name, run.name)
            assert set(run.sweep) <= set(declared), (name, run.name)
            driver.expand_sweeps([run], {})  # the sweep's values fit the parameters' types
    # the paper profile has no sweeps: the robustness study (the seed sweeps and what reads them)
    # is the beyond profile's, as are the Overcooked kitchens
    _, paper = driver.load_profile("paper")
    _, beyond = driver.load_profile("beyond")
    assert not any(r.sweep for r in paper)
    assert not set(names["paper"]) & set(names["beyond"])
    assert not any(r.name.startswith("overcooked") for r in paper)
    swept = {r.name for r in beyond if r.sweep}
    robustness = swept | {r.name for r in beyond if set(r.after) & swept}
    assert robustness >= {"robustness_maze", "robustness_socialnav", "robustness"}
    # the paper's maze run does one seed; the 20-seed k table is the beyond profile's
    (maze,) = [r for r in paper if r.name == "maze_strategies"]
    assert maze.parameters["k_seeds"] == 1
    # the smoke profile is a small copy of both: their runs, in their order, but for the seed
    # sweeps and what reads them (the robustness runs)
    both = names["paper"] + names["beyond"]
    assert names["smoke"] == [n for n in both if n in set(names["smoke"])]
    # a run the smoke profile leaves out (the other Overcooked layouts, the social navigation's
    # explanation text, the maze's k over seeds) runs a notebook that the smoke profile runs too
    _, smoke = driver.load_profile("smoke")
    left_out = [r for r in paper + beyond if r.name not in set(names["smoke"]) | robustness]
    assert {r.notebook for r in left_out} <= {r.notebook for r in smoke}
    # what it leaves out: the other kitchens (strategies and partner), social navigation's
    # explanation text, the maze's k over seeds and the 48-cell social-navigation k table
    kitchens = {r.name for r in beyond if r.name.startswith("overcooked")}
    expected = kitchens | {"explanation_text_socialnav", "maze_k_over_seeds", "socialnav_k_table"}
    assert {r.name for r in left_out} <= expected, [r.name for r in left_out]


def test_a_cell_past_its_timeout_fails_the_run(sandbox):
    write_notebook(driver.NOTEBOOKS / "slow.ipynb", "import time\ntime.sleep(120)")
    (driver.PROFILES / "slow.yaml").write_text(
        "runs:\n  - {name: slow, notebook: slow.ipynb, cell_timeout: 2}\n"
    )
    (outcome,) = driver.run_profile("slow", output_dir=sandbox / "out", progress=False)
    assert not outcome.ok and outcome.seconds < 60
    assert "Timeout" in outcome.error or "timed out" in outcome.error.lower()
    (driver.PROFILES / "bad.yaml").write_text(
        "runs:\n  - {notebook: good.ipynb, cell_timeout: 0}\n"
    )
    with pytest.raises(ValueError, match="cell_timeout"):
        driver.load_profile("bad")


def table_value(path):
    return pd.read_csv(path)["value"].tolist()


def test_a_failed_run_leaves_no_stale_outputs_and_keeps_them_in_the_attic(sandbox):
    out = sandbox / "out"
    driver.run_profile("mini", only=["first"], output_dir=out, progress=False)
    old_table = out / "tables" / "first__values.csv"
    assert table_value(old_table) == [2]
    (outcome,) = driver.run_profile(
        "mini", only=["first"], overrides={"fail": True, "value": 3}, output_dir=out,
        progress=False,
    )  # fmt: skip
    assert not outcome.ok and outcome.output == out / "first.failed.ipynb"
    # nothing of the run stands beside the failed notebook as if current
    assert not (out / "first.ipynb").exists()
    assert not (out / "metrics" / "first.json").exists()
    assert not old_table.exists(), "neither the old table nor the failed run's new one"
    assert (out / "first.failed.ipynb").is_file()
    # the previous outputs are kept in the attic, as they were
    attic = out / "attic" / "first"
    assert (attic / "first.ipynb").is_file()
    assert json.loads((attic / "metrics" / "first.json").read_text())["value"] == 2
    assert table_value(attic / "tables" / "first__values.csv") == [2]
    (entry,) = json.loads((out / "run_summary.json").read_text())
    assert entry["run"] == "first" and entry["ok"] is False and "asked to fail" in entry["error"]
    assert not (out / ".staging").exists()
    # a later success replaces the failure
    (again,) = driver.run_profile(
        "mini", only=["first"], overrides={"value": 4}, output_dir=out, progress=False
    )
    assert again.ok and table_value(old_table) == [4]
    assert not (out / "first.failed.ipynb").exists()


def test_a_run_writes_into_staging_and_replaces_only_its_own_outputs(sandbox):
    out = sandbox / "out"
    driver.run_profile("mini", only=["first", "third"], output_dir=out, progress=False)
    stale = out / "tables" / "first__dropped_output.csv"
    stale.write_text("value\n0\n")
    other = out / "tables" / "third__values.csv"
    before = other.read_bytes()
    (outcome,) = driver.run_profile(
        "mini", only=["first"], overrides={"value": 8}, output_dir=out, progress=False
    )
    assert outcome.ok and outcome.metrics["value"] == 8
    assert not stale.exists(), "an output the new run no longer writes is not left as current"
    assert other.read_bytes() == before
    executed = nbformat.read(out / "first.ipynb", as_version=4)
    assert executed.metadata["papermill"]["parameters"]["output_dir"] == str(out.resolve())
    injected = [c for c in executed.cells if "injected-parameters" in c.metadata.get("tags", [])]
    assert ".staging" not in injected[0].source and str(out.resolve()) in injected[0].source
    assert sorted(p.name for p in out.iterdir()) == [
        ".lock", "first.ipynb", "metrics", "run_summary.json", "tables", "third.ipynb",
    ]  # fmt: skip


CACHED = """
import json, pathlib
from stratexplain.outputs import Outputs
marker = pathlib.Path(cache_dir) / "dataset.txt"
state = "hit" if marker.is_file() else "miss"
marker.parent.mkdir(parents=True, exist_ok=True)
marker.write_text("cached")
Outputs(output_dir, run_name).metrics({"cache": {"dataset": state}, "cache_dir": cache_dir})
"""


def test_cache_dir_is_passed_and_the_cache_is_reported(sandbox, capsys):
    write_notebook(
        driver.NOTEBOOKS / "cached.ipynb",
        CACHED,
        "cache_dir = None\noutput_dir = '.'\nrun_name = 'x'\nprofile = 'x'",
    )
    (driver.PROFILES / "cached.yaml").write_text(
        "runs:\n  - {name: cached, notebook: cached.ipynb}\n  - {name: plain, notebook: good.ipynb}\n"
    )
    out = sandbox / "out"
    assert driver.main(["--profile", "cached", "--output-dir", str(out)]) == 0
    first = {e["run"]: e for e in json.loads((out / "run_summary.json").read_text())}
    assert first["cached"]["cache"] == {"dataset": "miss"} and "cache" not in first["plain"]
    metrics = json.loads((out / "metrics" / "cached.json").read_text())
    assert metrics["cache_dir"] == str((out / "cache").resolve())
    assert (out / "cache" / "dataset.txt").is_file()
    plain = nbformat.read(out / "plain.ipynb", as_version=4)
    assert "cache_dir" not in plain.metadata["papermill"]["parameters"]
    capsys.readouterr()
    assert driver.main(["--profile", "cached", "--output-dir", str(out), "--only", "cached"]) == 0
    printed = capsys.readouterr().out
    (line,) = [x for x in printed.splitlines() if " cached " in x]
    assert line.rstrip().endswith("read cache: dataset")
    second = {e["run"]: e for e in json.loads((out / "run_summary.json").read_text())}
    assert second["cached"]["cache"] == {"dataset": "hit"}
    assert second["plain"] == first["plain"]


def test_only_updates_its_summary_entries_and_the_summary_is_atomic(sandbox, monkeypatch):
    out = sandbox / "out"
    driver.main(["--profile", "mini", "--output-dir", str(out)])
    summary = out / "run_summary.json"
    before = {e["run"]: e for e in json.loads(summary.read_text())}
    assert list(before) == ["first", "broken", "third"]
    driver.run_profile("mini", only=["third"], overrides={"value": 7}, output_dir=out,
                       progress=False)  # fmt: skip
    after = {e["run"]: e for e in json.loads(summary.read_text())}
    assert list(after) == ["first", "broken", "third"]
    assert after["first"] == before["first"] and after["broken"] == before["broken"]
    assert after["third"]["ok"] is True
    # the entry is the new run's: its metrics carry the override (timings can tie)
    assert json.loads((out / "metrics" / "third.json").read_text())["value"] == 7
    # a summary that cannot be written leaves the previous one whole
    text = summary.read_text()
    from stratexplain import _io

    def refuse(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(_io.os, "replace", refuse)
    with pytest.raises(OSError, match="disk full"):
        driver.write_summary(out, driver.load_profile("mini")[1], [])
    monkeypatch.undo()
    assert summary.read_text() == text
    assert not [p for p in out.iterdir() if p.name.startswith(".run_summary")]


@pytest.mark.parametrize(
    ("argument", "message"),
    [
        ("seed=[1", r"-p seed: got '\[1', which is not valid YAML \(.*\); expected a YAML value"),
        ("seed=abc", r"-p seed: got 'abc'; expected an integer, the type of seed in good.ipynb"),
        ("value=1.5", r"-p value: got 1.5; expected an integer, the type of value in good.ipynb"),
        ("fail=1", r"-p fail: got 1; expected true or false, the type of fail in good.ipynb"),
        ("seed={a: 1", r"-p seed: got '\{a: 1', which is not valid YAML"),
        ("colour=red", r"-p: no selected notebook has the parameter\(s\) \['colour'\]"),
    ],
)
def test_bad_parameters_exit_2_with_one_line(sandbox, capsys, argument, message):
    out = sandbox / "out"
    code = driver.main(["--profile", "mini", "--output-dir", str(out), "-p", argument])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert re.search(message, lines[0]), lines[0]
    assert lines[0].startswith("python -m analysis.run: error: ")
    assert not out.exists(), "nothing ran"


def test_override_types():
    nb = driver.NOTEBOOKS / "x.ipynb"
    as_float = {"inferred_type_name": "None", "default": "0.5"}
    assert driver.check_override("beta", 2, nb, as_float) == 2
    assert driver.parse_overrides(["beta=1e-3"]) == {"beta": 0.001}
    with pytest.raises(ValueError, match="-p beta: got True; expected a number"):
        driver.check_override("beta", True, nb, as_float)
    anything = {"inferred_type_name": "None", "default": "None"}
    assert driver.check_override("k", [1], nb, anything) == [1]
    listed = {"inferred_type_name": "None", "default": '["png", "pdf"]'}
    with pytest.raises(ValueError, match=r"-p formats: got 'png'; expected a list"):
        driver.check_override("formats", "png", nb, listed)


def test_run_names_that_would_confuse_output_files_are_refused(sandbox):
    for bad in ("a__b", "a_", "attic", "a b"):
        (driver.PROFILES / "odd.yaml").write_text(
            f"runs:\n  - {{name: '{bad}', notebook: good.ipynb}}\n"
        )
        with pytest.raises(ValueError, match=rf"runs\[0\].name: got '{re.escape(bad)}'"):
            driver.load_profile("odd")
    (driver.PROFILES / "broken_yaml.yaml").write_text("runs: [\n")
    with pytest.raises(
        ValueError, match="profile 'broken_yaml': got a file that is not valid YAML"
    ):
        driver.load_profile("broken_yaml")
