"""Simulators derived from a plant model: one control interval as a symbolic discrete map.

A simulator turns ``f(x, u, w, p)`` (or the model's closed-form flow) into the map

    (x_k, u_k, w_k, w_k+1, p, r_k, r_k+1) -> (x_k+1, q_k)

over one control interval ``dt``, where ``q_k`` is the integral of the task's running cost over
the interval. The map is built once, symbolically, so the env can compile it together with the
objective and constraints into a single CasADi function (evaluated through CasADi's buffer
interface, see :mod:`ocp_envs.core.fastfun`), and the optimisers can use the very same map for
multiple shooting. Inside an interval the control is constant and ``w``, ``r`` are interpolated
linearly between the grid values (first-order hold); the exact simulator holds ``w`` at ``w_k``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import casadi as ca
import numpy as np

from ocp_envs.core.model import PlantModel

# (x, u, w, p, r) -> running cost; a CasADi Function or None
Integrand = ca.Function | None

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(8)


class Simulator(ABC):
    """A fixed discrete map over one control interval of length ``dt``."""

    def __init__(self, model: PlantModel, dt: float):
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"dt = {dt!r} must be a finite number > 0")
        self.model = model
        self.dt = float(dt)

    @abstractmethod
    def transition(
        self,
        x: ca.SX,
        u: ca.SX,
        w0: ca.SX,
        w1: ca.SX,
        p: ca.SX,
        r0: ca.SX,
        r1: ca.SX,
        integrand: Integrand = None,
        dt: float | ca.SX | None = None,
    ) -> tuple[ca.SX, ca.SX]:
        """Symbolic ``(x_next, q)``: state after ``dt`` and the integral of ``integrand``.

        ``dt`` overrides the simulator's interval (it may be symbolic, e.g. ``tf / N`` for a
        free final time)."""

    def function(self, integrand: Integrand = None, nr: int = 0) -> ca.Function:
        """The map as a CasADi Function ``F(x, u, w0, w1, p, r0, r1) -> (x_next, q)``."""
        m = self.model
        w0, w1 = ca.SX.sym("w0", m.nw), ca.SX.sym("w1", m.nw)
        r0, r1 = ca.SX.sym("r0", nr), ca.SX.sym("r1", nr)
        xn, q = self.transition(m.x, m.u, w0, w1, m.p, r0, r1, integrand)
        return ca.Function(
            f"{m.name}_step",
            [m.x, m.u, w0, w1, m.p, r0, r1],
            [xn, q],
            ["x", "u", "w0", "w1", "p", "r0", "r1"],
            ["x_next", "q"],
        )

    def __repr__(self) -> str:
        return f"{type(self).__name__}(model={self.model.name!r}, dt={self.dt:g})"


class ExactSimulator(Simulator):
    """Closed-form flow of the model (``model.flow``); exact for piecewise-constant ``u`` and ``w``.

    The running cost is integrated by 8-point Gauss-Legendre quadrature along the exact flow
    (exact for polynomial integrands of degree <= 15 in time).
    """

    def __init__(self, model: PlantModel, dt: float):
        if model.flow is None:
            raise ValueError(f"model {model.name!r} has no closed-form flow; use RK4Simulator")
        super().__init__(model, dt)

    def transition(self, x, u, w0, w1, p, r0, r1, integrand=None, dt=None):
        m = self.model
        h = self.dt if dt is None else dt
        xn = m.flow_expr(x, u, w0, p, h * ca.SX(1.0))
        q = ca.SX(0.0)
        if integrand is not None:
            for c, wt in zip(_GAUSS_NODES, _GAUSS_WEIGHTS, strict=True):
                s = 0.5 * (c + 1.0)
                xs = m.flow_expr(x, u, w0, p, s * h * ca.SX(1.0))
                rs = (1 - s) * r0 + s * r1
                q += 0.5 * h * wt * integrand(xs, u, w0, p, rs)
        return xn, q


class RK4Simulator(Simulator):
    """Classical fixed-step Runge-Kutta 4 with ``substeps`` steps per control interval.

    The running cost is integrated as an extra quadrature state with the same steps. A
    subclass may override :meth:`_project` to map every substep's state back into an invariant
    set (e.g. pressures inside the supply range); here it is the identity.
    """

    def __init__(self, model: PlantModel, dt: float, substeps: int = 10):
        if (
            isinstance(substeps, bool)
            or not isinstance(substeps, int | np.integer)
            or (substeps < 1)
        ):
            raise ValueError(f"substeps = {substeps!r} must be an integer >= 1")
        super().__init__(model, dt)
        self.substeps = int(substeps)

    def _project(self, x: ca.SX, p: ca.SX) -> ca.SX:
        """The state after a substep, mapped into the model's invariant set (identity)."""
        return x

    def transition(self, x, u, w0, w1, p, r0, r1, integrand=None, dt=None):
        m = self.model
        n = self.substeps
        h = (self.dt if dt is None else dt) / n

        def rhs(xk, s):
            ws = (1 - s) * w0 + s * w1
            xd = m.rhs_expr(xk, u, ws, p)
            if integrand is None:
                return xd, ca.SX(0.0)
            return xd, integrand(xk, u, ws, p, (1 - s) * r0 + s * r1)

        xk, q = x, ca.SX(0.0)
        for i in range(n):
            s0 = i / n
            k1, l1 = rhs(xk, s0)
            k2, l2 = rhs(xk + 0.5 * h * k1, s0 + 0.5 / n)
            k3, l3 = rhs(xk + 0.5 * h * k2, s0 + 0.5 / n)
            k4, l4 = rhs(xk + h * k3, s0 + 1.0 / n)
            xk = self._project(xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), p)
            q = q + h / 6 * (l1 + 2 * l2 + 2 * l3 + l4)
        return xk, q

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(model={self.model.name!r}, dt={self.dt:g}, "
            f"substeps={self.substeps})"
        )


