"""Batch reactor OCP solve time (N = 100) against CasADi `Opti` and do-mpc, at equal solver options

Problem: ``max x2(tf)``, tf = 1, ``0 <= u <= 5``, ``0 <= x <= 1``, ``u`` constant on each of
N = 100 intervals (``gym.make("ocp_envs/BatchReactor-v0", n_steps=100).unwrapped.problem``).

Ours: multiple shooting on the env's exact map with fatrop and with Ipopt, direct collocation
(Radau, degree 3, one element per interval: the anchors' scheme) with Ipopt and with fatrop,
and CMSC (the same Radau d = 3 inside each shooting interval, exact Hessian through the
implicit function theorem). Anchors, in the same run:

- a plain CasADi ``Opti`` Radau d = 3 collocation (the textbook formulation: per-interval
  Python expressions in an MX graph, the bounds on the grid states and the controls written as
  inequality constraints), solved by Ipopt;
- do-mpc's MPC (orthogonal collocation, Radau d = 3, one element per interval) with
  ``n_horizon = 100``, ``t_step = 0.01``, the same objective and bounds, one ``make_step`` per
  solve, solved by Ipopt.

Equal work. Every solver runs to the tolerance 1e-10. The anchors' rows that carry the targets
are given what they accept of ours: our Ipopt options (``baselines.ocp.solver_options``:
``mu_strategy = adaptive``, ``acceptable_tol``, ``max_iter``; ``Opti.solver`` and do-mpc's
``nlpsol_opts`` take them) and our initial guess (a simulation of the constant control
``u = 2.5`` on the grid, the collocation points interpolated between the grid states; through
``Opti.set_initial`` and do-mpc's ``opt_x_num``). Ours computes that guess inside each timed
solve; the anchors are handed it precomputed: Opti keeps it for every solve, and do-mpc's start
vector is restored before each ``make_step`` (timed, since each solve overwrites it; do-mpc's
``set_initial_guess``, which fills its structure entry by entry, runs once at build and is not
timed). The anchors as shipped (Ipopt's defaults but the tolerance, their own guesses: Opti's
zeros, do-mpc's initial state everywhere) are timed beside, without a target, so that the share
of the options in the speed-up shows.

Timing: rounds that interleave all methods (``benchmarks/harness.py``); a method's value in a
round is the median of ``--repeats`` solves, each the wall time of the whole call (``solve()``,
``opti.solve()``, ``make_step``); building is excluded for every method alike (each solver is
built once before the rounds, the build times are printed), and one untimed round warms every
method up. Ratios (anchor time over ours) per round. The NLP sizes and every method's objective
and Ipopt iterations are printed so that the rows compare equal work.

What stays ours alone, stated in the notes: the shooting rows solve the batch reactor on its
closed-form exact map, a smaller NLP than any collocation (a design advantage of the env's exact
discretisation; the sizes are printed); the fatrop rows use a structure-exploiting solver that
neither anchor is set up for (do-mpc calls Ipopt; the textbook ``Opti`` formulation is not in
stage order). What stays the anchors' own: Opti's MX graph and its bounds as constraints,
do-mpc's NLP layout (an extra copy of every interval's end state, the initial state as an
equality constraint) and its Python bookkeeping inside ``make_step``.

Targets (issue 3, issue 16): shooting with fatrop, shooting with Ipopt, collocation with Ipopt
and collocation with fatrop each at least 3x faster than each anchor at equal options, on the
median and on the worst round; the headline is our Radau collocation with Ipopt against do-mpc.
Whether it is met or not, a profile of every Ipopt method after the rounds says why: its Ipopt
iterations and how its call splits into function evaluations, the linear solver (from Ipopt's
timing statistics), the rest of Ipopt and the time outside the solver (printed, and summarised
in a note against the threshold). CMSC carries no target.

Also, unless ``--skip-sizes``, two sections that are not part of the comparison above:

- CMSC against full collocation at N = 200 and N = 1000 (exact and limited-memory Hessians): NLP
  sizes, iterations, build time, and the solve time in their own interleaved rounds
  (``--size-rounds``), one solve per method and round (after one untimed), the ratio CMSC /
  collocation per round; no target.
- Robustness at fine grids, single cold solves (not a timing comparison): ours at N = 400 and
  N = 1000 from its default guess; at N = 400 the Opti anchor as shipped (its zero guess, Ipopt's
  defaults, capped at 300 s of Ipopt wall time) and with our options and guess.

    python benchmarks/ocp_solve.py [--rounds 7] [--repeats 3] [--size-rounds 5] [--skip-sizes]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import re
import statistics
import tempfile
import time
import warnings
from collections.abc import Callable
from typing import Any

import casadi as ca
import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache  # benchmarks/

import ocp_envs  # noqa: F401  (registers the envs)
from baselines.cmsc import CMSC
from baselines.collocation import DirectCollocation
from baselines.ocp import control_guess, solver_options
from baselines.shooting import MultipleShooting

# do-mpc (an anchor) drives casadi through numpy in the legacy way and warns on an unset
# rterm; neither concerns what is measured
warnings.filterwarnings("ignore", category=FutureWarning, module="casadi")
warnings.filterwarnings("ignore", category=UserWarning, module="do_mpc")

TOL = 1e-10
P1, P2 = 1.0, 0.5
X0 = (1.0, 0.0)
D = 3  # Radau degree of every collocation here
OPTI_WALL = 300.0
"""Seconds: the cap on the fine-grid solve of the Opti anchor as shipped (Ipopt's
``max_wall_time``), so that the run stays bounded."""
QUIET = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"}
SHIPPED = {**QUIET, "ipopt.tol": TOL}
"""The anchors as shipped: Ipopt's defaults, but quiet and at the common tolerance."""
CAPPED = {**SHIPPED, "ipopt.max_wall_time": OPTI_WALL}
OURS_IPOPT = solver_options("ipopt", None, TOL)
"""Our Ipopt options, exactly as every transcription of ours gets them (handed to the anchors)."""
SIZES = (200, 1000)
"""Grids of the size study (CMSC against full collocation)."""
FINE = (400, 1000)
"""Grids of the robustness check (the Opti anchor on the first only)."""
HEADLINE = ("ours: collocation radau3/ipopt", "anchor: do-mpc (our options, guess)")


