"""Parameter identification from recorded data: the seed's multiple shooting with a generalised
Gauss-Newton method, single shooting with Levenberg-Marquardt, and the EKF with parameter
augmentation; all three read an :class:`~ocp_envs.core.identification.IdentificationData`.

All methods minimise (or, the EKF, filter towards the minimum of) the weighted output error

    Phi(theta) = 1/2 sum_k || (y_k - h(x_{k+1}, u_k, theta)) / sigma ||^2,

over the unknowns ``theta``, scaled internally by their nominal values (``theta = nominal *
tau``, so every unknown is ~1 and one tolerance fits all).

**Multiple shooting + generalised Gauss-Newton** (:func:`multiple_shooting_gauss_newton`; Bock's
method, seed 001 P2). The record is cut into ``M`` shooting intervals of ``K`` samples at the
nodes ``k_j = j K``. The unknowns are the node states ``s_1 .. s_{M-1}`` and ``tau`` (``s_0 =
x0`` is known); interval ``j`` is simulated from ``s_j``, which gives its outputs and its end
state ``x_j(s_j, tau)``, and the continuity conditions ``c_j = x_j(s_j, tau) - s_{j+1} = 0`` are
equality constraints. Each iteration linearises the residuals ``r_j`` and the ``c_j`` (CasADi
forward derivatives of every interval with respect to its node state and ``tau``) and solves
the constrained linear least-squares problem

    min || r + R_s ds + R_tau dtau ||^2   s.t.   c_j + G_j ds_j + P_j dtau - ds_{j+1} = 0

by condensing: the recursion ``ds_0 = 0``, ``ds_{j+1} = c_j + G_j ds_j + P_j dtau`` writes every
``ds_j`` as ``a_j + B_j dtau``, which leaves a dense least-squares problem in ``dtau`` alone
(``n_tau`` columns; ``numpy.linalg.lstsq``). The continuity multipliers follow from the backward
recursion ``lambda_{M-2} = H_{M-1}^T rho_{M-1}``, ``lambda_{j-1} = H_j^T rho_j + G_j^T lambda_j``
(``rho`` the linearised residuals at the solution, ``H_j`` the output sensitivities to the node
state), and the step is globalised by backtracking on the exact l1 merit function
``1/2 ||r||^2 + mu ||c||_1`` with ``mu = 1.5 max |lambda|`` of the iteration (Armijo, halving
the step). A weight kept from earlier iterations (monotone ``mu``) cut the steps to 1/32 for
dozens of iterations from far guesses: 19 of 20 guesses within +-80 % converged in 50
iterations on the truck, against 20 of 20 with the per-iteration weight. The
nodes start at the simulation with the initial guess, so the first iteration equals single
shooting's Gauss-Newton step; afterwards the iterates may be discontinuous at the nodes, which is
what widens the basin of convergence on oscillating systems.

**Single shooting + Levenberg-Marquardt** (:func:`single_shooting_lm`): the residuals of the
simulation from ``x0`` and their exact Jacobian (CasADi forward mode through the whole record)
given to ``scipy.optimize.least_squares(method="lm")`` (MINPACK).

**EKF with parameter augmentation** (:func:`ekf_identification`): one pass (or several) of
:class:`~baselines.ekf.ExtendedKalmanFilter` over the record with the unknowns as constant
augmented states; the estimate is the filter's final parameter state.

Compilation: ``jit=None`` compiles the residual and sensitivity functions of both iterative
methods to C (cached, :mod:`ocp_envs.core.compiled`; once per model, unknowns and record
length), ``False`` (default) keeps CasADi's virtual machine; both methods are treated the
same. The shooting intervals are evaluated on two threads.

Stopping (both iterative methods, "equal tolerance"): the relative step ``||dtau|| <= tol (tol +
||tau||)`` (MINPACK's ``xtol`` test), or ``max_iterations``; multiple shooting also needs the
continuity residuals below ``tol`` relative to the state's scale.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import scipy.optimize

from baselines.ekf import ExtendedKalmanFilter, FilterDivergenceError
from ocp_envs.core.compiled import compiled_external
from ocp_envs.core.identification import IdentificationData

__all__ = [
    "METHODS",
    "IdentificationResult",
    "convergence_basin",
    "ekf_identification",
    "identify",
    "multiple_shooting_gauss_newton",
    "single_shooting_lm",
]

METHODS = ("ms-gn", "ss-lm", "ekf")
"""The estimators' names, as ``ocp-envs identify --method`` takes them."""


