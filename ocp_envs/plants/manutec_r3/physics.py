"""MuJoCo as the physics backend of the robot envs (:class:`~ocp_envs.core.simulator.Physics`).

The MJCF is generated from the one parameter table (:mod:`.mjcf`), so MuJoCo's mass matrix and
bias forces equal the closed form's to rounding (``tests/test_manutec_r3.py``); MuJoCo's RK4
with :data:`SUBSTEPS` steps of :data:`~.mjcf.TIMESTEP` per control interval is then the same
discrete map as the CasADi :class:`~ocp_envs.core.simulator.RK4Simulator` with as many substeps
on the closed form, which the optimisers use (:func:`optimiser_simulator`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ocp_envs.core.model import PlantModel
from ocp_envs.core.simulator import Physics, RK4Simulator
from ocp_envs.plants.manutec_r3.mjcf import TIMESTEP, manutec_r3_mjcf
from ocp_envs.plants.manutec_r3.parameters import ManutecR3Parameters

CONTROL_INTERVAL = 0.005
"""The envs' control interval [s]: 200 Hz, the rate of an industrial robot's path interpolator,
and 100 decisions over the 0.5 s benchmark motion."""

SUBSTEPS = round(CONTROL_INTERVAL / TIMESTEP)
"""MuJoCo RK4 steps (of :data:`~.mjcf.TIMESTEP`) per control interval."""


def optimiser_simulator(model: PlantModel) -> RK4Simulator:
    """The CasADi map equal to :class:`MuJoCoPhysics` on the env's grid: RK4, the same substeps
    on the closed form."""
    return RK4Simulator(model, CONTROL_INTERVAL, SUBSTEPS)


class MuJoCoPhysics(Physics):
    """The robot in MuJoCo: state ``(q, qd)``, parameters ``(m_L, ...)`` (the payload's mass is
    set on the payload body at every reset), the voltages as motor controls.

    ``copy.deepcopy`` and ``pickle`` copy the model and the data (MuJoCo pickles both); the copy
    continues bit-identically."""

    def __init__(self, prm: ManutecR3Parameters, obstacle: Any = None):
        import mujoco

        self.dt = CONTROL_INTERVAL
        # the MJCF's payload body carries at least 1 kg so that MuJoCo keeps it as a body; its
        # mass is set to the episode's payload at reset (0 kg included)
        xml = manutec_r3_mjcf(prm.with_payload(max(prm.payload, 1.0)), obstacle=obstacle)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self._payload = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "payload")
        self._step = mujoco.mj_step

    def reset(self, x: np.ndarray, p: np.ndarray) -> None:
        import mujoco

        self.model.body_mass[self._payload] = p[0]
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[:] = x[:3]
        d.qvel[:] = x[3:6]
        mujoco.mj_forward(self.model, d)

    def step(self, u: np.ndarray, out: np.ndarray) -> None:
        d = self.data
        d.ctrl[:] = u
        self._step(self.model, d, SUBSTEPS)
        out[:3] = d.qpos
        out[3:] = d.qvel

    # ---- copying -----------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        del state["_step"]  # a function of the mujoco module
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        import mujoco

        self.__dict__.update(state)
        # a copied MjData holds a model copy of its own: bind a copy of it to this model
        data = mujoco.MjData(self.model)
        mujoco.mj_copyData(data, self.model, self.data)
        self.data = data
        self._step = mujoco.mj_step
