"""The maze's template narrator: short texts that name the right players, directions and objects."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.landmarks import find_landmarks
from stratexplain.narration import narrate
from stratexplain.tasks import maze
from stratexplain.tasks.maze.words import narrate_maze

LIMIT = 15  # the prompt asks for fewer than 15 words

# Upper/lower by the layout's rows, independently of the narrator's own naming.
WHERE = {}
for kind, cells in (
    ("jewel", maze.LAYOUT.jewels),
    ("door", maze.LAYOUT.doors),
    ("button", maze.LAYOUT.buttons),
    ("exit", maze.LAYOUT.exits),
):
    top = min(cells)
    for i, c in enumerate(cells, start=1):
        WHERE[kind, i] = ("upper" if c == top else "lower", c)
PLACE = re.compile(r"\b(upper|lower) (button|exit|doorway|door|pocket|jewel)\b")
DIRECTION = re.compile(r"\b(up|down|left|right)\b")


def expected_directions(b: tuple[int, int], c: tuple[int, int]) -> set[str]:
    dr, dc = c[0] - b[0], c[1] - b[1]
    return {
        w for w, on in (("up", dr < 0), ("down", dr > 0), ("left", dc < 0), ("right", dc > 0)) if on
    }


def place_cells(where: str, kind: str) -> set[tuple[int, int]]:
    kind = {"doorway": "door", "pocket": "jewel"}.get(kind, kind)
    return {cell for (k, _), (w, cell) in WHERE.items() if k == kind and w == where}


def check_maze_text(b_vec, c_vec, text: str) -> None:
    """Fail unless ``text`` is a true, short account of going from state b to state c."""
    b, c = maze.state_from_vector(np.asarray(b_vec)), maze.state_from_vector(np.asarray(c_vec))
    assert len(text.split()) < LIMIT and len(re.findall(r"[\w']+", text)) < LIMIT, text
    assert text.endswith(".")
    clauses = text.rstrip(".").split("; ")
    assert [cl.split()[0] for cl in clauses] == ["H", "R"], text
    for agent, clause in zip(maze.AGENTS, clauses, strict=True):
        start, end = b.position(agent), c.position(agent)
        said = set(DIRECTION.findall(clause))
        true = expected_directions(start, end)
        assert said <= true, (text, agent, true)
        collected = c.jewel(agent) if c.jewel(agent) != b.jewel(agent) else 0
        if not true:
            assert re.search(r"\b(stays|waits|collects)\b", clause), text
        elif not said:
            assert re.search(r"\b(collects|goes to|enters|reaches)\b", clause), text
        # Every place it names is where the player ends, or next to it (or the jewel it collected).
        for where, kind in PLACE.findall(clause):
            if kind == "jewel" and collected and WHERE["jewel", collected][0] == where:
                continue
            if re.search(rf"\blea(ves|ving) {where} {kind}\b", clause):
                assert start in place_cells(where, kind), (text, agent, where, kind)
                continue
            near = {
                x for x in place_cells(where, kind) if abs(x[0] - end[0]) + abs(x[1] - end[1]) <= 1
            }
            assert near, (text, agent, where, kind)
        # What it must name.
        if collected:
            assert re.search(
                rf"\bcollect(s|ing)? {WHERE['jewel', collected][0]} jewel\b", clause
            ), text
        for kind in ("button", "exit"):
            for i in (1, 2):
                where, cell = WHERE[kind, i]
                if end == cell and (start != cell or kind == "button"):
                    assert f"{where} {kind}" in clause, text


def test_the_papers_example_pair():
    # Appendix B, in our coordinates (the paper counts from 1): B has R at (7, 5) and H at (2, 3);
    # C has H on the button at (1, 4) and R at (3, 8), holding a jewel.
    b = [2, 3, 0, 7, 5, 0]
    c = [1, 4, 0, 3, 8, 1]
    text = narrate_maze(b, c)
    assert text == "H moves up to upper button; R moves up and right, collecting upper jewel."
    check_maze_text(b, c, text)


@pytest.fixture(scope="module")
def demo_landmarks():
    ds = maze.TASK.dataset(24, seed=0)
    clusters = cluster_strategies(ds, k=4, seed=0)
    found = find_landmarks(
        ds, clusters, discretize=maze.TASK.discretize, n_state_clusters=8, min_coverage=0.9
    )
    return ds, clusters, found


def test_every_landmark_pair_of_every_demonstrated_strategy(demo_landmarks):
    ds, clusters, found = demo_landmarks
    followed = maze.cluster_strategies_followed(clusters, ds)
    assert set(followed) == set(maze.Strategy), "the four clusters are the four strategies"
    n_pairs = 0
    for s in found.strategies:
        states = found.states(s)
        assert len(states) >= 3
        for b, c in itertools.pairwise(states):
            check_maze_text(b, c, narrate_maze(b, c))
            n_pairs += 1
    assert n_pairs >= 12


def planner_game(strategy: maze.Strategy) -> np.ndarray:
    state, states = maze.initial_state(), [maze.state_to_vector(maze.initial_state())]
    for _ in range(100):
        plans = maze.plan(strategy, state)
        result = maze.step(state, (plans["H"].action, plans["R"].action))
        state = result.state
        states.append(maze.state_to_vector(state))
        if result.success:
            return np.array(states)
    raise AssertionError(f"the planner did not finish {strategy.short_name}")


@pytest.mark.parametrize("strategy", list(maze.Strategy), ids=lambda s: s.short_name)
def test_planner_games_are_told_event_by_event(strategy):
    game = planner_game(strategy)
    events = maze.trajectory_events(game)
    times = [0, *sorted({t for t, _, _ in events})]
    for k, t in enumerate(times[:-1]):
        for u in times[k + 1 : k + 3]:  # the next event, and the one after (two things happen)
            check_maze_text(game[t], game[u], narrate_maze(game[t], game[u]))
    # Who collects which jewel, in the strategy's order, is said by the narrator.
    (j_a, who_a, holder_a), _ = strategy.order
    t_a = next(t for t, agent, name in events if name == f"J{j_a}")
    text = narrate_maze(game[0], game[t_a])
    where = WHERE["jewel", j_a][0]
    assert re.search(rf"\b{who_a} [^;]*collect\w* {where} jewel", text), text


def test_random_state_pairs_stay_short_and_true():
    rng = np.random.default_rng(0)
    free = sorted(maze.LAYOUT.free_cells)
    for _ in range(300):
        vectors = []
        for _ in range(2):
            h, r = rng.choice(len(free), size=2, replace=False)
            vectors.append([*free[h], 0, *free[r], 0])
        b, c = vectors
        jewels = rng.permutation([0, 1, 2])[:2]
        c[2], c[5] = int(jewels[0]), int(jewels[1])
        check_maze_text(b, c, narrate_maze(b, c))


def test_waiting_and_identical_states():
    assert (
        narrate_maze([1, 4, 0, 4, 8, 0], [1, 4, 0, 3, 8, 1])
        == "H stays on upper button; R moves up to collect upper jewel."
    )
    assert narrate_maze([2, 3, 0, 7, 5, 0], [2, 3, 0, 7, 5, 0]) == "H and R stay where they are."


def test_leaving_a_button_is_said():
    assert (
        narrate_maze([2, 3, 0, 8, 6, 0], [2, 3, 0, 7, 6, 0])
        == "H stays; R moves up, leaving lower button."
    )


def test_collecting_and_coming_back_is_told_in_order():
    text = narrate_maze([3, 8, 0, 1, 4, 0], [5, 6, 1, 2, 2, 0])
    assert text.startswith("H collects upper jewel, then moves down"), text


def test_narrate_dispatches_on_the_task():
    assert narrate(maze.TASK, [2, 3, 0, 7, 5, 0], [1, 4, 0, 3, 8, 1]).startswith("H moves up")
    with pytest.raises(ValueError, match="vector"):
        narrate_maze([2, 3, 0], [1, 4, 0, 3, 8, 1])
