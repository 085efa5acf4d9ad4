"""Optimal-control baselines of the Manutec r3 (docs/models/manutec_r3.md), executed in MuJoCo.

- :mod:`~baselines.manutec_r3.planning`: the tasks as NLPs (:func:`make_problem`,
  :func:`transcription`, :func:`solve` and its three task shortcuts; closed form or Pinocchio
  model), the plan for an env (:func:`plan_for_env`, :func:`plan_reach`) and the leaderboard's
  parametric NLPs on the payload-parametric Pinocchio plant (:func:`reference_transcription`,
  :func:`reference_plant`, :func:`solve_episode`);
- :mod:`~baselines.manutec_r3.open_loop`: :class:`ReplayController` (the optimal voltages on the
  env's grid, open loop) and :func:`make_replay_controller`;
- :mod:`~baselines.manutec_r3.tracking`: :class:`TrackingController` (computed torque on the
  Pinocchio model around a :class:`ReferenceTrajectory`) and :func:`make_tracking_controller`;
- :mod:`~baselines.manutec_r3.episode_optimum`: :func:`episode_references`, the per-episode
  optimum of the leaderboard (MinTime: the fewest control steps, :func:`min_time_controls`,
  with :func:`min_time_certificate` that one step fewer cannot reach the target; its solve path
  of the certifier, :func:`certify_min_time`);
- :mod:`~baselines.manutec_r3.builders`: the leaderboard's builders
  :func:`build_tracking`, :func:`build_replay_closed_form` (each ``(env) -> policy``).

Controllers follow the leaderboard interface (``name``, ``reset(seed)``, ``predict(obs) ->
(action, None)``). The plain ``casadi.Opti`` collocation the solve times are measured against is
``benchmarks/manutec_r3_opti.py``; the suite is ``leaderboards/suites/manutec_r3.py``.
"""

from baselines.manutec_r3.builders import build_replay_closed_form, build_tracking
from baselines.manutec_r3.episode_optimum import (
    MIN_TIME_CERTIFICATE_MARGIN,
    MIN_TIME_FREE_INTERVALS,
    MIN_TIME_PROBE_ITER,
    MinTimeCertificate,
    MinTimeEpisodeOptimum,
    episode_references,
    min_time_certificate,
    min_time_controls,
)
from baselines.manutec_r3.open_loop import (
    ReplayController,
    make_replay_controller,
    resample_controls,
)
from baselines.manutec_r3.planning import (
    DYNAMICS,
    REFERENCE_MARGIN,
    TASKS,
    Result,
    bounds_inside,
    fix_final_state,
    linear_guess,
    make_problem,
    payload_acceleration_function,
    plan_for_env,
    plan_reach,
    reference_plant,
    reference_transcription,
    robot_model,
    solve,
    solve_episode,
    solve_min_energy,
    solve_min_time,
    solve_obstacle,
    transcription,
    unwrap_robot_env,
)
from baselines.manutec_r3.tracking import (
    ReferenceTrajectory,
    TrackingController,
    make_tracking_controller,
)
from ocp_envs.plants.manutec_r3.parameters import START, TARGET

__all__ = [
    "DYNAMICS",
    "MIN_TIME_CERTIFICATE_MARGIN",
    "MIN_TIME_FREE_INTERVALS",
    "MIN_TIME_PROBE_ITER",
    "REFERENCE_MARGIN",
    "START",
    "TARGET",
    "TASKS",
    "MinTimeCertificate",
    "MinTimeEpisodeOptimum",
    "ReferenceTrajectory",
    "ReplayController",
    "Result",
    "TrackingController",
    "bounds_inside",
    "build_replay_closed_form",
    "build_tracking",
    "episode_references",
    "fix_final_state",
    "linear_guess",
    "make_problem",
    "make_replay_controller",
    "make_tracking_controller",
    "min_time_certificate",
    "min_time_controls",
    "payload_acceleration_function",
    "plan_for_env",
    "plan_reach",
    "reference_plant",
    "reference_transcription",
    "resample_controls",
    "robot_model",
    "solve",
    "solve_episode",
    "solve_min_energy",
    "solve_min_time",
    "solve_obstacle",
    "transcription",
    "unwrap_robot_env",
]
