"""Data sets shared by the study tests: seeded, with equal and unequal group sizes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "data"


def grouped_frame(
    sizes: dict[str, int], means: dict[str, float], sd: float, seed: int
) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = [
        {"group": g, "y": float(v)} for g, n in sizes.items() for v in rng.normal(means[g], sd, n)
    ]
    return pd.DataFrame(rows)


def _datasets() -> dict[str, pd.DataFrame]:
    import pingouin as pg

    hair = pg.read_dataset("anova").rename(columns={"Hair color": "group", "Pain threshold": "y"})
    return {
        "equal_4x10": grouped_frame(
            {"a": 10, "b": 10, "c": 10, "d": 10}, {"a": 0, "b": 0.5, "c": 1, "d": 1.5}, 1.0, 1
        ),
        "unequal_maze_sizes": grouped_frame(
            {"landmark_images": 14, "landmark_videos": 11, "videos": 10, "no_explanation": 8},
            {"landmark_images": 45, "landmark_videos": 48, "videos": 60, "no_explanation": 70},
            15.0,
            2,
        ),
        "unequal_3_groups": grouped_frame(
            {"x": 5, "y": 9, "z": 21}, {"x": 2, "y": 2.2, "z": 3}, 0.7, 3
        ),
        "two_groups": grouped_frame({"p": 6, "q": 13}, {"p": 1, "q": 1.4}, 0.5, 4),
        "pingouin_hair_color": hair[["group", "y"]],
    }


DATASETS = _datasets()


@pytest.fixture(params=sorted(DATASETS), ids=str)
def dataset(request) -> pd.DataFrame:
    return DATASETS[request.param]
