"""Electro-hydraulic actuator of a seismic-isolator test rig (docs/models/hydraulic_rig.md §Model).

The fifth-order model of the seed, eqs. (1)-(8), state ``(y, yd, P, v, vd)``::

    m y''              = F_fric(y', F) - sigma y' + Ap P  (- F_specimen)
    (V0 / (2 beta)) P' = -Ap y' + Q,          Q = DZ(v) ssqrt(Ps - sgn(v) P)
    v''                = -2 xi wn v' - wn^2 v + wn^2 vc
    DZ(v) = qp (v - vp) if v > vp;  0 if vn <= v <= vp;  qn (v - vn) if v < vn
    vc    = kp u + v0 if u >= 0;  kn u + v0 if u < 0

with ``y`` the table position [m], ``P = PA - PB`` the load pressure (a state in MPa for the
numerics; every parameter is in SI units, docs/models/hydraulic_rig.md §Parameters), ``v`` the
normalised spool position (1 = fully open) and ``u`` the valve input voltage [V].

Exact plant (what the envs simulate):

- Coulomb friction ``(mu N + Fc) sgn(y')`` with its set-valued meaning at rest: a Karnopp
  stick-slip law. Outside the window ``|y'| > v_stick`` (1 mm/s) the friction is
  ``-Fc sgn(y')``; inside it the friction balances the other forces ``F`` (and brakes the residual
  speed with time constant ``tau_stick`` = 0.5 ms) as long as that needs at most ``Fc``:
  ``F_fric = -sat(F + m y' / tau_stick, Fc)``. The table therefore sticks while
  ``|Ap P - F_specimen| <= Fc`` instead of chattering, as a naive sign law does with any fixed
  step, and a naive smoothing ``tanh(y' / eps)`` would be stiff for small ``eps``.
- The square-root flow law in its signed form ``ssqrt(a) = sgn(a) sqrt(|a|)`` (flow reverses if
  the load pressure exceeds the supply), the dead zone and the two-slope valve gain exactly as
  written above.
- The load pressure is kept inside ``[-Ps, Ps]`` (relief and anti-cavitation valves): the
  simulator projects it onto that interval after every integrator substep
  (:class:`ProjectedRK4Simulator`).

Smoothed model (``smooth=True``; for optimisation and EKF Jacobians), documented widths:

- friction ``-Fc tanh(y' / V_EPS)``, ``V_EPS`` = 5 mm/s (slope ``Fc / V_EPS / m`` = 200 1/s: not
  stiff at 1 ms);
- dead zone ``qp W_DZ softplus((v - vp) / W_DZ) - qn W_DZ softplus((vn - v) / W_DZ)``,
  ``W_DZ`` = 0.005 (0.5 % of the spool stroke, 1/6 of the dead-zone half-width);
- ``sgn(v)`` in the flow law as ``tanh(v / W_DZ)`` (it only matters where ``DZ != 0``);
- ``ssqrt(a)`` as ``a (a^2 + A_EPS^2)^(-1/4)``, ``A_EPS`` = 0.2 MPa (1 % of ``Ps``);
- ``vc`` needs no smoothing with the default ``kp = kn``; otherwise ``sgn(u)`` as
  ``tanh(u / 0.01 V)``.

Specimen (``specimen=True``, seed 002 figs. 5-6: an elastomeric seismic isolator between the
table and the reaction structure): a Bouc-Wen hysteretic element [A], acting on the table as

    F_specimen = alpha k_b y + (1 - alpha) k_b D_y z,
    z' = (A_bw y' - beta_bw |y'| |z|^(n-1) z - gamma_bw y' |z|^n) / D_y,   n = 1,

with an extra state ``z`` (dimensionless, ``|z| <= (A_bw / (beta_bw + gamma_bw))^(1/n)`` = 1).
Parameters [A], chosen for a low-damping elastomeric bearing of the rig's size (after the
Bouc-Wen modelling of the seed's reference [24], Chang, Strano and Terzo 2016): initial
stiffness ``k_b`` = 1 kN/mm, post-yield stiffness ratio ``alpha`` = 0.3, yield displacement
``D_y`` = 5 mm, ``A_bw`` = 1, ``beta_bw = gamma_bw`` = 0.5. At the 50 mm test amplitude the
specimen force is about 19 kN, 7 % of the actuator's stall force ``Ap Ps`` = 262 kN.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ocp_envs.core.model import Parameter, PlantModel, Symbols, Variable
from ocp_envs.core.simulator import RK4Simulator

SOURCE = "docs/models/hydraulic_rig.md §Parameters [A] (seed 002 eqs. (1)-(8))"
SOURCE_BW = "[A] Bouc-Wen elastomeric isolator (seed 002 figs. 5-6, its ref. [24])"

MPA = 1e6  # Pa per MPa: the pressure state is in MPa
V_STICK = 1e-3  # m/s, Karnopp stick window of the exact friction law
TAU_STICK = 5e-4  # s, braking time constant of the residual speed while sticking
V_EPS = 5e-3  # m/s, tanh width of the smoothed Coulomb friction
W_DZ = 5e-3  # 1, softplus width of the smoothed dead zone (normalised spool)
A_EPS = 0.2 * MPA  # Pa, width of the smoothed signed square root
U_EPS = 1e-2  # V, tanh width of sgn(u) in the smoothed valve driver

STROKE = 0.2  # m, +- stroke
U_MAX = 10.0  # V, +- valve input


def _rig_parameters() -> tuple[Parameter, ...]:
    pos = {"lower": 0.0, "lower_strict": True}
    return (
        Parameter("m", 1500.0, "kg", "table + moving parts", SOURCE, **pos),
        Parameter("Ap", 0.0125, "m^2", "piston area", SOURCE, **pos),
        Parameter("Ps", 21e6, "Pa", "supply pressure (tank 0)", SOURCE, **pos),
        Parameter("beta", 1.5e9, "Pa", "effective bulk modulus", SOURCE, **pos),
        Parameter("V0", 3.0e-3, "m^3", "oil volume of each chamber, centred", SOURCE, **pos),
        Parameter("qp", 6.19e-6, "m^3/(s sqrt(Pa))", "flow gain, v > vp", SOURCE, **pos),
        Parameter("qn", 6.19e-6, "m^3/(s sqrt(Pa))", "flow gain, v < vn", SOURCE, **pos),
        Parameter("vp", 0.03, "1", "dead-zone upper limit", SOURCE, lower=0.0, upper=0.5),
        Parameter("vn", -0.03, "1", "dead-zone lower limit", SOURCE, lower=-0.5, upper=0.0),
        Parameter("wn", 2 * np.pi * 40.0, "rad/s", "valve natural frequency", SOURCE, **pos),
        Parameter("xi", 0.7, "1", "valve damping ratio", SOURCE, **pos),
        Parameter("kp", 0.1, "1/V", "valve driver gain, u >= 0", SOURCE, **pos),
        Parameter("kn", 0.1, "1/V", "valve driver gain, u < 0", SOURCE, **pos),
        Parameter("v0", 0.0, "1", "valve driver bias", SOURCE, lower=-0.5, upper=0.5),
        Parameter("Fc", 1500.0, "N", "Coulomb friction mu N + Fc", SOURCE, lower=0.0),
        Parameter("sigma", 2.0e4, "N s/m", "viscous friction", SOURCE, lower=0.0),
        Parameter(
            "F_ext",
            0.0,
            "N",
            "other external force on the table (0 in the plant; the controllers' EKF estimates "
            "the unknown specimen reaction as this force)",
            "[A] disturbance model of the controllers",
            lower=-1e6,
            upper=1e6,
        ),
    )


def _bw_parameters() -> tuple[Parameter, ...]:
    pos = {"lower": 0.0, "lower_strict": True}
    return (
        Parameter("k_b", 1.0e6, "N/m", "specimen initial stiffness", SOURCE_BW, lower=0.0),
        Parameter("alpha_b", 0.3, "1", "post-yield stiffness ratio", SOURCE_BW, 0.0, 1.0),
        Parameter("D_y", 5e-3, "m", "specimen yield displacement", SOURCE_BW, **pos),
        Parameter("A_bw", 1.0, "1", "Bouc-Wen A", SOURCE_BW, **pos),
        Parameter("beta_bw", 0.5, "1", "Bouc-Wen beta", SOURCE_BW, lower=0.0),
        Parameter("gamma_bw", 0.5, "1", "Bouc-Wen gamma", SOURCE_BW),
    )


def _sat(a: ca.SX, lim: ca.SX) -> ca.SX:
    return ca.fmin(ca.fmax(a, -lim), lim)


def _softplus(a: ca.SX) -> ca.SX:
    # log(1 + e^a), overflow-safe
    return ca.fmax(a, 0) + ca.log1p(ca.exp(-ca.fabs(a)))


def specimen_force(x: Symbols, p: Symbols) -> ca.SX:
    """Bouc-Wen specimen force on the table [N] (opposing its displacement)."""
    return p.alpha_b * p.k_b * x.y + (1 - p.alpha_b) * p.k_b * p.D_y * x.z


def flow_and_friction(
    x: Symbols, u: Symbols, p: Symbols, smooth: bool, f_other: ca.SX
) -> tuple[ca.SX, ca.SX]:
    """Load flow ``Q`` [m^3/s] and Coulomb friction force [N] (exact or smoothed)."""
    P = MPA * x.P  # Pa
    if smooth:
        dz = p.qp * W_DZ * _softplus((x.v - p.vp) / W_DZ) - p.qn * W_DZ * _softplus(
            (p.vn - x.v) / W_DZ
        )
        a = p.Ps - ca.tanh(x.v / W_DZ) * P
        Q = dz * a * (a**2 + A_EPS**2) ** (-0.25)
        fric = -p.Fc * ca.tanh(x.yd / V_EPS)
    else:
        dz = ca.if_else(
            x.v > p.vp, p.qp * (x.v - p.vp), ca.if_else(x.v < p.vn, p.qn * (x.v - p.vn), 0.0)
        )
        a = p.Ps - ca.sign(x.v) * P
        Q = dz * ca.sign(a) * ca.sqrt(ca.fabs(a))
        stick = -_sat(f_other + p.m * x.yd / TAU_STICK, p.Fc)
        fric = ca.if_else(ca.fabs(x.yd) > V_STICK, -p.Fc * ca.sign(x.yd), stick)
    return Q, fric


def valve_command(u: Symbols, p: Symbols, smooth: bool) -> ca.SX:
    """``vc`` [1] from the valve input ``u`` [V] (seed eq. (7))."""
    if smooth:
        s = 0.5 * (1 + ca.tanh(u.u / U_EPS))
        return (s * p.kp + (1 - s) * p.kn) * u.u + p.v0
    return ca.if_else(u.u >= 0, p.kp * u.u, p.kn * u.u) + p.v0


def _make_rhs(smooth: bool, specimen: bool):
    def rhs(x: Symbols, u: Symbols, w: Symbols, p: Symbols) -> dict[str, ca.SX]:
        f_spec = specimen_force(x, p) if specimen else 0.0
        f_other = p.Ap * MPA * x.P - p.sigma * x.yd - f_spec - p.F_ext
        Q, fric = flow_and_friction(x, u, p, smooth, f_other)
        vc = valve_command(u, p, smooth)
        out = {
            "y": x.yd,
            "yd": (f_other + fric) / p.m,
            "P": 2 * p.beta / p.V0 * (-p.Ap * x.yd + Q) / MPA,
            "v": x.vd,
            "vd": -2 * p.xi * p.wn * x.vd - p.wn**2 * x.v + p.wn**2 * vc,
        }
        if specimen:
            ad = ca.fabs(x.yd)
            az = ca.fabs(x.z)
            out["z"] = (p.A_bw * x.yd - p.beta_bw * ad * x.z - p.gamma_bw * x.yd * az) / p.D_y
        return out

    return rhs


def _outputs(x: Symbols, u: Symbols, p: Symbols) -> dict[str, ca.SX]:
    return {"y_m": x.y, "P_m": x.P, "v_m": x.v}


def hydraulic_rig_model(smooth: bool = False, specimen: bool = False) -> PlantModel:
    """The rig's fifth-order model (sixth with the Bouc-Wen specimen).

    Args:
        smooth: the smoothed variant for optimisation and EKF Jacobians (widths in the module
            docstring); default the exact non-smooth plant.
        specimen: add the Bouc-Wen specimen (state ``z``, force on the table).
    """
    ps_mpa = 21.0
    states = [
        Variable("y", "m", "table position", -STROKE, STROKE),
        Variable("yd", "m/s", "table velocity"),
        Variable("P", "MPa", "load pressure PA - PB", -ps_mpa, ps_mpa),
        Variable("v", "1", "spool position, normalised (1 = fully open)"),
        Variable("vd", "1/s", "spool velocity, normalised"),
    ]
    params = _rig_parameters()
    if specimen:
        states.append(Variable("z", "1", "Bouc-Wen hysteretic variable (|z| <= A/(beta+gamma))"))
        params = params + _bw_parameters()
    name = "hydraulic_rig" + ("_specimen" if specimen else "") + ("_smooth" if smooth else "")
    return PlantModel(
        name=name,
        description="electro-hydraulic seismic test rig, fifth-order model (seed 002)"
        + (", Bouc-Wen specimen" if specimen else "")
        + (", smoothed" if smooth else ""),
        states=tuple(states),
        controls=(Variable("u", "V", "valve input voltage", -U_MAX, U_MAX),),
        parameters=params,
        rhs=_make_rhs(smooth, specimen),
        outputs=(
            Variable("y_m", "m", "measured table position (magnetostrictive, FS 0.4 m)", -0.2, 0.2),
            Variable("P_m", "MPa", "measured load pressure PA - PB", -40.0, 40.0),
            Variable("v_m", "1", "measured spool position (LVDT), normalised", -1.5, 1.5),
        ),
        output_map=_outputs,
    )


class ProjectedRK4Simulator(RK4Simulator):
    """Fixed-step RK4 with ``substeps`` steps per control interval, the load pressure projected
    onto ``[-Ps, Ps]`` after every substep (relief / anti-cavitation valves) and the Bouc-Wen
    variable onto its invariant interval ``|z| <= A_bw / (beta_bw + gamma_bw)`` (a no-op up to
    round-off).

    With the default 4 substeps (0.25 ms) the map is accurate to 2e-8 m in position and 1.3e-4 MPa
    in pressure over 0.3-1 s of the P-loop's controls against LSODA / Radau at ``rtol = 1e-10``
    (``tests/test_hydraulic_rig.py``; 1 substep: 3e-7 m, 2e-3 MPa): the hydraulic
    (323 rad/s) and valve (251 rad/s) modes give ``|lambda h|`` < 0.1, far inside RK4's region,
    and the non-smooth friction law is handled by the stick window rather than by step size.
    The running cost is integrated with the same RK4 steps.
    """

    def __init__(self, model: PlantModel, dt: float, substeps: int = 4):
        super().__init__(model, dt, substeps)

    def _project(self, x: ca.SX, p: ca.SX) -> ca.SX:
        m = self.model
        xs, _, _, ps = m.views(x, ca.SX(0, 1), ca.SX(0, 1), p)
        parts = []
        for name in m.state_names:
            if name == "P":
                lim = ps.Ps / MPA
                parts.append(ca.fmin(ca.fmax(xs.P, -lim), lim))
            elif name == "z":  # invariant interval |z| <= A_bw / (beta_bw + gamma_bw) (n = 1)
                zmax = ps.A_bw / ca.fmax(ps.beta_bw + ps.gamma_bw, 1e-12)
                parts.append(ca.fmin(ca.fmax(xs.z, -zmax), zmax))
            else:
                parts.append(xs[name])
        return ca.vertcat(*parts)
