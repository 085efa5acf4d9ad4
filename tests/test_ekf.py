"""The extended Kalman filter (baselines/ekf.py): against a numpy Kalman filter, on the batch
reactor env (state and parameter estimation), and its input checks."""

from __future__ import annotations

import math

import casadi as ca
import gymnasium as gym
import numpy as np
import pytest
from scipy.linalg import expm

import ocp_envs  # noqa: F401
from baselines.ekf import ExtendedKalmanFilter
from ocp_envs.core.model import Parameter, PlantModel, Variable
from ocp_envs.core.simulator import ExactSimulator

OMEGA, ZETA, DT = 2.0, 0.15, 0.1


def _oscillator_flow(x, u, w, p, tau):
    """Closed form of q'' + 2 zeta omega q' + omega^2 q = u + w (underdamped, u, w constant)."""
    a = p.zeta * p.omega
    b = p.omega * ca.sqrt(1 - p.zeta**2)
    c, s, e = ca.cos(b * tau), ca.sin(b * tau), ca.exp(-a * tau)
    q_ss = (u.u + w.w) / p.omega**2
    dq, v = x.q - q_ss, x.v
    return {
        "q": q_ss + e * ((c + a / b * s) * dq + s / b * v),
        "v": e * (-(p.omega**2) / b * s * dq + (c - a / b * s) * v),
    }


def oscillator_model() -> PlantModel:
    """A linear damped oscillator with a disturbance force, measured in position only."""
    return PlantModel(
        name="oscillator",
        description="damped linear oscillator",
        states=(Variable("q", "m"), Variable("v", "m/s")),
        controls=(Variable("u", "m/s^2", lower=-1.0, upper=1.0),),
        disturbances=(Variable("w", "m/s^2"),),
        parameters=(
            Parameter("omega", OMEGA, "rad/s", lower=0.0, lower_strict=True),
            Parameter("zeta", ZETA, "1", lower=0.0, upper=0.99),
        ),
        rhs=lambda x, u, w, p: {
            "q": x.v,
            "v": -(p.omega**2) * x.q - 2 * p.zeta * p.omega * x.v + u.u + w.w,
        },
        outputs=(Variable("y_q", "m"),),
        output_map=lambda x, u, p: {"y_q": x.q},
        flow=_oscillator_flow,
    )


def test_linear_model_matches_a_numpy_kalman_filter():
    """On a linear plant the EKF is the Kalman filter: same estimates, covariances, innovations
    as a textbook KF in numpy with the exact discretisation from scipy's expm."""
    model = oscillator_model()
    Ac = np.array([[0.0, 1.0], [-(OMEGA**2), -2 * ZETA * OMEGA]])
    Bc = np.array([[0.0, 0.0], [1.0, 1.0]])  # columns: u, w
    M = expm(np.block([[Ac, Bc], [np.zeros((2, 4))]]) * DT)
    Ad, Bd = M[:2, :2], M[:2, 2:]
    C = np.array([[1.0, 0.0]])
    Q = np.array([[2e-4, 5e-5], [5e-5, 1e-3]])  # a full matrix: checks layout and symmetry
    R = np.array([[0.05**2]])
    x0, P0 = np.array([0.3, -0.2]), np.array([[0.5, 0.1], [0.1, 0.4]])
    ekf = ExtendedKalmanFilter(
        model, DT, Q=Q, R=[0.05], x0=x0, P0=P0, simulator=ExactSimulator(model, DT)
    )
    assert ekf.nw == 1 and ekf.ny == 1

    rng = np.random.default_rng(42)
    x_true, x, P = np.array([1.0, 0.0]), x0.copy(), P0.copy()
    max_dx = max_dP = max_di = 0.0
    for _ in range(50):
        u, w = rng.uniform(-1, 1, 1), rng.normal(0, 0.3, 1)
        x_true = Ad @ x_true + Bd @ np.concatenate([u, w]) + rng.normal(0, 0.02, 2)
        y = C @ x_true + rng.normal(0, 0.05, 1)
        # textbook KF (standard covariance update, not Joseph form)
        x = Ad @ x + Bd @ np.concatenate([u, w])
        P = Ad @ P @ Ad.T + Q
        S = C @ P @ C.T + R
        K = P @ C.T @ np.linalg.inv(S)
        innov = y - C @ x
        x = x + K @ innov
        P = (np.eye(2) - K @ C) @ P
        xe = ekf.step(u, y, w=w)
        max_dx = max(max_dx, np.max(np.abs(xe - x)))
        max_dP = max(max_dP, np.max(np.abs(ekf.P - P)))
        max_di = max(max_di, np.max(np.abs(ekf.innovation - innov)))
        np.testing.assert_allclose(ekf.innovation_covariance, S, rtol=1e-10)
        assert np.array_equal(ekf.P, ekf.P.T)
    assert max_dx < 1e-10 and max_dP < 1e-10 and max_di < 1e-10, (max_dx, max_dP, max_di)
    # the filter did something: it is far from the initial guess and near the true state
    assert np.linalg.norm(ekf.x - x_true) < 0.2 < np.linalg.norm(x0 - x_true)
    assert np.trace(ekf.P) < 0.1 * np.trace(P0)


