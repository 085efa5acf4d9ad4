"""Manutec r3: MuJoCo env step against Reacher-v5, and the cost of the Pinocchio-derived dynamics

- Env step rate: ``ManutecR3MinEnergy-v0`` and ``ManutecR3Obstacle-v0`` against Gymnasium's
  ``Reacher-v5`` (both MuJoCo, all three through ``gym.make``, the same wrappers), in rounds that
  interleave the three (``benchmarks/harness.py``); each round times ``--steps`` steps of each
  under a fixed action (resets at episode ends included), after the envs were made and reset
  (their compiled functions built before the first round, from a fresh benchmark-local cache),
  and the ratio ours / Reacher-v5 is taken per round. Reacher-v5 is a 2-joint arm with a numpy
  reward; ours are 3 joints with the objective, the constraints (for Obstacle the signed
  distances of the collision spheres to the box) and the observation in one compiled CasADi
  function per step.
- Dynamics for the optimisers, per point of a 300-point batch (the collocation points of N = 100,
  d = 3; one call evaluates them all): the closed form (CasADi SX, mapped), Pinocchio's recursive
  Newton-Euler written in SX from the ``pin.Model`` (mapped), and a CasADi ``Callback`` around
  ``pin.aba`` with ``pin.computeABADerivatives`` as its Jacobian; values and Jacobians, in
  interleaved rounds (each round the mean of a fixed number of calls), the ratios against the
  closed form per round. Also the single Python calls ``pin.aba`` and
  ``pin.computeABADerivatives``. The same points and inputs for all; the Callback is given a new
  point on every Jacobian call (it caches its last one).

The OCP solve times against a plain ``casadi.Opti`` collocation are in
``benchmarks/manutec_r3_opti.py``.

Targets (issue 6): each robot env's step rate at least 0.5x ``Reacher-v5``, on the median and on
the worst round. The dynamics costs carry no target (they say why the optimisers use the SX
paths).

    python benchmarks/manutec_r3.py [--steps 5000] [--rounds 7] [--calls 100]

Needs ``mujoco`` and ``imageio`` (``gymnasium[mujoco]``: ``Reacher-v5`` imports it) and ``pin``.
"""

from __future__ import annotations

import argparse
import time

import casadi as ca
import gymnasium as gym
import numpy as np
import pinocchio as pin
from harness import (  # benchmarks/
    Report,
    Series,
    interleave,
    ratio,
    steps_per_second,
    use_local_cache,
)

import ocp_envs  # noqa: F401
from ocp_envs.plants.manutec_r3.model import acceleration_function
from ocp_envs.plants.manutec_r3.parameters import NOMINAL
from ocp_envs.plants.manutec_r3.pinocchio_model import (
    PinocchioDynamics,
    build_pinocchio_model,
    pinocchio_acceleration_function,
)

OURS = ("MinEnergy", "Obstacle")
N_PTS = 300


