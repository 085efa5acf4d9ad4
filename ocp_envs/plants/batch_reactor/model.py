"""Batch reactor with parallel reactions A -> B, A -> C (docs/models/batch_reactor.md, seed 000).

    dx1/dt = -(p1 u + p2 u^2) x1,    dx2/dt = p1 u x1

The model is dimensionless as in its sources: x1, x2 are the concentrations of A and B divided
by the initial concentration of A, time is measured in units of the batch duration (tf = 1), and
u is the (dimensionless) control that sets both reaction rates, k1 = p1 u and k2 = p2 u^2.
For u constant over an interval of length tau the solution is known in closed form
(docs/models/batch_reactor.md §Closed-form step): with a = p1 u + p2 u^2,

    x1(t + tau) = x1 e^{-a tau},    x2(t + tau) = x2 + p1 / (p1 + p2 u) x1 (1 - e^{-a tau}),

written with p1 u / a = p1 / (p1 + p2 u) so that it stays finite at u = 0.
"""

from __future__ import annotations

import casadi as ca

from ocp_envs.core.model import Parameter, PlantModel, Symbols, Variable

SOURCE = "docs/models/batch_reactor.md §Parameters [S] (seed 000; Modelica batch model)"


def _rhs(x: Symbols, u: Symbols, w: Symbols, p: Symbols) -> dict[str, ca.SX]:
    a = p.p1 * u.u + p.p2 * u.u**2
    return {"x1": -a * x.x1, "x2": p.p1 * u.u * x.x1}


def _flow(x: Symbols, u: Symbols, w: Symbols, p: Symbols, tau: ca.SX) -> dict[str, ca.SX]:
    a = p.p1 * u.u + p.p2 * u.u**2
    decay = ca.exp(-a * tau)
    return {
        "x1": x.x1 * decay,
        "x2": x.x2 + p.p1 / (p.p1 + p.p2 * u.u) * x.x1 * (1 - decay),
    }


def batch_reactor_model() -> PlantModel:
    """The batch reactor plant (states x1, x2; control u; parameters p1, p2)."""
    return PlantModel(
        name="batch_reactor",
        description="isothermal batch reactor, parallel reactions A->B (wanted), A->C",
        states=(
            Variable("x1", "1", "concentration of A / initial concentration of A", 0.0, 1.0),
            Variable("x2", "1", "concentration of B / initial concentration of A", 0.0, 1.0),
        ),
        controls=(Variable("u", "1", "reaction-rate control (k1 = p1 u, k2 = p2 u^2)", 0.0, 5.0),),
        parameters=(
            Parameter(
                "p1", 1.0, "1", "rate coefficient of A->B", SOURCE, lower=0.0, lower_strict=True
            ),
            Parameter("p2", 0.5, "1", "rate coefficient of A->C", SOURCE, lower=0.0),
        ),
        rhs=_rhs,
        flow=_flow,
        time_unit="1 (batch time)",
    )
