"""The one parameter table of the Manutec r3 robot (MODELS.md §2, DFVLR model 2, three main axes).

Every view of the robot is generated from :data:`PARAMETERS`: the closed-form CasADi dynamics
(:mod:`.model`), the MuJoCo MJCF (:mod:`.mjcf`) and the Pinocchio model
(:mod:`.pinocchio_model`). Values and units are those of MODELS.md §2 [S] (Otter & Türk 1988,
von Stryk & Schlemmer 1994, PSOPT ``manutec``); nothing here is identified by us.

Kinematics (MODELS.md §2): base frame z up, gravity ``9.81 m/s^2`` along ``-z``. Joint 1 turns
about z (``R01 = Rz(q1)``); joint 2 is horizontal at the origin of arm 1 (``R12 = Rx(q2)``);
joint 3 is parallel to joint 2 at ``(0, 0, L2)`` in frame 2 (``R23 = Rx(q3)``); the payload is
a point mass at ``(0, 0, L3)`` in frame 3. With ``q2 = q3 = 0`` arms 2 and 3 point straight up.
Rotor ``i`` is an axial inertia ``J_m`` turning at ``r_i dq_i/dt`` relative to its carrier
(rotor 1 on the base, rotor 2 on arm 1, rotor 3 on arm 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ocp_envs.core.validation import check_number

SOURCE = "MODELS.md §2 [S] (DFVLR model 2; Otter & Türk 1988; PSOPT manutec)"

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2], along ``-z`` of the base frame."""

ARM1_MASS = 1.0
"""Mass given to arm 1 [kg] ([A]): MODELS.md has none, and none is needed: its centre of mass is
on the fixed vertical axis 1, so it enters no equation of motion; rigid-body libraries just want
a positive mass."""


PAYLOAD_MAX = 15.0
"""Largest payload of the benchmark [kg] (MODELS.md §2: range 0 ... 15 kg)."""


@dataclass(frozen=True)
class ManutecR3Parameters:
    """Body, drive and limit data of the Manutec r3 (SI units; MODELS.md §2).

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

    def with_payload(self, payload: float) -> ManutecR3Parameters:
        """A copy with another payload [kg] (``ValueError`` outside 0 ... 15 kg)."""
        return replace(self, payload=check_number("payload", payload, 0.0, PAYLOAD_MAX))

    # ---- derived numbers ------------------------------------------------------------------------
    def inertia_matrix(self, arm: int) -> np.ndarray:
        """3x3 inertia of arm 2 or 3 at its centre of mass, in its own frame [kg m^2]."""
        if arm not in (2, 3):
            raise ValueError(f"arm = {arm!r} must be 2 or 3")
        ixx, iyy, izz, ixz = self.J2 if arm == 2 else self.J3
        return np.array([[ixx, 0.0, ixz], [0.0, iyy, 0.0], [ixz, 0.0, izz]])

    @property
    def armature(self) -> np.ndarray:
        """Diagonal rotor inertia reflected to the joints, ``J_m r_i^2`` [kg m^2]."""
        return self.Jm * np.asarray(self.gear) ** 2

    @property
    def rotor_coupling(self) -> float:
        """``J_m r_3`` [kg m^2]: the M23 term of rotor 3 riding on arm 2 (MODELS.md §2), which a
        diagonal armature does not represent."""
        return self.Jm * self.gear[2]

    @property
    def torque_max(self) -> np.ndarray:
        """Largest joint torques ``|Fc_i| u_max`` [N m]."""
        return np.abs(np.asarray(self.Fc)) * self.u_max


NOMINAL = ManutecR3Parameters()
"""The benchmark parameters (payload 0 kg)."""

START = (0.0, -1.5, 0.0)
"""Benchmark start configuration q(0) [rad] (MODELS.md §2; at rest)."""

TARGET = (1.0, -1.95, 1.0)
"""Benchmark target configuration q(tf) [rad] (MODELS.md §2; at rest)."""
