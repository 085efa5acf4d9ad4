"""The batch reactor's suite: the certified optimum, NMPC (with and without an EKF), the CMSC
optimum replayed open loop, the RL agents and the floors; the robust split perturbs every
parameter by up to 20 %."""

from __future__ import annotations

from leaderboards.entries import FLOORS, GENERIC, LEARNED
from leaderboards.suites import Suite, certified_references

ENV = "ocp_envs/BatchReactor-v0"

SUITE = Suite(
    name="batch-reactor",
    env_ids=(ENV,),
    entries=(
        GENERIC["certified-optimum"],
        GENERIC["nmpc"],
        GENERIC["nmpc-ekf"],
        GENERIC["cmsc-open-loop"],
        *LEARNED,
        *FLOORS,
    ),
    references=certified_references,
    robust_kwargs={ENV: {"parameter_perturbation": 0.2}},
    full_rl_seeds=10,  # cheap: 20 steps an episode
    quick_rl_seeds=3,
)
