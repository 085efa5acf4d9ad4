"""Tasks on the hydraulic test rig: track a displacement (docs/models/hydraulic_rig.md §Tasks).

Objective (minimised), in mm^2 s::

    J = int_0^tf [ (1000 (y - y_ref))^2 + RHO_U u^2 ] dt,    RHO_U = 1e-3 mm^2/V^2,

the integrated squared tracking error in mm^2 plus a small valve-effort term: at the full input
of 10 V the effort term equals a tracking error of 0.32 mm; at the 1.7 V of the proportional loop
on the 50 mm / 1 Hz sine, 0.05 mm. The stroke ``|y| <= 0.2 m`` is a path constraint.

References (the task's ``y_ref`` signal, sampled on the 1 ms control grid; the simulator
interpolates linearly between grid values, an error below 0.3 um for the default sine):

- :func:`sine_reference`: ``y_ref = A sin(2 pi f t)``;
- :func:`seismic_record`: a band-limited, earthquake-like displacement record: a
  Clough-Penzien (filtered Kanai-Tajimi) spectrum, ground frequency 1.5 Hz, damping 0.6,
  high-pass corner 0.3 Hz, band 0.1-5 Hz, 300 random-phase components, shaped by the smooth
  envelope ``(t / tp)^2 exp(2 (1 - t / tp))``, ``tp`` = 25 % of the record (strongest motion),
  with a cosine taper over the last 10 %, so that the record starts and ends at rest, and
  scaled so that its peak displacement, speed and acceleration stay within
  ``peak_displacement``, ``peak_velocity`` and 1 g (the binding limit is met exactly). The
  fixed evaluation set :data:`EVALUATION_RECORDS` is ten records from fixed seeds.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ocp_envs.core.model import PlantModel, Variable
from ocp_envs.core.task import Task, state_bound_constraints

DT = 1e-3  # s, control interval of the rig's controller (1 kHz)
RHO_U = 1e-3  # mm^2/V^2, valve-effort weight
CONSTRAINT_PENALTY = 1e6
"""``rho`` of the reward's exact l1 penalty on the stroke [mm^2 s / (m s)]: 1 mm beyond the
stroke for 1 s costs 1000 mm^2 s (a 32 mm RMS error for that second). The stroke constraints are
inactive at the optimum (multipliers 0), so any positive weight is exact."""
MAX_SPEED = 2.2  # m/s, the rig's maximum speed [S: seed 002]
MAX_ACCEL = 9.81  # m/s^2, acceleration limit of the seismic records
SEISMIC_KEY = 20_020_004  # root of the seeds of the seismic records
EVALUATION_RECORDS: tuple[int, ...] = tuple(range(10))
"""Indices of the fixed evaluation records (``record=i`` of ``HydraulicRigSeismic-v0``)."""

PERTURBED = ("m", "Ap", "beta", "V0", "qp", "qn", "vp", "vn", "wn", "xi", "kp", "kn", "Fc", "sigma")
PERTURBED_SPECIMEN = ("k_b", "D_y")

# nominal sensor noise (std) at measurement_noise = 1: position, load pressure, spool
SENSOR_STD = {"y_m": 2e-5, "P_m": 0.05, "v_m": 2e-3}


class ReferenceSignal:
    """A reference sampled on the control grid, ``r_grid[k] = y_ref(k dt)``, as the task's
    signal ``t -> (w, r)``; values between grid points are interpolated linearly. The grid runs
    past the horizon by the preview length (held at the last value beyond the record)."""

    __slots__ = ("dt", "r_grid")

    def __init__(self, r_grid: np.ndarray, dt: float):
        self.r_grid = np.asarray(r_grid, dtype=float)
        self.r_grid.setflags(write=False)
        self.dt = float(dt)

    def value(self, t: float) -> float:
        s = t / self.dt
        k = int(s)
        f = s - k
        g = self.r_grid
        if k >= len(g) - 1:
            return float(g[-1])
        if f < 1e-9:
            return float(g[k])
        if f > 1 - 1e-9:
            return float(g[k + 1])
        return float((1 - f) * g[k] + f * g[k + 1])

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(0), np.array([self.value(t)])

    def on_grid(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(w, r)`` at the grid points ``k dt``, ``k = 0 .. n`` (rows): what the calls at
        those times give, in one array (the vector env's)."""
        g = self.r_grid
        return np.zeros((n + 1, 0)), g[np.minimum(np.arange(n + 1), len(g) - 1)][:, None]


def sine_reference(amplitude: float, frequency: float, n: int, dt: float = DT) -> np.ndarray:
    """``A sin(2 pi f k dt)`` for ``k = 0 .. n - 1`` [m]."""
    return amplitude * np.sin(2 * np.pi * frequency * dt * np.arange(n))


def _envelope(t: np.ndarray, duration: float) -> np.ndarray:
    tp = 0.25 * duration
    e = (t / tp) ** 2 * np.exp(2 * (1 - t / tp))
    t3 = 0.9 * duration
    s = np.clip((t - t3) / (duration - t3), 0, 1)
    return e * 0.5 * (1 + np.cos(np.pi * s))


