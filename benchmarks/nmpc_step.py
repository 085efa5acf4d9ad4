"""NMPC step time on the batch reactor against do-mpc, converged against converged, RTI against RTI

Closed loop: ``BatchReactor-v0`` with ``n_steps = 100`` (dt = 0.01), receding horizon of
``--horizon`` intervals, each controller warm-started from its previous solution, one episode
per method and round.

Ours (``baselines.nmpc.NMPC``, on the env's exact map by multiple shooting unless said):

- converged every step, warm-started from the shifted previous solution: Ipopt, fatrop, and
  Ipopt on our Radau d = 3 collocation (the anchor's scheme);
- real-time iteration (RTI): one SQP step (one QP, ``qrqp`` or ``osqp``) per control step after
  one converged Ipopt solve at the first step.

Anchors, in the same run, all on do-mpc's own NLP (``do_mpc.controller.MPC``: Radau collocation
d = 3, the same horizon, objective and bounds, one ``make_step`` per control step, warm-started
the way do-mpc does it: from its previous solution as it is, multipliers included):

- converged: Ipopt with our options (``baselines.ocp.solver_options``: the same tolerance,
  ``mu_strategy = adaptive``, ``acceptable_tol``, ``max_iter``) through ``nlpsol_opts``; beside
  it, do-mpc as shipped (Ipopt's defaults, whose tolerance is the same), without a target;
- RTI through CasADi (acados-style): after one converged Ipopt solve at the first step (the
  options ours uses there), do-mpc's NLP solved by CasADi's ``sqpmethod`` with ``max_iter = 1``
  and exactly our RTI's options (``qrqp``, the same Hessian regularisation).

Equal work: converged against converged at the same tolerance, RTI against RTI; the headline
ratios are our converged Ipopt and fatrop steps against do-mpc's converged Ipopt step. A step's
time is the controller's whole call (ours ``predict``: estimate, warm start, solve; do-mpc's
``make_step``), building excluded for every controller alike (built before the rounds, the
build times printed), one untimed episode of each before the rounds. Statistics use the steps
1 ... N - H of each episode, where every controller solves over the full horizon (ours shrinks
the horizon over the last H steps, do-mpc keeps it past the batch end; the first step, a cold
solve, is excluded). A method's value in a round is its median step over those steps; ratios
(do-mpc's over ours) per round. Printed beside: the 95th percentile and the maximum over all
rounds, the time inside the solver call alone (do-mpc's solver is wrapped by a timer), the
median iterations per step, and the closed-loop objective against the certified optimum of the
whole episode, with what RTI loses against the converged solves of the same NLP.

What stays different, in the notes: ours runs on the env's closed-form exact map (a smaller NLP
than do-mpc's collocation; the sizes are printed; our collocation row is the same-scheme
comparison), and ours shifts its warm start by one stage while do-mpc restarts from its
previous solution unshifted (its own method; the iterations per step are printed).

Targets: our RTI (``qrqp``) step at most 1 ms on the median (issue 3) and on the worst round;
at equal work ours faster than do-mpc: the converged Ipopt and fatrop steps against do-mpc's
converged Ipopt step, and our RTI against do-mpc's NLP under RTI.

Also the shrinking-horizon NMPC on the default N = 20 env against its certified optimum (one
episode, not a comparison).

    python benchmarks/nmpc_step.py [--rounds 7] [--horizon 20] [--steps 100]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time
import warnings
from typing import Any

import casadi as ca
import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache  # benchmarks/

import ocp_envs  # noqa: F401
from baselines.nmpc import NMPC
from baselines.ocp import solver_options
from baselines.shooting import MultipleShooting

# do-mpc (an anchor) drives casadi through numpy in the legacy way and warns on an unset
# rterm; neither concerns what is measured
warnings.filterwarnings("ignore", category=FutureWarning, module="casadi")
warnings.filterwarnings("ignore", category=UserWarning, module="do_mpc")

TOL = 1e-8
"""The tolerance of every converged solve, ours and the anchors' (Ipopt's default)."""
IPOPT = solver_options("ipopt", None, TOL)
FATROP = solver_options("fatrop", None, TOL)
FIRST = solver_options("ipopt", None, 1e-10)
"""The converged first solve of an RTI episode: what ``NMPC(rti=True)`` runs there (its
transcriptions' default tolerance), given to the anchor's RTI too."""
RTI = solver_options("sqp-qrqp", {"max_iter": 1}, 1e-10)
"""One SQP iteration: exactly the options of our RTI's ``sqp-qrqp`` solves."""
SHIPPED = {"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes"}
"""do-mpc as shipped: Ipopt's defaults (tolerance 1e-8 = TOL), quiet."""
DOMPC = "anchor: do-mpc ipopt (converged, our options)"
DOMPC_RTI = "anchor: do-mpc NLP, sqpmethod RTI (qrqp)"
DOMPC_SHIPPED = "anchor: do-mpc ipopt (converged, as shipped)"
OURS_IPOPT = "ours: shooting/ipopt (converged, warm)"
OURS_FATROP = "ours: shooting/fatrop (converged, warm)"
OURS_COLL = "ours: collocation radau3/ipopt (converged, warm)"
OURS_RTI = "ours: shooting RTI sqp-qrqp"
OURS_RTI_OSQP = "ours: shooting RTI sqp-osqp"


class NMPCAct:
    """Our NMPC behind the controller interface of :func:`episode`."""

    def __init__(self, c: NMPC):
        self.c = c
        self.solver_time = 0.0
        self.iterations = 0

    def reset(self, seed: int) -> None:
        self.c.reset(seed)

    def __call__(self, obs):
        u = self.c.predict(obs)[0]
        sol = self.c.last_solution
        self.solver_time, self.iterations = sol.wall_time, sol.iterations
        return u

    @property
    def nlp_size(self) -> dict[str, int]:
        return self.c.transcription(self.c.H).nlp_size


class _TimedSolver:
    """A CasADi solver that keeps the wall time of its last call (do-mpc calls ``S(**kw)`` and
    ``S.stats()``)."""

    def __init__(self, S: ca.Function):
        self.S = S
        self.last = 0.0

    def __call__(self, **kw):
        t0 = time.perf_counter()
        out = self.S(**kw)
        self.last = time.perf_counter() - t0
        return out

    def stats(self) -> dict:
        return self.S.stats()


class DompcAct:
    """do-mpc's MPC with the same horizon, objective and bounds (Radau collocation d = 3).

    ``options``: Ipopt's ``nlpsol_opts`` of every step (``rti`` false), or of the first step
    only, the later ones solved by ``sqpmethod`` with :data:`RTI`'s options (``rti`` true)."""

    def __init__(self, horizon: int, dt: float, options: dict, rti: bool = False):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import do_mpc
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
        mpc.settings.state_discretization = "collocation"
        mpc.settings.collocation_type = "radau"
        mpc.settings.collocation_deg = 3
        mpc.settings.collocation_ni = 1
        mpc.settings.store_full_solution = False
        mpc.settings.nlpsol_opts = dict(options)
        mpc.set_objective(mterm=-x2, lterm=ca.DM(0))
        mpc.bounds["lower", "_u", "u"] = 0.0
        mpc.bounds["upper", "_u", "u"] = 5.0
        for name in ("x1", "x2"):
            mpc.bounds["lower", "_x", name] = 0.0
            mpc.bounds["upper", "_x", name] = 1.0
        with contextlib.redirect_stdout(io.StringIO()):
            mpc.setup()
        self.mpc = mpc
        self.first = _TimedSolver(mpc.S)
        self.later = _TimedSolver(ca.nlpsol("R", "sqpmethod", mpc.nlp, RTI)) if rti else None
        self.nlp_size = {"variables": mpc.nlp["x"].numel(), "constraints": mpc.nlp["g"].numel()}
        self.solver_time = 0.0
        self.iterations = 0
        self._k = 0

    def reset(self, seed: int) -> None:
        self.mpc.reset_history()
        self.mpc.x0 = np.array([1.0, 0.0])
        self.mpc.u0 = np.zeros(1)
        self.mpc.set_initial_guess()
        self._k = 0

    def __call__(self, obs):
        S = self.first if self.later is None or self._k == 0 else self.later
        self.mpc.S = S
        u = np.asarray(self.mpc.make_step(np.asarray(obs[:2]).reshape(-1, 1))).ravel()
        self._k += 1
        self.solver_time = S.last
        self.iterations = int(self.mpc.solver_stats.get("iter_count", -1))
        return u


def episode(env: gym.Env, act) -> dict[str, Any]:
    """One closed-loop episode: per step the call's wall time, the solver call's, the
    iterations; and the episode's objective."""
    obs, info = env.reset(seed=0)
    act.reset(0)
    steps, solver, iters = [], [], []
    done = False
    while not done:
        t0 = time.perf_counter()
        u = act(obs)
        steps.append(time.perf_counter() - t0)
        solver.append(act.solver_time)
        iters.append(act.iterations)
        obs, _, term, trunc, info = env.step(u)
        done = term or trunc
    return {
        "step": np.array(steps),
        "solver": np.array(solver),
        "iterations": np.array(iters),
        "J": float(info["objective"]),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7, help="episodes per method, interleaved")
    ap.add_argument("--horizon", type=int, default=20)
    ap.add_argument("--steps", type=int, default=100)
    args = ap.parse_args()
    if args.rounds < 1 or not 1 <= args.horizon < args.steps:
        ap.error("--rounds must be >= 1 and 1 <= --horizon < --steps")
    use_local_cache("nmpc_step")
    rep = Report("nmpc_step")

    env = gym.make("ocp_envs/BatchReactor-v0", n_steps=args.steps)
    pr = env.unwrapped.problem
    J_star = MultipleShooting(pr, solver="ipopt").solve().objective
    H = args.horizon
    window = slice(1, args.steps - H + 1)  # steps 1 .. N - H: every horizon the full H
    ours = {
        OURS_IPOPT: dict(solver="ipopt", solver_options=IPOPT),
        OURS_FATROP: dict(solver="fatrop", solver_options=FATROP),
        OURS_COLL: dict(transcription="collocation", solver="ipopt", solver_options=IPOPT),
        OURS_RTI: dict(solver="sqp-qrqp", rti=True),
        OURS_RTI_OSQP: dict(solver="sqp-osqp", rti=True),
    }
    acts: dict[str, Any] = {}
    builds: dict[str, float] = {}
    for label, kw in ours.items():
        c = NMPC(pr, horizon=H, **kw)
        builds[label] = c.prepare()
        acts[label] = NMPCAct(c)
    anchors = {
        DOMPC: lambda: DompcAct(H, pr.dt, IPOPT),
        DOMPC_RTI: lambda: DompcAct(H, pr.dt, FIRST, rti=True),
        DOMPC_SHIPPED: lambda: DompcAct(H, pr.dt, SHIPPED),
    }
    for label, make in anchors.items():
        try:
            t0 = time.perf_counter()
            acts[label] = make()
            builds[label] = time.perf_counter() - t0
        except Exception as exc:  # do-mpc not installed or its API changed: report, go on
            print(f"{label}: unavailable: {type(exc).__name__}: {exc}")
    print(
        f"BatchReactor-v0 n_steps = {args.steps}, receding horizon H = {H}, tolerance {TOL:g} "
        f"for every converged solve; {args.rounds} interleaved rounds of one episode per "
        f"method (after one untimed), statistics over steps 1..{args.steps - H}; certified "
        f"J*(N = {args.steps}) = {J_star:.10f}"
    )
    runs: dict[str, list[dict]] = {k: [] for k in acts}

    def method(label: str):
        def run() -> float:
            ep = episode(env, acts[label])
            runs[label].append(ep)
            return 1e3 * float(np.median(ep["step"][window]))

        return run

    got = interleave({k: method(k) for k in acts}, args.rounds, warmup=1, unit="ms")
    print(
        f"\n{'controller':48s} {'vars':>5s} {'build s':>7s} {'median':>7s} {'p95':>7s} "
        f"{'max':>7s} {'solver':>7s} {'iter':>4s} {'J closed loop':>14s} {'J* - J':>9s}"
    )
    J: dict[str, float] = {}
    solver_ms: dict[str, float] = {}
    for label, eps in runs.items():
        eps = eps[1:]  # the untimed warm-up episode is the first
        t = 1e3 * np.concatenate([e["step"][window] for e in eps])
        s = 1e3 * np.concatenate([e["solver"][window] for e in eps])
        it = np.concatenate([e["iterations"][window] for e in eps])
        J[label] = eps[-1]["J"]
        solver_ms[label] = float(np.median(s))
        fb = acts[label].c.fallbacks if isinstance(acts[label], NMPCAct) else "-"
        print(
            f"{label:48s} {acts[label].nlp_size['variables']:5d} {builds[label]:7.2f} "
            f"{np.median(t):7.3f} {np.percentile(t, 95):7.3f} {t.max():7.3f} "
            f"{solver_ms[label]:7.3f} {int(np.median(it)):4d} {J[label]:14.10f} "
            f"{J_star - J[label]:9.2e}" + (f" fallbacks {fb}" if fb != "-" else "")
        )
    print("(ms per step; 'solver': inside the solver call alone; 'iter': median per step)\n")
    times = {k: rep.add(Series(f"{k}: step", s.values, "ms")) for k, s in got.items()}
    ratios: dict[tuple[str, str], Series] = {}
    pairs = [
        (DOMPC, OURS_IPOPT),
        (DOMPC, OURS_FATROP),
        (DOMPC, OURS_COLL),
        (DOMPC_RTI, OURS_RTI),
        (DOMPC_RTI, OURS_RTI_OSQP),
        (DOMPC_SHIPPED, OURS_IPOPT),
    ]
    for a, o in pairs:
        if a in times and o in times:
            ratios[a, o] = rep.add(ratio(times[a], times[o], f"{a} / {o}"))
    print()
    rep.target("our RTI (sqp-qrqp) step at most 1 ms (issue 3)", times[OURS_RTI], 1.0, "<=")
    for a, o, claim in (
        (DOMPC, OURS_IPOPT, "converged, equal tolerance: our Ipopt step faster than do-mpc's"),
        (DOMPC, OURS_FATROP, "converged, equal tolerance: our fatrop step faster than do-mpc's"),
        (DOMPC_RTI, OURS_RTI, "RTI against RTI: ours (qrqp) faster than do-mpc's NLP under RTI"),
    ):
        if (a, o) in ratios:
            rep.target(claim, ratios[a, o], 1.0)

    loss = [
        f"ours {J[OURS_IPOPT] - J[k]:.2e} ({q})"
        for k, q in ((OURS_RTI, "qrqp"), (OURS_RTI_OSQP, "osqp"))
    ]
    if DOMPC in J and DOMPC_RTI in J:
        loss.append(f"do-mpc's NLP {J[DOMPC] - J[DOMPC_RTI]:.2e}")
    print("closed-loop objective lost by RTI against the converged solves: " + ", ".join(loss))
    rep.note(
        "Closed-loop objective J (certified optimum of the whole episode J* = "
        f"{J_star:.10f}): "
        + ", ".join(f"{k.split(': ')[1]} {v:.10f}" for k, v in J.items())
        + ". Lost by RTI against the converged solves of the same NLP: "
        + ", ".join(loss)
        + ". Every H = "
        f"{H} controller is myopic on this economic objective (x2 at the end of the batch); "
        "ours and do-mpc's differ in J because do-mpc keeps its horizon past the batch end."
    )
    rep.note(
        f"Tolerance {TOL:g} for every converged solve, ours and do-mpc's, with the same Ipopt "
        "options (" + ", ".join(f"{k}={v}" for k, v in IPOPT.items()) + "); do-mpc as "
        "shipped runs Ipopt's defaults. The RTI rows, ours and the anchor's, run one "
        "sqpmethod iteration with the same options after a converged first step with the same "
        "Ipopt options at 1e-10 (what NMPC(rti=True) uses there)."
    )
    if DOMPC in acts:
        rep.note(
            "What stays different: ours runs on the env's closed-form exact map, an NLP of "
            f"{acts[OURS_IPOPT].nlp_size['variables']} variables over H = {H} against do-mpc's "
            f"{acts[DOMPC].nlp_size['variables']} (our collocation row, the same scheme: "
            f"{acts[OURS_COLL].nlp_size['variables']}); ours shifts its warm start by one "
            "stage, do-mpc restarts from its previous solution as it is. Inside the solver "
            "call alone (median ms per step): "
            + ", ".join(f"{k.split(': ')[1]} {v:.3f}" for k, v in solver_ms.items())
            + "; the rest of a step is each controller's own work around its solver."
        )

    env20 = gym.make("ocp_envs/BatchReactor-v0")
    pr20 = env20.unwrapped.problem
    J20 = MultipleShooting(pr20, solver="ipopt").solve().objective
    c = NMPC(pr20)
    c.prepare()
    ep = episode(env20, NMPCAct(c))
    line = (
        f"shrinking-horizon NMPC (ipopt) on BatchReactor-v0 (N = 20): J = {ep['J']:.12f}, "
        f"certified J* = {J20:.12f}, difference {abs(ep['J'] - J20):.1e}; median step "
        f"{np.median(ep['step'][1:]) * 1e3:.2f} ms"
    )
    print("\n" + line)
    rep.note(line[0].upper() + line[1:] + " (one episode, not a comparison).")
    rep.emit()


if __name__ == "__main__":
    main()
