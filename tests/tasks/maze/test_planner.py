"""Strategies and the planner: names, subgoals, and paths that are valid and shortest."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import lil_matrix
from scipy.sparse.csgraph import shortest_path as csgraph_shortest_path

from stratexplain.tasks.maze.demos import demonstrations
from stratexplain.tasks.maze.game import (
    LAYOUT,
    MazeState,
    doors_open,
    initial_state,
    state_from_vector,
    step,
)
from stratexplain.tasks.maze.planner import (
    Strategy,
    cached_plan,
    consistent_strategies,
    plan,
    shortest_path,
    stage,
    strategy_of,
)

B1, B2 = LAYOUT.buttons
D1, D2 = LAYOUT.doors
J1, J2 = LAYOUT.jewels


def independent_distances(cells: set, start):
    """Shortest path lengths from ``start`` over ``cells`` (and ``start``), by scipy's csgraph."""
    nodes = sorted(cells | {start})
    index = {c: i for i, c in enumerate(nodes)}
    graph = lil_matrix((len(nodes), len(nodes)))
    for (r, c), i in index.items():
        for nb in ((r + 1, c), (r, c + 1)):
            if nb in index:
                graph[i, index[nb]] = graph[index[nb], i] = 1
    dist = csgraph_shortest_path(
        graph.tocsr(), unweighted=True, indices=index[start], directed=False
    )
    return {c: dist[i] for c, i in index.items()}


def passable(state: MazeState, agent: str) -> set:
    open_doors = doors_open(state)
    closed = {d for d, o in zip(LAYOUT.doors, open_doors, strict=True) if not o}
    partner = state.r if agent == "H" else state.h
    return set(LAYOUT.free_cells) - closed - {partner}


def test_strategy_names_and_parts():
    assert [s.short_name for s in Strategy] == ["HJ1-RJ2", "RJ2-HJ1", "RJ1-HJ2", "HJ2-RJ1"]
    assert len({s.label for s in Strategy}) == 4
    for s in Strategy:
        assert Strategy.from_parts(s.j1_collector, s.first_jewel) is s
        assert (
            Strategy.parse(s.short_name) is s
            and Strategy.parse(int(s)) is s
            and Strategy.parse(s.name) is s
        )
        (j_a, c_a, p_a), (j_b, c_b, p_b) = s.order
        assert {j_a, j_b} == {1, 2} and c_a != p_a and c_b == p_a and p_b == c_a
        assert s.collector(1) == s.j1_collector
    assert {(s.j1_collector, s.first_jewel) for s in Strategy} == {
        ("H", 1),
        ("H", 2),
        ("R", 1),
        ("R", 2),
    }


@pytest.mark.parametrize("bad", ["HJ1", 4, -1, 1.5, None, True, "XX-YY"])
def test_unknown_strategy_is_a_value_error(bad):
    with pytest.raises(
        ValueError, match=r"strategy: got .*; expected a Strategy, an int in 0\.\.3"
    ):
        Strategy.parse(bad)
    with pytest.raises(ValueError, match=r"strategy: got"):
        plan(bad, initial_state())


def test_first_subgoals_follow_the_strategy():
    start = initial_state()
    for s in Strategy:
        plans = plan(s, start)
        (j_a, c_a, p_a), _ = s.order
        assert plans[c_a].subgoal.name == f"J{j_a}" and plans[c_a].subgoal.kind == "jewel"
        assert plans[p_a].subgoal.name == f"B{j_a}" and plans[p_a].subgoal.hold


def test_path_to_a_jewel_behind_a_closed_door_ends_in_front_of_the_door():
    plans = plan(Strategy.HJ1_RJ2, MazeState(h=(5, 5), r=(7, 5)))
    assert plans["H"].path[-1] == (4, 8)
    plans = plan(Strategy.HJ1_RJ2, MazeState(h=(4, 8), r=(7, 5)))
    assert plans["H"].waiting and plans["H"].action == 0
    plans = plan(Strategy.HJ1_RJ2, MazeState(h=(4, 8), r=B1))  # door open: straight in
    assert plans["H"].path == ((4, 8), D1, J1)


def test_button_holder_waits_until_the_collector_is_out_of_the_pocket():
    s = Strategy.HJ1_RJ2  # R holds B1 while H collects J1, then R collects J2
    for h_cell in (J1, D1):
        plans = plan(s, MazeState(h=h_cell, r=B1, h_jewel=1))
        assert plans["R"].subgoal.name == "B1" and plans["R"].reached and plans["R"].action == 0
        assert plans["H"].subgoal.name == "B2"
    plans = plan(s, MazeState(h=(4, 8), r=B1, h_jewel=1))  # H is out: R heads for J2
    assert plans["R"].subgoal.name == "J2" and plans["R"].action != 0
    # Second jewel: H holds B2 until R has left J2's pocket, then both go to exits.
    plans = plan(s, MazeState(h=B2, r=J2, h_jewel=1, r_jewel=2))
    assert plans["H"].subgoal.name == "B2" and plans["H"].reached
    assert plans["R"].subgoal.kind == "exit"
    plans = plan(s, MazeState(h=B2, r=(5, 1), h_jewel=1, r_jewel=2))
    assert plans["H"].subgoal.kind == "exit" and plans["R"].subgoal.kind == "exit"
    assert plans["H"].subgoal.cell != plans["R"].subgoal.cell


