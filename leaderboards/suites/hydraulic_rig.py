"""The seismic test rig's suite: the offline optimum of each episode, the rig's own controllers
(P-loop, the P-loop with the seed's online EKF identification, feedforward + feedback, tracking
NMPC), the RL agents and the floors, scored on a log scale (tracking costs span decades).

Every env is scored as ``gym.make(id)`` (nominal split): the sine's registered default is the
1 s period, the seismic env's the 2 s record drawn per seed (why: the envs' docstrings,
``ocp_envs/plants/hydraulic_rig/env.py``). The cost of the references is in BENCHMARKS.md
(``benchmarks/solve_all.py``)."""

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

ROBUST = {"parameter_perturbation": 0.1, "measurement_noise": 1.0}
"""The robustness split: every rig parameter drawn within 10 % of nominal per episode, unknown
to the controllers (which run on the nominal ones), and the sensors' noise switched on."""

REFERENCES = per_episode(
    episode_references,
    "offline optimum of each episode, reference known (multiple shooting on the env's exact map)",
)

REPLACEMENT_TRIES = 5
"""REPLACEMENT_RULE: the rig's exact map is non-smooth (Karnopp stick-slip window, dead zone,
signed square-root flow, pressure and Bouc-Wen projections). Where an episode's optimum sits on
a kink, IPOPT cycles across it (primal infeasibility ~1e-3 for hundreds of iterations, the
objective settled to ~1e-4) and no restart, smoothing homotopy or quasi-Newton variant tried
converges; such an episode's reference is not certified
(:func:`baselines.hydraulic_rig.episode_references`). Decided before the run: an evaluation
episode whose reference is not certified on either split is replaced by the first of the
seeds ``s + 10000 j``, ``j = 1 ... 5`` (:data:`leaderboards.suites.REPLACEMENT_STRIDE`) whose
reference is certified on both; the report names every replaced seed. A seed is never chosen
for what any controller or agent scores on it: only the references decide."""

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
    robust_kwargs={SINE: ROBUST, SEISMIC: ROBUST},
    score_scale="log",  # tracking costs: J* ~ 1e-2, controllers 2e-2 … 5e1, random ~ 2e3
    # the rule for episodes whose reference is not certified (REPLACEMENT_RULE)
    replace_uncertified={SINE: REPLACEMENT_TRIES, SEISMIC: REPLACEMENT_TRIES},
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
    robust_kwargs={SINE_10MS: ROBUST},
    score_scale="log",
    replace_uncertified={SINE_10MS: REPLACEMENT_TRIES},
)
"""The sine on the rig with each action held 10 ms (a control rate an agent can learn at): the
same episodes as :data:`SUITE`'s sine (the default 1 s, robust split), 100 actions per episode
instead of 1000; ``J*`` is the optimum under that hold, so the report shows what the slower
rate costs the optimal controller (its ``J*`` against the 1 ms env's). The seismic env takes
``action_hold`` too, but is not offered held: its held episode optimum does not converge on
some records (Ipopt cycles at a stick-slip kink: 300 iterations on two of four records of 2 s,
the objective settled to 1e-5 and the dual infeasibility not), so its ``J*`` would not be
certified."""
