"""`ocp-envs solve`: every env's certified optimum, time and iteration limits.

Not a comparison: each case is the command line ``ocp-envs solve ENV --arg ... --quiet
--time-limit T`` run as its own process with an empty cache of its own (a folder of the
benchmark-local cache, emptied before every call: every NLP is built and every C library the
solve compiles is compiled, each time), and the benchmark records the wall time of the whole
command, its exit status, its J*, the iterations it reports and its status line. The cases are
called in the harness's interleaved order (``benchmarks/harness.py``), once per round, with no
warm-up (a warm-up would only fill a cache that every call empties). A round costs minutes
(every env's solve, one after the other), so the default is one round; ``--rounds`` adds
more.

- Leaderboard cases: every registered env at its defaults, ``ocp-envs solve ENV`` with no
  ``--arg`` (the leaderboard scores ``gym.make(id)``: the rig's sine at 1 s, the seismic record
  at 2 s, the truck at 1 s with one RK4 substep, ...).
- Longer cases (``--no-extra`` skips them): the long configurations of the registered ids,
  the rig's sine and its 10 ms variant over the seed's 5 s (``duration=5.0``), the seismic
  record at 10 s (``duration=10.0``; it stopped at the time limit when it was the default), the
  truck over 5 s at 15 substeps (``duration=5.0, substeps=15``, its former default) and at 1
  substep (``duration=5.0``); and the sine at ``duration=0.2``, the robot with a 15 kg payload
  (infeasible), the batch reactor with ``p1=1e300`` (not certified, with the reason).

The project's limits: ``--time-limit`` bounds the whole solve, checks included (the main solve
may use 75 % of it, the checks the rest; the transcriptions' Ipopt solves stop themselves, the
rig's iteration cap is sized from a timing probe), and the solve runs in a child process that is
killed at the limit plus a grace of max(10 s, 10 % of the limit) if a phase cannot stop by
itself. ``--max-iter N`` passes the iteration limit of each optimisation solve to every case
(default: none, the solvers' own).

Targets: at its defaults every env certified (exit status 0) in under 2 minutes on 2 cores
(issue 9, section 4); every longer case returns within the time limit plus
its grace; with ``--max-iter N``, every case's main solve at most ``N`` iterations.

    .venv/bin/python benchmarks/solve_all.py [--time-limit 120] [--max-iter N] [--rounds 1]
        [--no-extra] [--envs ID,...]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from harness import Report, Series, interleave, use_local_cache

from ocp_envs.registry import env_ids

EXTRA: tuple[tuple[str, dict], ...] = (
    ("ocp_envs/HydraulicRigSine-v0", {"duration": 5.0}),
    ("ocp_envs/HydraulicRigSine10ms-v0", {"duration": 5.0}),
    ("ocp_envs/HydraulicRigSine-v0", {"duration": 0.2}),
    ("ocp_envs/HydraulicRigSeismic-v0", {"duration": 10.0}),
    ("ocp_envs/TruckRideComfort-v0", {"duration": 5.0}),
    ("ocp_envs/TruckRideComfort-v0", {"duration": 5.0, "substeps": 15}),
    ("ocp_envs/ManutecR3MinEnergy-v0", {"payload": 15}),
    ("ocp_envs/BatchReactor-v0", {"p1": 1e300}),
)
"""The longer cases: the long configurations of the registered ids (the literature 5 s sine,
the 10 s seismic record, the truck's former default 5 s at 15 substeps) and the edge cases."""
LEADERBOARD_LIMIT = 120.0
"""Seconds: the target of every leaderboard case (issue 9), whatever ``--time-limit`` is."""


def grace(time_limit: float) -> float:
    """The grace after the limit at which ``ocp-envs solve`` kills its child process."""
    return max(10.0, 0.1 * time_limit)


def command() -> list[str]:
    exe = Path(sys.executable).with_name("ocp-envs")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "leaderboards.cli"]


