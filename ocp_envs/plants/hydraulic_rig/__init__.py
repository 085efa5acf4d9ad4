"""Electro-hydraulic seismic test rig (docs/models/hydraulic_rig.md): model, tasks and envs."""

from ocp_envs.plants.hydraulic_rig.model import ProjectedRK4Simulator, hydraulic_rig_model

__all__ = ["ProjectedRK4Simulator", "hydraulic_rig_model"]
