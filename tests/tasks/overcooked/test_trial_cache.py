"""The on-disk trial cache, and the modules' imports (no circle)."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

import stratexplain.tasks.overcooked as package
from stratexplain.tasks.overcooked import trials as trials_module

LAYOUT = "random0"  # the fewest trials: the quickest to parse


def _fresh(directory: Path):
    """The layout through the trial cache, past this process's memo of it."""
    return trials_module._cached_layout.__wrapped__(LAYOUT, directory)


def test_a_layout_is_parsed_once_and_read_back_the_same(tmp_path, monkeypatch):
    layout, parsed = _fresh(tmp_path)
    files = list(tmp_path.glob(f"overcooked-trials-{LAYOUT}-*.npz"))
    assert len(files) == 1 and trials_module._STATUS[LAYOUT] == "miss"
    key = trials_module.trial_cache_key(LAYOUT)
    assert trials_module._cache_file(tmp_path, key) == files[0]
    # Read back: the same trials, not one parsed in this call.
    monkeypatch.setattr(trials_module, "_parse_trial", lambda *a: pytest.fail("parsed again"))
    room, again = _fresh(tmp_path)
    assert trials_module._STATUS[LAYOUT] == "hit"
    assert list(again) == list(parsed) == list(trials_module._layout_rows(LAYOUT)[1])
    for k, trial in parsed.items():
        back = again[k]
        assert back.key == trial.key and back.steps == trial.steps
        assert np.array_equal(back.states, trial.states)
        assert np.array_equal(back.reward, trial.reward) and np.array_equal(back.score, trial.score)
    assert room.grid == layout.grid and room.pots == layout.pots


def test_another_parsing_code_or_a_broken_file_is_parsed_anew(tmp_path, monkeypatch):
    _fresh(tmp_path)
    (first,) = tmp_path.glob("*.npz")
    monkeypatch.setattr(trials_module, "_code_digest", lambda: "other code")
    _fresh(tmp_path)
    assert trials_module._STATUS[LAYOUT] == "miss" and len(list(tmp_path.glob("*.npz"))) == 2
    monkeypatch.undo()
    first.write_bytes(b"not an npz file")
    _, trials = _fresh(tmp_path)
    assert trials_module._STATUS[LAYOUT] == "miss" and len(trials) == 12
    width = next(iter(trials.values())).states.shape[1]
    assert np.load(first, allow_pickle=False)["states"].shape[1] == width  # rewritten whole


def test_use_trial_cache_routes_loading_through_the_folder(tmp_path):
    before = trials_module.use_trial_cache(tmp_path)
    try:
        assert len(trials_module.load_trials(LAYOUT)) == 12
        assert trials_module.trial_cache_status(LAYOUT)[LAYOUT] in ("hit", "miss")
        assert list(tmp_path.glob(f"overcooked-trials-{LAYOUT}-*.npz"))
        assert trials_module.trial_kitchen(LAYOUT).name == LAYOUT
    finally:
        trials_module.use_trial_cache(before)
    with pytest.raises(TypeError, match=r"^directory: got a int"):
        trials_module.use_trial_cache(3)


def _imports(path: Path, modules: set[str]) -> set[str]:
    """The package's modules that ``path`` imports anywhere (function bodies included)."""
    prefix = f"{package.__name__}."
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module == package.__name__:
                out |= {a.name for a in node.names if a.name in modules}
            elif node.module.startswith(prefix):
                out.add(node.module[len(prefix) :].split(".")[0])
        elif isinstance(node, ast.Import):
            out |= {a.name[len(prefix) :].split(".")[0] for a in node.names
                    if a.name.startswith(prefix)}  # fmt: skip
    return out


def test_the_modules_import_no_circle():
    root = Path(package.__file__).parent
    modules = {p.stem for p in root.glob("*.py") if p.stem != "__init__"}
    graph = {m: _imports(root / f"{m}.py", modules) - {m} for m in modules}
    assert "records" in graph["layouts"] and "trials" not in graph["layouts"]
    state: dict[str, int] = {}

    def visit(node: str, path: list[str]) -> None:
        if state.get(node) == 1:
            pytest.fail(f"import circle: {' -> '.join([*path, node])}")
        if state.get(node) == 2:
            return
        state[node] = 1
        for nxt in sorted(graph[node]):
            visit(nxt, [*path, node])
        state[node] = 2

    for m in sorted(graph):
        visit(m, [])
