"""The generic robot partner: eq. 3 with its floor, Boltzmann probabilities, identification, summaries."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from stratexplain.partner import (
    PartnerEpisode,
    ablation_contrasts,
    ablation_summary,
    adaptation_summary,
    advance_landmark,
    boltzmann_probabilities,
    bootstrap_game_intervals,
    check_beta,
    contrast_sentences,
    partner_metrics,
    steps_until_identified,
    success_rate_table,
    summarize_episodes,
    uniform_belief,
    update_belief,
)


def test_update_belief_matches_a_posterior_computed_by_hand():
    prior = [0.5, 0.3, 0.2]
    likelihood = [0.2, 0.5, 0.1]
    # Unnormalised 0.10, 0.15, 0.02; evidence 0.27.
    by_hand = np.array([0.10, 0.15, 0.02]) / 0.27
    eps = 0.03
    got = update_belief(prior, likelihood, floor=eps)
    np.testing.assert_allclose(got, (1 - eps) * by_hand + eps / 3, rtol=1e-12)
    # With a negligible floor it is Bayes' rule itself.
    np.testing.assert_allclose(update_belief(prior, likelihood, floor=1e-12), by_hand, rtol=1e-9)


def test_update_belief_ignores_the_scale_of_the_likelihood():
    prior = [0.1, 0.6, 0.3]
    a = update_belief(prior, [0.2, 0.4, 0.8])
    b = update_belief(prior, [2.0, 4.0, 8.0])
    np.testing.assert_allclose(a, b, rtol=1e-12)


@pytest.mark.parametrize("likelihood", [[0.0, 0.0, 0.0, 0.0], [1e-320, 0.0, 1e-320, 0.0]])
def test_floor_an_action_impossible_under_every_strategy_keeps_a_proper_belief(likelihood):
    prior = np.array([0.7, 0.1, 0.1, 0.1])
    got = update_belief(prior, likelihood, floor=0.01)
    assert np.all(np.isfinite(got)) and np.all(got > 0)
    assert got.sum() == pytest.approx(1.0, abs=1e-12)
    if not any(likelihood):
        np.testing.assert_allclose(got, 0.99 * prior + 0.01 / 4)


def test_floor_no_strategy_ever_drops_below_eps_over_k_and_can_come_back():
    eps, b = 0.01, uniform_belief(4)
    for _ in range(500):
        b = update_belief(b, [1.0, 1e-12, 1e-12, 1e-12], floor=eps)
    assert b.min() >= eps / 4 * (1 - 1e-9)
    assert np.argmax(b) == 0
    steps = 0
    while np.argmax(b) != 3:
        b = update_belief(b, [0.05, 0.05, 0.05, 1.0], floor=eps)
        steps += 1
    assert steps <= 5  # a bounded number of steps: the floor kept strategy 3 alive


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"belief": [0.5, 0.6], "likelihood": [1, 1]}, "belief"),
        ({"belief": [0.5, 0.5], "likelihood": [1, 1, 1]}, "likelihood"),
        ({"belief": [0.5, 0.5], "likelihood": [1, -1]}, "likelihood"),
        ({"belief": [0.5, 0.5], "likelihood": [1, math.nan]}, "likelihood"),
        ({"belief": [0.5, 0.5], "likelihood": [1, 1], "floor": 0.0}, "floor"),
        ({"belief": [0.5, 0.5], "likelihood": [1, 1], "floor": 1.0}, "floor"),
    ],
)
def test_update_belief_rejects_bad_input_by_name(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}: got .*; expected"):
        update_belief(**kwargs)


def test_boltzmann_probabilities_by_hand_and_at_extremes():
    p = boltzmann_probabilities([-1.0, -2.0, -2.0], beta=1.0)
    e = math.exp(-1.0)
    np.testing.assert_allclose(p, [1 / (1 + 2 * e), e / (1 + 2 * e), e / (1 + 2 * e)])
    huge = boltzmann_probabilities([-1.0, -2.0, -1.0], beta=1e6)
    np.testing.assert_allclose(huge, [0.5, 0.0, 0.5])
    with_impossible = boltzmann_probabilities([0.0, -np.inf], beta=2.0)
    np.testing.assert_allclose(with_impossible, [1.0, 0.0])
    np.testing.assert_allclose(
        boltzmann_probabilities([[-np.inf, -np.inf]], beta=1.0), [[0.0, 0.0]]
    )


@pytest.mark.parametrize("beta", [0, -1.0, math.nan, math.inf, "2", True, None])
def test_beta_must_be_a_positive_number(beta):
    with pytest.raises(ValueError, match=r"^beta: got .*; expected .*> 0"):
        check_beta(beta)
    with pytest.raises(ValueError, match=r"^beta: got"):
        boltzmann_probabilities([0.0, 1.0], beta)


def test_steps_until_identified():
    beliefs = np.array([[0.25, 0.25, 0.5], [0.4, 0.4, 0.2], [0.1, 0.8, 0.1], [0.1, 0.8, 0.1]])
    assert steps_until_identified(beliefs, 1) == 2
    assert steps_until_identified(beliefs, 2) is None  # wrong at the end
    assert steps_until_identified(beliefs[:2], 0) is None  # a tie is not an identification
    assert steps_until_identified(beliefs[2:], 1) == 0
    with pytest.raises(ValueError, match="^truth: got 3"):
        steps_until_identified(beliefs, 3)


def test_advance_landmark_moves_past_done_landmarks_only_in_order():
    assert advance_landmark(-1, 5, lambda i: i in (0, 1, 3)) == 1
    assert advance_landmark(2, 5, lambda i: True) == 4
    assert advance_landmark(4, 5, lambda i: True) == 4


def _episode(partner, explained, played, success, steps, identified_at):
    return PartnerEpisode(
        partner=partner, explained=explained, played=played, realised=played if success else None,
        success=success, steps=steps, states=np.zeros((steps + 1, 6)), actions=np.zeros((steps, 2)),
        beliefs=np.full((steps + 1, 2), 0.5), followed=np.zeros(steps, dtype=int),
        identified_at=identified_at, seed=0,
    )  # fmt: skip


def test_summarize_episodes():
    episodes = [
        _episode("follower", 0, 0, True, 30, 4),
        _episode("follower", 0, 0, True, 40, 12),
        _episode("follower", 0, 1, False, 150, None),
        _episode("random", 0, 1, True, 35, 6),
    ]
    table = summarize_episodes(episodes, within=10)
    follower = table[table["partner"] == "follower"].iloc[0]
    assert follower["n"] == 3
    assert follower["success_rate"] == pytest.approx(2 / 3)
    assert follower["steps_mean"] == pytest.approx(35.0)
    assert follower["identified_within"] == pytest.approx(1 / 3)
    assert follower["adherence"] == pytest.approx(2 / 3)
    random_row = table[table["partner"] == "random"].iloc[0]
    assert random_row["adherence"] == 0.0 and random_row["success_rate"] == 1.0
    assert isinstance(
        summarize_episodes(pd.DataFrame([e.to_record() for e in episodes])), pd.DataFrame
    )
    with pytest.raises(ValueError, match="^episodes: got no episodes"):
        summarize_episodes([])


def _sweep() -> list[PartnerEpisode]:
    return [
        _episode("follower", 0, 0, True, 30, 4),
        _episode("follower", 0, 0, True, 40, 12),
        _episode("follower", 1, 1, True, 20, 2),
        _episode("follower", 1, 0, False, 150, None),
        _episode("random", 0, 1, True, 36, 6),
        _episode("random", 1, 1, True, 24, None),
    ]


def test_summarize_episodes_names_the_strategies():
    table = summarize_episodes(_sweep(), names={0: "first", 1: "second"})
    assert list(table.columns[:3]) == ["explained", "strategy", "partner"]
    assert table["strategy"].tolist() == ["first", "first", "second", "second"]
    assert "strategy" not in summarize_episodes(_sweep()).columns


def test_success_rate_table_by_hand():
    table = success_rate_table(_sweep(), {1: "second", 0: "first"}, partners=["random", "follower"])
    assert table.index.tolist() == ["second", "first"] and table.index.name == "strategy"
    assert table.columns.tolist() == ["random", "follower"]
    # Strategy 1: the follower won 1 of 2 games, the random partner 1 of 1.
    assert table.loc["second", "follower"] == 0.5 and table.loc["second", "random"] == 1.0
    assert table.loc["first", "follower"] == 1.0 and table.loc["first", "random"] == 1.0
    assert success_rate_table(_sweep(), {0: "first"}).columns.tolist() == ["follower", "random"]


def test_partner_metrics_by_hand():
    m = partner_metrics(_sweep(), {0: "first", 1: "second"}, ["follower", "random"], within=5)
    assert m["n_games"] == 6
    assert m["success_rate"] == pytest.approx(5 / 6)
    assert m["success_rate_by_strategy_partner"] == {
        "first": {"follower": 1.0, "random": 1.0},
        "second": {"follower": 0.5, "random": 1.0},
    }
    # Successful games took 30, 40, 20, 36 and 24 steps; the longest game of all took 150.
    assert m["steps_mean"] == pytest.approx(30.0) and m["steps_max"] == 150
    assert m["steps_mean_by_partner"] == {"follower": 30.0, "random": 30.0}
    assert m["identify_within"] == 5
    # Followers were identified at 4, 12, 2 and never: 2 of 4 by step 5; the 90 % quantile of
    # (2, 4, 12) is 4 + 0.8 * (12 - 4) = 10.4.
    assert m["follower_identified_within"] == 0.5
    assert m["follower_identified_q90"] == pytest.approx(10.4)
    assert m["identified_median_by_partner"] == {"follower": 4.0, "random": 6.0}
    assert m["identified_rate_by_partner"] == {"follower": 0.75, "random": 0.5}
    # Adherence: realised == explained; the follower's lost game realised nothing, the random
    # partner played 1 when told 0.
    assert m["adherence_by_partner"] == {"follower": 0.75, "random": 0.5}
    # Another reference partner names its own keys.
    assert "random_identified_within" in partner_metrics(
        _sweep(), {0: "a", 1: "b"}, reference="random"
    )


def test_update_belief_does_not_depend_on_the_order_of_the_strategies():
    rng = np.random.default_rng(0)
    for _ in range(200):
        prior = rng.dirichlet(np.ones(5))
        likelihood = rng.random(5) * 10.0 ** rng.integers(-8, 2, size=5)
        order = rng.permutation(5)
        a = update_belief(prior, likelihood)[order]
        b = update_belief(prior[order], likelihood[order])
        np.testing.assert_array_equal(a, b)


def _ablation_records() -> pd.DataFrame:
    return pd.DataFrame({
        "robot": ["a", "a", "a", "b", "b", "c"],
        "partner": ["p", "p", "q", "p", "p", "p"],
        "success": [True, True, False, False, True, False],
        "steps": [30, 40, 150, 150, 90, 150],
        "identified_at": [3, 12, None, None, 0, None],
        "has_belief": [True, True, True, True, True, False],
    })  # fmt: skip


def test_ablation_summary_by_hand():
    rows = ablation_summary(_ablation_records(), within=10)
    assert [(r["robot"], r["partner"]) for r in rows] == [
        ("a", "p"),
        ("a", "q"),
        ("b", "p"),
        ("c", "p"),
    ]
    a_p, a_q, b_p, c_p = rows
    # Robot a with p: both won, 35 steps on average, identified at 3 (within 10) and 12 (not).
    assert a_p == {"robot": "a", "partner": "p", "n_games": 2, "success_rate": 1.0,
                   "success_rate_ci": [1.0, 1.0], "mean_steps": 35.0,
                   "mean_steps_ci": a_p["mean_steps_ci"], "identified_within_10": 0.5}  # fmt: skip
    assert 30.0 <= a_p["mean_steps_ci"][0] <= 35.0 <= a_p["mean_steps_ci"][1] <= 40.0
    assert a_q["success_rate_ci"] == [0.0, 0.0] and a_q["mean_steps_ci"] is None
    assert a_q["success_rate"] == 0.0 and a_q["mean_steps"] is None
    assert b_p["mean_steps"] == 90.0 and b_p["identified_within_10"] == 0.5
    assert c_p["identified_within_10"] is None  # no belief, no identification
    assert "identified_within_5" in ablation_summary(_ablation_records(), within=5)[0]


def test_bootstrap_intervals_agree_with_scipy():
    rng = np.random.default_rng(5)
    success = rng.random(200) < 0.7
    steps = np.where(success, rng.integers(25, 80, 200), 150)
    rate, mean = bootstrap_game_intervals(success, steps, n_boot=20_000, seed=1)

    def mean_of_wins(ok, length):
        return length[ok.astype(bool)].mean()

    ref_rate = stats.bootstrap(
        (success.astype(float),), np.mean, n_resamples=20_000, method="percentile",
        confidence_level=0.95, random_state=np.random.default_rng(2),
    ).confidence_interval  # fmt: skip
    ref_mean = stats.bootstrap(
        (success, steps), mean_of_wins, paired=True, vectorized=False, n_resamples=4_000,
        method="percentile", confidence_level=0.95, random_state=np.random.default_rng(3),
    ).confidence_interval  # fmt: skip
    # Two Monte Carlo estimates of the same interval: they agree to a few resampling errors.
    np.testing.assert_allclose(rate, [ref_rate.low, ref_rate.high], atol=0.01)
    np.testing.assert_allclose(mean, [ref_mean.low, ref_mean.high], atol=0.6)
    # Seeded: the same seed gives the same interval, another seed a slightly different one.
    assert bootstrap_game_intervals(success, steps, n_boot=500, seed=7) == bootstrap_game_intervals(
        success, steps, n_boot=500, seed=7
    )
    with pytest.raises(ValueError, match=r"^n_boot: got 10; expected"):
        bootstrap_game_intervals(success, steps, n_boot=10)
    with pytest.raises(ValueError, match=r"^level: got 95; expected"):
        bootstrap_game_intervals(success, steps, level=95)
    with pytest.raises(ValueError, match=r"^success: got arrays of shapes"):
        bootstrap_game_intervals(success, steps[:5])


def test_ablation_contrasts_find_a_difference_only_where_there_is_one():
    rng = np.random.default_rng(0)
    n = 200
    frame = pd.DataFrame({
        "robot": ["base"] * n + ["slow"] * n + ["same"] * n,
        "partner": ["p"] * (3 * n),
        "success": np.r_[np.ones(n), np.ones(n), np.ones(n)].astype(bool),
        "steps": np.r_[rng.normal(36, 8, n), rng.normal(45, 8, n), rng.normal(36, 8, n)],
    })  # fmt: skip
    rows = {r["robot"]: r for r in ablation_contrasts(frame, "base", n_boot=2000, seed=0)}
    assert set(rows) == {"slow", "same"}
    slow, same = rows["slow"], rows["same"]
    assert slow["steps_clear"] and slow["steps_diff_ci"][0] > 5 and 0.1 < slow["steps_saved_share"]
    assert not same["steps_clear"] and same["steps_diff_ci"][0] < 0 < same["steps_diff_ci"][1]
    assert not slow["success_clear"] and slow["success_diff_ci"] == [0.0, 0.0]
    text = contrast_sentences(list(rows.values()), "base")
    assert text[0].startswith("`base` against `slow`:") and "fewer steps with p" in text[0]
    assert "steps cannot be told apart with p" in text[1]
    with pytest.raises(ValueError, match=r"^baseline: got 'none'; expected one of"):
        ablation_contrasts(frame, "none")


def test_adaptation_summary_by_hand():
    records = pd.DataFrame({
        "success": [True, True, False, True],
        "steps": [30, 50, 150, 40],
        "person_identified_at": [2, 14, None, 8],
    })  # fmt: skip
    summary = adaptation_summary(records, within=10)
    assert summary == {
        "n_games": 4, "success_rate": 0.75, "mean_steps": 40.0,
        "person_identified_rate": 0.75, "person_identified_within_10": 0.5,
    }  # fmt: skip


@pytest.mark.notebook
@pytest.mark.slow  # a smoke run outside DEFAULT_SMOKE_RUNS (tests/conftest.py)
def test_robot_partner_notebook_records_its_results(smoke):
    metrics = smoke.metrics("robot_partner")
    k, partners = metrics["k"], metrics["partner_types"]
    assert metrics["n_games"] == metrics["n_games_per_cell"] * len(partners)
    assert set(metrics["cluster_names"]) == {str(i) for i in range(k)}
    for by_partner in metrics["success_rate_by_strategy_partner"].values():
        assert set(by_partner) == set(partners)
    assert metrics["steps_max"] <= metrics["max_steps"]
    # The ablation: every robot with every kind of person, the landmark robot ahead.
    ablation = metrics["ablation"]
    robots = ("landmarks", "wrong_landmarks", "shuffled_landmarks", "eq3_first_landmark",
              "reactive")  # fmt: skip
    assert metrics["ablation_robots"] == list(robots)
    assert {(r["robot"], r["partner"]) for r in ablation} == {
        (robot, p) for robot in robots for p in partners
    }
    for row in ablation:
        assert set(row) == {"robot", "partner", "n_games", "success_rate", "success_rate_ci",
                            "mean_steps", "mean_steps_ci", "identified_within_10"}  # fmt: skip
        assert row["n_games"] == metrics["n_games_per_cell"]
        assert (row["identified_within_10"] is None) == (row["robot"] == "reactive")
        lo, hi = row["success_rate_ci"]
        assert lo <= row["success_rate"] <= hi
        assert (row["mean_steps_ci"] is None) == (row["mean_steps"] is None)
    success = {(r["robot"], r["partner"]): r["success_rate"] for r in ablation}
    for p in partners:
        assert success["landmarks", p] > success["wrong_landmarks", p]
        assert success["reactive", p] > 0.5  # the competitor can win
    assert {(r["robot"], r["partner"]) for r in metrics["ablation_contrasts"]} == {
        (robot, p) for robot in robots[1:] for p in partners
    }
    assert set(metrics["part3"]) >= {"success_rate", "mean_steps"}
    assert metrics["part3"]["n_games"] > 0
    assert set(metrics["socialnav_adherence_by_partner"]) == {"follower", "random", "switcher"}
    for name in (
        "success_steps_identification",
        "ablation",
        "belief_over_time",
        "frames",
        "socialnav_games",
    ):
        assert (smoke.output_dir / "figures" / f"robot_partner__{name}.png").is_file()