def _reactor_run(env, ekf, controls, seed):
    """Run one episode; returns (true states, filter estimates, raw measurements)."""
    ny = env.unwrapped.problem.model.ny
    obs, _ = env.reset(seed=seed)
    ekf.reset()
    ekf.update(obs[:ny], controls[0])
    xs, xh, ys = [], [], []
    for u in controls:
        obs, *_ = env.step(u)
        xh.append(ekf.step(u, obs[:ny]))
        xs.append(env.unwrapped.state)
        ys.append(obs[:ny])
    return np.array(xs), np.array(xh), np.array(ys)


def test_batch_reactor_estimate_beats_the_raw_measurement():
    n = 50
    env = gym.make(
        "ocp_envs/BatchReactor-v0", measurement_noise=0.02, n_steps=n, initial_state_std=0.05
    )
    problem = env.unwrapped.problem
    # R from the task's noise level, P0 from its initial-state spread
    ekf = ExtendedKalmanFilter(problem, Q=1e-4)
    np.testing.assert_allclose(ekf.R, np.diag([0.02**2] * 2))
    np.testing.assert_allclose(ekf.P, np.diag([0.05**2] * 2))
    controls = [np.array([1.0 + 0.5 * math.sin(k / 5)]) for k in range(n)]
    xs, xh, ys = _reactor_run(env, ekf, controls, seed=3)
    rms_filter = float(np.sqrt(np.mean((xh - xs) ** 2)))
    rms_meas = float(np.sqrt(np.mean((ys - xs) ** 2)))
    # measured: filter 0.0020, measurements 0.0195 (ratio 0.10)
    assert 0.015 < rms_meas < 0.025
    assert rms_filter / rms_meas < 0.3, (rms_filter, rms_meas)


