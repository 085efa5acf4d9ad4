"""Optimal-control baselines of the Manutec r3 (MODELS.md §2) and their execution in MuJoCo.

- :func:`solve` / :func:`solve_min_time` / :func:`solve_min_energy` / :func:`solve_obstacle`:
  the tasks of :mod:`ocp_envs.plants.manutec_r3.tasks` by the project's
  :class:`~baselines.collocation.DirectCollocation` (Radau, degree 3, Ipopt), on the closed form
  (``dynamics="closed"``) or on the Pinocchio model (``"pinocchio"``: its RNEA in SX, diagonal
  armature, i.e. the MuJoCo robot; ``"pinocchio-coupled"``: with the rotor-3 coupling, i.e. the
  closed form again). The final state is fixed exactly (rest at the target) through the bounds
  of the last grid state; the free final time of the minimum-time task is a decision variable.
- :func:`opti_collocation`: the same Radau collocation written plainly with ``casadi.Opti`` (MX)
  — the anchor of the benchmark — whose dynamics are either the closed form or
  :class:`~ocp_envs.plants.manutec_r3.pinocchio_model.PinocchioDynamics` (``pin.aba`` with the
  analytical ABA derivatives, one Callback call for all collocation points, quasi-Newton
  Hessian).
- Controllers with the leaderboard interface (``name``, ``reset(seed)``,
  ``predict(obs) -> (action, None)``): :class:`ReplayController` (the optimal voltages, open
  loop) and :class:`TrackingController` (computed torque on the Pinocchio model around the
  optimal trajectory). :func:`make_replay_controller` and :func:`make_tracking_controller` build
  them for any of the four envs.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from baselines.collocation import DirectCollocation, collocation_coefficients
from baselines.ocp import OCPSolution
from ocp_envs.core.task import Problem
from ocp_envs.core.validation import check_int, check_number
from ocp_envs.plants.manutec_r3.model import acceleration_function, manutec_r3_model
from ocp_envs.plants.manutec_r3.parameters import NOMINAL, START, TARGET, ManutecR3Parameters
from ocp_envs.plants.manutec_r3.pinocchio_model import (
    PinocchioDynamics,
    build_pinocchio_model,
    pinocchio_plant_model,
)
from ocp_envs.plants.manutec_r3.tasks import (
    ENERGY_TF,
    OBSTACLE,
    OBSTACLE_TF,
    Box,
    min_energy_task,
    min_time_task,
    obstacle_task,
)

DYNAMICS = ("closed", "pinocchio", "pinocchio-coupled")
TASKS = ("min_time", "min_energy", "obstacle")


def plant(dynamics: str = "closed", prm: ManutecR3Parameters = NOMINAL):
    """The PlantModel of ``dynamics`` (one of :data:`DYNAMICS`)."""
    if dynamics == "closed":
        return manutec_r3_model(prm)
    if dynamics == "pinocchio":
        return pinocchio_plant_model(prm)
    if dynamics == "pinocchio-coupled":
        return pinocchio_plant_model(prm, rotor_coupling=True)
    raise ValueError(f"dynamics = {dynamics!r} is not supported; allowed: {', '.join(DYNAMICS)}")


def make_problem(
    task: str = "min_energy",
    dynamics: str = "closed",
    n_intervals: int = 100,
    horizon: float | None = None,
    q0: Sequence[float] = START,
    q_target: Sequence[float] = TARGET,
    prm: ManutecR3Parameters = NOMINAL,
    speed_margin: float = 0.0,
    box: Box = OBSTACLE,
) -> Problem:
    """The Problem of ``task`` on ``dynamics``. ``speed_margin`` (0 ... 0.2) shrinks the joint-
    speed bounds by that fraction (a margin for a tracking controller)."""
    if task not in TASKS:
        raise ValueError(f"task = {task!r} is not supported; allowed: {', '.join(TASKS)}")
    margin = check_number("speed_margin", speed_margin, 0.0, 0.2)
    if margin > 0:
        prm = ManutecR3Parameters(
            **{
                **{k: getattr(prm, k) for k in prm.__dataclass_fields__ if k != "units"},
                "qd_max": tuple(v * (1 - margin) for v in prm.qd_max),
            }
        )
    m = plant(dynamics, prm)
    n = check_int("n_intervals", n_intervals, 2, 100_000)
    if task == "min_time":
        t = min_time_task(m, n_steps=n, q0=q0, q_target=q_target, prm=prm)
    elif task == "min_energy":
        t = min_energy_task(
            m,
            horizon=ENERGY_TF if horizon is None else horizon,
            n_steps=n,
            q0=q0,
            q_target=q_target,
            prm=prm,
        )
    else:
        t = obstacle_task(
            m, horizon=OBSTACLE_TF if horizon is None else horizon, n_steps=n, box=box, prm=prm
        )
    return Problem(m, t, m.default_parameters())


def transcription(
    problem: Problem, q_target: Sequence[float] | None = None, **kw: Any
) -> DirectCollocation:
    """A DirectCollocation (Radau d = 3, tol 1e-9) of ``problem``; with ``q_target`` the final
    state is fixed at rest there (otherwise only the task's terminal constraint holds)."""
    opts = {"degree": 3, "scheme": "radau", "tol": 1e-9, **kw}
    tr = DirectCollocation(problem, **opts)
    if q_target is not None:
        fix_final_state(tr, q_target)
    return tr


def fix_final_state(tr: DirectCollocation, q_target: Sequence[float]) -> None:
    """Fix the last grid state of ``tr`` to rest at ``q_target`` (through its bounds)."""
    xT = np.concatenate([np.asarray(q_target, dtype=float), np.zeros(3)])
    idx = tr.nlp_builder.slices["x"][-1]
    tr._lbw[idx] = xT
    tr._ubw[idx] = xT


def linear_guess(tr: DirectCollocation, q0: Sequence[float], qT: Sequence[float], tf: float):
    """A primal guess for ``tr``: the smooth rest-to-rest profile ``q0 + (qT - q0) s(t)``,
    ``s = 3 (t/tf)^2 - 2 (t/tf)^3``, its speeds, zero voltages."""
    b = tr.nlp_builder
    w0 = tr._w0.copy()
    q0, qT = np.asarray(q0, float), np.asarray(qT, float)
    tau = collocation_coefficients(tr.degree, tr.scheme)[0]

    def x_at(s):
        pos = q0 + (qT - q0) * (3 * s**2 - 2 * s**3)
        vel = (qT - q0) * (6 * s - 6 * s**2) / tf
        return np.concatenate([pos, vel])

    for k, idx in enumerate(b.index("x")):
        w0[idx] = x_at(k / tr.N)
    d, M = tr.degree, tr.elements
    xc = b.index("xc").reshape(tr.N, M, d, 6)
    for k in range(tr.N):
        for e in range(M):
            for j in range(d):
                w0[xc[k, e, j]] = x_at((k + (e + tau[j + 1]) / M) / tr.N)
    if tr.free_time:
        w0[b.slices["tf"][0]] = tf
    return w0


@dataclass
class Result:
    """An optimum: the solution, the transcription and the problem."""

    solution: OCPSolution
    transcription: DirectCollocation
    problem: Problem
    q0: np.ndarray
    q_target: np.ndarray

    @property
    def objective(self) -> float:
        return self.solution.objective

    @property
    def tf(self) -> float:
        return self.solution.tf


def solve(
    task: str = "min_energy",
    dynamics: str = "closed",
    n_intervals: int = 100,
    horizon: float | None = None,
    q0: Sequence[float] = START,
    q_target: Sequence[float] = TARGET,
    prm: ManutecR3Parameters = NOMINAL,
    speed_margin: float = 0.0,
    control: str = "piecewise",
    guess: np.ndarray | OCPSolution | None = None,
    tol: float = 1e-9,
    **kw: Any,
) -> Result:
    """Solve a Manutec r3 task (see :func:`make_problem`); ``success`` is in the solution."""
    pr = make_problem(task, dynamics, n_intervals, horizon, q0, q_target, prm, speed_margin, **kw)
    tr = transcription(pr, q_target, control=control, tol=tol)
    if guess is None and task != "min_time":
        # the smooth rest-to-rest profile; for the minimum-time task the transcription's own
        # guess (simulated constant voltages) converges in fewer iterations
        guess = linear_guess(tr, q0, q_target, pr.task.horizon)
    sol = tr.solve(x0=np.concatenate([np.asarray(q0, float), np.zeros(3)]), guess=guess)
    return Result(sol, tr, pr, np.asarray(q0, float), np.asarray(q_target, float))


def solve_min_time(dynamics: str = "closed", n_intervals: int = 100, **kw: Any) -> Result:
    """Minimum time START -> TARGET (free final time), MODELS.md §2."""
    return solve("min_time", dynamics, n_intervals, **kw)


def solve_min_energy(dynamics: str = "closed", n_intervals: int = 100, **kw: Any) -> Result:
    """Minimum energy START -> TARGET in 0.53 s, MODELS.md §2."""
    return solve("min_energy", dynamics, n_intervals, **kw)


def solve_obstacle(dynamics: str = "closed", n_intervals: int = 160, **kw: Any) -> Result:
    """Minimum energy START -> TARGET in 0.8 s around the work-cell box (path constraints on the
    collision spheres of arm 3)."""
    return solve("obstacle", dynamics, n_intervals, **kw)


# ---- a plain Opti collocation (the benchmark's anchor), closed form or Pinocchio Callback ------
def opti_collocation(
    task: str = "min_energy",
    n_intervals: int = 60,
    dynamics: str = "closed",
    degree: int = 3,
    tol: float = 1e-8,
    max_iter: int = 3000,
) -> dict[str, Any]:
    """Radau collocation with ``casadi.Opti`` (MX graph, Ipopt); ``dynamics="closed"`` (exact
    Hessian) or ``"pinocchio-callback"`` (:class:`PinocchioDynamics`, L-BFGS Hessian).

    Returns ``{"objective", "tf", "success", "seconds", "iterations", "X", "U"}``.
    """
    if task not in ("min_time", "min_energy"):
        raise ValueError(f"task = {task!r} is not supported; allowed: min_time, min_energy")
    if dynamics not in ("closed", "pinocchio-callback"):
        raise ValueError(
            f"dynamics = {dynamics!r} is not supported; allowed: closed, pinocchio-callback"
        )
    N, d = check_int("n_intervals", n_intervals, 2, 100_000), degree
    prm = NOMINAL
    tau, C, D, _ = collocation_coefficients(d, "radau")
    opti = ca.Opti()
    X = opti.variable(6, N + 1)
    Xc = opti.variable(6, N * d)
    U = opti.variable(3, N)
    tf = opti.variable() if task == "min_time" else ENERGY_TF
    h = tf / N
    Ucol = ca.horzcat(*[U[:, k] for k in range(N) for _ in range(d)])
    if dynamics == "closed":
        qdd = acceleration_function(prm).map(N * d)
        F = ca.vertcat(Xc[3:, :], qdd(Xc[:3, :], Xc[3:, :], Ucol, 0.0))
    else:
        cb = PinocchioDynamics(prm, n=1, name="pin_fd")
        F = cb.map(N * d)(Xc, Ucol)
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
    q0, qT = np.asarray(START), np.asarray(TARGET)
    s = np.linspace(0, 1, N + 1)
    opti.set_initial(X[:3, :], (q0[:, None] + (qT - q0)[:, None] * (3 * s**2 - 2 * s**3)))
    sc = np.array([(k + tau[j]) / N for k in range(N) for j in range(1, d + 1)])
    opti.set_initial(Xc[:3, :], (q0[:, None] + (qT - q0)[:, None] * (3 * sc**2 - 2 * sc**3)))
    if task == "min_time":
        opti.subject_to(opti.bounded(0.2, tf, 1.0))
        opti.set_initial(tf, 0.5)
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
    opti.solver("ipopt", opts)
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
        "tf": float(get(tf)) if task == "min_time" else ENERGY_TF,
        "success": ok and bool(stats.get("success", False)),
        "seconds": seconds,
        "iterations": int(stats.get("iter_count", 0)),
        "X": np.array(get(X)).T,
        "U": np.array(get(U)).T,
    }


