"""Env step rate: BatchReactor-v0 against Pendulum-v1, one env through ``gym.make``.

Anchor: Gymnasium's ``Pendulum-v1``; ours: ``ocp_envs/BatchReactor-v0``, both made by
``gym.make`` (so both carry the wrappers it adds: the passive env checker, order enforcing,
and Pendulum's time limit), in the same process. Equal work: each call times ``--steps`` steps
under a fixed action, resetting at every episode end (resets included), and returns the env
steps per second; the methods are interleaved round by round (``benchmarks/harness.py``) with
one untimed warm-up call each, and the ratio BatchReactor / Pendulum is taken per round. Beside
them, in the same rounds: the batch reactor unwrapped (its closed-form map, no wrappers) and
unwrapped on the generic RK4 path (10 substeps, the default for models without a closed form).
Both envs are built before the first round (not timed). What ours has that the anchor does
not: its whole step (map, objective increment, constraints, observation) is one CasADi
function (CasADi's virtual machine: the env's default ``jit=False``), called through
preallocated buffers that the env writes only where an input changed; Pendulum's step is plain
numpy.

Also measured, interleaved over the same number of rounds, the time of one call of the env's
step numerics: a plain CasADi call of the step function (every argument and result
converted), the buffer call with all its inputs copied in, the buffer evaluate that the env
does (only what changed is written), and the same work written by hand in numpy; and the time
of ``import ocp_envs`` plus ``gym.make`` in a fresh interpreter, one per round (nothing is
compiled: the default step runs in CasADi's virtual machine).

Targets: BatchReactor-v0 at least 1.5x Pendulum-v1's steps per second (issue 2); the import of
``ocp_envs`` plus ``gym.make`` in a fresh interpreter under 1 s (nothing is solved or compiled
at import).

    .venv/bin/python benchmarks/env_step.py [--steps 20000] [--rounds 7]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, steps_per_second, use_local_cache

import ocp_envs  # noqa: F401
from ocp_envs.core.env import OCPEnv
from ocp_envs.core.simulator import RK4Simulator


def call_time(fn, args, n: int) -> float:
    """Seconds per call of ``fn(*args)``, the mean over ``n`` calls."""
    t0 = time.perf_counter()
    for _ in range(n):
        fn(*args)
    return (time.perf_counter() - t0) / n


def numpy_step(x: np.ndarray, u: np.ndarray, p: np.ndarray, dt: float):
    """The same work as the CasADi step (closed form, objective increment, constraint values,
    clipped observation), written by hand in numpy: the alternative numeric path."""
    a = p[0] * u[0] + p[1] * u[0] ** 2
    e = np.exp(-a * dt)
    xn = np.array([x[0] * e, x[1] + p[0] / (p[0] + p[1] * u[0]) * x[0] * (1 - e)])
    g = np.concatenate([-xn, xn - 1.0])
    obs = np.append(np.clip(xn, 0.0, 1.0), dt)
    return xn, xn[1] - x[1], g, obs


def import_and_make_seconds() -> float:
    """``import gymnasium, ocp_envs`` plus ``gym.make`` in a fresh interpreter (its own clock)."""
    code = (
        "import time; t=time.perf_counter(); import gymnasium as gym, ocp_envs; "
        "gym.make('ocp_envs/BatchReactor-v0'); print(time.perf_counter()-t)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000, help="env steps per call")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--calls", type=int, default=20000, help="calls per numerics timing")
    args = ap.parse_args()
    use_local_cache("env_step")
    rep = Report("env_step")

    ours = gym.make("ocp_envs/BatchReactor-v0")
    pend = gym.make("Pendulum-v1")
    problem = ours.unwrapped.problem
    exact_env = ours.unwrapped
    rk4_env = OCPEnv(problem, RK4Simulator(problem.model, problem.dt, substeps=10))
    a_ours = np.array([2.0])
    a_pend = np.array([0.5], dtype=np.float32)

    got = interleave(
        {
            "Pendulum-v1": lambda: steps_per_second(pend, a_pend, args.steps),
            "BatchReactor-v0": lambda: steps_per_second(ours, a_ours, args.steps),
            "BatchReactor unwrapped": lambda: steps_per_second(exact_env, a_ours, args.steps),
            "BatchReactor unwrapped, RK4 10 substeps": lambda: steps_per_second(
                rk4_env, a_ours, args.steps
            ),
        },
        args.rounds,
        warmup=1,
        unit="steps/s",
    )
    sp = rep.add(Series("Pendulum-v1 (gym.make)", got["Pendulum-v1"].values, "steps/s"), spec=".4g")
    so = rep.add(
        Series("BatchReactor-v0 (gym.make)", got["BatchReactor-v0"].values, "steps/s"), spec=".4g"
    )
    rep.add(got["BatchReactor unwrapped"], spec=".4g")
    rep.add(got["BatchReactor unwrapped, RK4 10 substeps"], spec=".4g")
    r = rep.add(ratio(so, sp, "BatchReactor-v0 / Pendulum-v1"))
    rep.target("BatchReactor-v0 at least 1.5x Pendulum-v1's steps/s (issue 2)", r, 1.5)

    # the numeric path: plain CasADi call vs. buffer call of the same step function
    fast = ours.unwrapped.step_function
    step_args = [a.copy() for a in fast.inputs]
    x0 = np.array([1.0, 0.0])
    n = args.calls
    calls = interleave(
        {
            "plain CasADi call": lambda: call_time(fast.function, step_args, max(1, n // 4)),
            "buffer call, all inputs copied": lambda: call_time(fast, step_args, n),
            "buffer evaluate (as the env)": lambda: call_time(fast.evaluate, (), n),
            "hand-written numpy": lambda: call_time(
                numpy_step, (x0, a_ours, problem.p, problem.dt), n
            ),
        },
        args.rounds,
        warmup=1,
    )
    us = {
        k: Series(f"one step's numerics: {k}", [v * 1e6 for v in s.values], "us")
        for k, s in calls.items()
    }
    for s in us.values():
        rep.add(s)
    rep.add(
        ratio(
            us["hand-written numpy"],
            us["buffer evaluate (as the env)"],
            "hand-written numpy / buffer evaluate",
        )
    )

    imp = interleave({"import": import_and_make_seconds}, args.rounds, warmup=1)["import"]
    s_imp = rep.add(Series("import ocp_envs + gym.make, fresh interpreter", imp.values))
    rep.target("import ocp_envs + gym.make in a fresh interpreter under 1 s", s_imp, 1.0, "<=")
    rep.note(
        "ours steps one CasADi function (virtual machine) through preallocated buffers, only "
        "changed inputs written; Pendulum-v1 steps in numpy; both built before the first round"
    )
    rep.emit()


if __name__ == "__main__":
    main()