class ForwardEulerSimulator(Simulator):
    """One explicit Euler step per control interval, ``x_k+1 = x_k + dt f(x_k, u_k, w_k, p)``
    (e.g. a model identified in that discretisation); the running cost by the left rectangle
    rule, ``q = dt L(x_k, u_k, w_k, p, r_k)``. First-order accurate only: for a model stated in
    discrete time, not to approximate a continuous plant."""

    def transition(self, x, u, w0, w1, p, r0, r1, integrand=None, dt=None):
        h = self.dt if dt is None else dt
        q = ca.SX(0.0) if integrand is None else h * integrand(x, u, w0, p, r0)
        return x + h * self.model.rhs_expr(x, u, w0, p), q


def default_simulator(model: PlantModel, dt: float) -> Simulator:
    """The exact simulator where the model has a closed form, else RK4 with 10 substeps."""
    return ExactSimulator(model, dt) if model.flow is not None else RK4Simulator(model, dt)


class Physics(ABC):
    """A numeric simulator that steps an env's plant instead of its compiled CasADi map (e.g.
    MuJoCo). It is the env's physics; the CasADi map of the same plant (the env's
    ``simulator``) is what the optimisers use, and the two must agree to rounding on the env's
    grid (each backend's tests check it).

    ``reset(x, p)`` puts the plant in state ``x`` (model order) with parameters ``p``;
    ``step(u, out)`` holds the control ``u`` for one interval ``dt`` and writes the state it
    reaches into ``out`` (a float64 array of ``nx`` entries).
    """

    dt: float

    @abstractmethod
    def reset(self, x: np.ndarray, p: np.ndarray) -> None: ...

    @abstractmethod
    def step(self, u: np.ndarray, out: np.ndarray) -> None: ...

    def batch(self, n: int, threads: int | None = None) -> BatchPhysics:
        """``n`` independent copies of this physics for a vector env (default: deep copies
        stepped one after the other; a backend with a batched call overrides this, and
        ``threads`` is then the threads it may use, None for the machine's cores)."""
        return SerialBatch(self, n)


class BatchPhysics(ABC):
    """``n`` copies of a :class:`Physics` advanced together (the native vector env's physics).

    ``reset(i, x, p)`` resets copy ``i``; ``step(u, out)`` holds the controls ``u`` (``n x nu``)
    for one interval and writes the states reached into ``out`` (``n x nx``). Copy ``i`` must
    reach exactly what the single physics reaches from the same reset and controls.
    """

    n: int

    @abstractmethod
    def reset(self, i: int, x: np.ndarray, p: np.ndarray) -> None: ...

    @abstractmethod
    def step(self, u: np.ndarray, out: np.ndarray) -> None: ...


class SerialBatch(BatchPhysics):
    """Deep copies of one :class:`Physics`, stepped one after the other."""

    def __init__(self, physics: Physics, n: int):
        import copy

        self.n = n
        self.copies = [copy.deepcopy(physics) for _ in range(n)]

    def reset(self, i: int, x: np.ndarray, p: np.ndarray) -> None:
        self.copies[i].reset(x, p)

    def step(self, u: np.ndarray, out: np.ndarray) -> None:
        for i, ph in enumerate(self.copies):
            ph.step(u[i], out[i])
