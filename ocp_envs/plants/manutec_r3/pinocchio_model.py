"""The Manutec r3 as a Pinocchio model, and its dynamics for CasADi.

:func:`build_pinocchio_model` builds a ``pin.Model`` programmatically from the parameter table
(:mod:`.parameters`): three revolute joints (RZ, RX, RX), arm inertias at their centres of mass,
the payload as a point mass on arm 3, the rotors as the joint armatures and arm 3's extra ``Ixx``
of the parameter table (:attr:`~.parameters.ManutecR3Parameters.armature`,
:meth:`~.parameters.ManutecR3Parameters.body_inertia`), exactly the rotor terms of the closed
form, the coupling ``J_m r3`` in ``M23`` included (derivation in :mod:`.parameters`).

Two ways bring this model to the optimisers:

- :class:`PinocchioDynamics`, a ``casadi.Callback`` ``(x, u) -> dx/dt`` that evaluates
  ``pin.aba`` for a batch of points per call, with a Jacobian from Pinocchio's analytical ABA
  derivatives (``computeABADerivatives``) as a second Callback. MX only (the NLP then uses a
  quasi-Newton Hessian).
- :func:`pinocchio_plant_model`, a :class:`~ocp_envs.core.model.PlantModel` whose right-hand
  side is the recursive Newton-Euler algorithm written in CasADi SX over the numbers *of the
  Pinocchio model* (its joint placements, inertias and armature; ``pinocchio.casadi`` is not in
  the installed ``pin`` wheel). It equals ``pin.aba`` to rounding (tests) and runs in the SX
  transcriptions with exact Hessians.

The Pinocchio model, the MuJoCo MJCF (:mod:`.mjcf`) and the closed form have the same ``M(q)``,
``C(q, qd) qd`` and ``G(q)`` to rounding (tests: 1e-12 relative; docs/models/manutec_r3.md
§Rotors in MuJoCo and Pinocchio).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
import pinocchio as pin

from ocp_envs.core.model import Parameter, PlantModel
from ocp_envs.plants.manutec_r3.model import second_order_rhs, state_variables
from ocp_envs.plants.manutec_r3.parameters import (
    ARM1_MASS,
    NOMINAL,
    PAYLOAD_MAX,
    SOURCE,
    ManutecR3Parameters,
)


def arm1_inertia(prm: ManutecR3Parameters = NOMINAL) -> np.ndarray:
    """Inertia of arm 1 at its centre of mass [kg m^2]: ``I1`` about z (the only entry that
    matters); the transverse entries, equal to ``I1``, are dynamically irrelevant."""
    return np.diag([prm.I1, prm.I1, prm.I1])


def build_pinocchio_model(prm: ManutecR3Parameters = NOMINAL) -> pin.Model:
    """The robot as a ``pin.Model`` (gravity ``-9.81 z``, the armatures and body inertias of the
    parameter table, payload ``prm.payload`` on arm 3)."""
    model = pin.Model()
    model.name = "manutec_r3"
    model.gravity.linear = np.array([0.0, 0.0, -prm.gravity])
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "q1")
    model.appendBodyToJoint(
        j1, pin.Inertia(ARM1_MASS, np.zeros(3), arm1_inertia(prm)), pin.SE3.Identity()
    )
    j2 = model.addJoint(j1, pin.JointModelRX(), pin.SE3.Identity(), "q2")
    model.appendBodyToJoint(
        j2,
        pin.Inertia(prm.m2, np.asarray(prm.c2, dtype=float), prm.body_inertia(2)),
        pin.SE3.Identity(),
    )
    j3 = model.addJoint(
        j2, pin.JointModelRX(), pin.SE3(np.eye(3), np.array([0.0, 0.0, prm.L2])), "q3"
    )
    arm3 = pin.Inertia(prm.m3, np.asarray(prm.c3, dtype=float), prm.body_inertia(3))
    if prm.payload > 0:
        arm3 = arm3 + pin.Inertia(prm.payload, np.array([0.0, 0.0, prm.L3]), np.zeros((3, 3)))
    model.appendBodyToJoint(j3, arm3, pin.SE3.Identity())
    for name, frame_parent, pos in (("elbow", j3, (0.0, 0.0, 0.0)), ("tip", j3, (0, 0, prm.L3))):
        model.addFrame(
            pin.Frame(
                name,
                frame_parent,
                pin.SE3(np.eye(3), np.asarray(pos, dtype=float)),
                pin.FrameType.OP_FRAME,
            )
        )
    model.armature = prm.armature.copy()
    model.lowerPositionLimit = -np.asarray(prm.q_max)
    model.upperPositionLimit = np.asarray(prm.q_max)
    model.velocityLimit = np.asarray(prm.qd_max)
    model.effortLimit = prm.torque_max
    return model


# ---- numeric helpers -----------------------------------------------------------------------------
def mass_and_bias(
    model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``M(q)`` by ``crba`` (symmetrised) and ``b(q, v) = C v + G`` by ``rnea`` at zero
    acceleration."""
    M = pin.crba(model, data, q).copy()
    M = np.triu(M) + np.triu(M, 1).T
    b = pin.rnea(model, data, q, v, np.zeros(model.nv)).copy()
    return M, b


