"""The truck seat actuator's controllers (``ocp_envs/TruckRideComfort-v0``, docs/models/truck.md):
the passive seat, skyhook damping on the measured seat acceleration, a full-state LQR with road
preview on the model linearised at the equilibrium, and a full-state NMPC with road preview on
the nonlinear model.

Observation (the env's docstring): ``[a_seat, a_chassis, seat_travel, susp_rear_travel,
susp_front_travel, t, z_front(t + j dt), j = 0 .. preview_steps]``, SI units; the action is
the seat force ``F`` [N], ``|F| <= 1000``, projected onto the box as the last operation.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg

from baselines.actions import project
from ocp_envs.core.model import PlantModel
from ocp_envs.core.validation import check_int, check_number
from ocp_envs.plants.truck.model import F_MAX, WHEELBASE
from ocp_envs.plants.truck.tasks import DT, seat_travel, weighted_acceleration

F_LOW, F_HIGH = np.array([-F_MAX]), np.array([F_MAX])
"""The seat force's bounds [N] as arrays: every action is projected onto them."""

# observation layout of TruckRideComfort-v0
OBS_A_SEAT, OBS_A_CHASSIS, OBS_SEAT_TRAVEL, OBS_SUSP_REAR, OBS_SUSP_FRONT, OBS_T, OBS_ROAD = range(
    7
)

SKYHOOK_DAMPING = 64000.0
"""``c_sky`` [N s/m] of :class:`Skyhook`. The sweep :func:`baselines.truck.tuning.skyhook_sweep`
(c_sky 0 ... 128000, tau 0.3 / 1 / 3 s, kappa 0 / 0.5 / 1; seeds 0-2 of the default road, 5 s)
finds ``J`` falling with ``c_sky`` all the way (kappa = 1, tau = 0.3 s: 4.2e-4 at 16000, 9.2e-5
at 32000, 2.0e-5 at 64000, 1.1e-5 at 128000; passive 0.57), the seat held ever closer to
inertial rest. The sampled loop ``m_st v' = -c_sky v`` is stable only for ``c_sky dt / m_st <
2`` (200000 N s/m at 100 kg): 64000 keeps a factor 3 (2.8 with the seat 10 % lighter, the robust
split) and, unlike 128000 (``c_sky dt / m_st = 1.28``: an oscillating, sign-alternating
correction), a monotone one."""
SKYHOOK_TAU = 0.3
"""Time constant ``tau`` [s] of :class:`Skyhook`'s leaky integrator (the same sweep: best of
0.3 / 1 / 3 s at every ``c_sky >= 16000``; corner 0.53 Hz, below the seat's 1.8 Hz)."""
SKYHOOK_SPRING = 1.0
"""Fraction ``kappa`` of the seat spring force that :class:`Skyhook` cancels (the same sweep:
1 beats 0.5 and 0 at every damping, e.g. 1.6e-3 / 3.7e-3 / 1.1e-2 at 8000 N s/m)."""

PREVIEW_LQR_SEAT_TRAVEL_WEIGHT = 0.1
"""``q_s`` [1/s^4] of :class:`PreviewLQR`. Tried on the default road (5 s): ``q_s`` = 1e4 /
1e3 / 1e2 give ``J`` ~ 0.17 / 0.07 / 4e-3 (seeds 0-1, ``r`` = 1e-10 ... 1e-8), ``q_s`` = 10 /
1 / 0.1 give 6e-5 / 1e-6 / 7e-8 (seeds 0-2, ``r = 1e-9``), every episode inside the rattle
space; 0.1 is the smallest tried."""
PREVIEW_LQR_FORCE_WEIGHT = 1e-9
"""``r`` [(m/s^2)^2 / N^2] of :class:`PreviewLQR` (1e-10 ... 1e-8 change ``J`` by < 3 %;
1e-6 quadruples it at ``q_s = 100``)."""

PREVIEW_NMPC_HORIZON = 10
"""``horizon`` [1 ms intervals] of :class:`PreviewNMPC`. On seed 1000 of the default road (0.3 s,
1 substep) 10, 20 and 50 give the same ``J`` = 4.90217e-10 to 6 digits, 5e-6 above that
episode's optimum ``J*`` = 4.902152e-10 (preview LQR: 7.09e-10), and a step's cost grows with the
horizon: the actuator cancels the seat suspension's force from step to step, so a short look
ahead suffices."""


