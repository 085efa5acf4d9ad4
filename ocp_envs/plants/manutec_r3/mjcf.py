"""MJCF of the Manutec r3 for MuJoCo, generated from the parameter table (:mod:`.parameters`).

Bodies ``arm1`` (joint ``q1`` about z), ``arm2`` (``q2`` about x), ``arm3`` (``q3`` about x, at
``(0, 0, L2)`` of arm 2) with the masses, centres of mass and full inertias of
docs/models/manutec_r3.md §Parameters (``fullinertia``; MuJoCo diagonalises them), the payload as a
welded point-mass body at
``(0, 0, L3)`` of arm 3, the rotors as the joint armatures and the extra ``Ixx`` of arm 3 of the
parameter table (:attr:`~.parameters.ManutecR3Parameters.armature`,
:meth:`~.parameters.ManutecR3Parameters.body_inertia`; ``fullinertia`` is ``Ixx Iyy Izz Ixy Ixz
Iyz`` of the body frame, x the joint axis), which reproduce the closed form's rotor terms, the
coupling ``J_m r3`` in ``M23`` included, exactly (derivation in :mod:`.parameters`), motor
actuators with ``gear = Fc_i`` [N m / V] and ``ctrlrange = +-7.5 V``. Geoms are visual only
(``contype = conaffinity = 0``, inertia not from geoms): contact plays no part; the obstacle is
a constraint the envs report, not a contact.

Joint ranges: the hard stops sit :data:`STOP_MARGIN` beyond the angle bounds
(docs/models/manutec_r3.md §Parameters), so a motion that breaks a bound is reported as a constraint
violation before a stop acts.
Integrator RK4 with :data:`TIMESTEP`, contacts disabled (no damping, friction or elasticity:
DFVLR model 2).
"""

from __future__ import annotations

import numpy as np

from ocp_envs.plants.manutec_r3.parameters import ARM1_MASS, NOMINAL, ManutecR3Parameters
from ocp_envs.plants.manutec_r3.tasks import Box

TIMESTEP = 0.0025
"""MuJoCo integration step [s] (RK4); 2 substeps make the envs' 5 ms control interval."""

STOP_MARGIN = 0.05
"""Hard stops beyond the joint-angle bounds [rad]."""


def _v(a) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(a))


def _fullinertia(J: np.ndarray) -> str:
    """MJCF ``fullinertia``: ``Ixx Iyy Izz Ixy Ixz Iyz`` of a symmetric 3x3 matrix."""
    return _v([J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]])


def manutec_r3_mjcf(
    prm: ManutecR3Parameters = NOMINAL,
    obstacle: Box | None = None,
    target: tuple[float, float, float] | None = None,
    timestep: float = TIMESTEP,
) -> str:
    """The MJCF string of the robot (``obstacle``: a visual box; ``target``: a marker site)."""
    j2, j3 = (_fullinertia(prm.body_inertia(k)) for k in (2, 3))
    arm = [float(a) for a in prm.armature]
    stop = [float(q) + STOP_MARGIN for q in prm.q_max]
    payload = (
        f'<body name="payload" pos="0 0 {prm.L3!r}">'
        f'<inertial pos="0 0 0" mass="{prm.payload!r}" diaginertia="0 0 0"/>'
        f'<geom type="sphere" size="0.05" rgba="0.9 0.3 0.1 1"/></body>'
        if prm.payload > 0
        else f'<site name="tip" pos="0 0 {prm.L3!r}" size="0.04" rgba="0.9 0.3 0.1 1"/>'
    )
    obstacle_xml = (
        f'<geom name="obstacle" type="box" pos="{_v(obstacle.center)}" size="{_v(obstacle.half)}"'
        ' rgba="0.8 0.1 0.1 0.6"/>'
        if obstacle is not None
        else ""
    )
    target_xml = (
        f'<site name="target" pos="{_v(target)}" size="0.05" rgba="0.1 0.8 0.1 0.8"/>'
        if target is not None
        else ""
    )
    I1 = prm.I1
    return f"""<mujoco model="manutec_r3">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{timestep!r}" integrator="RK4" gravity="0 0 {-prm.gravity!r}">
    <flag contact="disable"/>
  </option>
  <visual><global offwidth="640" offheight="480"/></visual>
  <default><geom contype="0" conaffinity="0"/></default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".2 .3 .4" rgb2=".1 .15 .2"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="4 4" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 -1 3" dir="0 0.3 -1" diffuse="0.8 0.8 0.8"/>
    <camera name="side" pos="2.6 -2.2 1.6" xyaxes="0.65 0.76 0 -0.3 0.26 0.92"/>
    <geom name="floor" type="plane" pos="0 0 -0.9" size="3 3 0.1" material="grid"/>
    <geom name="pedestal" type="cylinder" pos="0 0 -0.45" size="0.15 0.45" rgba=".4 .4 .4 1"/>
    {obstacle_xml}
    {target_xml}
    <body name="arm1">
      <joint name="q1" type="hinge" axis="0 0 1" range="{-stop[0]!r} {stop[0]!r}"
             armature="{arm[0]!r}"/>
      <inertial pos="0 0 0" mass="{ARM1_MASS!r}" diaginertia="{I1!r} {I1!r} {I1!r}"/>
      <geom type="cylinder" size="0.12 0.08" rgba=".9 .6 .1 1"/>
      <body name="arm2">
        <joint name="q2" type="hinge" axis="1 0 0" range="{-stop[1]!r} {stop[1]!r}"
               armature="{arm[1]!r}"/>
        <inertial pos="{_v(prm.c2)}" mass="{prm.m2!r}"
                  fullinertia="{j2}"/>
        <geom type="capsule" fromto="0 0 0 0 0 {prm.L2!r}" size="0.07" rgba=".9 .6 .1 1"/>
        <body name="arm3" pos="0 0 {prm.L2!r}">
          <joint name="q3" type="hinge" axis="1 0 0" range="{-stop[2]!r} {stop[2]!r}"
                 armature="{arm[2]!r}"/>
          <inertial pos="{_v(prm.c3)}" mass="{prm.m3!r}"
                    fullinertia="{j3}"/>
          <geom type="capsule" fromto="0 0 0 0 0 {prm.L3!r}" size="0.05" rgba=".85 .85 .85 1"/>
          {payload}
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="drive1" joint="q1" gear="{prm.Fc[0]!r}" ctrlrange="{-prm.u_max!r} {prm.u_max!r}"/>
    <motor name="drive2" joint="q2" gear="{prm.Fc[1]!r}" ctrlrange="{-prm.u_max!r} {prm.u_max!r}"/>
    <motor name="drive3" joint="q3" gear="{prm.Fc[2]!r}" ctrlrange="{-prm.u_max!r} {prm.u_max!r}"/>
  </actuator>
</mujoco>
"""


def manutec_r3_mujoco(prm: ManutecR3Parameters = NOMINAL, **kwargs):
    """``(mujoco.MjModel, mujoco.MjData)`` of :func:`manutec_r3_mjcf`."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(manutec_r3_mjcf(prm, **kwargs))
    return model, mujoco.MjData(model)


def mujoco_mass_and_bias(
    model, data, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``M(q)`` by ``mj_fullM`` and ``qfrc_bias = C v + G`` at ``(q, v)`` [SI]."""
    import mujoco

    data.qpos[:] = q
    data.qvel[:] = v
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    return M, data.qfrc_bias.copy()