# ---- CasADi Callback with analytical ABA derivatives ---------------------------------------------
class _ABAJacobian(ca.Callback):
    """``(x, u, out) -> [d out/dx, d out/du]`` for a batch of ``n`` points (block-diagonal)."""

    def __init__(self, parent: PinocchioDynamics, opts: dict | None = None):
        ca.Callback.__init__(self)
        self.parent = parent
        # the last (inputs, Jacobian blocks): CasADi asks once per block of AD directions
        self._cache: tuple[bytes, list[ca.DM]] | None = None
        self.construct(f"{parent.name()}_jac", opts or {})

    def get_n_in(self) -> int:
        return 3

    def get_n_out(self) -> int:
        return 2

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        n = self.parent.n
        return ca.Sparsity.dense(*((6, n), (3, n), (6, n))[i])

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return self.parent.jac_sparsity[i]

    def eval(self, args: list[Any]) -> list[Any]:
        par = self.parent
        X, U = np.array(args[0]), np.array(args[1])
        key = X.tobytes() + U.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return list(self._cache[1])
        n = par.n
        bx = np.zeros((n, 6, 6))  # d xdot / d x per point
        bu = np.zeros((n, 6, 3))  # d xdot / d u per point
        bx[:, 0:3, 3:6] = np.eye(3)
        for k in range(n):
            pin.computeABADerivatives(par.model, par.data, X[:3, k], X[3:, k], par.fc * U[:, k])
            bx[k, 3:, 0:3] = par.data.ddq_dq
            bx[k, 3:, 3:] = par.data.ddq_dv
            minv = np.triu(par.data.Minv) + np.triu(par.data.Minv, 1).T
            bu[k, 3:, :] = minv * par.fc[None, :]
        # nonzeros of the block-diagonal sparsity, column-major: each block transposed
        out = [
            ca.DM(par.jac_sparsity[0], bx.transpose(0, 2, 1).ravel()),
            ca.DM(par.jac_sparsity[1], bu.transpose(0, 2, 1).ravel()),
        ]
        self._cache = (key, out)
        return list(out)


class PinocchioDynamics(ca.Callback):
    """``(X, U) -> dX/dt`` of the Pinocchio model for ``n`` points at once (``X`` 6 x n states
    ``(q, qd)``, ``U`` 3 x n voltages), by ``pin.aba``; Jacobian by ``computeABADerivatives``.

    One call of the Callback is one Python call however many points it evaluates, so an NLP can
    pass all its collocation points in one go.
    """

    def __init__(self, prm: ManutecR3Parameters = NOMINAL, n: int = 1, name: str = "pin_fd"):
        ca.Callback.__init__(self)
        self.prm = prm
        self.n = int(n)
        self.model = build_pinocchio_model(prm)
        self.data = self.model.createData()
        self.fc = np.asarray(prm.Fc, dtype=float)
        blk_x = ca.Sparsity.dense(6, 6)
        blk_u = ca.Sparsity.dense(6, 3)
        self.jac_sparsity = (
            ca.diagcat(*[blk_x] * self.n),
            ca.diagcat(*[blk_u] * self.n),
        )
        self._jac: _ABAJacobian | None = None  # one, made at the first Jacobian asked
        self.construct(name, {})

    def get_n_in(self) -> int:
        return 2

    def get_n_out(self) -> int:
        return 1

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(6, self.n) if i == 0 else ca.Sparsity.dense(3, self.n)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(6, self.n)

    def eval(self, args: list[Any]) -> list[Any]:
        X, U = np.array(args[0]), np.array(args[1])
        out = np.empty((6, self.n))
        for k in range(self.n):
            out[:3, k] = X[3:, k]
            out[3:, k] = pin.aba(self.model, self.data, X[:3, k], X[3:, k], self.fc * U[:, k])
        return [ca.DM(out)]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name: str, inames: list[str], onames: list[str], opts: dict):
        if self._jac is None:
            self._jac = _ABAJacobian(self)
        X, U = ca.MX.sym("X", 6, self.n), ca.MX.sym("U", 3, self.n)
        Y = ca.MX.sym("Y", 6, self.n)
        jx, ju = self._jac(X, U, Y)
        return ca.Function(name, [X, U, Y], [jx, ju], inames, onames, opts)


# ---- RNEA in CasADi SX over the Pinocchio model's numbers ----------------------------------------
def _rot(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    c, s = ca.cos(angle), ca.sin(angle)
    x, y, z = (float(a) for a in axis)
    K = ca.SX(np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]))
    return ca.SX.eye(3) + s * K + (1 - c) * (K @ K)


def _joint_axis(jm: Any) -> np.ndarray:
    sc = jm.shortname()
    table = {"JointModelRX": (1.0, 0, 0), "JointModelRY": (0, 1.0, 0), "JointModelRZ": (0, 0, 1.0)}
    if sc not in table:
        raise ValueError(f"joint type {sc!r} is not supported (revolute RX/RY/RZ only)")
    return np.array(table[sc])


