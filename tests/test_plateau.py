"""Training to the plateau (baselines/rl/plateau.py): the flat-curve criterion on analytic
curves, and a real PPO run on the batch reactor that stops at its plateau, with the stopping
evaluation reproduced by the saved policy through the leaderboard's own episode runner."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from baselines.rl.plateau import MIN_WINDOW, Plateau, plateau_verdict

ID = "ocp_envs/BatchReactor-v0"


def test_a_straight_line_moves_by_its_slope_times_the_last_quarter():
    steps = np.arange(1, 41) * 1000.0
    for slope in (0.0, 1e-4, 5e-4):  # points per env step
        flat, move = plateau_verdict(steps, 50 + slope * steps, cap=40_000, tolerance=2.0)
        assert move == pytest.approx(slope * 0.25 * 40_000, abs=1e-9)
        assert flat == (move < 2.0)


def test_scatter_around_a_flat_trend_is_flat_and_a_small_steady_rise_is_not():
    rng = np.random.default_rng(0)
    steps = np.arange(1, 81) * 500.0
    noisy = 90 + rng.normal(0, 1.0, steps.size)  # scatter of 1 point (std), no trend
    flat, move = plateau_verdict(steps, noisy, 40_000, 2.0)
    assert flat and move < 2.0
    rising = 90 + 4.0 / (0.25 * steps[-1]) * steps  # 4 points over the last quarter
    assert plateau_verdict(steps, rising, 40_000, 2.0) == (False, pytest.approx(4.0))


def test_too_few_evaluations_or_too_early_is_never_flat():
    steps = [1000.0, 2000.0, 3000.0]
    flat, move = plateau_verdict(steps, [1.0, 1.0, 1.0], 10_000, 2.0)
    assert not flat and math.isnan(move)  # the last quarter holds fewer than MIN_WINDOW
    steps = np.linspace(1000, 4000, 4 * MIN_WINDOW)
    flat, move = plateau_verdict(steps, np.ones_like(steps), 100_000, 2.0, min_fraction=0.25)
    assert not flat and move == pytest.approx(0.0, abs=1e-9)  # flat, before 1/4 of the cap


def test_bad_criteria_are_refused_with_the_allowed_range():
    ok = lambda j, bad: 0.0  # noqa: E731
    with pytest.raises(ValueError, match=r"tolerance = 0 must be in \(0, 100\]"):
        Plateau(ok, tolerance=0)
    with pytest.raises(ValueError, match=r"episodes = 9 must be an integer in \[1, 5\]"):
        Plateau(ok, episodes=9)
    with pytest.raises(ValueError, match="score = 3 must be callable"):
        Plateau(3)
    with pytest.raises(ValueError, match="equal-length"):
        plateau_verdict([1, 2], [1], 10, 1)


def test_ppo_on_the_batch_reactor_stops_at_its_plateau_and_its_last_evaluation_reproduces(
    tmp_path,
):
    """The run stops before its cap; the stopping evaluation (deterministic policy on the
    criterion's seeds, scored as the leaderboard scores) is what the saved policy, loaded by
    ``RLPolicy`` and run by the leaderboard's ``run_episode``, scores on the same seeds."""
    import gymnasium as gym

    from baselines.certified import certified_reference
    from baselines.rl import RLPolicy, train
    from leaderboards.entries import plateau_criterion
    from leaderboards.evaluate import run_episode
    from leaderboards.sweep import random_floor

    j_star = certified_reference(ID).replayed
    anchors = {"j_star": j_star, "j_random": random_floor(ID, {}, (1000, 1001)), "scale": "linear"}
    plateau = plateau_criterion(anchors)
    cap = 40_000
    res = train(ID, "ppo", 0, timesteps=cap, out_dir=tmp_path, tensorboard=False, plateau=plateau)
    rec = res.plateau
    assert rec["verdict"] == "plateau" and res.env_steps < cap
    assert rec["stopped_at"] <= res.env_steps and rec["movement_points"] < rec["tolerance_points"]
    assert rec["j_star"] == j_star and rec["cap"] == cap
    assert json.loads((tmp_path / "config.json").read_text())["plateau"]["verdict"] == "plateau"
    steps, points, objective, bad = rec["curve"][-1]
    assert steps == rec["stopped_at"] and bad == 0
    assert 90.0 < points <= 100.0  # the reactor's PPO learns to within 10 % of the optimum

    env = gym.make(ID)
    policy = RLPolicy(tmp_path)
    js = [run_episode(env, policy, s).objective for s in plateau.seeds[: plateau.episodes]]
    assert np.mean(js) == pytest.approx(objective, rel=1e-12)
    assert np.mean([plateau.score(j, False) for j in js]) == pytest.approx(points, rel=1e-12)