def problem(n: int):
    return gym.make("ocp_envs/BatchReactor-v0", n_steps=n).unwrapped.problem


def _rhs(x, u):
    a = P1 * u + P2 * u**2
    return ca.vertcat(-a * x[0], P1 * u * x[0])


def our_guess(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Our collocation's initial guess on N = ``n``: grid states ``(n + 1, 2)``, collocation
    states ``(n, D, 2)``, controls ``(n, 1)`` (what ``DirectCollocation.solve`` starts from)."""
    tr = DirectCollocation(problem(n), solver="ipopt")
    u = np.tile(control_guess(tr.problem), (n, 1))
    w0 = tr.guess_from_controls(u)
    b = tr.nlp_builder
    return b.extract("x", w0), b.extract("xc", w0).reshape(n, D, 2), b.extract("u", w0)


class OptiCollocation:
    """The anchor: Radau d = 3 collocation written directly with ``casadi.Opti``.

    ``options``: the solver options (default: as shipped); ``guess``: :func:`our_guess`'s
    arrays (default: Opti's zeros)."""

    def __init__(self, n: int, options: dict | None = None, guess=None):
        tau = ca.collocation_points(D, "radau")
        C, Dc, _ = ca.collocation_coeff(tau)
        h = 1.0 / n
        opti = ca.Opti()
        X = opti.variable(2, n + 1)
        U = opti.variable(1, n)
        Xcs = []
        opti.subject_to(X[:, 0] == ca.DM(X0))
        for k in range(n):
            Xc = opti.variable(2, D)
            Xcs.append(Xc)
            Z = ca.horzcat(X[:, k], Xc)
            for j in range(D):
                opti.subject_to(Z @ C[:, j] == h * _rhs(Xc[:, j], U[k]))
            opti.subject_to(X[:, k + 1] == Z @ Dc)
            opti.subject_to(opti.bounded(0, U[k], 5))
        opti.subject_to(opti.bounded(0, ca.vec(X), 1))
        opti.minimize(-X[1, n])
        self.opti, self.X, self.U, self.Xcs = opti, X, U, Xcs
        self.options = dict(SHIPPED if options is None else options)
        self.set_options(self.options)
        if guess is not None:  # kept by Opti for every later solve (no automatic warm start)
            xs, xc, u = guess
            opti.set_initial(X, xs.T)
            opti.set_initial(U, u.T)
            for k, Xc in enumerate(Xcs):
                opti.set_initial(Xc, xc[k].T)
        self.nlp_size = {"variables": opti.nx, "constraints": opti.ng}

    def set_options(self, options: dict) -> None:
        self.opti.solver("ipopt", dict(options))

    def solve(self) -> tuple[float, str, int, dict]:
        try:
            sol = self.opti.solve()
        except RuntimeError:  # Opti raises on any non-success; keep the status
            st = self.opti.stats()
            return math.nan, st.get("return_status", "error"), st.get("iter_count", -1), st
        st = sol.stats()
        return float(sol.value(self.X[1, -1])), st["return_status"], st["iter_count"], st


class DompcCollocation:
    """The anchor: do-mpc's MPC on the same problem, horizon = the whole batch.

    ``options``: ``nlpsol_opts`` (default: as shipped); ``guess``: :func:`our_guess`'s arrays
    (default: do-mpc's own, the initial state at every point)."""

    def __init__(self, n: int, options: dict | None = None, guess=None):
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
        mpc.settings.collocation_deg = D
        mpc.settings.collocation_ni = 1
        mpc.settings.store_full_solution = False
        mpc.settings.nlpsol_opts = dict(SHIPPED if options is None else options)
        mpc.set_objective(mterm=-x2, lterm=ca.DM(0))
        mpc.bounds["lower", "_u", "u"] = 0.0
        mpc.bounds["upper", "_u", "u"] = 5.0
        for name in ("x1", "x2"):
            mpc.bounds["lower", "_x", name] = 0.0
            mpc.bounds["upper", "_x", name] = 1.0
        with contextlib.redirect_stdout(io.StringIO()):
            mpc.setup()
        self.mpc = mpc
        self.options = dict(mpc.settings.nlpsol_opts)
        self.nlp_size = {"variables": mpc.nlp["x"].numel(), "constraints": mpc.nlp["g"].numel()}
        mpc.x0 = np.array(X0)
        mpc.u0 = np.zeros(1)
        mpc.set_initial_guess()  # do-mpc's own guess: the initial state at every point
        if guess is not None:
            # do-mpc's layout: _x[k, 0, -1] is the grid state k; _x[k + 1, 0, :D] the
            # collocation states of interval k, _x[k + 1, 0, D] its end state (a copy of the
            # grid state k + 1); _x[0, 0, :-1] are unused (left at the initial state)
            xs, xc, uu = guess
            g = mpc.opt_x_num
            for k in range(n + 1):
                g["_x", k, 0, -1] = xs[k]
            for k in range(n):
                for j in range(D):
                    g["_x", k + 1, 0, j] = xc[k, j]
                g["_x", k + 1, 0, D] = xs[k + 1]
                g["_u", k, 0] = uu[k]
        self.guess = ca.DM(mpc.opt_x_num.cat)
        """The starting point of every solve (restored before each: do-mpc overwrites it with
        its solution)."""

    def set_options(self, options: dict) -> None:
        """Swap the solver for one on do-mpc's own NLP with ``options``."""
        self.mpc.S = ca.nlpsol("S", "ipopt", self.mpc.nlp, dict(options))

    def solve(self) -> tuple[float, str, int, dict]:
        mpc = self.mpc
        mpc.reset_history()  # else its data grows with every solve
        mpc.opt_x_num.master = ca.DM(self.guess)  # cold: from the same start every time
        mpc.make_step(np.array(X0).reshape(-1, 1))
        st = mpc.solver_stats
        x2f = float(mpc.opt_x_num["_x", -1, 0, -1][1])  # last interval, end point
        return x2f, st["return_status"], st["iter_count"], st


class Ours:
    """One of our transcriptions behind the anchors' ``solve()`` interface; ``make(options)``
    builds it with ``options`` over our defaults."""

    def __init__(self, make: Callable[[dict], Any]):
        self.make = make
        self.options: dict = {}
        self.tr = make(self.options)
        self.nlp_size = dict(self.tr.nlp_size)

    def set_options(self, options: dict) -> None:
        """Rebuild with ``options`` over our defaults."""
        self.tr = self.make(options)

    def solve(self) -> tuple[float, str, int, dict]:
        s = self.tr.solve()
        return s.objective, s.status, s.iterations, s.stats


def _timed_build(make: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    obj = make()
    return obj, time.perf_counter() - t0


def _repeat(obj, repeats: int, last: dict, name: str) -> Callable[[], float]:
    """The callable of one method: the median of ``repeats`` solves, in ms (the last solve's
    objective, status, iterations kept in ``last[name]``)."""

    def run() -> float:
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            out = obj.solve()
            times.append(time.perf_counter() - t0)
        last[name] = out
        return 1e3 * statistics.median(times)

    return run


# ---- profile of one Ipopt solve ---------------------------------------------------------------
_TIMING = re.compile(r"^\s*([A-Za-z][\w ]*?)\.*:\s+[-\d.]+ \(sys:\s+[-\d.]+ wall:\s+([-\d.]+)\)")
LINEAR = (
    "LinearSystemScaling",
    "LinearSystemSymbolicFactorization",
    "LinearSystemFactorization",
    "LinearSystemBackSolve",
    "LinearSystemStructureConverter",
)
"""Ipopt's timing-statistics lines that are the linear solver's work."""


def timing_options(path: str) -> dict:
    """Options added for the solve that writes Ipopt's timing statistics into ``path``."""
    return {
        "ipopt.print_timing_statistics": "yes",
        "ipopt.output_file": path,
        "ipopt.file_print_level": 3,
    }


def ipopt_timing(obj, options: dict) -> dict[str, float]:
    """Ipopt's timing statistics (wall seconds by name, 1 ms resolution) of one solve of
    ``obj`` with ``options``."""
    fd, path = tempfile.mkstemp(suffix=".ipopt.txt")
    os.close(fd)
    walls: dict[str, float] = {}
    try:
        obj.set_options({**options, **timing_options(path)})
        obj.solve()
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                m = _TIMING.match(line)
                if m:
                    walls[m.group(1).strip()] = float(m.group(2))
    finally:
        os.unlink(path)
    return walls


def profile(obj, options: dict, repeats: int) -> dict[str, Any]:
    """Where a solve of ``obj`` with ``options`` spends its time, in ms: the medians over
    ``repeats`` solves (after one untimed) of the call's wall time, the solver's (CasADi's
    ``t_wall_total``), its function evaluations (``t_wall_nlp_*``) and the time outside the
    solver; the linear solver's share from Ipopt's timing statistics of one more solve; the rest
    of the solver is what remains. With Ipopt's iterations."""
    obj.set_options({**options, "record_time": True})
    obj.solve()
    calls, solvers, evals = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        J, status, iters, st = obj.solve()
        calls.append(time.perf_counter() - t0)
        solvers.append(float(st.get("t_wall_total", math.nan)))
        evals.append(sum(float(v) for k, v in st.items() if k.startswith("t_wall_nlp_")))
    call, solver, ev = (1e3 * statistics.median(v) for v in (calls, solvers, evals))
    walls = ipopt_timing(obj, options)
    linear = 1e3 * sum(walls.get(k, 0.0) for k in LINEAR)
    return {
        "J": J,
        "status": status,
        "iterations": iters,
        "call": call,
        "solver": solver,
        "evals": ev,
        "linear": linear,
        "rest": solver - ev - linear,
        "outside": call - solver,
    }


def headline_note(
    target_met: bool, r_eq: Series, r_shipped: Series | None, prof: dict[str, dict]
) -> str:
    """The explanation of the headline target from what this run measured."""
    ours, anchor = (prof.get(k) for k in HEADLINE)
    if ours is None or anchor is None:
        return "headline: no profile (a method was unavailable)"
    verdict = "met" if target_met else "not met on the median or on the worst round"
    text = (
        f"Headline, our collocation + Ipopt at least 3x do-mpc at equal options: {verdict} "
        f"({r_eq.fmt('.2f')}). Profile (ours / do-mpc): "
        f"{ours['iterations']} / {anchor['iterations']} Ipopt iterations, "
        f"{ours['call']:.1f} / {anchor['call']:.1f} ms per call, of which function evaluations "
        f"{ours['evals']:.1f} / {anchor['evals']:.1f} ms, the linear solver "
        f"{ours['linear']:.1f} / {anchor['linear']:.1f} ms, the rest of Ipopt "
        f"{ours['rest']:.1f} / {anchor['rest']:.1f} ms, outside the solver "
        f"{ours['outside']:.1f} / {anchor['outside']:.1f} ms."
    )
    if not target_met:
        floor = ours["linear"] + ours["rest"]
        if floor > anchor["call"] / 3:
            text += (
                f" Both are SX graphs of the same Radau scheme solved by the same Ipopt with the "
                f"same options from the same guess, so Ipopt's own work (linear solver and the "
                f"rest) is a floor both share: on our NLP alone it takes {floor:.1f} ms, more "
                f"than a third of do-mpc's whole call ({anchor['call'] / 3:.1f} ms), so no "
                f"saving in the function evaluations or around the solver can reach 3x with "
                f"Ipopt; our fatrop rows are where collocation goes faster."
            )
        else:
            text += (
                f" Ipopt's own work on our NLP ({floor:.1f} ms) is below a third of do-mpc's "
                f"call ({anchor['call'] / 3:.1f} ms): the gap lies in the function evaluations "
                f"and the time around the solver shown above."
            )
    if r_shipped is not None:
        text += (
            f" Against do-mpc as shipped (Ipopt's defaults, its own guess: "
            f"{prof.get('anchor: do-mpc (as shipped)', {}).get('iterations', '?')} iterations) "
            f"the ratio is {r_shipped.fmt('.2f')}: the difference between the two do-mpc rows "
            f"is Ipopt's options and the guess, which do-mpc accepts."
        )
    return text


# ---- the sections -----------------------------------------------------------------------------
def main_comparison(args, rep: Report) -> None:
    n = 100
    pr = problem(n)
    guess = our_guess(n)
    makers: dict[str, Callable[[], Any]] = {
        "anchor: Opti (our options, guess)": lambda: OptiCollocation(n, OURS_IPOPT, guess),
        "anchor: do-mpc (our options, guess)": lambda: DompcCollocation(n, OURS_IPOPT, guess),
        "anchor: Opti (as shipped)": lambda: OptiCollocation(n),
        "anchor: do-mpc (as shipped)": lambda: DompcCollocation(n),
        "ours: shooting (exact map)/fatrop": lambda: Ours(
            lambda o: MultipleShooting(pr, solver="fatrop", solver_options=o)
        ),
        "ours: shooting (exact map)/ipopt": lambda: Ours(
            lambda o: MultipleShooting(pr, solver="ipopt", solver_options=o)
        ),
        "ours: collocation radau3/ipopt": lambda: Ours(
            lambda o: DirectCollocation(pr, solver="ipopt", solver_options=o)
        ),
        "ours: collocation radau3/fatrop": lambda: Ours(
            lambda o: DirectCollocation(pr, solver="fatrop", solver_options=o)
        ),
        "ours: cmsc radau3 exact-hessian/ipopt": lambda: Ours(
            lambda o: CMSC(pr, solver="ipopt", solver_options=o)
        ),
    }
    objs: dict[str, Any] = {}
    builds: dict[str, float] = {}
    for label, make in makers.items():
        try:
            objs[label], builds[label] = _timed_build(make)
        except Exception as exc:  # an anchor missing (do-mpc not installed): report, go on
            print(f"{label}: unavailable: {type(exc).__name__}: {exc}")
    print(
        f"batch reactor, N = {n} piecewise-constant controls, tol {TOL:g}; {args.rounds} "
        f"interleaved rounds, each method per round the median of {args.repeats} cold solves "
        f"(after one untimed round); build excluded for all"
    )
    last: dict[str, tuple] = {}
    got = interleave(
        {k: _repeat(o, args.repeats, last, k) for k, o in objs.items()},
        args.rounds,
        warmup=1,
        unit="ms",
    )
    print(
        f"\n{'method':40s} {'vars':>5s} {'cons':>5s} {'build s':>8s} {'iter':>5s}  "
        f"{'J = x2(tf)':>14s} status"
    )
    for label, o in objs.items():
        J, status, iters, _ = last[label]
        sz = o.nlp_size
        print(
            f"{label:40s} {sz['variables']:5d} {sz['constraints']:5d} {builds[label]:8.3f} "
            f"{iters:5d}  {J:14.10f} {status}"
        )
    print()
    times = {k: rep.add(Series(f"{k}: solve time", s.values, "ms")) for k, s in got.items()}
    equal = [k for k in times if k.startswith("anchor") and "our options" in k]
    shipped = [k for k in times if k.startswith("anchor") and "as shipped" in k]
    ours = [k for k in times if k.startswith("ours")]
    ratios: dict[tuple[str, str], Series] = {}
    for o in ours:
        for a in equal:
            ratios[o, a] = rep.add(ratio(times[a], times[o], f"{a} / {o}"), spec=".3g")
    for a in shipped:
        if HEADLINE[0] in times:
            o = HEADLINE[0]
            ratios[o, a] = rep.add(ratio(times[a], times[o], f"{a} / {o}"), spec=".3g")
    print()
    targets = {}
    for o in ours:
        if "cmsc" in o:
            continue  # no target: see the size study
        for a in equal:
            claim = f"{o.split(': ')[1]} at least 3x {a.split(': ')[1]}" + (
                " (headline)" if (o, a) == HEADLINE else ""
            )
            targets[o, a] = rep.target(claim, ratios[o, a], 3.0)

    # what each row is given, and what stays different
    sizes = {k: o.nlp_size for k, o in objs.items()}
    coll = sizes.get("ours: collocation radau3/ipopt")
    shoot = sizes.get("ours: shooting (exact map)/ipopt")
    if coll and shoot:
        rep.note(
            f"Design advantage of the shooting rows: they solve the batch reactor on its "
            f"closed-form exact map, an NLP of {shoot['variables']} variables and "
            f"{shoot['constraints']} constraints against our Radau collocation's "
            f"{coll['variables']} / {coll['constraints']}"
            + "".join(
                f", {k.split(': ')[1]}'s {sizes[k]['variables']} / {sizes[k]['constraints']}"
                for k in equal
            )
            + "."
        )
    rep.note(
        "Options: every Ipopt row of ours and the anchors' rows marked 'our options, guess' run "
        "the same Ipopt options (" + ", ".join(f"{k}={v}" for k, v in OURS_IPOPT.items()) + ") "
        f"from the same initial guess (RK4 simulation of u = {control_guess(pr)[0]:g}, "
        "collocation points interpolated); the 'as shipped' rows run Ipopt's defaults but "
        "tol and their own guesses. Ours computes its guess inside each timed solve, the "
        "anchors get it precomputed. The fatrop rows (fatrop.tol = tol) use a solver the "
        "anchors are not set up for."
    )
    rep.note(
        "What stays different, the anchors' own formulations: Opti's NLP is an MX graph with "
        "the bounds on grid states and controls as inequality constraints; do-mpc's NLP keeps "
        "an extra copy of every interval's end state and the initial state as an equality "
        "constraint, and its make_step does Python bookkeeping around the solver (counted in "
        "its time, as ours counts its guess and solution extraction)."
    )

    # profile of one solve of every Ipopt method (why the headline is or is not met)
    prof = {
        label: profile(o, o.options, args.repeats)
        for label, o in objs.items()
        if "ipopt" in label or label.startswith("anchor")
    }
    print(
        f"\nprofile of every Ipopt method (ms; medians of {args.repeats} solves, the linear "
        f"solver from Ipopt's timing statistics of one more):\n  {'':40s} {'iter':>5s} "
        f"{'call':>7s} {'solver':>7s} {'f evals':>7s} {'linear':>7s} {'rest':>7s} "
        f"{'outside':>7s}"
    )
    for label, p in prof.items():
        print(
            f"  {label:40s} {p['iterations']:5d} {p['call']:7.2f} {p['solver']:7.2f} "
            f"{p['evals']:7.2f} {p['linear']:7.2f} {p['rest']:7.2f} {p['outside']:7.2f}"
        )
    if HEADLINE in targets:
        t = targets[HEADLINE]
        rep.note(
            headline_note(
                t.median_met and t.worst_met,
                t.series,
                ratios.get((HEADLINE[0], "anchor: do-mpc (as shipped)")),
                prof,
            )
        )


def _single(tr, last: dict, name: str) -> Callable[[], float]:
    """The callable of one method of the size study: one solve, in ms (kept in
    ``last[name]``)."""

    def run() -> float:
        t0 = time.perf_counter()
        last[name] = tr.solve()
        return 1e3 * (time.perf_counter() - t0)

    return run


def size_study(args, rep: Report) -> None:
    print(
        "\nCMSC vs. full collocation (radau d = 3, ipopt): not part of the comparison above; "
        f"{args.size_rounds} interleaved rounds, one solve per method and round (after one "
        "untimed)"
    )
    print(
        f"{'N':>5s} {'method':34s} {'vars':>6s} {'cons':>6s} {'iter':>5s} {'build s':>8s}  "
        f"{'J':>14s} status"
    )
    for N in SIZES:
        prN = problem(N)
        makers = {
            "collocation": lambda p=prN: DirectCollocation(p, solver="ipopt"),
            "cmsc": lambda p=prN: CMSC(p, solver="ipopt"),
            "cmsc (limited-memory Hessian)": lambda p=prN: CMSC(
                p, solver="ipopt", hessian="limited-memory"
            ),
        }
        built = {k: _timed_build(m) for k, m in makers.items()}
        last: dict[str, Any] = {}

        got = interleave(
            {k: _single(tr, last, k) for k, (tr, _) in built.items()},
            args.size_rounds,
            warmup=0,
            unit="ms",
        )
        for k, (tr, t_build) in built.items():
            s, sz = last[k], tr.nlp_size
            print(
                f"{N:5d} {k:34s} {sz['variables']:6d} {sz['constraints']:6d} "
                f"{s.iterations:5d} {t_build:8.3f}  {s.objective:14.10f} {s.status}"
            )
        t = {k: rep.add(Series(f"N={N} {k}: solve time", v.values, "ms")) for k, v in got.items()}
        for k in ("cmsc", "cmsc (limited-memory Hessian)"):
            rep.add(ratio(t[k], t["collocation"], f"N={N} {k} / collocation"))


def fine_grids(rep: Report) -> None:
    print(
        "\nrobustness at fine grids, single cold solves (not a timing comparison; ours from its "
        "default guess):"
    )
    lines = []
    for N in FINE:
        prN = problem(N)
        cases: list[tuple[str, Callable[[], Any]]] = [
            (
                "ours: collocation/ipopt",
                lambda p=prN: Ours(lambda o: DirectCollocation(p, solver="ipopt")),
            ),
            (
                "ours: shooting/fatrop",
                lambda p=prN: Ours(lambda o: MultipleShooting(p, solver="fatrop")),
            ),
        ]
        if N == FINE[0]:
            cases += [
                (
                    "anchor: Opti as shipped (zero guess)",
                    lambda m=N: OptiCollocation(m, CAPPED),
                ),
                (
                    "anchor: Opti (our options, guess)",
                    lambda m=N: OptiCollocation(m, OURS_IPOPT, our_guess(m)),
                ),
            ]
        for label, make in cases:
            obj, t_build = _timed_build(make)
            t0 = time.perf_counter()
            J, status, iters, _ = obj.solve()
            t = time.perf_counter() - t0
            line = (
                f"N = {N:4d} {label:38s} {status:26s} iter {iters:5d}  J = {J:.10f} "
                f"({t_build:.2f} s build, {t * 1e3:.0f} ms solve)"
            )
            print("  " + line, flush=True)
            lines.append(f"N = {N} {label}: {status}, {iters} iterations, {t:.3g} s")
    rep.note("Robustness at fine grids (single cold solves): " + "; ".join(lines) + ".")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--repeats", type=int, default=3, help="solves per method and round")
    ap.add_argument("--size-rounds", type=int, default=5, help="rounds of the size study")
    ap.add_argument("--skip-sizes", action="store_true")
    args = ap.parse_args()
    if args.repeats < 1 or args.rounds < 1 or args.size_rounds < 1:
        ap.error("--rounds, --repeats and --size-rounds must be >= 1")
    use_local_cache("ocp_solve")
    rep = Report("ocp_solve")
    main_comparison(args, rep)
    if not args.skip_sizes:
        size_study(args, rep)
        fine_grids(rep)
    rep.emit()


if __name__ == "__main__":
    main()
