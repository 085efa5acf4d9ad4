"""Simulators against analytic solutions and against each other."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm

from ocp_envs.core.model import Parameter, PlantModel, Variable
from ocp_envs.core.simulator import ExactSimulator, RK4Simulator, default_simulator
from ocp_envs.plants.batch_reactor import batch_reactor_model

E = ca.DM(0, 1)


def _decay_model(with_flow: bool) -> PlantModel:
    """x' = -k x + u: linear, with closed form x(t+tau) = u/k + (x - u/k) e^{-k tau}."""
    return PlantModel(
        name="decay",
        description="first-order decay",
        states=(Variable("x", "m"),),
        controls=(Variable("u", "m/s", lower=-1, upper=1),),
        parameters=(Parameter("k", 2.0, "1/s", lower=0.0, lower_strict=True),),
        rhs=lambda x, u, w, p: {"x": -p.k * x.x + u.u},
        flow=(lambda x, u, w, p, tau: {"x": u.u / p.k + (x.x - u.u / p.k) * ca.exp(-p.k * tau)})
        if with_flow
        else None,
    )


def test_exact_and_rk4_agree_on_the_batch_reactor():
    m = batch_reactor_model()
    exact = ExactSimulator(m, 0.05).function()
    rk4 = RK4Simulator(m, 0.05, substeps=200).function()  # a*h <= 0.011
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, u, p = rng.uniform(0, 1, 2), rng.uniform(0, 5, 1), rng.uniform(0.5, 1.5, 2)
        xe = np.array(exact(x, u, E, E, p, E, E)[0]).ravel()
        xr = np.array(rk4(x, u, E, E, p, E, E)[0]).ravel()
        np.testing.assert_allclose(xr, xe, rtol=0, atol=1e-11)  # RK4 error O(h^4)


@pytest.mark.parametrize("sim", ["exact", "rk4"])
def test_linear_system_and_quadrature_against_analytic(sim):
    """State after dt and int_0^dt x^2 dt against the analytic values."""
    m = _decay_model(with_flow=True)
    dt = 0.3
    simulator = ExactSimulator(m, dt) if sim == "exact" else RK4Simulator(m, dt, substeps=100)
    L = ca.Function("L", [m.x, m.u, m.w, m.p, ca.SX(0, 1)], [m.x[0] ** 2])
    F = simulator.function(L)
    # exact: 8-point Gauss-Legendre error of the quadrature; RK4: O(h^4) with h = 0.003
    tol = 1e-13 if sim == "exact" else 1e-9
    for x0, u, k in [(1.0, 0.0, 2.0), (-0.4, 0.7, 0.5), (2.0, -1.0, 3.0)]:
        xn, q = (float(v) for v in F(x0, u, E, E, k, E, E))
        c = u / k
        e = math.exp(-k * dt)
        assert xn == pytest.approx(c + (x0 - c) * e, abs=tol)
        # int (c + a e^{-kt})^2 = c^2 dt + 2ca(1 - e)/k + a^2 (1 - e^2)/(2k), a = x0 - c
        a = x0 - c
        q_exact = c * c * dt + 2 * c * a * (1 - e) / k + a * a * (1 - e * e) / (2 * k)
        assert q == pytest.approx(q_exact, abs=tol)


def test_rk4_matrix_exponential_two_states():
    """A damped oscillator: RK4 with 50 substeps matches expm to 1e-10."""
    m = PlantModel(
        "osc",
        "",
        (Variable("q", "m"), Variable("v", "m/s")),
        (Variable("F", "N"),),
        (Parameter("w0", 3.0, "rad/s"), Parameter("zeta", 0.1, "1")),
        rhs=lambda x, u, w, p: {"q": x.v, "v": -(p.w0**2) * x.q - 2 * p.zeta * p.w0 * x.v + u.F},
    )
    dt = 0.2
    F = RK4Simulator(m, dt, substeps=50).function()
    A = np.array([[0, 1], [-9.0, -0.6]])
    B = np.array([[0.0], [1.0]])
    Md = expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    x0, u = np.array([0.3, -1.0]), 0.8
    xn = np.array(F(x0, u, E, E, [3.0, 0.1], E, E)[0]).ravel()
    np.testing.assert_allclose(xn, Md[:2, :2] @ x0 + Md[:2, 2] * u, atol=1e-10)


def test_first_order_hold_of_disturbances():
    """x' = w with w ramping linearly from w0 to w1: x(dt) = x0 + dt (w0 + w1) / 2 exactly."""
    m = PlantModel(
        "ramp",
        "",
        (Variable("x", "m"),),
        (Variable("u", "1"),),
        (),
        rhs=lambda x, u, w, p: {"x": w.d},
        disturbances=(Variable("d", "m/s"),),
    )
    F = RK4Simulator(m, 0.5, substeps=1).function()
    xn = float(F(1.0, 0.0, 2.0, 4.0, E, E, E)[0])
    assert xn == pytest.approx(1.0 + 0.5 * 3.0, abs=1e-15)


def test_default_simulator_choice_and_argument_checks():
    assert isinstance(default_simulator(batch_reactor_model(), 0.1), ExactSimulator)
    assert isinstance(default_simulator(_decay_model(False), 0.1), RK4Simulator)
    with pytest.raises(ValueError, match="no closed-form flow"):
        ExactSimulator(_decay_model(False), 0.1)
    with pytest.raises(ValueError, match="dt = -1"):
        RK4Simulator(batch_reactor_model(), -1)
    with pytest.raises(ValueError, match="substeps = 0"):
        RK4Simulator(batch_reactor_model(), 0.1, substeps=0)
