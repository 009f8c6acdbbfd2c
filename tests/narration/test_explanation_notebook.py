"""The explanation-text notebook in the smoke profile."""

import pandas as pd
import pytest

from stratexplain.narration import LANDMARK_INSTRUCTION
from stratexplain.tasks import get_task

pytestmark = [pytest.mark.notebook, pytest.mark.slow]  # a smoke run outside DEFAULT_SMOKE_RUNS


def test_explanation_notebook_writes_texts_for_every_strategy(smoke):
    metrics = smoke.metrics("explanation_text")
    assert (metrics["task"], metrics["backend"], metrics["model"]) == ("maze", "template", None)
    assert metrics["k"] >= 2 and set(metrics["texts"]) == set(metrics["landmarks_per_strategy"])
    assert len(metrics["strategy_names"]) == metrics["k"]
    for strategy, texts in metrics["texts"].items():
        assert len(texts) == metrics["landmarks_per_strategy"][strategy] - 1
    assert metrics["all_under_15_words"] and metrics["max_words"] < 15
    assert metrics["n_pairs"] == sum(len(t) for t in metrics["texts"].values())
    tables = smoke.output_dir / "tables"
    for name in ("game_description", "landmarks", "explanations"):
        assert (tables / f"explanation_text__{name}.csv").is_file()
        assert (tables / f"explanation_text__{name}.md").is_file()
    for strategy in metrics["texts"]:
        assert (
            smoke.output_dir / "figures" / f"explanation_text__strategy_{strategy}.png"
        ).is_file()
    frame = pd.read_csv(tables / "explanation_text__explanations.csv")
    # The appendix's prompts: its landmark frame around the task's words, its game description.
    for row in frame.itertuples():
        assert row.prompt.startswith("State B is the following. In State B, Player H ")
        assert row.prompt.endswith(LANDMARK_INSTRUCTION)
    assert not metrics["prompt_extras"]
    description = pd.read_csv(tables / "explanation_text__game_description.csv")["text"].iloc[0]
    assert description == get_task("maze").game_description()
    assert description.startswith("A two-player game in a 10 by 10 grid.")
