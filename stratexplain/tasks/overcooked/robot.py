"""The landmark robot for Overcooked, its baselines, and partner games with the cloned humans.

A kitchen's strategies are its per-soup clusters read as divisions of labour (who puts the
onions in, who fetches the dishes: :func:`kitchen_strategies`); :class:`RoleAgent` plans its part
of the next soup stage with overcooked-ai's planners, and the landmark robot infers its partner's
strategy with eq. 3. :func:`play_games` plays every robot of :data:`ROBOTS` on the same seeded
games with the cloned human; :func:`partner_table` gives soups per 1,200 steps with bootstrap
intervals.

Paper: Sec. VI (eq. 3, the robot partner).
Guide: docs/overcooked-partner.md.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import check_choice, check_int
from stratexplain.partner import (
    DEFAULT_FLOOR,
    boltzmann_probabilities,
    steps_until_identified,
    uniform_belief,
    update_belief,
)
from stratexplain.tasks.overcooked.env import action_manager, data_mdp, import_planning, step
from stratexplain.tasks.overcooked.human_model import ClonedHuman, HumanModel
from stratexplain.tasks.overcooked.layouts import LAYOUTS

__all__ = [
    "GAME_STEPS",
    "ROBOTS",
    "PartnerStrategy",
    "RoleAgent",
    "bootstrap_ci",
    "kitchen_strategies",
    "partner_table",
    "play_game",
    "play_games",
    "plot_partner_table",
    "ROBOT_COLORS",
]

GAME_STEPS = 1200
ROBOTS: tuple[str, ...] = (
    "landmarks",
    "wrong_landmarks",
    "no_landmarks",
    "greedy",
    "human_model",
    "human_model_argmax",
)
PARTS = ("onions", "dishes")
SHARE = 1 / 3
"""A player's share of a part (onions put in, dishes fetched) from which the part is its own."""


@dataclass(frozen=True)
class PartnerStrategy:
    """A division of labour the robot can play.

    Attributes
    ----------
    name : str
        The names of the clusters it merges, joined with ``" / "``.
    parts : tuple of frozenset
        Player 1's and Player 2's parts (subsets of ``{"onions", "dishes"}``).
    onions_P1, dish_P1 : float
        The clusters' share of the onions put in and of the dishes fetched by Player 1 (weighted
        by their soups).
    soups : int
        Soups of the clusters.
    clusters : tuple of int
    """

    name: str
    parts: tuple[frozenset, frozenset]
    onions_P1: float
    dish_P1: float
    soups: int
    clusters: tuple[int, ...]


def _parts(onions_p1: float, dish_p1: float) -> tuple[frozenset, frozenset]:
    shares = (onions_p1, dish_p1)
    p1 = {p for p, share in zip(PARTS, shares, strict=True) if share >= SHARE}
    p2 = {p for p, share in zip(PARTS, shares, strict=True) if 1 - share >= SHARE}
    return frozenset(p1), frozenset(p2)


