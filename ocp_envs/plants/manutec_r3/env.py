"""MuJoCo-stepped Gymnasium envs of the Manutec r3 (docs/models/manutec_r3.md), on the generic env.

``ocp_envs/ManutecR3MinEnergy-v0``, ``ocp_envs/ManutecR3MinTime-v0``,
``ocp_envs/ManutecR3Reach-v0`` and ``ocp_envs/ManutecR3Obstacle-v0``: the core
:class:`~ocp_envs.core.env.OCPEnv` with MuJoCo as its physics backend
(:class:`~.physics.MuJoCoPhysics`); clipping, objective, constraints, the exact-penalty reward,
``info``, seeding and reset options are the core's. Each env's class docstring is its reference
in Gymnasium's layout, composed of the blocks the four share (below); :class:`ManutecR3Env`'s
covers all four.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from ocp_envs.core.env import OCPEnv
from ocp_envs.core.task import Problem, Scenario, Task
from ocp_envs.core.validation import check_int, check_number, real_vector
from ocp_envs.plants.manutec_r3.model import manutec_r3_env_model
from ocp_envs.plants.manutec_r3.parameters import NOMINAL, PAYLOAD_MAX, TARGET
from ocp_envs.plants.manutec_r3.physics import (
    CONTROL_INTERVAL,
    MuJoCoPhysics,
    optimiser_simulator,
)
from ocp_envs.plants.manutec_r3.tasks import (
    ENERGY_TF,
    MIN_TIME_LIMIT,
    OBSTACLE,
    OBSTACLE_TF,
    REACH_HORIZON,
    SUCCESS_TOL,
    Box,
    min_energy_task,
    min_time_env_task,
    obstacle_task,
    sample_reach,
)

TASK_NAMES = ("min_energy", "min_time", "reach", "obstacle")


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


class _Draw:
    """The scenario of a robot episode: the payload ``U(0, payload_max)`` (``random_payload``)
    and, for Reach, start and target (:func:`~.tasks.sample_reach`). A class, not a closure, so
    that the task pickles with the env's arguments."""

    def __init__(self, random_payload: bool, payload_max: float, reach: bool, state_names):
        self.random_payload = random_payload
        self.payload_max = payload_max
        self.reach = reach
        self.state_names = tuple(state_names)

    def __call__(self, rng: np.random.Generator) -> Scenario:
        params: dict[str, float] = {}
        x0 = None
        if self.reach:
            q0, qT = sample_reach(rng, NOMINAL)
            x0 = dict(zip(self.state_names, [*q0.tolist(), 0.0, 0.0, 0.0], strict=True))
            params.update({f"qT{i + 1}": float(v) for i, v in enumerate(qT)})
        if self.random_payload:
            params["m_L"] = float(rng.uniform(0.0, self.payload_max))
        return Scenario(x0, params or None)


# ---- the class docstrings in Gymnasium's layout, composed of the blocks the envs share ---------
_ROBOT = """
    The DFVLR model 2 of the Manutec r3 (docs/models/manutec_r3.md; seed 001, P1): three
    revolute joints, arm inertias, rotor inertias through gears, no friction or elasticity.
    MuJoCo steps the robot (the env's physics backend, :class:`~.physics.MuJoCoPhysics`) from
    an MJCF generated from the one parameter table (:mod:`.mjcf`), with the rotor-3 coupling
    represented exactly (:mod:`.parameters`), so that its mass matrix and bias forces are the
    closed form's to rounding. ``env.unwrapped.problem`` is the closed-form CasADi model with
    the payload ``m_L`` and the target ``qT`` as parameters, and ``env.unwrapped.simulator``
    the CasADi RK4 map that equals MuJoCo's RK4 step: the optimisers' model is the env's
    physics, and the certified controls replayed in MuJoCo give the certified J*.

    Control interval :data:`~.physics.CONTROL_INTERVAL` = 5 ms (200 Hz, 2 RK4 steps of 2.5 ms);
    the action is held constant over it. Everything else (clipping, objective, constraints, the
    exact-penalty reward, ``info``, seeding, reset options) is the generic env's
    (:class:`~ocp_envs.core.env.OCPEnv`).
"""

