"""Solve time of the batch reactor OCP (N = 100 piecewise-constant controls) against two anchors.

    python benchmarks/ocp_solve.py [--repeats 7] [--skip-sizes]

Problem: ``max x2(tf)``, tf = 1, ``0 <= u <= 5``, ``u`` constant on each of N = 100 intervals
(``gym.make("ocp_envs/BatchReactor-v0", n_steps=100).unwrapped.problem``); every solver runs to
the same Ipopt/fatrop tolerance 1e-10 from its default (cold) initial guess.

Anchors, in the same run:

- a plain CasADi ``Opti`` direct collocation (Radau, degree 3, one element per interval, the
  textbook formulation with Opti's default initial guess) solved by Ipopt;
- do-mpc's MPC (orthogonal collocation, Radau, degree 3) with ``n_horizon = 100``,
  ``t_step = 0.01`` and the same objective, one cold ``make_step`` per repeat.

Ours: multiple shooting on the env's exact map with fatrop and with Ipopt, direct collocation
(the same Radau d = 3 scheme as the anchors) with Ipopt and fatrop, and CMSC (Radau d = 3 inside
each shooting interval, exact Hessian through the implicit function theorem).

Time per solve is the wall time of the whole call (``solve()``, ``opti.solve()``,
``make_step``), building excluded; each is the median over ``--repeats`` solves (after one
warm-up). The objective of every method is printed so that the times compare equal work.

Also (unless ``--skip-sizes``): CMSC vs. full collocation at N = 200 and N = 1000 (NLP sizes,
iterations, build and solve time), and robustness at fine grids (N = 400, 1000) for ours and
the Opti anchor from its naive guess.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import statistics
import time
import warnings
from collections.abc import Callable

import casadi as ca
import gymnasium as gym
import numpy as np

import ocp_envs  # noqa: F401  (registers the envs)
from baselines.cmsc import CMSC
from baselines.collocation import DirectCollocation
from baselines.shooting import MultipleShooting

# do-mpc (an anchor) drives casadi through numpy in the legacy way and warns on an unset
# rterm; neither concerns what is measured
warnings.filterwarnings("ignore", category=FutureWarning, module="casadi")
warnings.filterwarnings("ignore", category=UserWarning, module="do_mpc")

TOL = 1e-10
P1, P2 = 1.0, 0.5
X0 = (1.0, 0.0)


def problem(n: int):
    return gym.make("ocp_envs/BatchReactor-v0", n_steps=n).unwrapped.problem


def _rhs(x, u):
    a = P1 * u + P2 * u**2
    return ca.vertcat(-a * x[0], P1 * u * x[0])


class OptiCollocation:
    """The anchor: Radau d = 3 collocation written directly with ``casadi.Opti``."""

    def __init__(self, n: int, tol: float = TOL):
        d = 3
        tau = ca.collocation_points(d, "radau")
        C, D, _ = ca.collocation_coeff(tau)
        h = 1.0 / n
        opti = ca.Opti()
        X = opti.variable(2, n + 1)
        U = opti.variable(1, n)
        opti.subject_to(X[:, 0] == ca.DM(X0))
        for k in range(n):
            Xc = opti.variable(2, d)
            Z = ca.horzcat(X[:, k], Xc)
            for j in range(d):
                opti.subject_to(Z @ C[:, j] == h * _rhs(Xc[:, j], U[k]))
            opti.subject_to(X[:, k + 1] == Z @ D)
            opti.subject_to(opti.bounded(0, U[k], 5))
        opti.subject_to(opti.bounded(0, ca.vec(X), 1))
        opti.minimize(-X[1, n])
        opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes", "tol": tol})
        self.opti, self.X = opti, X

    def solve(self) -> tuple[float, str, int]:
        try:
            sol = self.opti.solve()
        except RuntimeError:  # Opti raises on any non-success; keep the status
            st = self.opti.stats()
            return float("nan"), st.get("return_status", "error"), st.get("iter_count", -1)
        st = sol.stats()
        return float(sol.value(self.X[1, -1])), st["return_status"], st["iter_count"]


class DompcCollocation:
    """The anchor: do-mpc's MPC on the same problem, horizon = the whole batch."""

    def __init__(self, n: int, tol: float = TOL):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import do_mpc
        m = do_mpc.model.Model("continuous", "SX")
        x1 = m.set_variable("_x", "x1")
        x2 = m.set_variable("_x", "x2")
        u = m.set_variable("_u", "u")
        rhs = _rhs(ca.vertcat(x1, x2), u)
        m.set_rhs("x1", rhs[0])
        m.set_rhs("x2", rhs[1])
        m.setup()
        mpc = do_mpc.controller.MPC(m)
        mpc.settings.n_horizon = n
        mpc.settings.t_step = 1.0 / n
        mpc.settings.state_discretization = "collocation"
        mpc.settings.collocation_type = "radau"
        mpc.settings.collocation_deg = 3
        mpc.settings.collocation_ni = 1
        mpc.settings.store_full_solution = False
        mpc.settings.nlpsol_opts = {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": 0,
            "ipopt.tol": tol,
        }
        mpc.set_objective(mterm=-x2, lterm=ca.DM(0))
        mpc.bounds["lower", "_u", "u"] = 0.0
        mpc.bounds["upper", "_u", "u"] = 5.0
        for name in ("x1", "x2"):
            mpc.bounds["lower", "_x", name] = 0.0
            mpc.bounds["upper", "_x", name] = 1.0
        with contextlib.redirect_stdout(io.StringIO()):
            mpc.setup()
        self.mpc = mpc

    def solve(self) -> tuple[float, str, int]:
        mpc = self.mpc
        mpc.reset_history()
        mpc.x0 = np.array(X0)
        mpc.u0 = np.zeros(1)
        mpc.set_initial_guess()  # cold: overwrites the previous solution
        mpc.make_step(np.array(X0).reshape(-1, 1))
        st = mpc.solver_stats
        x2f = float(mpc.opt_x_num["_x", -1, 0, -1][1])  # last interval, end point
        return x2f, st["return_status"], st["iter_count"]


