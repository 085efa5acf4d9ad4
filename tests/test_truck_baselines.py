"""The truck's controllers (baselines/truck/): skyhook beats the passive seat, the preview LQR
sees the road its wheels get, every action is inside the bounds, and each episode's optimum
(the suite's reference) is below every controller on the same episodes."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.replay import rollout
from baselines.truck import (
    Passive,
    PreviewLQR,
    Skyhook,
    build_passive,
    build_preview_lqr,
    build_preview_nmpc,
    build_skyhook,
    env_speed,
    episode_cost,
)
from leaderboards.suites import truck

RIDE = "ocp_envs/TruckRideComfort-v0"
SEEDS = (0, 1, 2)
FORMER = {"duration": 5.0, "substeps": 15}  # the former defaults (docs/models/truck.md's 5 s)
BUILDERS = (build_passive, build_skyhook, build_preview_lqr, build_preview_nmpc)


def test_skyhook_beats_the_passive_seat_on_several_default_roads():
    env = gym.make(RIDE, **FORMER)
    sky = build_skyhook(env)
    for seed in SEEDS:
        j_passive, v_passive = episode_cost(env, Passive(), seed)
        j_sky, v_sky = episode_cost(env, sky, seed)
        assert v_passive == 0.0 and v_sky == 0.0, seed
        assert 0.2 < j_passive < 1.0, seed  # docs/models/truck.md §Env: 0.39-0.72 in 5 s
        assert j_sky < 1e-3 * j_passive, (seed, j_sky, j_passive)


def test_the_preview_lqr_beats_skyhook_and_sees_the_road_of_both_wheels():
    env = gym.make(RIDE, duration=2.0)
    lqr = build_preview_lqr(env)
    assert env_speed(env) == 20.0 and lqr.delay == 250  # 5 m at 20 m/s, 1 ms steps
    for seed in SEEDS[:2]:
        j_sky, _ = episode_cost(env, build_skyhook(env), seed)
        j_lqr, v_lqr = episode_cost(env, lqr, seed)
        assert v_lqr == 0.0 and j_lqr < j_sky, (seed, j_lqr, j_sky)
    # the rear wheel's heights from the front preview's history are the env's own
    obs, _ = env.reset(seed=5)
    lqr.reset(5)
    grid = env.unwrapped.road_grid
    for k in range(400):
        d = lqr._road(obs)
        exact = 0.5 * (grid[k : k + lqr.preview, 2] + grid[k + 1 : k + lqr.preview + 1, 2])
        np.testing.assert_allclose(d[:, 2], exact, atol=1e-15)
        obs, *_ = env.step(np.zeros(1))


@pytest.mark.parametrize("split", [{}, truck.ROBUST])
def test_every_truck_controller_acts_inside_the_bounds(split):
    env = gym.make(RIDE, duration=0.3, road_class="D", **split)
    for build in BUILDERS:
        policy = build(env)
        obs, _ = env.reset(seed=7)
        policy.reset(7)
        forces, term = [], False
        while not term:
            a, _ = policy.predict(obs)
            assert env.action_space.contains(a), (policy.name, a)
            obs, _, term, _, info = env.step(a)
            assert not info["action_clipped"]
            forces.append(a[0])
        if not isinstance(policy, Passive):
            assert np.max(np.abs(forces)) > 0.0, policy.name


def test_the_per_episode_reference_is_below_every_controller():
    kw = {"duration": 0.2}  # the default 1 s costs ~40 s per seed
    seeds = [1000, 1001]
    refs, summary = truck.SUITE.references(RIDE, kw, seeds)
    assert summary["per_episode"]
    env = gym.make(RIDE, **kw)
    for seed in seeds:
        ref = refs[seed]
        assert ref.success, seed
        replay = rollout(env, ref.controls, seed)  # J* is the episode's own replay
        assert replay.objective == pytest.approx(ref.objective, rel=1e-12, abs=1e-300)
        assert replay.objective == pytest.approx(ref.solver_objective, rel=1e-6, abs=1e-15)
        for build in BUILDERS:
            j, v = episode_cost(env, build(env), seed)
            assert ref.objective < j and v == 0.0, (seed, build.__name__, ref.objective, j)
    assert refs[1000].objective != pytest.approx(refs[1001].objective, rel=1e-3)  # two roads
    # the preview NMPC comes within 1e-4 of the optimum, far closer than the preview LQR
    for seed in seeds:
        j_nmpc, _ = episode_cost(env, build_preview_nmpc(env), seed)
        j_lqr, _ = episode_cost(env, build_preview_lqr(env), seed)
        assert j_nmpc < refs[seed].objective * (1 + 1e-4) < j_lqr, (seed, j_nmpc, j_lqr)


def test_the_preview_nmpc_predicts_with_the_road_its_wheels_get():
    env = gym.make(RIDE, duration=0.6)
    nmpc = build_preview_nmpc(env)
    obs, _ = env.reset(seed=5)
    nmpc.reset(5)
    grid = env.unwrapped.road_grid
    for k in range(300):  # past the rear wheel's 250-step lag
        w = nmpc._road_grid(obs)
        n = nmpc.H + 1
        np.testing.assert_allclose(w[:, [0, 2]], grid[k : k + n][:, [0, 2]], atol=1e-15)
        np.testing.assert_allclose(
            w[:, 1], np.diff(grid[k : k + n + 1, 0]) / 1e-3, rtol=0, atol=1e-12
        )
        obs, *_ = env.step(np.zeros(1))


def test_bad_arguments_are_clear_errors():
    with pytest.raises(ValueError, match="tau"):
        Skyhook(1.3e4, tau=0.0)
    with pytest.raises(ValueError, match="TruckRideComfort"):
        build_skyhook(gym.make("ocp_envs/BatchReactor-v0"))
    with pytest.raises(ValueError, match="observation"):
        Skyhook(1.3e4).predict(np.zeros(3))
    env = gym.make(RIDE, duration=0.1)
    lqr = PreviewLQR(env, 20.0)
    with pytest.raises(ValueError, match="before reset"):
        lqr.predict(env.reset(seed=0)[0])
    with pytest.raises(ValueError, match="Wk"):
        build_preview_lqr(gym.make(RIDE, weighting=None))


def test_a_tiny_optimum_is_solved_again_with_the_objective_scaled_to_about_one():
    from baselines.certified import TINY_OBJECTIVE, _scale_for

    assert _scale_for(5.1e-9) == 1e8 and _scale_for(2.3e-9) == 1e9
    assert _scale_for(-3e-6) == 1e6  # |J| scaled to 3
    assert _scale_for(TINY_OBJECTIVE) is None and _scale_for(0.57) is None
    assert _scale_for(0.0) is None and _scale_for(float("nan")) is None