_ACTION_SPACE = """
    ## Action Space
    ``Box(-7.5, 7.5, (3,), float64)``

    | Num | Action | Min | Max | Unit |
    |-----|--------|-----|-----|------|
    | 0 | ``u1``, voltage of drive 1 (joint torque ``-126 u1`` N m) | -7.5 | 7.5 | V |
    | 1 | ``u2``, voltage of drive 2 (``252 u2`` N m) | -7.5 | 7.5 | V |
    | 2 | ``u3``, voltage of drive 3 (``72 u3`` N m) | -7.5 | 7.5 | V |

    Actions outside the bounds are clipped (``info["action_clipped"]``,
    ``info["action_violation"]``); NaN or infinite actions raise ``ValueError``.
"""


def _observation_space(t_max: str, target: str) -> str:
    """The Observation Space section; ``t_max``: the episode's last time, ``target``: a
    line (with its leading newline and indent) on where the target angles come from."""
    return f"""
    ## Observation Space
    ``Box(low, high, (10,), float64)``: ``(q1, q2, q3, qd1, qd2, qd3, qT1, qT2, qT3, t)``

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0-2 | joint angles ``q`` | ``-(q_max + 0.05)`` | ``q_max + 0.05`` | rad |
    | 3-5 | joint speeds ``qd`` (clipped to the box) | ``-3 qd_max`` | ``3 qd_max`` | rad/s |
    | 6-8 | target angles ``qT`` | ``-q_max`` | ``q_max`` | rad |
    | 9 | time ``t`` | 0 | {t_max} | s |

    ``q_max = (2.97, 2.01, 2.86) rad``, ``qd_max = (3.0, 1.5, 5.2) rad/s`` (so the angle rows
    span +-(3.02, 2.06, 2.91) rad and the speed rows +-(9, 4.5, 15.6) rad/s); the hard stops are
    0.05 rad beyond the angle bounds. The true state is ``env.unwrapped.state``.{target}
"""


_ENERGY_REWARD = """
    ## Rewards
    ``r_k = -dJ_k - rho dV_k``: the objective's increase and the exact l1 penalty of the
    constraint violation the step adds (the generic env's reward), so that the return is
    ``-J - rho V`` and a feasible episode's return is ``-J``. The objective (minimised) is the
    energy ``J = int_0^t sum_i u_i^2 dt`` [V^2 s] (``info["objective"]``), and ``rho`` =
    :data:`~.tasks.ENERGY_PENALTY` = 1e4 (V^2 s per rad of terminal distance; per unit s of
    path-constraint violation).
"""

_PENALTY = """
    ``V = info["l1_violation"] = sum_k dt sum_i max(0, g_i(x_k)) + sum_j max(0, h_j(x_N))``
    over the path constraints ``g`` and the terminal target constraint ``h``; ``rho`` exceeds
    the largest Lagrange multiplier of the certified optimum (``tests/test_contract.py``
    computes them), so the certified optimum maximises the return. ``constraint_penalty=`` sets
    another ``rho``.

    ``d = sqrt(|q - qT|^2 + (0.1 s |qd|)^2)`` [rad] is the weighted distance from rest at the
    target (``info["distance"]``). Success (``info["success"]``): ``d <= tol`` (default 0.01
    rad, ~1 cm at the tool) at the end of the episode.
"""


_OBSTACLE_EXTRA = """``obstacle_50/75/100`` [m] (Obstacle: sphere radius
    0.06 m minus the signed distance of the point at 50 / 75 / 100 % of arm 3 from the box)
    """
"""The obstacle's rows of ``info["constraints"]`` (:func:`_constraints`)."""


def _constraints(extra: str = "") -> str:
    """The ``info["constraints"]`` paragraph (``extra``: the task's own, before the target's)."""
    return f"""
    ``info["constraints"]`` (``g <= 0`` satisfied): ``q{{i}}_min``, ``q{{i}}_max`` [rad],
    ``qd{{i}}_min``, ``qd{{i}}_max`` [rad/s] (the bounds of docs/models/manutec_r3.md
    §Parameters, at the state reached), {extra}and ``terminal:target_distance``
    ``(d^2 - tol^2) / (2 tol)`` [rad] (counts at the final step). ``info["violation"]`` is the
    largest positive ``g`` of the step.
"""


_BENCHMARK_START = """
    ## Starting State
    At rest at ``q(0) = (0, -1.5, 0)`` rad, the target ``qT = (1.0, -1.95, 1.0)`` rad
    (docs/models/manutec_r3.md §Tasks, the benchmark's boundary values).
"""

