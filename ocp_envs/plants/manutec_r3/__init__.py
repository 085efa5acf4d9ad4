"""Manutec r3 industrial robot (docs/models/manutec_r3.md): one parameter table (``parameters``),
three views of it (closed-form CasADi ``model``, MuJoCo ``mjcf``, ``pinocchio_model``), the
``tasks`` and the MuJoCo-stepped envs (``env``: ManutecR3MinEnergy/MinTime/Reach/Obstacle-v0).

``mujoco`` and ``pin`` (the ``robot`` extra) are imported by ``mjcf``/``env`` and
``pinocchio_model`` only; the closed form needs neither.
"""

from ocp_envs.plants.manutec_r3.model import manutec_r3_model
from ocp_envs.plants.manutec_r3.parameters import NOMINAL, START, TARGET, ManutecR3Parameters
from ocp_envs.plants.manutec_r3.tasks import min_energy_task, min_time_task, obstacle_task

__all__ = [
    "NOMINAL",
    "START",
    "TARGET",
    "ManutecR3Parameters",
    "manutec_r3_model",
    "min_energy_task",
    "min_time_task",
    "obstacle_task",
]
