"""The PettingZoo adapter: API compliance, rewards, termination, truncation, the episode helper."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from stratexplain.tasks.maze.env import MazeEnv, run_episode
from stratexplain.tasks.maze.game import MazeState, state_to_vector
from stratexplain.tasks.maze.planner import Strategy, plan


def planner_policy(strategy: Strategy):
    from stratexplain.tasks.maze.game import state_from_vector

    def policy(obs, agent):
        return plan(strategy, state_from_vector(obs))[agent].action

    return policy


def test_parallel_api_test_passes_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(MazeEnv(max_steps=60), num_cycles=200)


def test_spaces_and_first_observation():
    env = MazeEnv()
    obs, infos = env.reset(seed=3)
    assert env.agents == ["H", "R"] and set(infos) == {"H", "R"}
    assert env.action_space("H").n == 5 and env.action_space("H") is env.action_space("R")
    for agent in env.agents:
        assert env.observation_space(agent).contains(obs[agent])
        assert obs[agent].tolist() == [2, 3, 0, 7, 5, 0]


def test_success_rewards_both_and_terminates():
    env = MazeEnv(max_steps=50)
    env.reset(options={"state": MazeState(h=(1, 2), r=(8, 7), h_jewel=1, r_jewel=2)})
    obs, rewards, terms, truncs, _ = env.step({"H": 3, "R": 4})
    assert rewards == {"H": 1.0, "R": 1.0}
    assert terms == {"H": True, "R": True} and truncs == {"H": False, "R": False}
    assert env.agents == []
    assert (
        obs["H"].tolist()
        == state_to_vector(MazeState(h=(1, 1), r=(8, 8), h_jewel=1, r_jewel=2)).tolist()
    )


def test_no_reward_before_success_and_truncation_at_the_limit():
    env = MazeEnv(max_steps=4)
    env.reset()
    for t in range(4):
        _, rewards, terms, truncs, _ = env.step({"H": 0, "R": 0})
        assert rewards == {"H": 0.0, "R": 0.0} and not any(terms.values())
        assert all(truncs.values()) == (t == 3)
    assert env.agents == []
    with pytest.raises(ValueError, match="reset"):
        env.step({"H": 0, "R": 0})


def test_bad_action_and_bad_settings_are_value_errors():
    env = MazeEnv()
    env.reset()
    with pytest.raises(ValueError, match=r"actions\['R'\]: got 7; expected an action in 0\.\.4"):
        env.step({"H": 0, "R": 7})
    with pytest.raises(ValueError, match=r"max_steps: got 0"):
        MazeEnv(max_steps=0)
    with pytest.raises(ValueError, match=r"state\.h: got \(0, 0\)"):
        env.reset(options={"state": MazeState(h=(0, 0), r=(7, 5))})
    with pytest.raises(ValueError, match=r"^max_steps: got 2\.0; expected an integer >= 1"):
        MazeEnv(max_steps=2.0)
    with pytest.raises(ValueError, match=r"^render_mode: got 'rgb'; expected one of \[None, "):
        MazeEnv(render_mode="rgb")


def test_ansi_render_is_the_ascii_map():
    env = MazeEnv(render_mode="ansi")
    env.reset()
    assert env.render().splitlines()[2] == "*  H   *#*"


@pytest.mark.parametrize("strategy", list(Strategy))
def test_run_episode_with_planner_policies_succeeds(strategy):
    policy = planner_policy(strategy)
    ep = run_episode({"H": policy, "R": policy}, max_steps=80)
    assert ep.success and not ep.truncated
    assert ep.states.shape == (ep.length + 1, 6) and ep.actions.shape == (ep.length, 2)
    assert ep.states[0].tolist() == [2, 3, 0, 7, 5, 0]
    assert set(np.unique(ep.actions)) <= {0, 1, 2, 3, 4}


def test_run_episode_truncates_and_needs_both_policies():
    stay = lambda obs, agent: 0  # noqa: E731
    ep = run_episode({"H": stay, "R": stay}, max_steps=7)
    assert ep.length == 7 and ep.truncated and not ep.success
    with pytest.raises(ValueError, match=r"policies: got no policy for \['R'\]"):
        run_episode({"H": stay})
