"""Sweeps of the batch driver: ``--sweep``, a profile's ``sweep:``, ``after``, the sweep table."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest

from analysis import run as driver
from tests.test_run import BODY, make_sandbox


@pytest.fixture()
def mini(tmp_path, monkeypatch):
    profile = (
        "runs:\n"
        "  - {name: first, notebook: good.ipynb}\n"
        "  - {name: swept, notebook: good.ipynb, sweep: {value: [4, 6]}, after: [first]}\n"
    )
    return make_sandbox(tmp_path, monkeypatch, {"good.ipynb": BODY}, {"mini": profile})


def test_parse_sweeps():
    assert driver.parse_sweeps(["seed=0:3", "mode=a, b", "beta=1e-3,2"]) == {
        "seed": [0, 1, 2],
        "mode": ["a", "b"],
        "beta": [0.001, 2],
    }
    assert driver.parse_sweeps(["flag=true,false"]) == {"flag": [True, False]}


def test_a_profile_sweep_and_a_command_line_sweep_expand_runs(mini):
    _, runs = driver.load_profile("mini")
    assert runs[1].sweep == {"value": [4, 6]} and runs[1].after == ("first",)
    names = [r.name for r in driver.expand_sweeps(runs, {})]
    assert names == ["first", "swept__value=4", "swept__value=6"]
    product = driver.expand_sweeps(runs, {"seed": [0, 1]})
    assert [r.name for r in product] == [
        "first__seed=0", "first__seed=1",
        "swept__value=4__seed=0", "swept__value=4__seed=1",
        "swept__value=6__seed=0", "swept__value=6__seed=1",
    ]  # fmt: skip
    assert product[3].sweep == {"value": 4, "seed": 1} and product[3].base == "swept"
    # --sweep replaces the profile's sweep of the same key
    replaced = driver.expand_sweeps(runs[1:], {"value": [9]})
    assert [r.name for r in replaced] == ["swept__value=9"]


def test_a_sweep_writes_one_row_per_value(mini):
    out = mini / "out"
    code = driver.main(["--profile", "mini", "--output-dir", str(out), "--only", "swept"])
    assert code == 0
    for value in (4, 6):
        metrics = json.loads((out / "metrics" / f"swept__value={value}.json").read_text())
        assert metrics["value"] == value
        assert (out / "tables" / f"swept__value={value}__values.csv").is_file()
    table = pd.read_csv(out / "sweeps" / "swept.csv")
    assert table["run"].tolist() == ["swept__value=4", "swept__value=6"]
    assert table["value"].tolist() == [4, 6] and table["ok"].all()
    assert table["profile"].tolist() == ["mini", "mini"]  # a metric, flattened
    summary = [e["run"] for e in json.loads((out / "run_summary.json").read_text())]
    assert summary == ["swept__value=4", "swept__value=6"]
    # a run of the unswept entry replaces its own outputs, never those of a sweep's runs
    assert driver.main(["--profile", "mini", "--output-dir", str(out), "--only", "first"]) == 0
    assert (out / "tables" / "swept__value=4__values.csv").is_file()
    summary = [e["run"] for e in json.loads((out / "run_summary.json").read_text())]
    assert summary == ["first", "swept__value=4", "swept__value=6"]


def test_run_files_leave_out_the_files_of_a_sweep(tmp_path):
    for name in ("a__table.csv", "a__seed=1__table.csv", "a__seed=1__x=2__table.csv"):
        (tmp_path / "tables").mkdir(exist_ok=True)
        (tmp_path / "tables" / name).write_text("x\n")
    assert [p.name for p in driver.run_files(tmp_path, "a")] == ["a__table.csv"]
    assert [p.name for p in driver.run_files(tmp_path, "a__seed=1")] == ["a__seed=1__table.csv"]


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--sweep", "seed=5:2"], r"--sweep seed: got '5:2'; expected start:stop"),
        (["--sweep", "seed"], r"--sweep: got 'seed'; expected key=start:stop"),
        (["--sweep", "seed=0:3:1"], r"--sweep seed: got '0:3:1'; expected key=start:stop"),
        (["--sweep", "value=1.5,2"], r"--sweep value: got 1.5; expected an integer"),
        (["--sweep", "colour=1,2"], r"--sweep: no selected notebook has the parameter\(s\)"),
        (["--sweep", "value=[1,2"], r"--sweep value: got '\[1', which is not valid YAML"),
        (["--sweep", "seed=1,2", "-p", "seed=3"], r"--sweep seed: also given with -p"),
        (["--sweep", "run_name=a,b"], r"--sweep: \['run_name'\] are set by the driver"),
        (["--scheduler", "local:0"], r"--scheduler: got 'local:0'; expected local:N"),
        (["--scheduler", "local:two"], r"--scheduler: got 'local:two'; expected local:N"),
        (["--scheduler", "nowhere"], r"--scheduler: got 'nowhere'; expected local:N"),
    ],
)
def test_bad_sweeps_and_schedulers_exit_2(mini, capsys, arguments, message):
    out = mini / "out"
    code = driver.main(["--profile", "mini", "--output-dir", str(out), *arguments])
    captured = capsys.readouterr()
    assert code == 2
    (line,) = captured.err.splitlines()
    assert re.search(message, line), line
    assert not out.exists(), "nothing ran"


def test_profile_after_and_sweep_are_checked(mini):
    (driver.PROFILES / "late.yaml").write_text(
        "runs:\n  - {name: a, notebook: good.ipynb, after: [b]}\n  - {name: b, notebook: good.ipynb}\n"
    )
    with pytest.raises(ValueError, match=r"runs\[0\].after is \['b'\]; expected a list of the"):
        driver.load_profile("late")
    (driver.PROFILES / "odd.yaml").write_text(
        "runs:\n  - {name: a, notebook: good.ipynb, sweep: {seed: '3:1'}}\n"
    )
    with pytest.raises(ValueError, match=r"runs\[0\].sweep.seed: got '3:1'"):
        driver.load_profile("odd")
    (driver.PROFILES / "typed.yaml").write_text(
        "runs:\n  - {name: a, notebook: good.ipynb, sweep: {value: [1, x]}}\n"
    )
    _, runs = driver.load_profile("typed")
    with pytest.raises(ValueError, match=r"run a: sweep value: got 'x'; expected an integer"):
        driver.expand_sweeps(runs, {})
