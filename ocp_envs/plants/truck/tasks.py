"""Ride comfort on the planar truck (docs/models/truck.md §Tasks, §Env): the seat actuator ``F``
minimises the ISO 2631-1 ``W_k``-weighted seat acceleration over a road at constant speed.

Objective (minimised) [(m/s^2)^2 s]::

    J = int_0^tf a_w(t)^2 dt,        a_w = W_k * a_seat   (``weighting="Wk"``),
                                     a_w = a_seat         (``weighting=None``),

so ``J / tf`` is the mean square of the weighted seat acceleration and ``sqrt(J / tf)`` its RMS,
the comfort measure of ISO 2631-1. ``W_k`` is the minimal state-space realisation of
:mod:`ocp_envs.plants.truck.comfort` without the 100 Hz low-pass (``band_limit_high=False``: six
filter states ``wk1 .. wk6`` appended to the truck's 22, at rest at the start; ``a_w = C x_f``,
no feed-through), driven by the model's seat acceleration (the rate of ``v_st``).

Path constraints (``g <= 0``): the seat travel ``|z_st - z_cb(5.2 m)| <= 0.08 m`` (the seat's
rattle space, :data:`SEAT_TRAVEL_MAX`), two inequalities, and the model's state bounds
(docs/models/truck.md §Bounds: far outside any ride; they flag a diverging simulation). The
reward's exact penalty weight is :data:`CONSTRAINT_PENALTY`.

Road (the disturbance ``w`` of the model, :mod:`ocp_envs.plants.truck.roads`): ``"iso8608"`` a
seeded random road of ISO 8608 class A-D per episode (drawn from the episode's seed), at
10-25 m/s; ``"bump"`` the canonical cosine bump (0.05 m high, 1 m long, from 5 m) at any speed in
(0, 40] m/s. The wheel inputs are sampled on the control grid (1 ms) and held first-order
between grid points by the simulator (:mod:`ocp_envs.core.simulator`), as every signal of the
project; the grid runs past the horizon by the observation's preview.

Control grid: :data:`DT` = 1 ms (the 1 kHz of comfort.py), RK4 with :data:`SUBSTEPS` substeps;
accuracy against Radau in docs/models/truck.md §Env and ``tests/test_truck_env.py``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable

import casadi as ca
import numpy as np

from ocp_envs.core.model import PlantModel, Symbols, Variable
from ocp_envs.core.task import Constraint, Task, state_bound_constraints
from ocp_envs.core.validation import check_int, check_number
from ocp_envs.plants.truck.comfort import wk_casadi, wk_state_dim
from ocp_envs.plants.truck.model import truck_model
from ocp_envs.plants.truck.roads import (
    BUMP_SPEEDS,
    FADE_LENGTH,
    ISO8608_SPEEDS,
    CosineBump,
    RoadProfile,
    iso8608_road,
)

DT = 1e-3  # s, control interval
SUBSTEPS = 1  # RK4 substeps per control interval (the env's default; docs/models/truck.md §Env)
SEAT_TRAVEL_MAX = 0.08  # m, the seat's rattle space, |z_st - z_cb(5.2 m)|
CONSTRAINT_PENALTY = 1e4
"""``rho`` of the reward's exact l1 penalty [(m/s^2)^2 s per m s]. Path violations enter as
``rho dt max(0, g)`` per step, ``rho dt = 10 (m/s^2)^2 s / m`` per grid point. The constraints
are inactive at the optimum: the largest multiplier of a grid-point constraint
(``baselines.shooting.largest_multipliers`` on the env's map) is below 1e-9 on the bump at 20
and 40 m/s and on class-D roads at 20 and 25 m/s (1 s; docs/models/truck.md §Env), so any
positive weight is exact. In the objective's scale: 1 cm beyond the rattle space for 0.1 s costs
10 (m/s^2)^2 s, 15-25 times the passive truck's whole ``J`` on the default road (0.39-0.72 in
5 s), so a violation never pays."""

ROADS = ("iso8608", "bump")
ROAD_CLASSES = ("A", "B", "C", "D")
WEIGHTINGS = ("Wk", None)
DURATION_MAX = 60.0  # s
PREVIEW_MAX = 1000  # control intervals

FILTER_STATES = tuple(f"wk{i + 1}" for i in range(wk_state_dim(False)))

SENSOR_RANGE = {
    "a_seat": 20.0,  # m/s^2, +-2 g accelerometers
    "a_chassis": 20.0,
    "seat_travel": 0.1,  # m, the seat's position sensor (rattle space +-0.08 m)
    "susp_rear_travel": 0.15,  # m, suspension position sensors
    "susp_front_travel": 0.15,
}
"""The env's sensor ranges (observations are clipped to them)."""

SENSOR_STD = {
    "a_seat": 0.05,  # m/s^2
    "a_chassis": 0.05,
    "seat_travel": 5e-4,  # m
    "susp_rear_travel": 5e-4,
    "susp_front_travel": 5e-4,
}
"""Nominal sensor noise (standard deviation at ``measurement_noise = 1``)."""

_SEAT_ACCEL = "v_st"  # the state whose rate is the seat acceleration


