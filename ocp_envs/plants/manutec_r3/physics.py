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
from ocp_envs.core.simulator import BatchPhysics, Physics, RK4Simulator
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

    def batch(self, n: int, threads: int | None = None) -> MuJoCoBatch:
        """``n`` copies stepped by ``mujoco.rollout`` on ``threads`` threads (see
        :class:`MuJoCoBatch`)."""
        return MuJoCoBatch(self, n, threads)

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


class MuJoCoBatch(BatchPhysics):
    """``n`` copies of :class:`MuJoCoPhysics` advanced by one ``mujoco.rollout`` call per control
    interval, on a persistent pool of ``threads`` threads (default: the machine's cores).

    Each copy has its own ``MjModel`` (the payload mass is a model field, drawn per episode) and
    its full physics state (``mjSTATE_FULLPHYSICS``: time, ``qpos``, ``qvel``, ...) in one array;
    a rollout of :data:`SUBSTEPS` steps from that state with the control held is what
    ``mj_step(model, data, SUBSTEPS)`` does in the single env (contact is disabled and RK4 uses no
    warm start, so nothing outside that state enters the step)."""

    def __init__(self, physics: MuJoCoPhysics, n: int, threads: int | None = None):
        import copy
        import os

        import mujoco
        from mujoco import rollout

        self.n = n
        base = physics.model
        self._models = [copy.copy(base) for _ in range(n)]
        self._payload = physics._payload
        self._threads = max(1, min(threads or os.cpu_count() or 1, n))
        self._datas = [mujoco.MjData(base) for _ in range(self._threads)]
        self._scratch = mujoco.MjData(base)
        self._spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        ns = mujoco.mj_stateSize(base, self._spec)
        self._state = np.zeros((n, ns))
        self._traj = np.zeros((n, SUBSTEPS, ns))
        self._sensors = np.zeros((n, SUBSTEPS, base.nsensordata))
        self._control = np.zeros((n, SUBSTEPS, base.nu))
        self._nq, self._nv = base.nq, base.nv
        self._rollout = rollout.Rollout(nthread=self._threads)

    @property
    def threads(self) -> int:
        return self._threads

    def reset(self, i: int, x: np.ndarray, p: np.ndarray) -> None:
        import mujoco

        m, d = self._models[i], self._scratch
        m.body_mass[self._payload] = p[0]
        mujoco.mj_resetData(m, d)
        d.qpos[:] = x[:3]
        d.qvel[:] = x[3:6]
        mujoco.mj_forward(m, d)
        mujoco.mj_getState(m, d, self._state[i], self._spec)

    def step(self, u: np.ndarray, out: np.ndarray) -> None:
        self._control[:] = u[:, None, :]
        self._rollout.rollout(
            self._models,
            self._datas,
            self._state,
            self._control,
            nstep=SUBSTEPS,
            state=self._traj,
            sensordata=self._sensors,
            skip_checks=True,
        )
        self._state[:] = self._traj[:, -1]
        nq, nv = self._nq, self._nv
        out[:, :nq] = self._state[:, 1 : 1 + nq]
        out[:, nq:] = self._state[:, 1 + nq : 1 + nq + nv]

    def close(self) -> None:
        self._rollout.close()