def kitchen_strategies(
    layout: str, seed: int = 0, k_max: int = 6, cache: Any = None
) -> tuple[list[PartnerStrategy], pd.DataFrame]:
    """The strategies of a kitchen's soup episodes, as divisions of labour the robot can play.

    Parameters
    ----------
    layout : str
    seed : int
        Seeds the clustering.
    k_max : int
        Largest k of the silhouette analysis (from 2).
    cache : ArtifactCache, optional
        Where the soup episodes' dataset is kept.

    Returns
    -------
    strategies : list of PartnerStrategy
        Largest first.
    labour : DataFrame
        :func:`~stratexplain.tasks.overcooked.strategies.division_of_labour` of the clusters,
        with the column ``partner_strategy`` (the index into ``strategies``).
    """
    from stratexplain.artifacts import ArtifactCache
    from stratexplain.clustering import cluster_strategies
    from stratexplain.tasks import get_task
    from stratexplain.tasks.overcooked.strategies import division_of_labour

    name = check_choice("layout", layout, LAYOUTS)
    task = get_task("overcooked", layout=name)
    cache = cache or ArtifactCache(None)
    ds = cache.dataset(task, 10**6, seed=seed)
    clusters = cluster_strategies(
        ds, k_range=range(2, min(check_int("k_max", k_max, low=2), len(ds) - 1) + 1), seed=seed
    )
    labour = division_of_labour(ds, clusters.labels, clusters.k)
    groups: dict[tuple[frozenset, frozenset], list[int]] = {}
    for row in labour.itertuples():
        groups.setdefault(_parts(row.onions_in_P1, row.dish_P1), []).append(int(row.strategy))
    strategies = []
    for parts, members in groups.items():
        rows = labour[labour["strategy"].isin(members)]
        w = rows["soups"].to_numpy(dtype=float)
        strategies.append(
            PartnerStrategy(
                name=" / ".join(rows["name"]),
                parts=parts,
                onions_P1=float(np.average(rows["onions_in_P1"], weights=w)),
                dish_P1=float(np.average(rows["dish_P1"], weights=w)),
                soups=int(w.sum()),
                clusters=tuple(members),
            )
        )
    strategies.sort(key=lambda s: -s.soups)
    index = {c: i for i, s in enumerate(strategies) for c in s.clusters}
    labour = labour.assign(partner_strategy=[index[int(c)] for c in labour["strategy"]])
    return strategies, labour


def _reachable(mlam: Any, start: Any, positions: list) -> list:
    """The motion goals at ``positions`` a player at ``start`` can reach."""
    goals = mlam._get_ml_actions_for_positions(list(positions))
    return [g for g in goals if mlam.motion_planner.is_valid_motion_start_goal_pair(start, g)]


def _motion_goals(mlam: Any, state: Any, player: int, parts: frozenset) -> list | None:
    """The motion goals of ``player``'s part in ``state`` (None: nothing of its part to do).

    Where the kitchen separates the players (its counter goals, ``mlam.counter_drop``, are the
    shared counters), a player holding an item whose next use it cannot reach puts it on an
    empty shared counter, and it takes from the counters only the items whose next use it can
    reach (a hand-over).
    """
    me, other = state.players[player], state.players[1 - player]
    mdp = mlam.mdp
    counters = mdp.get_counter_objects_dict(state, list(mdp.terrain_pos_dict["X"]))
    pots = mdp.get_pot_states(state)
    start = me.pos_and_or
    handover = bool(mlam.counter_drop)
    reach_pots = handover and bool(_reachable(mlam, start, mdp.get_pot_locations()))
    if me.has_object():
        held = me.get_object().name
        if held == "onion":
            goals = mlam.put_onion_in_pot_actions(pots)
            use = mdp.get_pot_locations()
        elif held == "dish":
            goals = mlam.pickup_soup_with_dish_actions(pots, only_nearly_ready=True)
            use = mdp.get_pot_locations()
        else:
            goals = mlam.deliver_soup_actions()
            use = mdp.get_serving_locations()
        if handover and not _reachable(mlam, start, use):
            goals = mlam.place_obj_on_counter_actions(state)
    else:
        goals = []
        soon = len(pots["ready"]) + len(pots["cooking"]) > 0
        other_dish = other.has_object() and other.get_object().name == "dish"
        shared = set(mlam.counter_drop)
        dish_waiting = any(c in shared for c in counters["dish"])
        if handover and not reach_pots:
            # This side cannot use what it fetches: take from the dispensers only, for the other.
            if "dishes" in parts and soon and not other_dish and not dish_waiting:
                goals = mlam.pickup_dish_actions(counters, only_use_dispensers=True)
            elif (
                "onions" in parts and sum(c in shared for c in counters["onion"]) < len(shared) - 1
            ):
                goals = mlam.pickup_onion_actions(counters, only_use_dispensers=True)
        elif "dishes" in parts and soon and not other_dish:
            goals = mlam.pickup_dish_actions(counters)
        elif "onions" in parts and (pots["empty"] or pots["1_items"] or pots["2_items"]):
            goals = mlam.pickup_onion_actions(counters)
        if handover and not goals and "dishes" in parts:
            goals = mlam.pickup_counter_soup_actions(counters)
        if not goals:
            return None
    valid = [g for g in goals if mlam.motion_planner.is_valid_motion_start_goal_pair(start, g)]
    return valid or None