@functools.cache
def _truck() -> PlantModel:
    return truck_model()


def ride_comfort_model(weighting: str | None = "Wk") -> PlantModel:
    """The truck of :func:`~ocp_envs.plants.truck.model.truck_model` with the env's sensor
    ranges (:data:`SENSOR_RANGE`) and, for ``weighting="Wk"``, the six ``W_k`` filter states
    ``wk1 .. wk6`` [m/s^2] driven by the seat acceleration (unbounded; 0 at rest)."""
    weighting = _check_weighting(weighting)
    truck = _truck()
    outputs = tuple(
        dataclasses.replace(v, lower=-SENSOR_RANGE[v.name], upper=SENSOR_RANGE[v.name])
        for v in truck.output_variables
    )
    if weighting is None:
        return dataclasses.replace(truck, name="truck_ride", outputs=outputs)

    def rhs(x: Symbols, u: Symbols, w: Symbols, p: Symbols) -> dict[str, ca.SX]:
        out = dict(truck.rhs(x, u, w, p))
        xf_dot, _ = wk_casadi(_filter_state(x), out[_SEAT_ACCEL], band_limit_high=False)
        out |= {n: xf_dot[i] for i, n in enumerate(FILTER_STATES)}
        return out

    filters = tuple(
        Variable(n, "m/s^2", f"ISO 2631-1 W_k filter state {i + 1} (no 100 Hz low-pass)")
        for i, n in enumerate(FILTER_STATES)
    )
    return dataclasses.replace(
        truck,
        name="truck_ride_wk",
        description=truck.description + ", with the ISO 2631-1 W_k filter of the seat",
        states=truck.states + filters,
        rhs=rhs,
        outputs=outputs,
    )


def _filter_state(x: Symbols) -> ca.SX:
    return ca.vertcat(*[x[n] for n in FILTER_STATES])


def seat_acceleration(x: Symbols, u: Symbols, w: Symbols, p: Symbols) -> ca.SX:
    """The seat's vertical acceleration [m/s^2] (the truck model's rate of ``v_st``)."""
    return _truck().rhs(x, u, w, p)[_SEAT_ACCEL]


def weighted_acceleration(x: Symbols) -> ca.SX:
    """``a_w = C x_f`` [m/s^2]: the ``W_k``-weighted seat acceleration (no feed-through)."""
    _, a_w = wk_casadi(_filter_state(x), 0.0, band_limit_high=False)
    return a_w


def seat_travel(x: Symbols, u: Symbols, p: Symbols) -> ca.SX:
    """``z_st - z_cb(5.2 m)`` [m], the model's ``seat_travel`` output."""
    return _truck().output_map(x, u, p)["seat_travel"]


