"""Manutec r3 OCP solves: our DirectCollocation against a plain casadi.Opti collocation

Both methods solve the same two problems of the robot (docs/models/manutec_r3.md) on the
closed-form dynamics: minimum time and minimum energy from rest at the start to rest at the
target, Radau collocation of degree 3 on ``--n`` intervals (the same ``N`` for both),
piecewise-constant voltages, Ipopt with an exact Hessian.

- Ours: :class:`~baselines.collocation.DirectCollocation` (``baselines.manutec_r3.transcription``,
  the NLP in CasADi SX, built once and re-solved).
- The anchor: the same collocation written plainly with ``casadi.Opti`` (MX, the acceleration
  function mapped over the collocation points), :func:`opti_collocation` /
  :class:`OptiCollocation` below.
- Equal work: the same grid, the same Ipopt options (ours' defaults, given to the anchor as they
  are: tolerance, acceptable tolerance, iteration cap, ``mu_strategy`` adaptive) and the same
  starting point (ours' primal guess, copied into the anchor's variables: for minimum energy the
  smooth rest-to-rest profile, for minimum time the simulation of a constant feasible voltage,
  both with the first and last grid state at rest at the start and the target).
- Build treated alike, timed two ways, both in interleaved rounds (``benchmarks/harness.py``)
  with the ratio anchor / ours per round. *Fresh*: from nothing to the first solution, each from
  an emptied benchmark-local cache: the NLP's formulation, the creation of the Ipopt solver
  (``Opti`` creates its ``nlpsol`` inside its first ``Opti.solve``, so the two are timed
  together for both) and the first solve. *Re-solve*: one more call of the solver built in that
  round (``DirectCollocation.solve`` / ``Opti.solve``) from the same starting point, build
  excluded; wall time from outside the call for both. One untimed fresh build and solve of each
  method precedes the rounds.
- What is left to ours' design and not given to the anchor: the NLP in SX instead of MX, and the
  initial and final states and the state and voltage bounds as simple variable bounds, where
  ``Opti`` passes every one of them to Ipopt as a constraint.
- Also timed in the same rounds: the anchor's minimum-energy collocation on the Pinocchio
  Callback (``pin.aba`` with its analytical derivatives as the Jacobian, one call for all
  collocation points); without second derivatives it needs a limited-memory Hessian, so it is not
  equal work to either, and no ratio is taken.

Targets (issue 6): minimum time at N = 100 re-solved in at most 2 s and minimum energy in at
most 1 s (build excluded), and ours' re-solve faster than the plain ``Opti`` anchor's on both
problems (anchor / ours at least 1 per round), each on the median and on the worst round. The
objectives and iteration counts of both are printed: the two formulations reach the same
optimum.

    python benchmarks/manutec_r3_opti.py [--n 100] [--rounds 5]
"""

from __future__ import annotations

import time
from typing import Any

import casadi as ca
import numpy as np

from baselines.collocation import collocation_coefficients
from ocp_envs.core.validation import check_int
from ocp_envs.plants.manutec_r3.model import acceleration_function
from ocp_envs.plants.manutec_r3.parameters import NOMINAL, START, TARGET
from ocp_envs.plants.manutec_r3.pinocchio_model import PinocchioDynamics
from ocp_envs.plants.manutec_r3.tasks import ENERGY_TF

TASKS = ("min_time", "min_energy")
DYNAMICS = ("closed", "pinocchio-callback")


