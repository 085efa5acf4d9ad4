"""``ocp_envs/HydraulicRigSine-v0`` and ``ocp_envs/HydraulicRigSeismic-v0``."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ocp_envs.core.env import OCPEnv, preview_space
from ocp_envs.core.model import PlantModel
from ocp_envs.core.task import Problem, Task
from ocp_envs.core.validation import check_int, check_number
from ocp_envs.plants.hydraulic_rig.model import ProjectedRK4Simulator, hydraulic_rig_model
from ocp_envs.plants.hydraulic_rig.tasks import EVALUATION_RECORDS, seismic_task, sine_task

_COMMON_DOC = """
    ## Action Space
    ``Box(-10.0, 10.0, (1,), float64)``

    | Num | Action | Min | Max | Unit |
    |-----|--------|-----|-----|------|
    | 0   | valve input voltage ``u`` | -10 | 10 | V |

    Actions outside the bounds are clipped; ``info["action_clipped"]`` and
    ``info["action_violation"]`` report it. NaN or infinite actions raise ``ValueError``.

    ## Observation Space
    ``Box(low, high, (5 + preview_steps,), float64)``

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0 | measured table position ``y_m`` | -0.2 | 0.2 | m |
    | 1 | measured load pressure ``P_m = PA - PB`` | -40 | 40 | MPa |
    | 2 | measured spool position ``v_m`` (normalised, 1 = fully open) | -1.5 | 1.5 | 1 |
    | 3 | time ``t`` | 0 | ``duration`` | s |
    | 4 + j | reference preview ``y_ref(t + j dt)``, ``j = 0 .. preview_steps`` | -0.2 | 0.2 | m |

    What a rig measures (seed 002: magnetostrictive position sensor, chamber pressure
    transducers, the valve's LVDT); the table velocity, spool velocity and the specimen's
    hysteretic state are not measured. With ``measurement_noise = s > 0`` the measurements carry
    additive Gaussian noise of standard deviation ``s`` times (20 um, 0.05 MPa, 0.002), clipped
    to the sensor range; the true state is ``env.unwrapped.state`` (model order
    ``y [m], yd [m/s], P [MPa], v [1], vd [1/s]`` (``, z [1]`` with the specimen)).
    ``info["reference"]`` is ``y_ref`` at the observation's time [m].

    ## Rewards
    ``-dJ`` per step, with the objective (minimised, in mm^2 s)
    ``J = int [(1000 (y - y_ref))^2 + 1e-3 u^2] dt``: the integrated squared tracking error in
    mm^2 plus a small valve-effort term (1e-3 mm^2/V^2: at the full 10 V it equals a 0.32 mm
    error). The integral runs along the simulated trajectory inside each step (RK4 quadrature,
    ``y_ref`` linear between grid points), less the exact l1 penalty of a stroke violation
    (``rho`` = 1e6 mm^2 s per m s, ``constraint_penalty=``), so ``sum(rewards) =
    -info["objective"] - rho info["l1_violation"]``: ``-J`` whenever the table stays inside its
    stroke (the optimum does, by 5 cm at least: the penalty is exact). At the end of
    the episode ``info["rms_error_mm"]`` and ``info["max_error_mm"]`` give the RMS and maximum
    of ``y - y_ref`` over the control grid (true position, whole episode) in mm.
    ``info["constraints"]`` holds the stroke constraints ``y_min``, ``y_max`` (``g <= 0``, m).

    ## Starting State
    At rest, centred, with zero load pressure: ``x(0) = 0``. With
    ``parameter_perturbation = a > 0`` each episode draws ``p_i <- p_i (1 + d_i)``,
    ``d_i ~ U(-a, a)``, for the rig's parameters (mass, area, bulk modulus, volume, flow gains,
    dead zone, valve dynamics and gains, friction; not the supply pressure) and, with the
    specimen, its stiffness and yield displacement; ``info["parameters"]`` of ``reset`` lists
    the episode's values.

    ## Action Rate
    Each action is held for ``action_hold`` plant steps of 1 ms (default 1: a 1 kHz control
    rate; ``HydraulicRigSine10ms-v0`` holds it 10 ms). A step of the env is then exactly
    ``action_hold`` steps of the 1 kHz env with the action repeated: the same trajectory,
    objective, penalty (every plant step's stroke violation counts) and noise stream; the
    observation and ``info`` are those of the last plant step, with ``info["violation"]`` the
    largest over them and ``info["held_constraints"]`` each one's constraints. The reference
    preview stays 1 ms apart. The optimum under a hold comes from the same episode NLP with the
    controls blocked (``baselines.hydraulic_rig.EpisodeNLP``); on the seismic records it does
    not always converge (the stick-slip kink), so only the sine is registered held.

    ## Episode End
    Terminated after ``duration / (action_hold ms)`` steps; no truncation (the time is
    observed). A stroke violation is reported in ``info["violation"]``; the table is not
    stopped mechanically.

    ## Simulation
    The exact non-smooth plant (:mod:`ocp_envs.plants.hydraulic_rig.model`: Karnopp stick-slip
    Coulomb friction, dead zone, signed square-root flow law, pressure kept inside
    ``[-Ps, Ps]``) by RK4 with ``substeps`` (default 4, 0.25 ms) per 1 ms control interval, the
    control held constant over the interval. Accuracy against a Radau solution at
    ``rtol = 1e-10`` is tested (``tests/test_hydraulic_rig.py``).
"""


class HydraulicRigEnv(OCPEnv):
    """A tracking task on the rig; adds the reference preview to the observation (generic
    :class:`~ocp_envs.core.env.OCPEnv` otherwise: its ``render_mode="rgb_array"`` frames show
    the table position ``y`` with the reference ``y_ref`` dashed on it)."""

    def __init__(
        self,
        model: PlantModel,
        task: Task,
        preview_steps: int,
        substeps: int = 4,
        render_mode: str | None = None,
        constraint_penalty: float | None = None,
        action_hold: int = 1,
    ):
        self.preview_steps = check_int("preview_steps", preview_steps, 0, 1000)
        problem = Problem(model, task, model.default_parameters())
        sim = ProjectedRK4Simulator(problem.model, problem.dt, substeps)
        super().__init__(
            problem,
            sim,
            render_mode=render_mode,
            constraint_penalty=constraint_penalty,
            action_hold=action_hold,
        )
        base = self.observation_space
        n = self.preview_steps + 1
        self.observation_space = preview_space(base, n, 0.2)  # y_ref within +-0.2 m
        self._ref = np.zeros(problem.task.n_steps + n + 1)
        self._obs = np.zeros(self.observation_space.shape[0])
        self._nb = base.shape[0]
        self._sq_err = 0.0
        self._max_err = 0.0

    @property
    def reference_grid(self) -> np.ndarray:
        """The episode's reference ``y_ref(k dt)`` [m], ``k = 0 .. n_steps + preview_steps``."""
        return self._ref[: self.problem.task.n_steps + self.preview_steps + 1].copy()

    def preview_grid(self) -> np.ndarray:
        """The episode's grid the observation's preview is cut from: ``obs[-(P + 1):]`` after
        plant step ``k`` is ``preview_grid()[k : k + P + 1]`` (the vector env's)."""
        return self._ref

    def _observe(self, obs: np.ndarray, k: int) -> np.ndarray:
        out = self._obs
        out[: self._nb] = obs
        out[self._nb :] = self._ref[k : k + self.preview_steps + 1]
        return out.copy()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = super().reset(seed=seed, options=options)
        g = self.signal.r_grid
        n = min(len(g), len(self._ref))
        self._ref[:n] = g[:n]
        self._ref[n:] = g[-1]
        self._sq_err = 0.0
        self._max_err = 0.0
        info["reference"] = float(self._ref[0])
        return self._observe(obs, 0), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = super().step(action)
        k = self.step_index
        r = self._ref[k]
        e = abs(self.state[0] - r)
        self._sq_err += e * e
        if e > self._max_err:
            self._max_err = e
        info["reference"] = float(r)
        if terminated:
            info["rms_error_mm"] = 1e3 * math.sqrt(self._sq_err / k)
            info["max_error_mm"] = 1e3 * self._max_err
        return self._observe(obs, k), reward, terminated, truncated, info


def _common_checks(duration, preview_steps, measurement_noise, parameter_perturbation, substeps):
    duration = check_number("duration", duration, 0.0, 600.0, low_open=True)
    if abs(round(duration * 1000) - duration * 1000) > 1e-6:
        raise ValueError(f"duration = {duration!r} s must be a whole number of 1 ms steps")
    return (
        duration,
        check_int("preview_steps", preview_steps, 0, 1000),
        check_number("measurement_noise", measurement_noise, 0.0, 100.0),
        check_number("parameter_perturbation", parameter_perturbation, 0.0, 0.5),
        check_int("substeps", substeps, 1, 100),
    )


class HydraulicRigSineEnv(HydraulicRigEnv):
    __doc__ = (
        """Track a sine with the electro-hydraulic actuator of a seismic-isolator test rig.

    ## Description
    The rig of seed 002 (docs/models/hydraulic_rig.md): a 1500 kg table driven by a double-ended
    hydraulic cylinder (Ap = 0.0125 m^2, 21 MPa supply) through a four-way proportional valve
    with a dead zone (|v| <= 0.03) and 40 Hz second-order dynamics; Coulomb (1.5 kN) and viscous
    friction; hydraulic resonance at 51 Hz. Fifth-order state ``(y, yd, P, v, vd)``. The table
    must follow ``y_ref = amplitude sin(2 pi frequency t)`` (the seed's test signal, 50 mm at
    1 Hz, by default) from rest, at a 1 kHz control rate, without a specimen (the seed's model
    refers to the machine without an isolator).
"""
        + _COMMON_DOC
        + """
    ## Arguments
    ```python
    gym.make("ocp_envs/HydraulicRigSine-v0", amplitude=0.05, frequency=1.0, duration=1.0,
             preview_steps=20, measurement_noise=0.0, parameter_perturbation=0.0, substeps=4)
    ```

    | Argument | Default | Allowed | Meaning |
    |----------|---------|---------|---------|
    | ``amplitude`` | 0.05 | (0, 0.2] m | sine amplitude |
    | ``frequency`` | 1.0 | (0, 20] Hz, with amplitude * 2 pi frequency <= 2.2 m/s | |
    | ``duration`` | 1.0 | (0, 600] s, whole ms | episode length (literature run: 5.0) |
    | ``preview_steps`` | 20 | integer 0 ... 1000 | reference preview length (1 ms apart) |
    | ``measurement_noise`` | 0 | [0, 100] | multiple of the nominal sensor noise |
    | ``parameter_perturbation`` | 0 | [0, 0.5] | relative half-width of the perturbation |
    | ``substeps`` | 4 | integer 1 ... 100 | RK4 substeps per 1 ms step |
    | ``constraint_penalty`` | 1e6 | [0, 1e12] mm^2/m | ``rho`` of the stroke's exact penalty |
    | ``action_hold`` | 1 | integer dividing the episode's steps | 1 ms plant steps per action |
    | ``render_mode`` | None | None, ``"rgb_array"`` | plot of the episode (``y``, ``y_ref``, ...) |

    The registered defaults are the configuration the leaderboard scores
    (``leaderboards/suites/hydraulic_rig.py`` makes the env with ``gym.make(id)``): an agent
    trained on ``gym.make("ocp_envs/HydraulicRigSine-v0")`` is scored on that same task.
    ``duration = 1.0`` s (1000 steps) is one full period of the seed's 50 mm / 1 Hz test
    signal, with the breakaway from rest (the stick-slip transient, where the controllers differ
    most) and both reversals of the motion; the seed's 5 s run (``duration=5.0``) repeats the
    same period four more times, and its optimum takes several times as long to certify
    (BENCHMARKS.md, ``benchmarks/solve_all.py``). Every seed of the nominal sine is the same
    episode (one optimum); the robustness split's perturbed plants have one each.

    ## Reference values
    Certified optimum (``ocp-envs solve``, the registry's ``certified``; the episode NLP on the
    env's own map, replayed in the env) of the default 1 s sine: J* = 0.01536229338 mm^2 s; with
    ``action_hold=10`` (``HydraulicRigSine10ms-v0``) J* = 0.04905908972 mm^2 s. The seed's 5 s run,
    ``duration=5.0``: J* = 0.02179830 mm^2 s (1 ms control) and 0.05568300 mm^2 s
    (held 10 ms).

    docs/models/hydraulic_rig.md §Reference values [V], on the 5 s run (``duration=5.0``),
    reproduced by ``tests/test_hydraulic_rig.py``: the proportional loop
    ``u = 200 (y_ref - y)`` V/m tracks the sine with amplitude ratio 0.966 and max error
    8.5 mm after the 2 s transient (max speed 0.31 m/s, max force 43 kN); an EKF on that loop
    identifies ``G(s) = k / (tau s + 1)`` with k = 1.00, tau = 28-29 ms. The controllers of
    ``baselines/hydraulic_rig/`` and their scores are in BENCHMARKS.md and the leaderboard.

    ## Version History
    - v0: initial release; ``action_hold`` added (each action held for several 1 ms plant
      steps; the default 1 is the released env).
    - v0, 2026-12-25: default ``duration`` 1 s (was 5 s), the configuration the leaderboard
      scores (it scored ``duration=1.0`` before, while ``gym.make(id)`` gave 5 s); the
      literature 5 s run is ``duration=5.0`` with J* = 0.02179830 mm^2 s (held 10 ms:
      0.05568300).
    """
    )

    def __init__(
        self,
        amplitude: float = 0.05,
        frequency: float = 1.0,
        duration: float = 1.0,
        preview_steps: int = 20,
        measurement_noise: float = 0.0,
        parameter_perturbation: float = 0.0,
        substeps: int = 4,
        render_mode: str | None = None,
        constraint_penalty: float | None = None,
        action_hold: int = 1,
    ):
        amplitude = check_number("amplitude", amplitude, 0.0, 0.2, low_open=True)
        frequency = check_number("frequency", frequency, 0.0, 20.0, low_open=True)
        duration, preview_steps, noise, pert, substeps = _common_checks(
            duration, preview_steps, measurement_noise, parameter_perturbation, substeps
        )
        model = hydraulic_rig_model()
        task = sine_task(model, amplitude, frequency, duration, preview_steps, noise, pert)
        super().__init__(
            model, task, preview_steps, substeps, render_mode, constraint_penalty, action_hold
        )


class HydraulicRigSeismicEnv(HydraulicRigEnv):
    __doc__ = (
        """Reproduce an earthquake-like displacement record on the test rig with a hysteretic
    specimen mounted.

    ## Description
    The rig of ``HydraulicRigSine-v0`` (seed 002; docs/models/hydraulic_rig.md §Specimen) used
    as a seismic simulator for a base isolator: an elastomeric bearing between the table and the
    reaction structure, a
    Bouc-Wen element (initial stiffness 1 kN/mm, post-yield ratio 0.3, yield displacement 5 mm;
    about 19 kN at 50 mm) whose hysteretic force acts on the table and is not known to the
    controller (its state ``z`` is not measured). Sixth-order state ``(y, yd, P, v, vd, z)``.
    The table must follow a band-limited earthquake-like displacement record (Clough-Penzien
    spectrum, 0.1-5 Hz, smooth envelope, starting and ending at rest, scaled to stay within
    ``peak_displacement``, ``peak_velocity`` and 1 g; see
    :mod:`ocp_envs.plants.hydraulic_rig.tasks`). With ``record=None`` each episode draws a
    fresh record from its seed (training); ``record=i`` fixes evaluation record ``i`` of the ten
    in ``EVALUATION_RECORDS``.
"""
        + _COMMON_DOC
        + """
    ## Arguments
    ```python
    gym.make("ocp_envs/HydraulicRigSeismic-v0", duration=2.0, peak_displacement=0.1,
             peak_velocity=0.5, record=None, preview_steps=20, measurement_noise=0.0,
             parameter_perturbation=0.0, specimen=True, substeps=4)
    ```

    | Argument | Default | Allowed | Meaning |
    |----------|---------|---------|---------|
    | ``duration`` | 2.0 | [2, 600] s, whole ms | record and episode length |
    | ``peak_displacement`` | 0.1 | (0, 0.18] m | displacement limit of the record (stroke 0.2) |
    | ``peak_velocity`` | 0.5 | (0, 2.0] m/s | speed limit of the record (rig: 2.2 m/s) |
    | ``record`` | None | None or 0 ... 9 | fixed evaluation record, or random per episode |
    | ``preview_steps`` | 20 | integer 0 ... 1000 | reference preview length (1 ms apart) |
    | ``measurement_noise`` | 0 | [0, 100] | multiple of the nominal sensor noise |
    | ``parameter_perturbation`` | 0 | [0, 0.5] | relative half-width of the perturbation |
    | ``specimen`` | True | bool | mount the Bouc-Wen specimen |
    | ``substeps`` | 4 | integer 1 ... 100 | RK4 substeps per 1 ms step |
    | ``constraint_penalty`` | 1e6 | [0, 1e12] mm^2/m | ``rho`` of the stroke's exact penalty |
    | ``action_hold`` | 1 | integer dividing the episode's steps | 1 ms plant steps per action |
    | ``render_mode`` | None | None, ``"rgb_array"`` | plot of the episode (``y``, ``y_ref``, ...) |

    The registered defaults are the configuration the leaderboard scores
    (``leaderboards/suites/hydraulic_rig.py`` makes the env with ``gym.make(id)``).
    ``duration = 2.0`` s (2000 steps) is the env's shortest record, and a complete one: rise,
    strong motion at 0.5 s, taper, back to rest, scaled to the same displacement, speed and
    acceleration limits as longer records. With ``record=None`` each seed draws its own record
    (every evaluation seed is a new reference, and RL training sees fresh records per
    episode), so every seed needs its own optimum; at 2 s one certifies within the default
    time limit of ``ocp-envs solve`` (2 minutes), a 10 s record (``duration=10.0``) does not
    (BENCHMARKS.md, ``benchmarks/solve_all.py``). A record depends on ``duration`` (its
    envelope is scaled to the record): the 2 s record of a seed is not the first 2 s of its
    10 s record.

    ## Reference values
    No published value and no single ``J*``: the optimum is per record (``ocp-envs solve
    ocp_envs/HydraulicRigSeismic-v0 --seed S``, the leaderboard's reference per evaluation
    seed); the per-episode optima and the scores of the controllers of ``baselines/hydraulic_rig/``
    are in ``leaderboards/quick/README.md`` (``make leaderboard``). Seed 0 of the default: J* =
    0.001609090914 mm^2 s.

    ## Version History
    - v0: initial release; ``action_hold`` added (the default 1 is the released env).
    - v0, 2026-12-25: default ``duration`` 2 s (was 10 s), the configuration the leaderboard
      scores (it scored ``duration=2.0`` before, while ``gym.make(id)`` gave 10 s); the 10 s
      records are ``duration=10.0`` (per-record optima, no single value).
    """
    )

    def __init__(
        self,
        duration: float = 2.0,
        peak_displacement: float = 0.1,
        peak_velocity: float = 0.5,
        record: int | None = None,
        preview_steps: int = 20,
        measurement_noise: float = 0.0,
        parameter_perturbation: float = 0.0,
        specimen: bool = True,
        substeps: int = 4,
        render_mode: str | None = None,
        constraint_penalty: float | None = None,
        action_hold: int = 1,
    ):
        duration, preview_steps, noise, pert, substeps = _common_checks(
            duration, preview_steps, measurement_noise, parameter_perturbation, substeps
        )
        if duration < 2.0:
            raise ValueError(f"duration = {duration!r} is outside the allowed range [2, 600] s")
        peak_d = check_number("peak_displacement", peak_displacement, 0.0, 0.18, low_open=True)
        peak_v = check_number("peak_velocity", peak_velocity, 0.0, 2.0, low_open=True)
        if record is not None:
            record = check_int("record", record, 0, len(EVALUATION_RECORDS) - 1)
        if not isinstance(specimen, bool | np.bool_):
            raise ValueError(f"specimen = {specimen!r} must be True or False")
        model = hydraulic_rig_model(specimen=bool(specimen))
        task = seismic_task(model, duration, peak_d, peak_v, record, preview_steps, noise, pert)
        super().__init__(
            model, task, preview_steps, substeps, render_mode, constraint_penalty, action_hold
        )
