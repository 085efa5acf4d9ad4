"""The truck's suite: each episode's optimum on its own road (multiple shooting on the env's
map), the seat actuator's own controllers (passive, skyhook, the full-state preview LQR and
preview NMPC), the RL
agents and the floors, scored on a log scale (``J`` spans decades: J* ~ 1e-9, passive ~ 0.2).

Every env is scored as ``gym.make(id)`` (nominal split): the registered default is a fresh
ISO 8608 class B road per seed at 20 m/s, 1 s, one RK4 substep per 1 ms step (why: the env's
docstring, ``ocp_envs/plants/truck/env.py``)."""

from __future__ import annotations

from baselines.truck import build_passive, build_preview_lqr, build_preview_nmpc, build_skyhook
from leaderboards.entries import FLOORS, GENERIC, LEARNED, plant_entry
from leaderboards.suites import Suite, certified_references

RIDE = "ocp_envs/TruckRideComfort-v0"
RIDE_10MS = "ocp_envs/TruckRideComfort10ms-v0"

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
    robust_kwargs={RIDE_10MS: ROBUST},
    score_scale="log",
)
"""The truck with the seat force held 10 ms: the same episodes as :data:`SUITE` (the default
1 s, one RK4 substep, a road per seed), 100 actions per episode; ``J*`` is the optimum under
that hold."""