class OptiCollocation:
    """Radau collocation with ``casadi.Opti`` (MX graph, Ipopt), formulated in the constructor
    (``formulation_seconds``) and solved by :meth:`solve` from its initial guess, as often as
    asked (every solve starts from the same guess; the first one also creates Ipopt's
    ``nlpsol``, as ``Opti.solve`` does).

    ``dynamics="closed"`` (exact Hessian) or ``"pinocchio-callback"``
    (:class:`PinocchioDynamics`, L-BFGS Hessian). ``options``: Ipopt options over the defaults
    (e.g. another transcription's, to compare at equal settings). ``guess``: the initial guess as
    ``{"X": (N + 1, 6), "Xc": (N d, 6), "U": (N, 3), "tf": float}`` (``tf`` only for minimum
    time); default the smooth rest-to-rest profile of the joint angles, zero speeds and voltages,
    ``tf`` = 0.5 s."""

    def __init__(
        self,
        task: str = "min_energy",
        n_intervals: int = 60,
        dynamics: str = "closed",
        degree: int = 3,
        tol: float = 1e-8,
        max_iter: int = 3000,
        options: dict[str, Any] | None = None,
        guess: dict[str, Any] | None = None,
    ):
        if task not in TASKS:
            raise ValueError(f"task = {task!r} is not supported; allowed: {', '.join(TASKS)}")
        if dynamics not in DYNAMICS:
            raise ValueError(
                f"dynamics = {dynamics!r} is not supported; allowed: {', '.join(DYNAMICS)}"
            )
        t0 = time.perf_counter()
        N, d = check_int("n_intervals", n_intervals, 2, 100_000), degree
        self.task, self.N = task, N
        prm = NOMINAL
        tau, C, D, _ = collocation_coefficients(d, "radau")
        opti = ca.Opti()
        X = opti.variable(6, N + 1)
        Xc = opti.variable(6, N * d)
        U = opti.variable(3, N)
        tf = opti.variable() if task == "min_time" else ENERGY_TF
        h = tf / N
        Ucol = ca.horzcat(*[U[:, k] for k in range(N) for _ in range(d)])
        self._cb = None
        if dynamics == "closed":
            qdd = acceleration_function(prm).map(N * d)
            F = ca.vertcat(Xc[3:, :], qdd(Xc[:3, :], Xc[3:, :], Ucol, 0.0))
        else:
            self._cb = PinocchioDynamics(prm, n=1, name="pin_fd")  # kept alive with the NLP
            F = self._cb.map(N * d)(Xc, Ucol)
        for k in range(N):
            pts = [X[:, k]] + [Xc[:, k * d + j] for j in range(d)]
            for j in range(1, d + 1):
                xp = sum(C[i, j] * pts[i] for i in range(d + 1))
                opti.subject_to(xp == h * F[:, k * d + j - 1])
            opti.subject_to(X[:, k + 1] == sum(D[i] * pts[i] for i in range(d + 1)))
        qmax, qdmax = np.asarray(prm.q_max), np.asarray(prm.qd_max)
        xmax = np.concatenate([qmax, qdmax])
        for Z in (X, Xc):
            opti.subject_to(opti.bounded(-xmax, Z, xmax))
        opti.subject_to(opti.bounded(-prm.u_max, ca.vec(U), prm.u_max))
        opti.subject_to(X[:, 0] == np.concatenate([START, np.zeros(3)]))
        opti.subject_to(X[:, N] == np.concatenate([TARGET, np.zeros(3)]))
        if guess is None:
            q0, qT = np.asarray(START), np.asarray(TARGET)
            s = np.linspace(0, 1, N + 1)
            opti.set_initial(X[:3, :], (q0[:, None] + (qT - q0)[:, None] * (3 * s**2 - 2 * s**3)))
            sc = np.array([(k + tau[j]) / N for k in range(N) for j in range(1, d + 1)])
            opti.set_initial(
                Xc[:3, :], (q0[:, None] + (qT - q0)[:, None] * (3 * sc**2 - 2 * sc**3))
            )
            if task == "min_time":
                opti.set_initial(tf, 0.5)
        else:
            opti.set_initial(X, np.asarray(guess["X"], dtype=float).T)
            opti.set_initial(Xc, np.asarray(guess["Xc"], dtype=float).T)
            opti.set_initial(U, np.asarray(guess["U"], dtype=float).T)
            if task == "min_time":
                opti.set_initial(tf, float(guess["tf"]))
        if task == "min_time":
            opti.subject_to(opti.bounded(0.2, tf, 1.0))
            opti.minimize(tf)
        else:
            energy = 0
            for k in range(N):
                energy += h * ca.sumsqr(U[:, k])  # piecewise-constant u: sum of B_j = 1
            opti.minimize(energy)
        opts: dict[str, Any] = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": tol,
            "ipopt.max_iter": max_iter,
        }
        if dynamics == "pinocchio-callback":
            opts["ipopt.hessian_approximation"] = "limited-memory"
        opts.update(options or {})
        opti.solver("ipopt", opts)  # Opti creates the nlpsol in its first solve
        self.opti, self.X, self.U, self.tf = opti, X, U, tf
        self.formulation_seconds = time.perf_counter() - t0

    def solve(self) -> dict[str, Any]:
        """One solve from the initial guess. Returns ``{"objective", "tf", "success",
        "seconds", "iterations", "X", "U"}`` (``seconds``: the ``Opti.solve`` call)."""
        opti = self.opti
        t0 = time.perf_counter()
        try:
            sol = opti.solve()
            ok = True
            get = sol.value
        except RuntimeError:
            ok = False
            get = opti.debug.value
        seconds = time.perf_counter() - t0
        stats = opti.stats()
        return {
            "objective": float(get(opti.f)),
            "tf": float(get(self.tf)) if self.task == "min_time" else ENERGY_TF,
            "success": ok and bool(stats.get("success", False)),
            "seconds": seconds,
            "iterations": int(stats.get("iter_count", 0)),
            "X": np.array(get(self.X)).T,
            "U": np.array(get(self.U)).T,
        }