_PAYLOAD_AND_OPTIONS = """
    Payload ``m_L`` [kg]: fixed (``payload``), or with ``random_payload`` drawn
    ``U(0, payload_max)`` each episode (``info["payload"]``, ``info["parameters"]["m_L"]``;
    ``problem`` keeps the nominal ``payload``, so the draw is a model error for a controller).

    ``reset(options=...)`` takes ``initial_state`` (6 numbers ``q`` [rad], ``qd`` [rad/s]
    inside the angle and speed bounds) and ``parameters`` (``{"m_L": payload [kg], "qT1":
    ..., "qT3": target [rad]}``, any of them) for that episode; any other key is refused with a
    ``ValueError`` naming it.
"""


def _arguments(env_id: str, penalty: str, box: bool = False) -> str:
    """The Arguments section of ``env_id`` (``penalty``: its default ``rho``; ``box``: it takes
    the obstacle)."""
    call = "box=OBSTACLE, " if box else ""
    row = (
        "    | ``box`` | ``tasks.OBSTACLE`` | ``tasks.Box``: centre within 3 m, half extents "
        "(0, 2] m | the obstacle |\n"
        if box
        else ""
    )
    refused = "" if box else "; a ``box`` is refused\n    (only ManutecR3Obstacle-v0 takes one)"
    return f"""
    ## Arguments
    ```python
    gym.make("{env_id}", payload=0.0, random_payload=False,
             payload_max=15.0, tol=0.01, render_mode=None, width=640, height=480,
             {call}constraint_penalty=None)
    ```

    | Argument | Default | Allowed | Meaning |
    |----------|---------|---------|---------|
    | ``payload`` | 0 | [0, 15] kg | point load at the tool (``m_L``) |
    | ``random_payload`` | False | bool | draw the payload ``U(0, payload_max)`` per episode |
    | ``payload_max`` | 15 | [0, 15] kg | upper end of the random payload |
    | ``tol`` | 0.01 | (0, 1] rad | radius of the target ball ``d <= tol`` |
    | ``render_mode`` | None | None, ``"rgb_array"`` | MuJoCo offscreen (``MUJOCO_GL=egl``) |
    | ``width``, ``height`` | 640, 480 | integers 16 ... 640, 16 ... 480 | image size [pixels] |
{row}    | ``constraint_penalty`` | None: {penalty} | (0, 1e12] | ``rho`` of the exact penalty |

    Numbers given as strings (``payload="1"``) are refused, not converted{refused}.
"""


_VERSION_HISTORY = """
    ## Version History
    - v0: initial release (the robot on the generic env with MuJoCo physics, the exact
      rotor-3 coupling and the exact-penalty reward; it had a hidden terminal penalty before).
    """