class RoadSignal:
    """The wheel inputs ``w`` of an episode on the control grid, ``w_grid[k] = w(k dt)`` (rows
    ``zr_front, zr_front_dot, zr_rear, zr_rear_dot``), as the task's signal ``t -> (w, r)``;
    linear between grid points, held at the last row beyond it. ``road`` is the profile."""

    __slots__ = ("dt", "road", "w_grid")

    def __init__(self, road: RoadProfile, w_grid: np.ndarray, dt: float):
        self.road = road
        self.w_grid = np.asarray(w_grid, dtype=float)
        self.w_grid.setflags(write=False)
        self.dt = float(dt)

    def value(self, t: float) -> np.ndarray:
        s = t / self.dt
        k = round(s)
        g = self.w_grid
        if abs(s - k) < 1e-9:  # on the grid (every call of the env)
            return g[min(k, len(g) - 1)].copy()
        k = int(s)
        if k >= len(g) - 1:
            return g[-1].copy()
        f = s - k
        return (1 - f) * g[k] + f * g[k + 1]

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self.value(t), np.zeros(0)

    def on_grid(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(w, r)`` at the grid points ``k dt``, ``k = 0 .. n`` (rows): what the calls at
        those times give, in one array (the vector env's)."""
        g = self.w_grid
        return g[np.minimum(np.arange(n + 1), len(g) - 1)].copy(), np.zeros((n + 1, 0))


def road_signals(
    road: str, road_class: str, speed: float, n_grid: int, dt: float = DT
) -> Callable[[np.random.Generator], RoadSignal]:
    """The per-episode road signal on ``n_grid`` grid points: the bump (the same every
    episode) or a fresh ISO 8608 road of ``road_class`` drawn from the episode's generator."""
    if road == "bump":
        bump = CosineBump()
        fixed = RoadSignal(bump, bump.wheel_inputs(speed, dt, n_grid - 1), dt)
        return lambda rng: fixed
    length = speed * dt * (n_grid - 1) + 1.0  # m, the front wheel's way, and a margin

    def signals(rng: np.random.Generator) -> RoadSignal:
        profile = iso8608_road(road_class, length, seed=rng)
        return RoadSignal(profile, profile.wheel_inputs(speed, dt, n_grid - 1), dt)

    return signals


def _check_weighting(weighting: object) -> str | None:
    if weighting not in WEIGHTINGS or isinstance(weighting, bool):
        raise ValueError(f"weighting = {weighting!r} must be 'Wk' or None")
    return weighting  # type: ignore[return-value]


def check_road(road: object, road_class: object, speed: object) -> tuple[str, str, float]:
    """``(road, road_class, speed)`` checked: ``road`` in :data:`ROADS`, ``road_class`` in
    :data:`ROAD_CLASSES`, ``speed`` [m/s] in 10-25 (ISO 8608 roads) or (0, 40] (the bump)."""
    if not isinstance(road, str) or road not in ROADS:
        raise ValueError(f"road = {road!r} must be one of {', '.join(map(repr, ROADS))}")
    if not isinstance(road_class, str) or road_class not in ROAD_CLASSES:
        raise ValueError(
            f"road_class = {road_class!r} must be one of {', '.join(map(repr, ROAD_CLASSES))}"
        )
    if road == "iso8608":
        speed = check_number("speed [m/s] (road 'iso8608')", speed, *ISO8608_SPEEDS)
    else:
        speed = check_number("speed [m/s] (road 'bump')", speed, *BUMP_SPEEDS, low_open=True)
    return road, road_class, speed


def check_duration(duration: object) -> int:
    """The number of 1 ms steps of ``duration`` [s] in (0, 60], else ``ValueError``."""
    d = check_number("duration [s]", duration, 0.0, DURATION_MAX, low_open=True)
    n = round(d / DT)
    if n < 1 or abs(n * DT - d) > 1e-9:
        raise ValueError(f"duration = {duration!r} s must be a whole number of 1 ms steps")
    return n


def ride_comfort_task(
    model: PlantModel,
    road: str = "iso8608",
    road_class: str = "B",
    speed: float = 20.0,
    duration: float = 1.0,
    preview_steps: int = 100,
    measurement_noise: float = 0.0,
    parameter_perturbation: float = 0.0,
) -> Task:
    """Minimise ``int a_w^2 dt`` (or ``int a_seat^2 dt`` on a model without the filter) over
    ``duration`` [s] from the static equilibrium, seat travel within +-0.08 m, on ``road``
    (module docstring); the road grid covers ``preview_steps`` intervals past the horizon."""
    road, road_class, speed = check_road(road, road_class, speed)
    n_steps = check_duration(duration)
    preview_steps = check_int("preview_steps", preview_steps, 0, PREVIEW_MAX)
    noise = check_number("measurement_noise", measurement_noise, 0.0, 100.0)
    pert = check_number("parameter_perturbation", parameter_perturbation, 0.0, 0.5)
    if road == "iso8608":  # the road must be longer than its fade-in from level ground
        driven = speed * DT * (n_steps + preview_steps + 1)
        if driven + 1.0 < FADE_LENGTH:
            shortest = ((FADE_LENGTH - 1.0) / (speed * DT) - preview_steps - 1) * DT
            raise ValueError(
                f"duration = {duration!r} s at {speed:g} m/s with a {preview_steps}-step "
                f"preview covers {driven:.2f} m of road; a random road fades in over its first "
                f"{FADE_LENGTH:g} m: duration must be >= {math.ceil(shortest / DT) * DT:.3f} s "
                "(or road='bump')"
            )
    weighted = "wk1" in model.state_names

    def lagrange(x: Symbols, u: Symbols, w: Symbols, p: Symbols, r: Symbols) -> ca.SX:
        a = weighted_acceleration(x) if weighted else seat_acceleration(x, u, w, p)
        return a**2

    travel = (
        Constraint(
            "seat_travel_max",
            lambda x, u, w, p, r: seat_travel(x, u, p) - SEAT_TRAVEL_MAX,
            "m",
            f"seat travel <= {SEAT_TRAVEL_MAX:g} m",
        ),
        Constraint(
            "seat_travel_min",
            lambda x, u, w, p, r: -SEAT_TRAVEL_MAX - seat_travel(x, u, p),
            "m",
            f"seat travel >= -{SEAT_TRAVEL_MAX:g} m",
        ),
    )
    what = f"ISO 8608 class {road_class} road (random per episode)" if road == "iso8608" else "bump"
    return Task(
        name="ride_comfort",
        description=(
            f"minimise int {'a_w' if weighted else 'a_seat'}^2 dt over {duration:g} s on the "
            f"{what} at {speed:g} m/s, |seat travel| <= {SEAT_TRAVEL_MAX:g} m"
        ),
        horizon=n_steps * DT,
        n_steps=n_steps,
        initial_state=dict.fromkeys(model.state_names, 0.0),
        sense="min",
        lagrange=lagrange,
        path_constraints=travel + state_bound_constraints(model),
        constraint_penalty=CONSTRAINT_PENALTY,
        signals=road_signals(road, road_class, speed, n_steps + preview_steps + 2),
        measurement_noise_std={k: noise * s for k, s in SENSOR_STD.items()},
        parameter_perturbation=pert,
    )


def rms(objective: float, horizon: float) -> float:
    """The RMS ``sqrt(J / tf)`` [m/s^2] of the (weighted) seat acceleration of an objective."""
    return math.sqrt(max(objective, 0.0) / horizon)