# ---- execution in MuJoCo ------------------------------------------------------------------------
def resample_controls(sol: OCPSolution, dt: float, n_steps: int) -> np.ndarray:
    """The optimal piecewise-constant voltages on the env's grid of ``n_steps`` intervals of
    ``dt``: each env step takes the OCP control at the step's midpoint (the last one after
    ``tf``: zero, the robot then holds against gravity only by feedback)."""
    t_mid = (np.arange(n_steps) + 0.5) * dt
    k = np.minimum((t_mid / (sol.tf / len(sol.u))).astype(int), len(sol.u) - 1)
    u = sol.u[k].copy()
    u[t_mid > sol.tf] = 0.0
    return u


class ReplayController:
    """Open-loop replay of optimal voltages, one per env step (leaderboard policy interface);
    zero voltage once the sequence is used up.

    With ``plan`` (a callable ``(q0, q_target) -> controls (steps, 3)``) the sequence is planned
    at the first step of every episode from the observed start and target (the Reach env).
    """

    def __init__(
        self,
        controls: np.ndarray | None = None,
        name: str = "manutec-ocp-replay",
        plan: Any = None,
    ):
        if controls is None and plan is None:
            raise ValueError("ReplayController needs controls or a plan")
        self.plan = plan
        self.controls = None if controls is None else self._check(controls)
        self.name = name
        self._k = 0

    @staticmethod
    def _check(controls: np.ndarray) -> np.ndarray:
        u = np.asarray(controls, dtype=float)
        if u.ndim != 2 or u.shape[1] != 3 or not np.all(np.isfinite(u)):
            raise ValueError(f"controls must be a finite (steps, 3) array, got shape {u.shape}")
        return u

    def reset(self, seed: int | None = None) -> None:
        self._k = 0
        if self.plan is not None:
            self.controls = None

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        if self.controls is None:
            obs = np.asarray(obs, dtype=float)
            self.controls = self._check(self.plan(obs[0:3].copy(), obs[6:9].copy()))
        k = self._k
        self._k += 1
        if k >= len(self.controls):
            return np.zeros(3), None
        return self.controls[k].copy(), None


