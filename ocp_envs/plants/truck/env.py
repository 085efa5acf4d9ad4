"""``ocp_envs/TruckRideComfort-v0``: the seat actuator of the planar truck against the road."""

from __future__ import annotations

from typing import Any

import numpy as np

from ocp_envs.core.env import OCPEnv, preview_space
from ocp_envs.core.render import EpisodePlot
from ocp_envs.core.simulator import RK4Simulator
from ocp_envs.core.task import Problem
from ocp_envs.core.validation import check_int
from ocp_envs.plants.truck.model import ZR_MAX
from ocp_envs.plants.truck.tasks import (
    SUBSTEPS,
    ride_comfort_model,
    ride_comfort_task,
    rms,
)

PLOTTED_STATES = ("z_st", "z_cb", "z_ch", "z_fa", "z_ra", "v_st")
"""The states a ``rgb_array`` frame shows (with the control ``F``)."""


class TruckRideComfortEnv(OCPEnv):
    """Ride comfort on the planar truck: the seat actuator minimises the ISO 2631-1 weighted
    seat acceleration on a road at constant speed.

    ## Description
    The planar truck of seed 001 P2 (docs/models/truck.md): seven bodies (axles, chassis,
    engine, cabin, seat with driver, loading area; 11.5 t), eleven coordinates, nonlinear
    suspension springs, direction-dependent dampers and tyres that may lift off, driven by the
    road under both wheels (the rear wheel 5 m behind the front one). An actuator between the
    cabin floor and the seat (``|F| <= 1000 N``) should keep the driver's ``W_k``-weighted
    vertical acceleration small (ISO 2631-1) while the seat stays inside its rattle space,
    ``|seat travel| <= 0.08 m``. The truck drives at ``speed`` over a random ISO 8608 road of
    class ``road_class``, a fresh one each episode drawn from the episode's seed (default:
    class B at 20 m/s, 1 s), or over the canonical cosine bump (0.05 m high, 1 m long, 5 m
    ahead at the start; ``road="bump"``). The controller sees the road ahead of the front
    wheel (a preview, as from a look-ahead sensor). The plant state is the truck's 22 states
    and, with ``weighting="Wk"``, the six ``W_k`` filter states (28).

    ## Action Space
    ``Box(-1000.0, 1000.0, (1,), float64)``

    | Num | Action | Min | Max | Unit |
    |-----|--------|-----|-----|------|
    | 0   | seat actuator force ``F`` (seat up, cabin down), held for 1 ms | -1000 | 1000 | N |

    Actions outside the bounds are clipped; ``info["action_clipped"]`` and
    ``info["action_violation"]`` report it. NaN or infinite actions raise ``ValueError``.

    ## Observation Space
    ``Box(low, high, (7 + preview_steps,), float64)``

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0 | measured seat acceleration ``a_seat`` | -20 | 20 | m/s^2 |
    | 1 | measured chassis acceleration ``a_chassis`` (x = 5.2 m) | -20 | 20 | m/s^2 |
    | 2 | measured seat travel ``z_st - z_cb(5.2 m)`` | -0.1 | 0.1 | m |
    | 3 | measured rear suspension travel (compression) | -0.15 | 0.15 | m |
    | 4 | measured front suspension travel (compression) | -0.15 | 0.15 | m |
    | 5 | time ``t`` | 0 | ``duration`` | s |
    | 6 + j | road height at the front wheel at ``t + j dt`` | -0.5 | 0.5 | m |

    ``j = 0 .. preview_steps``: the road ``speed j dt`` m ahead of the front wheel.

    The measurements are those of the state the step reached; the accelerations include the
    action just applied. With ``measurement_noise = s > 0`` they carry additive Gaussian noise
    of standard deviation ``s`` times (0.05 m/s^2, 0.05 m/s^2, 0.5 mm, 0.5 mm, 0.5 mm), clipped
    to the sensor ranges above; the preview is exact. The true state is
    ``env.unwrapped.state`` (model order, ``problem.model.state_names``: the heaves and pitches
    ``z_ra .. phi_la`` [m, rad], their rates [m/s, rad/s], then ``wk1 .. wk6`` [m/s^2]); the
    episode's road is ``env.unwrapped.signal.road`` and its wheel inputs on the grid
    ``env.unwrapped.road_grid``.

    ## Rewards
    ``-dJ - rho dV`` per step, with the objective (minimised, in (m/s^2)^2 s)
    ``J = int a_w^2 dt``, ``a_w`` the seat acceleration weighted by ISO 2631-1 ``W_k`` (without
    the 100 Hz band limit; ``weighting=None``: the plain seat acceleration), integrated along
    the simulated trajectory (RK4 quadrature); ``sqrt(J / duration)`` is the weighted RMS, the
    comfort measure. ``V`` (``info["l1_violation"]``) is ``sum_k dt sum_i max(0, g_i(x_k))``
    over the path constraints: the seat travel within +-0.08 m (``seat_travel_max``,
    ``seat_travel_min``, m) and the model's state bounds (docs/models/truck.md §Bounds), and
    ``rho = 1e4`` (m/s^2)^2 s per m s (``constraint_penalty=``; the constraints are inactive at
    the optimum, multipliers below 1e-9, so any positive weight is exact; 1 cm beyond the rattle
    space for 0.1 s costs 10, 90-240 times the passive truck's ``J`` on the default road, 15-25
    times over 5 s: docs/models/truck.md §Env), so ``sum(rewards) = -info["objective"] - rho
    info["l1_violation"]`` exactly: ``-J`` for an episode inside the rattle space. At the end
    ``info["rms"]`` is ``sqrt(J / duration)`` [m/s^2].

    ## Starting State
    The static equilibrium at rest on the level start of the road: every state 0 (deviations
    from the equilibrium; the filter at rest). With ``parameter_perturbation = a > 0`` each
    episode draws ``p_i <- p_i (1 + d_i)``, ``d_i ~ U(-a, a)``, for all 31 parameters (masses,
    inertias, springs, dampers; the equilibrium stays at 0: the preloads follow the masses);
    ``info["parameters"]`` of ``reset`` lists them.

    ## Action Rate
    Each action is held for ``action_hold`` plant steps of 1 ms (default 1: 1 kHz;
    ``TruckRideComfort10ms-v0`` holds it 10 ms). A step of the env is then exactly
    ``action_hold`` steps of the 1 kHz env with the action repeated: the same trajectory,
    objective, penalty (every plant step's constraints count) and noise stream; the observation
    and ``info`` are those of the last plant step, ``info["violation"]`` the largest over them.
    The road preview stays 1 ms apart.

    ## Episode End
    Terminated after ``duration / (action_hold ms)`` steps; no truncation (the time is
    observed). A seat travel beyond the rattle space is penalised, not stopped (the model has
    no end stops).

    ## Simulation
    RK4 with ``substeps`` (default 1: one RK4 step of 1 ms) per 1 ms control interval, the
    force held, the wheel inputs sampled on the 1 ms grid and linear in between. The env is its
    own discrete map: the objective, the optimum ``J*`` and every controller's ``J`` are those
    of this map, whatever its distance to the continuous truck. Against scipy's Radau at
    ``rtol = 1e-10`` on the same input (the passive bump at 10 m/s, 0-3 s), the largest error of
    each state relative to its largest value is 1.4e-4 at the default 1 substep (the chassis
    heave rate; 2 substeps: 1.2e-5, 4: 4.8e-6) and 6.3e-7 at 15 substeps (10: 1.6e-6; 20:
    2.6e-7; the dampers' and tyres' kinks keep RK4 below its fourth order): ``substeps=15`` is
    the accurate simulation of the truck (``tests/test_truck_env.py``, docs/models/truck.md
    §Env); the passive bump's ``J`` differs by 7.5e-5 relative between the two. The step (all
    substeps, the objective, the constraints, the observation) is compiled to C once and cached
    (``jit=None``: when a C compiler is found; ``jit=False``: CasADi's virtual machine, slower
    per step).

    ## Arguments
    ```python
    gym.make("ocp_envs/TruckRideComfort-v0", road="iso8608", road_class="B", speed=20.0,
             duration=1.0, weighting="Wk", preview_steps=100, measurement_noise=0.0,
             parameter_perturbation=0.0, substeps=1, jit=None)
    ```

    | Argument | Default | Allowed | Meaning |
    |----------|---------|---------|---------|
    | ``road`` | ``"iso8608"`` | ``"iso8608"``, ``"bump"`` | random road per episode, or the bump |
    | ``road_class`` | ``"B"`` | ``"A"`` ... ``"D"`` | ISO 8608 class (``"iso8608"`` only) |
    | ``speed`` | 20.0 | [10, 25] m/s (``"iso8608"``), (0, 40] (``"bump"``) | constant speed |
    | ``duration`` | 1.0 | (0, 60] s, whole ms | episode length (long run: 5.0) |
    | ``weighting`` | ``"Wk"`` | ``"Wk"``, None | ISO 2631-1 ``W_k``, or the plain ``a_seat`` |
    | ``preview_steps`` | 100 | integer 0 ... 1000 | road preview length (1 ms apart) |
    | ``measurement_noise`` | 0 | [0, 100] | multiple of the nominal sensor noise |
    | ``parameter_perturbation`` | 0 | [0, 0.5] | relative half-width of the perturbation |
    | ``substeps`` | 1 | integer 1 ... 100 | RK4 substeps per 1 ms step (accurate: 15) |
    | ``constraint_penalty`` | 1e4 | [0, 1e12] (m/s^2)^2 s / (m s) | ``rho`` of the exact penalty |
    | ``render_mode`` | None | None, ``"rgb_array"`` | plot of the episode (heaves, ``F``) |
    | ``jit`` | None | None, False, True | the step compiled to C (None: when a compiler is found) |
    | ``action_hold`` | 1 | integer dividing the episode's steps | 1 ms plant steps per action |

    The registered defaults are the configuration the leaderboard scores
    (``leaderboards/suites/truck.py`` makes the env with ``gym.make(id)``): the default road (a
    fresh ISO 8608 class B road per seed at 20 m/s, 100-step preview), ``duration = 1.0`` s
    (1000 steps) and one RK4 substep per 1 ms step. Every seed is its own road, so every
    evaluation seed needs its own optimum, a multiple-shooting NLP with exact Hessian on the
    env's 28-state map, whose cost and memory grow with steps times substeps (BENCHMARKS.md
    §Truck ride comfort times the 1 s and 5 s optima at 1 substep: about 40 s and 200 s on two
    cores; at 15 substeps ``ocp-envs solve`` certifies 0.2 s in 80 s, and stops 1 s at a 100 s
    time limit after one iteration, measured on a shared 2-core machine). 1 s at 1 substep
    keeps ten seeds of both splits within minutes on two cores and still spans 20 m of road,
    the rear wheel's 0.25 s lag and the seat's and cabin's 1-2 Hz modes; the scored env is the
    same 1-substep map, so ``J*`` and the controllers' ``J`` are on one simulator. The long,
    accurate run (the former default) is ``duration=5.0, substeps=15``.

    ## Reference values
    docs/models/truck.md §Reference values [V]: the passive truck (``F = 0``) over the bump at
    10 m/s, 0-3 s: RMS of ``a_seat`` 0.63 m/s^2, max 1.65 m/s^2; the env reproduces them
    (``road="bump", speed=10, duration=3, weighting=None``: ``J`` = 1.19854 at the default 1
    substep, RMS 0.6321 m/s^2, max 1.6467 m/s^2; 1.19863 at 15 substeps;
    ``tests/test_truck_env.py``). The default configuration draws a road per episode: its
    optimum is per episode (``ocp-envs solve ocp_envs/TruckRideComfort-v0 --seed S``; no
    published value, no single ``J*``); seed 0: J* = 2.233265995e-09 (m/s^2)^2 s; the passive
    truck's ``J`` on seeds 0-2: 0.042, 0.047, 0.11 (5 s: 0.387, 0.722, 0.589).

    ## Version History
    - v0: initial release; ``action_hold`` added (each force held for several 1 ms plant
      steps; the default 1 is the released env).
    - v0, 2026-12-25: default ``duration`` 1 s (was 5 s) and ``substeps`` 1 (was 15), the
      configuration the leaderboard scores (it scored ``duration=1.0, substeps=1`` before,
      while ``gym.make(id)`` gave 5 s at 15 substeps); the former default is
      ``duration=5.0, substeps=15`` (per-episode optima, no single value).
    """

    def __init__(
        self,
        road: str = "iso8608",
        road_class: str = "B",
        speed: float = 20.0,
        duration: float = 1.0,
        weighting: str | None = "Wk",
        preview_steps: int = 100,
        measurement_noise: float = 0.0,
        parameter_perturbation: float = 0.0,
        substeps: int = SUBSTEPS,
        render_mode: str | None = None,
        constraint_penalty: float | None = None,
        jit: bool | None = None,
        action_hold: int = 1,
    ):
        model = ride_comfort_model(weighting)
        task = ride_comfort_task(
            model,
            road,
            road_class,
            speed,
            duration,
            preview_steps,
            measurement_noise,
            parameter_perturbation,
        )
        self.preview_steps = int(preview_steps)
        problem = Problem(model, task, model.default_parameters())
        sim = RK4Simulator(model, problem.dt, check_int("substeps", substeps, 1, 100))
        super().__init__(
            problem,
            sim,
            render_mode=render_mode,
            constraint_penalty=constraint_penalty,
            jit=jit,
            action_hold=action_hold,
        )
        base = self.observation_space
        n = self.preview_steps + 1
        self.observation_space = preview_space(base, n, ZR_MAX)  # road heights within ZR_MAX
        self._nb = base.shape[0]
        self._front = np.zeros(0)

    @property
    def road_grid(self) -> np.ndarray:
        """The episode's wheel inputs ``w(k dt)`` (rows ``zr_front [m], zr_front_dot [m/s],
        zr_rear [m], zr_rear_dot [m/s]``), ``k = 0 .. n_steps + preview_steps + 1``."""
        return self.signal.w_grid.copy()

    def preview_grid(self) -> np.ndarray:
        """The episode's grid the observation's preview is cut from: ``obs[-(P + 1):]`` after
        plant step ``k`` is ``preview_grid()[k : k + P + 1]`` (the vector env's)."""
        return self._front

    def _with_preview(self, obs: np.ndarray, k: int) -> np.ndarray:
        return np.concatenate([obs, self._front[k : k + self.preview_steps + 1]])

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        self._front = self.signal.w_grid[:, 0]
        return self._with_preview(obs, 0), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = super().step(action)
        if terminated:
            info["rms"] = rms(info["objective"], self.problem.task.horizon)
        return self._with_preview(obs, self.step_index), reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """The episode so far as a ``uint8`` ``(480, 640, 3)`` frame: the heaves of the seat,
        cabin, chassis and axles, the seat's speed and the force ``F`` against time (``None``
        with a warning without ``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return super().render()
        m = self.problem.model
        idx = [m.state_names.index(n) for n in PLOTTED_STATES]
        if self._plot is None:
            states = [m.states[i] for i in idx]
            self._plot = EpisodePlot(
                m.name, states, m.controls, (), self.problem.task.horizon, m.time_unit
            )
        n = self._hist_n
        return self._plot.frame(
            self._hist_t[:n],
            self._hist_x[:n][:, idx],
            self._hist_u[: max(n - 1, 0)],
            np.zeros((n, 0)),
        )
