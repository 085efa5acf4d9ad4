"""Hydraulic seismic test rig at 1 kHz: env step rate, NMPC and EKF time per control step

Every part runs in rounds that interleave its methods (``benchmarks/harness.py``), ``--rounds``
of them, each quantity reported as its median and range over rounds. Episodes are the env's
default length (``--duration`` shortens them, for a quick check only).

- Env: ``HydraulicRigSine-v0`` against ``Pendulum-v1``, both through ``gym.make`` (the same
  wrappers), in the same process; each round times ``--steps`` steps of each, the rig replaying
  a recorded P-loop action sequence open loop, the pendulum a fixed action (resets at episode
  ends included); the ratio rig / pendulum is taken per round. Both envs are made before the
  first round (the rig's compiled step built then, from a fresh benchmark-local cache) and
  warmed up by one untimed round. In the same rounds: the compiled step alone (RK4, 4 substeps
  of the exact plant, cost and constraints; one ``evaluate`` of its buffers) and the real-time
  factor of one episode with the P-loop in the loop.
- NMPC (:class:`baselines.hydraulic_rig.TrackingNMPC`, preview horizon H = 20 steps, one
  Gauss-Newton iteration per step, the real-time iteration; and H = 10, the same uncompiled in
  CasADi's SX virtual machine, and Gauss-Newton up to 10 iterations per step, which measures what
  the real-time iteration loses): each round builds every controller afresh, the
  benchmark-local cache emptied first, so that its build (the linearisation generated and
  compiled to C) is a fresh-build series, then runs one full episode with it; per-step
  ``predict`` time (EKF + linearisation + QP) as the episode's median and p95. The P-loop and
  the feedforward + feedback controller run in the same rounds (their wall time per step, env
  step included). No external NMPC anchor is run: the accuracy reference is the same NMPC
  iterated to convergence.
- EKF: one ``step`` (predict + update) of the NMPC's state and force estimator (the smoothed
  5-state rig with ``F_ext``, RK4 with 2 substeps, 3 measurements) and of the first-order
  identifier, over the measurements of one recorded closed-loop episode; per round the median
  and p95 over the episode's steps.

Targets (issue 5): the env step rate at least 0.25x ``Pendulum-v1`` (per-round ratio); the
compiled H = 20 real-time NMPC at most 1 ms median and 2 ms p95 per control step; the EKF step
at most 0.1 ms median; each on the median and on the worst round.

    python benchmarks/hydraulic_rig.py [--steps 20000] [--rounds 5] [--duration S]
"""

from __future__ import annotations

import argparse
import shutil
import time

import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache  # benchmarks/

import ocp_envs  # noqa: F401
from baselines.hydraulic_rig import (
    FeedforwardFeedback,
    FirstOrderIdentifier,
    ProportionalLoop,
    TrackingNMPC,
)

SINE = "ocp_envs/HydraulicRigSine-v0"
NMPC = {  # name -> TrackingNMPC arguments
    "nmpc[H=20 rti] compiled": {"horizon": 20},
    "nmpc[H=10 rti] compiled": {"horizon": 10},
    "nmpc[H=20 rti] SX VM": {"horizon": 20, "jit": False},
    "nmpc[H=20 gn10] compiled": {"horizon": 20, "iterations": 10},
}
HEADLINE = "nmpc[H=20 rti] compiled"


def steps_per_second(env: gym.Env, actions: np.ndarray, steps: int) -> float:
    env.reset(seed=0)
    k = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(actions[k])
        k += 1
        if term or trunc:
            env.reset()
            k = 0
    return steps / (time.perf_counter() - t0)


def episode(env: gym.Env, policy, seed: int = 0) -> tuple[dict, float, np.ndarray]:
    obs, _ = env.reset(seed=seed)
    policy.reset(seed)
    us = []
    t0 = time.perf_counter()
    while True:
        u, _ = policy.predict(obs)
        us.append(u)
        obs, _, term, trunc, info = env.step(u)
        if term or trunc:
            return info, time.perf_counter() - t0, np.array(us)