def _greedy_class() -> type:
    import_planning()
    from overcooked_ai_py.agents.agent import GreedyHumanModel

    return GreedyHumanModel


class RoleAgent:
    """A planner partner that does its part of a division of labour (see the module docstring).

    Parameters
    ----------
    mlam : MediumLevelActionManager
    player : int
    parts : frozenset
        Its part, a subset of ``{"onions", "dishes"}``; settable (:attr:`parts`).
    """

    def __init__(self, mlam: Any, player: int, parts: frozenset) -> None:
        greedy = _greedy_class()(mlam, auto_unstuck=True)
        greedy.set_agent_index(player)
        self._greedy, self.mlam, self.player, self.parts = greedy, mlam, player, frozenset(parts)

    def action(self, state: Any) -> Any:
        from overcooked_ai_py.mdp.actions import Action

        goals = _motion_goals(self.mlam, state, self.player, self.parts)
        if goals is None:
            self._greedy.prev_state = state
            return Action.STAY
        # GreedyHumanModel's goal choice and unsticking, on our goals.
        self._greedy.ml_action = lambda _state: goals
        return self._greedy.action(state)[0]


def _likelihoods(
    mlam: Any,
    state: Any,
    action: Any,
    player: int,
    strategies: Sequence[PartnerStrategy],
    beta: float,
) -> np.ndarray:
    """p(a | s; strategy) of ``player``'s action under each strategy (eq. 3's likelihood)."""
    from overcooked_ai_py.mdp.actions import Action

    me = state.players[player]
    planner = mlam.motion_planner
    out = np.empty(len(strategies))
    memo: dict[frozenset, float] = {}
    for i, strategy in enumerate(strategies):
        parts = strategy.parts[player]
        if parts in memo:
            out[i] = memo[parts]
            continue
        goals = _motion_goals(mlam, state, player, parts)
        rewards = np.empty(len(Action.ALL_ACTIONS))
        for j, a in enumerate(Action.ALL_ACTIONS):
            if goals is None:  # nothing to do: staying is what the strategy expects
                rewards[j] = 0.0 if a == Action.STAY else -1.0
                continue
            if a == Action.INTERACT:
                at_goal = me.pos_and_or in goals
                rewards[j] = 0.0 if at_goal else -(1 + _cost(planner, me.pos_and_or, goals))
                continue
            new = mlam.mdp._move_if_direction(me.position, me.orientation, a)
            rewards[j] = -(1 + _cost(planner, new, goals))
        p = boltzmann_probabilities(rewards, beta)[Action.ACTION_TO_INDEX[action]]
        memo[parts] = out[i] = p
    return out


def _cost(planner: Any, start: Any, goals: list) -> float:
    costs = [
        planner.get_plan(start, g)[2]
        for g in goals
        if planner.is_valid_motion_start_goal_pair(start, g)
    ]
    return float(min(costs)) if costs else 50.0


def _team_parts(events: np.ndarray) -> tuple[float, float]:
    """Player 1's share of the onions potted and of the dishes fetched in a game."""
    onions, dishes = events[:, 0], events[:, 1]
    return (
        float(onions[0] / onions.sum()) if onions.sum() else 0.5,
        float(dishes[0] / dishes.sum()) if dishes.sum() else 0.5,
    )


def _truth(strategies: Sequence[PartnerStrategy], events: np.ndarray) -> int:
    """The strategy nearest to the division of labour the game showed."""
    shares = np.array(_team_parts(events))
    d = [np.sum((shares - (s.onions_P1, s.dish_P1)) ** 2) for s in strategies]
    return int(np.argmin(d))


