"""The robot partner (paper Sec. VI-B): Bayesian strategy inference and landmark following.

Paper: Sec. VI-B.
Guide: docs/robot-partner.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from stratexplain._validation import fail as _fail

__all__ = [
    "DEFAULT_FLOOR",
    "PartnerEpisode",
    "ablation_summary",
    "ablation_contrasts",
    "adaptation_summary",
    "bootstrap_game_intervals",
    "contrast_sentences",
    "boltzmann_probabilities",
    "check_beta",
    "check_floor",
    "advance_landmark",
    "bayes_update",
    "partner_metrics",
    "steps_until_identified",
    "success_rate_table",
    "summarize_episodes",
    "uniform_belief",
    "update_belief",
]

DEFAULT_FLOOR = 1e-3
"""Weight of the uniform distribution mixed into every updated belief (see :func:`update_belief`)."""


def check_beta(beta: Any, name: str = "beta") -> float:
    """Return the rationality ``beta`` as a float, or raise a ValueError unless it is finite and > 0."""
    if isinstance(beta, bool) or not isinstance(beta, int | float | np.integer | np.floating):
        raise _fail(name, repr(beta), "a rationality (inverse temperature) > 0")
    value = float(beta)
    if not (math.isfinite(value) and value > 0):
        raise _fail(name, repr(beta), "a finite rationality (inverse temperature) > 0")
    return value


def check_floor(floor: Any, name: str = "floor") -> float:
    """Return ``floor`` as a float, or raise a ValueError unless it lies in (0, 1)."""
    if isinstance(floor, bool) or not isinstance(floor, int | float | np.integer | np.floating):
        raise _fail(name, repr(floor), "a weight in (0, 1)")
    value = float(floor)
    if not (0.0 < value < 1.0):
        raise _fail(name, repr(floor), "a weight in (0, 1) (a belief needs a floor above 0)")
    return value


def uniform_belief(k: int) -> np.ndarray:
    """The uniform belief over ``k`` strategies."""
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
        raise _fail("k", repr(k), "a number of strategies >= 1")
    return np.full(int(k), 1.0 / int(k))


def boltzmann_probabilities(rewards: Any, beta: float) -> np.ndarray:
    """Boltzmann-rational choice probabilities, :math:`p(a) \\propto \\exp(\\beta\\, r(a))`.

    Parameters
    ----------
    rewards : array of shape (..., n_actions)
        The reward of each action (for the paper's likelihood: minus the distance travelled);
        ``-inf`` marks an action that cannot be taken.
    beta : float
        Rationality (inverse temperature), > 0.

    Returns
    -------
    ndarray of the same shape
        Probabilities along the last axis, computed stably (log-sum-exp); a row whose actions are
        all ``-inf`` is all zeros.

    Examples
    --------
    >>> boltzmann_probabilities([0.0, -1.0], beta=np.log(3.0)).round(3).tolist()
    [0.75, 0.25]
    """
    beta = check_beta(beta)
    r = np.asarray(rewards, dtype=float)
    if r.ndim == 0 or r.shape[-1] == 0:
        raise _fail(
            "rewards", f"an array of shape {r.shape}", "shape (..., n_actions) with n_actions >= 1"
        )
    if np.any(np.isnan(r)) or np.any(r == np.inf):
        raise _fail(
            "rewards", "NaN or +inf values", "finite rewards (or -inf for impossible actions)"
        )
    top = r.max(axis=-1, keepdims=True)
    safe_top = np.where(np.isfinite(top), top, 0.0)
    w = np.exp(beta * (r - safe_top))
    total = w.sum(axis=-1, keepdims=True)
    return np.divide(w, total, out=np.zeros_like(w), where=total > 0)


def update_belief(belief: Any, likelihood: Any, floor: float = DEFAULT_FLOOR) -> np.ndarray:
    """One Bayesian update of the belief over strategies (paper eq. 3), with a floor.

    Parameters
    ----------
    belief : array of shape (k,)
        The prior :math:`b^t`, a distribution over the strategies (their first landmarks).
    likelihood : array of shape (k,)
        :math:`p(a_H^t \\mid s_H^t; l^1_i)` for each strategy ``i``: how likely the human's action
        is under that strategy (any non-negative scale).
    floor : float
        Weight ``eps`` in (0, 1) of the uniform distribution mixed into the posterior:
        :math:`b^{t+1} = (1 - \\epsilon)\\, \\mathrm{posterior} + \\epsilon / k`. Every strategy thus
        keeps at least ``eps / k``, so later evidence can always revive it; and when the action is
        impossible under every strategy (all likelihoods 0) the prior is kept.

    Returns
    -------
    ndarray of shape (k,)
        The posterior :math:`b^{t+1}`: finite, non-negative, summing to 1.

    Raises
    ------
    ValueError
        A belief that is not a distribution, likelihoods of another shape, negative or NaN
        likelihoods, or a floor outside (0, 1).

    Examples
    --------
    >>> update_belief([0.5, 0.5], [0.3, 0.1], floor=1e-9).round(6).tolist()
    [0.75, 0.25]
    >>> update_belief([0.5, 0.5], [0.0, 0.0]).tolist()
    [0.5, 0.5]
    """
    floor = check_floor(floor)
    b = np.asarray(belief, dtype=float)
    if b.ndim != 1 or b.size == 0:
        raise _fail("belief", f"an array of shape {b.shape}", "shape (k,) with k >= 1")
    if (
        not np.all(np.isfinite(b))
        or np.any(b < 0)
        or not math.isclose(float(b.sum()), 1.0, rel_tol=0, abs_tol=1e-6)
    ):
        raise _fail(
            "belief", np.round(b, 6).tolist(), "a distribution (non-negative, summing to 1)"
        )
    lik = np.asarray(likelihood, dtype=float)
    if lik.shape != b.shape:
        raise _fail(
            "likelihood", f"an array of shape {lik.shape}", f"shape {b.shape} (one per strategy)"
        )
    if np.any(np.isnan(lik)) or np.any(lik < 0) or np.any(np.isinf(lik)):
        raise _fail("likelihood", lik.tolist(), "finite likelihoods >= 0")
    return bayes_update(b, lik, floor)


def bayes_update(belief: np.ndarray, likelihood: np.ndarray, floor: float) -> np.ndarray:
    """:func:`update_belief` without the checks of its arguments, for inner loops."""
    # Exactly rounded sums: the result does not depend on the order of the strategies.
    unnormalised = likelihood * belief
    total = math.fsum(unnormalised.tolist())
    posterior = (
        unnormalised / total
        if total > 0 and math.isfinite(total)
        else belief / math.fsum(belief.tolist())
    )
    out = (1.0 - floor) * posterior + floor / belief.size
    return out / math.fsum(out.tolist())


def advance_landmark(pointer: int, n_landmarks: int, done: Callable[[int], bool]) -> int:
    """Move a landmark pointer on past every landmark that is done.

    The pointer ``j`` is the index of the last landmark the team has reached; the planner plans
    from :math:`l^j` to :math:`l^{j+1}`. While :math:`l^{j+1}` is done (both players reached it, or
    the game has moved beyond it), ``j`` moves on.

    Parameters
    ----------
    pointer : int
        Current index, ``-1`` before the first landmark.
    n_landmarks : int
    done : callable
        ``done(i)``: whether landmark ``i`` has been reached (or passed).

    Returns
    -------
    int
        The new pointer (never smaller than ``pointer``, at most ``n_landmarks - 1``).

    Examples
    --------
    >>> advance_landmark(-1, 4, lambda i: i < 2)
    1
    """
    j = int(pointer)
    while j + 1 < n_landmarks and done(j + 1):
        j += 1
    return j


def steps_until_identified(beliefs: Any, truth: int) -> int | None:
    """The first step from which the belief's top strategy is ``truth`` until the end, or None.

    Parameters
    ----------
    beliefs : array of shape (T + 1, k)
        The belief at every step (row ``t`` is the belief the robot acts on at step ``t``).
    truth : int
        The strategy the human played (for a partner who switched, the one it ended with).

    Examples
    --------
    >>> steps_until_identified([[0.5, 0.5], [0.2, 0.8], [0.6, 0.4], [0.3, 0.7]], truth=1)
    3
    """
    b = np.asarray(beliefs, dtype=float)
    if b.ndim != 2 or len(b) == 0:
        raise _fail("beliefs", f"an array of shape {b.shape}", "shape (T + 1, k)")
    if not 0 <= int(truth) < b.shape[1]:
        raise _fail("truth", truth, f"a strategy index in [0, {b.shape[1]})")
    truth = int(truth)
    if b.shape[1] == 1:
        return 0
    # The truth must be strictly on top: a tie says nothing about which strategy is played.
    others = np.delete(b, truth, axis=1).max(axis=1)
    right = b[:, truth] > others
    wrong = np.flatnonzero(~right)
    if wrong.size == 0:
        return 0
    if wrong[-1] == len(b) - 1:
        return None
    return int(wrong[-1] + 1)


@dataclass(frozen=True, eq=False)
class PartnerEpisode:
    """One simulated game of the robot partner with a simulated human.

    Attributes
    ----------
    partner : str
        The kind of simulated human (e.g. ``"follower"``).
    explained : int
        The strategy the human was given (explained to it) at the start.
    played : int
        The strategy the human ended up playing (differs from ``explained`` for a partner that
        plays a random strategy or switches).
    realised : int or None
        The strategy the game actually followed (read from the jewel pickups), None when the game
        did not get that far.
    success : bool
        Whether the team finished within the step limit.
    steps : int
        Steps taken (the step limit when unsuccessful).
    states : ndarray, shape (steps + 1, n)
        The joint states.
    actions : ndarray, shape (steps, n_agents)
        Every player's action at every step (human first).
    beliefs : ndarray, shape (steps + 1, k)
        The robot's belief at every step.
    followed : ndarray of int, shape (steps,)
        The strategy the robot followed at every step.
    identified_at : int or None
        :func:`steps_until_identified` of the beliefs and ``played``.
    seed : int
        The seed the episode was played with.
    info : dict
        Task-specific counts (e.g. how often the robot fell back to its planner or yielded).
    """

    partner: str
    explained: int
    played: int
    realised: int | None
    success: bool
    steps: int
    states: np.ndarray
    actions: np.ndarray
    beliefs: np.ndarray
    followed: np.ndarray
    identified_at: int | None
    seed: int
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def adhered(self) -> bool:
        """Whether the game followed the explained strategy (the paper's strategy adherence)."""
        return self.realised is not None and self.realised == self.explained

    def to_record(self) -> dict[str, Any]:
        """The episode as one flat row (no arrays), for :func:`summarize_episodes`."""
        return {
            "partner": self.partner,
            "explained": self.explained,
            "played": self.played,
            "realised": self.realised,
            "success": self.success,
            "steps": self.steps,
            "identified_at": self.identified_at,
            "identified": self.identified_at is not None,
            "adhered": self.adhered,
            "seed": self.seed,
            **{k: v for k, v in self.info.items() if v is None or np.isscalar(v)},
        }


def _records(episodes: Sequence[PartnerEpisode] | pd.DataFrame) -> pd.DataFrame:
    frame = (
        episodes
        if isinstance(episodes, pd.DataFrame)
        else pd.DataFrame([e.to_record() for e in episodes])
    )
    if frame.empty:
        raise _fail("episodes", "no episodes", "at least one episode")
    return frame


def summarize_episodes(
    episodes: Sequence[PartnerEpisode] | pd.DataFrame,
    within: int | None = None,
    by: Sequence[str] = ("explained", "partner"),
    names: Mapping[int, str] | None = None,
) -> pd.DataFrame:
    """Success rate, steps to finish, identification and adherence per group of episodes.

    Parameters
    ----------
    episodes : sequence of PartnerEpisode, or the DataFrame of their records
    within : int, optional
        Also report ``identified_within``, the share of episodes whose belief was right from
        step ``within`` on.
    by : sequence of str
        The record columns to group by.
    names : mapping of int to str, optional
        Strategy names: add a column ``strategy``, the name of ``explained``, right after it.

    Returns
    -------
    DataFrame
        One row per group: ``n``, ``success_rate``, ``steps_mean``, ``steps_median``, ``steps_max``
        (of successful games), ``identified_rate`` (belief right by the end),
        ``identified_median`` and ``identified_q90`` (steps until it was right for good, over the
        identified episodes), ``identified_within`` (with ``within``) and ``adherence`` (share of
        games that followed the explained strategy).
    """
    frame = _records(episodes)
    rows = []
    for key, group in frame.groupby(list(by), sort=True):
        key = key if isinstance(key, tuple) else (key,)
        done = group[group["success"]]
        ident = group["identified_at"].dropna().astype(float)
        row = dict(zip(by, key, strict=True))
        row.update({
            "n": len(group),
            "success_rate": float(group["success"].mean()),
            "steps_mean": float(done["steps"].mean()) if len(done) else math.nan,
            "steps_median": float(done["steps"].median()) if len(done) else math.nan,
            "steps_max": int(done["steps"].max()) if len(done) else -1,
            "identified_rate": float(group["identified"].mean()),
            "identified_median": float(ident.median()) if len(ident) else math.nan,
            "identified_q90": float(ident.quantile(0.9)) if len(ident) else math.nan,
            "adherence": float(group["adhered"].mean()),
        })  # fmt: skip
        if within is not None:
            row["identified_within"] = float(
                ((group["identified_at"].notna()) & (group["identified_at"] <= within)).mean()
            )
        rows.append(row)
    table = pd.DataFrame(rows)
    if names is not None and "explained" in table:
        table.insert(
            table.columns.get_loc("explained") + 1, "strategy", table["explained"].map(names)
        )
    return table


def success_rate_table(
    episodes: Sequence[PartnerEpisode] | pd.DataFrame,
    names: Mapping[int, str],
    partners: Sequence[str] | None = None,
) -> pd.DataFrame:
    """The success rate of every explained strategy (rows) with every kind of partner (columns).

    Parameters
    ----------
    episodes : sequence of PartnerEpisode, or the DataFrame of their records
    names : mapping of int to str
        The strategies' names, in the order of the rows (e.g. ``{0: "HJ1-RJ2", ...}``).
    partners : sequence of str, optional
        The kinds of partner, in the order of the columns (default: sorted).

    Returns
    -------
    DataFrame
        Index ``strategy`` (the names), columns ``partner``.

    Examples
    --------
    >>> records = pd.DataFrame({"explained": [0, 0, 1], "partner": ["a", "a", "a"],
    ...                         "success": [True, False, True]})
    >>> success_rate_table(records, {0: "S0", 1: "S1"})["a"].tolist()
    [0.5, 1.0]
    """
    frame = _records(episodes)
    frame = frame.assign(strategy=frame["explained"].map(names))
    table = frame.pivot_table(index="strategy", columns="partner", values="success", aggfunc="mean")
    columns = sorted(table.columns) if partners is None else list(partners)
    return table[columns].loc[list(names.values())]


def partner_metrics(
    episodes: Sequence[PartnerEpisode] | pd.DataFrame,
    names: Mapping[int, str],
    partners: Sequence[str] | None = None,
    within: int = 10,
    reference: str = "follower",
) -> dict[str, Any]:
    """The key numbers of a sweep of partner games, as JSON-ready values.

    Parameters
    ----------
    episodes : sequence of PartnerEpisode, or the DataFrame of their records
    names : mapping of int to str
        The strategies' names.
    partners : sequence of str, optional
        The kinds of partner (see :func:`success_rate_table`).
    within : int
        The step by which the belief should have found the reference partner's strategy.
    reference : str
        The kind of partner whose identification is reported on its own (the noisy follower of
        the explained strategy).

    Returns
    -------
    dict
        ``n_games``; ``success_rate`` and ``success_rate_by_strategy_partner`` (name -> partner ->
        rate); ``steps_mean`` (over successful games), ``steps_max`` (over all) and
        ``steps_mean_by_partner``; ``identify_within`` (= ``within``);
        ``<reference>_identified_within`` (share of the reference partner's games whose belief
        was right for good by step ``within``) and ``<reference>_identified_q90`` (the 90 %
        quantile of its steps until then); ``identified_median_by_partner``,
        ``identified_rate_by_partner`` and ``adherence_by_partner``.
        Rates of an empty group are NaN.
    """
    frame = _records(episodes)
    success = success_rate_table(frame, names, partners)
    done = frame[frame["success"]]
    ref = frame[frame["partner"] == reference]
    by_partner = frame.groupby("partner")
    return {
        "n_games": len(frame),
        "success_rate": float(frame["success"].mean()),
        "success_rate_by_strategy_partner": {
            name: {p: float(success.loc[name, p]) for p in success.columns}
            for name in names.values()
        },
        "steps_mean": float(done["steps"].mean()),
        "steps_max": int(frame["steps"].max()),
        "steps_mean_by_partner": done.groupby("partner")["steps"].mean().to_dict(),
        "identify_within": within,
        f"{reference}_identified_within": float(
            (ref["identified_at"].notna() & (ref["identified_at"] <= within)).mean()
        ),
        f"{reference}_identified_q90": float(ref["identified_at"].quantile(0.9)),
        "identified_median_by_partner": by_partner["identified_at"].median().to_dict(),
        "identified_rate_by_partner": by_partner["identified"].mean().to_dict(),
        "adherence_by_partner": by_partner["adhered"].mean().to_dict(),
    }


def _identified_within(group: pd.DataFrame, column: str, within: int) -> float:
    at = group[column]
    return float((at.notna() & (at <= within)).mean())


def _check_bootstrap(n_boot: Any, level: Any) -> tuple[int, float]:
    if isinstance(n_boot, bool) or not isinstance(n_boot, int | np.integer) or n_boot < 100:
        raise _fail("n_boot", repr(n_boot), "a number of bootstrap resamples >= 100")
    if (
        isinstance(level, bool)
        or not isinstance(level, int | float | np.floating)
        or not 0.0 < float(level) < 1.0
    ):
        raise _fail("level", repr(level), "a confidence level in (0, 1), e.g. 0.95")
    return int(n_boot), float(level)


def bootstrap_game_intervals(
    success: Any,
    steps: Any,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int | np.random.SeedSequence = 0,
) -> tuple[list[float], list[float] | None]:
    """Percentile bootstrap intervals of a group of games' success rate and mean steps.

    The games are resampled with replacement (``n_boot`` times, all at once); in each resample the
    success rate is the share of successful games and the mean steps the mean length of its
    successful games (resamples without one are left out of that interval).

    Parameters
    ----------
    success : array of bool, shape (n,)
    steps : array of int, shape (n,)
    n_boot : int
        Bootstrap resamples (>= 100).
    level : float
        Confidence level in (0, 1).
    seed : int or SeedSequence
        Seed of the resampling.

    Returns
    -------
    (list of float, list of float or None)
        ``[lo, hi]`` of the success rate, and of the mean steps (None without a successful game).

    Examples
    --------
    >>> rate, steps = bootstrap_game_intervals([True] * 8 + [False] * 2, [30] * 8 + [150] * 2)
    >>> 0.5 <= rate[0] < 0.8 < rate[1] <= 1.0, steps
    (True, [30.0, 30.0])
    """
    n_boot, level = _check_bootstrap(n_boot, level)
    ok = np.asarray(success, dtype=bool)
    length = np.asarray(steps, dtype=float)
    if ok.ndim != 1 or ok.size == 0 or length.shape != ok.shape:
        raise _fail(
            "success", f"arrays of shapes {ok.shape} and {length.shape}", "two equal (n,) arrays"
        )
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, ok.size, size=(n_boot, ok.size))
    wins = ok[idx]
    n_wins = wins.sum(axis=1)
    tails = 100.0 * np.array([(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    rate = np.percentile(n_wins / ok.size, tails)
    if not ok.any():
        return [float(v) for v in rate], None
    total = np.where(wins, length[idx], 0.0).sum(axis=1)
    keep = n_wins > 0
    mean = np.percentile(total[keep] / n_wins[keep], tails)
    return [float(v) for v in rate], [float(v) for v in mean]


def ablation_summary(
    records: pd.DataFrame,
    within: int = 10,
    by: Sequence[str] = ("robot", "partner"),
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """Success, steps and identification of every kind of robot with every kind of partner.

    Parameters
    ----------
    records : DataFrame
        One row per game with the columns ``by``, ``success``, ``steps``, ``identified_at`` and,
        optionally, ``has_belief`` (whether the robot had a belief at all).
    within : int
        The step by which the belief should have found the partner's strategy.
    by : sequence of str
        The columns that make a cell of the table.
    n_boot, level : int, float
        The bootstrap of the intervals (:func:`bootstrap_game_intervals`).
    seed : int
        Seed of the bootstrap; cell ``i`` (in the order of first appearance) resamples with
        ``SeedSequence([seed, i])``.

    Returns
    -------
    list of dict
        One record per cell, in the order of first appearance: the ``by`` values, ``n_games``,
        ``success_rate`` and ``success_rate_ci``, ``mean_steps`` (over the successful games;
        None when there are none) and ``mean_steps_ci`` (``[lo, hi]``, percentile bootstrap at
        ``level`` over the cell's games), and ``identified_within_<within>`` (the share of games
        whose belief named the strategy played from step ``within`` on; None for a robot without
        a belief).

    Examples
    --------
    >>> records = pd.DataFrame({"robot": ["a", "a", "b"], "partner": ["p"] * 3,
    ...                         "success": [True, False, False], "steps": [30, 150, 150],
    ...                         "identified_at": [4, None, None]})
    >>> row = ablation_summary(records)[0]
    >>> row["success_rate"], row["success_rate_ci"], row["mean_steps"], row["mean_steps_ci"]
    (0.5, [0.0, 1.0], 30.0, [30.0, 30.0])
    """
    frame = _records(records)
    within = int(within)
    n_boot, level = _check_bootstrap(n_boot, level)
    out = []
    for i, (key, group) in enumerate(frame.groupby(list(by), sort=False)):
        key = key if isinstance(key, tuple) else (key,)
        ok = group["success"].astype(bool).to_numpy()
        done = group[ok]
        believes = "has_belief" not in group or bool(group["has_belief"].any())
        rate_ci, steps_ci = bootstrap_game_intervals(
            ok, group["steps"].to_numpy(), n_boot, level, np.random.SeedSequence([int(seed), i])
        )
        row: dict[str, Any] = dict(zip(by, key, strict=True))
        row.update({
            "n_games": len(group),
            "success_rate": float(ok.mean()),
            "success_rate_ci": rate_ci,
            "mean_steps": float(done["steps"].mean()) if len(done) else None,
            "mean_steps_ci": steps_ci,
            f"identified_within_{within}": (
                _identified_within(group, "identified_at", within) if believes else None
            ),
        })  # fmt: skip
        out.append(row)
    return out


def ablation_contrasts(
    records: pd.DataFrame,
    baseline: str,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> list[dict[str, Any]]:
    """How each robot differs from ``baseline`` with each partner, with bootstrap intervals.

    For every robot other than ``baseline`` and every partner: the difference in success rate
    (robot minus baseline) and in mean steps of the successful games, each with a percentile
    bootstrap interval (the two robots' games resampled independently, ``n_boot`` times), and
    the baseline's saving in steps as a share of the robot's mean steps. A difference is
    ``clear`` when its interval excludes 0.

    Parameters
    ----------
    records : DataFrame
        One row per game: ``robot``, ``partner``, ``success``, ``steps``.
    baseline : str
        The robot everything is compared with (e.g. ``"landmarks"``).
    n_boot, level, seed
        As for :func:`ablation_summary` (pair ``i`` resamples with ``SeedSequence([seed, i])``).

    Returns
    -------
    list of dict
        ``robot``, ``partner``, ``success_diff``, ``success_diff_ci``, ``success_clear``,
        ``steps_diff``, ``steps_diff_ci``, ``steps_clear`` (None where a robot won no game) and
        ``steps_saved_share`` (``steps_diff / robot's mean steps``: the share of its steps the
        baseline saves).
    """
    frame = _records(records)
    n_boot, level = _check_bootstrap(n_boot, level)
    robots = list(dict.fromkeys(frame["robot"]))
    if baseline not in robots:
        raise _fail("baseline", repr(baseline), f"one of the records' robots {robots}")
    tails = 100.0 * np.array([(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    out = []
    i = 0
    for robot in robots:
        if robot == baseline:
            continue
        for partner in dict.fromkeys(frame["partner"]):
            a = frame[(frame["robot"] == robot) & (frame["partner"] == partner)]
            b = frame[(frame["robot"] == baseline) & (frame["partner"] == partner)]
            if a.empty or b.empty:
                continue
            rng = np.random.default_rng(np.random.SeedSequence([int(seed), i]))
            i += 1
            draws = {}
            for name, g in (("a", a), ("b", b)):
                ok = g["success"].astype(bool).to_numpy()
                length = g["steps"].to_numpy(dtype=float)
                idx = rng.integers(0, ok.size, size=(n_boot, ok.size))
                wins = ok[idx]
                n_wins = wins.sum(axis=1)
                with np.errstate(invalid="ignore", divide="ignore"):
                    mean = np.where(wins, length[idx], 0.0).sum(axis=1) / n_wins
                draws[name] = (ok, length, n_wins / ok.size, mean)
            ok_a, len_a, rate_a, mean_a = draws["a"]
            ok_b, len_b, rate_b, mean_b = draws["b"]
            success_ci = np.percentile(rate_a - rate_b, tails)
            row: dict[str, Any] = {
                "robot": robot,
                "partner": partner,
                "success_diff": float(ok_a.mean() - ok_b.mean()),
                "success_diff_ci": [float(v) for v in success_ci],
                "success_clear": bool(success_ci[0] > 0 or success_ci[1] < 0),
                "steps_diff": None,
                "steps_diff_ci": None,
                "steps_clear": None,
                "steps_saved_share": None,
            }
            if ok_a.any() and ok_b.any():
                diff = mean_a - mean_b
                steps_ci = np.percentile(diff[np.isfinite(diff)], tails)
                d = float(len_a[ok_a].mean() - len_b[ok_b].mean())
                row.update({
                    "steps_diff": d,
                    "steps_diff_ci": [float(v) for v in steps_ci],
                    "steps_clear": bool(steps_ci[0] > 0 or steps_ci[1] < 0),
                    "steps_saved_share": d / float(len_a[ok_a].mean()),
                })  # fmt: skip
            out.append(row)
    return out


def adaptation_summary(records: pd.DataFrame, within: int = 10) -> dict[str, Any]:
    """Success and steps of games in which the person had to find the robot's strategy.

    Parameters
    ----------
    records : DataFrame
        One row per game: ``success``, ``steps`` and ``person_identified_at`` (the step from which
        the person's belief named the robot's strategy until the end, or None).
    within : int

    Returns
    -------
    dict
        ``n_games``, ``success_rate``, ``mean_steps`` (successful games; None when none),
        ``person_identified_rate`` (share of games in which the person's belief ended on the
        robot's strategy) and ``person_identified_within_<within>``.
    """
    frame = _records(records)
    done = frame[frame["success"].astype(bool)]
    at = frame["person_identified_at"]
    return {
        "n_games": len(frame),
        "success_rate": float(frame["success"].mean()),
        "mean_steps": float(done["steps"].mean()) if len(done) else None,
        "person_identified_rate": float(at.notna().mean()),
        f"person_identified_within_{int(within)}": _identified_within(
            frame, "person_identified_at", int(within)
        ),
    }


def contrast_sentences(
    contrasts: Sequence[Mapping[str, Any]], baseline: str = "landmarks"
) -> list[str]:
    """One sentence per robot: where ``baseline`` beats it, by how much, and where the intervals
    cannot tell them apart (from :func:`ablation_contrasts`).

    Examples
    --------
    >>> rows = [{"robot": "r", "partner": "p", "success_diff": 0.0, "success_diff_ci": [0.0, 0.0],
    ...          "success_clear": False, "steps_diff": 9.0, "steps_diff_ci": [7.0, 11.0],
    ...          "steps_clear": True, "steps_saved_share": 0.2}]
    >>> contrast_sentences(rows)[0]
    '`landmarks` against `r`: success rates cannot be told apart with p; fewer steps with p (9.0 fewer, 95% CI 7.0 to 11.0, 20% of its steps).'
    """
    out = []
    for robot in dict.fromkeys(str(r["robot"]) for r in contrasts):
        rows = [r for r in contrasts if str(r["robot"]) == robot]
        parts = []
        wins = [r for r in rows if r["success_clear"] and r["success_diff"] < 0]
        loses = [r for r in rows if r["success_clear"] and r["success_diff"] > 0]
        same = [r for r in rows if not r["success_clear"]]
        if wins:
            parts.append(
                "higher success with "
                + ", ".join(
                    f"{r['partner']} ({-100 * r['success_diff']:.1f} points, 95% CI "
                    f"{-100 * r['success_diff_ci'][1]:.1f} to {-100 * r['success_diff_ci'][0]:.1f})"
                    for r in wins
                )
            )
        if loses:
            parts.append(
                "lower success with "
                + ", ".join(f"{r['partner']} ({100 * r['success_diff']:.1f} points)" for r in loses)
            )
        if same:
            parts.append(
                "success rates cannot be told apart with " + ", ".join(r["partner"] for r in same)
            )
        fewer = [r for r in rows if r["steps_clear"] and r["steps_diff"] > 0]
        more = [r for r in rows if r["steps_clear"] and r["steps_diff"] < 0]
        tied = [r for r in rows if r["steps_clear"] is False]
        if fewer:
            parts.append(
                "fewer steps with "
                + ", ".join(
                    f"{r['partner']} ({r['steps_diff']:.1f} fewer, 95% CI "
                    f"{r['steps_diff_ci'][0]:.1f} to {r['steps_diff_ci'][1]:.1f}, "
                    f"{100 * r['steps_saved_share']:.0f}% of its steps)"
                    for r in fewer
                )
            )
        if more:
            parts.append(
                "more steps with "
                + ", ".join(f"{r['partner']} ({-r['steps_diff']:.1f} more)" for r in more)
            )
        if tied:
            parts.append("steps cannot be told apart with " + ", ".join(r["partner"] for r in tied))
        out.append(f"`{baseline}` against `{robot}`: " + "; ".join(parts) + ".")
    return out
