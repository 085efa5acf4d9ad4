"""Reference controllers for the truck's seat actuator (``ocp_envs/TruckRideComfort-v0``,
docs/models/truck.md §Baselines).

All follow the policy interface of the leaderboard (``name``, ``reset(seed)``,
``predict(obs) -> (action, None)``) and project every action onto ``|F| <= 1000 N``:

- :mod:`~baselines.truck.controllers`: :class:`Passive` (``F = 0``); :class:`Skyhook`, skyhook
  damping on the seat velocity estimated from the measured seat acceleration by a leaky
  integrator, with the measured seat spring force cancelled; :class:`PreviewLQR`, a discrete
  LQR with road preview on the model linearised at the equilibrium (:func:`linearised`,
  :func:`cost_rows`), full-state feedback from ``env.unwrapped.state`` (a reference);
  :class:`PreviewNMPC`, receding-horizon NMPC with road preview on the nonlinear model (multiple
  shooting, Ipopt warm-started), full-state feedback as well;
- :mod:`~baselines.truck.tuning`: :func:`skyhook_sweep`, the sweep that chose the skyhook's
  gains, and :func:`episode_cost`;
- :mod:`~baselines.truck.builders`: the leaderboard's :func:`build_passive`,
  :func:`build_skyhook`, :func:`build_preview_lqr`, :func:`build_preview_nmpc` (each ``(env) ->
  policy``).

The per-episode optimum is the generic :func:`baselines.solve_path.episode_optima`.
"""

from baselines.truck.builders import (
    build_passive,
    build_preview_lqr,
    build_preview_nmpc,
    build_skyhook,
    env_speed,
)
from baselines.truck.controllers import (
    F_HIGH,
    F_LOW,
    Passive,
    PreviewLQR,
    PreviewNMPC,
    Skyhook,
    TruckPolicy,
    cost_rows,
    linearised,
)
from baselines.truck.tuning import episode_cost, skyhook_sweep

__all__ = [
    "F_HIGH",
    "F_LOW",
    "Passive",
    "PreviewLQR",
    "PreviewNMPC",
    "Skyhook",
    "TruckPolicy",
    "build_passive",
    "build_preview_lqr",
    "build_preview_nmpc",
    "build_skyhook",
    "cost_rows",
    "env_speed",
    "episode_cost",
    "linearised",
    "skyhook_sweep",
]
