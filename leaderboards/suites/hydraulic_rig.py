"""The seismic test rig's suite: the offline optimum of each episode, the rig's own controllers
(P-loop, the P-loop with the seed's online EKF identification, feedforward + feedback, tracking
NMPC), the RL agents and the floors, scored on a log scale (tracking costs span decades)."""

from __future__ import annotations

from baselines.hydraulic_rig import (
    build_ff_fb,
    build_nmpc,
    build_p_loop,
    build_p_loop_ekf_id,
    episode_references,
)
from leaderboards.entries import FLOORS, GENERIC, LEARNED, plant_entry
from leaderboards.suites import Suite, per_episode

SINE = "ocp_envs/HydraulicRigSine-v0"
SEISMIC = "ocp_envs/HydraulicRigSeismic-v0"
SINE_10MS = "ocp_envs/HydraulicRigSine10ms-v0"

ENV_KWARGS = {SINE: {"duration": 1.0}, SEISMIC: {"duration": 2.0}}
"""The env arguments under which each rig env is scored.

- Sine, ``duration = 1.0`` s (1000 steps): one full period of the seed's 50 mm / 1 Hz test
  signal, with the breakaway from rest (the stick-slip transient, where the controllers
  differ most) and both reversals of the motion; the default 5 s repeats the same period four
  more times. Nominal: all seeds are the same episode, one solve; robust: one per seed.
- Seismic, ``duration = 2.0`` s (2000 steps, the env's minimum): a complete record (rise,
  strong motion at 0.5 s, taper, back to rest; scaled to the same displacement, speed and
  acceleration limits as longer records) drawn from each seed (``record=None``), with the
  specimen: every seed is a new reference, so RL training sees fresh records per episode.

The cost of the references is in BENCHMARKS.md (``benchmarks/solve_all.py``)."""

ROBUST = {"parameter_perturbation": 0.1, "measurement_noise": 1.0}
"""The robustness split: every rig parameter drawn within 10 % of nominal per episode, unknown
to the controllers (which run on the nominal ones), and the sensors' noise switched on."""

REFERENCES = per_episode(
    episode_references,
    "offline optimum of each episode, reference known (multiple shooting on the env's exact map)",
)

SUITE = Suite(
    name="hydraulic-rig",
    env_ids=(SINE, SEISMIC),
    entries=(
        GENERIC["certified-optimum"],
        # the rig's own controllers, all on the env's nominal parameters (the builder gets the
        # env of the split); docs/models/hydraulic_rig.md §Reference values
        plant_entry("p-loop", "controller", build_p_loop),
        plant_entry("p-loop-ekf-id", "controller", build_p_loop_ekf_id),
        plant_entry("ff-fb", "controller", build_ff_fb),
        plant_entry("nmpc", "controller", build_nmpc),
        *LEARNED,
        *FLOORS,
    ),
    references=REFERENCES,
    env_kwargs=ENV_KWARGS,
    robust_kwargs={SINE: ROBUST, SEISMIC: ROBUST},
    score_scale="log",  # tracking costs: J* ~ 1e-2, controllers 2e-2 … 5e1, random ~ 2e3
)

SUITE_10MS = Suite(
    name="hydraulic-rig-10ms",
    env_ids=(SINE_10MS,),
    entries=(
        GENERIC["certified-optimum"],
        # the controllers that work at a 100 Hz sample-and-hold; the NMPC (and the EKF of
        # p-loop-ekf-id) predict with the 1 ms step and are left out
        plant_entry("p-loop", "controller", build_p_loop),
        plant_entry("ff-fb", "controller", build_ff_fb),
        *LEARNED,
        *FLOORS,
    ),
    references=REFERENCES,
    env_kwargs={SINE_10MS: ENV_KWARGS[SINE]},
    robust_kwargs={SINE_10MS: ROBUST},
    score_scale="log",
)
"""The sine on the rig with each action held 10 ms (a control rate an agent can learn at): the
same episodes as :data:`SUITE`'s sine (1 s, robust split), 100 actions per episode instead of
1000; ``J*`` is the optimum under that hold, so the report shows what the slower rate costs
the optimal controller (its ``J*`` against the 1 ms env's). The seismic env takes
``action_hold`` too, but is not offered held: its held episode optimum does not converge on
some records (Ipopt cycles at a stick-slip kink: 300 iterations on two of four records of 2 s,
the objective settled to 1e-5 and the dual infeasibility not), so its ``J*`` would not be
certified."""