class ManutecR3Env(OCPEnv):
    __doc__ = (
        """The Manutec r3 industrial robot (three main axes) driven by its motor voltages: the
    base of the four envs, ``ManutecR3MinEnergyEnv``, ``ManutecR3MinTimeEnv``,
    ``ManutecR3ReachEnv`` and ``ManutecR3ObstacleEnv`` (``task_name``), whose docstrings give
    each task's own values.

    ## Description"""
        + _ROBOT
        + _ACTION_SPACE
        + _observation_space("horizon", "")
        + """
    ## Rewards
    ``r_k = -dJ_k - rho dV_k``: the objective's increase and the exact l1 penalty of the
    constraint violation the step adds (the generic env's reward), so that the return is
    ``-J - rho V`` and a feasible episode's return is ``-J``.

    - MinEnergy, Reach, Obstacle: ``J = int_0^tf sum_i u_i^2 dt`` [V^2 s];
      ``rho`` = :data:`~.tasks.ENERGY_PENALTY` = 1e4.
    - MinTime: ``J = t`` at the end [s] (``-dt`` per step); ``rho`` =
      :data:`~.tasks.MIN_TIME_PENALTY` = 100.
"""
        + _PENALTY
        + _constraints(_OBSTACLE_EXTRA)
        + """
    ## Starting State
    At rest. MinEnergy, MinTime, Obstacle: ``q(0) = (0, -1.5, 0)`` rad, target
    ``(1.0, -1.95, 1.0)`` rad (docs/models/manutec_r3.md §Tasks). Reach: start and target
    drawn from the reset seed (uniform in 80 % of the angle bounds, target within
    ``(1.5, 0.75, 1.5)`` rad of the start);
    the fixed evaluation set is the seeds :data:`~.tasks.REACH_EVAL_SEEDS` (1000 ... 1009).
    Payload ``m_L`` [kg]: fixed (``payload``), or with ``random_payload`` drawn
    ``U(0, payload_max)`` each episode (``info["payload"]``, ``info["parameters"]["m_L"]``;
    ``problem`` keeps the nominal ``payload``, so the draw is a model error for a controller).
    Each kg of payload adds about 5 ms to the minimum time; the 0.53 s minimum-energy motion is
    feasible up to about 5 kg.

    ``reset(options=...)`` takes ``initial_state`` (6 numbers ``q`` [rad], ``qd`` [rad/s]
    inside the angle and speed bounds) and ``parameters`` (``{"m_L": payload [kg], "qT1":
    ..., "qT3": target [rad]}``, any of them) for that episode; any other key is refused with a
    ``ValueError`` naming it.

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
    | ``constraint_penalty`` | task's | (0, 1e12] | ``rho`` of the exact penalty |

    Numbers given as strings (``payload="1"``) are refused, not converted.

    ## Reference values
    The certified optimum of each env configuration, on the env's physics (5 ms
    piecewise-constant voltages, the target ball ``d <= tol``; ``ocp-envs solve``, the same
    number in ``ocp-envs list``, the README and the leaderboard): MinEnergy J* = 19.50883363
    V^2 s, Obstacle J* = 9.82989076 V^2 s, MinTime J* = 0.49 s (98 steps), Reach: per episode.
    The literature's numbers pose another task, the continuous-time motion to exact rest:
    minimum energy 20.40610 V^2 s (PSOPT), minimum time 0.495191 s; docs/models/manutec_r3.md
    §Reference values decomposes the difference (target ball, control grid, integrator).
"""
        + _VERSION_HISTORY
    )

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": round(1 / CONTROL_INTERVAL),
    }
    _dropped_attributes: ClassVar[frozenset[str]] = frozenset({"_plot", "_renderer"})
    task_name: str = "min_energy"

    def __init__(
        self,
        payload: float = 0.0,
        random_payload: bool = False,
        payload_max: float = PAYLOAD_MAX,
        tol: float = SUCCESS_TOL,
        render_mode: str | None = None,
        width: int = 640,
        height: int = 480,
        task_name: str | None = None,
        box: Box = OBSTACLE,
        constraint_penalty: float | None = None,
    ):
        task_name = self.task_name if task_name is None else task_name
        if task_name not in TASK_NAMES:
            raise ValueError(
                f"task_name = {task_name!r} is not supported; allowed: {', '.join(TASK_NAMES)}"
            )
        self.task_name = task_name
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode = {render_mode!r} is not supported; allowed: None, 'rgb_array'"
            )
        if not isinstance(random_payload, bool | np.bool_):
            raise ValueError(f"random_payload = {random_payload!r} must be True or False")
        self._width = check_int("width", width, 16, 640)
        self._height = check_int("height", height, 16, 480)
        self.tol = check_number("tol", tol, 0.0, 1.0, low_open=True)
        self.nominal = NOMINAL.with_payload(check_number("payload", payload, 0.0, PAYLOAD_MAX))
        self.random_payload = bool(random_payload)
        self.payload_max = check_number("payload_max", payload_max, 0.0, PAYLOAD_MAX)
        self.box = _check_box(box) if task_name == "obstacle" else None
        if task_name != "obstacle" and box is not OBSTACLE:
            raise ValueError(f"box = {box!r}: only ManutecR3Obstacle-v0 takes a box")
        self.dt = CONTROL_INTERVAL
        model = manutec_r3_env_model(self.nominal)
        draw = _Draw(self.random_payload, self.payload_max, task_name == "reach", model.state_names)
        scenario = draw if (self.random_payload or task_name == "reach") else None
        task = self._task(model, scenario)
        self.horizon, self.n_steps = task.horizon, task.n_steps
        target = dict(zip(("qT1", "qT2", "qT3"), TARGET, strict=True))
        problem = Problem(model, task, model.default_parameters(m_L=self.nominal.payload, **target))
        self._renderer = None
        super().__init__(
            problem,
            optimiser_simulator(model),
            render_mode=render_mode,
            physics=MuJoCoPhysics(self.nominal, obstacle=self.box),
            constraint_penalty=constraint_penalty,
        )

    def _task(self, model, scenario) -> Task:
        dt = CONTROL_INTERVAL
        if self.task_name == "min_time":
            return min_time_env_task(model, dt, MIN_TIME_LIMIT, self.tol, scenario=scenario)
        if self.task_name == "obstacle":
            return obstacle_task(
                model,
                OBSTACLE_TF,
                round(OBSTACLE_TF / dt),
                box=self.box,
                q_target=None,
                scenario=scenario,
                tol=self.tol,
            )
        horizon = REACH_HORIZON if self.task_name == "reach" else ENERGY_TF
        return min_energy_task(
            model,
            horizon,
            round(horizon / dt),
            q_target=None,
            tol=self.tol,
            name=self.task_name,
            scenario=scenario,
        )

    # ---- what the robot env adds to the core ----------------------------------------------------
    @property
    def target(self) -> np.ndarray:
        """Target angles ``qT`` [rad] of the episode (copy)."""
        return np.array([self.parameters[f"qT{i + 1}"] for i in range(3)])

    @property
    def mj_model(self):
        """The MuJoCo ``MjModel`` (for rendering and inspection)."""
        return self.physics.model

    @property
    def mj_data(self):
        return self.physics.data

    def distance(self, x: np.ndarray | None = None) -> float:
        """Weighted distance ``d`` [rad] of ``x`` (default: the state) from rest at ``qT``."""
        from ocp_envs.plants.manutec_r3.tasks import SPEED_WEIGHT

        x = self.state if x is None else np.asarray(x, dtype=float)
        dq = x[:3] - self.target
        return math.sqrt(float(dq @ dq) + SPEED_WEIGHT**2 * float(x[3:] @ x[3:]))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        info["distance"] = self._distance_of(info["constraints"]["terminal:target_distance"])
        info["payload"] = self.parameters["m_L"]
        info["q0"] = self._in_x[:3].copy()
        info["q_target"] = self.target
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = super().step(action)
        d = self._distance_of(self._out_gt[0])
        info["distance"] = d
        info["success"] = bool((terminated or truncated) and d <= self.tol)
        return obs, reward, terminated, truncated, info

    def _distance_of(self, g: float) -> float:
        """``d`` from the terminal constraint's value ``g = (d^2 - tol^2) / (2 tol)``."""
        return math.sqrt(max(2.0 * self.tol * g + self.tol**2, 0.0))

    # ---- rendering: MuJoCo's camera instead of the core's plot -----------------------------------
    def _start_recording(self) -> None:
        return None  # MuJoCo renders the current state; nothing to record

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode='rgb_array'")
            return None
        if self._renderer is None:
            import mujoco

            self._renderer = mujoco.Renderer(self.mj_model, self._height, self._width)
        self._renderer.update_scene(self.mj_data, camera="side")
        return self._renderer.render().copy()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()


