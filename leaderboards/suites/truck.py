"""The truck's suite: each episode's optimum on its own road (multiple shooting on the env's
map), the seat actuator's own controllers (passive, skyhook, the full-state preview LQR and
preview NMPC), the RL
agents and the floors, scored on a log scale (``J`` spans decades: J* ~ 1e-9, passive ~ 0.2)."""

from __future__ import annotations

from baselines.truck import build_passive, build_preview_lqr, build_preview_nmpc, build_skyhook
from leaderboards.entries import FLOORS, GENERIC, LEARNED, plant_entry
from leaderboards.suites import Suite, certified_references

RIDE = "ocp_envs/TruckRideComfort-v0"
RIDE_10MS = "ocp_envs/TruckRideComfort10ms-v0"

ENV_KWARGS = {RIDE: {"duration": 1.0, "substeps": 1}}
"""The env arguments under which the truck is scored: the default road (a fresh ISO 8608
class B road per seed at 20 m/s, 100-step preview), ``duration = 1.0`` s (1000 steps) instead
of 5 s, and one RK4 substep per 1 ms step instead of 15. Every seed is its own road, so every
evaluation seed needs its own optimum, a multiple-shooting NLP with exact Hessian on the env's
28-state map, whose cost and memory grow with steps times substeps (BENCHMARKS.md §Truck ride
comfort times the 1 s and 5 s optima; at 15 substeps even 0.5 s ran out of memory). 1 s at 1
substep keeps ten seeds of both splits within minutes on two cores and still spans 20 m of
road, the rear wheel's 0.25 s lag and the seat's and cabin's 1-2 Hz modes; the scored env is
the same 1-substep map, so ``J*`` and the controllers' ``J`` are on one simulator."""

ROBUST = {"parameter_perturbation": 0.1, "measurement_noise": 1.0}
"""The robustness split: all 31 truck parameters drawn within 10 % of nominal per episode,
unknown to the controllers (which use the nominal ones), and the sensors' noise switched on."""

SUITE = Suite(
    name="truck",
    env_ids=(RIDE,),
    entries=(
        GENERIC["certified-optimum"],
        plant_entry("passive", "controller", build_passive),
        plant_entry("skyhook", "controller", build_skyhook),
        plant_entry("preview-lqr", "controller", build_preview_lqr),
        plant_entry("preview-nmpc", "controller", build_preview_nmpc),
        *LEARNED,
        *FLOORS,
    ),
    references=certified_references,  # per episode: every seed draws its own road
    env_kwargs=ENV_KWARGS,
    robust_kwargs={RIDE: ROBUST},
    score_scale="log",
)

SUITE_10MS = Suite(
    name="truck-10ms",
    env_ids=(RIDE_10MS,),
    entries=(
        GENERIC["certified-optimum"],
        # the controllers that work at a 100 Hz sample-and-hold (the preview LQR and NMPC are
        # designed on the 1 ms step: held 10 ms, the LQR destabilises the seat)
        plant_entry("passive", "controller", build_passive),
        plant_entry("skyhook", "controller", build_skyhook),
        *LEARNED,
        *FLOORS,
    ),
    references=certified_references,
    env_kwargs={RIDE_10MS: ENV_KWARGS[RIDE]},
    robust_kwargs={RIDE_10MS: ROBUST},
    score_scale="log",
)
"""The truck with the seat force held 10 ms: the same episodes as :data:`SUITE` (1 s, one RK4
substep, a road per seed), 100 actions per episode; ``J*`` is the optimum under that hold."""
