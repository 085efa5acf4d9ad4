"""The leaderboard's reference of each Manutec r3 episode (:func:`episode_references`): the
optimum with everything about the episode known (start, target, payload draw), replayed in the
env. MinEnergy, Obstacle and Reach by :func:`baselines.solve_path.episode_optima`; MinTime by the
search for the fewest control steps that reach the target ball (:func:`min_time_controls`) on
the parametric NLPs of :func:`~baselines.manutec_r3.planning.reference_transcription`, certified
as every env's optimum is (:func:`baselines.certified.solve_reference`) through MinTime's own
solve path :func:`certify_min_time`. That one step fewer cannot reach the ball is the
certificate of :func:`min_time_certificate` (the free-step-length bound, a local NLP; never a
failed solve), computed for every MinTime reference."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.manutec_r3.planning import reference_transcription, solve_episode, unwrap_robot_env
from baselines.ocp import OCPSolution, SolveMonitor
from baselines.replay import rollout
from baselines.solve_path import (
    RESTART_RTOL,
    EpisodeOptimum,
    SolveRequest,
    SolveRun,
    diagnose,
    episode_optima,
    register_solve_path,
    rel_gap,
    stopped_by,
)

MIN_TIME_FREE_INTERVALS = 100
"""Intervals of the free-final-time NLP that locates the minimum step count of MinTime."""

MIN_TIME_PROBE_ITER = 200
"""Ipopt iteration limit of the fixed-K minimum-energy NLPs of MinTime (feasible ones converge in
25 ... 55 iterations). A K whose NLP does not converge is not taken; that ``K - 1`` steps cannot
reach the target is never concluded from a failed solve, only from the certificate
(:func:`min_time_certificate`)."""

MIN_TIME_CERTIFICATE_MARGIN = 1.0e-4
"""Relative margin of the MinTime step-count certificate (:func:`min_time_certificate`):
``K - 1`` steps of ``dt`` are excluded only if the smallest common step length ``h*`` with which
``K - 1`` steps reach the target ball exceeds ``dt (1 + margin)``, i.e. ``(K - 1) h*`` lies at
least ~49 us above ``(K - 1) dt`` for the 0.49 s motion. What the bound does not hold itself is
about 1e-7 s: Ipopt's tolerance (1e-9) and bound relaxation (a violation of ~6e-8 at the
solution), and the difference of the collocation map from the env's (MuJoCo's RK4; states ~1e-7
rad apart), worth ~6e-8 s at the terminal multiplier 0.57 s/rad (benchmark episode)."""

MIN_TIME_CERTIFICATE_ITER = 500
"""Ipopt iteration limit of the certificate's free-step-length NLP (it converges in ~55
iterations on the benchmark episode; one that does not converge certifies nothing)."""


@dataclass(frozen=True)
class MinTimeCertificate:
    """That ``steps`` (= ``K - 1``) control steps of ``dt`` cannot bring the MinTime robot from
    rest at the start into the target ball (:func:`min_time_certificate`).

    ``h_star`` [s] is the smallest common step length with which ``steps`` piecewise-constant
    voltage steps reach the ball (the free-final-time NLP on ``steps`` intervals: the same Radau
    transcription and Pinocchio model as the reference's fixed-K NLPs, the env's own ball
    ``d <= tol`` and bounds, not tightened), the smallest over the documented ``starts``
    (``h_starts``, ``statuses``: each start's). ``holds``: every start converged and
    ``h_star > dt (1 + margin)``. The NLP is non-convex: ``h_star`` is a local optimum, so the
    certificate is that of a local solve from those starts, not a global proof; it speaks of
    ``steps`` steps on the transcription's map (MuJoCo's differs by ~1e-7 rad, far inside the
    margin), and of motions that keep the bounds (the env penalises a violation, it does not
    forbid it). ``tf_free`` is the free-time optimum of the step search (100 intervals; ``nan``:
    not given): ``steps * h_star`` must be close to it (two independent solves of nearly the same
    problem). ``seconds``: the certificate's wall time (NLP build included, once per ``steps``
    and process).
    """

    steps: int
    dt: float
    h_star: float
    margin: float
    starts: tuple[str, ...]
    h_starts: tuple[float, ...]
    statuses: tuple[str, ...]
    converged: bool
    holds: bool
    tf_free: float
    iterations: int
    seconds: float
    message: str

    @property
    def K(self) -> int:
        """The step count this certificate makes the fewest: ``steps + 1``."""
        return self.steps + 1

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "K": self.K}


@dataclass(frozen=True)
class MinTimeEpisodeOptimum(EpisodeOptimum):
    """A MinTime episode's reference (:func:`episode_references`) with its step-count
    certificate; ``success`` requires ``certificate.holds``."""

    certificate: MinTimeCertificate | None = None


def _resampled(u: np.ndarray, n: int) -> np.ndarray:
    """The piecewise-constant controls ``u`` (``(N, nu)``) on ``n`` equal intervals of the same
    horizon (each new interval takes the old one that holds its midpoint)."""
    idx = np.minimum(((np.arange(n) + 0.5) * len(u) / n).astype(int), len(u) - 1)
    return np.asarray(u, dtype=float)[idx]


def min_time_certificate(
    steps: int,
    dt: float,
    tol: float,
    q0: np.ndarray,
    qT: np.ndarray,
    payload: float,
    reference: OCPSolution | None = None,
    tf_free: float = math.nan,
    margin: float = MIN_TIME_CERTIFICATE_MARGIN,
) -> MinTimeCertificate:
    """The certificate (:class:`MinTimeCertificate`) that ``steps`` control steps of ``dt`` [s]
    cannot reach the target ball ``d <= tol`` at ``qT`` from rest at ``q0`` with ``payload``.

    It solves ``min h`` over ``steps`` voltage steps of a common length ``h`` (a decision
    variable): the free-final-time NLP ``reference_transcription("min_time", steps, ...)``,
    ``h = tf / steps``, with margin 0 (the env's ball and bounds: a relaxation of the
    reference's tightened NLP). If ``steps`` steps of ``dt`` reached the ball, ``h = dt`` would be
    feasible there and ``h* <= dt``; so ``h* > dt (1 + margin)`` excludes them (locally: from the
    starts tried). Starts: zero voltages simulated over ``steps * dt`` (the transcription's own
    guess) and, with ``reference`` (the K-step optimum), its voltages resampled to ``steps``
    steps and simulated. It holds only if every start converges."""
    from ocp_envs.plants.manutec_r3.tasks import MIN_TIME_BOUNDS

    t0 = time.perf_counter()
    lo, hi = MIN_TIME_BOUNDS
    head = f"K - 1 = {steps} steps"
    hs: list[float] = []
    statuses: list[str] = []
    starts: list[str] = []
    iterations = 0
    problem = ""
    if steps < 2:
        problem = "the transcription needs at least 2 intervals"
    elif not lo <= steps * dt <= hi:
        # h = dt must lie within the NLP's final-time bounds, else they decide, not the dynamics
        problem = (
            f"{steps} x dt = {steps * dt:g} s lies outside the final-time bounds {lo} ... {hi} s"
        )
    else:
        tr = reference_transcription(
            "min_time", steps, steps * dt, tol, margin=0.0, max_iter=MIN_TIME_CERTIFICATE_ITER
        )
        x0 = np.concatenate([q0, np.zeros(3)])
        p = np.concatenate([[payload], qT])
        guesses: list[tuple[str, np.ndarray | None]] = [("zero voltages", None)]
        if reference is not None and len(reference.u) > 0:
            g = tr.guess_from_controls(_resampled(reference.u, steps), x0=x0, parameters=p)
            guesses.append((f"the {len(reference.u)}-step optimum's voltages", g))
        for name, guess in guesses:
            sol = tr.solve(x0=x0, parameters=p, guess=guess)
            starts.append(name)
            statuses.append(sol.status)
            iterations += sol.iterations
            ok = sol.success and sol.status.startswith("Solve_Succeeded")
            hs.append(float(sol.tf) / steps if ok else math.nan)
            if not ok:
                problem = (
                    f"the free-step-length NLP did not converge from {name} ({sol.status}, "
                    f"largest violation {sol.violation:.1e})"
                )
                break
    converged = not problem
    h_star = min(hs) if converged else math.nan
    holds = converged and h_star > dt * (1.0 + margin)
    bound = f"dt (1 + {margin:g}) = {dt * (1.0 + margin) * 1e3:.6g} ms"
    if not converged:
        msg = f"{head} not excluded: {problem}; no proof"
    else:
        spread = (max(hs) - min(hs)) / h_star
        cmp = ">" if holds else "<="
        msg = (
            f"{head} {'cannot' if holds else 'may'} reach the target ball: h* = "
            f"{h_star * 1e3:.6f} ms {cmp} {bound} (the smallest common step length of {steps} "
            f"Radau steps to the ball d <= {tol:g} rad within the bounds; local NLP from "
            f"{len(hs)} start(s): {', '.join(starts)}; h* agree to {spread:.0e})"
        )
        if math.isfinite(tf_free):
            msg += f"; {steps} h* = {steps * h_star:.6f} s vs free-time tf {tf_free:.6f} s"
        if not holds:
            msg += "; no proof"
    return MinTimeCertificate(
        steps=int(steps),
        dt=float(dt),
        h_star=float(h_star),
        margin=float(margin),
        starts=tuple(starts),
        h_starts=tuple(hs),
        statuses=tuple(statuses),
        converged=converged,
        holds=bool(holds),
        tf_free=float(tf_free),
        iterations=iterations,
        seconds=time.perf_counter() - t0,
        message=msg,
    )


def min_time_controls(
    u: Any, q0: np.ndarray, qT: np.ndarray, payload: float
) -> tuple[np.ndarray, OCPSolution, str, MinTimeCertificate]:
    """The minimum number K of control steps of the MinTime env ``u`` (unwrapped) that reaches
    ``d <= tol - margin`` from rest at ``q0`` to rest at ``qT`` with ``payload``: a free-time NLP
    locates it (``K = ceil(tf_free / dt)``), fixed-K minimum-energy NLPs find a feasible K, and
    :func:`min_time_certificate` decides ``K - 1`` for every episode (where it finds
    ``h* <= dt``, the fixed ``K - 1`` NLP is tried and, if it converges, the search goes on one
    step down). Returns the minimum-energy voltages in K steps, their solution, a note on the
    search (with the certificate's numbers) and the certificate of ``K - 1``; the reference is
    certified only where ``certificate.holds``."""
    dt, tol = u.dt, u.tol
    free = reference_transcription("min_time", MIN_TIME_FREE_INTERVALS, 0.5, tol)
    fs = solve_episode(free, q0, qT, payload)
    if not fs.success:
        raise RuntimeError(f"the free-time NLP did not converge: {fs.message}")
    k0 = int(np.ceil(fs.tf / dt - 1e-9))
    solved: dict[int, OCPSolution] = {}

    def fixed(K: int) -> OCPSolution:
        if K not in solved:
            tr = reference_transcription("min_energy", K, K * dt, tol, max_iter=MIN_TIME_PROBE_ITER)
            solved[K] = solve_episode(tr, q0, qT, payload)
        return solved[K]

    notes = [f"free-time tf = {fs.tf:.6f} s"]
    K = k0
    best = fixed(K)
    if not best.success:
        for K in range(k0 + 1, min(k0 + 6, u.n_steps) + 1):
            best = fixed(K)
            if best.success:
                break
    if not best.success:
        raise RuntimeError(f"no feasible step count near {k0}: {best.message}")
    while True:
        cert = min_time_certificate(K - 1, dt, tol, q0, qT, payload, best, fs.tf)
        if cert.holds or not cert.converged:
            break
        # h* <= dt: K - 1 steps of some h <= dt reach the ball; do K - 1 steps of dt?
        s = fixed(K - 1)
        if not s.success:
            notes.append(f"K = {K - 1}: its fixed-K NLP did not converge ({s.status})")
            break
        best, K = s, K - 1
    notes.append(f"K = {K} steps")
    notes.append(f"{cert.message} ({cert.iterations} it, {cert.seconds:.2f} s)")
    return np.asarray(best.u, dtype=float), best, "; ".join(notes), cert


def episode_references(
    env_id: str, env_kwargs: dict[str, Any] | None, seeds: Sequence[int]
) -> dict[int, Any]:
    """The best open-loop controls of each episode ``reset(seed)`` of ``gym.make(env_id,
    **env_kwargs)`` with everything about it known (start, target, payload draw), as
    :class:`baselines.solve_path.EpisodeOptimum` by seed.

    MinEnergy, Obstacle, Reach: :func:`baselines.solve_path.episode_optima`, multiple shooting on
    the env's own map (the closed form by the RK4 that equals MuJoCo's), the certified number of
    ``ocp-envs solve``. MinTime (the episode ends at the target): the optimum is computed on the
    Pinocchio model (the MuJoCo robot to 1e-13) with the payload
    of the episode, one piecewise-constant voltage per 5 ms env step (Radau collocation d = 3,
    Ipopt tol 1e-9), the env's own terminal set ``d <= tol`` (less
    :data:`~baselines.manutec_r3.planning.REFERENCE_MARGIN`) and
    its bounds; ``objective`` is ``info["objective"]`` of the replay in the env (energy [V^2 s];
    MinTime: the elapsed time [s], i.e. steps x 5 ms). MinTime: the fewest steps K that reach the
    target set, with the minimum-energy voltages in K steps, as a
    :class:`MinTimeEpisodeOptimum` whose ``certificate`` (:func:`min_time_certificate`) says
    that ``K - 1`` steps cannot reach the ball; its numbers are in ``message``. Each NLP is built
    once per configuration (payload and target are NLP parameters) and cached in the process;
    episodes that coincide (same start, target, payload) are solved once. ``success`` is the
    solver's convergence and the replay's success without violation (> 1e-9), for MinTime also
    the certificate's ``holds``.
    """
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
        env.close()
        return episode_optima(env_id, env_kwargs, seeds)
    try:
        _, u = unwrap_robot_env(env)  # MinTime: the fixed-horizon task names returned above
        solved: dict[tuple, tuple[np.ndarray, OCPSolution, str, MinTimeCertificate]] = {}
        out = {}
        for seed in seeds:
            _, info = env.reset(seed=seed)
            q0 = np.asarray(info["q0"], dtype=float)
            qT = np.asarray(info["q_target"], dtype=float)
            payload = float(info["payload"])
            key = (*q0.tolist(), *qT.tolist(), payload)
            if key not in solved:
                t0 = time.perf_counter()
                controls, sol, note, cert = min_time_controls(u, q0, qT, payload)
                note = f"{note}; " if note else ""
                note += f"solve {time.perf_counter() - t0:.2f} s, {sol.iterations} it"
                solved[key] = (controls, sol, note, cert)
            controls, sol, note, cert = solved[key]
            # Ipopt may overstep a bound by its relaxation (1e-8 relative): the env would clip
            controls = np.clip(controls, -u.nominal.u_max, u.nominal.u_max)
            rep = rollout(env, controls, seed)
            reached = bool(rep.info.get("success", False))
            ok = bool(sol.success and reached and rep.violation <= 1e-9 and cert.holds)
            msg = (
                f"{sol.status}; payload {payload:.4g} kg; {note}; replay: {rep.steps} steps, "
                f"d = {float(rep.info['distance']):.3e} rad, max violation {rep.violation:.1e}"
            )
            if not reached:
                msg += "; the open-loop replay misses the target set"
            if not cert.holds:
                msg += f"; not certified: K - 1 = {cert.steps} steps are not proved unreachable"
            out[seed] = MinTimeEpisodeOptimum(
                seed=seed,
                objective=rep.objective,
                controls=controls.copy(),
                solver_objective=float(sol.tf),
                success=ok,
                message=msg,
                certificate=cert,
            )
        return out
    finally:
        env.close()


def certify_min_time(req: SolveRequest) -> SolveRun:
    """MinTime's solve path of :func:`baselines.certified.solve_reference` (a
    :data:`~baselines.solve_path.PlantSolvePath`): the fewest steps to the target ball
    (:func:`episode_references`), cross-checked by its K-step NLP again; a reference whose
    ``K - 1`` certificate (:func:`min_time_certificate`) does not hold is not certified (the
    certificate is then the failed check). ``max_iter`` is applied by the monitor ``mon``."""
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
    cert = getattr(opt, "certificate", None)
    excluded = "the free-step-length bound on K - 1 steps"
    if cert is None or not cert.holds:  # nothing proves that K - 1 steps cannot reach
        run.check = f"K - 1 certificate ({excluded})"
        run.check_status = cert.message if cert is not None else "not computed"
        run.check_converged = False
        # stopped at the time limit (the monitor's deadline): the verdict names the limit
        run.check_stopped = cert is not None and any(stopped_by(s) == "time" for s in cert.statuses)
        return run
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
    run.check = (
        f"restart cross-check ({what} from a simulated constant control); K - 1 = "
        f"{cert.steps} steps excluded by {excluded}: h* = {cert.h_star * 1e3:.6f} ms > "
        f"dt (1 + {cert.margin:g})"
    )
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
    for tr, sol in reversed(mon.history):  # a fixed-K solve, not a free-time one of K intervals
        if sol.success and len(sol.u) == K and not getattr(tr, "free_time", False):
            return sol
    return None


# the certifier takes MinTime (the robot's free final time) by this path; the fixed-horizon
# tasks by its generic one (baselines.solve_path.plant_solve_path)
register_solve_path(
    "manutec_r3.min_time",
    lambda env: getattr(env, "task_name", None) == "min_time",
    certify_min_time,
)