_FIXED_TARGET = """
    ``qT`` is the benchmark's target ``(1.0, -1.95, 1.0)`` rad unless ``reset(options=...)``
    sets another."""

_ENERGY_EPISODE_END = """
    ## Episode End
    Terminated at ``t = tf`` ({steps} steps of 5 ms); there is no truncation: the horizon is
    part of the problem and the time is observed. The target ball is the terminal constraint:
    an episode that ends outside it loses ``rho max(0, h)`` at its final step and has
    ``info["success"]`` False.
"""


class ManutecR3MinEnergyEnv(ManutecR3Env):
    __doc__ = (
        """Move the Manutec r3 robot through the benchmark motion in 0.53 s with minimum energy.

    ## Description
    ``ocp_envs/ManutecR3MinEnergy-v0``: the benchmark motion of docs/models/manutec_r3.md
    §Tasks (PSOPT ``manutec``; von Stryk and Schlemmer 1994): from rest at
    ``q(0) = (0, -1.5, 0)`` rad to rest at ``qT = (1.0, -1.95, 1.0)`` rad in tf = 0.53 s
    (106 steps of 5 ms), payload 0 kg, with minimum ``int_0^tf sum_i u_i^2 dt``, inside the
    joint-angle, joint-speed and voltage bounds; the target counts as reached in the ball
    ``d <= tol`` (Rewards).
"""
        + _ROBOT
        + _ACTION_SPACE
        + _observation_space("tf = 0.53", _FIXED_TARGET)
        + _ENERGY_REWARD
        + _PENALTY
        + _constraints()
        + _BENCHMARK_START
        + _PAYLOAD_AND_OPTIONS
        + _ENERGY_EPISODE_END.format(steps=106)
        + _arguments("ocp_envs/ManutecR3MinEnergy-v0", "1e4")
        + """
    ## Reference values
    The certified optimum on the env's physics (106 piecewise-constant voltages of 5 ms, the
    target ball ``d <= 0.01`` rad; ``ocp-envs solve``, ``ocp-envs list``, the README and the
    leaderboard): J* = 19.50883363 V^2 s. The literature's 20.40610 V^2 s (PSOPT, continuous
    time) is the motion to exact rest: at exact rest the env's task costs 20.405628 V^2 s (the
    target ball is worth -0.89680 V^2 s), and the 5 ms control grid and the env's integrator
    change it by less than 0.01 % (docs/models/manutec_r3.md §Reference values).
"""
        + _VERSION_HISTORY
    )

    task_name = "min_energy"

    def __init__(self, **kwargs: Any):
        super().__init__(task_name="min_energy", **kwargs)


