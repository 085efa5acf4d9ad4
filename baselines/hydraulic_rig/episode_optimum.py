"""The offline optimum of a rig episode, with its reference known, on the env's own exact map.

- :func:`certified_optimum` (:class:`RigOptimum`): one episode by multiple shooting
  (:class:`~baselines.shooting.MultipleShooting` on the env's simulator), replayed in the env;
  for short episodes;
- :class:`EpisodeNLP` / :func:`episode_nlp`: one NLP per env structure, built from
  ``Function.map`` of the env's one-step map and re-solved per episode;
- :func:`episode_references`: the optimum of each leaderboard episode (seed: reference record,
  perturbed parameters) with that NLP, replayed in the env;
- :func:`certify_episode`: the rig's solve path of the certifier
  (:func:`baselines.certified.solve_reference`, ``ocp-envs solve``): the generic transcriptions
  do not converge in reasonable time on the rig's non-smooth map.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import gymnasium as gym
import numpy as np

from baselines.hydraulic_rig.common import rig_parameters, rig_parameters_of
from baselines.hydraulic_rig.controllers import FeedforwardFeedback, ProportionalLoop
from baselines.replay import replay, rollout
from baselines.solve_path import (
    RESTART_RTOL,
    SOLVE_SHARE,
    EpisodeOptimum,
    SolveRequest,
    SolveRun,
    confirmed,
    ipopt_converged,
    register_solve_path,
    rel_gap,
)
from ocp_envs.core.compiled import compiled_library
from ocp_envs.core.validation import check_int, check_number
from ocp_envs.plants.hydraulic_rig.env import HydraulicRigEnv
from ocp_envs.plants.hydraulic_rig.model import U_MAX


# ---------------------------------------------------------------------------------------------
# certified offline optimum of one (short) episode
# ---------------------------------------------------------------------------------------------
@dataclass
class RigOptimum:
    """The offline optimum of one episode (reference known) and its check by replay."""

    objective: float  # the solver's objective (env's discretisation), mm^2 s
    replayed: float  # the controls replayed in the env from reset(seed)
    success: bool
    status: str
    iterations: int
    solve_seconds: float
    controls: np.ndarray = field(repr=False)
    rms_error_mm: float = math.nan
    max_error_mm: float = math.nan


def certified_optimum(
    env: gym.Env,
    seed: int = 0,
    guess: np.ndarray | None = None,
    tol: float = 1e-8,
    max_steps: int = 2000,
) -> RigOptimum:
    """The optimum of the episode ``env.reset(seed=seed)`` will run, with its reference known:
    multiple shooting on the env's own exact map (the same RK4 steps, stick-slip friction and
    pressure projection), IPOPT, initial guess from ``guess`` controls (default: a rollout of
    :class:`~baselines.hydraulic_rig.controllers.FeedforwardFeedback`), then the controls
    replayed in the env.

    The NLP (6 variables per millisecond) and its building time grow with the episode: the
    default is a short episode, e.g. ``gym.make("ocp_envs/HydraulicRigSine-v0", duration=0.5)``
    (J* = 0.014558 mm^2 s, 14 iterations); episodes of more than ``max_steps`` steps raise
    ``ValueError`` unless ``max_steps`` is raised.
    """
    rig = env.unwrapped
    if not isinstance(rig, HydraulicRigEnv):
        raise ValueError(f"certified_optimum needs a hydraulic rig env, got {type(rig).__name__}")
    n_steps = rig.problem.task.n_steps
    if n_steps > check_int("max_steps", max_steps, 1, 10**7):
        raise ValueError(
            f"the episode has {n_steps} steps > max_steps = {max_steps}: the offline optimum of "
            "the whole episode needs a shorter duration (e.g. duration=0.5) or a larger max_steps"
        )
    from baselines.ocp import solver_options
    from baselines.shooting import MultipleShooting

    pr = rig.problem
    rig.reset(seed=seed)
    ref = rig.reference_grid[: pr.task.n_steps + 1]
    x0 = rig.state
    params = rig.parameters.as_array()
    if guess is None:
        guess = rollout(env, FeedforwardFeedback(rig_parameters(pr)), seed).controls
    u_guess = np.asarray(guess, dtype=float).reshape(pr.task.n_steps, 1)
    xs = rollout(env, u_guess, seed, states=True).states
    opts = solver_options("ipopt", {"ipopt.max_iter": 500}, tol)
    ms = MultipleShooting(pr, simulator=rig.simulator, solver="ipopt", solver_options=opts, tol=tol)
    w0 = ms.guess_from_trajectory(xs, u_guess)
    w = np.zeros((pr.task.n_steps + 1, 0))
    sol = ms.solve(x0=x0, parameters=params, guess=w0, signals=(w, ref[:, None]))
    u = np.clip(sol.u, -U_MAX, U_MAX)
    info = rollout(env, u, seed).info
    return RigOptimum(
        objective=sol.objective,
        replayed=float(info["objective"]),
        success=bool(sol.success)
        and abs(info["objective"] - sol.objective) < 1e-6 * max(1.0, abs(sol.objective)),
        status=sol.status,
        iterations=sol.iterations,
        solve_seconds=sol.wall_time,
        controls=u,
        rms_error_mm=float(info["rms_error_mm"]),
        max_error_mm=float(info["max_error_mm"]),
    )


# ---------------------------------------------------------------------------------------------
# per-episode references for the leaderboard: one NLP per env configuration, re-solved per seed
# ---------------------------------------------------------------------------------------------
class EpisodeNLP:
    """Multiple shooting over a whole rig episode on the env's own compiled one-step map,
    built once and re-solved for any episode of the same structure.

    The one-step function is the env's own step (``env.unwrapped.step_function``: the projected RK4
    substeps with the stick-slip friction, and the RK4 quadrature of the stage cost), called
    symbolically as ``F(x, u, p, r_k, r_k+1) -> (x_k+1, dJ_k)``. The horizon is
    ``F.map(n_steps)`` on the stacked shooting states, so that the NLP graph (and its
    derivatives, which CasADi forms as maps of the one-step derivatives) has the size of one
    step, not of the episode, and so has its building time. The episode's initial state, true
    parameters and reference grid are NLP *parameters* ``(x0, p, r_0 .. r_N)``: every seed
    re-solves the same IPOPT instance.

    Decision variables per step ``(u_k, x_k+1)``; bounds ``|u| <= 10 V`` and the stroke
    ``|y| <= 0.2 m`` (the env's path constraint at the states a step reaches); equality
    constraints ``x_k+1 = F(x_k, u_k, ...)``; objective ``sum_k dJ_k`` = the env's
    ``info["objective"]`` (no Mayer term, ``phi = 0``).

    An env that holds each action ``k = action_hold`` plant steps gets the same NLP with the
    controls blocked: one control per ``k`` plant steps, every plant step's state a variable
    with its stroke bound (the env penalises the stroke at every plant step); the graph is the
    same one-step map mapped over the plant steps, so building and compiling cost what they
    cost without the hold.

    With ``jit`` not False and a C compiler on PATH, the NLP's functions (objective,
    constraints, their gradient, Jacobian and the Lagrangian's Hessian) are generated as C,
    compiled once and cached (:func:`ocp_envs.core.compiled.compiled_library`, under
    ``$OCP_ENVS_CACHE``, default ``~/.cache/ocp-envs``) keyed by their serialisation: an IPOPT
    iteration is then faster than on CasADi's virtual machine, at the price of one compilation
    per structure the first time. ``jit=True`` raises without a compiler; ``jit=None`` falls
    back to the virtual machine.

    ``EpisodeNLP.builds`` counts constructions (for the tests and the benchmark).
    """

    builds = 0

    def __init__(
        self, env: gym.Env, jit: bool | None = None, tol: float = 1e-8, max_iter: int = 60
    ):
        rig = env.unwrapped
        if not isinstance(rig, HydraulicRigEnv):
            raise ValueError(f"EpisodeNLP needs a hydraulic rig env, got {type(rig).__name__}")
        self.tol = check_number("tol", tol, 0.0, 1.0, low_open=True)
        self.max_iter = check_int("max_iter", max_iter, 1, 100_000)
        pr = rig.problem
        m = pr.model
        N = self.n_steps = pr.task.n_steps
        nx, npar = m.nx, m.np
        self.nx, self.np = nx, npar
        t0 = time.perf_counter()
        step = rig.step_function.function
        xs, us, ps = ca.SX.sym("x", nx), ca.SX.sym("u", m.nu), ca.SX.sym("p", npar)
        r0, r1 = ca.SX.sym("r0", pr.nr), ca.SX.sym("r1", pr.nr)
        e = ca.SX(0, 1)
        out = step(xs, us, e, e, ps, r0, r1, 0.0, ca.SX.zeros(m.ny))
        F = ca.Function("rig_one_step", [xs, us, ps, r0, r1], [out[0], out[1]])
        # an env holding each action k plant steps: one control per k plant steps, every
        # plant step's state a variable (the stroke bounded there, as the env penalises it)
        k = self.hold = rig.action_hold
        M = self.n_controls = N // k
        L = 1 + k * nx
        w = ca.MX.sym("w", L * M)
        W = ca.reshape(w, L, M)  # column j: (u_j, x_jk+1 .. x_(j+1)k)
        x0 = ca.MX.sym("x0", nx)
        p = ca.MX.sym("p", npar)
        R = ca.MX.sym("R", N + 1)
        X = ca.reshape(W[1:, :], nx, N)
        U = W[0, :] if k == 1 else ca.reshape(ca.repmat(W[0, :], k, 1), 1, N)
        args = (ca.horzcat(x0, X[:, :-1]), U, ca.repmat(p, 1, N), R[:-1].T, R[1:].T)
        Xn, dJ = F.map(N)(*args)
        g = ca.vec(Xn - X)
        uh = ca.MX.sym("u", 1, M)
        u_plant = uh if k == 1 else ca.reshape(ca.repmat(uh, k, 1), 1, N)
        rollout_x = F.mapaccum(N)(x0, u_plant, *args[2:])[0]
        self._simulate = ca.Function("rig_held_rollout", [x0, uh, p, R], [rollout_x])
        nlp = {"x": w, "p": ca.vertcat(x0, p, R), "f": ca.sum2(dJ), "g": g}
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.tol": self.tol,
            # the exact map is non-smooth (stick-slip window, dead zone, pressure projection):
            # IPOPT can converge the objective to 1e-10 and cycle at a dual infeasibility of
            # ~1e-5 across a kink; it then stops at the acceptable level (status reported)
            "ipopt.acceptable_tol": 1e-4,
            "ipopt.acceptable_dual_inf_tol": 1e-4,
            "ipopt.acceptable_iter": 5,
            "ipopt.acceptable_obj_change_tol": 1e-9,
            "ipopt.max_iter": self.max_iter,
            "ipopt.mu_strategy": "adaptive",
        }
        solver = ca.nlpsol("rig_episode", "ipopt", nlp, opts)
        self.jit = False
        if jit is not False:
            solver, self.jit = _compiled_nlp(solver, opts, jit)
        self.solver = solver
        lo = np.full((L, M), -np.inf)
        hi = np.full((L, M), np.inf)
        lo[0], hi[0] = -U_MAX, U_MAX
        iy = m.state_names.index("y")
        (y_lo, y_hi) = m.state_bounds[0][iy], m.state_bounds[1][iy]
        lo[1 + iy :: nx], hi[1 + iy :: nx] = y_lo, y_hi
        self._lbx, self._ubx = lo.T.ravel(), hi.T.ravel()
        self.build_seconds = time.perf_counter() - t0
        EpisodeNLP.builds += 1

    def solve(
        self,
        x0: np.ndarray,
        parameters: np.ndarray,
        reference: np.ndarray,
        u: np.ndarray,
        x: np.ndarray,
    ) -> dict[str, Any]:
        """Solve for initial state ``x0``, parameter vector ``parameters`` (model order),
        reference grid ``reference`` (``n_steps + 1`` plant-step values), from the guess
        controls ``u`` (one per env step: ``n_steps / action_hold``) and the states ``x`` the
        env steps reach (``n_steps / action_hold + 1`` rows, ``x[0] = x0``; with a hold, the
        plant steps' states in between are simulated from ``u`` on the env's map)."""
        N, M, nx = self.n_steps, self.n_controls, self.nx
        reference = np.asarray(reference, dtype=float).ravel()
        u = np.asarray(u, dtype=float).reshape(-1)
        x = np.asarray(x, dtype=float)
        if reference.size != N + 1 or u.size != M or x.shape != (M + 1, nx):
            raise ValueError(
                f"EpisodeNLP.solve needs a reference of {N + 1} values, {M} controls and "
                f"{M + 1} x {nx} states; got {reference.size}, {u.size}, {x.shape}"
            )
        u = np.clip(u, -U_MAX, U_MAX)
        pv = np.concatenate([np.asarray(x0, dtype=float), np.asarray(parameters, float), reference])
        if self.hold == 1:
            w0 = np.vstack([u[None, :], x[1:].T]).T.ravel()
        else:  # the plant steps' states under the held guess controls, from x0
            xs = np.array(self._simulate(x0, u[None, :], parameters, reference))  # nx x N
            blocks = xs.T.reshape(M, self.hold * nx)
            w0 = np.hstack([u[:, None], blocks]).ravel()
        t0 = time.perf_counter()
        sol = self.solver(x0=w0, p=pv, lbx=self._lbx, ubx=self._ubx, lbg=0.0, ubg=0.0)
        stats = self.solver.stats()
        W = np.array(sol["x"]).reshape(M, 1 + self.hold * nx)
        return {
            "u": np.clip(W[:, :1], -U_MAX, U_MAX),
            "objective": float(sol["f"]),
            "success": bool(stats.get("success", False)),
            "status": str(stats.get("return_status", "")),
            "iterations": int(stats.get("iter_count", -1)),
            "seconds": time.perf_counter() - t0,
        }


def _compiled_nlp(solver: ca.Function, opts: dict, jit: bool | None) -> tuple[ca.Function, bool]:
    """``solver`` loaded from its NLP functions compiled as one cached shared library (the
    oracle, which nlpsol loads by name, then its derivatives); ``(solver, False)`` where it
    stays on the virtual machine (see :class:`EpisodeNLP`)."""
    blob = solver.oracle().serialize() + ca.__version__ + "|oracle+derivatives"
    key = hashlib.sha256(blob.encode()).hexdigest()[:16]

    def functions() -> list[ca.Function]:
        return [solver.oracle()] + [solver.get_function(n) for n in solver.get_function()]

    compiled = compiled_library(
        "rig_episode_nlp",
        key,
        functions,
        lambda lib: ca.nlpsol("rig_episode", "ipopt", lib, opts),
        jit,
    )
    return (solver, False) if compiled is None else (compiled, True)


LEADERBOARD_MAX_ITER = 200
"""IPOPT's iteration limit of the per-episode references (:func:`episode_nlp`): converging
episodes take 10-60 iterations; on a few the filter crawls across the stick-slip law's kinks
for 100-180 before it converges (the 2 s seismic record of seed 1002: 175)."""

_NLPS: dict[tuple, EpisodeNLP] = {}


def episode_nlp(env: gym.Env, jit: bool | None = None) -> EpisodeNLP:
    """The :class:`EpisodeNLP` of ``env``'s structure, built on first use and kept for the
    process: the key is the env's one-step function (its serialisation: model, specimen,
    substeps) and the episode length, so the nominal and the robust split of one env (noise and
    perturbation change only NLP parameters) share one build."""
    rig = env.unwrapped
    if not isinstance(rig, HydraulicRigEnv):
        raise ValueError(f"episode_nlp needs a hydraulic rig env, got {type(rig).__name__}")
    blob = rig.step_function.function.serialize()
    key = (
        hashlib.sha256(blob.encode()).hexdigest(),
        rig.problem.task.n_steps,
        rig.action_hold,
        jit,
    )
    if key not in _NLPS:
        _NLPS[key] = EpisodeNLP(env, jit=jit, max_iter=LEADERBOARD_MAX_ITER)
    return _NLPS[key]


RESTARTS = 2
"""Restarts of a rig episode's NLP that did not converge (:func:`episode_references`): each
from the replayed, feasible trajectory of the best controls so far."""


def episode_references(
    env_id: str,
    env_kwargs: Mapping[str, Any],
    seeds: Sequence[int],
    jit: bool | None = None,
    restarts: int = RESTARTS,
    cross_check: bool = True,
) -> dict[int, EpisodeOptimum]:
    """The optimum of each episode ``gym.make(env_id, **env_kwargs).reset(seed=s)``, with
    everything about it known: its reference record and its (perturbed) true parameters
    (``info["parameters"]`` of ``reset``), from the initial state of the episode.

    One :class:`EpisodeNLP` per env structure (:func:`episode_nlp`, built once per process),
    re-solved per seed with the episode's ``(x0, parameters, reference grid)`` as NLP
    parameters. Seeds whose episodes are identical (e.g. every seed of the nominal sine) are
    solved once. The procedure, the same for every episode and fixed before any run:

    1. **main solve** from a rollout of
       :class:`~baselines.hydraulic_rig.controllers.FeedforwardFeedback` on the episode's true
       parameters (its open-loop replay gives the shooting states);
    2. while IPOPT has not converged, up to ``restarts`` restarts from the replayed, feasible
       trajectory of the best controls so far (the exact map is non-smooth: IPOPT can cycle
       across a kink of the stick-slip law with a primal infeasibility of ~1e-3, and a restart
       from a feasible point sometimes lands where it converges);
    3. **cross-check** (``cross_check``): the same procedure from an independent start, a
       rollout of the :class:`~baselines.hydraulic_rig.controllers.ProportionalLoop` (or,
       where its trajectory meets undefined derivatives of the exact map or no run has
       converged, also the main run's controls with seeded noise: :func:`_cross_check_starts`).

    ``objective`` is the lower of the two runs' objectives, as replayed in
    ``gym.make(env_id, **env_kwargs)`` from ``reset(seed)``. ``success`` (the episode is
    *certified*) requires a run that converged (``Solve_Succeeded`` or
    ``Solved_To_Acceptable_Level``), whose replay agrees with its solver's objective to
    ``1e-6`` relative, within :data:`~baselines.solve_path.RESTART_RTOL` of that objective:
    a run ending higher does not refute a lower one (a non-convex map has other local optima;
    the certifier's rule, :class:`~baselines.solve_path.SolveRun`); ``message`` gives both
    runs and the gap between them. Otherwise
    ``success`` is False, ``objective`` the lowest replayed value found (an upper bound of the
    episode's optimum) and ``message`` names what failed: the leaderboard then does not call
    the episode certified (:mod:`leaderboards.suites`).

    Measurement noise (``measurement_noise > 0``) does not enter the true objective: the
    optimum is an open-loop control sequence, the noise only perturbs the observations (its
    own random stream), not the plant; the replay in the noisy env gives the same objective.
    """
    if not isinstance(env_id, str):
        raise ValueError(f"env_id = {env_id!r} must be a string")
    if not isinstance(env_kwargs, Mapping):
        raise ValueError(f"env_kwargs = {env_kwargs!r} must be a mapping of env arguments")
    if isinstance(seeds, str | bytes) or not isinstance(seeds, Sequence) or len(seeds) == 0:
        raise ValueError(f"seeds = {seeds!r} must be a non-empty sequence of integers")
    seeds = [check_int("seed", s, 0, 2**63 - 1) for s in seeds]
    restarts = check_int("restarts", restarts, 0, 10)
    if not isinstance(cross_check, bool):
        raise ValueError(f"cross_check = {cross_check!r} must be True or False")
    from ocp_envs.registry import get_info

    get_info(env_id)  # clear error for an unknown id
    env = gym.make(env_id, **dict(env_kwargs))
    try:
        rig = env.unwrapped
        if not isinstance(rig, HydraulicRigEnv):
            raise ValueError(
                f"episode_references handles the hydraulic rig envs, not {env_id!r} "
                f"(allowed: ocp_envs/HydraulicRigSine-v0, ocp_envs/HydraulicRigSeismic-v0)"
            )
        nlp = episode_nlp(env, jit=jit)
        N = rig.problem.task.n_steps
        out: dict[int, EpisodeOptimum] = {}
        solved: dict[bytes, EpisodeOptimum] = {}
        for seed in seeds:
            _, info = env.reset(seed=seed)
            x0 = rig.state
            pvec = rig.parameters.as_array().copy()
            ref = rig.reference_grid[: N + 1]
            key = x0.tobytes() + pvec.tobytes() + ref.tobytes()
            if key not in solved:
                ff = FeedforwardFeedback(rig_parameters_of(info["parameters"]))
                ug = rollout(env, ff, seed).controls
                runs = [("ff-fb", _solve_episode(env, nlp, seed, x0, pvec, ref, ug, restarts))]
                starts = _cross_check_starts(env, seed, runs[0][1]["u"])
                for name, ug in starts if cross_check else ():
                    sol = _solve_episode(env, nlp, seed, x0, pvec, ref, ug, restarts)
                    runs.append((name, sol))
                    # the next start only where this one could not run, or nothing converged
                    if sol["status"] != "Invalid_Number_Detected" and any(
                        r["success"] for _, r in runs
                    ):
                        break
                solved[key] = _judge(seed, runs)
            r = solved[key]
            out[seed] = EpisodeOptimum(
                seed, r.objective, r.controls.copy(), r.solver_objective, r.success, r.message
            )
        return out
    finally:
        env.close()


def _cross_check_starts(env: gym.Env, seed: int, optimum: np.ndarray):
    """The cross-check's starts, in order: a rollout of the proportional loop (200 V/m), then
    the main run's controls with seeded noise of 1 V (10 % of the valve range), the second
    only where no run has converged yet or the first met a point where the exact map's
    derivatives are not defined (IPOPT's ``Invalid_Number_Detected``: the loop can drive the
    load pressure onto the relief limit, where the flow law's square root has an infinite
    slope)."""
    yield "P-loop", rollout(env, ProportionalLoop(), seed).controls
    noise = np.random.default_rng(seed).normal(0.0, 1.0, optimum.shape)
    yield "optimum + 1 V noise", np.clip(optimum + noise, -U_MAX, U_MAX)


def _judge(seed: int, runs: list[tuple[str, dict[str, Any]]]) -> EpisodeOptimum:
    """The episode's reference from its main solve and cross-check (see
    :func:`episode_references`): the lowest replayed objective of the runs; certified iff a
    run that converged and replays its solver's objective ends within
    :data:`~baselines.solve_path.RESTART_RTOL` of it (a KKT point of the exact map that no
    other run beats by more). Each run is the other's cross-check: one that ends higher is
    another local optimum or an unfinished solve and does not refute the lower (the map is
    non-convex), one that ends lower does; the gap between them is reported."""
    parts = []
    for name, sol in runs:
        J = sol["replayed"]
        sol["agrees"] = abs(J - sol["objective"]) <= 1e-6 * max(abs(J), 1e-12)
        note = f"from {name}: J = {J:.10g}, {sol['message']}"
        if not sol["success"]:
            note += " (NOT converged)"
        if not sol["agrees"]:
            note += f" (replay differs from the solver's objective by {J - sol['objective']:.3g})"
        parts.append(note)
    _, best = min(runs, key=lambda r: r[1]["replayed"])
    lowest = best["replayed"]
    ok = confirmed([(s["success"] and s["agrees"], s["replayed"]) for _, s in runs], lowest)
    # the cross-check: its last start (an earlier one met undefined derivatives)
    if len(runs) > 1:
        gap = rel_gap(max(runs[0][1]["replayed"], runs[-1][1]["replayed"]), best["replayed"])
        ran = runs[-1][1]["status"] != "Invalid_Number_Detected"
        ok = ok and ran  # a cross-check that could not run checks nothing
        parts.append(f"cross-check gap {gap:.1e}" if ran else "no cross-check could run")
    verdict = "certified" if ok else "NOT certified (non-smooth map)"
    return EpisodeOptimum(
        seed,
        best["replayed"],
        best["u"],
        best["objective"],
        ok,
        f"{verdict}: " + "; ".join(parts),
    )


def _solve_episode(
    env: gym.Env,
    nlp: EpisodeNLP,
    seed: int,
    x0: np.ndarray,
    pvec: np.ndarray,
    ref: np.ndarray,
    u_guess: np.ndarray,
    restarts: int,
) -> dict[str, Any]:
    """Solve one episode from ``u_guess``; while not converged, restart from the replayed
    trajectory of the best controls so far; keep the lowest replayed objective, a converged
    solve before one that did not (see :func:`episode_references`)."""
    best: dict[str, Any] | None = None
    notes = []
    u = u_guess
    seconds = 0.0
    for _attempt in range(restarts + 1):
        sol = nlp.solve(x0, pvec, ref, u, rollout(env, u, seed, states=True).states)
        sol["replayed"] = replay(env, sol["u"], seed)
        seconds += sol["seconds"]
        notes.append(f"{sol['status']} {sol['iterations']} it")
        if sol["success"]:
            best = sol
            break
        if best is None or sol["replayed"] < best["replayed"]:
            best = sol
        u = best["u"]
    best["message"] = f"{'; restart: '.join(notes)}; {seconds:.2f} s"
    return best


def certify_episode(req: SolveRequest) -> SolveRun:
    """The rig's solve path of :func:`baselines.certified.solve_reference` (a
    :data:`~baselines.solve_path.PlantSolvePath`): :class:`EpisodeNLP` on the env's compiled
    step, warm-started from a feedforward + feedback rollout, with as many iterations as fit
    in the clock's time limit (at most ``max_iter``, else the NLP's 60), cross-checked by the
    same NLP from a P-loop rollout."""
    env, seed, clock, max_iter = req.env, req.seed, req.clock, req.max_iter

    run = SolveRun(method="rig episode NLP (multiple shooting on the env's step)/ipopt")
    rig = env.unwrapped
    N = rig.problem.task.n_steps
    _, info = env.reset(seed=seed)
    x0, pvec = rig.state, rig.parameters.as_array().copy()
    ref = rig.reference_grid[: N + 1]
    clock.say(f"initial guess: a rollout of the feedforward + feedback controller ({N} steps)")
    guess = rollout(env, FeedforwardFeedback(rig_parameters_of(info["parameters"])), seed, True)
    ug, xs = guess.controls, guess.states
    cap = max_iter if max_iter is not None else 60  # EpisodeNLP's (the leaderboard's) cap
    clock.say("timing the episode NLP's iterations (a 3-iteration build and solve)")
    probe = EpisodeNLP(env, jit=False, max_iter=3)
    t_build = probe.build_seconds
    timing = probe.solve(x0, pvec, ref, ug, xs)  # its set-up counts: a cautious estimate
    t_it = max(timing["seconds"] / max(timing["iterations"], 1), 1e-3)

    def nlp_within(share: float, label: str) -> tuple[Any, bool]:
        left = clock.left(share)  # math.inf without a time limit: the cap alone
        n_it = cap if left == math.inf else min(cap, math.floor((left - t_build) / t_it))
        if n_it < 1:
            return None, True
        clock.say(
            f"{label}: building the episode NLP ({6 * N} variables, at most {n_it} iterations"
            f"{'' if n_it == cap else ', as many as fit in the time limit'}; ~{t_it:.2f} s each)"
        )
        return EpisodeNLP(env, jit=False, max_iter=n_it), n_it < cap

    nlp, time_capped = nlp_within(SOLVE_SHARE, "solving")
    if nlp is None:
        run.stopped, run.solver_status = "time", "Maximum_WallTime_Exceeded"
        run.message = f"one iteration takes {t_it:.2f} s: no time left for the solve"
        return run
    sol = nlp.solve(x0, pvec, ref, ug, xs)
    run.objective, run.controls = sol["objective"], sol["u"]
    run.solver_status, run.iterations = sol["status"], sol["iterations"]
    run.solve_seconds, run.converged = sol["seconds"], ipopt_converged(sol["status"])
    run.message = f"{sol['status']}, {sol['iterations']} it, {sol['seconds']:.2f} s"
    clock.say(f"episode NLP: {run.message}, J = {run.objective:.10g}")
    if not run.converged:
        if sol["status"] == "Maximum_Iterations_Exceeded":
            run.stopped = "time" if time_capped else "iterations"
        return run
    clock.say("replaying the controls in the env")
    run.replayed = replay(env, run.controls, seed)
    run.check = "restart cross-check (the episode NLP from a P-loop rollout)"
    run.check_tol = RESTART_RTOL
    clock.say("cross-check: initial guess from a rollout of the proportional loop")
    p_loop = rollout(env, ProportionalLoop(), seed, states=True)
    up = p_loop.controls
    nlp2, capped = (nlp, False)
    if clock.left() < t_it * nlp.max_iter:  # the same NLP might not finish in the time left
        nlp2, capped = nlp_within(1.0, "cross-check")
    if nlp2 is None:
        run.check_status, run.check_stopped = "Maximum_WallTime_Exceeded", True
        return run
    chk = nlp2.solve(x0, pvec, ref, up, p_loop.states)
    run.iterations += chk["iterations"]
    run.check_value, run.check_status = chk["objective"], chk["status"]
    run.check_converged = ipopt_converged(chk["status"])
    run.check_stopped = chk["status"] == "Maximum_Iterations_Exceeded" and capped
    run.check_gap = rel_gap(chk["objective"], run.objective)
    clock.say(f"cross-check: {chk['status']}, {chk['iterations']} it, J = {chk['objective']:.10g}")
    return run


# the certifier takes every rig env by this path (baselines.solve_path.plant_solve_path)
register_solve_path("hydraulic_rig", lambda env: isinstance(env, HydraulicRigEnv), certify_episode)
