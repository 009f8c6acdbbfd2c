"""The collaborative maze as a PettingZoo ``ParallelEnv``: a thin adapter over the rules of
:mod:`~stratexplain.tasks.maze.game`.

Paper: Sec. VI-A.
Guide: docs/own-task.md.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from stratexplain._validation import check_choice, check_int
from stratexplain._validation import fail as _fail
from stratexplain.tasks.maze.game import (
    AGENTS,
    LAYOUT,
    MazeLayout,
    MazeState,
    check_state,
    initial_state,
    render_ascii,
    state_to_vector,
    step,
)

__all__ = ["Episode", "MazeEnv", "Policy", "run_episode"]

Policy = Callable[[np.ndarray, str], int]
"""A policy maps (observation, agent name) to an action in 0..4."""


class MazeEnv(ParallelEnv):
    """The collaborative maze for two simultaneous players.

    Parameters
    ----------
    max_steps : int
        Step limit; the episode is truncated when it is reached without success.
    render_mode : {"ansi", "human"} or None
        ``"ansi"``: :meth:`render` returns the state as text; ``"human"``: prints it.
    layout : MazeLayout

    Examples
    --------
    >>> env = MazeEnv(max_steps=50)
    >>> obs, infos = env.reset(seed=0)
    >>> obs["H"].tolist()
    [2, 3, 0, 7, 5, 0]
    >>> obs, rewards, terminations, truncations, infos = env.step({"H": 1, "R": 0})
    >>> obs["R"][:2].tolist(), rewards
    ([1, 3], {'H': 0.0, 'R': 0.0})
    """

    metadata = {"name": "collaborative_maze_v0", "render_modes": ["ansi", "human"]}

    def __init__(
        self, max_steps: int = 100, render_mode: str | None = None, layout: MazeLayout = LAYOUT
    ) -> None:
        self.max_steps = check_int("max_steps", max_steps, low=1)
        check_choice("render_mode", render_mode, [None, *self.metadata["render_modes"]])
        self.render_mode = render_mode
        self.layout = layout
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self.state_: MazeState = initial_state(layout)
        rows, cols = layout.shape
        self._obs_space = spaces.MultiDiscrete([rows, cols, 3, rows, cols, 3])
        self._act_space = spaces.Discrete(5)
        self.state_space = self._obs_space

    # One space object shared by both agents, returned every time (as PettingZoo asks).
    def observation_space(self, agent: str) -> spaces.MultiDiscrete:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act_space

    def state(self) -> np.ndarray:
        """The global state vector (the same as every agent's observation)."""
        return state_to_vector(self.state_)

    def reset(
        self, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Start a game; ``options={"state": MazeState}`` starts from a given state."""
        if seed is not None:
            self._act_space.seed(seed)
            self._obs_space.seed(seed)
        start = (options or {}).get("state")
        self.state_ = (
            initial_state(self.layout) if start is None else check_state(start, self.layout)
        )
        self.agents = list(self.possible_agents)
        obs = self.state()
        return {a: obs.copy() for a in self.agents}, {a: {} for a in self.agents}

    def step(self, actions: Mapping[str, int]) -> tuple[dict, dict, dict, dict, dict]:
        """Advance both players one step (an agent missing from ``actions`` stays)."""
        if not self.agents:
            raise _fail("step", "a call after the episode ended", "reset() first")
        joint = {a: actions.get(a, 0) for a in AGENTS}
        result = step(self.state_, joint, max_steps=self.max_steps, layout=self.layout)
        self.state_ = result.state
        obs = self.state()
        reward = 1.0 if result.success else 0.0
        agents = self.agents
        observations = {a: obs.copy() for a in agents}
        rewards = {a: reward for a in agents}
        terminations = {a: result.success for a in agents}
        truncations = {a: result.truncated for a in agents}
        infos = {a: {"t": result.state.t, "success": result.success} for a in agents}
        if result.success or result.truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def render(self) -> str | None:
        """The state as text (``"ansi"``), printed for ``"human"``."""
        text = render_ascii(self.state_, self.layout)
        if self.render_mode == "human":
            print(text, end="\n\n")
            return None
        return text

    def close(self) -> None:
        pass


@dataclass(frozen=True)
class Episode:
    """One game played by two policies.

    Attributes
    ----------
    states : ndarray of int, shape (T + 1, 6)
        The state vectors, from the start state to the last one.
    actions : ndarray of int, shape (T, 2)
        H's and R's action at each step.
    success, truncated : bool
    """

    states: np.ndarray
    actions: np.ndarray
    success: bool
    truncated: bool

    @property
    def length(self) -> int:
        """Number of steps T."""
        return len(self.actions)


def run_episode(
    policies: Mapping[str, Policy],
    max_steps: int = 100,
    start: MazeState | None = None,
    env: MazeEnv | None = None,
) -> Episode:
    """Play the policies of H and R against each other in a :class:`MazeEnv` until the game ends.

    Parameters
    ----------
    policies : mapping {"H": policy, "R": policy}
        Each policy is called as ``policy(observation, agent)`` and returns an action in 0..4.
    max_steps : int
        Step limit (ignored when ``env`` is given: the env's own limit applies).
    start : MazeState, optional
        Start state (default: the maze's start).
    env : MazeEnv, optional
        The environment to use; a new one by default.

    Examples
    --------
    >>> ep = run_episode({"H": lambda obs, agent: 0, "R": lambda obs, agent: 0}, max_steps=5)
    >>> ep.length, ep.success, ep.truncated
    (5, False, True)
    """
    missing = [a for a in AGENTS if a not in policies]
    if missing:
        raise _fail("policies", f"no policy for {missing}", "one for 'H' and for 'R'")
    env = env or MazeEnv(max_steps=max_steps)
    obs, _ = env.reset(options=None if start is None else {"state": start})
    states, actions = [env.state()], []
    success = truncated = False
    while env.agents:
        joint = {a: policies[a](obs[a], a) for a in env.agents}
        obs, _, terms, truncs, _ = env.step(joint)
        actions.append([joint["H"], joint["R"]])
        states.append(env.state())
        success, truncated = terms["H"], truncs["H"]
    return Episode(
        np.array(states),
        np.array(actions, dtype=np.int64).reshape(-1, 2),
        bool(success),
        bool(truncated),
    )