class ManutecR3MinTimeEnv(ManutecR3Env):
    __doc__ = (
        """Bring the Manutec r3 robot to rest at the benchmark target in minimum time.

    ## Description
    ``ocp_envs/ManutecR3MinTime-v0``: the benchmark boundary values of
    docs/models/manutec_r3.md §Tasks, from rest at ``q(0) = (0, -1.5, 0)`` rad to rest at
    ``qT = (1.0, -1.95, 1.0)`` rad (within the ball ``d <= tol``) as fast as possible, inside
    the joint-angle, joint-speed and voltage bounds, on the 5 ms control grid: the episode ends
    at the first step that reaches the target ball, at the latest after 1 s.
"""
        + _ROBOT
        + _ACTION_SPACE
        + _observation_space("1", _FIXED_TARGET)
        + """
    ## Rewards
    ``r_k = -dJ_k - rho dV_k``: the objective's increase and the exact l1 penalty of the
    constraint violation the step adds (the generic env's reward), so that the return is
    ``-J - rho V`` and a feasible episode's return is ``-J``. The objective (minimised) is the
    elapsed time ``J = t`` [s] (``info["objective"]``): ``-0.005`` (``-dt``) per 5 ms step,
    and ``rho`` = :data:`~.tasks.MIN_TIME_PENALTY` = 100 (s per rad of terminal distance, per
    rad/s s of speed-bound violation).
"""
        + _PENALTY
        + _constraints()
        + _BENCHMARK_START
        + _PAYLOAD_AND_OPTIONS
        + """
    ## Episode End
    Terminated at the first step whose state meets the terminal constraint, ``d <= tol``
    (``info["success"]`` True); truncated after 200 steps (``t`` = 1 s,
    :data:`~.tasks.MIN_TIME_LIMIT`) otherwise, when the terminal violation is penalised
    (``rho max(0, h)``) and ``info["success"]`` is False.
"""
        + _arguments("ocp_envs/ManutecR3MinTime-v0", "100")
        + """
    ## Reference values
    The certified optimum on the env's physics (``ocp-envs solve``, ``ocp-envs list``, the
    README and the leaderboard): J* = 0.49 s, the fewest 5 ms steps (98) that reach the target
    ball ``d <= 0.01`` rad. The continuous-time motion to exact rest takes tf* = 0.495191 s
    (Radau collocation with N = 400 on the closed form; 0.495202 s with N = 200), with all
    three speed bounds active (docs/models/manutec_r3.md §Reference values).
"""
        + _VERSION_HISTORY
    )

    task_name = "min_time"

    def __init__(self, **kwargs: Any):
        super().__init__(task_name="min_time", **kwargs)