@dataclass
class IdentificationResult:
    """What an estimator found.

    Attributes:
        method: ``"ms-gn"``, ``"ss-lm"`` or ``"ekf"``.
        names: the unknowns.
        estimate: their estimates (physical units, ``names`` order).
        initial_guess: where the estimator started.
        success: the estimator's own stopping test passed (not: the estimate is right).
        iterations: Gauss-Newton / LM iterations (Jacobian evaluations); filter passes for the EKF.
        wall_time: seconds, building the CasADi functions included.
        cost: ``Phi`` at the estimate (simulated from ``x0``).
        output_rms: RMS of ``y - h`` per measured output at the estimate.
        message: how it stopped.
        history: per iteration: ``cost``, ``step`` (``||dtau||``), ``continuity`` (ms-gn).
    """

    method: str
    names: tuple[str, ...]
    estimate: np.ndarray
    initial_guess: np.ndarray
    success: bool
    iterations: int
    wall_time: float
    cost: float
    output_rms: np.ndarray
    message: str
    history: list[dict[str, float]] = field(default_factory=list)

    def summary(self, data: IdentificationData) -> dict[str, Any]:
        """A JSON-ready record: estimate, relative errors against the truth, the metrics."""
        rel = data.relative_error(self.estimate)
        return {
            "method": self.method,
            "experiment": data.name,
            "seed": data.seed,
            "unknowns": list(self.names),
            "units": list(data.units),
            "true": data.true_values.tolist(),
            "initial_guess": self.initial_guess.tolist(),
            "estimate": self.estimate.tolist(),
            "relative_error": rel.tolist(),
            "max_relative_error": float(rel.max()),
            "success": bool(self.success),
            "iterations": int(self.iterations),
            "wall_time_s": float(self.wall_time),
            "cost": float(self.cost),
            "output_rms": dict(zip(data.output_names, self.output_rms.tolist(), strict=True)),
            "message": self.message,
        }


# ---- shared pieces ----------------------------------------------------------------------------
def _initial_guess(data: IdentificationData, theta0: Sequence[float] | None) -> np.ndarray:
    nominal = data.nominal
    if theta0 is None:
        return nominal.copy()
    try:
        t = np.array(theta0, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        t = np.array([])
    if t.shape != nominal.shape or not np.all(np.isfinite(t)) or np.any(t == 0):
        raise ValueError(
            f"theta0 = {theta0!r} must be {nominal.size} finite non-zero numbers, one per unknown "
            f"({', '.join(data.unknowns)}; nominal {nominal.tolist()})"
        )
    return t


def _check_tol(tol: object, max_iterations: object) -> tuple[float, int]:
    if isinstance(tol, bool) or not isinstance(tol, int | float) or not 0 < tol < 1:
        raise ValueError(f"tol = {tol!r} must be a number in (0, 1)")
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, int):
        raise ValueError(f"max_iterations = {max_iterations!r} must be an integer in [1, 10000]")
    if not 1 <= max_iterations <= 10000:
        raise ValueError(f"max_iterations = {max_iterations!r} is outside [1, 10000]")
    return float(tol), int(max_iterations)


def _fit(data: IdentificationData, theta: np.ndarray) -> tuple[float, np.ndarray]:
    """``(Phi, RMS per output)`` of the simulation from ``x0`` with ``theta``."""
    _, y = data.simulate(theta)
    e = data.y - y
    if not np.all(np.isfinite(e)):
        return math.inf, np.full(len(data.output_names), math.inf)
    return float(0.5 * np.sum((e / data.noise_std) ** 2)), np.sqrt(np.mean(e**2, axis=0))