def seismic_record(
    rng: np.random.Generator,
    duration: float,
    peak_displacement: float,
    peak_velocity: float,
    dt: float = DT,
    extra: int = 0,
) -> np.ndarray:
    """A band-limited earthquake-like displacement record on ``k dt``, ``k = 0 .. n + extra``
    (``n = duration / dt``; zero beyond the record) [m]. See the module docstring."""
    n = round(duration / dt)
    t = dt * np.arange(n + 1)
    f = np.linspace(0.1, 5.0, 300)
    w = 2 * np.pi * f
    wg, zg, wf, zf = 2 * np.pi * 1.5, 0.6, 2 * np.pi * 0.3, 0.6
    kt = (wg**4 + (2 * zg * wg * w) ** 2) / ((wg**2 - w**2) ** 2 + (2 * zg * wg * w) ** 2)
    cp = w**4 / ((wf**2 - w**2) ** 2 + (2 * zf * wf * w) ** 2)
    acc_amp = np.sqrt(kt * cp)
    disp_amp = acc_amp / w**2
    phase = rng.uniform(0, 2 * np.pi, size=f.size)
    fj = f * (1 + rng.uniform(-0.01, 0.01, size=f.size))  # break the regular grid
    d = (disp_amp[None, :] * np.sin(2 * np.pi * fj[None, :] * t[:, None] + phase[None, :])).sum(1)
    d = d * _envelope(t, duration)
    d = d - d[0]  # exactly 0 at the start (the envelope starts at 0)
    d = d - np.linspace(0, 1, d.size) ** 3 * d[-1]  # and at the end, smoothly
    vel = np.gradient(d, dt)
    acc = np.gradient(vel, dt)
    scale = min(
        peak_displacement / np.max(np.abs(d)),
        peak_velocity / np.max(np.abs(vel)),
        MAX_ACCEL / np.max(np.abs(acc)),
    )
    return np.concatenate([scale * d, np.zeros(extra)])


def evaluation_record(
    index: int, duration: float, peak_displacement: float, peak_velocity: float, extra: int = 0
) -> np.ndarray:
    """The fixed evaluation record ``index`` (in :data:`EVALUATION_RECORDS`)."""
    rng = np.random.default_rng(np.random.SeedSequence([SEISMIC_KEY, int(index)]))
    return seismic_record(rng, duration, peak_displacement, peak_velocity, extra=extra)


def tracking_task(
    model: PlantModel,
    name: str,
    description: str,
    duration: float,
    signals: Callable[[np.random.Generator], ReferenceSignal],
    measurement_noise: float = 0.0,
    parameter_perturbation: float = 0.0,
) -> Task:
    """Track ``y_ref`` over ``[0, duration]`` at 1 kHz from rest (``x(0) = 0``)."""
    n_steps = round(duration / DT)
    if abs(n_steps * DT - duration) > 1e-9:
        raise ValueError(f"duration = {duration!r} s must be a whole number of 1 ms steps")
    perturbed = PERTURBED + (PERTURBED_SPECIMEN if "z" in model.state_names else ())
    return Task(
        name=name,
        description=description,
        horizon=n_steps * DT,
        n_steps=n_steps,
        initial_state=dict.fromkeys(model.state_names, 0.0),
        sense="min",
        lagrange=lambda x, u, w, p, r: (1e3 * (x.y - r.y_ref)) ** 2 + RHO_U * u.u**2,
        path_constraints=state_bound_constraints(model, ("y",)),
        constraint_penalty=CONSTRAINT_PENALTY,
        references=(Variable("y_ref", "m", "reference table position", -0.2, 0.2),),
        signals=signals,
        measurement_noise_std={k: measurement_noise * s for k, s in SENSOR_STD.items()},
        parameter_perturbation=parameter_perturbation,
        perturbed=perturbed,
    )


def sine_task(
    model: PlantModel,
    amplitude: float = 0.05,
    frequency: float = 1.0,
    duration: float = 1.0,
    preview_steps: int = 20,
    measurement_noise: float = 0.0,
    parameter_perturbation: float = 0.0,
) -> Task:
    """Track ``amplitude sin(2 pi frequency t)`` (the seed's test signal by default)."""
    if amplitude * 2 * math.pi * frequency > MAX_SPEED:
        raise ValueError(
            f"amplitude * 2 pi frequency = {amplitude * 2 * math.pi * frequency:.3g} m/s exceeds "
            f"the rig's maximum speed {MAX_SPEED} m/s (amplitude = {amplitude!r} m, "
            f"frequency = {frequency!r} Hz)"
        )
    n = round(duration / DT) + preview_steps + 2
    grid = sine_reference(amplitude, frequency, n)

    def signals(rng: np.random.Generator) -> ReferenceSignal:
        return ReferenceSignal(grid, DT)

    return tracking_task(
        model,
        "sine",
        f"track {amplitude:g} m sin(2 pi {frequency:g} Hz t)",
        duration,
        signals,
        measurement_noise,
        parameter_perturbation,
    )


def seismic_task(
    model: PlantModel,
    duration: float = 2.0,
    peak_displacement: float = 0.1,
    peak_velocity: float = 0.5,
    record: int | None = None,
    preview_steps: int = 20,
    measurement_noise: float = 0.0,
    parameter_perturbation: float = 0.0,
) -> Task:
    """Track a seismic record: evaluation record ``record`` (fixed), or a fresh record drawn
    from each episode's seed when ``record`` is ``None``."""
    extra = preview_steps + 2
    if record is not None:
        fixed = evaluation_record(record, duration, peak_displacement, peak_velocity, extra)

        def signals(rng: np.random.Generator) -> ReferenceSignal:
            return ReferenceSignal(fixed, DT)

        what = f"evaluation record {record}"
    else:

        def signals(rng: np.random.Generator) -> ReferenceSignal:
            return ReferenceSignal(
                seismic_record(rng, duration, peak_displacement, peak_velocity, extra=extra), DT
            )

        what = "a random record per episode"
    return tracking_task(
        model,
        "seismic",
        f"track an earthquake-like displacement record ({what}), Bouc-Wen specimen",
        duration,
        signals,
        measurement_noise,
        parameter_perturbation,
    )