class Reference:
    """A reference trajectory from an OCP solution: ``q, qd`` by cubic Hermite interpolation of
    the grid states (slopes from the model's right-hand side), ``qdd`` and the feedforward
    voltage by the solution's piecewise-constant control; after ``tf``: rest at the end."""

    def __init__(self, sol: OCPSolution, problem: Problem):
        self.t = np.asarray(sol.t, dtype=float)
        self.x = np.asarray(sol.x, dtype=float)
        self.u = np.asarray(sol.u, dtype=float)
        self.tf = float(sol.tf)
        f = problem.model.f
        p = problem.p
        self.xdot = np.array(
            [
                np.array(f(self.x[k], self.u[min(k, len(self.u) - 1)], [], p)).ravel()
                for k in range(len(self.x))
            ]
        )
        # derivative at interval starts with that interval's control, at ends with the previous
        self.xdot_end = np.array(
            [np.array(f(self.x[k + 1], self.u[k], [], p)).ravel() for k in range(len(self.u))]
        )

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(x_ref (6), qdd_ref (3), u_ff (3))`` at time ``t``."""
        if t >= self.tf:
            return self.x[-1].copy(), np.zeros(3), np.zeros(3)
        h = self.tf / len(self.u)
        k = min(int(t / h), len(self.u) - 1)
        s = (t - self.t[k]) / h
        x0, x1 = self.x[k], self.x[k + 1]
        m0, m1 = self.xdot[k] * h, self.xdot_end[k] * h
        h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
        h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
        x = h00 * x0 + h10 * m0 + h01 * x1 + h11 * m1
        qdd = (1 - s) * self.xdot[k][3:] + s * self.xdot_end[k][3:]
        return x, qdd, self.u[k].copy()


class TrackingController:
    """Computed-torque feedback on the Pinocchio model around an optimal trajectory:

        tau = Fc u_ref(t) + M(q) (Kp (q_ref(t) - q) + Kd (qd_ref(t) - qd)),   u = tau / Fc

    clipped to +-7.5 V, ``u_ref`` the optimal voltage (the feedforward: the exact inverse
    dynamics of the planning model along the reference), ``M`` from ``pin.crba`` of the nominal
    robot (payload ``payload``); after the plan's ``tf`` it holds the target with
    ``tau = rnea(q, qd, Kp e + Kd e')`` (gravity and Coriolis compensated). The reference is
    read at the start of each step.
    Gains ``Kp = wn^2``, ``Kd = 2 zeta wn`` (default ``wn`` = 30 rad/s, ``zeta`` = 1).

    With ``plan`` (a callable ``(q0, q_target) -> (OCPSolution, Problem)``) the reference is
    planned at the first step of every episode from the observed start and target (the Reach
    env); otherwise ``reference`` is fixed.
    """

    def __init__(
        self,
        reference: Reference | None = None,
        plan: Any = None,
        dt: float = 0.005,
        wn: float = 30.0,
        zeta: float = 1.0,
        payload: float = 0.0,
        name: str = "manutec-ocp-tracking",
    ):
        import pinocchio as pin

        if reference is None and plan is None:
            raise ValueError("TrackingController needs a reference or a plan")
        self.reference = reference
        self.plan = plan
        self.dt = check_number("dt", dt, 0.0, 1.0, low_open=True)
        wn = check_number("wn", wn, 0.0, 1000.0, low_open=True)
        zeta = check_number("zeta", zeta, 0.0, 10.0, low_open=True)
        self.kp, self.kd = wn**2, 2 * zeta * wn
        self.prm = NOMINAL.with_payload(payload)
        self._pin = pin
        self._model = build_pinocchio_model(self.prm)
        self._data = self._model.createData()
        self._fc = np.asarray(self.prm.Fc)
        self.name = name
        self._k = 0
        self.last_plan: OCPSolution | None = None

    def reset(self, seed: int | None = None) -> None:
        self._k = 0
        if self.plan is not None:
            self.reference = None

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        obs = np.asarray(obs, dtype=float)
        q, qd = obs[0:3], obs[3:6]
        if self.reference is None:
            sol, problem = self.plan(q.copy(), obs[6:9].copy())
            if not sol.success:
                raise RuntimeError(f"the plan did not converge: {sol.message}")
            self.last_plan = sol
            self.reference = Reference(sol, problem)
        t = self._k * self.dt
        self._k += 1
        x_ref, _, u_ff = self.reference(t)
        a_fb = self.kp * (x_ref[:3] - q) + self.kd * (x_ref[3:] - qd)
        pin = self._pin
        M = pin.crba(self._model, self._data, q)
        M = np.triu(M) + np.triu(M, 1).T
        if t < self.reference.tf:
            tau = self._fc * u_ff + M @ a_fb
        else:  # after the plan: hold the target (gravity and Coriolis compensated)
            tau = pin.rnea(self._model, self._data, q, qd, a_fb)
        u = np.clip(tau / self._fc, -self.prm.u_max, self.prm.u_max)
        return u, None


# ---- controllers for each env -------------------------------------------------------------------
def _env_task(env: Any) -> tuple[str, Any]:
    u = getattr(env, "unwrapped", env)
    kind = getattr(u, "kind", None)
    if kind not in ("min_energy", "min_time", "reach", "obstacle"):
        raise ValueError(f"env {env!r} is not a Manutec r3 env (kind = {kind!r})")
    return kind, u


def plan_for_env(env: Any, dynamics: str = "pinocchio", speed_margin: float = 0.0) -> Result:
    """The optimal trajectory for ``env``'s (current) task on the control grid of the env:

    - MinEnergy: minimum energy in 0.53 s, N = 106 (one interval per 5 ms step);
    - MinTime: the minimum time tf* (N = 100), then minimum energy in the shortest whole
      number K of 5 ms steps above it (nominal: K = 100, 0.5 s), N = K;
    - Obstacle: minimum energy around the box in 0.8 s, N = 160;
    - Reach: minimum energy over the episode's 1.5 s, N = 150 (10 ms intervals).
    """
    kind, u = _env_task(env)
    prm = u.nominal  # the nominal payload: a random draw stays unknown to the plan
    q0, qT = tuple(u.state[:3].tolist()), tuple(u.target.tolist())
    if kind == "min_energy":
        return solve("min_energy", dynamics, 106, prm=prm, speed_margin=speed_margin)
    if kind == "min_time":
        fastest = solve("min_time", dynamics, 100, prm=prm, speed_margin=speed_margin)
        if not fastest.solution.success:
            return fastest
        steps = int(np.ceil((fastest.tf + 1e-4) / u.dt))
        return solve(
            "min_energy",
            dynamics,
            steps,
            horizon=steps * u.dt,
            prm=prm,
            speed_margin=speed_margin,
        )
    if kind == "obstacle":
        return solve("obstacle", dynamics, 160, prm=prm, speed_margin=speed_margin)
    return solve(
        "min_energy",
        dynamics,
        150,
        horizon=u.horizon,
        q0=q0,
        q_target=qT,
        prm=prm,
        speed_margin=speed_margin,
    )


def make_replay_controller(env: Any, dynamics: str = "pinocchio") -> ReplayController:
    """Open-loop replay of the optimum of :func:`plan_for_env` for ``env`` (Reach: planned at
    the first step of each episode from the observed start and target)."""
    kind, u = _env_task(env)
    if kind == "reach":
        horizon, dt, n_steps, prm = u.horizon, u.dt, u.n_steps, u.nominal

        def plan(q0: np.ndarray, qT: np.ndarray) -> np.ndarray:
            res = solve(
                "min_energy",
                dynamics,
                150,
                horizon=horizon,
                q0=tuple(q0),
                q_target=tuple(qT),
                prm=prm,
            )
            if not res.solution.success:
                raise RuntimeError(f"the plan did not converge: {res.solution.message}")
            return resample_controls(res.solution, dt, n_steps)

        return ReplayController(plan=plan, name=f"manutec-replay[{dynamics}]")
    res = plan_for_env(env, dynamics)
    if not res.solution.success:
        raise RuntimeError(f"the plan did not converge: {res.solution.message}")
    return ReplayController(
        resample_controls(res.solution, u.dt, u.n_steps), name=f"manutec-replay[{dynamics}]"
    )


def make_tracking_controller(
    env: Any, dynamics: str = "closed", speed_margin: float = 0.02, **kw: Any
) -> TrackingController:
    """Computed-torque tracking of the optimum for ``env`` (Reach: re-planned each episode from
    the observation). ``speed_margin`` keeps the reference 2 % inside the speed bounds."""
    kind, u = _env_task(env)
    payload = float(u.nominal.payload)
    if kind == "reach":
        horizon = u.horizon

        def plan(q0: np.ndarray, qT: np.ndarray):
            res = solve(
                "min_energy",
                dynamics,
                150,
                horizon=horizon,
                q0=tuple(q0),
                q_target=tuple(qT),
                prm=NOMINAL.with_payload(payload),
                speed_margin=speed_margin,
            )
            return res.solution, res.problem

        return TrackingController(
            plan=plan, dt=u.dt, payload=payload, name="manutec-tracking", **kw
        )
    res = plan_for_env(env, dynamics, speed_margin)
    if not res.solution.success:
        raise RuntimeError(f"the plan did not converge: {res.solution.message}")
    return TrackingController(
        Reference(res.solution, res.problem),
        dt=u.dt,
        payload=payload,
        name="manutec-tracking",
        **kw,
    )
