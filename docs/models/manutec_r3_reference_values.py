"""The Manutec r3 minimum-energy benchmark: from the literature's number to the env's J*.

    .venv/bin/python docs/models/manutec_r3_reference_values.py

prints the table of docs/models/manutec_r3.md §Reference values: the optimum of the same motion
(rest at q0 -> target, 0.53 s, payload 0, the bounds) under each step from the env's task to the
literature's, each by multiple shooting (baselines.shooting) on the closed-form model:

1. the env's task: 106 piecewise-constant voltages of 5 ms, the env's RK4 (2 steps of 2.5 ms, as
   MuJoCo), the target ball d <= 0.01 rad;
2. the same at exact rest (q(tf) = qT, qd(tf) = 0);
3. the same with the exact flow on the 5 ms grid (RK4 with 8 steps of 0.625 ms per interval:
   its error is 4^-4 of the env's);
4. the literature's continuous-time optimum (PSOPT: 20.40610 V^2 s), approached by the same
   scheme on finer control grids (N = 212, 424 piecewise-constant intervals, RK4 steps of
   0.625 ms).
"""

from __future__ import annotations

import dataclasses
import time

from baselines.shooting import MultipleShooting
from ocp_envs.core.simulator import RK4Simulator
from ocp_envs.core.task import Constraint, Problem
from ocp_envs.plants.manutec_r3.model import manutec_r3_env_model
from ocp_envs.plants.manutec_r3.parameters import NOMINAL, TARGET
from ocp_envs.plants.manutec_r3.physics import SUBSTEPS
from ocp_envs.plants.manutec_r3.tasks import ENERGY_TF, SUCCESS_TOL, min_energy_task

LITERATURE = 20.40610  # V^2 s, PSOPT's continuous-time optimum (docs/models/manutec_r3.md)


def _exact_rest() -> tuple[Constraint, ...]:
    """``q(tf) = qT``, ``qd(tf) = 0`` as pairs of inequalities (terminal constraints are
    ``g <= 0``)."""
    out = []
    for i in range(6):
        target = (lambda p, i=i: p.vector[1 + i]) if i < 3 else (lambda p: 0.0)
        out.append(Constraint(f"rest_{i}_hi", lambda x, p, i=i, t=target: x.vector[i] - t(p)))
        out.append(Constraint(f"rest_{i}_lo", lambda x, p, i=i, t=target: t(p) - x.vector[i]))
    return tuple(out)


def optimum(n: int, substeps: int, tol: float | None) -> float:
    """The optimum with ``n`` intervals and ``substeps`` RK4 steps each; ``tol``: the target
    ball (``None``: exact rest at the target)."""
    model = manutec_r3_env_model(NOMINAL)
    task = min_energy_task(model, ENERGY_TF, n, q_target=None, tol=tol or SUCCESS_TOL)
    if tol is None:
        task = dataclasses.replace(task, terminal_constraints=_exact_rest())
    target = dict(zip(("qT1", "qT2", "qT3"), TARGET, strict=True))
    problem = Problem(model, task, model.default_parameters(**target))
    sim = RK4Simulator(model, ENERGY_TF / n, substeps)
    sol = MultipleShooting(problem, simulator=sim).solve()
    if not sol.success:
        raise RuntimeError(f"N = {n}, substeps = {substeps}, tol = {tol}: {sol.status}")
    return float(sol.objective)


def main() -> None:
    t0 = time.perf_counter()
    env = optimum(106, SUBSTEPS, SUCCESS_TOL)
    rest = optimum(106, SUBSTEPS, None)
    flow = optimum(106, 8, None)
    fine = {n: optimum(n, 8 * 106 // n, None) for n in (212, 424)}
    rows = [
        ("env task: 5 ms steps, env RK4, ball d <= 0.01 rad", env, "J*"),
        ("... at exact rest", rest, f"target ball worth {env - rest:+.5f}"),
        ("... exact flow on the 5 ms grid", flow, f"env's integrator worth {rest - flow:+.5f}"),
    ]
    rows += [
        (f"... N = {n} intervals ({1000 * ENERGY_TF / n:.2f} ms)", v, f"{v - flow:+.5f} vs 5 ms")
        for n, v in fine.items()
    ]
    rows.append(
        ("literature, continuous time (PSOPT)", LITERATURE, f"grid worth {flow - LITERATURE:+.5f}")
    )
    print("| task | J [V^2 s] | difference |\n|---|---|---|")
    for name, value, note in rows:
        print(f"| {name} | {value:.6f} | {note} |")
    print(f"\n({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