def _result(
    data: IdentificationData,
    method: str,
    tau: np.ndarray,
    theta0: np.ndarray,
    success: bool,
    iterations: int,
    t0: float,
    message: str,
    history: list[dict[str, float]],
) -> IdentificationResult:
    estimate = tau * data.nominal
    wall = time.perf_counter() - t0
    cost, rms = _fit(data, estimate)
    return IdentificationResult(
        method,
        data.unknowns,
        estimate,
        theta0,
        success,
        iterations,
        wall,
        cost,
        rms,
        message,
        history,
    )


# ---- multiple shooting + generalised Gauss-Newton -----------------------------------------------
def _residuals(data: IdentificationData, n: int) -> tuple[ca.MX, ...]:
    """``n`` samples simulated from a symbolic start: the symbols ``(x0, tau, U, W0, W1, Y)``,
    the states ``X`` (``x_1 .. x_n``) and the weighted residuals ``r`` (``n ny``, sample-major)."""
    step, out = data.functions()
    m = data.model
    nt, ny = len(data.unknowns), len(data.output_names)
    x0, tau = ca.MX.sym("x0", m.nx), ca.MX.sym("tau", nt)
    U, Ym = ca.MX.sym("U", m.nu, n), ca.MX.sym("Y", ny, n)
    W0, W1 = ca.MX.sym("W0", m.nw, n), ca.MX.sym("W1", m.nw, n)
    theta = ca.repmat(tau * ca.DM(data.nominal), 1, n)
    X = step.mapaccum(n)(x0, U, W0, W1, theta)
    Y = out.map(n)(X, U, theta)
    r = ca.vec((Y - Ym) / ca.repmat(ca.DM(data.noise_std), 1, n))
    return x0, tau, U, W0, W1, Ym, X, r


def _interval_function(data: IdentificationData, K: int) -> ca.Function:
    """``(s, tau, U, W0, W1, Ymeas) -> (x_end, r, G, P, Hs, Ht)`` of one shooting interval of ``K``
    samples: end state, weighted residuals (``K ny``, sample-major), and the sensitivities of
    the end state and the residuals to the node state ``s`` and to ``tau``."""
    s, tau, U, W0, W1, Ym, X, r = _residuals(data, K)
    x_end = X[:, K - 1]
    return ca.Function(
        "ms_interval",
        [s, tau, U, W0, W1, Ym],
        [
            x_end,
            r,
            ca.jacobian(x_end, s),
            ca.jacobian(x_end, tau),
            ca.jacobian(r, s),
            ca.jacobian(r, tau),
        ],
        ["s", "tau", "U", "W0", "W1", "Y"],
        ["x_end", "r", "G", "P", "Hs", "Ht"],
    )


def _check_interval(samples_per_interval: object, n: int) -> int:
    if (
        isinstance(samples_per_interval, bool)
        or not isinstance(samples_per_interval, int | np.integer)
        or not 1 <= samples_per_interval <= n
        or n % samples_per_interval
    ):
        divisors = [d for d in range(1, min(n, 2000) + 1) if n % d == 0]
        raise ValueError(
            f"samples_per_interval = {samples_per_interval!r} must divide the record's "
            f"{n} samples: one of {divisors}"
        )
    return int(samples_per_interval)


