"""The one parameter table of the Manutec r3 robot (DFVLR model 2, three main axes).

Every view of the robot is generated from :data:`NOMINAL`: the closed-form CasADi dynamics
(:mod:`.model`), the MuJoCo MJCF (:mod:`.mjcf`) and the Pinocchio model
(:mod:`.pinocchio_model`). Values and units are those of docs/models/manutec_r3.md §Parameters
[S] (Otter & Türk 1988, von Stryk & Schlemmer 1994, PSOPT ``manutec``); nothing here is
identified by us.

Kinematics (docs/models/manutec_r3.md §Kinematics): base frame z up, gravity ``9.81 m/s^2``
along ``-z``. Joint 1 turns about z (``R01 = Rz(q1)``); joint 2 is horizontal at the origin of
arm 1 (``R12 = Rx(q2)``); joint 3 is parallel to joint 2 at ``(0, 0, L2)`` in frame 2
(``R23 = Rx(q3)``); the payload is a point mass at ``(0, 0, L3)`` in frame 3. With
``q2 = q3 = 0`` arms 2 and 3 point straight up.
Rotor ``i`` is an axial inertia ``J_m`` turning at ``r_i dq_i/dt`` relative to its carrier
(rotor 1 on the base, rotor 2 on arm 1, rotor 3 on arm 2).

Rotors in a rigid-body model (MuJoCo, Pinocchio) without extra degrees of freedom
-----------------------------------------------------------------------------------
The DFVLR model gives the rotors the kinetic energy

    T_rot = 1/2 J_m (r1^2 qd1^2 + r2^2 qd2^2 + 2 r3 qd2 qd3 + r3^2 qd3^2)

(``J_m r_i^2`` on the diagonal and the coupling ``delta = J_m r3 = 0.078 kg m^2`` in ``M23``:
rotor 3 rides on arm 2, whose angular velocity has the x component ``qd2`` (axis 1 has none in
frame 2), so its axial speed is ``qd2 + r3 qd3``; the model keeps the cross term and drops the
``1/2 J_m qd2^2``).
A joint armature ``a_i`` adds ``1/2 a_i qd_i^2`` and has no cross term. Arm 3, however, turns
about x of frame 3 at exactly ``qd2 + qd3``: joints 2 and 3 both turn about x (``R12 = Rx(q2)``,
``R23 = Rx(q3)`` keep the x axis), and axis 1, the base z, is ``(0, sin(q2 + q3),
cos(q2 + q3))`` in frame 3, with no x component. So an extra ``delta`` in arm 3's ``Ixx`` (x of
frame 3, the joint axis; a rotational inertia without mass, the same at any point) adds

    1/2 delta (qd2 + qd3)^2 = 1/2 delta (qd2^2 + 2 qd2 qd3 + qd3^2),

independent of ``q`` and ``qd1``. With the armatures ``a2 = J_m r2^2 - delta`` and
``a3 = J_m r3^2 - delta`` the sum is ``T_rot`` exactly. The kinetic energy, hence ``M(q)``, is
that of the closed form for every ``q``; the potential energy does not involve the inertia
tensor; so by Lagrange's equations ``C(q, qd) qd`` and ``G(q)`` agree as well, with no extra
degree of freedom. The signs follow ``r3``: ``r3 = +60`` gives ``a2 = 57.252``,
``a3 = 4.602`` and arm 3's ``Ixx = 5.41 + 0.078 = 5.488 kg m^2`` (principal moments 5.600,
5.509, 0.369: still a physical inertia). :attr:`ManutecR3Parameters.armature` and
:meth:`ManutecR3Parameters.body_inertia` are these numbers, used by :mod:`.mjcf` and
:mod:`.pinocchio_model`; the closed form (:mod:`.model`) is derived from the table's own
``J3``, ``J_m`` and ``r``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ocp_envs.core.validation import check_number

SOURCE = (
    "docs/models/manutec_r3.md §Parameters [S] (DFVLR model 2; Otter & Türk 1988; PSOPT manutec)"
)

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2], along ``-z`` of the base frame."""

ARM1_MASS = 1.0
"""Mass given to arm 1 [kg] ([A]; docs/models/manutec_r3.md §Assumptions and deviations): the
sources give none, and none is needed: its centre of mass is on the fixed vertical axis 1, so it
enters no equation of motion; rigid-body libraries just want a positive mass."""


PAYLOAD_MAX = 15.0
"""Largest payload of the benchmark [kg] (docs/models/manutec_r3.md §Parameters: 0 ... 15 kg)."""


