"""Time per control step of NMPC on the batch reactor, against do-mpc's NMPC in the same run.

    python benchmarks/nmpc_step.py [--episodes 5] [--horizon 20] [--steps 100]

Closed loop: ``BatchReactor-v0`` with ``n_steps = 100`` (dt = 0.01), receding horizon of
``--horizon`` intervals (shrinking over the last ones), warm-started from the shifted previous
solution, on the env's exact map (multiple shooting). Variants:

- ``ipopt``, ``fatrop``: converged solves each step, warm-started;
- ``rti sqp-qrqp``, ``rti sqp-osqp``: real-time iteration, one SQP step (one QP) per control step
  after one converged solve at the first step.

The anchor is do-mpc's MPC (Radau collocation d = 3, Ipopt, its own warm start) with the same
horizon and objective, one ``make_step`` per control step.

Per step the time is the controller's ``predict`` (estimate + solve; transcriptions are built
beforehand, the first step's converged solve is excluded from the statistics). Reported: median
and 95th percentile over all steps of ``--episodes`` episodes, and the closed-loop objective
against the certified optimum of the whole episode (the accuracy cost of the short horizon and of
RTI). Also the shrinking-horizon NMPC on the default N = 20 env against its certified optimum.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time
import warnings

import casadi as ca
import gymnasium as gym
import numpy as np

import ocp_envs  # noqa: F401
from baselines.nmpc import NMPC
from baselines.shooting import MultipleShooting

# do-mpc (an anchor) drives casadi through numpy in the legacy way and warns on an unset
# rterm; neither concerns what is measured
warnings.filterwarnings("ignore", category=FutureWarning, module="casadi")
warnings.filterwarnings("ignore", category=UserWarning, module="do_mpc")


def closed_loop(env: gym.Env, act, episodes: int) -> tuple[list[float], list[float]]:
    """Step times (first step of each episode dropped) and episode objectives."""
    times: list[float] = []
    objectives: list[float] = []
    for ep in range(episodes):
        obs, info = env.reset(seed=ep)
        act.reset(ep)
        done, k = False, 0
        while not done:
            t0 = time.perf_counter()
            u = act(obs)
            dt = time.perf_counter() - t0
            if k > 0:
                times.append(dt)
            obs, _, term, trunc, info = env.step(u)
            done, k = term or trunc, k + 1
        objectives.append(info["objective"])
    return times, objectives


class NMPCAct:
    def __init__(self, c: NMPC):
        self.c = c

    def reset(self, seed: int) -> None:
        self.c.reset(seed)

    def __call__(self, obs):
        return self.c.predict(obs)[0]


class DompcAct:
    """do-mpc's MPC with the same horizon and objective (Radau collocation d = 3, Ipopt)."""

    def __init__(self, horizon: int, dt: float):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import do_mpc
        self.do_mpc = do_mpc
        m = do_mpc.model.Model("continuous", "SX")
        x1 = m.set_variable("_x", "x1")
        x2 = m.set_variable("_x", "x2")
        u = m.set_variable("_u", "u")
        a = 1.0 * u + 0.5 * u**2
        m.set_rhs("x1", -a * x1)
        m.set_rhs("x2", 1.0 * u * x1)
        m.setup()
        mpc = do_mpc.controller.MPC(m)
        mpc.settings.n_horizon = horizon
        mpc.settings.t_step = dt
        mpc.settings.collocation_deg = 3
        mpc.settings.store_full_solution = False
        mpc.settings.nlpsol_opts = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": 0}
        mpc.set_objective(mterm=-x2, lterm=ca.DM(0))
        mpc.bounds["lower", "_u", "u"] = 0.0
        mpc.bounds["upper", "_u", "u"] = 5.0
        with contextlib.redirect_stdout(io.StringIO()):
            mpc.setup()
        self.mpc = mpc

    def reset(self, seed: int) -> None:
        self.mpc.reset_history()
        self.mpc.x0 = np.array([1.0, 0.0])
        self.mpc.u0 = np.zeros(1)
        self.mpc.set_initial_guess()

    def __call__(self, obs):
        return np.asarray(self.mpc.make_step(np.asarray(obs[:2]).reshape(-1, 1))).ravel()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=5)
    ap.add_argument("--horizon", type=int, default=20)
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()

    env = gym.make("ocp_envs/BatchReactor-v0", n_steps=args.steps)
    pr = env.unwrapped.problem
    J_star = MultipleShooting(pr, solver="ipopt").solve().objective
    H = args.horizon
    print(
        f"BatchReactor-v0 n_steps = {args.steps}, receding horizon H = {H}, "
        f"{args.episodes} episodes; certified J*(N = {args.steps}) = {J_star:.10f}"
    )
    print(
        f"{'controller':34s} {'median ms':>9s} {'p95 ms':>8s} {'max ms':>8s} {'build s':>8s} "
        f"{'J closed loop':>14s} {'J* - J':>10s} fallbacks"
    )
    variants = [
        ("nmpc ipopt (warm)", dict(solver="ipopt")),
        ("nmpc fatrop (warm)", dict(solver="fatrop")),
        ("nmpc rti sqp-qrqp", dict(solver="sqp-qrqp", rti=True)),
        ("nmpc rti sqp-osqp", dict(solver="sqp-osqp", rti=True)),
    ]
    medians: dict[str, float] = {}
    for label, kw in variants:
        c = NMPC(pr, horizon=H, **kw)
        t_build = c.prepare()
        act = NMPCAct(c)
        times, objs = closed_loop(env, act, args.episodes)
        t = np.array(times) * 1e3
        medians[label] = float(np.median(t))
        J = float(np.mean(objs))
        print(
            f"{label:34s} {np.median(t):9.3f} {np.percentile(t, 95):8.3f} {t.max():8.3f} "
            f"{t_build:8.2f} {J:14.10f} {J_star - J:10.2e} {c.fallbacks}"
        )
    try:
        t0 = time.perf_counter()
        act = DompcAct(H, pr.dt)
        t_build = time.perf_counter() - t0
        times, objs = closed_loop(env, act, args.episodes)
        t = np.array(times) * 1e3
        medians["anchor: do-mpc"] = float(np.median(t))
        J = float(np.mean(objs))
        print(
            f"{'anchor: do-mpc MPC (receding)':34s} {np.median(t):9.3f} "
            f"{np.percentile(t, 95):8.3f} {t.max():8.3f} {t_build:8.2f} {J:14.10f} "
            f"{J_star - J:10.2e} -"
        )
    except Exception as exc:  # do-mpc not installed or its API changed: report and go on
        print(f"anchor: do-mpc unavailable: {type(exc).__name__}: {exc}")
    if "anchor: do-mpc" in medians:
        a = medians["anchor: do-mpc"]
        print(
            "\nspeed-up against do-mpc (median step time ratio): "
            + ", ".join(
                f"{k} {a / v:.0f}x" for k, v in medians.items() if not k.startswith("anchor")
            )
        )
    print("(do-mpc keeps a fixed horizon past the batch end; ours shrinks over the last steps)")

    env20 = gym.make("ocp_envs/BatchReactor-v0")
    pr20 = env20.unwrapped.problem
    J20 = MultipleShooting(pr20, solver="ipopt").solve().objective
    c = NMPC(pr20)
    c.prepare()
    times, objs = closed_loop(env20, NMPCAct(c), 1)
    print(
        f"\nshrinking-horizon NMPC (ipopt) on BatchReactor-v0 (N = 20): J = {objs[0]:.12f}, "
        f"certified J* = {J20:.12f}, difference {abs(objs[0] - J20):.1e}; "
        f"median step {np.median(times) * 1e3:.2f} ms"
    )


if __name__ == "__main__":
    main()
