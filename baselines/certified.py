"""Certified references: the optimum of an env's own discretised objective, cached.

The reference of an env configuration is computed by multiple shooting on the env's own
discrete map (:class:`~baselines.shooting.MultipleShooting`), so that it is the optimum of
exactly the objective the env rewards. It is certified three ways, all recorded:

1. the solver's status (converged or not);
2. the optimal open-loop controls replayed in the env (``gym.make`` with the same arguments)
   give ``replayed`` — the number the leaderboard uses — equal to ``objective`` to tolerance;
3. an independent transcription, Radau collocation with several elements per control interval,
   solves the same problem; ``crosscheck_gap`` is the difference of the two optima.

Results are cached as JSON under ``$OCP_ENVS_CACHE`` (default ``~/.cache/ocp-envs``), keyed by
the env id, its arguments, the package version and the problem's fingerprint.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import ocp_envs
from baselines.collocation import DirectCollocation
from baselines.ocp import OCPSolution
from baselines.shooting import MultipleShooting
from ocp_envs.registry import get_info


@dataclass(frozen=True)
class Reference:
    """The certified optimum of one env configuration."""

    env_id: str
    env_kwargs: dict[str, Any]
    objective: float  # the shooting optimum (the env's own discretisation)
    replayed: float  # its controls replayed in the env: the leaderboard's J*
    crosscheck: float  # the collocation optimum of the same problem
    crosscheck_gap: float  # |objective - crosscheck|
    success: bool
    status: str
    message: str
    method: str
    controls: list[list[float]]
    iterations: int
    solve_seconds: float
    version: str
    created: str

    def __str__(self) -> str:
        ok = "certified" if self.success else "NOT certified"
        return (
            f"{self.env_id} {self.env_kwargs or ''}: J* = {self.replayed:.10g} ({ok}; "
            f"{self.method}, {self.status}; solver J {self.objective:.10g}, collocation "
            f"cross-check {self.crosscheck:.10g}, gap {self.crosscheck_gap:.1e}; "
            f"{self.iterations} it, {self.solve_seconds * 1e3:.1f} ms)"
        )


def cache_dir() -> Path:
    return Path(os.environ.get("OCP_ENVS_CACHE", Path.home() / ".cache" / "ocp-envs"))


def _key(env_id: str, kwargs: dict[str, Any], fingerprint: str) -> str:
    blob = json.dumps(
        {"env": env_id, "kwargs": kwargs, "version": ocp_envs.__version__, "problem": fingerprint},
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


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


def replay(env: gym.Env, controls: np.ndarray, seed: int = 0) -> float:
    """``info["objective"]`` at the end of applying ``controls`` from ``reset(seed)``."""
    env.reset(seed=seed)
    info: dict[str, Any] = {}
    for u in controls:
        _, _, terminated, truncated, info = env.step(np.asarray(u, dtype=float))
        if terminated or truncated:
            break
    return float(info["objective"])


def solve_reference(env_id: str, solver: str = "ipopt", **env_kwargs: Any) -> Reference:
    """Compute (without the cache) the certified optimum of ``gym.make(env_id, **env_kwargs)``."""
    get_info(env_id)  # clear error for an unknown id
    env = gym.make(env_id, **env_kwargs)
    try:
        problem = env.unwrapped.problem
        shooting = MultipleShooting(problem, solver=solver)
        sol: OCPSolution = shooting.solve()
        if not sol.success and solver != "ipopt":  # second opinion before giving up
            sol = MultipleShooting(problem, solver="ipopt").solve()
        replayed = replay(env, sol.u) if np.all(np.isfinite(sol.u)) else float("nan")
        check = DirectCollocation(problem, elements=4).solve()
        gap = abs(check.objective - sol.objective)
        success = sol.success and check.success and abs(replayed - sol.objective) < 1e-6
        message = sol.message
        if sol.success and not check.success:
            message = f"cross-check failed: {check.message}"
        elif sol.success and abs(replayed - sol.objective) >= 1e-6:
            message = f"replay differs from the solver's objective by {replayed - sol.objective:g}"
        return Reference(
            env_id=env_id,
            env_kwargs=dict(env_kwargs),
            objective=sol.objective,
            replayed=replayed,
            crosscheck=check.objective,
            crosscheck_gap=gap,
            success=success,
            status=sol.status,
            message=message,
            method=sol.method,
            controls=np.asarray(sol.u).tolist(),
            iterations=sol.iterations,
            solve_seconds=sol.wall_time,
            version=ocp_envs.__version__,
            created=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        )
    finally:
        env.close()


def certified_reference(
    env_id: str, use_cache: bool = True, solver: str = "ipopt", **env_kwargs: Any
) -> Reference:
    """The certified optimum of an env configuration, from the cache when it is there.

    A cached entry is used only if it was certified; a corrupt cache file is recomputed.
    """
    get_info(env_id)
    env = gym.make(env_id, **env_kwargs)
    fingerprint = env.unwrapped.problem.fingerprint()
    env.close()
    path = cache_dir() / f"{env_id.replace('/', '__')}-{_key(env_id, env_kwargs, fingerprint)}.json"
    if use_cache and path.is_file():
        try:
            data = json.loads(path.read_text())
            ref = Reference(**data)
            if ref.success:
                return ref
        except (ValueError, TypeError):
            pass  # unreadable: recompute and overwrite
    ref = solve_reference(env_id, solver=solver, **env_kwargs)
    if use_cache and ref.success:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=path.parent, delete=False, suffix=".tmp") as fh:
            json.dump(asdict(ref), fh, indent=1)
        os.replace(fh.name, path)  # atomic: a killed run leaves no half-written cache
    return ref