def play_game(
    layout: str,
    robot: str,
    human: HumanModel,
    strategies: Sequence[PartnerStrategy],
    seed: int,
    cache_dir: Any = None,
    steps: int = GAME_STEPS,
    beta: float = 1.0,
    floor: float = DEFAULT_FLOOR,
) -> dict[str, Any]:
    """One game of ``robot`` with the cloned human of ``layout``.

    Returns
    -------
    dict
        ``robot``, ``layout``, ``seed``, ``robot_player``, ``soups``, ``steps``, ``seconds``,
        ``unstuck_moves`` (the cloned human's), and for the two landmark robots ``truth`` (the
        strategy nearest the game's division of labour), ``steps_to_identify`` (None: never)
        and ``final_belief``.
    """
    import_planning()
    from overcooked_ai_py.mdp.actions import Action

    name = check_choice("layout", layout, LAYOUTS)
    robot = check_choice("robot", robot, ROBOTS)
    seed = check_int("seed", seed, low=0)
    start = time.perf_counter()
    np.random.seed(seed)  # noqa: NPY002 (GreedyHumanModel's unsticking draws from the global generator)
    rng = np.random.default_rng(seed)
    mdp = data_mdp(name)
    mlam = action_manager(name, cache_dir)
    r = seed % 2
    h = 1 - r
    argmax = robot == "human_model_argmax"
    person = ClonedHuman(human, h, rng, choice="argmax" if argmax else "sample")
    inferring = robot in ("landmarks", "wrong_landmarks")
    if robot in ("human_model", "human_model_argmax"):
        agent: Any = ClonedHuman(human, r, rng, choice="argmax" if argmax else "sample")
    elif robot == "greedy":
        agent = _greedy_class()(mlam, auto_unstuck=True)
        agent.set_agent_index(r)
    else:
        agent = RoleAgent(mlam, r, frozenset(PARTS))
    belief = uniform_belief(len(strategies))
    beliefs = [belief]
    events = np.zeros((2, 2))  # per player: onions potted, dishes fetched
    state = mdp.get_standard_start_state()
    soups = 0
    for _ in range(steps):
        if inferring:
            order = np.argsort(-belief, kind="stable")
            pick = order[0] if robot == "landmarks" else order[-1]
            if robot == "wrong_landmarks" and len(strategies) == 1:
                agent.parts = strategies[0].parts[h]
            else:
                agent.parts = strategies[pick].parts[r]
        joint = [None, None]
        joint[r] = agent.action(state) if robot != "greedy" else agent.action(state)[0]
        joint[h] = person.action(state)
        if inferring:
            like = _likelihoods(mlam, state, joint[h], h, strategies, beta)
            belief = update_belief(belief, like, floor)
            beliefs.append(belief)
        state, delivered, infos = step(mdp, state, tuple(joint))
        soups += delivered
        ev = infos["event_infos"]
        events[:, 0] += ev["potting_onion"]
        events[:, 1] += ev["dish_pickup"]
    out: dict[str, Any] = {
        "robot": robot,
        "layout": name,
        "seed": seed,
        "robot_player": r,
        "soups": soups,
        "steps": steps,
        "unstuck_moves": person.unstuck_moves,
        "onions_P1": _team_parts(events)[0],
        "dish_P1": _team_parts(events)[1],
    }
    if inferring:
        truth = _truth(strategies, events)
        out["truth"] = truth
        out["steps_to_identify"] = steps_until_identified(np.array(beliefs), truth)
        out["final_belief"] = [float(b) for b in belief]
    out["seconds"] = time.perf_counter() - start
    del Action
    return out


def play_games(
    layout: str,
    human: HumanModel,
    strategies: Sequence[PartnerStrategy],
    n_games: int,
    robots: Sequence[str] = ROBOTS,
    seed: int = 0,
    cache_dir: Any = None,
    steps: int = GAME_STEPS,
    progress: bool = True,
) -> pd.DataFrame:
    """:func:`play_game` for every robot on the same ``n_games`` seeds (``seed`` ... ``seed + n -
    1``): one row per game."""
    from stratexplain.progress import progress_bar as tqdm

    n_games = check_int("n_games", n_games, low=1)
    jobs = [(rb, seed + g) for rb in robots for g in range(n_games)]
    rows = [
        play_game(layout, rb, human, strategies, s, cache_dir=cache_dir, steps=steps)
        for rb, s in tqdm(jobs, desc=f"partner games ({layout})", disable=not progress)
    ]
    return pd.DataFrame(rows)


