"""Nonlinear model predictive control on any of the transcriptions, usable as a policy.

At every control step the controller solves the optimal-control problem from the current state
estimate over the coming intervals and applies the first control:

- ``horizon=None``: shrinking horizon, always to the task's final time (for batch tasks such as
  the reactor; by the principle of optimality it reproduces the ``N``-interval optimum);
- ``horizon=H``: receding horizon of ``H`` intervals, shrinking only where fewer than ``H``
  intervals of the task remain.

Each solve is warm-started from the previous solution, shifted one stage (receding) or with its
first stage dropped (shrinking), multipliers included. ``rti=True`` is the real-time iteration:
one SQP step per control step (``sqp-qrqp`` or ``sqp-osqp``) after a converged first solve.
If a solve fails, the controller applies the next control of its previous plan and counts the
fallback (``fallbacks``); the failed solution is kept in ``last_solution`` with its message.

The state comes from the observation (plants whose outputs are their states) or from an
estimator (:class:`~baselines.ekf.ExtendedKalmanFilter`), which may also supply parameter
estimates to the prediction model.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from baselines.actions import project
from baselines.ocp import SOLVERS, OCPSolution, Transcription, signal_grid
from ocp_envs.core.task import Problem
from ocp_envs.core.validation import check_int

TRANSCRIPTIONS = ("shooting", "collocation", "cmsc")


def make_transcription(
    problem: Problem,
    method: str,
    n_intervals: int,
    horizon: float,
    solver: str,
    options: Mapping[str, Any] | None = None,
    solver_options: Mapping[str, Any] | None = None,
    tol: float = 1e-10,
) -> Transcription:
    """A transcription of ``problem`` by name (``shooting``, ``collocation`` or ``cmsc``),
    solved to ``tol`` (it sets the solver's own tolerance options when the NLP is built)."""
    kw: dict[str, Any] = dict(options or {})
    kw.update(
        n_intervals=n_intervals,
        horizon=horizon,
        solver=solver,
        solver_options=solver_options,
        tol=tol,
    )
    if method == "shooting":
        from baselines.shooting import MultipleShooting

        return MultipleShooting(problem, **kw)
    if method == "collocation":
        from baselines.collocation import DirectCollocation

        return DirectCollocation(problem, **kw)
    if method == "cmsc":
        from baselines.cmsc import CMSC

        return CMSC(problem, **kw)
    raise ValueError(
        f"transcription = {method!r} is not supported; allowed: {', '.join(TRANSCRIPTIONS)}"
    )


class NMPC:
    """NMPC policy with the SB3 interface: ``reset(seed)``, ``predict(obs) -> (action, None)``.

    Args:
        problem: the problem (``env.unwrapped.problem``); its nominal parameters are the
            prediction model's unless ``parameters`` or an estimator says otherwise.
        horizon: ``None`` for a shrinking horizon to the task's end, else ``H`` intervals.
        transcription: ``"shooting"`` (the env's own map; default), ``"collocation"``, ``"cmsc"``.
        transcription_options: passed to the transcription (e.g. ``degree``, ``elements``).
        solver: one of :data:`~baselines.ocp.SOLVERS`.
        solver_options: passed to CasADi over the defaults.
        rti: real-time iteration (one SQP step per control step); needs an ``sqp-*`` solver.
        estimator: optional state estimator with ``step(u, y) -> x`` and ``reset()``, e.g. an
            :class:`~baselines.ekf.ExtendedKalmanFilter`; else the state is ``obs[:nx]``.
        use_estimated_parameters: take the estimator's ``parameters`` (augmented ones) into the
            prediction model at every step.
        parameters: prediction-model parameter values (mapping of overrides), default nominal.
        tol: the tolerance every NLP of the controller is solved to (the solver's own options,
            set when each NLP is built; the converged first solve of ``rti`` too).
    """

    name = "nmpc"

    def __init__(
        self,
        problem: Problem,
        horizon: int | None = None,
        transcription: str = "shooting",
        transcription_options: Mapping[str, Any] | None = None,
        solver: str = "ipopt",
        solver_options: Mapping[str, Any] | None = None,
        rti: bool = False,
        estimator: Any = None,
        use_estimated_parameters: bool = False,
        parameters: Mapping[str, float] | None = None,
        tol: float = 1e-10,
    ):
        if transcription not in TRANSCRIPTIONS:
            raise ValueError(
                f"transcription = {transcription!r} is not supported; "
                f"allowed: {', '.join(TRANSCRIPTIONS)}"
            )
        if solver not in SOLVERS:
            raise ValueError(f"solver = {solver!r} is not supported; allowed: {', '.join(SOLVERS)}")
        if rti and not solver.startswith("sqp-"):
            raise ValueError(f"rti=True needs an SQP solver (sqp-qrqp, sqp-osqp), got {solver!r}")
        m, task = problem.model, problem.task
        if estimator is None and m.output_names != m.state_names:
            raise ValueError(f"model {m.name!r} does not measure its full state; give an estimator")
        self.problem = problem
        self.N = task.n_steps
        self.dt = task.dt
        self.H = None if horizon is None else check_int("horizon", horizon, 1, 100_000)
        self.method = transcription  # "shooting", "collocation" or "cmsc"
        self.options = dict(transcription_options or {})
        self.solver = solver
        self.solver_options = dict(solver_options or {})
        self.rti = rti
        self.tol = tol
        self.estimator = estimator
        self.use_estimated_parameters = use_estimated_parameters
        self.p = problem.parameters.replace(**dict(parameters or {})).as_array()
        mode = "shrinking" if horizon is None else f"H={horizon}"
        self.name = f"nmpc[{transcription} {mode} {solver}{' rti' if rti else ''}]"
        self._cache: dict[int, Transcription] = {}
        self._rti_cache: dict[int, Transcription] = {}
        self.reset()

    # ---- policy interface -------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Forget the previous episode (plan, step counter, estimator state)."""
        self._k = 0
        self._plan: OCPSolution | None = None
        self._plan_k = 0
        self._u_prev: np.ndarray | None = None
        self.fallbacks = 0
        self.solve_times: list[float] = []  # per step: estimate + solve (builds excluded)
        self.last_solution: OCPSolution | None = None
        if self.estimator is not None:
            self.estimator.reset()

    def predict(
        self,
        obs: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        """The control for the current step from observation ``obs``."""
        remaining = self.N - self._k
        if remaining < 1:
            raise RuntimeError("the episode has ended; call reset() before the next episode")
        n = remaining if self.H is None else min(self.H, remaining)
        use_rti = self.rti and self._plan is not None
        tr = self.transcription(n, rti=use_rti)  # built once per horizon length, then cached
        t0 = time.perf_counter()
        x, p = self._estimate(np.asarray(obs, dtype=float))
        u = project(self._control(tr, x, p, n, use_rti), *self.problem.model.control_bounds)
        self._k += 1
        self._u_prev = u
        self.solve_times.append(time.perf_counter() - t0)
        return u.copy(), state

    def prepare(self) -> float:
        """Build every transcription an episode will need now; returns the seconds it took."""
        t0 = time.perf_counter()
        lengths = range(1, self.N + 1) if self.H is None else range(1, min(self.H, self.N) + 1)
        for n in lengths:
            self.transcription(n)
            if self.rti:
                self.transcription(n, rti=True)
        return time.perf_counter() - t0

    # ---- internals ----------------------------------------------------------------------------
    def _estimate(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m = self.problem.model
        p = self.p
        if self.estimator is None:
            return obs[: m.nx].copy(), p
        y = obs[: m.ny]
        if self._u_prev is None:
            x = self.estimator.update(y, np.zeros(m.nu))
        else:
            x = self.estimator.step(self._u_prev, y)
        if self.use_estimated_parameters:
            est = self.estimator.parameters
            p = self.problem.parameters.replace(
                **{**dict(zip(m.parameter_names, p.tolist(), strict=True)), **est}
            ).as_array()
        return np.asarray(x, dtype=float), p

    def transcription(self, n: int, rti: bool = False) -> Transcription:
        """The (cached) transcription over ``n`` intervals; ``rti`` for the one-step solver."""
        cache = self._rti_cache if rti else self._cache
        if n not in cache:
            opts = dict(self.solver_options)
            solver = self.solver
            if self.rti and not rti:
                solver = "ipopt"  # the converged first solve of the real-time iteration
                opts = {}
            if rti:
                opts = {"max_iter": 1, **opts}
            cache[n] = make_transcription(
                self.problem, self.method, n, n * self.dt, solver, self.options, opts, self.tol
            )
        return cache[n]

    def _signals(self, tr: Transcription) -> tuple[np.ndarray, np.ndarray] | None:
        if self.problem.task.signals is None:
            return None
        return signal_grid(self.problem, self._k * self.dt + tr.grid())

    def _warm_start(self, tr: Transcription, n: int):
        plan = self._plan
        if plan is None:
            return None, None
        Lw, Lg = tr.stage_length()
        steps = self._k - self._plan_k
        if steps != 1:
            return None, None
        n_prev = len(plan.u)
        raw = plan.raw
        if n_prev == n + 1:  # shrinking: drop the first stage
            return raw["x"][Lw:], (raw["lam_x"][Lw:], raw["lam_g"][Lg:])
        if n_prev == n:  # receding: shift by one stage
            prev_tr = self._cache.get(n) or self._rti_cache.get(n)
            if prev_tr is None:
                return None, None
            w, lx, lg = prev_tr.shifted(plan)
            return w, (lx, lg)
        return None, None

    def _control(
        self, tr: Transcription, x: np.ndarray, p: np.ndarray, n: int, use_rti: bool
    ) -> np.ndarray:
        guess, lam = self._warm_start(tr, n)
        sol = tr.solve(x0=x, parameters=p, guess=guess, signals=self._signals(tr), lam=lam)
        self.last_solution = sol
        ok = sol.success or (use_rti and np.all(np.isfinite(sol.u)) and sol.status != "error")
        if ok:
            self._plan, self._plan_k = sol, self._k
            return sol.u[0]
        # fallback: the next control of the previous plan
        self.fallbacks += 1
        if self._plan is not None:
            j = self._k - self._plan_k
            if j < len(self._plan.u):
                return self._plan.u[j].copy()
            return self._plan.u[-1].copy()
        from baselines.ocp import control_guess

        return control_guess(self.problem)
