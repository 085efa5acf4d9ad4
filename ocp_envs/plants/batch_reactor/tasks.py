"""Tasks on the batch reactor: maximise the yield of B (docs/models/batch_reactor.md §Task)."""

from __future__ import annotations

from collections.abc import Sequence

from ocp_envs.core.model import PlantModel
from ocp_envs.core.task import Task, state_bound_constraints

CONSTRAINT_PENALTY = 10.0
"""``rho`` of the reward's exact l1 penalty [1 / s]: leaving ``[0, 1]`` by 0.01 for the whole
batch (1 s) costs 0.1, a sixth of the optimal yield."""


def max_yield_task(
    model: PlantModel,
    n_steps: int = 20,
    initial_state: Sequence[float] = (1.0, 0.0),
    measurement_noise: float = 0.0,
    parameter_perturbation: float = 0.0,
    initial_state_std: float = 0.0,
) -> Task:
    """``max x2(tf)``, tf = 1, ``0 <= u <= 5``, with ``n_steps`` piecewise-constant controls.

    The state bounds ``0 <= x1, x2 <= 1`` are path constraints (inactive at the optimum, so
    their multipliers are 0 and any positive weight makes the l1 penalty exact): weight
    :data:`CONSTRAINT_PENALTY`.
    """
    if len(initial_state) != model.nx:
        raise ValueError(
            f"initial_state = {tuple(initial_state)!r} must have {model.nx} entries "
            f"({', '.join(model.state_names)})"
        )
    return Task(
        name="max_yield",
        description="maximise the concentration of B at the end of the batch",
        horizon=1.0,
        n_steps=n_steps,
        initial_state=dict(zip(model.state_names, map(float, initial_state), strict=True)),
        sense="max",
        mayer=lambda x, p: x.x2,
        path_constraints=state_bound_constraints(model),
        constraint_penalty=CONSTRAINT_PENALTY,
        measurement_noise_std=dict.fromkeys(model.output_names, measurement_noise),
        initial_state_std=dict.fromkeys(model.state_names, initial_state_std),
        parameter_perturbation=parameter_perturbation,
    )
