"""Learned entries across envs (leaderboards/aggregate.py): IQM, stratified bootstrap,
performance profiles, checked against their definitions (Agarwal et al., NeurIPS 2021) and
scipy, and the report's sections on real stored rows."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from leaderboards.aggregate import (
    aggregates,
    interval,
    iqm,
    performance_profile,
    run_matrices,
    stratified_bootstrap,
)


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm(np.array([[1.0], [2.0], [3.0], [4.0]])) == 2.5
    x = np.random.default_rng(1).normal(size=(8, 5))
    middle = np.sort(x.ravel())[10:30]  # 40 runs: drop 10 at each end
    assert iqm(x) == pytest.approx(middle.mean(), rel=1e-14)
    assert iqm(x) == pytest.approx(stats.trim_mean(x.ravel(), 0.25), rel=1e-14)


def test_the_stratified_bootstrap_resamples_runs_within_each_task():
    x = np.array([[0.0, 10.0, 20.0], [1.0, 11.0, 21.0], [2.0, 12.0, 22.0]])
    seen = stratified_bootstrap(x, lambda s: s.copy(), reps=200, seed=3)
    for j in range(3):  # every resampled value of column j is one of column j's runs
        assert set(np.unique(seen[:, :, j])) <= set(x[:, j])
    # with one run per task there is nothing to resample: the interval is the point
    one = np.array([[5.0, 7.0]])
    assert interval(stratified_bootstrap(one, iqm, reps=50)) == (iqm(one), iqm(one))
    # the same seed gives the same resamples
    a = stratified_bootstrap(x, iqm, reps=30, seed=9)
    np.testing.assert_array_equal(a, stratified_bootstrap(x, iqm, reps=30, seed=9))


def test_the_bootstrap_interval_of_the_mean_covers_as_the_normal_theory_says():
    """Many runs of one task: the percentile interval of the mean is close to the t-interval."""
    x = np.random.default_rng(4).normal(50.0, 10.0, size=(400, 1))
    lo, hi = interval(stratified_bootstrap(x, np.mean, reps=2000, seed=0))
    half = stats.t.ppf(0.975, 399) * x.std(ddof=1) / np.sqrt(400)
    assert lo == pytest.approx(x.mean() - half, abs=0.15 * half)
    assert hi == pytest.approx(x.mean() + half, abs=0.15 * half)


def test_the_performance_profile_is_the_tasks_mean_share_of_runs_above_tau():
    x = np.array([[10.0, 50.0], [30.0, 70.0], [90.0, 80.0]])
    prof, lo, hi = performance_profile(x, [0.0, 20.0, 60.0, 100.0], reps=100)
    # tau 20: task 0 has 2 of 3 runs above, task 1 3 of 3; tau 60: 1/3 and 2/3
    np.testing.assert_allclose(prof, [1.0, (2 / 3 + 1) / 2, (1 / 3 + 2 / 3) / 2, 0.0])
    assert np.all(lo <= prof + 1e-12) and np.all(prof <= hi + 1e-12)
    assert np.all(np.diff(prof) <= 0)


def test_each_env_weighs_the_same_the_first_seeds_of_each():
    per_seed = {
        ("env-a", "ppo"): {i: float(i) for i in range(10)},  # ten seeds
        ("env-b", "ppo"): {4: 40.0, 0: 0.0, 1: 10.0, 2: 20.0, 3: 30.0},  # five, unordered
        ("env-a", "sac"): {0: 1.0, 1: float("nan"), 2: 3.0},
    }
    mats = run_matrices(per_seed)
    envs, x = mats["ppo"]
    assert envs == ("env-a", "env-b")
    np.testing.assert_array_equal(x, [[0, 0], [1, 10], [2, 20], [3, 30], [4, 40]])
    assert mats["sac"][1].ravel().tolist() == [1.0, 3.0]  # the NaN seed dropped
    agg = {a.entry: a for a in aggregates(per_seed, reps=200)}
    assert agg["ppo"].iqm == pytest.approx(iqm(x)) and agg["ppo"].runs == 5
    assert agg["ppo"].iqm_ci[0] <= agg["ppo"].iqm <= agg["ppo"].iqm_ci[1]


def test_bad_matrices_are_refused():
    with pytest.raises(ValueError, match="runs x tasks matrix"):
        stratified_bootstrap(np.zeros(3), iqm)
    with pytest.raises(ValueError, match="must be finite"):
        stratified_bootstrap(np.array([[np.nan]]), iqm)
    with pytest.raises(ValueError, match="reps = 0 must be an integer >= 1"):
        stratified_bootstrap(np.ones((2, 2)), iqm, reps=0)


def test_one_run_per_env_is_reported_without_an_interval(monkeypatch):
    from leaderboards import sections

    one = {("env-a", "sac"): {0: 10.0}, ("env-b", "sac"): {0: 30.0}}
    two = {("env-a", "ppo"): {0: 10.0, 1: 20.0}, ("env-b", "ppo"): {0: 30.0, 1: 50.0}}
    monkeypatch.setattr(sections, "seed_scores", lambda episodes, jobs: {**one, **two})
    monkeypatch.setattr(sections, "profile_figure", lambda per_seed: None)
    lines, _ = sections.aggregate_section([], [])
    sac = next(line for line in lines if line.startswith("| `sac` |"))
    ppo = next(line for line in lines if line.startswith("| `ppo` |"))
    assert (
        "| 2 | 1 | 20.00 (no interval: 1 run per env) | 20.00 (no interval: 1 run per env) |" in sac
    )
    assert "[" in ppo and "no interval" not in ppo
