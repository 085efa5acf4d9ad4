"""The plant-model core: parameters, variables, symbolic functions."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from ocp_envs.core.model import Parameter, PlantModel, Symbols, Variable
from ocp_envs.plants.batch_reactor import batch_reactor_model


def test_parameter_defaults_and_sources():
    m = batch_reactor_model()
    ps = m.default_parameters()
    assert dict(ps) == {"p1": 1.0, "p2": 0.5}
    assert all(p.source.startswith("docs/models/batch_reactor.md §") for p in m.parameters)
    np.testing.assert_array_equal(ps.as_array(), [1.0, 0.5])
    with pytest.raises(ValueError):
        ps.as_array()[0] = 3.0  # read-only


def test_parameter_validation_names_value_and_range():
    ps = batch_reactor_model().default_parameters()
    with pytest.raises(ValueError, match=r"'p1' = 0\.0 is outside its allowed range \(0, inf\]"):
        ps.replace(p1=0.0)
    with pytest.raises(ValueError, match=r"'p2' = -1 .*\[0, inf\]"):
        ps.replace(p2=-1)
    with pytest.raises(ValueError, match=r"'p2' = nan"):
        ps.replace(p2=math.nan)
    with pytest.raises(ValueError, match="unknown parameter 'k3'; known parameters: p1, p2"):
        ps.replace(k3=1.0)
    with pytest.raises(ValueError, match="must be a real number"):
        ps.replace(p1="fast")
    assert ps.replace(p1=2.0)["p1"] == 2.0 and ps["p1"] == 1.0  # immutable


def test_rhs_matches_hand_written_equations():
    m = batch_reactor_model()
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.uniform(0, 1, 2)
        u = rng.uniform(0, 5, 1)
        p = rng.uniform(0.1, 2, 2)
        xdot = np.array(m.f(x, u, ca.DM(0, 1), p)).ravel()
        a = p[0] * u[0] + p[1] * u[0] ** 2
        np.testing.assert_allclose(xdot, [-a * x[0], p[0] * u[0] * x[0]], rtol=1e-15)


def test_flow_is_the_solution_of_the_rhs():
    """d/dtau flow(x, u, p, tau) at tau equals f(flow) (the closed form solves the ODE)."""
    m = batch_reactor_model()
    tau = ca.SX.sym("tau")
    fl = m.flow_expr(m.x, m.u, m.w, m.p, tau)
    residual = ca.Function(
        "res", [m.x, m.u, m.p, tau], [ca.jacobian(fl, tau) - m.rhs_expr(fl, m.u, m.w, m.p)]
    )
    at0 = ca.Function("at0", [m.x, m.u, m.p], [ca.substitute(fl, tau, 0) - m.x])
    rng = np.random.default_rng(1)
    for _ in range(20):
        x, u, p = rng.uniform(0, 1, 2), rng.uniform(0, 5, 1), rng.uniform(0.1, 2, 2)
        assert np.max(np.abs(np.array(residual(x, u, p, rng.uniform(0, 1))))) < 1e-14
        assert np.max(np.abs(np.array(at0(x, u, p)))) == 0.0
    # u = 0 stays finite (no 0/0)
    assert np.all(
        np.isfinite(
            np.array(
                ca.Function("f0", [m.x, m.u, m.p, tau], [fl])([0.7, 0.1], [0.0], [1.0, 0.5], 0.3)
            )
        )
    )


def test_bad_model_definitions_are_rejected():
    with pytest.raises(ValueError, match="identifier"):
        Variable("x 1", "m")
    with pytest.raises(ValueError, match="lower 2 > upper 1"):
        Variable("x", "m", lower=2, upper=1)
    with pytest.raises(ValueError, match="outside its allowed range"):
        Parameter("k", -1.0, "1/s", lower=0.0)
    with pytest.raises(ValueError, match="names used twice"):
        PlantModel("m", "", (Variable("a", "m"),), (Variable("a", "N"),), (), rhs=lambda *a: {})
    m = PlantModel(
        "m", "", (Variable("a", "m"),), (Variable("b", "N"),), (), rhs=lambda x, u, w, p: {"c": u.b}
    )
    with pytest.raises(ValueError, match=r"rhs: missing \['a'\], unexpected \['c'\]"):
        _ = m.f
    with pytest.raises(AttributeError, match="no element 'zz'; elements: x1"):
        _ = Symbols(("x1",), ca.SX.sym("x")).zz


def test_describe_lists_units_and_sources():
    text = batch_reactor_model().describe()
    assert "x1" in text and "p2" in text and "bounds [0, 5]" in text
    assert "docs/models/batch_reactor.md §Parameters" in text