class ManutecR3ReachEnv(ManutecR3Env):
    __doc__ = (
        """Move the Manutec r3 robot from a random start to a random target in 1.5 s with
    minimum energy.

    ## Description
    ``ocp_envs/ManutecR3Reach-v0``: each episode draws a start and a target configuration from
    its reset seed (docs/models/manutec_r3.md §Tasks); the robot must go from rest at the start
    to rest at the target (within the ball ``d <= tol``) in 1.5 s (300 steps of 5 ms) with
    minimum ``int_0^1.5 sum_i u_i^2 dt``, inside the joint-angle, joint-speed and voltage
    bounds. The target is observed; a payload of 0 ... 15 kg is an option.
"""
        + _ROBOT
        + _ACTION_SPACE
        + _observation_space(
            "1.5", "\n    ``qT`` is the episode's target (drawn, or set by ``reset(options=...)``)."
        )
        + _ENERGY_REWARD
        + _PENALTY
        + _constraints()
        + """
    ## Starting State
    At rest at a start drawn from the reset seed, with a target drawn with it
    (:func:`~.tasks.sample_reach`): both uniform in 80 % of the angle bounds, the target
    within ``(1.5, 0.75, 1.5)`` rad of the start. The fixed evaluation set is the seeds
    :data:`~.tasks.REACH_EVAL_SEEDS` (1000 ... 1009); ``info["q0"]`` and ``info["q_target"]``
    of ``reset`` give the draw.
"""
        + _PAYLOAD_AND_OPTIONS
        + _ENERGY_EPISODE_END.format(steps=300)
        + _arguments("ocp_envs/ManutecR3Reach-v0", "1e4")
        + """
    ## Reference values
    No published value: the optimum is per episode, computed on the env's physics and
    certified like the other envs' (``ocp-envs solve ocp_envs/ManutecR3Reach-v0 --seed S``;
    :func:`baselines.manutec_r3.episode_references`, docs/models/manutec_r3.md §Reference
    values).
"""
        + _VERSION_HISTORY
    )

    task_name = "reach"

    def __init__(self, **kwargs: Any):
        super().__init__(task_name="reach", **kwargs)


class ManutecR3ObstacleEnv(ManutecR3Env):
    __doc__ = (
        """Move the Manutec r3 robot through the benchmark motion in 0.8 s with minimum energy
    around a box that the straight joint-space motion hits.

    ## Description
    ``ocp_envs/ManutecR3Obstacle-v0``: the benchmark boundary values of
    docs/models/manutec_r3.md §Tasks, from rest at ``q(0) = (0, -1.5, 0)`` rad to rest at
    ``qT = (1.0, -1.95, 1.0)`` rad (within the ball ``d <= tol``) in 0.8 s (160 steps of 5 ms)
    with minimum ``int_0^0.8 sum_i u_i^2 dt``, inside the joint-angle, joint-speed and voltage
    bounds, around an axis-aligned box in the work cell (``box``, default
    :data:`~.tasks.OBSTACLE`: centre ``(-0.62, 1.18, 0.18)`` m, half extents 0.12 m, base
    frame) that the straight joint-space motion from start to target hits. Three collision
    spheres of radius 0.06 m at 50 %, 75 % and 100 % of arm 3 must stay clear of the box:
    path constraints ``0.06 m - signed distance(point, box) <= 0``, at every control step.
"""
        + _ROBOT
        + _ACTION_SPACE
        + _observation_space("0.8", _FIXED_TARGET)
        + _ENERGY_REWARD
        + _PENALTY
        + _constraints(_OBSTACLE_EXTRA)
        + _BENCHMARK_START
        + _PAYLOAD_AND_OPTIONS
        + _ENERGY_EPISODE_END.format(steps=160)
        + _arguments("ocp_envs/ManutecR3Obstacle-v0", "1e4", box=True)
        + """
    ## Reference values
    The certified optimum on the env's physics (160 piecewise-constant voltages of 5 ms, the
    target ball ``d <= 0.01`` rad, the collision spheres on the control grid; ``ocp-envs
    solve``, ``ocp-envs list``, the README and the leaderboard): J* = 9.82989076 V^2 s. With
    the final state fixed exactly (Radau collocation, N = 160, on the closed form) the motion
    costs 10.2436 V^2 s (docs/models/manutec_r3.md §Reference values). No published value.
"""
        + _VERSION_HISTORY
    )

    task_name = "obstacle"

    def __init__(self, **kwargs: Any):
        super().__init__(task_name="obstacle", **kwargs)