def per_call(fn, n: int) -> float:
    """Mean seconds of ``n`` calls of ``fn``."""
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000, help="env steps per round and env")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--calls", type=int, default=100, help="batch calls per round (dynamics)")
    args = ap.parse_args()
    use_local_cache("manutec_r3")
    rep = Report("manutec_r3")

    # ---- env step rate ------------------------------------------------------------------------
    envs = {k: gym.make(f"ocp_envs/ManutecR3{k}-v0") for k in OURS}
    reacher = gym.make("Reacher-v5")
    a_ours = np.array([1.0, 2.0, -1.0])
    a_reacher = np.array([0.1, -0.1], dtype=np.float32)
    methods = {"Reacher-v5": lambda: steps_per_second(reacher, a_reacher, args.steps)}
    for k, env in envs.items():
        methods[f"ManutecR3{k}-v0"] = lambda env=env: steps_per_second(env, a_ours, args.steps)
    print(
        f"env steps/s through gym.make, {args.rounds} interleaved rounds of {args.steps} steps",
        flush=True,
    )
    got = interleave(methods, args.rounds, warmup=1, unit="steps/s")
    r_reacher = rep.add(got["Reacher-v5"], spec=".4g")
    for k in OURS:
        name = f"ManutecR3{k}-v0"
        rep.add(got[name], spec=".4g")
        r = rep.add(ratio(got[name], r_reacher, f"{name} / Reacher-v5"))
        rep.target(f"{name} step rate at least 0.5x Reacher-v5", r, 0.5)
    for env in (*envs.values(), reacher):
        env.close()

    # ---- dynamics: closed form against Pinocchio, per point of a 300-point batch --------------
    rng = np.random.default_rng(0)
    X = rng.uniform(-1, 1, (6, N_PTS))
    U = rng.uniform(-5, 5, (3, N_PTS))
    xs, us = ca.SX.sym("x", 6), ca.SX.sym("u", 3)
    f_cf = acceleration_function()
    f_pin_sx = pinocchio_acceleration_function()
    batch = {}
    for name, expr in (
        ("closed form (SX, map)", f_cf(xs[:3], xs[3:], us, 0.0)),
        ("Pinocchio RNEA in SX (map)", f_pin_sx(xs[:3], xs[3:], us)),
    ):
        rhs = ca.vertcat(xs[3:], expr)
        jac = ca.jacobian(rhs, ca.vertcat(xs, us))
        batch[name] = (
            ca.Function("f", [xs, us], [rhs]).map(N_PTS),
            ca.Function("j", [xs, us], [jac]).map(N_PTS),
        )
    cb = PinocchioDynamics(n=N_PTS)
    cb_jac = cb.get_jacobian("jac_pin", ["i0", "i1", "out_o0"], ["jac_o0_i0", "jac_o0_i1"], {})
    Y = np.zeros((6, N_PTS))

    def fresh_jac():  # a new point each call (the Callback caches the last Jacobian)
        X[0, 0] += 1e-12
        return cb_jac(X, U, Y)

    n = args.calls
    calls = {}
    for name, (fv, fj) in batch.items():
        calls[f"value: {name}"] = lambda f=fv: per_call(lambda: f(X, U), 2 * n) / N_PTS
        calls[f"Jacobian: {name}"] = lambda f=fj: per_call(lambda: f(X, U), n) / N_PTS
    calls["value: Pinocchio Callback (pin.aba)"] = lambda: per_call(lambda: cb(X, U), 2 * n) / N_PTS
    calls["Jacobian: Pinocchio Callback (computeABADerivatives)"] = lambda: (
        per_call(fresh_jac, max(1, n // 2)) / N_PTS
    )
    print(f"dynamics per point of a {N_PTS}-point batch, {args.rounds} interleaved rounds")
    dyn = interleave(calls, args.rounds, warmup=1)
    for name, s in dyn.items():
        rep.add(Series(f"{name}, per point", [t * 1e6 for t in s.values], "us"))
    for what in ("value", "Jacobian"):
        base = dyn[f"{what}: closed form (SX, map)"]
        for name in dyn:
            if name.startswith(f"{what}:") and "closed form" not in name:
                rep.add(ratio(dyn[name], base, f"{name} / closed form"))

    model = build_pinocchio_model(NOMINAL)
    data = model.createData()
    fc = np.asarray(NOMINAL.Fc)
    q, v, u = X[:3, 0], X[3:, 0], U[:, 0]
    single = interleave(
        {
            "pin.aba": lambda: per_call(lambda: pin.aba(model, data, q, v, fc * u), 200 * n),
            "pin.computeABADerivatives": lambda: per_call(
                lambda: pin.computeABADerivatives(model, data, q, v, fc * u), 200 * n
            ),
        },
        args.rounds,
        warmup=1,
    )
    for name, s in single.items():
        rep.add(Series(f"single Python call: {name}", [t * 1e6 for t in s.values], "us"))
    rep.emit()


if __name__ == "__main__":
    main()