def ours(tr) -> Callable[[], tuple[float, str, int]]:
    def run():
        s = tr.solve()
        return s.objective, s.status, s.iterations

    return run


def median_time(run: Callable[[], tuple[float, str, int]], repeats: int):
    out = run()  # warm-up (first-call allocations)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = run()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def timed_build(make):
    t0 = time.perf_counter()
    obj = make()
    return obj, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--skip-sizes", action="store_true")
    args = ap.parse_args()
    if args.repeats < 5:
        ap.error("--repeats must be >= 5")

    n = 100
    pr = problem(n)
    methods: list[tuple[str, Callable[[], object]]] = [
        ("anchor: casadi Opti collocation/ipopt", lambda: OptiCollocation(n)),
        ("anchor: do-mpc collocation/ipopt", lambda: DompcCollocation(n)),
        ("ours: shooting (exact map)/fatrop", lambda: MultipleShooting(pr, solver="fatrop")),
        ("ours: shooting (exact map)/ipopt", lambda: MultipleShooting(pr, solver="ipopt")),
        ("ours: collocation radau3/ipopt", lambda: DirectCollocation(pr, solver="ipopt")),
        ("ours: collocation radau3/fatrop", lambda: DirectCollocation(pr, solver="fatrop")),
        ("ours: cmsc radau3 exact-hessian/ipopt", lambda: CMSC(pr, solver="ipopt")),
    ]
    print(
        f"batch reactor, N = {n} piecewise-constant controls, tol {TOL:g}, median of "
        f"{args.repeats} cold solves (after one warm-up)"
    )
    print(
        f"{'method':40s} {'build s':>8s} {'solve ms':>9s} {'iter':>5s}  {'J = x2(tf)':>14s} status"
    )
    results: dict[str, float] = {}
    for label, make in methods:
        try:
            obj, t_build = timed_build(make)
            run = obj.solve if label.startswith("anchor") else ours(obj)
            t, (J, status, iters) = median_time(run, args.repeats)
        except Exception as exc:  # an anchor missing (do-mpc not installed): report, go on
            print(f"{label:40s} unavailable: {type(exc).__name__}: {exc}")
            continue
        results[label] = t
        print(f"{label:40s} {t_build:8.3f} {t * 1e3:9.2f} {iters:5d}  {J:14.10f} {status}")

    anchors = {k: v for k, v in results.items() if k.startswith("anchor")}
    if anchors:
        print("\nspeed-up (anchor time / our time; target >= 3x against each anchor):")
        for label, t in results.items():
            if label.startswith("ours"):
                ratios = ", ".join(
                    f"{a.split(': ')[1].split(' ')[0]} {ta / t:5.2f}x" for a, ta in anchors.items()
                )
                print(f"  {label:40s} {ratios}")

    if args.skip_sizes:
        return

    print("\nCMSC vs. full collocation (radau d = 3, ipopt, exact Hessians), single solves:")
    print(
        f"{'N':>5s} {'method':34s} {'vars':>6s} {'cons':>6s} {'iter':>5s} {'build s':>8s} "
        f"{'solve ms':>9s}  {'J':>14s}"
    )
    for N in (200, 1000):
        prN = problem(N)
        for label, make in (
            ("collocation", lambda p=prN: DirectCollocation(p, solver="ipopt")),
            ("cmsc", lambda p=prN: CMSC(p, solver="ipopt")),
            (
                "cmsc (limited-memory Hessian)",
                lambda p=prN: CMSC(p, solver="ipopt", hessian="limited-memory"),
            ),
        ):
            tr, t_build = timed_build(make)
            t0 = time.perf_counter()
            s = tr.solve()
            t = time.perf_counter() - t0
            sz = s.nlp_size
            print(
                f"{N:5d} {label:34s} {sz['variables']:6d} {sz['constraints']:6d} "
                f"{s.iterations:5d} {t_build:8.3f} {t * 1e3:9.1f}  {s.objective:14.10f} "
                f"{s.status}"
            )

    print("\nfine grids, single cold solves (ours: default guess; Opti: its naive zero guess):")
    for N in (400, 1000):
        prN = problem(N)
        for label, make in (
            ("ours: collocation/ipopt", lambda p=prN: ours(DirectCollocation(p, solver="ipopt"))),
            ("ours: shooting/fatrop", lambda p=prN: ours(MultipleShooting(p, solver="fatrop"))),
            ("anchor: casadi Opti collocation", lambda m=N: OptiCollocation(m).solve),
        ):
            if label.startswith("anchor") and N > 400:
                continue  # fails at N = 400 already, after minutes in Ipopt's restoration phase
            run, t_build = timed_build(make)
            t0 = time.perf_counter()
            J, status, iters = run()
            t = time.perf_counter() - t0
            print(
                f"  N = {N:4d} {label:34s} {status:22s} iter {iters:5d}  J = {J:.10f} "
                f"({t_build:.2f} s build, {t * 1e3:.0f} ms solve)"
            )


if __name__ == "__main__":
    main()
