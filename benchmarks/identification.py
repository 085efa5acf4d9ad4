"""Parameter identification: multiple shooting + Gauss-Newton against single shooting + LM.

Ours: Bock's multiple shooting with a generalised Gauss-Newton method (``ms-gn``,
``baselines.identification``); anchor: single shooting with ``scipy.optimize.least_squares``
(``method="lm"``, MINPACK, exact Jacobian; ``ss-lm``); beside them the augmented EKF's one pass
over the record (``ekf``). Equal work: all three run on the same noisy experiment (seed 0) from
the same initial guess (the nominal values), and both iterative methods stop on the same test,
the relative step ``tol = 1e-8`` (MINPACK's ``xtol``; its ``ftol`` and ``gtol`` at their floor,
so that the step test decides for both). Both compile their residual and sensitivity functions
to C (``jit=None``) or, in a ``:vm`` case, neither (CasADi's virtual machine). Build: the C
libraries are compiled by one untimed warm-up call of each method into the benchmark-local
cache, emptied at the start; every timed call then builds its CasADi functions and loads its
library from that cache (the estimators' own ``wall_time``, the same for all three). The three
are interleaved round by round (``benchmarks/harness.py``) and the wall-time ratio
``ss-lm / ms-gn`` is taken per round.

What differs by design, for and against ours: multiple shooting evaluates its intervals on two
threads (single shooting's one simulation cannot be split), and it differentiates every
interval with respect to its node state as well as the unknowns (``nx + n_theta`` forward
directions per evaluation against single shooting's ``n_theta``). Its claimed advantage is a
larger basin of convergence from poor guesses, which this benchmark does not time: the errors
and basins are the identification leaderboard's (``ocp-envs identification-leaderboard``);
``--results DIR`` prints them from its stored results (not measured by this run).

Cases (``--cases``): the truck's damper experiment compiled and in the virtual machine, the
robot's payload-inertia experiment compiled.

Target: multiple shooting's wall time at least 3x below single shooting's at equal tolerance
(issue 13), in every case.

    .venv/bin/python benchmarks/identification.py [--cases truck:jit,truck:vm,manutec_r3:jit]
        [--rounds 7] [--results leaderboards/identification/results]
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from harness import Report, Series, interleave, ratio, use_local_cache

from baselines.identification import identify
from ocp_envs.identification import EXPERIMENTS, identification_data

METHODS = ("ms-gn", "ss-lm", "ekf")
TOL = 1e-8
"""The relative step tolerance of both iterative methods."""


def run_case(rep: Report, experiment: str, mode: str, seed: int, rounds: int) -> None:
    """The three methods interleaved on one experiment (see the module docstring)."""
    data = identification_data(experiment, seed)
    jit = None if mode == "jit" else False
    opts = {"ms-gn": {"jit": jit, "tol": TOL}, "ss-lm": {"jit": jit, "tol": TOL}, "ekf": {}}
    iters: dict[str, list[int]] = {m: [] for m in METHODS}
    failed: dict[str, set[str]] = {m: set() for m in METHODS}

    def call(m: str) -> float:
        res = identify(data, m, **opts[m])
        iters[m].append(res.iterations)
        if not res.success:
            failed[m].add(res.message)
        return res.wall_time

    got = interleave({m: (lambda m=m: call(m)) for m in METHODS}, rounds, warmup=1)
    nx, nt = data.model.nx, len(data.unknowns)
    label = f"{data.name} ({'compiled C' if mode == 'jit' else 'VM'})"
    print(
        f"{label}, seed {seed}: {data.n_samples} samples, {nx} states, {nt} unknowns, "
        f"{rounds} rounds; sensitivity directions per evaluation: ms-gn {nx + nt}, ss-lm {nt}",
        flush=True,
    )
    series = {m: rep.add(Series(f"{label}: {m}", got[m].values)) for m in METHODS}
    for m in METHODS:
        rep.add(Series(f"{label}: {m} iterations", [float(i) for i in iters[m]], "it"))
        if failed[m]:
            rep.note(f"{label}: {m} did not stop successfully: {'; '.join(sorted(failed[m]))}")
    r = rep.add(ratio(series["ss-lm"], series["ms-gn"], f"{label}: ss-lm / ms-gn wall time"))
    rep.target(
        f"{label}: multiple shooting at least 3x faster than single shooting (issue 13)", r, 3.0
    )


def print_results(path: str) -> None:
    """The identification leaderboard's errors and basins, from its stored results."""
    rows = [json.loads(p.read_text()) for p in sorted(Path(path).glob("*.json"))]
    med = statistics.median
    print(
        f"\nstored identification leaderboard results ({path}; not measured by this run)\n"
        "experiment | method | max rel. error (median of seeds) | noise-free | basin 50 % "
        "| basin 80 %"
    )
    for exp in sorted({r["experiment_name"] for r in rows}):
        for m in METHODS:
            mr = [r for r in rows if r["experiment_name"] == exp and r["method"] == m]
            fits = [r["max_relative_error"] for r in mr if r["kind"] == "fit"]
            nf = [r["max_relative_error"] for r in mr if r["kind"] == "noise-free"]
            b = {
                r["spread"]: f"{r['converged']}/{r['guesses']}" for r in mr if r["kind"] == "basin"
            }
            if fits:
                print(
                    f"{exp} | {m} | {med(fits):.2e} | {nf[0] if nf else float('nan'):.1e} | "
                    f"{b.get(0.5, '-')} | {b.get(0.8, '-')}"
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--cases",
        default="truck:jit,truck:vm,manutec_r3:jit",
        help="comma-separated EXPERIMENT:MODE, MODE jit (compiled C) or vm",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--results", help="identification leaderboard results to tabulate")
    args = ap.parse_args()
    cases = []
    for case in args.cases.split(","):
        exp, _, mode = case.partition(":")
        if exp not in EXPERIMENTS or mode not in ("jit", "vm"):
            raise SystemExit(
                f"--cases: {case!r} must be EXPERIMENT:MODE with EXPERIMENT one of "
                f"{', '.join(EXPERIMENTS)} and MODE jit or vm"
            )
        cases.append((exp, mode))
    use_local_cache("identification")
    rep = Report("identification")
    for exp, mode in cases:
        run_case(rep, exp, mode, args.seed, args.rounds)
    rep.note(
        "ms-gn evaluates its intervals on two threads (an advantage single shooting cannot "
        "take); it also computes nx + n_theta sensitivity directions per interval against "
        "single shooting's n_theta"
    )
    if args.results:
        print_results(args.results)
    rep.emit()


if __name__ == "__main__":
    main()