def run_case(
    env_id: str, kwargs: dict, time_limit: float, max_iter: int | None, cache: Path
) -> dict:
    """One ``ocp-envs solve`` with an emptied ``cache``: wall time, exit status, J*,
    iterations, status."""
    args = [f"{k}={json.dumps(v)}" for k, v in kwargs.items()]
    argv = [*command(), "solve", env_id, "--quiet", "--time-limit", f"{time_limit:g}"]
    if max_iter is not None:
        argv += ["--max-iter", str(max_iter)]
    for a in args:
        argv += ["--arg", a]
    shutil.rmtree(cache, ignore_errors=True)
    cache.mkdir(parents=True)
    try:
        t0 = time.perf_counter()
        proc = subprocess.run(
            argv, capture_output=True, text=True, env={**os.environ, "OCP_ENVS_CACHE": str(cache)}
        )
        seconds = time.perf_counter() - t0
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    lines = proc.stdout.splitlines()
    status = next((ln[len("status: ") :] for ln in lines if ln.startswith("status: ")), "")
    head = lines[0] if lines else ""
    j = head.split("J* = ")[1].split(" ")[0] if "J* = " in head else "-"
    it = re.search(r"; (\d+) it, [0-9.]+ s\)$", head)
    if not status:
        status = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
    return {
        "seconds": seconds,
        "rc": proc.returncode,
        "J": j,
        "iterations": float(it.group(1)) if it else math.nan,
        "status": status,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--max-iter", type=int, help="iteration limit of each solve (default: none)")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--no-extra", action="store_true", help="only the defaults of every id")
    ap.add_argument("--envs", default="", help="comma-separated env ids (default: all)")
    opts = ap.parse_args()
    root = use_local_cache("solve_all")
    rep = Report("solve_all")
    envs = [e for e in opts.envs.split(",") if e] or list(env_ids())
    unknown = sorted(set(envs) - set(env_ids()))
    if unknown:
        raise SystemExit(f"--envs: unknown env id(s) {unknown}")
    cases: list[tuple[str, dict, str]] = [(e, {}, "leaderboard") for e in envs]  # defaults
    if not opts.no_extra:
        cases += [(e, kw, "longer") for e, kw in EXTRA if e in envs]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"ocp-envs solve, an emptied cache per call, --time-limit {opts.time_limit:g}; "
        f"{os.cpu_count()} cores, load {load:.1f} at start",
        flush=True,
    )

    runs: dict[str, list[dict]] = {}

    def call(name: str, env_id: str, kwargs: dict, i: int) -> float:
        r = run_case(env_id, kwargs, opts.time_limit, opts.max_iter, root / f"case{i}")
        runs.setdefault(name, []).append(r)
        print(f"  ... {name}: {r['seconds']:.1f} s, exit {r['rc']}, {r['status']}", flush=True)
        return r["seconds"]

    names = []
    for i, (env_id, kwargs, kind) in enumerate(cases):
        args = "".join(f" {k}={json.dumps(v)}" for k, v in kwargs.items())
        names.append((f"{kind} {env_id.split('/')[-1]}{args}", env_id, kwargs, kind, i))
    got = interleave(
        {n: (lambda n=n, e=e, kw=kw, i=i: call(n, e, kw, i)) for n, e, kw, _, i in names},
        opts.rounds,
        warmup=0,
    )

    print(f"{'case':<52}{'wall s':>8}{'exit':>5}{'it':>6}  {'J*':<16}status")
    for n, *_ in names:
        for r in runs[n]:
            print(
                f"{n:<52}{r['seconds']:8.1f}{r['rc']:5d}{r['iterations']:6.0f}  {r['J']:<16}"
                f"{r['status']}"
            )
    limit = opts.time_limit + grace(opts.time_limit)
    for n, _, _, kind, _ in names:
        wall = rep.add(Series(f"{n}: wall time", got[n].values), spec=".3g")
        rc = rep.add(Series(f"{n}: exit status", [float(r["rc"]) for r in runs[n]], ""), spec="g")
        its = [r["iterations"] for r in runs[n]]
        if not any(math.isnan(v) for v in its):
            it = rep.add(Series(f"{n}: iterations", its, "it"), spec="g")
            if opts.max_iter is not None:
                rep.target(f"{n}: within --max-iter {opts.max_iter}", it, opts.max_iter, "<=")
        if kind == "leaderboard":
            rep.target(f"{n}: certified (exit status 0)", rc, 0.0, "<=")
            rep.target(f"{n}: solved in under 2 minutes (issue 9)", wall, LEADERBOARD_LIMIT, "<=")
        else:
            rep.target(
                f"{n}: returns within the time limit {opts.time_limit:g} s plus its grace",
                wall,
                limit,
                "<=",
            )
    for n, *_ in names:
        statuses = sorted({f"exit {r['rc']}, J* {r['J']}: {r['status']}" for r in runs[n]})
        rep.note(f"{n}: {'; '.join(statuses)}")
    rep.emit()


if __name__ == "__main__":
    main()
