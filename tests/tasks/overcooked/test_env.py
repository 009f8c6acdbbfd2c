"""The kitchens with the recordings' dynamics: the NumPy-2 shim, auto-cook, trial replay."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.tasks.overcooked import LAYOUTS, replay_trial
from stratexplain.tasks.overcooked.env import (
    action_manager,
    data_mdp,
    import_planning,
    step,
)
from stratexplain.tasks.overcooked.trials import trial_keys


def test_import_planning_provides_np_inf_and_imports_the_env():
    import_planning()
    assert getattr(np, "Inf") == np.inf  # noqa: B009
    from overcooked_ai_py.mdp.overcooked_env import OvercookedEnv
    from overcooked_ai_py.planning.planners import MediumLevelActionManager

    assert OvercookedEnv.__name__ == "OvercookedEnv"
    assert MediumLevelActionManager.__name__ == "MediumLevelActionManager"


def _cramped_state(onions_in_pot: int, held: str | None):
    from overcooked_ai_py.mdp.actions import Direction
    from overcooked_ai_py.mdp.overcooked_mdp import (
        ObjectState,
        OvercookedState,
        PlayerState,
        SoupState,
    )

    # Player 1 at (2, 1) faces the pot at (2, 0); Player 2 waits at (3, 2).
    p1 = PlayerState((2, 1), Direction.NORTH, None if held is None else ObjectState(held, (2, 1)))
    p2 = PlayerState((3, 2), Direction.SOUTH)
    objects = {}
    if onions_in_pot:
        objects[(2, 0)] = SoupState.get_soup((2, 0), num_onions=onions_in_pot)
    return OvercookedState([p1, p2], objects, all_orders=[{"ingredients": ["onion"] * 3}])


def test_the_third_onion_starts_cooking_and_an_empty_hand_does_not():
    mdp = data_mdp("cramped_room")
    full, soups, _ = step(mdp, _cramped_state(2, "onion"), ("interact", (0, 0)))
    assert soups == 0
    pot = full.objects[(2, 0)]
    assert len(pot.ingredients) == 3 and pot._cooking_tick == 1
    # overcooked-ai 1.1.0 itself would start a partly filled pot on an empty-handed INTERACT.
    partial, _, _ = step(mdp, _cramped_state(2, None), ("interact", (0, 0)))
    assert partial.objects[(2, 0)].is_idle
    stock = type(mdp).__mro__[1]
    assert stock.__name__ == "OvercookedGridworld"
    assert stock.soup_to_be_cooked_at_location(mdp, _cramped_state(2, None), (2, 0))


@pytest.mark.parametrize("layout", LAYOUTS)
def test_replay_reproduces_two_trials_per_kitchen(layout):
    keys = trial_keys(layout)
    # One trial of each file.
    picks = [next(w for s, w in keys if s == "train"), next(w for s, w in keys if s == "test")]
    for worker in picks:
        rows = replay_trial(layout, worker)
        assert rows.attrs["trial"] == worker and rows.attrs["layout"] == layout
        assert rows["state_match"].mean() >= 0.999, (layout, worker)
        assert rows.attrs["score_match"], (layout, worker)
        assert rows["score"].iloc[-1] == rows["recorded_score"].iloc[-1] > 0


def test_replay_rejects_an_unknown_trial():
    with pytest.raises(ValueError, match="trial"):
        replay_trial("cramped_room", 999)
    with pytest.raises(ValueError, match="layout"):
        replay_trial("kitchen", 1)


def test_action_manager_is_cached_in_our_directory_only(tmp_path, monkeypatch):
    import_planning()
    from overcooked_ai_py.planning import planners

    def refuse(*args, **kwargs):
        raise AssertionError("wrote or read the planners' pickles inside the installed package")

    # overcooked-ai's own cache (its data/planners folder) must never be used.
    monkeypatch.setattr(planners.MediumLevelActionManager, "save_to_file", refuse)
    monkeypatch.setattr(planners.MediumLevelActionManager, "from_pickle_or_compute", refuse)
    monkeypatch.setattr(planners.MediumLevelActionManager, "from_file", refuse)
    # Its joint planner's rollouts ask OvercookedEnv for a motion planner, which would come from
    # (and be written to) the package's folder.
    monkeypatch.setattr(planners.MotionPlanner, "from_pickle_or_compute", staticmethod(refuse))
    monkeypatch.setattr(planners.MotionPlanner, "compute_mp", staticmethod(refuse))
    from stratexplain.tasks.overcooked import env

    env._cached_manager.cache_clear()
    manager = action_manager("cramped_room", tmp_path)
    files = list(tmp_path.glob("mlam-cramped_room-*.pickle"))
    assert len(files) == 1
    assert type(manager.mdp).__name__ == "DataGridworld"
    # A fresh process reads the pickle back (here: the in-process cache bypassed).
    env._cached_manager.cache_clear()
    again = action_manager("cramped_room", tmp_path)
    assert again is not manager
    assert again.joint_motion_planner.mdp is data_mdp("cramped_room")
    assert list(tmp_path.glob("mlam-cramped_room-*.pickle")) == files


def test_replay_rate_rows_per_trial():
    from stratexplain.tasks.overcooked.env import replay_rate

    table = replay_rate(("random0",), limit=1)
    assert len(table) == 1 and table["layout"].iloc[0] == "random0"
    assert table["matched"].iloc[0] == table["steps"].iloc[0]
    assert table["recorded_soups"].iloc[0] > 0
    with pytest.raises(ValueError, match="limit"):
        replay_rate(("random0",), limit=0)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_start_state_orders_the_three_onion_soup_only(layout):
    state = data_mdp(layout).get_standard_start_state()
    assert [r.ingredients for r in state.all_orders] == [("onion", "onion", "onion")]