def opti_collocation(
    task: str = "min_energy",
    n_intervals: int = 60,
    dynamics: str = "closed",
    degree: int = 3,
    tol: float = 1e-8,
    max_iter: int = 3000,
    options: dict[str, Any] | None = None,
    guess: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Radau collocation with ``casadi.Opti`` (MX graph, Ipopt), formulated and solved once
    (:class:`OptiCollocation`); ``dynamics="closed"`` (exact Hessian) or
    ``"pinocchio-callback"`` (:class:`PinocchioDynamics`, L-BFGS Hessian).

    Returns ``{"objective", "tf", "success", "seconds", "iterations", "X", "U",
    "formulation_seconds"}`` (``seconds``: the ``Opti.solve`` call, which creates the solver).
    """
    anchor = OptiCollocation(task, n_intervals, dynamics, degree, tol, max_iter, options, guess)
    out = anchor.solve()
    out["formulation_seconds"] = anchor.formulation_seconds
    return out


# ---- the benchmark --------------------------------------------------------------------------


def _empty(path) -> None:
    """Empty the benchmark-local cache (a fresh build)."""
    import shutil

    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True, exist_ok=True)


def _ours(task: str, n: int):
    from baselines import manutec_r3 as mr

    pr = mr.make_problem(task, "closed", n)
    return mr.transcription(pr, mr.TARGET, control="piecewise")


def _start(tr, task: str) -> tuple[np.ndarray, dict[str, Any]]:
    """Ours' primal starting point, with its first and last grid state at rest at the start and
    the target (where ours' fixed-state bounds put them), and the same point in the anchor's
    variables."""
    from baselines import manutec_r3 as mr
    from baselines.ocp import control_guess

    b = tr.nlp_builder
    if task == "min_time":
        w0 = tr.guess_from_controls(np.tile(control_guess(tr.problem), (tr.N, 1)))
    else:
        w0 = mr.linear_guess(tr, mr.START, mr.TARGET, tr.problem.task.horizon)
    w0 = np.array(w0, dtype=float)
    w0[b.slices["x"][0]] = np.concatenate([START, np.zeros(3)])
    w0[b.slices["x"][-1]] = np.concatenate([TARGET, np.zeros(3)])
    if tr.elements != 1 or tr.control != "piecewise":
        raise ValueError("the anchor's layout needs one element per interval, piecewise controls")
    guess = {
        "X": b.extract("x", w0),
        "Xc": b.extract("xc", w0).reshape(tr.N * tr.degree, 6),
        "U": b.extract("u", w0).reshape(tr.N, 3),
        "tf": float(w0[b.slices["tf"][0]][0]) if tr.free_time else ENERGY_TF,
    }
    return w0, guess


def main() -> None:
    import argparse

    from harness import Report, Series, interleave, ratio, use_local_cache  # benchmarks/

    from baselines.ocp import solver_options

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="collocation intervals (both methods)")
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    cache = use_local_cache("manutec_r3_opti")
    rep = Report("manutec_r3_opti")
    n = args.n

    # one NLP of ours per task gives the common starting point and the common Ipopt options
    starts, options, tol = {}, {}, {}
    for task in TASKS:
        tr = _ours(task, n)
        starts[task] = _start(tr, task)
        tol[task] = tr.tol
        options[task] = solver_options("ipopt", None, tr.tol)
    built: dict[str, Any] = {}

    def build(key: str) -> None:
        _empty(cache)
        task, who = key.split(": ")
        if who == "ours":
            built[key] = _ours(task, n)
        else:
            dyn = "pinocchio-callback" if "Callback" in who else "closed"
            opts = {k: v for k, v in options[task].items() if k.startswith("ipopt.")}
            built[key] = OptiCollocation(
                task, n, dyn, 3, tol[task], opts["ipopt.max_iter"], opts, starts[task][1]
            )

    keys = [
        "min_time: ours",
        "min_time: Opti",
        "min_energy: ours",
        "min_energy: Opti",
        "min_energy: Opti, Pinocchio Callback (L-BFGS)",
    ]
    print(
        f"Manutec r3, Radau d = 3, N = {n} (both), Ipopt tol {tol['min_time']:g}, "
        f"{args.rounds} interleaved rounds",
        flush=True,
    )
    last: dict[str, Any] = {}

    def solve(key: str) -> float:
        task = key.split(": ")[0]
        obj = built[key]
        if isinstance(obj, OptiCollocation):
            r = obj.solve()
            last[key] = (r["objective"], r["iterations"], r["success"])
            return r["seconds"]
        t0 = time.perf_counter()
        sol = obj.solve(guess=starts[task][0])
        wall = time.perf_counter() - t0
        last[key] = (sol.objective, sol.iterations, sol.success)
        return wall

    def fresh(key: str) -> None:
        build(key)
        solve(key)

    # one untimed fresh build and solve of each first (imports, plugin loading alike)
    f = interleave({k: (lambda k=k: fresh(k)) for k in keys}, args.rounds, warmup=1)
    # every solver was solved once in its round above: no further warm-up
    s = interleave({k: (lambda k=k: solve(k)) for k in keys}, args.rounds, warmup=0)
    for k in keys:
        rep.add(Series(f"{k}: fresh (build + first solve)", f[k].values, "s"))
    for k in keys:
        rep.add(Series(f"{k}: re-solve", s[k].values, "s"))
    for task in TASKS:
        rep.add(ratio(f[f"{task}: Opti"], f[f"{task}: ours"], f"{task}: fresh, Opti / ours"))
    r_solve = {
        task: rep.add(
            ratio(s[f"{task}: Opti"], s[f"{task}: ours"], f"{task}: re-solve, Opti / ours")
        )
        for task in TASKS
    }
    for k in keys:
        obj, it, ok = last[k]
        rep.note(f"{k}: J = {obj:.8g}, {it} iterations, success {ok}")
    for task in TASKS:
        gap = abs(last[f"{task}: ours"][0] - last[f"{task}: Opti"][0])
        rep.note(f"{task}: |J ours - J Opti| = {gap:.1e} at N = {n}")
    rep.note(
        "equal for both: N, Radau d = 3, Ipopt options (tol, acceptable_tol, max_iter, "
        "mu_strategy adaptive) and the primal starting point; ours' own: SX instead of MX, "
        "fixed states and bounds as variable bounds instead of constraints"
    )
    for task, limit in (("min_time", 2.0), ("min_energy", 1.0)):
        rep.target(
            f"{task} at N = {n} re-solved in at most {limit:g} s (build excluded)",
            s[f"{task}: ours"],
            limit,
            "<=",
        )
    for task in TASKS:
        rep.target(
            f"{task}: ours re-solves faster than plain Opti (equal N, options, start)",
            r_solve[task],
            1.0,
        )
    rep.emit()


if __name__ == "__main__":
    main()
