"""The Manutec r3 robot's suite: each episode's optimum on the env's map, computed-torque
tracking of the optimum, the literature task's optimum replayed open loop, the RL agents and the
floors. The robust split draws a payload per episode, unknown to the controllers and known to
the references."""

from __future__ import annotations

from baselines.manutec_r3 import build_replay_closed_form, build_tracking, episode_references
from leaderboards.entries import FLOORS, GENERIC, LEARNED, plant_entry
from leaderboards.suites import Suite, per_episode

MIN_ENERGY = "ocp_envs/ManutecR3MinEnergy-v0"
MIN_TIME = "ocp_envs/ManutecR3MinTime-v0"
REACH = "ocp_envs/ManutecR3Reach-v0"
OBSTACLE = "ocp_envs/ManutecR3Obstacle-v0"


SUITE = Suite(
    name="manutec-r3",
    env_ids=(MIN_ENERGY, MIN_TIME, REACH, OBSTACLE),
    entries=(
        GENERIC["certified-optimum"],
        plant_entry("tracking", "controller", build_tracking),
        plant_entry("replay-closed-form", "controller", build_replay_closed_form),
        *LEARNED,
        *FLOORS,
    ),
    references=per_episode(
        episode_references,
        "optimum of each episode on the env's map (MinTime: fewest steps to the target, "
        "Pinocchio model, with K - 1 proved unreachable by the free-step-length bound, a local "
        "NLP), replayed in MuJoCo",
    ),
    # scored at the defaults: the benchmark of docs/models/manutec_r3.md §Tasks (payload 0 kg,
    # success tolerance 0.01 rad, 5 ms control interval), 106 ... 300 steps an episode
    robust_kwargs={
        MIN_ENERGY: {"random_payload": True, "payload_max": 3.0},
        MIN_TIME: {"random_payload": True},
        REACH: {"random_payload": True},
        OBSTACLE: {"random_payload": True, "payload_max": 3.0},
    },
)
