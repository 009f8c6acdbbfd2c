"""Social navigation's robot partners: feedback-strategy rollouts without inference, the simulated
person, and adherence by the nearest strategy cluster (on small hand-made games, no solver)."""

from __future__ import annotations

import numpy as np
import pytest

from stratexplain.clustering import cluster_strategies
from stratexplain.data import TrajectoryDataset
from stratexplain.tasks.socialnav.dataset import game_latents
from stratexplain.tasks.socialnav.partner import (
    PARTNER_TYPES,
    assign_cluster,
    cluster_policies,
    play_navigation,
    rollout_latent,
    simulate_navigation,
    unicycle_step,
)

HORIZON = 40
START = np.array([-3.0, 0.0, 0.5, 0.0, -0.1, 3.0, 0.5, -np.pi / 2, 0.1, -3.0, 0.5, np.pi / 2])


def _game(turn: float, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Open-loop games: every agent steers with a constant turn rate ``turn`` (plus jitter)."""
    us = np.zeros((HORIZON, 6))
    us[:, 1::2] = turn + rng.normal(0, 0.01, size=(HORIZON, 3))
    xs = [START + rng.normal(0, 0.02, size=12)]
    for u in us:
        xs.append(unicycle_step(xs[-1], u))
    return {
        "xs": np.array(xs),
        "us": us,
        "P": np.zeros((HORIZON, 6, 12)),
        "alpha": np.zeros((HORIZON, 6)),
    }


def _dataset(latent: str) -> tuple[TrajectoryDataset, object]:
    rng = np.random.default_rng(0)
    turns = [-0.4] * 6 + [0.0] * 6 + [0.4] * 6
    solved = [_game(t, rng) for t in turns]
    extras = {key: np.stack([g[key] for g in solved]) for key in ("xs", "us", "P", "alpha")}
    xs = extras["xs"]
    if latent == "response":
        # Gains that steer each agent's heading back to the game's (a real feedback strategy).
        extras["P"][:, :, [1, 3, 5], [3, 7, 11]] = 2.0
    latents = game_latents(
        xs, latent, us=extras["us"], P=extras["P"], alpha=extras["alpha"], start=START
    )
    metadata = {"latent": latent, "response_start": START.tolist()} if latent == "response" else {}
    dataset = TrajectoryDataset(
        trajectories=list(xs), latents=latents, agents=("1", "2", "3"),
        state_columns=tuple(f"{a}.{f}" for a in "123" for f in ("px", "py", "v", "psi")),
        extras=extras, metadata=metadata,
    )  # fmt: skip
    return dataset, cluster_strategies(dataset, k=3, seed=0)


@pytest.fixture(scope="module")
def games():
    return _dataset("positions")


@pytest.fixture(scope="module")
def response_games():
    return _dataset("response")


def test_numpy_dynamics_match_the_task_s_jax_dynamics():
    from stratexplain.tasks.socialnav.game import unicycle_dynamics

    rng = np.random.default_rng(1)
    for _ in range(5):
        x, u = rng.normal(size=12), rng.normal(size=6)
        np.testing.assert_allclose(
            unicycle_step(x, u), np.asarray(unicycle_dynamics(x, u, 0, 0.1)), atol=1e-6
        )


def test_a_noiseless_follower_reproduces_the_representative_game(games):
    dataset, clusters = games
    policies = cluster_policies(dataset, clusters)
    assert [p.game for p in policies] == clusters.representatives.tolist()
    for c, policy in enumerate(policies):
        game = play_navigation(
            policies,
            c,
            "follower",
            control_noise=0.0,
            start_noise=0.0,
            dataset=dataset,
            clusters=clusters,
        )
        np.testing.assert_allclose(game.xs, policy.xs, atol=1e-9)
        assert game.assigned == c and game.adhered and game.played == c


def test_robots_roll_out_the_explained_strategy_whatever_the_person_plays(games):
    dataset, clusters = games
    policies = cluster_policies(dataset, clusters)
    game = play_navigation(
        policies,
        0,
        "random",
        seed=5,
        control_noise=0.0,
        start_noise=0.0,
        dataset=dataset,
        clusters=clusters,
    )
    robot_controls = game.us[:, 2:]
    np.testing.assert_allclose(
        robot_controls, policies[0].us[:, 2:], atol=1e-12
    )  # open loop: P = 0
    person = game.us[:, :2]
    np.testing.assert_allclose(person, policies[game.played].us[:, :2], atol=1e-12)


def test_adherence_is_the_nearest_cluster_of_the_person_s_path(games):
    dataset, clusters = games
    records, kept = simulate_navigation(
        dataset, clusters, n_games=8, seed=0, keep=True, control_noise=0.05
    )
    assert len(records) == 8 * 3 * len(PARTNER_TYPES)
    followers = records[records["partner"] == "follower"]
    assert followers["adhered"].all()
    randoms = records[records["partner"] == "random"]
    assert randoms["assignment_correct"].mean() >= 0.9  # the path shows the strategy played
    assert randoms["adhered"].mean() < 0.8
    switchers = records[records["partner"] == "switcher"]
    assert (switchers["played"] != switchers["explained"]).all()
    for game in kept:
        cluster, rms = assign_cluster(game.xs, dataset, clusters, agent=0)
        assert cluster == game.assigned == int(np.argmin(rms))


def test_with_the_response_latent_adherence_is_the_nearest_centre_of_that_latent(response_games):
    dataset, clusters = response_games
    assert sorted(clusters.sizes.tolist()) == [6, 6, 6]
    policies = cluster_policies(dataset, clusters)
    for c, policy in enumerate(policies):
        game = play_navigation(
            policies, c, "follower", control_noise=0.0, start_noise=0.0,
            dataset=dataset, clusters=clusters,
        )  # fmt: skip
        # The noiseless game is the representative itself, so its latent is the representative's.
        z = rollout_latent(game.xs, dataset, controls=game.us, gains=policy.P)
        np.testing.assert_allclose(z, dataset.latents[policy.game], atol=1e-4)
        assert game.assigned == c
    records, kept = simulate_navigation(
        dataset, clusters, n_games=6, seed=1, keep=True, control_noise=0.05
    )
    assert records[records["partner"] == "follower"]["adhered"].all()
    randoms = records[records["partner"] == "random"]
    assert randoms["assignment_correct"].mean() >= 0.9
    for game in kept[:5]:
        centers = clusters.centers.reshape(3, HORIZON + 1, 3, 2)[:, :, 0]
        z = rollout_latent(game.xs, dataset, controls=game.us, gains=policies[game.explained].P)
        mine = z.reshape(HORIZON + 1, 3, 2)[:, 0]
        rms = np.sqrt(((centers - mine) ** 2).sum(axis=2).mean(axis=1))
        np.testing.assert_allclose(game.distances, rms, rtol=1e-6)
    with pytest.raises(ValueError, match=r"^controls, gains: got None"):
        assign_cluster(kept[0].xs, dataset, clusters)


def test_a_raw_strategy_latent_cannot_place_a_rolled_out_trajectory(games):
    dataset, clusters = games
    raw = TrajectoryDataset(
        trajectories=dataset.trajectories, latents=dataset.latents, agents=dataset.agents,
        state_columns=dataset.state_columns, extras=dataset.extras,
        metadata={"latent": "strategy"},
    )  # fmt: skip
    with pytest.raises(ValueError, match=r"^dataset: got games with the latent 'strategy'"):
        assign_cluster(dataset.trajectories[0], raw, clusters)


def test_same_seed_same_game(games):
    dataset, clusters = games
    policies = cluster_policies(dataset, clusters)
    a = play_navigation(policies, 1, "random", seed=3, dataset=dataset, clusters=clusters)
    b = play_navigation(policies, 1, "random", seed=3, dataset=dataset, clusters=clusters)
    c = play_navigation(policies, 1, "random", seed=4, dataset=dataset, clusters=clusters)
    np.testing.assert_array_equal(a.xs, b.xs)
    assert a.to_record() == b.to_record()
    assert not np.array_equal(a.xs, c.xs)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"partner": "lazy"}, "partner"),
        ({"explained": 5}, "explained"),
        ({"human": 3}, "human"),
        ({"control_noise": -1.0}, "control_noise"),
        ({"dataset": None}, "dataset"),
    ],
)
def test_bad_input_names_the_parameter(games, kwargs, name):
    dataset, clusters = games
    policies = cluster_policies(dataset, clusters)
    call = {
        "explained": 0,
        "partner": "follower",
        "dataset": dataset,
        "clusters": clusters,
        **kwargs,
    }
    with pytest.raises(ValueError, match=rf"^{name}: got .+; expected .+"):
        play_navigation(policies, **call)
    with pytest.raises(ValueError, match=r"^n_games: got"):
        simulate_navigation(dataset, clusters, n_games=0)