def rnea_sx(model: pin.Model, q: ca.SX, v: ca.SX, a: ca.SX, gravity: bool = True) -> ca.SX:
    """Joint torques ``M(q) a + C(q, v) v + G(q)`` [N m] (armature included) by the recursive
    Newton-Euler algorithm in CasADi, from ``model``'s placements, inertias and armature."""
    nj = model.njoints
    R: list[Any] = [None] * nj
    w: list[Any] = [ca.SX.zeros(3)] * nj
    vl: list[Any] = [ca.SX.zeros(3)] * nj
    al_ang: list[Any] = [ca.SX.zeros(3)] * nj
    g0 = -np.asarray(model.gravity.linear) if gravity else np.zeros(3)
    al_lin: list[Any] = [ca.SX(g0)] * nj
    axes, f_lin, f_ang = [None] * nj, [None] * nj, [None] * nj
    for i in range(1, nj):
        par = model.parents[i]
        pl = model.jointPlacements[i]
        ax = _joint_axis(model.joints[i])
        axes[i] = ax
        qi, vi, ai = q[model.joints[i].idx_q], v[model.joints[i].idx_v], a[model.joints[i].idx_v]
        Ri = ca.SX(pl.rotation) @ _rot(ax, qi)  # child axes in parent coordinates
        p = ca.SX(pl.translation)
        RT = Ri.T
        R[i] = Ri
        S = ca.SX(ax)
        w[i] = RT @ w[par] + S * vi
        vl[i] = RT @ (vl[par] + ca.cross(w[par], p))
        # spatial acceleration
        aw_p = RT @ al_ang[par]
        al_p = RT @ (al_lin[par] + ca.cross(al_ang[par], p))
        al_ang[i] = aw_p + S * ai + ca.cross(w[i], S * vi)
        al_lin[i] = al_p + ca.cross(vl[i], S * vi)
        inert = model.inertias[i]
        m, c, Ic = inert.mass, ca.SX(inert.lever), ca.SX(inert.inertia)
        hl = m * (vl[i] + ca.cross(w[i], c))
        ha = Ic @ w[i] + ca.cross(c, hl)
        al_c = al_lin[i] + ca.cross(al_ang[i], c)
        f_lin[i] = m * al_c + ca.cross(w[i], hl)
        f_ang[i] = Ic @ al_ang[i] + m * ca.cross(c, al_c) + ca.cross(w[i], ha) + ca.cross(vl[i], hl)
    tau = [None] * model.nv
    for i in range(nj - 1, 0, -1):
        iv = model.joints[i].idx_v
        tau[iv] = ca.dot(ca.SX(axes[i]), f_ang[i]) + float(model.armature[iv]) * a[iv]
        par = model.parents[i]
        if par > 0:
            p = ca.SX(model.jointPlacements[i].translation)
            fl = R[i] @ f_lin[i]
            f_lin[par] = f_lin[par] + fl
            f_ang[par] = f_ang[par] + R[i] @ f_ang[i] + ca.cross(p, fl)
    return ca.vertcat(*tau)


def pinocchio_acceleration_function(prm: ManutecR3Parameters = NOMINAL) -> ca.Function:
    """``qdd(q, qd, u)`` [rad/s^2] of the Pinocchio model (SX RNEA, ``M`` column by column)."""
    model = build_pinocchio_model(prm)
    q, qd, u = ca.SX.sym("q", 3), ca.SX.sym("qd", 3), ca.SX.sym("u", 3)
    zero = ca.SX.zeros(3)
    b = rnea_sx(model, q, qd, zero)
    cols = [rnea_sx(model, q, zero, ca.SX(np.eye(3)[:, j]), gravity=False) for j in range(3)]
    M = ca.horzcat(*cols)
    M = 0.5 * (M + M.T)
    qdd = ca.solve(M, ca.DM(prm.Fc) * u - b)
    return ca.Function("pin_qdd", [q, qd, u], [qdd], ["q", "qd", "u"], ["qdd"])


def pinocchio_plant_model(prm: ManutecR3Parameters = NOMINAL) -> PlantModel:
    """The Pinocchio model as a PlantModel (same variables as the closed form). The payload is
    built into the model (``prm.payload``); the parameter ``m_L`` only records it and must keep
    that value."""
    qdd_fun = pinocchio_acceleration_function(prm)
    rhs = second_order_rhs(lambda q, qd, u, p: qdd_fun(q, qd, u))

    from ocp_envs.plants.manutec_r3.model import manutec_r3_model

    base = manutec_r3_model(prm)
    return PlantModel(
        name="manutec_r3_pinocchio",
        description="Manutec r3 from the Pinocchio model (rigid bodies, rotors as armature)",
        states=state_variables(prm),
        controls=base.controls,
        parameters=(
            Parameter(
                "m_L",
                prm.payload,
                "kg",
                "payload built into the Pinocchio model (fixed)",
                SOURCE,
                lower=prm.payload,
                upper=min(prm.payload, PAYLOAD_MAX),
            ),
        ),
        rhs=rhs,
    )
