"""MuJoCo-stepped Gymnasium envs of the Manutec r3 (MODELS.md §2).

``ocp_envs/ManutecR3MinEnergy-v0``, ``ocp_envs/ManutecR3MinTime-v0``,
``ocp_envs/ManutecR3Reach-v0`` and ``ocp_envs/ManutecR3Obstacle-v0``; the shared mechanics are
in :class:`ManutecR3Env`, whose docstring is the reference for all four.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from ocp_envs.core.copying import Copyable
from ocp_envs.core.task import Problem
from ocp_envs.core.validation import (
    check_int,
    check_number,
    check_options,
    check_parameter_options,
    real_vector,
)
from ocp_envs.plants.manutec_r3.mjcf import TIMESTEP, manutec_r3_mjcf
from ocp_envs.plants.manutec_r3.model import forward_kinematics_np, manutec_r3_model
from ocp_envs.plants.manutec_r3.parameters import (
    NOMINAL,
    PAYLOAD_MAX,
    START,
    TARGET,
)
from ocp_envs.plants.manutec_r3.tasks import (
    COLLISION_POINTS,
    COLLISION_RADIUS,
    ENERGY_TF,
    OBSTACLE,
    OBSTACLE_TF,
    REACH_HORIZON,
    SPEED_WEIGHT,
    SUCCESS_TOL,
    Box,
    box_signed_distance_np,
    min_energy_task,
    min_time_task,
    obstacle_task,
    sample_reach,
)

CONTROL_INTERVAL = 0.005
"""The envs' control interval [s]: 200 Hz, the rate of an industrial robot's path interpolator,
and 100 decisions over the 0.5 s benchmark motion (the grid of the N = 100 optimal-control
reference). MuJoCo integrates it in 2 RK4 steps of 2.5 ms (the dynamics have no elasticity; the
RK4 error of 2.5 ms steps over a whole motion is ~1e-7 rad, see the tests)."""

SUBSTEPS = round(CONTROL_INTERVAL / TIMESTEP)

TERMINAL_WEIGHT = 1.0e4
"""Weight ``W`` [V^2 s / rad^2] of the terminal penalty ``W d(tf)^2`` of the energy envs
(``d = 0.01 rad`` costs 1 V^2 s, 5 % of the benchmark optimum)."""

MIN_TIME_LIMIT = 1.0
"""Truncation time of the minimum-time env [s]."""

KINDS = ("min_energy", "min_time", "reach", "obstacle")

RESET_OPTIONS = ("initial_state", "parameters")
"""The keys ``reset(options=...)`` accepts: ``initial_state`` (``q`` [rad], ``qd`` [rad/s],
inside the bounds; Reach: the episode's start, its target still drawn from the seed) and
``parameters`` (``{"m_L": payload [kg]}``, 0 ... 15, instead of the configured or drawn one)."""


def _check_box(box: object) -> Box:
    """``box`` if it is a :class:`~.tasks.Box` with a finite centre and positive half extents
    [m], else ``ValueError`` (``None`` too: an obstacle env without an obstacle is another
    task, ManutecR3MinEnergy-v0's)."""
    if not isinstance(box, Box):
        raise ValueError(
            f"box = {box!r} must be an ocp_envs.plants.manutec_r3.tasks.Box(center=(x, y, z), "
            f"half=(hx, hy, hz)) [m]; the default is {OBSTACLE}"
        )
    center = real_vector("box.center", box.center, 3, "x, y, z [m]")
    half = real_vector("box.half", box.half, 3, "hx, hy, hz [m]")
    if np.any(half <= 0.0) or np.any(half > 2.0) or np.any(np.abs(center) > 3.0):
        raise ValueError(
            f"box = {box!r} is outside the work cell: half extents must be in (0, 2] m and the "
            "centre within 3 m of the base"
        )
    return Box(tuple(center.tolist()), tuple(half.tolist()))


class ManutecR3Env(Copyable, gym.Env[np.ndarray, np.ndarray]):
    """The Manutec r3 industrial robot (three main axes) driven by its motor voltages.

    ## Description
    The DFVLR model 2 of the Manutec r3 (MODELS.md §2; seed 001, P1): three revolute joints, arm
    inertias, rotor inertias through gears, no friction or elasticity. MuJoCo simulates the
    robot from an MJCF generated from the parameter table (:mod:`.mjcf`); the optimisers see
    the closed-form CasADi model of MODELS.md as ``env.unwrapped.problem`` (and a Pinocchio model,
    :mod:`.pinocchio_model`). The MuJoCo robot has the diagonal rotor inertia ``J_m r_i^2``
    (armature) and lacks the rotor-3 coupling ``J_m r_3 = 0.078 kg m^2`` of the closed form's
    ``M23`` (about 0.5 % of ``M23``): the closed-form minimum-energy optimum replayed open loop
    ends ``d = 4e-3 rad`` from the target (inside the 0.01 rad tolerance), the optimum of the
    Pinocchio model (the same rigid-body model as MuJoCo) ends within ``1e-8 rad``, and the
    computed-torque tracking controller of ``baselines/manutec_r3.py`` within ``1e-4 rad``.

    Control interval :data:`CONTROL_INTERVAL` = 5 ms (200 Hz, 2 RK4 steps of 2.5 ms); the action
    is held constant over it.

    ## Action Space
    ``Box(-7.5, 7.5, (3,), float64)``

    | Num | Action | Min | Max | Unit |
    |-----|--------|-----|-----|------|
    | 0 | ``u1``, voltage of drive 1 (joint torque ``-126 u1`` N m) | -7.5 | 7.5 | V |
    | 1 | ``u2``, voltage of drive 2 (``252 u2`` N m) | -7.5 | 7.5 | V |
    | 2 | ``u3``, voltage of drive 3 (``72 u3`` N m) | -7.5 | 7.5 | V |

    Actions outside the bounds are clipped (``info["action_clipped"]``,
    ``info["action_violation"]``); NaN or infinite actions raise ``ValueError``.

    ## Observation Space
    ``Box(low, high, (10,), float64)``: ``(q1, q2, q3, qd1, qd2, qd3, qT1, qT2, qT3, t)``

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0-2 | joint angles ``q`` | ``-(q_max + 0.05)`` | ``q_max + 0.05`` | rad |
    | 3-5 | joint speeds ``qd`` (clipped to the box) | ``-3 qd_max`` | ``3 qd_max`` | rad/s |
    | 6-8 | target angles ``qT`` | ``-q_max`` | ``q_max`` | rad |
    | 9 | time ``t`` | 0 | horizon | s |

    ``q_max = (2.97, 2.01, 2.86) rad``, ``qd_max = (3.0, 1.5, 5.2) rad/s``; the hard stops are
    0.05 rad beyond the angle bounds. The true state is ``env.unwrapped.state``.

    ## Rewards
    - MinEnergy, Reach, Obstacle: ``-sum_i u_i^2 * dt`` per step [V^2 s], and at the final step
      the terminal penalty ``-W d(tf)^2``, ``W`` = :data:`TERMINAL_WEIGHT` = 1e4 V^2 s/rad^2.
      ``info["objective"]`` is the energy ``int_0^t sum u_i^2 dt`` [V^2 s] (without penalty).
    - MinTime: ``-1`` per step; ``info["objective"]`` is the elapsed time ``t`` [s].

    ``d = sqrt(|q - qT|^2 + (0.1 s |qd|)^2)`` [rad] is the weighted distance from rest at the
    target. Success (``info["success"]``): ``d <= tol`` (default 0.01 rad, ~1 cm at the tool)
    at the end of the episode.

    ``info["constraints"]`` (``g <= 0`` satisfied): ``q{i}_min``, ``q{i}_max`` [rad],
    ``qd{i}_min``, ``qd{i}_max`` [rad/s] (the MODELS.md bounds, at the state reached),
    ``obstacle_50/75/100`` [m] (Obstacle: sphere radius 0.06 m minus the signed distance of the
    point at 50 / 75 / 100 % of arm 3 from the box) and ``terminal:target_distance``
    ``(d^2 - tol^2) / (2 tol)`` [rad] (counts at the final step). ``info["violation"]`` is the
    largest positive ``g`` of the step.

    ## Starting State
    At rest. MinEnergy, MinTime, Obstacle: ``q(0) = (0, -1.5, 0)`` rad, target
    ``(1.0, -1.95, 1.0)`` rad (MODELS.md §2). Reach: start and target drawn from the reset seed
    (uniform in 80 % of the angle bounds, target within ``(1.5, 0.75, 1.5)`` rad of the start);
    the fixed evaluation set is the seeds :data:`~.tasks.REACH_EVAL_SEEDS` (1000 ... 1009).
    Payload ``m_L`` [kg]: fixed (``payload``), or with ``random_payload`` drawn
    ``U(0, payload_max)`` each episode (``info["payload"]``; ``problem`` keeps the nominal
    ``payload``, so the draw is a model error for a controller). Each kg of payload adds about
    5 ms to the minimum time; the 0.53 s minimum-energy motion is feasible up to about 5 kg.

    ``reset(options=...)`` takes ``initial_state`` (6 numbers ``q`` [rad], ``qd`` [rad/s]
    inside the angle and speed bounds; Reach: the episode's start, the target still drawn from
    the seed) and ``parameters`` (``{"m_L": payload}`` [kg], 0 ... 15) for that episode; any
    other key is refused with a ``ValueError`` naming it.

    ## Episode End
    - MinEnergy (tf = 0.53 s, 106 steps), Reach (1.5 s, 300 steps), Obstacle (0.8 s, 160 steps):
      terminated at ``t = tf``.
    - MinTime: terminated when ``d <= tol``; truncated at 1 s (200 steps).

    ## Arguments
    ```python
    gym.make("ocp_envs/ManutecR3MinEnergy-v0", payload=0.0, tol=0.01, render_mode=None)
    gym.make("ocp_envs/ManutecR3Reach-v0", payload=0.0, random_payload=False)
    ```

    | Argument | Default | Allowed | Meaning |
    |----------|---------|---------|---------|
    | ``payload`` | 0 | [0, 15] kg | point load at the tool |
    | ``random_payload`` | False | bool | draw the payload ``U(0, payload_max)`` per episode |
    | ``payload_max`` | 15 | [0, 15] kg | upper end of the random payload |
    | ``tol`` | 0.01 | (0, 1] rad | success tolerance on ``d`` |
    | ``render_mode`` | None | None, ``"rgb_array"`` | MuJoCo offscreen (``MUJOCO_GL=egl``) |
    | ``width``, ``height`` | 640, 480 | 16 ... 640, 16 ... 480 | image size |
    | ``box`` | ``OBSTACLE`` | ``tasks.Box``: centre within 3 m, half extents (0, 2] m | Obstacle |

    Numbers given as strings (``payload="1"``) are refused, not converted.

    ## Reference values
    Closed form, continuous time (MODELS.md §2): minimum time tf* = 0.495191 s (all three speed
    bounds active); minimum energy in 0.53 s 20.40610 V^2 s (PSOPT). This env's own optimum
    differs slightly (5 ms piecewise-constant voltages, MuJoCo's diagonal rotor inertia);
    ``baselines/manutec_r3.py`` computes it.

    ## Version History
    - v0: initial release.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": round(1 / CONTROL_INTERVAL),
    }
    # copy.deepcopy and pickle (ocp_envs.core.copying): the problem, the CasADi model and the
    # mujoco module are shared by a copy and rebuilt by unpickling; MjModel and MjData are copied
    # (MuJoCo pickles them); the renderer is recreated on the copy's first render().
    _shared_attributes: ClassVar[frozenset[str]] = frozenset({"problem", "_model", "_mujoco"})
    _dropped_attributes: ClassVar[frozenset[str]] = frozenset({"_renderer"})
    kind: str = "min_energy"

    def __init__(
        self,
        payload: float = 0.0,
        random_payload: bool = False,
        payload_max: float = PAYLOAD_MAX,
        tol: float = SUCCESS_TOL,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        kind: str | None = None,
        box: Box = OBSTACLE,
    ):
        import mujoco

        kind = self.kind if kind is None else kind
        if kind not in KINDS:
            raise ValueError(f"kind = {kind!r} is not supported; allowed: {', '.join(KINDS)}")
        self.kind = kind
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode = {render_mode!r} is not supported; allowed: None, 'rgb_array'"
            )
        if not isinstance(random_payload, bool | np.bool_):
            raise ValueError(f"random_payload = {random_payload!r} must be True or False")
        self.render_mode = render_mode
        self._width = check_int("width", width, 16, 640)
        self._height = check_int("height", height, 16, 480)
        self.tol = check_number("tol", tol, 0.0, 1.0, low_open=True)
        self.nominal = NOMINAL.with_payload(check_number("payload", payload, 0.0, PAYLOAD_MAX))
        self.random_payload = bool(random_payload)
        self.payload_max = check_number("payload_max", payload_max, 0.0, PAYLOAD_MAX)
        self.box = _check_box(box) if kind == "obstacle" else None
        if kind != "obstacle" and box is not OBSTACLE:
            raise ValueError(f"box = {box!r}: only ManutecR3Obstacle-v0 takes a box")
        prm = self.nominal
        self._mj_model = mujoco.MjModel.from_xml_string(
            manutec_r3_mjcf(prm.with_payload(max(prm.payload, 1.0)), obstacle=self.box)
        )
        self._mj_data = mujoco.MjData(self._mj_model)
        self._payload_body = mujoco.mj_name2id(self._mj_model, mujoco.mjtObj.mjOBJ_BODY, "payload")
        self._mj_model.body_mass[self._payload_body] = prm.payload
        self._mujoco = mujoco
        self._model = manutec_r3_model(prm)
        self.dt = CONTROL_INTERVAL
        if kind == "min_energy":
            self.horizon, self.n_steps = ENERGY_TF, round(ENERGY_TF / self.dt)
        elif kind == "min_time":
            self.horizon, self.n_steps = MIN_TIME_LIMIT, round(MIN_TIME_LIMIT / self.dt)
        elif kind == "reach":
            self.horizon, self.n_steps = REACH_HORIZON, round(REACH_HORIZON / self.dt)
        else:
            self.horizon, self.n_steps = OBSTACLE_TF, round(OBSTACLE_TF / self.dt)
        self._q0 = np.array(START, dtype=float)
        self._qT = np.array(TARGET, dtype=float)
        self.problem = self._make_problem(prm.payload)

        # ---- spaces ---------------------------------------------------------------------------
        u = prm.u_max
        self.action_space = gym.spaces.Box(-u, u, (3,), dtype=np.float64)
        qstop = np.asarray(prm.q_max) + 0.05
        qd = 3.0 * np.asarray(prm.qd_max)
        qm = np.asarray(prm.q_max)
        self._obs_lo = np.concatenate([-qstop, -qd, -qm, [0.0]])
        self._obs_hi = np.concatenate([qstop, qd, qm, [self.horizon]])
        self.observation_space = gym.spaces.Box(self._obs_lo, self._obs_hi, dtype=np.float64)
        self._q_max = np.asarray(prm.q_max, dtype=float)
        self._qd_max = np.asarray(prm.qd_max, dtype=float)
        names = []
        for i in range(3):
            names += [f"q{i + 1}_min", f"q{i + 1}_max"]
        for i in range(3):
            names += [f"qd{i + 1}_min", f"qd{i + 1}_max"]
        if self.box is not None:
            names += [f"obstacle_{round(100 * s)}" for s in COLLISION_POINTS]
        self._path_names = tuple(names)
        self._q_max_l = tuple(prm.q_max)
        self._qd_max_l = tuple(prm.qd_max)
        self._fractions = np.asarray(COLLISION_POINTS)[:, None]
        self._obs_buf = np.zeros(10)
        self._set_target(self._qT)
        self._renderer = None
        self._k = 0
        self._J = 0.0
        self._needs_reset = True
        self.parameters = {"m_L": prm.payload}
        self._prm_episode = prm

    # ---- problem ------------------------------------------------------------------------------
    def _make_problem(self, payload: float) -> Problem:
        m = self._model
        q0, qT = tuple(self._q0.tolist()), tuple(self._qT.tolist())
        if self.kind == "min_time":
            task = min_time_task(m, n_steps=100, q0=q0, q_target=qT, tol=self.tol)
        elif self.kind == "obstacle":
            task = obstacle_task(m, horizon=self.horizon, n_steps=self.n_steps, box=self.box)
        else:
            task = min_energy_task(
                m,
                horizon=self.horizon,
                n_steps=self.n_steps,
                q0=q0,
                q_target=qT,
                tol=self.tol,
                name=self.kind,
            )
        return Problem(m, task, m.default_parameters(m_L=payload))

    # ---- state --------------------------------------------------------------------------------
    def _set_target(self, qT: np.ndarray) -> None:
        self._qT = np.asarray(qT, dtype=float)
        self._qT_l = tuple(self._qT.tolist())
        self._obs_buf[6:9] = self._qT

    @property
    def state(self) -> np.ndarray:
        """True state ``(q1, q2, q3, qd1, qd2, qd3)`` [rad, rad/s], float64 copy."""
        d = self._mj_data
        return np.concatenate([d.qpos, d.qvel])

    @property
    def target(self) -> np.ndarray:
        """Target angles ``qT`` [rad] of the episode (copy)."""
        return self._qT.copy()

    @property
    def mj_model(self):
        """The MuJoCo ``MjModel`` (for rendering and inspection)."""
        return self._mj_model

    @property
    def mj_data(self):
        return self._mj_data

    def distance(self, x: np.ndarray | None = None) -> float:
        """Weighted distance ``d`` [rad] of ``x`` (default: the state) from rest at ``qT``."""
        x = self.state if x is None else np.asarray(x, dtype=float)
        dq = x[:3] - self._qT
        return math.sqrt(float(dq @ dq) + SPEED_WEIGHT**2 * float(x[3:] @ x[3:]))

    def _obs(self) -> np.ndarray:
        d, o = self._mj_data, self._obs_buf
        o[0:3] = d.qpos
        o[3:6] = d.qvel
        o[9] = self._k * self.dt
        return np.clip(o, self._obs_lo, self._obs_hi)

    def _constraints(self, x: np.ndarray) -> tuple[dict[str, float], float, float]:
        """Constraint values by name, the largest path violation, the terminal value."""
        q1, q2, q3, v1, v2, v3 = x.tolist()
        a1, a2, a3 = self._q_max_l
        b1, b2, b3 = self._qd_max_l
        g = [-a1 - q1, q1 - a1, -a2 - q2, q2 - a2, -a3 - q3, q3 - a3]
        g += [-b1 - v1, v1 - b1, -b2 - v2, v2 - b2, -b3 - v3, v3 - b3]
        if self.box is not None:
            elbow, tip = forward_kinematics_np(x[:3], self._prm_episode)
            pts = self._fractions * tip + (1 - self._fractions) * elbow
            g += (COLLISION_RADIUS - box_signed_distance_np(pts, self.box)).tolist()
        t1, t2, t3 = self._qT_l
        d2 = (q1 - t1) ** 2 + (q2 - t2) ** 2 + (q3 - t3) ** 2
        d2 += SPEED_WEIGHT**2 * (v1 * v1 + v2 * v2 + v3 * v3)
        gt = (d2 - self.tol**2) / (2 * self.tol)
        out = dict(zip(self._path_names, g, strict=True))
        out["terminal:target_distance"] = gt
        return out, max(max(g), 0.0), gt

    # ---- gym API --------------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        options = check_options(options, RESET_OPTIONS)
        rng = self.np_random
        payload = self.nominal.payload
        if self.random_payload:
            payload = float(rng.uniform(0.0, self.payload_max))
        if "parameters" in options:
            values = check_parameter_options(options["parameters"])
            if set(values) - {"m_L"}:
                raise ValueError(
                    f"unknown parameters {sorted(set(values) - {'m_L'})} in options['parameters']"
                    "; allowed: 'm_L' (payload [kg])"
                )
            if "m_L" in values:
                payload = check_number(
                    "options['parameters']['m_L']", values["m_L"], 0.0, PAYLOAD_MAX
                )
        q0, qd0 = self._q0, np.zeros(3)
        if self.kind == "reach":
            q0, qT = sample_reach(rng, self.nominal)
            self._set_target(qT)
        if "initial_state" in options:
            x0 = real_vector(
                "options['initial_state']",
                options["initial_state"],
                6,
                "q1, q2, q3 [rad], qd1, qd2, qd3 [rad/s]",
            )
            hi = np.concatenate([self._q_max, self._qd_max])
            if np.any(np.abs(x0) > hi):
                raise ValueError(
                    f"options['initial_state'] = {x0.tolist()} is outside the state bounds "
                    f"[{(-hi).tolist()}, {hi.tolist()}]"
                )
            q0, qd0 = x0[:3], x0[3:]
        if self.kind == "reach":
            self._q0 = q0
        self._prm_episode = self.nominal.with_payload(payload)
        self._mj_model.body_mass[self._payload_body] = payload
        self.parameters = {"m_L": payload}
        if self.kind == "reach":  # the episode's start and target; the nominal payload
            self.problem = self._make_problem(self.nominal.payload)
        d = self._mj_data
        self._mujoco.mj_resetData(self._mj_model, d)
        d.qpos[:] = q0
        d.qvel[:] = qd0
        d.ctrl[:] = 0.0
        self._mujoco.mj_forward(self._mj_model, d)
        self._k = 0
        self._J = 0.0
        self._needs_reset = False
        x = self.state
        cons, _, _ = self._constraints(x)
        info = {
            "objective": 0.0,
            "constraints": cons,
            "violation": 0.0,
            "time": 0.0,
            "distance": self.distance(x),
            "payload": payload,
            "parameters": dict(self.parameters),
            "q0": np.array(q0, dtype=float),
            "initial_state": x.copy(),
            "q_target": self._qT.copy(),
        }
        return self._obs(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise RuntimeError("call reset() before step() (the episode has ended)")
        if type(action) is np.ndarray and action.dtype == np.float64 and action.size == 3:
            a1, a2, a3 = action.ravel().tolist()  # the fast path
        else:
            shape = "voltages [V], float64, shape (3,)"
            a1, a2, a3 = real_vector("action", action, 3, shape, finite=False).tolist()
        if not (math.isfinite(a1) and math.isfinite(a2) and math.isfinite(a3)):
            raise ValueError(f"action = {action!r} must be 3 finite voltages [V]")
        u_max = self.nominal.u_max
        u1, u2, u3 = (min(max(v, -u_max), u_max) for v in (a1, a2, a3))
        excess = max(abs(a1), abs(a2), abs(a3)) - u_max
        d = self._mj_data
        d.ctrl[:] = (u1, u2, u3)
        self._mujoco.mj_step(self._mj_model, d, SUBSTEPS)
        self._k += 1
        t = self._k * self.dt
        x = self.state
        if not math.isfinite(float(x.sum())):
            raise RuntimeError(f"the simulation diverged at t = {t:g} s (state {x})")
        cons, viol, gt = self._constraints(x)
        dist = math.sqrt(max(2 * self.tol * gt + self.tol**2, 0.0))
        if self.kind == "min_time":
            self._J = t
            reward = -1.0
            terminated = dist <= self.tol
            truncated = (not terminated) and self._k >= self.n_steps
        else:
            e = (u1 * u1 + u2 * u2 + u3 * u3) * self.dt
            self._J += e
            reward = -e
            terminated = self._k >= self.n_steps
            truncated = False
            if terminated:
                reward -= TERMINAL_WEIGHT * dist * dist
        end = terminated or truncated
        if end:
            viol = max(viol, gt)
            self._needs_reset = True
        info = {
            "objective": self._J,
            "constraints": cons,
            "violation": viol,
            "time": t,
            "distance": dist,
            "success": bool(end and dist <= self.tol),
            "action_clipped": excess > 0,
            "action_violation": max(excess, 0.0),
        }
        return self._obs(), float(reward), bool(terminated), bool(truncated), info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode='rgb_array'")
            return None
        if self._renderer is None:
            self._renderer = self._mujoco.Renderer(self._mj_model, self._height, self._width)
        self._renderer.update_scene(self._mj_data, camera="side")
        return self._renderer.render().copy()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def _restore(self, rebuilt: bool) -> None:
        # a copied MjData holds a copy of the model of its own: copy it into data of _mj_model
        data = self._mujoco.MjData(self._mj_model)
        self._mujoco.mj_copyData(data, self._mj_model, self._mj_data)
        self._mj_data = data
        if rebuilt and self.kind == "reach":  # the problem of the episode's start and target
            self.problem = self._make_problem(self.nominal.payload)


class ManutecR3MinEnergyEnv(ManutecR3Env):
    """``ocp_envs/ManutecR3MinEnergy-v0``: the MODELS.md benchmark motion in tf = 0.53 s with
    minimum ``int sum u^2 dt``; reference 20.40610 V^2 s (closed form, continuous time). See
    :class:`ManutecR3Env` for spaces, rewards and arguments."""

    kind = "min_energy"

    def __init__(self, **kwargs: Any):
        super().__init__(kind="min_energy", **kwargs)


class ManutecR3MinTimeEnv(ManutecR3Env):
    """``ocp_envs/ManutecR3MinTime-v0``: reach rest at the target within ``tol`` as fast as
    possible, reward -1 per 5 ms step, truncated at 1 s; reference tf* = 0.495191 s (closed form,
    continuous time), so the best episode lasts 100 steps (0.5 s). See :class:`ManutecR3Env`."""

    kind = "min_time"

    def __init__(self, **kwargs: Any):
        super().__init__(kind="min_time", **kwargs)


class ManutecR3ReachEnv(ManutecR3Env):
    """``ocp_envs/ManutecR3Reach-v0``: minimum energy from a random start to a random target in
    1.5 s (seeded; evaluation seeds 1000 ... 1009), payload 0 ... 15 kg as an option. See
    :class:`ManutecR3Env`."""

    kind = "reach"

    def __init__(self, **kwargs: Any):
        super().__init__(kind="reach", **kwargs)


class ManutecR3ObstacleEnv(ManutecR3Env):
    """``ocp_envs/ManutecR3Obstacle-v0``: the benchmark motion in 0.8 s with minimum energy
    around a box in the work cell that the straight joint-space motion hits (signed distances
    in ``info["constraints"]``). See :class:`ManutecR3Env`."""

    kind = "obstacle"

    def __init__(self, **kwargs: Any):
        super().__init__(kind="obstacle", **kwargs)