def _empty(path) -> None:
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True, exist_ok=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000, help="env steps per round and env")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument(
        "--duration", type=float, default=None, help="episode length [s] (default: the env's)"
    )
    args = ap.parse_args()
    kw = {} if args.duration is None else {"duration": args.duration}
    cache = use_local_cache("hydraulic_rig")
    rep = Report("hydraulic_rig")

    # ---- env step rate --------------------------------------------------------------------
    ours = gym.make(SINE, **kw)
    pend = gym.make("Pendulum-v1")
    _, _, actions = episode(ours, ProportionalLoop())
    pend_actions = np.tile(np.array([0.5], dtype=np.float32), (len(actions), 1))
    fast = ours.unwrapped.step_function
    horizon = ours.unwrapped.problem.task.horizon
    n_eval = args.steps

    def step_alone() -> float:
        t0 = time.perf_counter()
        for _ in range(n_eval):
            fast.evaluate()
        return (time.perf_counter() - t0) / n_eval

    print(
        f"env: {args.rounds} interleaved rounds of {args.steps} steps (gym.make), plus the "
        f"compiled step alone and one {horizon:g} s P-loop episode",
        flush=True,
    )
    got = interleave(
        {
            "Pendulum-v1": lambda: steps_per_second(pend, pend_actions, args.steps),
            "HydraulicRigSine-v0": lambda: steps_per_second(ours, actions, args.steps),
            "step alone": step_alone,
            "episode": lambda: horizon / episode(ours, ProportionalLoop())[1],
        },
        args.rounds,
        warmup=1,
    )
    rp = rep.add(Series("Pendulum-v1", got["Pendulum-v1"].values, "steps/s"), spec=".4g")
    rr = rep.add(
        Series("HydraulicRigSine-v0", got["HydraulicRigSine-v0"].values, "steps/s"), spec=".4g"
    )
    r = rep.add(ratio(rr, rp, "HydraulicRigSine-v0 / Pendulum-v1"))
    rep.add(
        Series(
            "compiled step alone (RK4, 4 substeps + cost + constraints)",
            [t * 1e6 for t in got["step alone"].values],
            "us",
        )
    )
    rep.add(Series("episode real-time factor, P-loop in the loop", got["episode"].values, "x"))
    rep.target("HydraulicRigSine-v0 step rate at least 0.25x Pendulum-v1", r, 0.25)

    # ---- NMPC: fresh build and one episode per controller and round ------------------------------
    env = gym.make(SINE, **kw)
    build: dict[str, list[float]] = {k: [] for k in NMPC}
    p95: dict[str, list[float]] = {k: [] for k in NMPC}
    last: dict[str, dict] = {}
    notes: set[str] = set()

    def nmpc(name: str) -> float:
        _empty(cache)  # a fresh build: nothing compiled before is reused
        t0 = time.perf_counter()
        ctrl = TrackingNMPC(**NMPC[name])
        build[name].append(time.perf_counter() - t0)
        if ("SX VM" in name) == ctrl.jit:
            notes.add(f"{name} ran with jit = {ctrl.jit} (no C compiler found?)")
        info, _, _ = episode(env, ctrl)
        st = np.array(ctrl.solve_times) * 1e3
        p95[name].append(float(np.percentile(st, 95)))
        last[name] = {**info, "max_ms": float(st.max()), "steps": len(st)}
        return float(np.median(st))

    def per_step(policy) -> float:
        info, wall, us = episode(env, policy)
        last[policy.name] = info
        return wall / len(us) * 1e3

    methods = {k: (lambda k=k: nmpc(k)) for k in NMPC}
    methods["p-loop"] = lambda: per_step(ProportionalLoop())
    methods["ff+fb"] = lambda: per_step(FeedforwardFeedback())
    print(f"NMPC: {args.rounds} interleaved rounds of one {horizon:g} s episode each", flush=True)
    got = interleave(methods, args.rounds, warmup=0, unit="ms")
    med_ms = {}
    for name in NMPC:
        rep.add(Series(f"{name}: build (fresh cache)", build[name], "s"))
        med_ms[name] = rep.add(Series(f"{name}: median per step", got[name].values, "ms"))
        p95[name] = rep.add(Series(f"{name}: p95 per step", p95[name], "ms"))
        info = last[name]
        rep.note(
            f"{name}: J = {info['objective']:.5f} mm^2 s, RMS {info['rms_error_mm']:.4f} mm, max "
            f"{info['max_error_mm']:.3f} mm; slowest step {info['max_ms']:.2f} ms "
            f"(last round, {info['steps']} steps)"
        )
    for text in sorted(notes):
        rep.note(text)
    for name in ("p-loop", "ff+fb"):
        rep.add(Series(f"{name}: wall per step (env step included)", got[name].values, "ms"))
    for pol in (ProportionalLoop(), FeedforwardFeedback()):
        info = last[pol.name] if pol.name in last else episode(env, pol)[0]
        rep.note(
            f"{pol.name}: J = {info['objective']:.5f} mm^2 s, RMS {info['rms_error_mm']:.4f} mm, "
            f"max {info['max_error_mm']:.3f} mm"
        )
    j_rti = last[HEADLINE]["objective"]
    j_conv = last["nmpc[H=20 gn10] compiled"]["objective"]
    rep.note(
        f"real-time iteration against Gauss-Newton to convergence (H = 20): J {j_rti:.5f} vs "
        f"{j_conv:.5f} mm^2 s ({100 * (j_rti / j_conv - 1):+.1f} %)"
    )
    rep.target(f"{HEADLINE} median at most 1 ms per step", med_ms[HEADLINE], 1.0, "<=")
    rep.target(f"{HEADLINE} p95 at most 2 ms per step", p95[HEADLINE], 2.0, "<=")

    # ---- EKF --------------------------------------------------------------------------------
    ctrl = TrackingNMPC()
    obs, _ = env.reset(seed=0)
    ctrl.reset()
    ys, us = [], []
    while True:
        u, _ = ctrl.predict(obs)
        obs, _, term, trunc, _ = env.step(u)
        ys.append(obs[:3].copy())
        us.append(u.copy())
        if term or trunc:
            break
    ekf = ctrl.ekf
    ident = FirstOrderIdentifier()
    u_last = float(obs[4])
    tails: dict[str, list[float]] = {"EKF": [], "identifier": []}

    def run_ekf() -> float:
        ekf.reset()
        times = []
        for u, y in zip(us, ys, strict=True):
            t0 = time.perf_counter()
            ekf.step(u, y)
            times.append(time.perf_counter() - t0)
        tails["EKF"].append(float(np.percentile(times, 95)) * 1e3)
        return float(np.median(times)) * 1e3

    def run_ident() -> float:
        ident.reset()
        times = []
        for k in range(len(ys) - 1):
            t0 = time.perf_counter()
            ident.step(u_last, float(ys[k + 1][0]))
            times.append(time.perf_counter() - t0)
        tails["identifier"].append(float(np.percentile(times, 95)) * 1e3)
        return float(np.median(times)) * 1e3

    print(f"EKF: {args.rounds} interleaved rounds over {len(ys)} recorded steps", flush=True)
    got = interleave({"EKF": run_ekf, "identifier": run_ident}, args.rounds, warmup=0, unit="ms")
    e = rep.add(
        Series(
            "EKF step (smoothed 5-state rig + F_ext, RK4 2 substeps, 3 measurements): median",
            got["EKF"].values,
            "ms",
        ),
        spec=".3g",
    )
    rep.add(Series("EKF step: p95", tails["EKF"], "ms"))
    rep.add(
        Series(
            "identifier step (first order, state (y, k, tau)): median",
            got["identifier"].values,
            "ms",
        )
    )
    rep.add(Series("identifier step: p95", tails["identifier"], "ms"))
    rep.target("EKF step at most 0.1 ms median", e, 0.1, "<=")
    rep.emit()


if __name__ == "__main__":
    main()
