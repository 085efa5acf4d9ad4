"""Jacobson-Lele: ``min x3(1)``, ``x1' = x2``, ``x2' = -x2 + u``, ``x3' = x1^2 + x2^2 + 0.005 u^2``,
``x(0) = (0, -1, 0)``, path constraint ``x2(t) - 8 (t - 0.5)^2 + 0.5 <= 0``, ``u`` free
(docs/models/batch_reactor.md §Jacobson-Lele problem; J* = 0.169821 [V]).

The path constraint depends on time, so the model carries a clock state ``tau`` with
``tau' = 1``, ``tau(0) = 0``. The problem is dimensionless.
"""

from __future__ import annotations

from ocp_envs.core.model import PlantModel, Variable
from ocp_envs.core.task import Constraint, Problem, Task


def jacobson_lele_model() -> PlantModel:
    return PlantModel(
        name="jacobson_lele",
        description="double integrator with damping, quadratic cost as a state, clock",
        states=(
            Variable("x1", "1", "position"),
            Variable("x2", "1", "velocity"),
            Variable("x3", "1", "accumulated cost"),
            Variable("tau", "1", "clock (tau = t)"),
        ),
        controls=(Variable("u", "1", "force (unbounded)"),),
        parameters=(),
        rhs=lambda x, u, w, p: {
            "x1": x.x2,
            "x2": -x.x2 + u.u,
            "x3": x.x1**2 + x.x2**2 + 0.005 * u.u**2,
            "tau": 1.0,
        },
        time_unit="1",
    )


def jacobson_lele_problem(n_steps: int = 100) -> Problem:
    """The path-constrained problem with ``n_steps`` control intervals on [0, 1]."""
    model = jacobson_lele_model()
    task = Task(
        name="jacobson_lele",
        description="min x3(1) subject to x2(t) <= 8 (t - 0.5)^2 - 0.5",
        horizon=1.0,
        n_steps=n_steps,
        initial_state={"x1": 0.0, "x2": -1.0, "x3": 0.0, "tau": 0.0},
        sense="min",
        mayer=lambda x, p: x.x3,
        path_constraints=(
            Constraint(
                "x2_profile",
                lambda x, u, w, p, r: x.x2 - 8 * (x.tau - 0.5) ** 2 + 0.5,
                "1",
                "x2(t) - 8 (t - 0.5)^2 + 0.5 <= 0",
            ),
        ),
    )
    return Problem(model, task, model.default_parameters())
