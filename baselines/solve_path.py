"""The solve paths of the certifier (:mod:`baselines.certified`): what a path is given and what
it returns, the pieces the certifier shares with the plants' own paths, and the registry of those
paths.

A solve path computes the optimum of one episode ``reset(seed)`` of an env and fills a
:class:`SolveRun`; :func:`baselines.certified.solve_reference` judges every path's run by the same
verdict. The generic path (multiple shooting on the env's map) is the certifier's own. A plant
whose optimum needs another one (the rig's episode NLP, the robot's MinTime) writes it in its
package as a :data:`PlantSolvePath` (a :class:`SolveRequest` in, a :class:`SolveRun` out) and
registers it at import with :func:`register_solve_path`; :func:`plant_solve_path` says which
registered path, if any, serves an env.

The plant packages import this module, never :mod:`baselines.certified`, which imports them (so
that their paths are registered): the import-linter contract ``Solve paths: certified > plants >
solve_path`` of ``pyproject.toml`` keeps it so. Here too, for both sides: the tolerances of the
checks (:data:`REPLAY_RTOL`, :data:`RESTART_RTOL`, :data:`FEASIBILITY_TOL`), the time limit
(:class:`SolveClock`, :data:`SOLVE_SHARE`, :func:`check_time_limit`), the helpers of a run
(:func:`rel_gap`, :func:`ipopt_converged`, :func:`stopped_by`, :func:`diagnose`) and the generic
per-episode optimum (:func:`episode_optima`, :class:`EpisodeOptimum`; the robot's fixed-horizon
tasks use it).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from baselines.ocp import OCPSolution, SolveMonitor, Transcription, signal_values
from baselines.replay import rollout
from baselines.shooting import MultipleShooting

REPLAY_RTOL = 1e-6
"""Replay check: ``|replayed - objective| <= REPLAY_RTOL * max(|objective|, 1e-9)``."""
RESTART_RTOL = 1e-5
"""Restart cross-check: relative gap of the two optima of the same NLP (solver tolerances)."""
FEASIBILITY_TOL = 1e-6
"""A solve that stops with a larger constraint violation did not find a feasible point."""
SOLVE_SHARE = 0.75
"""Share of the time limit the main solve may use; the rest is kept for the checks (replay,
cross-check or minimum-violation solve)."""
MAX_TIME_LIMIT = 1e7
"""The largest finite time limit [s] accepted (about 116 days)."""


@dataclass(frozen=True)
class EpisodeOptimum:
    """The optimum of one episode (``env.reset(seed=seed)``) of an env, for plants whose
    episodes differ by seed (random references, payloads, perturbed parameters), as the
    leaderboard needs it per evaluation episode.

    ``objective`` is ``info["objective"]`` at the end of replaying ``controls`` in the env
    from ``reset(seed=seed)`` (the number the leaderboard scores against); ``solver_objective``
    the optimiser's own value (``nan`` if it has none); ``controls`` the open-loop controls,
    shape ``(steps, nu)``.
    """

    seed: int
    objective: float
    controls: np.ndarray
    solver_objective: float
    success: bool
    message: str = ""


# ---- the generic per-episode optimum: multiple shooting on the env's map -------------------------
def env_shooting(
    env: gym.Env, solver: str = "ipopt", objective_scaling: float | None = None
) -> MultipleShooting:
    """Multiple shooting on ``env``'s own map (its CasADi ``simulator``; a physics backend such
    as MuJoCo agrees with it), the transcription of every generic reference; an env that holds
    each action for several plant steps (``action_hold``) gets the same blocking of the
    controls. Ipopt keeps to the control bounds exactly (its default relaxes them by 1e-8: the
    env would clip such controls and miss the optimum's active constraints by as much).
    ``objective_scaling``: Ipopt's ``obj_scaling_factor`` (see :data:`TINY_OBJECTIVE`)."""
    u = env.unwrapped
    options: dict[str, Any] | None = (
        {"ipopt.bound_relax_factor": 0.0} if solver == "ipopt" else None
    )
    if objective_scaling is not None and options is not None:
        options["ipopt.obj_scaling_factor"] = float(objective_scaling)
    return MultipleShooting(
        u.problem,
        solver=solver,
        solver_options=options,
        simulator=getattr(u, "simulator", None),
        hold=getattr(u, "action_hold", 1),
    )


def episode_signals(env: gym.Env, tr: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """The disturbance and reference values ``(w, r)`` that the env's current episode (after
    ``reset(seed)``) feeds its steps, on the grid of the transcription ``tr``; ``None`` for a
    task without signals. A per-episode signal (a random road, a seismic record) must reach the
    NLP this way: the task's default draw is another episode's."""
    u = env.unwrapped
    sig = getattr(u, "signal", None)
    if sig is None:
        return None
    return signal_values(u.problem, sig, tr.grid())


TINY_OBJECTIVE = 1e-4
"""Below this ``|J|`` an episode optimum is solved again with the objective scaled to about 1
(Ipopt's ``obj_scaling_factor``, a power of ten), warm-started from the first solve: Ipopt's
tolerances are on the scaled problem, and an objective of ~1e-9 (the truck's ride comfort) was
otherwise optimal to only ~3e-5 relative (a controller beat the reference by 2.6e-5 on one
episode; scaled, that episode's ``J*`` fell by 3.0e-5 and no controller beats it)."""


def _scale_for(objective: float) -> float | None:
    """The power of ten that brings a tiny ``|objective|`` to about 1 (None: not tiny)."""
    a = abs(float(objective))
    if not math.isfinite(a) or a == 0.0 or a >= TINY_OBJECTIVE:
        return None
    return 10.0 ** round(-math.log10(a))


CROSS_CHECK_NOISE = 0.1
"""The per-episode cross-check of :func:`episode_optima` starts from the optimum's controls
with seeded Gaussian noise of this fraction of each control's range (clipped to its bounds),
the optimum's states kept (multiple shooting starts from the infeasible point)."""


def episode_optima(
    env_id: str,
    env_kwargs: Mapping[str, Any] | None,
    seeds: Sequence[int],
    solver: str = "ipopt",
    cross_check: bool = True,
) -> dict[int, EpisodeOptimum]:
    """The optimum of each episode ``reset(seed)`` of ``gym.make(env_id, **env_kwargs)`` on the
    env's own map: multiple shooting from the episode's initial state and parameters
    (``info["initial_state"]``, ``info["parameters"]``: a random start, target, payload or
    perturbation is known to it), replayed in the env. Episodes that coincide are solved once.

    ``cross_check``: the same NLP solved again from a perturbed start
    (:data:`CROSS_CHECK_NOISE`, seeded by the episode's seed); the better of the two replayed
    objectives is the reference. ``success`` (the episode is certified): a run that converged,
    whose replay gives its objective (:data:`REPLAY_RTOL`) and meets every constraint (largest
    violation <= :data:`FEASIBILITY_TOL`), ends within :data:`RESTART_RTOL` of that best value
    (a run that ends worse is another local optimum and does not refute the better one, as in
    the certifier's restart check)."""
    env = gym.make(env_id, **dict(env_kwargs or {}))
    try:
        tr = env_shooting(env, solver)
        sign = float(tr.problem.task.sign)  # +1 maximised, -1 minimised
        lo_u, hi_u = tr.problem.model.control_bounds
        scaled: MultipleShooting | None = None  # built once a tiny objective shows up
        solved: dict[tuple, tuple[dict, str]] = {}
        out: dict[int, EpisodeOptimum] = {}
        for seed in (int(s) for s in seeds):
            _, info = env.reset(seed=seed)
            x0, params = info["initial_state"], dict(info["parameters"])
            signals = episode_signals(env, tr)
            key = (
                tuple(np.asarray(x0).tolist()),
                tuple(sorted(params.items())),
                None if signals is None else (signals[0].tobytes(), signals[1].tobytes()),
            )
            if key in solved:
                out[seed] = _episode_optimum(seed, solved[key])
                continue
            used = tr
            if scaled is not None:
                sol = scaled.solve(x0=x0, parameters=params, signals=signals)
                used = scaled
                if not sol.success:  # the scale of another episode: solve unscaled
                    sol, used = tr.solve(x0=x0, parameters=params, signals=signals), tr
            else:
                sol = tr.solve(x0=x0, parameters=params, signals=signals)
                factor = _scale_for(sol.objective) if sol.success else None
                if factor is not None and solver == "ipopt":
                    scaled = env_shooting(env, solver, objective_scaling=factor)
                    again = scaled.solve(x0=x0, parameters=params, signals=signals, guess=sol)
                    if again.success:
                        sol, used = again, scaled
            runs = [("main", sol, _replayed(env, sol, seed))]
            if cross_check and sol.success:
                u = np.asarray(sol.u, dtype=float)
                noise = np.random.default_rng(seed).standard_normal(u.shape)
                u = np.clip(u + CROSS_CHECK_NOISE * (hi_u - lo_u) * noise, lo_u, hi_u)
                guess = used.guess_from_trajectory(np.asarray(sol.x), u)
                chk = used.solve(x0=x0, parameters=params, signals=signals, guess=guess)
                runs.append(("cross-check", chk, _replayed(env, chk, seed)))
            units = {q.name: q.unit for q in tr.problem.model.parameters}
            values = ", ".join(
                f"{k} = {v:.4g} {units.get(k, '')}".rstrip() for k, v in params.items()
            )
            solved[key] = (_judge_runs(runs, sign), values)
            out[seed] = _episode_optimum(seed, solved[key])
        return out
    finally:
        env.close()


def confirmed(runs: Sequence[tuple[bool, float]], best: float) -> bool:
    """The per-episode certification rule (:func:`episode_optima`, the rig's
    ``episode_references``): of ``runs`` as ``(good, objective)`` (good: converged, replayed to
    its solver's objective, feasible), one good run ends within :data:`RESTART_RTOL` of the
    best objective found; a run that ends worse is another local optimum or an unfinished
    solve and does not refute it."""
    return any(good and rel_gap(j, best) <= RESTART_RTOL for good, j in runs)


def _replayed(env: gym.Env, sol: OCPSolution, seed: int) -> tuple[float, float]:
    """``(objective, largest violation)`` of ``sol``'s controls replayed from ``reset(seed)``."""
    run = rollout(env, np.asarray(sol.u, dtype=float), seed)
    return float(run.objective), float(run.violation)


def _judge_runs(runs: list[tuple[str, OCPSolution, tuple[float, float]]], sign: float) -> dict:
    """The reference of one episode from its runs (see :func:`episode_optima`)."""

    def good(sol: OCPSolution, rep: tuple[float, float]) -> bool:
        return bool(
            sol.success and replay_tol_ok(sol.objective, rep[0]) and rep[1] <= FEASIBILITY_TOL
        )

    feasible = [r for r in runs if r[2][1] <= FEASIBILITY_TOL and np.isfinite(r[2][0])] or runs
    _, best, (j_best, worst) = max(feasible, key=lambda r: sign * r[2][0])
    ok = confirmed([(good(s, rep), rep[0]) for _, s, rep in runs], j_best)
    notes = [
        f"{n}: {s.status}, J = {rep[0]:.10g}, {s.iterations} it, {s.wall_time:.2f} s"
        for n, s, rep in runs
    ]
    if len(runs) > 1:
        notes.append(f"cross-check gap {rel_gap(runs[0][2][0], runs[1][2][0]):.1e}")
    return {
        "objective": j_best,
        "controls": np.asarray(best.u, dtype=float),
        "solver_objective": float(best.objective),
        "success": ok,
        "worst": worst,
        "notes": "; ".join(notes),
    }


def _episode_optimum(seed: int, solved: tuple[dict, str]) -> EpisodeOptimum:
    r, values = solved
    verdict = "certified" if r["success"] else "NOT certified"
    return EpisodeOptimum(
        seed,
        r["objective"],
        r["controls"].copy(),
        r["solver_objective"],
        r["success"],
        f"{verdict}: {r['notes']}; {values}; replay: largest violation {r['worst']:.1e}",
    )


# ---- the outcome of one solve, before the verdict ------------------------------------------------
@dataclass
class SolveRun:
    """What a solve path found (filled by the generic path or a plant's, judged by the
    certifier's verdict, ``baselines.certified._verdict``)."""

    method: str = ""
    objective: float = math.nan
    replayed: float = math.nan
    controls: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    converged: bool = False
    solver_status: str = "not run"
    iterations: int = 0
    violation: float = math.nan
    stopped: str | None = None  # "time" or "iterations": what stopped the main solve
    solve_seconds: float = 0.0
    message: str = ""
    replay_problem: str = ""  # why the replay does not certify (beyond the objective)
    check: str = "no cross-check"
    check_value: float = math.nan
    check_gap: float = math.nan
    check_tol: float = math.nan
    # a restart that ends in another local optimum, worse than the reference, does not refute
    # it (the problem is non-convex: the obstacle can be passed on either side); one that ends
    # better does. ``sign``: +1 maximised, -1 minimised.
    check_one_sided: bool = False
    sign: float = -1.0
    check_status: str = "not run"
    check_converged: bool = False
    check_stopped: bool = False
    min_violation: tuple[float, str, int] | None = None  # (violation, status, iterations)


def check_time_limit(time_limit: object) -> float | None:
    """``time_limit`` [s] as a float in ``(0, MAX_TIME_LIMIT]``, or ``None`` for no limit
    (``None`` or ``math.inf``); anything else (0, negative, NaN, a string, a bool) raises
    ``ValueError`` naming the value and the allowed range."""
    from ocp_envs.core.validation import real_number

    if time_limit is None:
        return None
    v = real_number(time_limit)
    if v == math.inf:
        return None
    if v is None or not 0.0 < v <= MAX_TIME_LIMIT:
        raise ValueError(
            f"time_limit = {time_limit!r} must be a number of seconds in "
            f"(0, {MAX_TIME_LIMIT:g}], or None / math.inf for no limit"
        )
    return v


class SolveClock:
    """The time limit of a solve: the deadlines of its phases, and progress lines
    (``time_limit`` ``None`` or ``math.inf``: no limit, every deadline ``None``)."""

    def __init__(self, time_limit: float | None, progress: Callable[[str], None] | None):
        self.t0 = time.monotonic()
        self.limit = check_time_limit(time_limit)
        self._progress = progress

    def deadline(self, share: float = 1.0) -> float | None:
        return None if self.limit is None else self.t0 + share * self.limit

    def left(self, share: float = 1.0) -> float:
        d = self.deadline(share)
        return math.inf if d is None else d - time.monotonic()

    def say(self, text: str) -> None:
        if self._progress is not None:
            self._progress(f"[{time.monotonic() - self.t0:6.1f} s] {text}")


def rel_gap(a: float, b: float) -> float:
    """``|a - b|`` relative to the larger of ``|a|``, ``|b|`` and 1e-9."""
    return abs(a - b) / max(abs(a), abs(b), 1e-9)


def replay_tol_ok(objective: float, replayed: float) -> bool:
    """The replay check of :data:`REPLAY_RTOL`: ``replayed`` equals the solver's ``objective``."""
    return abs(replayed - objective) <= REPLAY_RTOL * max(abs(objective), 1e-9)


def ipopt_converged(status: str) -> bool:
    """Ipopt's status says it converged (to its tolerance or its acceptable level)."""
    return status.startswith(("Solve_Succeeded", "Solved_To_Acceptable_Level"))


def stopped_by(status: str) -> str | None:
    """``"time"`` or ``"iterations"``: the limit that stopped a solve with this Ipopt status."""
    if status == "Maximum_WallTime_Exceeded":
        return "time"
    if status == "Maximum_Iterations_Exceeded":
        return "iterations"
    return None


def diagnose(run: SolveRun, clock: SolveClock, mon: SolveMonitor) -> None:
    """After a solve that stopped without converging, far from feasible: the minimum-violation
    solve of the same NLP (if the last monitored solve is the failing one and time is left)."""
    if mon.last is None or run.solver_status == "Infeasible_Problem_Detected":
        return
    tr, args, sol = mon.last
    if sol.success or not (sol.violation > FEASIBILITY_TOL) or not isinstance(tr, Transcription):
        return
    mon.deadline = clock.deadline()
    if clock.left() <= 0:
        return
    clock.say(
        f"no feasible point found (constraint violation {sol.violation:.2e}): "
        "minimum-violation solve of the same NLP"
    )
    limit, mon.max_iter = mon.max_iter, None  # a diagnosis: its own limit (500) and the time
    try:
        run.min_violation = tr.min_violation(args, start=sol.raw.get("x"))
    finally:
        mon.max_iter = limit


@dataclass(frozen=True)
class SolveRequest:
    """What a plant's own solve path gets: the env (made with ``env_kwargs``), the episode's
    seed, the clock of the time limit, the monitor of every NLP solve (it applies
    ``max_iter``) and the iteration cap."""

    env: gym.Env
    env_id: str
    env_kwargs: dict[str, Any]
    seed: int
    clock: SolveClock
    mon: SolveMonitor
    max_iter: int | None = None


PlantSolvePath = Callable[[SolveRequest], SolveRun]
"""A plant's own solve path: a :class:`SolveRequest` in, the :class:`SolveRun` it found out,
judged by the same verdict as the generic path."""


# ---- the plants' own solve paths -----------------------------------------------------------------
_SOLVE_PATHS: dict[str, tuple[Callable[[gym.Env], bool], PlantSolvePath]] = {}


def register_solve_path(
    name: str, applies: Callable[[gym.Env], bool], path: PlantSolvePath
) -> None:
    """Register a plant's own solve path ``path`` under ``name`` (the plant's, e.g.
    ``"hydraulic_rig"``): :func:`plant_solve_path` returns it for every env for which
    ``applies(env.unwrapped)`` is true. A plant calls it once, at the import of the module that
    defines the path; registering a name again replaces its entry (a reloaded module). The
    ``applies`` of different plants must not both accept one env."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"name = {name!r} must be a non-empty string")
    if not callable(applies) or not callable(path):
        raise TypeError(f"register_solve_path({name!r}): applies and path must be callables")
    _SOLVE_PATHS[name] = (applies, path)


def plant_solve_path(env: gym.Env) -> PlantSolvePath | None:
    """The registered solve path whose ``applies`` accepts ``env.unwrapped``; ``None``: none does
    (the certifier's generic path, multiple shooting on the env's map). Raises ``RuntimeError``
    if two do (the registration is ambiguous)."""
    unwrapped = env.unwrapped
    found = [(name, path) for name, (applies, path) in _SOLVE_PATHS.items() if applies(unwrapped)]
    if len(found) > 1:
        raise RuntimeError(
            f"{type(unwrapped).__name__} is claimed by the solve paths of "
            f"{', '.join(repr(name) for name, _ in found)}: each env takes at most one"
        )
    return found[0][1] if found else None