def test_exits_can_be_given_and_must_differ():
    s = MazeState(h=(4, 4), r=(5, 5), h_jewel=1, r_jewel=2)
    plans = plan(Strategy.HJ1_RJ2, s, exits={"H": 1, "R": 0})
    assert (plans["H"].subgoal.name, plans["R"].subgoal.name) == ("E2", "E1")
    with pytest.raises(ValueError, match=r"exits: got .*; expected different exits"):
        plan(Strategy.HJ1_RJ2, s, exits={"H": 1, "R": 1})


@pytest.fixture(scope="module")
def visited_states():
    ds = demonstrations(n=12, seed=5)
    states = []
    for traj, label in zip(ds.trajectories, ds.labels, strict=True):
        for t in range(0, len(traj), 2):
            states.append((Strategy(int(label)), state_from_vector(traj[t])))
    return states


def test_planner_paths_are_valid_and_shortest(visited_states):
    checked_reaching = 0
    for strategy, state in visited_states:
        for agent, p in plan(strategy, state).items():
            here = state.position(agent)
            cells = passable(state, agent)
            assert p.path[0] == here
            for a, b in zip(p.path, p.path[1:], strict=False):
                assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1, (a, b)
                assert b in cells, f"{agent} path enters {b}, closed or occupied"
            dist = independent_distances(cells, here)
            end = p.path[-1]
            assert len(p.path) - 1 == dist[end], (strategy, state, agent)
            if end == p.subgoal.cell:
                checked_reaching += 1
            else:
                # The goal is out of reach now (door, partner): no reachable cell is closer to it.
                assert not np.isfinite(dist.get(p.subgoal.cell, np.inf))
    assert checked_reaching > 100


def test_shortest_path_matches_breadth_first_distances_everywhere():
    cells = set(LAYOUT.free_cells) - set(LAYOUT.doors)
    start = (2, 3)
    dist = independent_distances(cells, start)
    for goal in sorted(cells):
        path = shortest_path(start, goal, open_doors=(False, False))
        if np.isfinite(dist[goal]):
            assert path[-1] == goal and len(path) - 1 == dist[goal]
        else:  # a jewel in its closed pocket: the path stops in front of the door
            assert goal in LAYOUT.jewels
            assert path[-1] == {J1: (4, 8), J2: (5, 1)}[goal] and len(path) - 1 == dist[path[-1]]


def test_following_the_planner_completes_every_strategy_in_its_order():
    for s in Strategy:
        state, states = initial_state(), []
        for _ in range(100):
            p = plan(s, state)
            result = step(state, (p["H"].action, p["R"].action))
            state = result.state
            states.append([*state.h, state.h_jewel, *state.r, state.r_jewel])
            if result.success:
                break
        assert result.success, s
        assert state.t < 40
        assert strategy_of(np.array(states)) is s
        assert stage(s, state) == 2


def test_cached_plan_is_the_plan(visited_states):
    for strategy in Strategy:
        for _, state in visited_states[:40]:
            assert cached_plan(strategy, state, None) == plan(strategy, state)
            exits = {"H": 1, "R": 0}
            assert cached_plan(strategy, state, exits) == plan(strategy, state, exits=exits)
    later = MazeState(h=(2, 3), r=(7, 5), t=17)
    assert cached_plan(Strategy.HJ1_RJ2, later, {}) == plan(Strategy.HJ1_RJ2, initial_state())


def test_consistent_strategies_follow_the_pickups():
    assert consistent_strategies(initial_state()) is None
    # R carries J1 with J2 still in its pocket: R collected J1 first.
    mask = consistent_strategies(MazeState(h=(1, 4), r=(2, 8), r_jewel=1))
    assert [Strategy(i) for i in np.flatnonzero(mask)] == [Strategy.RJ1_HJ2]
    # Both carried, H with J2 and R with J1: either order.
    both = consistent_strategies(MazeState(h=(7, 1), r=(2, 8), h_jewel=2, r_jewel=1))
    assert {Strategy(i) for i in np.flatnonzero(both)} == {Strategy.RJ1_HJ2, Strategy.HJ2_RJ1}


def test_strategy_parse_names_the_parameter():
    with pytest.raises(ValueError, match=r"^strategies: got 9; expected a Strategy"):
        Strategy.parse(9, "strategies")