def bootstrap_ci(
    values: Any, seed: int = 0, n_boot: int = 2000, level: float = 0.95
) -> list[float]:
    """Percentile bootstrap interval of the mean of ``values`` (``[lo, hi]``)."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 1 or len(v) == 0:
        raise ValueError(f"values: got shape {v.shape}; expected a non-empty 1-d array")
    rng = np.random.default_rng(seed)
    means = v[rng.integers(len(v), size=(n_boot, len(v)))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return [float(lo), float(hi)]


def partner_table(
    games: pd.DataFrame, real_teams: float, within: int = 100, seed: int = 0
) -> pd.DataFrame:
    """One row per robot: soups per 1,200 steps with a bootstrap 95% interval, and how often the
    landmark robots identified the strategy within ``within`` steps.

    Returns
    -------
    DataFrame
        ``robot``, ``layout``, ``games``, ``soups_per_1200``, ``soups_per_1200_ci``,
        ``identified_within_100`` (None for robots that infer nothing) and
        ``real_teams_soups_per_1200``.
    """
    rows = []
    for robot in [r for r in ROBOTS if r in set(games["robot"])]:
        g = games[games["robot"] == robot]
        per = g["soups"].to_numpy(dtype=float) * GAME_STEPS / g["steps"].to_numpy(dtype=float)
        row = {
            "robot": robot,
            "layout": str(g["layout"].iloc[0]),
            "games": len(g),
            "soups_per_1200": float(per.mean()),
            "soups_per_1200_ci": bootstrap_ci(per, seed=seed),
            "identified_within_100": None,
            "real_teams_soups_per_1200": float(real_teams),
        }
        if "steps_to_identify" in g and robot in ("landmarks", "wrong_landmarks"):
            found = g["steps_to_identify"]
            row["identified_within_100"] = float(
                np.mean([s is not None and not pd.isna(s) and s <= within for s in found])
            )
        rows.append(row)
    return pd.DataFrame(rows)


ROBOT_COLORS: dict[str, str] = {
    "landmarks": "#4C72B0",
    "wrong_landmarks": "#DD8452",
    "no_landmarks": "#8C8C8C",
    "greedy": "#55A868",
    "human_model": "#8172B3",
    "human_model_argmax": "#B59FD9",
}
"""One colour per robot, the same in every kitchen's figure."""


def plot_partner_table(table: pd.DataFrame, ax: Any = None) -> Any:
    """Soups per 1,200 steps per robot (bootstrap 95% intervals), the real teams as a line.

    Parameters
    ----------
    table : DataFrame
        :func:`partner_table` of one kitchen.
    ax : matplotlib Axes, optional

    Returns
    -------
    Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.0, 3.2))
    x = np.arange(len(table))
    means = table["soups_per_1200"].to_numpy(dtype=float)
    ci = np.array(table["soups_per_1200_ci"].tolist(), dtype=float)
    colors = [ROBOT_COLORS.get(r, "#4D4D4D") for r in table["robot"]]
    ax.bar(x, means, color=colors, label="with the cloned human (mean)")
    ax.errorbar(x, means, yerr=[means - ci[:, 0], ci[:, 1] - means], fmt="none",
                ecolor="black", capsize=3, label="bootstrap 95% CI")  # fmt: skip
    real = float(table["real_teams_soups_per_1200"].iloc[0])
    ax.axhline(real, color="black", linestyle="--", label=f"real teams ({real:.1f})")
    ax.set_xticks(x, [r.replace("_", " ") for r in table["robot"]], rotation=30, ha="right")
    ax.set_xlabel("robot partner")
    ax.set_ylabel("soups per 1,200 steps")
    ax.set_title(str(table["layout"].iloc[0]))
    # Outside the axes: the bars reach the top on the kitchens where the planners do well.
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax
