"""Reference controllers, estimators and offline optima for the hydraulic test rig
(docs/models/hydraulic_rig.md).

All controllers read the rig envs' observation ``[y_m, P_m, v_m, t, y_ref(t + j dt), j = 0..H]``
(``ocp_envs/HydraulicRigSine-v0``, ``ocp_envs/HydraulicRigSeismic-v0``) and follow the policy
interface of the leaderboard (``name``, ``reset(seed)``, ``predict(obs) -> (action, None)``).
Which module holds what:

- :mod:`~baselines.hydraulic_rig.common`: the observation layout (``OBS_*``), the input bounds
  ``U_LOW``, ``U_HIGH``, the nominal sensor noise, :func:`rig_parameters`,
  :func:`rig_parameters_of`;
- :mod:`~baselines.hydraulic_rig.controllers`: :class:`ProportionalLoop` (``u = 200 (y_ref -
  y_m)`` V/m saturated at +-10 V, docs/models/hydraulic_rig.md §Reference values);
  :class:`FeedforwardFeedback`, the seed's controller: the inverse of the nominal fifth-order
  model (inertia, friction, compressibility, flow law with dead-zone compensation, valve lag)
  on the reference preview, plus the linear position feedback; :class:`IdentifyingPolicy`,
  a policy with the online identification running on its loop;
- :mod:`~baselines.hydraulic_rig.identification`: :class:`FirstOrderIdentifier`, the seed's
  online EKF identification of ``G(s) = k / (tau s + 1)`` from reference to measured position
  with the augmented state ``(y, k, tau)`` (forward-Euler discretisation,
  :class:`~ocp_envs.core.simulator.ForwardEulerSimulator`; seed eqs. (21)-(25)), and its model
  :func:`first_order_model`;
- :mod:`~baselines.hydraulic_rig.tracking_nmpc`: :class:`TrackingNMPC`, receding-horizon
  tracking NMPC with the reference preview on the smoothed model, Gauss-Newton real-time
  iteration (one condensed box QP per control step, :func:`baselines.qp.box_qp`), with an EKF
  for the unmeasured states and the unknown external (specimen) force;
- :mod:`~baselines.hydraulic_rig.episode_optimum`: :func:`certified_optimum`
  (:class:`RigOptimum`), the offline optimum of a whole episode with the reference known
  (multiple shooting on the env's own exact map), replayed in the env; :func:`episode_references`
  (with :class:`EpisodeNLP`, :func:`episode_nlp`), the same optimum per leaderboard episode
  (seed: reference record, perturbed parameters), one NLP per env structure built from
  ``Function.map`` of the env's one-step map and re-solved per seed; :func:`certify_episode`, the
  rig's solve path of the certifier (:func:`baselines.certified.solve_reference`);
- :mod:`~baselines.hydraulic_rig.builders`: the leaderboard's builders :func:`build_p_loop`,
  :func:`build_p_loop_ekf_id`, :func:`build_ff_fb`, :func:`build_nmpc`, :func:`build_certified`
  (each ``(env) -> policy``; the suite is ``leaderboards/suites/hydraulic_rig.py``).

The C compilation of the NMPC's and the episode NLP's functions is
:mod:`ocp_envs.core.compiled` (cached under ``$OCP_ENVS_CACHE``).
"""

from baselines.hydraulic_rig.builders import (
    build_certified,
    build_ff_fb,
    build_nmpc,
    build_p_loop,
    build_p_loop_ekf_id,
)
from baselines.hydraulic_rig.common import (
    NOMINAL_SENSOR_STD,
    OBS_P,
    OBS_REF,
    OBS_T,
    OBS_V,
    OBS_Y,
    U_HIGH,
    U_LOW,
    rig_parameters,
    rig_parameters_of,
)
from baselines.hydraulic_rig.controllers import (
    FeedforwardFeedback,
    IdentifyingPolicy,
    ProportionalLoop,
)
from baselines.hydraulic_rig.episode_optimum import (
    EpisodeNLP,
    RigOptimum,
    certified_optimum,
    episode_nlp,
    episode_references,
)
from baselines.hydraulic_rig.identification import FirstOrderIdentifier, first_order_model
from baselines.hydraulic_rig.tracking_nmpc import TrackingNMPC
from ocp_envs.core.simulator import ForwardEulerSimulator

__all__ = [
    "NOMINAL_SENSOR_STD",
    "OBS_P",
    "OBS_REF",
    "OBS_T",
    "OBS_V",
    "OBS_Y",
    "U_HIGH",
    "U_LOW",
    "EpisodeNLP",
    "FeedforwardFeedback",
    "FirstOrderIdentifier",
    "ForwardEulerSimulator",
    "IdentifyingPolicy",
    "ProportionalLoop",
    "RigOptimum",
    "TrackingNMPC",
    "build_certified",
    "build_ff_fb",
    "build_nmpc",
    "build_p_loop",
    "build_p_loop_ekf_id",
    "certified_optimum",
    "episode_nlp",
    "episode_references",
    "first_order_model",
    "rig_parameters",
    "rig_parameters_of",
]
