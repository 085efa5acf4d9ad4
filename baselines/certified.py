"""Certified references: the optimum of an env's own discretised objective, cached.

The reference of an env configuration (its arguments and, for envs whose episodes differ by
seed, the episode ``reset(seed)``) is computed on the env's own discrete map, so that it is the
optimum of exactly the objective the env rewards:

- generic envs: multiple shooting on the env's map (:class:`~baselines.shooting.MultipleShooting`)
  from the episode's initial state and parameters;
- the hydraulic rig envs: the rig's episode NLP (:class:`baselines.hydraulic_rig.EpisodeNLP`,
  multiple shooting on the env's compiled one-step map, the leaderboard's reference), warm-started
  from a rollout of the feedforward + feedback controller: the generic transcriptions do not
  converge in reasonable time on the rig's non-smooth map (the rig's own solve path,
  :func:`baselines.hydraulic_rig.episode_optimum.certify_episode`);
- the Manutec r3 envs: MinEnergy, Obstacle and Reach are generic (multiple shooting on the
  env's map: the closed form by the RK4 that equals MuJoCo's); MinTime, whose episode ends
  when the target is reached, by :func:`baselines.manutec_r3.episode_references` (the fewest
  control steps that reach the target ball; the robot's own solve path,
  :func:`baselines.manutec_r3.episode_optimum.certify_min_time`).

A plant's own solve path (a :data:`~baselines.solve_path.PlantSolvePath`) fills a
:class:`SolveRun` and is judged by the same verdict as the generic one. Its package registers it
(:func:`~baselines.solve_path.register_solve_path`, at import; this module imports the plant
packages, they never import it) and :func:`~baselines.solve_path.plant_solve_path` says which env
takes which. What the certifier shares with those paths (:class:`SolveRun`,
:class:`SolveRequest`, :class:`SolveClock`, the tolerances, :func:`episode_optima`) is defined in
:mod:`baselines.solve_path` and re-exported here.

It is certified three ways, all recorded in the :class:`Reference`:

1. the solver converged (``solver_status``);
2. the optimal open-loop controls replayed in the env (``gym.make`` with the same arguments,
   ``reset(seed)``) give ``replayed`` — the number the leaderboard uses — equal to the solver's
   ``objective`` to :data:`REPLAY_RTOL`;
3. an independent check (``check`` says which, with its tolerance; ``crosscheck`` is its optimum
   and ``crosscheck_gap`` the relative difference): Radau collocation with several elements per
   control interval while its NLP is small (:data:`COLLOCATION_VARIABLES`), else — long horizons,
   the rig, the robot — the same NLP solved again from a different initial guess.

``status`` is the reason in words: ``certified``, ``not certified: ...``, ``infeasible: ...``
(the solver reports infeasibility, or stops far from feasible and a minimum-violation solve,
:meth:`~baselines.ocp.Transcription.min_violation`, shows that no point meets the constraints),
``stopped at the time limit ...`` / ``stopped at the iteration limit ...``, ``solver failed: ...``.
``time_limit`` (default :data:`DEFAULT_TIME_LIMIT`, the command line's; ``None`` or ``math.inf``:
no limit) and ``max_iter`` bound a solve (a :class:`~baselines.ocp.SolveMonitor` stops the
transcriptions' solvers; the rig's NLP gets an iteration cap that fits the time left);
:func:`solve_limited` also runs it in a child process that is stopped at the limit whatever it
is doing (the command line's ``ocp-envs solve``).

Results are cached as JSON under ``$OCP_ENVS_CACHE`` (default ``~/.cache/ocp-envs``), keyed by
the env id, its arguments, the seed, the package version and the problem's fingerprint; only
certified results are cached, and a cached one is used only after its controls, replayed in the
env, reproduce its objectives (an edited file is discarded with a :class:`CacheWarning` and
recomputed).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import gymnasium as gym
import numpy as np

# imported, the plant packages register their own solve paths (baselines.solve_path)
import baselines.hydraulic_rig
import baselines.manutec_r3  # noqa: F401
import ocp_envs
from baselines.collocation import DirectCollocation
from baselines.ocp import OCPSolution, SolveMonitor, control_guess, monitoring
from baselines.replay import replay, rollout
from baselines.solve_path import (
    FEASIBILITY_TOL,
    MAX_TIME_LIMIT,
    REPLAY_RTOL,
    RESTART_RTOL,
    SOLVE_SHARE,
    TINY_OBJECTIVE,
    EpisodeOptimum,
    PlantSolvePath,
    SolveClock,
    SolveRequest,
    SolveRun,
    check_time_limit,
    diagnose,
    env_shooting,
    episode_optima,
    episode_signals,
    ipopt_converged,
    plant_solve_path,
    rel_gap,
    replay_tol_ok,
    stopped_by,
)
from baselines.solve_path import _scale_for as _scale_for  # re-exported, as before the move
from ocp_envs.core.compiled import cache_dir
from ocp_envs.core.simulator import ExactSimulator
from ocp_envs.provenance import write_json_atomic
from ocp_envs.registry import get_info

__all__ = [
    "COLLOCATION_ELEMENTS",
    "COLLOCATION_RTOL",
    "COLLOCATION_RTOL_RK4",
    "COLLOCATION_VARIABLES",
    "DEFAULT_TIME_LIMIT",
    "FEASIBILITY_TOL",
    "MAX_TIME_LIMIT",
    "OUTCOMES",
    "REPLAY_RTOL",
    "RESTART_RTOL",
    "SOLVE_SHARE",
    "TINY_OBJECTIVE",
    "CacheWarning",
    "EpisodeOptimum",
    "PlantSolvePath",
    "Reference",
    "SolveClock",
    "SolveRequest",
    "SolveRun",
    "certified_reference",
    "check_time_limit",
    "collocation_elements",
    "diagnose",
    "env_shooting",
    "episode_optima",
    "episode_signals",
    "ipopt_converged",
    "rel_gap",
    "solve_limited",
    "solve_reference",
    "stopped_by",
]

COLLOCATION_RTOL = 1e-6
"""Collocation cross-check: relative gap of the two optima (different discretisations) on an env
whose map is the exact flow (closed form)."""
COLLOCATION_RTOL_RK4 = 2e-5
"""The same on an env whose map is an RK4 step (the robot's 2 x 2.5 ms, as MuJoCo): collocation
integrates the flow exactly, so the gap also holds the env's integration error (measured: 5e-7
on MinEnergy, 4.7e-6 on Reach seed 0; docs/models/manutec_r3.md decomposes it)."""
COLLOCATION_VARIABLES = 60_000
"""The largest collocation NLP (variables) the cross-check builds; beyond it (with 4, 2, then 1
element per interval) the check is the restart from a different guess."""
COLLOCATION_ELEMENTS = (4, 2, 1)
DEFAULT_TIME_LIMIT = 120.0
"""The default time limit [s] of a solve: of :func:`solve_reference`,
:func:`certified_reference`, :func:`solve_limited` and ``ocp-envs solve --time-limit``
(``time_limit=None`` or ``math.inf``: no limit)."""

OUTCOMES = ("certified", "not certified", "infeasible", "limit", "failed")


@dataclass(frozen=True)
class Reference:
    """The certified optimum of one env configuration (see the module docstring).

    ``status`` is the verdict in words (its first words: :attr:`outcome`); ``solver_status`` the
    main solver's own status; ``check`` the independent check used; ``violation`` the largest
    constraint violation where the solve stopped (or, for ``infeasible``, the smallest one any
    point reaches); ``iterations`` every monitored solver iteration of the call.
    """

    env_id: str
    env_kwargs: dict[str, Any]
    seed: int
    objective: float  # the solver's optimum (the env's discretisation)
    replayed: float  # its controls replayed in the env: the leaderboard's J*
    crosscheck: float  # the independent check's optimum of the same problem
    crosscheck_gap: float  # relative difference of the two
    success: bool
    status: str
    solver_status: str
    message: str
    method: str
    check: str
    violation: float
    controls: list[list[float]]
    iterations: int
    solve_seconds: float
    wall_seconds: float
    version: str
    created: str

    @property
    def outcome(self) -> str:
        """``certified``, ``not certified``, ``infeasible``, ``limit`` or ``failed``."""
        for prefix, outcome in (
            ("certified", "certified"),
            ("not certified", "not certified"),
            ("infeasible", "infeasible"),
            ("stopped at the", "limit"),
        ):
            if self.status.startswith(prefix):
                return outcome
        return "failed"

    def __str__(self) -> str:
        head = f"{self.env_id} {self.env_kwargs or ''}" + (
            f" seed {self.seed}" if self.seed else ""
        )
        if not self.method:
            body = f"no result ({self.wall_seconds:.1f} s)"
        else:
            check = (
                f"{self.check}: {self.crosscheck:.10g}, gap {self.crosscheck_gap:.1e}"
                if math.isfinite(self.crosscheck)
                else f"{self.check}: not run"
            )
            j = f"{self.replayed:.10g}" if math.isfinite(self.replayed) else "n/a"
            body = (
                f"J* = {j} ({self.method}, {self.solver_status}; solver J "
                f"{self.objective:.10g}; {check}; {self.iterations} it, {self.wall_seconds:.1f} s)"
            )
        return f"{head}: {body}\nstatus: {self.status}"


def _key(env_id: str, kwargs: dict[str, Any], seed: int, fingerprint: str) -> str:
    blob = json.dumps(
        {
            "env": env_id,
            "kwargs": kwargs,
            "seed": seed,
            "version": ocp_envs.__version__,
            "problem": fingerprint,
        },
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


# ---- generic envs: multiple shooting on the env's map --------------------------------------------
def _other_controls(problem: Any, n: int) -> np.ndarray:
    """A second constant control guess, different from :func:`control_guess`'s middle: 30 % of
    the way between finite bounds, else the middle plus one (clipped)."""
    lo, hi = problem.model.control_bounds
    mid = control_guess(problem)
    finite = np.isfinite(lo) & np.isfinite(hi)
    u = np.where(finite, np.where(finite, lo, 0.0) + 0.3 * np.where(finite, hi - lo, 0.0), mid + 1)
    return np.tile(np.clip(u, lo, hi), (n, 1))


def collocation_elements(problem: Any, n_intervals: int, budget: int) -> int | None:
    """Elements per interval of the collocation cross-check (degree 3): the most of
    :data:`COLLOCATION_ELEMENTS` whose NLP has at most ``budget`` variables, else ``None``."""
    m = problem.model
    for M in COLLOCATION_ELEMENTS:
        n = n_intervals * (M * 3 * m.nx + (M - 1) * m.nx + m.nx + m.nu)
        if n <= budget:
            return M
    return None


def _solve_generic(
    env: gym.Env, seed: int, solver: str, clock: SolveClock, mon: SolveMonitor, budget: int
) -> SolveRun:
    run = SolveRun()
    problem = env.unwrapped.problem
    run.sign = problem.task.sign
    _, info = env.reset(seed=seed)
    x0, params = info.get("initial_state"), info.get("parameters")
    N = problem.task.n_steps
    clock.say(f"building the NLP: multiple shooting on the env's map, {N} intervals ({solver})")
    shooting = env_shooting(env, solver)
    signals = episode_signals(env, shooting)  # the episode's own road, record, reference
    clock.say(f"solving ({shooting.nlp_size['variables']} variables)")
    sol = shooting.solve(x0=x0, parameters=params, signals=signals)
    if not sol.success and solver != "ipopt" and not mon.stopped and clock.left(SOLVE_SHARE) > 0:
        clock.say(f"{solver} did not converge ({sol.status}); second opinion: ipopt")
        shooting = env_shooting(env, "ipopt")
        sol = shooting.solve(x0=x0, parameters=params, signals=signals)
    _take_solution(run, sol, mon)
    run.iterations = mon.iterations
    if not sol.success:
        diagnose(run, clock, mon)
        return run
    clock.say("replaying the controls in the env")
    run.replayed = replay(env, sol.u, seed)
    mon.deadline = clock.deadline()
    M = collocation_elements(problem, shooting.N, budget)
    if any(not c.state_bound for c in problem.task.path_constraints):
        # collocation imposes path constraints at every collocation point, the env (and the
        # shooting NLP) on the control grid: a stricter problem, not a cross-check of this one
        M = None
    if M is not None:
        run.check = f"collocation cross-check (Radau d = 3, {M} elements per interval)"
        exact = isinstance(shooting.simulator, ExactSimulator)
        run.check_tol = COLLOCATION_RTOL if exact else COLLOCATION_RTOL_RK4
        clock.say(f"cross-check: building Radau collocation, {M} elements per interval")
        check = DirectCollocation(problem, elements=M)
        clock.say(f"cross-check: solving ({check.nlp_size['variables']} variables)")
        csol = check.solve(x0=x0, parameters=params, signals=signals)
    else:
        run.check = "restart cross-check (the shooting NLP from a different constant control)"
        run.check_tol = RESTART_RTOL
        run.check_one_sided = True
        clock.say("cross-check: the shooting NLP again, from a different constant control")
        guess = shooting.guess_from_controls(
            _other_controls(problem, shooting.N), x0, params, signals
        )
        csol = shooting.solve(x0=x0, parameters=params, guess=guess, signals=signals)
    _take_check(run, csol, mon)
    run.iterations = mon.iterations
    return run


def _take_solution(run: SolveRun, sol: OCPSolution, mon: SolveMonitor) -> None:
    run.method = sol.method
    run.objective = sol.objective
    run.controls = np.asarray(sol.u, dtype=float)
    run.converged = bool(sol.success)
    run.solver_status = sol.status
    run.violation = sol.violation
    run.solve_seconds = sol.wall_time
    run.message = sol.message
    run.stopped = stopped_by(sol.status)


def _take_check(run: SolveRun, csol: OCPSolution, mon: SolveMonitor) -> None:
    run.check_value = csol.objective
    run.check_status = csol.status
    run.check_converged = bool(csol.success)
    run.check_stopped = stopped_by(csol.status) is not None
    run.check_gap = rel_gap(csol.objective, run.objective)


# ---- the verdict ---------------------------------------------------------------------------------
def _verdict(run: SolveRun, clock: SolveClock, max_iter: int | None) -> str:
    limit = f"the time limit ({clock.limit:g} s)" if clock.limit is not None else "the time limit"
    far = run.violation > FEASIBILITY_TOL
    viol = f", largest constraint violation {run.violation:.3g}" if far else ""
    mv = run.min_violation
    if mv is not None and ipopt_converged(mv[1]) and mv[0] > FEASIBILITY_TOL:
        return (
            f"infeasible: {run.solver_status}, largest constraint violation {run.violation:.3g}; "
            "with the dynamics and bounds held, no point brings the inequality constraints' "
            f"violation below {mv[0]:.3g} (minimum-violation solve: {mv[1]}, {mv[2]} it)"
        )
    if mv is not None and mv[1] == "Infeasible_Problem_Detected":
        return (
            f"infeasible: {run.solver_status}{viol}; not even the bounds and the dynamics "
            "hold together (minimum-violation solve: Infeasible_Problem_Detected)"
        )
    feasible = ""
    if mv is not None and ipopt_converged(mv[1]):
        feasible = f" (a feasible point exists: minimum violation {mv[0]:.1e})"
    if not run.converged:
        if run.stopped == "time":
            return f"stopped at {limit} after {run.iterations} iterations{viol}{feasible}"
        if run.stopped == "iterations":
            n = f" ({max_iter})" if max_iter is not None else ""
            return (
                f"stopped at the iteration limit{n} after {run.iterations} iterations"
                f"{viol}{feasible}"
            )
        if run.solver_status == "Infeasible_Problem_Detected" or (
            run.solver_status == "Restoration_Failed" and far and not feasible
        ):
            v = f"{run.violation:.3g}" if math.isfinite(run.violation) else "not reported"
            return f"infeasible: {run.solver_status}, largest constraint violation {v}"
        return f"solver failed: {run.solver_status}{viol}{feasible}" + (
            f" ({run.message})" if run.message and run.solver_status in ("error", "") else ""
        )
    if run.replay_problem:
        return f"not certified: the replay in the env does not certify it: {run.replay_problem}"
    if not replay_tol_ok(run.objective, run.replayed):
        return (
            f"not certified: replay differs from the solver's objective by "
            f"{run.replayed - run.objective:.3g}"
        )
    if run.check_stopped:
        return f"stopped at {limit} after {run.iterations} iterations, in the {run.check}"
    if not run.check_converged:
        return f"not certified: cross-check failed: {run.check_status} ({run.check})"
    worse = run.sign * (run.check_value - run.objective) < 0
    if run.check_one_sided and worse and run.check_gap > run.check_tol:
        return "certified"  # the restart found a worse local optimum: nothing better
    if not run.check_gap <= run.check_tol:
        return (
            f"not certified: cross-check gap {run.check_gap:.2e} > tol {run.check_tol:.0e} "
            f"({run.check}: {run.check_value:.10g} vs {run.objective:.10g})"
        )
    return "certified"


def _plant_solve_path(env: gym.Env) -> PlantSolvePath | None:
    """The plant's own solve path where the generic one does not serve (module docstring):
    the rig's episode NLP, the robot's MinTime, as their packages registered them
    (:func:`baselines.solve_path.plant_solve_path`); ``None``: multiple shooting on the env's
    map."""
    return plant_solve_path(env)


def solve_reference(
    env_id: str,
    solver: str = "ipopt",
    *,
    seed: int = 0,
    time_limit: float | None = DEFAULT_TIME_LIMIT,
    max_iter: int | None = None,
    progress: Callable[[str], None] | None = None,
    collocation_variables: int = COLLOCATION_VARIABLES,
    **env_kwargs: Any,
) -> Reference:
    """Compute (without the cache) the certified optimum of ``gym.make(env_id, **env_kwargs)``'s
    episode ``reset(seed)``.

    ``time_limit`` [s] bounds the whole call (the main solve gets :data:`SOLVE_SHARE` of it;
    default :data:`DEFAULT_TIME_LIMIT`, the command line's; ``None`` or ``math.inf``: no limit);
    ``max_iter`` the iterations of each NLP solve; ``progress`` gets one line per phase and,
    while a solve runs, its iterations (at most one line a second). ``collocation_variables``
    is the largest collocation cross-check built (:data:`COLLOCATION_VARIABLES`). Never raises
    for a failed solve: ``status`` says what happened (see :class:`Reference`).
    """
    from ocp_envs.core.validation import check_int

    get_info(env_id)  # clear error for an unknown id
    seed = check_int("seed", seed, 0, 2**63 - 1)
    time_limit = check_time_limit(time_limit)
    if max_iter is not None:
        max_iter = check_int("max_iter", max_iter, 1, 10**7)
    clock = SolveClock(time_limit, progress)
    mon = SolveMonitor(clock.deadline(SOLVE_SHARE), max_iter, clock.say)
    clock.say(f"building the env {env_id} {env_kwargs or ''}")
    env = gym.make(env_id, **env_kwargs)
    try:
        path = _plant_solve_path(env)
        with monitoring(mon):
            if path is not None:
                run = path(SolveRequest(env, env_id, dict(env_kwargs), seed, clock, mon, max_iter))
            else:
                run = _solve_generic(env, seed, solver, clock, mon, collocation_variables)
        status = _verdict(run, clock, max_iter)
        violation = run.violation
        if status.startswith("infeasible") and run.min_violation is not None:
            violation = run.min_violation[0]
        clock.say(f"done: {status}")
        return Reference(
            env_id=env_id,
            env_kwargs=dict(env_kwargs),
            seed=seed,
            objective=float(run.objective),
            replayed=float(run.replayed),
            crosscheck=float(run.check_value),
            crosscheck_gap=float(run.check_gap),
            success=status == "certified",
            status=status,
            solver_status=run.solver_status,
            message=run.message,
            method=run.method,
            check=run.check,
            violation=float(violation),
            controls=np.asarray(run.controls, dtype=float).tolist(),
            iterations=int(run.iterations),
            solve_seconds=float(run.solve_seconds),
            wall_seconds=time.monotonic() - clock.t0,
            version=ocp_envs.__version__,
            created=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        )
    finally:
        env.close()


class CacheWarning(UserWarning):
    """A cached reference that its own controls do not reproduce (or that does not parse) was
    discarded and is recomputed (:func:`certified_reference`)."""


def _cached_problem(
    data: object, env: gym.Env, env_id: str, seed: int
) -> tuple[Reference | None, str]:
    """``(reference, "")`` if the cache file's content ``data`` is a certified reference of
    ``env_id``'s episode ``reset(seed)`` that its own controls reproduce, else ``(None, what is
    wrong)``.

    The controls are replayed in ``env`` (:func:`baselines.replay.rollout`, the certification's
    own replay): the replayed objective must equal the stored ``replayed`` (the leaderboard's
    J*) and the stored solver ``objective`` to :data:`REPLAY_RTOL`, as the certification
    requires of a fresh solve, and the replay's largest constraint violation must not exceed the
    stored one or :data:`FEASIBILITY_TOL`, whichever is larger. The cost is one simulation of
    the episode."""
    from ocp_envs.core.validation import real_number

    if not isinstance(data, dict):
        return None, f"the file holds a JSON {type(data).__name__}, not a reference"
    try:
        ref = Reference(**data)
    except TypeError as exc:
        return None, f"the file does not parse as a reference: {exc}"
    if not (ref.success is True and ref.status == "certified"):
        return None, f"it is not a certified result (status {ref.status!r})"
    if ref.env_id != env_id or ref.seed != seed:
        return None, (
            f"it is the reference of {ref.env_id!r} seed {ref.seed!r}, "
            f"not of {env_id!r} seed {seed}"
        )
    for name in ("objective", "replayed"):
        v = real_number(getattr(ref, name))
        if v is None or not math.isfinite(v):
            return None, f"its {name} = {getattr(ref, name)!r} is not a finite number"
    nu = int(np.prod(env.action_space.shape))
    try:
        u = np.asarray(ref.controls, dtype=float)
    except (TypeError, ValueError):
        return None, "its controls are not a (steps, nu) array of numbers"
    if u.ndim != 2 or len(u) == 0 or u.shape[1] != nu or not np.all(np.isfinite(u)):
        return None, (
            f"its controls must be a finite, non-empty (steps, {nu}) array, got shape {u.shape}"
        )
    run = rollout(env, u, seed)
    if not math.isfinite(run.objective) or not replay_tol_ok(ref.replayed, run.objective):
        return None, (
            f"its controls replay to J = {run.objective:.10g}, not the stored replayed J* = "
            f"{ref.replayed:.10g} (tolerance {REPLAY_RTOL:g} relative)"
        )
    if not replay_tol_ok(ref.objective, run.objective):
        return None, (
            f"its controls replay to J = {run.objective:.10g}, not the stored solver objective "
            f"{ref.objective:.10g} (tolerance {REPLAY_RTOL:g} relative)"
        )
    stored = real_number(ref.violation)
    allowed = max(FEASIBILITY_TOL, stored if stored is not None and math.isfinite(stored) else 0.0)
    if not run.violation <= allowed:
        return None, (
            f"its controls replay with a constraint violation of {run.violation:.3g} > "
            f"{allowed:.3g} (the stored {ref.violation!r}, at least {FEASIBILITY_TOL:g})"
        )
    return ref, ""


def certified_reference(
    env_id: str,
    use_cache: bool = True,
    solver: str = "ipopt",
    *,
    seed: int = 0,
    time_limit: float | None = DEFAULT_TIME_LIMIT,
    max_iter: int | None = None,
    progress: Callable[[str], None] | None = None,
    **env_kwargs: Any,
) -> Reference:
    """The certified optimum of an env configuration, from the cache when it is there
    (arguments as :func:`solve_reference`'s; ``time_limit`` bounds a solve, not a cache read).

    A cached entry is used only if it is a certified result whose controls, replayed in the
    env, reproduce its objectives and constraint violation (:func:`_cached_problem`: one
    simulation of the episode). Any other file (edited, truncated, unreadable) is discarded
    with one :class:`CacheWarning` naming it and what is wrong, recomputed and overwritten.
    """
    import warnings

    get_info(env_id)
    time_limit = check_time_limit(time_limit)
    env = gym.make(env_id, **env_kwargs)
    try:
        fingerprint = env.unwrapped.problem.fingerprint()
        key = _key(env_id, env_kwargs, int(seed), fingerprint)
        path = cache_dir() / f"{env_id.replace('/', '__')}-{key}.json"
        if use_cache and path.is_file():
            try:
                data = json.loads(path.read_text())
            except (OSError, ValueError) as exc:  # UnicodeDecodeError is a ValueError
                cached, problem = None, f"the file is not readable JSON ({exc})"
            else:
                cached, problem = _cached_problem(data, env, env_id, int(seed))
            if cached is not None:
                if progress is not None:
                    progress(f"read from the cache (replay checked): {path}")
                return cached
            message = f"cached reference {path} discarded, recomputing: {problem}"
            warnings.warn(message, CacheWarning, stacklevel=2)
            if progress is not None:
                progress(message)
            path.unlink(missing_ok=True)
    finally:
        env.close()
    ref = solve_reference(
        env_id,
        solver=solver,
        seed=seed,
        time_limit=time_limit,
        max_iter=max_iter,
        progress=progress,
        **env_kwargs,
    )
    if use_cache and ref.success:
        path.parent.mkdir(parents=True, exist_ok=True)
        # atomic: a killed run leaves no half-written cache
        write_json_atomic(path, asdict(ref), indent=1, allow_nan=True)
    return ref


# ---- a hard time limit: the solve in a child process ---------------------------------------------
def _child(queue: Any, env_id: str, env_kwargs: dict[str, Any], options: dict[str, Any]) -> None:
    try:
        ref = certified_reference(
            env_id, progress=lambda s: queue.put(("progress", s)), **options, **env_kwargs
        )
        queue.put(("result", asdict(ref)))
    except Exception as exc:  # reported by the parent as "solver failed"
        queue.put(("error", f"{type(exc).__name__}: {exc}"))


def _unfinished_reference(
    env_id: str, env_kwargs: dict[str, Any], seed: int, status: str, message: str, seconds: float
) -> Reference:
    nan = math.nan
    return Reference(
        env_id=env_id,
        env_kwargs=dict(env_kwargs),
        seed=seed,
        objective=nan,
        replayed=nan,
        crosscheck=nan,
        crosscheck_gap=nan,
        success=False,
        status=status,
        solver_status="not finished",
        message=message,
        method="",
        check="no cross-check",
        violation=nan,
        controls=[],
        iterations=0,
        solve_seconds=nan,
        wall_seconds=seconds,
        version=ocp_envs.__version__,
        created=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    )


def solve_limited(
    env_id: str,
    env_kwargs: dict[str, Any] | None = None,
    *,
    seed: int = 0,
    solver: str = "ipopt",
    time_limit: float | None = DEFAULT_TIME_LIMIT,
    max_iter: int | None = None,
    use_cache: bool = True,
    progress: Callable[[str], None] | None = None,
    grace: float | None = None,
) -> Reference:
    """:func:`certified_reference` in a child process (``spawn``) that is stopped once
    ``time_limit + grace`` seconds have passed, whatever it is doing (building an NLP, a solver
    without an iteration callback): the call returns by then. Within the limit the child stops
    its solves itself (status, iterations); if it has to be killed, ``status`` is ``stopped at
    the time limit (N s) ...`` with the last progress line. ``grace`` defaults to
    ``max(10 s, 10 %)`` (the child's start-up and its last phase). ``progress`` gets the
    child's progress lines. ``time_limit=None`` or ``math.inf``: no limit (the child is not
    stopped)."""
    import multiprocessing as mp
    import queue as queue_mod

    env_kwargs = dict(env_kwargs or {})
    time_limit = check_time_limit(time_limit)
    if time_limit is None:
        grace = 0.0
    else:
        grace = max(10.0, 0.1 * time_limit) if grace is None else float(grace)
    t0 = time.monotonic()
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    options = {
        "use_cache": use_cache,
        "solver": solver,
        "seed": seed,
        "time_limit": time_limit,
        "max_iter": max_iter,
    }
    proc = ctx.Process(target=_child, args=(q, env_id, env_kwargs, options), daemon=True)
    proc.start()
    last = "starting"
    try:
        while True:
            end = math.inf if time_limit is None else t0 + time_limit + grace
            left = end - time.monotonic()
            try:
                tag, payload = q.get(timeout=max(0.05, min(0.5, left)))
            except queue_mod.Empty:
                if left <= 0:
                    proc.kill()
                    return _unfinished_reference(
                        env_id,
                        env_kwargs,
                        seed,
                        f"stopped at the time limit ({time_limit:g} s), killed during: {last}",
                        "the solve did not stop by itself; killed",
                        time.monotonic() - t0,
                    )
                if not proc.is_alive() and q.empty():
                    return _unfinished_reference(
                        env_id,
                        env_kwargs,
                        seed,
                        f"solver failed: the solve process exited with code {proc.exitcode}",
                        f"last: {last}",
                        time.monotonic() - t0,
                    )
                continue
            if tag == "progress":
                last = payload
                if progress is not None:
                    progress(payload)
            elif tag == "result":
                return Reference(**payload)
            else:
                return _unfinished_reference(
                    env_id,
                    env_kwargs,
                    seed,
                    f"solver failed: {payload}",
                    payload,
                    time.monotonic() - t0,
                )
    finally:
        proc.join(timeout=2)  # after its result the child exits by itself
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=5)
        q.close()
