"""The nominal social navigation game, solved once for the tests of the package."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest

from stratexplain.tasks.socialnav import SocialNavigation


@pytest.fixture(scope="package")
def nominal():
    return SocialNavigation().solve()