def multiple_shooting_gauss_newton(
    data: IdentificationData,
    theta0: Sequence[float] | None = None,
    *,
    samples_per_interval: int = 50,
    tol: float = 1e-8,
    max_iterations: int = 50,
    jit: bool | None = False,
) -> IdentificationResult:
    """Bock's multiple shooting with a generalised Gauss-Newton method (module docstring).

    ``theta0``: the initial guess (default: the nominal values); ``samples_per_interval``: ``K``,
    a divisor of the record's length (default 50: 0.1 s on the truck's 2 ms grid).
    """
    t0 = time.perf_counter()
    theta_init = _initial_guess(data, theta0)
    tol, max_iterations = _check_tol(tol, max_iterations)
    n, nx = data.n_samples, data.model.nx
    K = _check_interval(samples_per_interval, n)
    M = n // K
    nt = len(data.unknowns)
    interval = _interval_function(data, K)
    values = ca.Function("ms_values", interval.mx_in(), interval.call(interval.mx_in())[:2])
    fjac = _compiled(interval, jit).map(M, "thread", 2)
    fval = _compiled(values, jit).map(M, "thread", 2)
    U = data.u.T
    W0, W1 = data.w[:-1].T, data.w[1:].T
    Ym = data.y.T

    tau = theta_init / data.nominal
    # nodes from the simulation with the initial guess
    xs, _ = data.simulate(theta_init)
    if not np.all(np.isfinite(xs)):
        return _result(
            data,
            "ms-gn",
            tau,
            theta_init,
            False,
            0,
            t0,
            "the simulation with the initial guess diverged",
            [],
        )
    S = xs[::K][:M].copy()  # s_0 .. s_{M-1}; s_0 = x0
    x_scale = np.maximum(np.max(np.abs(xs), axis=0), 1e-6)

    def evaluate(S_: np.ndarray, tau_: np.ndarray) -> tuple[np.ndarray, ...]:
        """End states, residuals and (``jac``) sensitivities of every interval, interval-major."""
        res = fjac(S_.T, np.repeat(tau_[:, None], M, axis=1), U, W0, W1, Ym)
        x_end, r, G, P, Hs, Ht = (np.array(v) for v in res)

        def blocks(a: np.ndarray, cols: int) -> np.ndarray:  # rows x (cols M) -> M x rows x cols
            return a.reshape(a.shape[0], cols, M, order="F").transpose(2, 0, 1)

        return x_end.T, r.T, blocks(G, nx), blocks(P, nt), blocks(Hs, nx), blocks(Ht, nt)

    def values(S_: np.ndarray, tau_: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End states and residuals of every interval, without the sensitivities."""
        taus = np.repeat(tau_[:, None], M, axis=1)
        x_end, r = (np.array(v) for v in fval(S_.T, taus, U, W0, W1, Ym))
        return x_end.T, r.T

    def merit(S_: np.ndarray, tau_: np.ndarray, mu_: float) -> float:
        x_end, r = values(S_, tau_)
        c = (x_end[:-1] - S_[1:]) / x_scale
        f = 0.5 * float(np.sum(r**2)) + mu_ * float(np.sum(np.abs(c)))
        return f if np.isfinite(f) else math.inf

    history: list[dict[str, float]] = []
    ev = evaluate(S, tau)
    success, message, it = False, f"no convergence in {max_iterations} iterations", 0
    for it in range(1, max_iterations + 1):
        x_end, r, G, P, Hs, Ht = ev
        c = x_end[:-1] - S[1:]  # M-1 x nx
        # condensing: ds_j = a_j + B_j dtau
        a = np.zeros((M, nx))
        B = np.zeros((M, nx, nt))
        for j in range(M - 1):
            a[j + 1] = c[j] + G[j] @ a[j]
            B[j + 1] = G[j] @ B[j] + P[j]
        A = np.einsum("mrx,mxt->mrt", Hs, B) + Ht  # M x (K ny) x nt
        b = r + np.einsum("mrx,mx->mr", Hs, a)
        dtau = np.linalg.lstsq(A.reshape(-1, nt), -b.reshape(-1), rcond=None)[0]
        dS = a + B @ dtau
        # multipliers of the continuity conditions (backward), for the merit's weight
        rho = b + A @ dtau  # linearised residuals, M x (K ny)
        lam = np.zeros((M, nx))  # lam[j] for c_j, j = 0 .. M-2; lam[M-1] = 0
        for j in range(M - 1, 0, -1):
            lam[j - 1] = Hs[j].T @ rho[j] + G[j].T @ lam[j]
        # the exact-penalty weight of this iteration: above its multipliers (the step is then a
        # descent direction of the merit), not kept from earlier, larger ones
        mu = 1.5 * float(np.max(np.abs(lam[:-1] * x_scale))) if M > 1 else 0.0
        cs = c / x_scale
        f0 = 0.5 * float(np.sum(r**2)) + mu * float(np.sum(np.abs(cs)))
        slope = float(np.sum(r * (np.einsum("mrx,mx->mr", Hs, dS) + Ht @ dtau)))
        slope -= mu * float(np.sum(np.abs(cs)))
        # converged when the full Gauss-Newton step is below the tolerance (MINPACK's xtol test
        # on the proposed step) at a continuous trajectory; then the step is taken as it is
        small = float(np.linalg.norm(dtau)) <= tol * (tol + float(np.linalg.norm(tau)))
        converged = small and float(np.max(np.abs(cs), initial=0.0)) <= tol
        step = 1.0
        while not converged:
            S_new, tau_new = S + step * dS, tau + step * dtau
            S_new[0] = S[0]
            f1 = merit(S_new, tau_new, mu)
            if f1 <= f0 + 1e-4 * step * min(slope, 0.0) or step < 1e-6:
                break
            step *= 0.5
        if converged:
            S_new, tau_new = S + dS, tau + dtau
            S_new[0] = S[0]
        S, tau = S_new, tau_new
        if converged:  # no further iteration: values without the sensitivities
            x_end, r = values(S, tau)
        else:
            ev = evaluate(S, tau)
            x_end, r = ev[0], ev[1]
        cont = float(np.max(np.abs((x_end[:-1] - S[1:]) / x_scale))) if M > 1 else 0.0
        history.append(
            {
                "cost": 0.5 * float(np.sum(r**2)),
                "step": step * float(np.linalg.norm(dtau)),
                "continuity": cont,
                "step_length": step,
            }
        )
        if converged:
            success, message = True, f"converged: relative step below {tol:g}"
            break
        if not np.all(np.isfinite(tau)) or step < 1e-6:
            message = f"line search failed at iteration {it} (step {step:g})"
            break
    return _result(data, "ms-gn", tau, theta_init, success, it, t0, message, history)


# ---- single shooting + Levenberg-Marquardt -------------------------------------------------------
def _single_shooting_function(data: IdentificationData) -> ca.Function:
    """``(tau, x0, U, W0, W1, Y) -> (r, dr/dtau)``: weighted residuals of the whole record and their
    Jacobian (the record enters as inputs, so one compiled library serves every seed)."""
    x0, tau, U, W0, W1, Ym, _, r = _residuals(data, data.n_samples)
    return ca.Function(
        "ss_residuals",
        [tau, x0, U, W0, W1, Ym],
        [r, ca.jacobian(r, tau)],
        ["tau", "x0", "U", "W0", "W1", "Y"],
        ["r", "J"],
    )


def _compiled(f: ca.Function, jit: bool | None) -> ca.Function:
    """``f`` compiled to C when ``jit`` asks for it (:mod:`ocp_envs.core.compiled`), else ``f``."""
    if jit is False:
        return f
    return compiled_external(f, jit) or f


def single_shooting_lm(
    data: IdentificationData,
    theta0: Sequence[float] | None = None,
    *,
    tol: float = 1e-8,
    max_iterations: int = 200,
    jit: bool | None = False,
) -> IdentificationResult:
    """Single shooting with ``scipy.optimize.least_squares(method="lm")`` and the exact
    Jacobian; ``xtol = tol`` (``ftol`` and ``gtol`` at MINPACK's floor, so the step test
    decides, as for multiple shooting); ``max_iterations`` caps the Jacobian evaluations."""
    t0 = time.perf_counter()
    theta_init = _initial_guess(data, theta0)
    tol, max_iterations = _check_tol(tol, max_iterations)
    fn = _compiled(_single_shooting_function(data), jit)
    history: list[dict[str, float]] = []
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def evaluate(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = tau.tobytes()
        if key not in cache:
            r, J = fn(tau, data.x0, data.u.T, data.w[:-1].T, data.w[1:].T, data.y.T)
            r, J = np.array(r).ravel(), np.array(J)
            if not (np.all(np.isfinite(r)) and np.all(np.isfinite(J))):
                r = np.full_like(r, 1e10)  # a diverged simulation: a huge residual, LM backs off
                J = np.zeros_like(J)
            cache.clear()
            cache[key] = (r, J)
        return cache[key]

    def jac(tau: np.ndarray) -> np.ndarray:
        r, J = evaluate(tau)
        history.append({"cost": 0.5 * float(r @ r)})
        return J

    tau0 = theta_init / data.nominal
    r0, _ = evaluate(tau0)
    if np.all(r0 == 1e10):
        return _result(
            data,
            "ss-lm",
            tau0,
            theta_init,
            False,
            0,
            t0,
            "the simulation with the initial guess diverged",
            [],
        )
    sol = scipy.optimize.least_squares(
        lambda t: evaluate(t)[0],
        tau0,
        jac=jac,
        method="lm",
        xtol=tol,
        ftol=2.3e-16,
        gtol=2.3e-16,
        max_nfev=max_iterations * (len(tau0) + 1),
        x_scale=1.0,
    )
    success = bool(sol.status in (2, 3, 4)) and np.all(np.isfinite(sol.x))
    return _result(
        data, "ss-lm", sol.x, theta_init, success, len(history), t0, str(sol.message), history
    )


# ---- EKF with parameter augmentation -------------------------------------------------------------
_FILTERS: dict[tuple[int, float], tuple[IdentificationData, ExtendedKalmanFilter]] = {}


def _filter(data: IdentificationData, process_std: float) -> ExtendedKalmanFilter:
    """The augmented filter of ``data`` (built once per experiment and ``process_std``, a few
    seconds for the truck; every run resets its state and covariance)."""
    key = (id(data), float(process_std))
    hit = _FILTERS.get(key)
    if hit is not None and hit[0] is data:
        return hit[1]
    ekf = ExtendedKalmanFilter(
        data.model,
        simulator=data.simulator,
        Q=process_std,
        R=data.noise_std,
        x0=data.x0,
        P0=0.0,
        parameters=dict(data.parameters),
        augment=data.unknowns,
        augment_std=0.0,
        augment_std0=np.abs(data.nominal),
        outputs=data.output_names,
        clip_controls=False,
    )
    if len(_FILTERS) >= 4:
        _FILTERS.pop(next(iter(_FILTERS)))
    _FILTERS[key] = (data, ekf)
    return ekf


def ekf_identification(
    data: IdentificationData,
    theta0: Sequence[float] | None = None,
    *,
    prior_spread: float = 0.5,
    passes: int = 1,
    process_std: float = 1e-6,
) -> IdentificationResult:
    """The augmented EKF over the record, ``passes`` times (each pass restarts from ``x0`` with
    the previous pass's estimate and covariance as the prior).

    ``prior_spread``: initial standard deviation of each unknown relative to its initial guess;
    ``process_std``: process-noise standard deviation per sample on every state (the model is
    exact; a small value keeps the covariance well conditioned).
    """
    t0 = time.perf_counter()
    theta_init = _initial_guess(data, theta0)
    if not (isinstance(passes, int) and 1 <= passes <= 100):
        raise ValueError(f"passes = {passes!r} must be an integer in [1, 100]")
    if not (isinstance(prior_spread, int | float) and 0 < prior_spread <= 10):
        raise ValueError(f"prior_spread = {prior_spread!r} must be a number in (0, 10]")
    if not (isinstance(process_std, int | float) and 0 <= process_std < 1):
        raise ValueError(f"process_std = {process_std!r} must be a number in [0, 1)")
    ekf = _filter(data, process_std)
    nx = data.model.nx
    P0 = np.zeros((ekf.nz, ekf.nz))
    P0[np.arange(nx), np.arange(nx)] = 1e-18  # x0 is known
    P0[np.arange(nx, ekf.nz), np.arange(nx, ekf.nz)] = (np.abs(theta_init) * prior_spread) ** 2
    ekf.reset(np.concatenate([data.x0, theta_init]), P0)
    history: list[dict[str, float]] = []
    theta = theta_init.copy()
    message, success = f"{passes} pass(es) over {data.n_samples} samples", True
    for p in range(passes):
        if p:
            P = ekf.P
            P[:nx, :] = 0.0
            P[:, :nx] = 0.0
            P[np.arange(nx), np.arange(nx)] = 1e-18
            ekf.reset(np.concatenate([data.x0, theta]), P)
        try:
            for k in range(data.n_samples):
                ekf.step(data.u[k], data.y[k], data.w[k], data.w[k + 1])
        except FilterDivergenceError as exc:
            message, success = f"the filter diverged in pass {p + 1}: {exc}", False
            break
        theta = np.array([ekf.parameters[nm] for nm in data.unknowns])
        history.append({"estimate_change": float(np.linalg.norm(theta / data.nominal))})
    return _result(
        data, "ekf", theta / data.nominal, theta_init, success, len(history), t0, message, history
    )


# ---- one entry point and the basin ---------------------------------------------------------------
def identify(
    data: IdentificationData, method: str, theta0: Sequence[float] | None = None, **options: Any
) -> IdentificationResult:
    """Run ``method`` (one of :data:`METHODS`) on ``data`` from ``theta0``."""
    fns = {
        "ms-gn": multiple_shooting_gauss_newton,
        "ss-lm": single_shooting_lm,
        "ekf": ekf_identification,
    }
    if method not in fns:
        raise ValueError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    return fns[method](data, theta0, **options)


def convergence_basin(
    data: IdentificationData,
    method: str,
    *,
    guesses: int = 20,
    spread: float = 0.5,
    seed: int = 0,
    match: float = 1e-3,
    **options: Any,
) -> dict[str, Any]:
    """The share of ``guesses`` seeded initial guesses, each unknown uniform within ``(1 +-
    spread)`` times its true value, from which ``method`` converges to the true parameters.

    "Converges to the true parameters": the estimator stops successfully with every unknown's
    relative error (against the truth) at most ``max(2 e_ref, match)``, where ``e_ref`` is the
    largest relative error of its estimate started at the true values. With noisy data even
    the best estimate misses the truth by ``e_ref`` (the noise's share); a Gauss-Newton or LM
    run that reaches the minimum the truth belongs to has exactly that error, one caught in
    another minimum or stopped early has more. The factor 2 leaves the EKF, whose one-pass
    estimate depends on its prior, the same room.
    """
    if not (isinstance(guesses, int) and 1 <= guesses <= 1000):
        raise ValueError(f"guesses = {guesses!r} must be an integer in [1, 1000]")
    if not (isinstance(spread, int | float) and 0 < spread < 1):
        raise ValueError(f"spread = {spread!r} must be a number in (0, 1)")
    reference = identify(data, method, data.true_values, **options)
    rng = np.random.default_rng(seed)
    starts = data.true_values * rng.uniform(
        1 - spread, 1 + spread, (guesses, data.true_values.size)
    )
    runs = [identify(data, method, s, **options) for s in starts]
    e_ref = float(data.relative_error(reference.estimate).max())
    bound = max(2.0 * e_ref, match)
    hits = [bool(r.success and data.relative_error(r.estimate).max() <= bound) for r in runs]
    return {
        "method": method,
        "guesses": guesses,
        "spread": spread,
        "seed": seed,
        "converged": int(sum(hits)),
        "share": sum(hits) / guesses,
        "median_iterations": float(np.median([r.iterations for r in runs])),
        "median_wall_time_s": float(np.median([r.wall_time for r in runs])),
        "reference_estimate": reference.estimate.tolist(),
        "reference_relative_error": data.relative_error(reference.estimate).tolist(),
        "bound": bound,
    }