def test_parameter_augmentation_finds_p1():
    n = 100
    env = gym.make("ocp_envs/BatchReactor-v0", p1=1.3, measurement_noise=0.005, n_steps=n)
    problem = env.unwrapped.problem
    controls = [np.array([0.5 if (k // 10) % 2 else 2.5]) for k in range(n)]
    kwargs = dict(Q=1e-5, P0=1e-3, parameters={"p1": 1.0})
    ekf = ExtendedKalmanFilter(problem, augment=("p1",), augment_std0=0.3, **kwargs)
    assert ekf.parameters == {"p1": 1.0} and ekf.filter_state_names == ("x1", "x2", "p1")
    xs, xh, _ = _reactor_run(env, ekf, controls, seed=1)
    p1 = ekf.parameters["p1"]
    sigma = ekf.std[2]
    # measured: p1 = 1.3032 (error 0.25 %), sigma 0.0034; over seeds 0-7 the error stays < 0.4 %
    assert abs(p1 - 1.3) < 0.013, p1  # 1 %
    assert abs(p1 - 1.3) < 3 * sigma < 0.02, (p1, sigma)
    # the filter with p1 fixed at the wrong nominal value estimates the state worse
    fixed = ExtendedKalmanFilter(problem, **kwargs)
    _, xh_fixed, _ = _reactor_run(env, fixed, controls, seed=1)
    rms_aug = np.sqrt(np.mean((xh - xs) ** 2))
    rms_fixed = np.sqrt(np.mean((xh_fixed - xs) ** 2))
    # measured: 0.00056 against 0.034
    assert rms_aug < 0.1 * rms_fixed, (rms_aug, rms_fixed)


def test_step_is_predict_then_update_and_stays_symmetric():
    env = gym.make("ocp_envs/BatchReactor-v0", measurement_noise=0.01)
    problem = env.unwrapped.problem
    make = lambda: ExtendedKalmanFilter(  # noqa: E731
        problem, Q=[1e-3, 2e-3], augment=("p1", "p2"), augment_std=0.01, augment_std0=[0.2, 0.1]
    )
    a, b = make(), make()
    rng = np.random.default_rng(0)
    for _ in range(10):
        u, y = rng.uniform(0, 5, 1), rng.uniform(0.0, 1.0, 2)
        a.step(u, y)
        b.predict(u)
        b.update(y, u)
        np.testing.assert_allclose(a.z, b.z, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.P, b.P, rtol=1e-12, atol=1e-16)
        np.testing.assert_allclose(a.innovation, b.innovation, rtol=1e-12, atol=1e-14)
        assert np.array_equal(a.P, a.P.T)
        assert np.all(np.linalg.eigvalsh(a.P) > 0)
    # control outside the bounds: clipped like the env's action
    c = make()
    c.predict([9.0])
    d = make()
    d.predict([5.0])
    np.testing.assert_array_equal(c.z, d.z)
    a.reset()
    np.testing.assert_array_equal(a.z, [1.0, 0.0, 1.0, 0.5])
    np.testing.assert_allclose(a.P, np.diag([0.0, 0.0, 0.2**2, 0.1**2]))  # task: known x(0)
    assert np.isnan(a.innovation).all()
    # x0 and P0 over the states only keep the parameters' initial values and spread
    a.reset(x0=[0.9, 0.05], P0=[0.1, 0.1])
    np.testing.assert_array_equal(a.z, [0.9, 0.05, 1.0, 0.5])
    np.testing.assert_allclose(np.diag(a.P), [0.01, 0.01, 0.04, 0.01])
    P0 = np.diag([0.01, 0.02, 0.03, 0.04])
    P0[0, 2] = P0[2, 0] = 0.005
    a.reset(x0=[0.9, 0.05, 1.1, 0.4], P0=P0)
    np.testing.assert_array_equal(a.z, [0.9, 0.05, 1.1, 0.4])
    np.testing.assert_array_equal(a.P, P0)
    assert a.parameters == {"p1": 1.1, "p2": 0.4}


@pytest.fixture
def reactor_ekf():
    env = gym.make("ocp_envs/BatchReactor-v0", measurement_noise=0.02)
    return ExtendedKalmanFilter(env.unwrapped.problem, Q=1e-4, P0=0.05)


def test_bad_measurements_and_controls(reactor_ekf):
    ekf = reactor_ekf
    z = ekf.z
    with pytest.raises(ValueError, match=r"y = \[0\.5, nan\] must be finite \(x1, x2\)"):
        ekf.step(np.array([1.0]), np.array([0.5, np.nan]))
    with pytest.raises(ValueError, match=r"y = \[0\.5, nan\] must be finite"):
        ekf.update([0.5, float("nan")], [1.0])
    with pytest.raises(ValueError, match=r"u = \[inf\] must be finite \(u\)"):
        ekf.step(np.array([np.inf]), np.array([0.5, 0.1]))
    with pytest.raises(ValueError, match=r"has shape \(3,\), expected \(2,\).*pass obs\[:ny\]"):
        ekf.step([1.0], np.array([0.5, 0.1, 0.05]))  # a whole observation, time included
    with pytest.raises(ValueError, match=r"u = \[1\.0, 2\.0\] has shape \(2,\), expected \(1,\)"):
        ekf.predict([1.0, 2.0])
    with pytest.raises(ValueError, match=r"w = \[0\.1\]: model 'batch_reactor' has no dist"):
        ekf.predict([1.0], w=[0.1])
    np.testing.assert_array_equal(ekf.z, z)  # failed calls leave the estimate alone
    with pytest.raises(ValueError, match=r"x0 = \[1\.0\] must be 2 finite numbers \(x1, x2\)"):
        ekf.reset(x0=[1.0])


def test_bad_construction_arguments():
    problem = gym.make("ocp_envs/BatchReactor-v0").unwrapped.problem
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['p3'\].*\['p1', 'p2'\]"):
        ExtendedKalmanFilter(problem, Q=1e-4, R=0.01, augment=("p1", "p3"), augment_std0=0.1)
    with pytest.raises(ValueError, match=r"augment_std0 is needed for \['p1'\]"):
        ExtendedKalmanFilter(problem, Q=1e-4, R=0.01, augment=("p1",))
    with pytest.raises(ValueError, match=r"R is needed"):  # the task has no measurement noise
        ExtendedKalmanFilter(problem, Q=1e-4)
    with pytest.raises(ValueError, match=r"R: standard deviations must be > 0.*x2=0"):
        ExtendedKalmanFilter(problem, Q=1e-4, R=[0.01, 0.0])
    with pytest.raises(ValueError, match=r"R = .* must be positive definite; .* -0\.01"):
        ExtendedKalmanFilter(problem, Q=1e-4, R=[[0.01, 0.02], [0.02, 0.01]])
    with pytest.raises(ValueError, match=r"Q = .* must be symmetric"):
        ExtendedKalmanFilter(problem, Q=[[1e-4, 1e-5], [0.0, 1e-4]], R=0.01)
    with pytest.raises(ValueError, match=r"Q: standard deviations must be >= 0.*x1=-0\.1"):
        ExtendedKalmanFilter(problem, Q=[-0.1, 0.1], R=0.01)
    with pytest.raises(ValueError, match=r"Q has shape \(3, 3\), expected \(2, 2\)"):
        ExtendedKalmanFilter(problem, Q=np.eye(3), R=0.01)
    with pytest.raises(ValueError, match=r"parameter 'p1' = -1.0 is outside"):
        ExtendedKalmanFilter(problem, Q=1e-4, R=0.01, parameters={"p1": -1.0})
    model = oscillator_model()
    with pytest.raises(ValueError, match=r"x0 is needed"):
        ExtendedKalmanFilter(model, DT, Q=1e-4, R=0.01, P0=0.1)
    with pytest.raises(ValueError, match=r"needs dt"):
        ExtendedKalmanFilter(model, Q=1e-4, R=0.01, x0=[0, 0], P0=0.1)
    ekf = ExtendedKalmanFilter(model, DT, Q=1e-4, R=0.01, x0=[0, 0], P0=0.1)
    with pytest.raises(ValueError, match=r"w is needed: model 'oscillator' has disturbances"):
        ekf.step([0.0], [0.1])