@dataclass(frozen=True)
class ManutecR3Parameters:
    """Body, drive and limit data of the Manutec r3 (SI; docs/models/manutec_r3.md §Parameters).

    Attributes:
        I1: inertia of arm 1 about axis 1, everything rotating with it [kg m^2].
        m2: mass of arm 2 [kg]; ``c2`` its centre of mass in frame 2 [m];
            ``J2 = (Ixx, Iyy, Izz, Ixz)`` its inertia at the centre of mass, frame-2 axes
            [kg m^2].
        L2: distance of joint 3 from joint 2 along z of frame 2 [m].
        m3, c3, J3: the same for arm 3 (with wrist and tool), frame 3.
        L3: payload position on z of frame 3 [m].
        payload: point load ``m_L`` at ``(0, 0, L3)`` of frame 3 [kg], 0 ... 15.
        Jm: axial rotor inertia, each of rotors 1-3 [kg m^2].
        gear: gear ratios ``r`` [1].
        Fc: voltage-to-torque gains, joint torque ``tau_i = Fc_i u_i`` [N m / V].
        u_max: input bound ``|u_i| <= u_max`` [V].
        q_max: joint-angle bounds ``|q_i| <= q_max_i`` [rad].
        qd_max: joint-speed bounds ``|dq_i/dt| <= qd_max_i`` [rad/s].
        gravity: [m/s^2].
    """

    I1: float = 1.16
    m2: float = 56.5
    c2: tuple[float, float, float] = (0.172, 0.0, 0.205)
    J2: tuple[float, float, float, float] = (2.58, 2.73, 0.64, -0.46)
    L2: float = 0.5
    m3: float = 60.3
    c3: tuple[float, float, float] = (0.028, 0.0, 0.202)
    J3: tuple[float, float, float, float] = (5.41, 5.60, 0.39, 0.33)
    L3: float = 0.98
    payload: float = 0.0
    Jm: float = 1.3e-3
    gear: tuple[float, float, float] = (-105.0, 210.0, 60.0)
    Fc: tuple[float, float, float] = (-126.0, 252.0, 72.0)
    u_max: float = 7.5
    q_max: tuple[float, float, float] = (2.97, 2.01, 2.86)
    qd_max: tuple[float, float, float] = (3.0, 1.5, 5.2)
    gravity: float = GRAVITY
    units: dict[str, str] = field(
        default_factory=lambda: {
            "I1": "kg m^2",
            "m2": "kg",
            "c2": "m",
            "J2": "kg m^2",
            "L2": "m",
            "m3": "kg",
            "c3": "m",
            "J3": "kg m^2",
            "L3": "m",
            "payload": "kg",
            "Jm": "kg m^2",
            "gear": "1",
            "Fc": "N m / V",
            "u_max": "V",
            "q_max": "rad",
            "qd_max": "rad/s",
            "gravity": "m/s^2",
        },
        compare=False,
        repr=False,
    )

    def __post_init__(self) -> None:
        check_number("payload", self.payload, 0.0, PAYLOAD_MAX)
        if np.any(self.armature < 0.0):
            raise ValueError(
                f"Jm = {self.Jm!r}, gear = {self.gear!r}: the armatures J_m r_i^2 - J_m r3 "
                f"{self.armature.tolist()} must not be negative"
            )
        principal = np.linalg.eigvalsh(self.body_inertia(3))
        if principal[0] <= 0.0 or 2 * principal.max() > principal.sum():
            raise ValueError(
                f"J3 = {self.J3!r} with J_m r3 = {self.rotor_coupling!r} in Ixx is not a physical "
                f"inertia (principal moments {principal.tolist()})"
            )

    def with_payload(self, payload: float) -> ManutecR3Parameters:
        """A copy with another payload [kg] (``ValueError`` outside 0 ... 15 kg)."""
        return replace(self, payload=check_number("payload", payload, 0.0, PAYLOAD_MAX))

    # ---- derived numbers ------------------------------------------------------------------------
    def inertia_matrix(self, arm: int) -> np.ndarray:
        """3x3 inertia of arm 2 or 3 at its centre of mass, in its own frame [kg m^2] (the
        values ``J2``, ``J3`` of docs/models/manutec_r3.md §Parameters; the rigid-body models use
        :meth:`body_inertia`)."""
        if arm not in (2, 3):
            raise ValueError(f"arm = {arm!r} must be 2 or 3")
        ixx, iyy, izz, ixz = self.J2 if arm == 2 else self.J3
        return np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])

    @property
    def rotor_coupling(self) -> float:
        """``delta = J_m r_3`` [kg m^2], the ``M23`` term of rotor 3 riding on arm 2
        (docs/models/manutec_r3.md §Dynamics). A derived number: the rigid-body models carry it in
        arm 3's ``Ixx`` and take it off the armatures of joints 2 and 3 (module docstring)."""
        return self.Jm * self.gear[2]

    def body_inertia(self, arm: int) -> np.ndarray:
        """3x3 inertia at the centre of mass, own frame [kg m^2], of body 2 or 3 of the
        rigid-body models: arm 2 as :meth:`inertia_matrix`; arm 3 with :attr:`rotor_coupling`
        added to ``Ixx`` (about x, the axis of joints 2 and 3)."""
        J = self.inertia_matrix(arm)
        if arm == 3:
            J[0, 0] += self.rotor_coupling
        return J

    @property
    def armature(self) -> np.ndarray:
        """Joint armatures of the rigid-body models [kg m^2]: ``(J_m r1^2, J_m r2^2 - J_m r3,
        J_m r3^2 - J_m r3)``. With :meth:`body_inertia` they give the rotor kinetic energy of
        the closed form exactly, ``J_m r3`` in ``M23`` included (module docstring)."""
        d = self.rotor_coupling
        return self.Jm * np.asarray(self.gear) ** 2 - np.array([0.0, d, d])

    @property
    def torque_max(self) -> np.ndarray:
        """Largest joint torques ``|Fc_i| u_max`` [N m]."""
        return np.abs(np.asarray(self.Fc)) * self.u_max


NOMINAL = ManutecR3Parameters()
"""The benchmark parameters (payload 0 kg)."""

START = (0.0, -1.5, 0.0)
"""Benchmark start configuration q(0) [rad] (docs/models/manutec_r3.md §Tasks; at rest)."""

TARGET = (1.0, -1.95, 1.0)
"""Benchmark target configuration q(tf) [rad] (docs/models/manutec_r3.md §Tasks; at rest)."""
