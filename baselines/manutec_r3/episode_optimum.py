"""The leaderboard's reference of each Manutec r3 episode (:func:`episode_references`): the
optimum with everything about the episode known (start, target, payload draw), replayed in the
env. MinEnergy, Obstacle and Reach by :func:`baselines.certified.episode_optima`; MinTime by the
search for the fewest control steps that reach the target ball (:func:`min_time_controls`) on
the parametric NLPs of :func:`~baselines.manutec_r3.planning.reference_transcription`, certified
as every env's optimum is (:func:`baselines.certified.solve_reference`) through MinTime's own
solve path :func:`certify_min_time`."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.certified import (
    RESTART_RTOL,
    SolveRequest,
    SolveRun,
    diagnose,
    rel_gap,
    stopped_by,
)
from baselines.manutec_r3.planning import reference_transcription, solve_episode, unwrap_robot_env
from baselines.ocp import OCPSolution, SolveMonitor
from baselines.replay import rollout

MIN_TIME_FREE_INTERVALS = 100
"""Intervals of the free-final-time NLP that locates the minimum step count of MinTime."""

MIN_TIME_PROBE_WINDOW = 0.002
"""[s] MinTime: the step count is ``K = ceil(tf_free / dt)`` from the free-time NLP (100 intervals
of ``tf / 100`` ~ 5 ms, the env's grid all but); ``K - 1`` is tried with a fixed-K NLP when
``(K - 1) dt`` lies within this window below ``tf_free``, and so on down while feasible. With
the probe run for every K (window ``inf``), ``K - 1`` was infeasible on all 20 evaluation
episodes (seeds 1000 ... 1009, nominal and robust split), 0.5 ... 4.95 ms below ``tf_free``."""

MIN_TIME_PROBE_ITER = 200
"""Ipopt iteration limit of the fixed-K feasibility NLPs of MinTime (feasible ones converge in
25 ... 55 iterations; a K that does not converge within the limit counts as infeasible, so the
reference can only err towards one step more, never fewer than feasible)."""


def min_time_controls(
    u: Any, q0: np.ndarray, qT: np.ndarray, payload: float
) -> tuple[np.ndarray, OCPSolution, str]:
    """The minimum number K of control steps of the MinTime env ``u`` (unwrapped) that reaches
    ``d <= tol - margin`` from rest at ``q0`` to rest at ``qT`` with ``payload`` (a free-time NLP
    locates it, fixed-K minimum-energy NLPs decide it): the minimum-energy voltages in K steps,
    their solution and a note on the search."""
    dt, tol = u.dt, u.tol
    free = reference_transcription("min_time", MIN_TIME_FREE_INTERVALS, 0.5, tol)
    fs = solve_episode(free, q0, qT, payload)
    if not fs.success:
        raise RuntimeError(f"the free-time NLP did not converge: {fs.message}")
    k0 = int(np.ceil(fs.tf / dt - 1e-9))

    def fixed(K: int) -> OCPSolution:
        tr = reference_transcription("min_energy", K, K * dt, tol, max_iter=MIN_TIME_PROBE_ITER)
        return solve_episode(tr, q0, qT, payload)

    notes = [f"free-time tf = {fs.tf:.6f} s"]
    best = fixed(k0)
    K = k0
    if best.success:
        # is one step fewer still feasible? (probed where the free-time optimum leaves doubt)
        while K - 1 >= 2 and (K - 1) * dt >= fs.tf - MIN_TIME_PROBE_WINDOW:
            s = fixed(K - 1)
            if not s.success:
                notes.append(f"K = {K - 1} infeasible ({s.status})")
                break
            best, K = s, K - 1
    else:
        for K in range(k0 + 1, min(k0 + 6, u.n_steps) + 1):
            best = fixed(K)
            if best.success:
                break
    if not best.success:
        raise RuntimeError(f"no feasible step count near {k0}: {best.message}")
    if len(notes) == 1:
        notes.append(f"K - 1 = {K - 1} not probed ({fs.tf - (K - 1) * dt:.2e} s below tf)")
    notes.append(f"K = {K} steps")
    return np.asarray(best.u, dtype=float), best, "; ".join(notes)


def episode_references(
    env_id: str, env_kwargs: dict[str, Any] | None, seeds: Sequence[int]
) -> dict[int, Any]:
    """The best open-loop controls of each episode ``reset(seed)`` of ``gym.make(env_id,
    **env_kwargs)`` with everything about it known (start, target, payload draw), as
    :class:`baselines.certified.EpisodeOptimum` by seed.

    MinEnergy, Obstacle, Reach: :func:`baselines.certified.episode_optima`, multiple shooting on
    the env's own map (the closed form by the RK4 that equals MuJoCo's), the certified number of
    ``ocp-envs solve``. MinTime (the episode ends at the target): the optimum is computed on the
    Pinocchio model (the MuJoCo robot to 1e-13) with the payload
    of the episode, one piecewise-constant voltage per 5 ms env step (Radau collocation d = 3,
    Ipopt tol 1e-9), the env's own terminal set ``d <= tol`` (less
    :data:`~baselines.manutec_r3.planning.REFERENCE_MARGIN`) and
    its bounds; ``objective`` is ``info["objective"]`` of the replay in the env (energy [V^2 s];
    MinTime: the elapsed time [s], i.e. steps x 5 ms). MinTime: the fewest steps K that reach the
    target set, with the minimum-energy voltages in K steps. Each NLP is built once per
    configuration (payload and target are NLP parameters) and cached in the process; episodes
    that coincide (same start, target, payload) are solved once. ``success`` is the solver's
    convergence and the replay's success without violation (> 1e-9).
    """

    from baselines.certified import EpisodeOptimum

    if not isinstance(env_id, str):
        raise ValueError(f"env_id = {env_id!r} must be a Manutec r3 env id")
    if env_kwargs is not None and not isinstance(env_kwargs, dict):
        raise ValueError(f"env_kwargs = {env_kwargs!r} must be a dict or None")
    try:
        seeds = [int(s) for s in seeds]
    except (TypeError, ValueError):
        raise ValueError(f"seeds = {seeds!r} must be integers") from None
    if not seeds or any(s < 0 for s in seeds):
        raise ValueError(f"seeds = {seeds!r} must be a non-empty list of integers >= 0")
    env = gym.make(env_id, **(env_kwargs or {}))
    if getattr(env.unwrapped, "task_name", None) in ("min_energy", "obstacle", "reach"):
        # fixed horizon: the optimum of each episode on the env's own map (the closed form by
        # the RK4 that equals MuJoCo's), one J* with `ocp-envs solve`
        from baselines.certified import episode_optima

        env.close()
        return episode_optima(env_id, env_kwargs, seeds)
    try:
        _, u = unwrap_robot_env(env)  # MinTime: the fixed-horizon task names returned above
        solved: dict[tuple, tuple[np.ndarray, OCPSolution, str]] = {}
        out = {}
        for seed in seeds:
            _, info = env.reset(seed=seed)
            q0 = np.asarray(info["q0"], dtype=float)
            qT = np.asarray(info["q_target"], dtype=float)
            payload = float(info["payload"])
            key = (*q0.tolist(), *qT.tolist(), payload)
            if key not in solved:
                t0 = time.perf_counter()
                controls, sol, note = min_time_controls(u, q0, qT, payload)
                note = f"{note}; " if note else ""
                note += f"solve {time.perf_counter() - t0:.2f} s, {sol.iterations} it"
                solved[key] = (controls, sol, note)
            controls, sol, note = solved[key]
            # Ipopt may overstep a bound by its relaxation (1e-8 relative): the env would clip
            controls = np.clip(controls, -u.nominal.u_max, u.nominal.u_max)
            rep = rollout(env, controls, seed)
            reached = bool(rep.info.get("success", False))
            ok = bool(sol.success and reached and rep.violation <= 1e-9)
            msg = (
                f"{sol.status}; payload {payload:.4g} kg; {note}; replay: {rep.steps} steps, "
                f"d = {float(rep.info['distance']):.3e} rad, max violation {rep.violation:.1e}"
            )
            if not reached:
                msg += "; the open-loop replay misses the target set"
            out[seed] = EpisodeOptimum(
                seed=seed,
                objective=rep.objective,
                controls=controls.copy(),
                solver_objective=float(sol.tf),
                success=ok,
                message=msg,
            )
        return out
    finally:
        env.close()


def certify_min_time(req: SolveRequest) -> SolveRun:
    """MinTime's solve path of :func:`baselines.certified.solve_reference` (a
    :data:`~baselines.certified.PlantSolvePath`): the fewest steps to the target ball
    (:func:`episode_references`), cross-checked by its K-step NLP again. ``max_iter`` is
    applied by the monitor ``mon``."""
    env, env_id, seed, clock, mon = req.env, req.env_id, req.seed, req.clock, req.mon
    env_kwargs = req.env_kwargs

    u = env.unwrapped
    run = SolveRun(
        method="collocation on the Pinocchio model, replayed in MuJoCo (Radau d = 3)/ipopt"
    )
    clock.say(
        "building and solving the episode optimum (min_time; baselines.manutec_r3."
        "episode_references, NLP building takes seconds)"
    )
    t0 = time.perf_counter()
    try:
        opt = episode_references(env_id, dict(env_kwargs), [seed])[seed]
    except RuntimeError as exc:  # MinTime: no converged solve for the step count
        opt, run.message = None, str(exc)
    run.solve_seconds = time.perf_counter() - t0
    run.iterations = mon.iterations
    # the main solve: the chosen K-step solve
    if opt is None:
        main = mon.last[2] if mon.last is not None else None
    else:
        main = _chosen_min_time(mon, len(opt.controls))
    if main is None:  # nothing was solved
        run.solver_status = "error"
        return run
    run.solver_status, run.violation = main.status, main.violation
    if opt is None or not main.success:
        run.stopped = stopped_by(main.status)
        run.message = run.message or (opt.message if opt is not None else main.message)
        diagnose(run, clock, mon)
        return run
    run.objective, run.replayed = opt.solver_objective, opt.objective
    run.controls = np.asarray(opt.controls, dtype=float)
    run.converged, run.message = True, opt.message
    if not opt.success:  # the solve converged, its replay in MuJoCo does not certify it
        run.replay_problem = opt.message
        return run
    # cross-check: the same NLP from the transcription's own guess (a simulated constant control)
    mon.deadline = clock.deadline()
    _, info = env.reset(seed=seed)
    q0, qT = np.asarray(info["q0"], dtype=float), np.asarray(info["q_target"], dtype=float)
    x0 = np.concatenate([q0, np.zeros(3)])
    p = np.concatenate([[float(info["payload"])], qT])
    K = len(run.controls)
    tr = reference_transcription("min_energy", K, K * u.dt, u.tol, max_iter=MIN_TIME_PROBE_ITER)
    value = float(np.sum(run.controls**2) * u.dt)  # the energy of the K-step optimum
    what = f"the {K}-step minimum-energy NLP, energy"
    run.check = f"restart cross-check ({what} from a simulated constant control)"
    run.check_tol = RESTART_RTOL
    clock.say(f"cross-check: {what} again, from a simulated constant control")
    chk = tr.solve(x0=x0, parameters=p)
    run.iterations = mon.iterations
    run.check_value, run.check_status = chk.objective, chk.status
    run.check_converged = bool(chk.success)
    run.check_stopped = stopped_by(chk.status) is not None
    run.check_gap = rel_gap(chk.objective, value)
    return run


def _chosen_min_time(mon: SolveMonitor, K: int) -> OCPSolution | None:
    for _, sol in reversed(mon.history):
        if sol.success and len(sol.u) == K:
            return sol
    return None
