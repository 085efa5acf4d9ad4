"""NMPC on BatchReactor-v0: optimality, warm starts, output feedback, fallback."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest

from baselines.certified import solve_reference
from baselines.ekf import ExtendedKalmanFilter
from baselines.nmpc import NMPC
from baselines.replay import replay
from leaderboards.evaluate import EVAL_SEEDS, run_episode
from ocp_envs.core.task import Constraint, Problem

ID = "ocp_envs/BatchReactor-v0"
J20 = 0.5732976


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"solver": "fatrop"},
        {"solver": "sqp-qrqp", "rti": True},
        {"transcription": "collocation", "transcription_options": {"elements": 4}},
        {"transcription": "cmsc", "transcription_options": {"elements": 4}},
    ],
)
def test_shrinking_horizon_reaches_the_n_interval_optimum(kwargs):
    env = gym.make(ID)
    ctrl = NMPC(env.unwrapped.problem, **kwargs)
    ep = run_episode(env, ctrl, seed=0)
    assert ep.objective == pytest.approx(J20, abs=1e-6)
    assert ctrl.fallbacks == 0 and ep.max_violation == 0.0
    assert len(ctrl.solve_times) == 20


def test_receding_horizon_warm_start_shifts_the_plan():
    env = gym.make(ID, n_steps=40)
    ctrl = NMPC(env.unwrapped.problem, horizon=10)
    ctrl.prepare()
    obs, _ = env.reset(seed=0)
    ctrl.reset()
    ctrl.predict(obs)
    first = ctrl.last_solution
    obs, *_ = env.step(first.u[0])
    ctrl.predict(obs)
    second = ctrl.last_solution
    assert second.success
    # warm-started from the shifted plan: far fewer iterations than the cold first solve
    assert second.iterations < first.iterations
    # a horizon-10 plan with a terminal objective differs from the full-horizon optimum
    ep = run_episode(env, ctrl, seed=0)
    assert 0.3 < ep.objective < solve_reference(ID, n_steps=40).replayed


def test_output_feedback_with_ekf_beats_open_loop_on_perturbed_plants():
    """NMPC with EKF state and parameter estimates from noisy measurements, on the perturbed
    plants of the evaluation seeds, against the nominal optimum replayed open-loop."""
    env = gym.make(ID, parameter_perturbation=0.3, measurement_noise=0.01)
    pr = env.unwrapped.problem
    u_nominal = np.array(solve_reference(ID).controls)
    ekf = ExtendedKalmanFilter(pr, Q=1e-5, R=0.01, P0=1e-4, augment=("p1", "p2"), augment_std=1e-3)
    ctrl = NMPC(pr, estimator=ekf, use_estimated_parameters=True)
    open_loop, closed_loop = [], []
    for seed in EVAL_SEEDS:
        open_loop.append(replay(env, u_nominal, seed=seed))
        closed_loop.append(run_episode(env, ctrl, seed).objective)
        assert ctrl.fallbacks == 0
    open_loop, closed_loop = np.array(open_loop), np.array(closed_loop)
    print(
        f"perturbed plants: open-loop nominal optimum mean J = {open_loop.mean():.6f}, "
        f"NMPC + EKF mean J = {closed_loop.mean():.6f}"
    )
    assert closed_loop.mean() > open_loop.mean()
    assert np.sum(closed_loop > open_loop) >= 6


def test_failed_solve_falls_back_to_the_previous_plan():
    """A yield target reachable from x0 but not from a corrupted measurement: the solve from it
    is infeasible, and the controller applies the next control of its previous plan."""
    env = gym.make(ID)
    pr = env.unwrapped.problem
    task = replace(
        pr.task,
        terminal_constraints=(
            Constraint("yield", lambda x, p: 0.55 - x.x2, "1", "x2(tf) >= 0.55"),
        ),
    )
    ctrl = NMPC(Problem(pr.model, task, pr.parameters))
    obs, _ = env.reset(seed=0)
    u0, _ = ctrl.predict(obs)
    plan = ctrl.last_solution
    assert plan.success
    obs, *_ = env.step(u0)
    bad_obs = obs.copy()
    bad_obs[0] = 0.05  # almost no A left: x2(tf) >= 0.55 cannot be reached
    u1, _ = ctrl.predict(bad_obs)
    assert ctrl.fallbacks == 1
    assert not ctrl.last_solution.success and ctrl.last_solution.message
    np.testing.assert_array_equal(u1, plan.u[1])


def test_bad_arguments():
    pr = gym.make(ID).unwrapped.problem
    with pytest.raises(ValueError, match="transcription = 'pseudospectral' is not supported"):
        NMPC(pr, transcription="pseudospectral")
    with pytest.raises(ValueError, match="rti=True needs an SQP solver"):
        NMPC(pr, rti=True)
    with pytest.raises(ValueError, match="horizon = 0 is outside"):
        NMPC(pr, horizon=0)
    ctrl = NMPC(pr)
    env = gym.make(ID, n_steps=20)
    run_episode(env, ctrl, seed=0)
    with pytest.raises(RuntimeError, match="reset"):
        ctrl.predict(np.array([0.1, 0.5, 1.0]))


def test_the_tolerance_reaches_the_solver():
    """``NMPC(tol=...)`` is the tolerance its NLPs are solved to: a loose one stops Ipopt in
    fewer iterations, at an objective within that tolerance of the tight one."""
    pr = gym.make(ID).unwrapped.problem
    sols = {}
    for tol in (1e-10, 1e-3):
        ctrl = NMPC(pr, tol=tol)
        tr = ctrl.transcription(pr.task.n_steps)
        assert tr.tol == tol
        sols[tol] = tr.solve(pr.x0)
    tight, loose = sols[1e-10], sols[1e-3]
    assert loose.iterations < tight.iterations
    assert loose.objective == pytest.approx(tight.objective, abs=1e-3)