class TruckPolicy:
    """What the truck's controllers share: ``predict`` checks the observation's layout, asks
    :meth:`force` for the raw force [N] and projects it onto ``|F| <= 1000 N``."""

    name = "truck-policy"

    def reset(self, seed: int | None = None) -> None:
        return None

    def force(self, obs: np.ndarray) -> float:
        raise NotImplementedError

    def _wheel_heights(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The road heights under the front wheel (the observation's preview, ``preview + 1``
        values from now) and under the rear wheel (the front's ``delay`` steps earlier, kept in
        ``_history``, then the preview), updating the history. Needs ``preview``, ``delay``
        and ``_history`` (``delay + 1`` zeros at reset: a level road before the start)."""
        front = obs[OBS_ROAD:]
        if front.size != self.preview + 1:
            raise ValueError(
                f"observation has {front.size - 1} preview steps; {type(self).__name__} was "
                f"built for {self.preview}"
            )
        self._history = np.concatenate([self._history[1:], front[:1]])
        return front, np.concatenate([self._history, front[1:]])

    def predict(
        self,
        obs: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """The seat force for observation ``obs`` (``state``, ``episode_start`` and
        ``deterministic`` are the Stable-Baselines3 interface's; all three policies are
        deterministic)."""
        obs = np.asarray(obs, dtype=float)
        if obs.ndim != 1 or obs.size <= OBS_ROAD:
            raise ValueError(
                f"{type(self).__name__} needs a TruckRideComfort-v0 observation, got shape "
                f"{obs.shape}"
            )
        return project(self.force(obs), F_LOW, F_HIGH), None


class Passive(TruckPolicy):
    """The passive seat: ``F = 0`` every step."""

    def __init__(self) -> None:
        self.name = "passive"

    def force(self, obs: np.ndarray) -> float:
        return 0.0


class Skyhook(TruckPolicy):
    """Skyhook damping of the seat with the seat spring force cancelled.

    The seat's absolute velocity is not measured; it is estimated from the measured seat
    acceleration by a leaky integrator (a first-order high-pass of the integral, corner
    ``1 / (2 pi tau)``, which removes the accelerometer's drift and bias)::

        v_k = lambda v_{k-1} + dt a_seat,k,      lambda = exp(-dt / tau),

    and the force is::

        F = sat(-c_sky v_k + kappa k_st s_k, +-1000 N),

    with ``s_k`` the measured seat travel ``z_st - z_cb`` [m] and ``k_st`` the seat spring's
    stiffness (the env's nominal parameter): ``kappa = 1`` cancels the spring's force variation
    ``-k_st s`` on the seat (its preload carries the driver's weight, unchanged), so the seat
    is held only by its damper and the skyhook. The seat damper's force needs the travel rate,
    which is not measured: it is left in place. Gains: :data:`SKYHOOK_DAMPING`,
    :data:`SKYHOOK_TAU`, :data:`SKYHOOK_SPRING` (:func:`baselines.truck.tuning.skyhook_sweep`).
    """

    def __init__(
        self,
        k_st: float,
        damping: float = SKYHOOK_DAMPING,
        tau: float = SKYHOOK_TAU,
        spring: float = SKYHOOK_SPRING,
        dt: float = DT,
    ):
        self.k_st = check_number("k_st [N/m]", k_st, 0.0, 1e8)
        self.damping = check_number("damping [N s/m]", damping, 0.0, 1e6)
        self.tau = check_number("tau [s]", tau, 0.0, 1e3, low_open=True)
        self.spring = check_number("spring (fraction of k_st)", spring, 0.0, 2.0)
        self.dt = check_number("dt [s]", dt, 0.0, 1.0, low_open=True)
        self.leak = math.exp(-self.dt / self.tau)
        self.velocity = 0.0
        self.name = f"skyhook[{self.damping:g} N s/m, tau {self.tau:g} s, k {self.spring:g}]"

    def reset(self, seed: int | None = None) -> None:
        self.velocity = 0.0

    def force(self, obs: np.ndarray) -> float:
        self.velocity = self.leak * self.velocity + self.dt * obs[OBS_A_SEAT]
        return -self.damping * self.velocity + self.spring * self.k_st * obs[OBS_SEAT_TRAVEL]


def linearised(
    model: PlantModel, parameters: np.ndarray, dt: float = DT
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, E)`` of ``x_{k+1} = A x_k + B F_k + E (w_k + w_{k+1}) / 2``: the env's model
    linearised at the equilibrium (``x = 0``, ``F = 0``, road 0) and discretised exactly for a
    held force and a held road input (the mean of the grid points around the interval: the
    simulator interpolates the road linearly). The direction-dependent dampers are linearised
    at ``d' = 0``, where the model takes the rebound coefficient (``d' > 0`` is compression)."""
    nx, nu, nw = model.nx, model.nu, model.nw
    x, u, w, p = model.x, model.u, model.w, model.p
    rhs = model.rhs_expr(x, u, w, p)
    jac = ca.Function("truck_jac", [x, u, w, p], [ca.jacobian(rhs, ca.vertcat(x, u, w))])
    J = np.array(jac(np.zeros(nx), np.zeros(nu), np.zeros(nw), parameters))
    M = np.zeros((nx + nu + nw, nx + nu + nw))
    M[:nx] = J * dt
    Phi = scipy.linalg.expm(M)
    return Phi[:nx, :nx], Phi[:nx, nx : nx + nu], Phi[:nx, nx + nu :]


def cost_rows(model: PlantModel, parameters: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows ``c_w``, ``c_s`` with ``a_w = c_w . x`` (the ``W_k``-weighted seat acceleration,
    linear in the filter states) and ``seat_travel = c_s . x`` [m]."""
    if "wk1" not in model.state_names:
        raise ValueError("PreviewLQR needs the W_k-weighted env (weighting='Wk')")
    xs, us, _, ps = model.views(model.x, model.u, model.w, model.p)
    rows = ca.Function(
        "truck_cost_rows",
        [model.x, model.u, model.p],
        [
            ca.jacobian(weighted_acceleration(xs), model.x),
            ca.jacobian(seat_travel(xs, us, ps), model.x),
        ],
    )
    c_w, c_s = rows(np.zeros(model.nx), np.zeros(model.nu), parameters)
    return np.array(c_w).ravel(), np.array(c_s).ravel()


class PreviewLQR(TruckPolicy):
    """Discrete LQR with road preview, full-state feedback (a reference controller).

    On the linearised model of :func:`linearised` (nominal parameters), the stage cost is::

        dt (a_w^2 + q_s seat_travel^2 + r F^2),

    ``a_w`` the ``W_k``-weighted seat acceleration (the env's objective), the seat travel term
    keeping the seat inside its rattle space and making the seat's position detectable (with
    ``a_w`` alone it is not). ``P`` solves the DARE (``scipy.linalg.solve_discrete_are``); with
    ``G = (r dt + B' P B)^-1 B'``, ``K = G P A`` and ``A_c = A - B K`` the optimal control with
    the road inputs ``d_{k+j}`` known over the preview (the LQ preview law, Tomizuka 1975) is::

        F_k = -K x_k - G sum_{j=0}^{N} (A_c')^j P E d_{k+j},

    the road beyond the preview taken as 0. The front wheel's heights are the observation's
    preview (``N = preview_steps - 1``; the rates are their differences over ``dt``); the rear
    wheel's are the front wheel's ``wheelbase / speed`` earlier, kept from past observations
    (level road before the start). The truck's state is not observed: this controller reads
    the true state ``env.unwrapped.state`` every step (as the robot's tracking does), so it is
    a full-state-feedback reference, not an output-feedback controller.
    """

    def __init__(
        self,
        env: Any,
        speed: float,
        seat_travel_weight: float = PREVIEW_LQR_SEAT_TRAVEL_WEIGHT,
        force_weight: float = PREVIEW_LQR_FORCE_WEIGHT,
    ):
        u = env.unwrapped
        self._env = u
        model, params = u.problem.model, np.asarray(u.problem.p, dtype=float)
        self.speed = check_number("speed [m/s]", speed, 0.0, 100.0, low_open=True)
        q_s = check_number("seat_travel_weight", seat_travel_weight, 0.0, 1e12, low_open=True)
        r = check_number("force_weight", force_weight, 0.0, 1e6, low_open=True)
        self.preview = check_int("preview_steps", u.preview_steps, 1, 10_000)
        self.delay = round(WHEELBASE / self.speed / DT)  # steps, rear wheel behind the front
        A, B, E = linearised(model, params)
        c_w, c_s = cost_rows(model, params)
        Q = DT * (np.outer(c_w, c_w) + q_s * np.outer(c_s, c_s))
        R = np.array([[DT * r]])
        P = scipy.linalg.solve_discrete_are(A, B, Q, R)
        G = np.linalg.solve(R + B.T @ P @ B, B.T)
        self.K = G @ P @ A
        Ac_T = (A - B @ self.K).T
        gains = np.empty((self.preview, E.shape[1]))
        v = P @ E
        for j in range(self.preview):
            gains[j] = (G @ v).ravel()
            v = Ac_T @ v
        self.preview_gains = gains  # F_k -= sum_j gains[j] . d_{k+j}
        self._history = np.zeros(0)
        self.name = f"preview-lqr[q_s {q_s:g}, r {r:g}, N {self.preview}]"

    def reset(self, seed: int | None = None) -> None:
        self._history = np.zeros(self.delay + 1)  # front heights at k - delay .. k (level start)

    def _road(self, obs: np.ndarray) -> np.ndarray:
        """The interval inputs ``d_{k+j} = (w_{k+j} + w_{k+j+1}) / 2``, ``j = 0 .. N - 1``."""
        front, rear = self._wheel_heights(obs)
        rear = rear[: self.preview + 1]
        w = np.empty((self.preview + 1, 4))
        for col, z in ((0, front), (2, rear)):
            w[:, col] = z
            w[:-1, col + 1] = np.diff(z) / DT
            w[-1, col + 1] = w[-2, col + 1]
        return 0.5 * (w[:-1] + w[1:])

    def force(self, obs: np.ndarray) -> float:
        if self._history.size == 0:
            raise ValueError("PreviewLQR.predict before reset")
        d = self._road(obs)
        return -(self.K @ self._env.state).item() - float(np.sum(self.preview_gains * d))


class PreviewNMPC(TruckPolicy):
    """Receding-horizon NMPC with road preview on the nonlinear model, full-state feedback (a
    reference controller).

    Every step it solves the ride-comfort problem over the next ``horizon`` 1 ms intervals from
    the true state ``env.unwrapped.state`` (as :class:`PreviewLQR`, a full-state reference):
    multiple shooting on the env's own model and task (objective ``int a_w^2 dt``, the seat
    travel and state bounds as constraints, ``|F| <= 1000 N``) with RK4 at ``substeps`` per
    interval, the road over the horizon from the observation's preview (front wheel) and from
    past observations (the rear wheel, ``wheelbase / speed`` behind), the rates by differences
    over ``dt``. Ipopt, warm-started from the previous plan shifted one stage, at most
    ``max_iter`` iterations; the first control is applied. A failed solve applies the next
    control of the previous plan (``fallbacks`` counts them).
    """

    def __init__(
        self,
        env: Any,
        speed: float,
        horizon: int = PREVIEW_NMPC_HORIZON,
        substeps: int = 1,
        max_iter: int = 30,
    ):
        from baselines.shooting import MultipleShooting
        from ocp_envs.core.simulator import RK4Simulator

        u = env.unwrapped
        self._env = u
        self.speed = check_number("speed [m/s]", speed, 0.0, 100.0, low_open=True)
        self.preview = check_int("preview_steps", u.preview_steps, 1, 10_000)
        self.H = check_int("horizon", horizon, 1, self.preview)
        self.delay = round(WHEELBASE / self.speed / DT)
        problem = u.problem
        sim = RK4Simulator(problem.model, DT, check_int("substeps", substeps, 1, 100))
        self._tr = MultipleShooting(
            problem,
            n_intervals=self.H,
            horizon=self.H * DT,
            simulator=sim,
            mapped=False,
            tol=1e-8,
            solver_options={"ipopt.max_iter": check_int("max_iter", max_iter, 1, 3000)},
        )
        self._p = np.asarray(problem.p, dtype=float)
        self._nr = problem.nr
        self.name = f"preview-nmpc[H {self.H} ms, RK4 x{substeps}]"
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        self._history = np.zeros(self.delay + 1)
        self._plan = None
        self._k_plan = 0
        self.fallbacks = 0

    def _road_grid(self, obs: np.ndarray) -> np.ndarray:
        """``w`` at the horizon's ``H + 1`` grid points (front, then rear wheel)."""
        front, rear = self._wheel_heights(obs)
        n = self.H + 1
        w = np.empty((n, 4))
        for col, z in ((0, front[: n + 1]), (2, rear[: n + 1])):
            w[:, col] = z[:n]
            w[:, col + 1] = np.diff(z[: n + 1]) / DT
        return w

    def force(self, obs: np.ndarray) -> float:
        w = self._road_grid(obs)
        signals = (w, np.zeros((self.H + 1, self._nr)))
        x = self._env.state
        guess, lam = None, None
        if self._plan is not None and self._plan.success:
            xg, lam_x, lam_g = self._tr.shifted(self._plan)
            guess, lam = xg, (lam_x, lam_g)
        sol = self._tr.solve(x0=x, parameters=self._p, guess=guess, signals=signals, lam=lam)
        usable = sol.u is not None and bool(np.all(np.isfinite(sol.u)))
        if sol.success or (usable and self._plan is None):
            self._plan, self._k_plan = sol, 0
            return float(np.asarray(sol.u)[0, 0])
        self.fallbacks += 1
        if self._plan is None:
            return 0.0  # nothing usable yet: the passive seat
        self._k_plan += 1
        u_prev = np.asarray(self._plan.u)
        return float(u_prev[min(self._k_plan, len(u_prev) - 1), 0])
