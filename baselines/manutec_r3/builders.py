"""The leaderboard's builders of the robot's controllers, each ``(env) -> policy`` (the suite is
``leaderboards/suites/manutec_r3.py``)."""

from __future__ import annotations

from typing import Any

from baselines.manutec_r3.open_loop import ReplayController, make_replay_controller
from baselines.manutec_r3.tracking import TrackingController, make_tracking_controller


def build_replay_closed_form(env: Any) -> ReplayController:
    """The open-loop optimum of the literature task (exact rest at the target, 150 collocation
    intervals, no safety margin, nominal payload) replayed in MuJoCo: a controller, not a
    reference. It shows what the literature's plan is worth on the env; where its constraints
    are active (Obstacle's collision spheres, some Reach draws' speed bounds) the replay may
    overstep them by the integrator's error, and those episodes score as infeasible."""
    return make_replay_controller(env, dynamics="closed")


def build_tracking(env: Any) -> TrackingController:
    """Computed-torque tracking (Pinocchio M(q), nominal payload) of the closed-form optimum
    planned 2 % inside the speed bounds (Reach: planned at each episode's first step)."""
    return make_tracking_controller(env)
