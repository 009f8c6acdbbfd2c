"""The collaborative maze (paper Sec. VI; Co-GAIL's level 1).

Paper: Sec. VI.
Guide: docs/own-task.md.

Examples
--------
>>> from stratexplain.tasks import maze
>>> ds = maze.TASK.dataset(8, seed=0)
>>> ds.agents, ds.state_columns[:3]
(('H', 'R'), ('H.row', 'H.col', 'H.jewel'))
>>> [maze.Strategy(label).short_name for label in sorted(set(ds.labels.tolist()))]
['HJ1-RJ2', 'RJ2-HJ1', 'RJ1-HJ2', 'HJ2-RJ1']
"""

from __future__ import annotations

from stratexplain.tasks.maze.demos import (
    POSITION_COLUMNS,
    Demonstrator,
    Game,
    demonstrations,
    length_spread,
    play_game,
)
from stratexplain.tasks.maze.draw import (
    draw_maze,
    draw_state,
    draw_trajectory,
    trajectory_events,
)
from stratexplain.tasks.maze.env import Episode, MazeEnv, Policy, run_episode
from stratexplain.tasks.maze.episodes import (
    ROBOT_TYPES,
    ablation,
    part3,
    play_episode,
    realised_cluster,
    simulate,
)
from stratexplain.tasks.maze.features import (
    DISCRETE_COLUMNS,
    EVENT_WEIGHT,
    LANDMARK_FEATURES,
    discretize,
    landmark_features,
)
from stratexplain.tasks.maze.game import (
    ACTION_NAMES,
    ACTIONS,
    AGENTS,
    LAYOUT,
    MAZE_MAP,
    NO_JEWEL,
    STATE_COLUMNS,
    Cell,
    MazeLayout,
    MazeState,
    StepResult,
    check_action,
    check_state,
    doors_open,
    initial_state,
    is_success,
    legal_move,
    render_ascii,
    state_from_vector,
    state_to_vector,
    step,
)
from stratexplain.tasks.maze.partner_figures import (
    STRATEGY_NAMES,
    plot_episode_belief,
    plot_episode_frames,
)
from stratexplain.tasks.maze.people import (
    ADAPTIVE,
    PARTNER_TYPES,
    PERSON_KINDS,
    PersonModel,
    PersonSeat,
    SimulatedHuman,
    human_exits,
    make_partner,
)
from stratexplain.tasks.maze.planner import (
    PlayerPlan,
    Strategy,
    Subgoal,
    available_moves,
    choose_exits,
    consistent_strategies,
    distance_field,
    plan,
    shortest_path,
    stage,
    strategy_of,
)
from stratexplain.tasks.maze.policies import (
    JOINT_ACTIONS,
    strategy_action_distribution,
    strategy_policies,
)
from stratexplain.tasks.maze.robot import (
    MazeRobot,
    RobotLandmarks,
    example_landmarks,
    first_landmark_cells,
    first_landmarks_by_name,
    human_action_likelihood,
    landmarks_from_demonstrations,
    robot_landmarks,
)
from stratexplain.tasks.maze.task import TASK, MazeTask, cluster_strategies_followed

__all__ = [
    "ADAPTIVE",
    "PERSON_KINDS",
    "ROBOT_TYPES",
    "ablation",
    "example_landmarks",
    "part3",
    "realised_cluster",
    "ACTIONS",
    "ACTION_NAMES",
    "AGENTS",
    "DISCRETE_COLUMNS",
    "EVENT_WEIGHT",
    "JOINT_ACTIONS",
    "LANDMARK_FEATURES",
    "LAYOUT",
    "MAZE_MAP",
    "NO_JEWEL",
    "PARTNER_TYPES",
    "POSITION_COLUMNS",
    "STATE_COLUMNS",
    "STRATEGY_NAMES",
    "TASK",
    "Cell",
    "Demonstrator",
    "Episode",
    "Game",
    "MazeEnv",
    "MazeLayout",
    "MazeRobot",
    "MazeState",
    "MazeTask",
    "PersonModel",
    "PersonSeat",
    "PlayerPlan",
    "Policy",
    "RobotLandmarks",
    "SimulatedHuman",
    "StepResult",
    "Strategy",
    "Subgoal",
    "available_moves",
    "check_action",
    "check_state",
    "choose_exits",
    "cluster_strategies_followed",
    "consistent_strategies",
    "demonstrations",
    "discretize",
    "distance_field",
    "doors_open",
    "draw_maze",
    "draw_state",
    "draw_trajectory",
    "first_landmark_cells",
    "first_landmarks_by_name",
    "human_action_likelihood",
    "human_exits",
    "initial_state",
    "is_success",
    "landmark_features",
    "landmarks_from_demonstrations",
    "legal_move",
    "length_spread",
    "make_partner",
    "plan",
    "play_episode",
    "play_game",
    "plot_episode_belief",
    "plot_episode_frames",
    "render_ascii",
    "robot_landmarks",
    "run_episode",
    "shortest_path",
    "simulate",
    "stage",
    "state_from_vector",
    "state_to_vector",
    "step",
    "strategy_action_distribution",
    "strategy_of",
    "strategy_policies",
    "trajectory_events",
]
