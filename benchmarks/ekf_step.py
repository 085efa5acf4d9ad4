"""EKF step: one predict + update on a 5-state nonlinear model, against do-mpc's EKF

The model (defined here, self-contained) has the structure of an electro-hydraulic actuator in
scaled units: piston position and velocity, load pressure, servo-valve spool position and
velocity, with the valve's orifice law smoothed by ``tanh`` in place of the sign function::

    pos' = vel
    vel' = (A dp - b vel - k pos) / m
    dp'  = c_h (K_q xv sqrt(p_s - tanh(xv / eps) dp) - A vel - c_l dp)
    xv'  = xv_dot
    xv_dot' = w_v^2 (K_v u - xv) - 2 zeta_v w_v xv_dot

measured: ``pos`` and ``dp``. The one-interval map is the project's default for a model without a
closed form (RK4 with 10 substeps, ``dt`` = 10 ms).

Three implementations of the same discrete EKF run on the same measurement sequence:

- ours: ``baselines.ekf.ExtendedKalmanFilter`` (one CasADi SX function per step, buffer call);
- do-mpc's ``EKF`` (``do_mpc.estimator.EKF``) on a ``"discrete"`` do-mpc model whose right-hand
  side is the same RK4 map, fed the same ``Q`` and ``R``: the anchor. (do-mpc evaluates the output
  Jacobian at the previous estimate instead of the predicted one; the outputs here are linear, so
  the two filters compute the same estimates, which is checked and printed);
- a straightforward numpy EKF that calls plain CasADi Functions for ``F``, ``dF/dx``, ``h`` and
  ``dh/dx`` (a second anchor, also checked against ours).

Equal work: the three filters run the same ``--steps`` filter steps of the same measurement
sequence from the same initial estimate and covariance, with the same ``Q`` and ``R`` (do-mpc's
history is reset before each run, as its ``make_step`` appends to a growing history). Rounds
interleave the three (``benchmarks/harness.py``), one untimed warm-up run of each first; a
round's value is a filter's mean time per step over the run, and the ratios anchor / ours are
taken per round. Also in the same rounds: ours' compiled step function alone (one ``evaluate``
of its buffers per step). Builds are excluded from the step times for all three and timed
apart, in interleaved rounds of their own, each from a fresh benchmark-local cache (one untimed
warm-up build each first: it absorbs do-mpc's import).

Target (issue 3): ours at most 0.1 ms per step (median, and the worst round) on this 5-state
model. The ratios against do-mpc's EKF and the numpy EKF are reported without a target; the
estimates of the three filters are compared on the same run and their largest difference is
printed.

    python benchmarks/ekf_step.py [--steps 1000] [--rounds 11]
"""

from __future__ import annotations

import argparse
import shutil
import time
import warnings

import casadi as ca
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache  # benchmarks/

from baselines.ekf import ExtendedKalmanFilter
from ocp_envs.core.model import Parameter, PlantModel, Variable
from ocp_envs.core.simulator import default_simulator

DT = 0.01
STATES = ("pos", "vel", "dp", "xv", "xv_dot")
Q_STD = np.array([1e-4, 1e-3, 1e-3, 1e-4, 1e-2])
R_STD = np.array([1e-3, 2e-2])
X0_TRUE = np.array([0.0, 0.0, 0.5, 0.0, 0.0])
X0_EST = np.array([0.05, 0.0, 0.3, 0.0, 0.0])
P0_STD = np.array([0.05, 0.1, 0.3, 0.05, 0.5])


def _rhs(x, u, w, p):
    flow = p.K_q * x.xv * ca.sqrt(p.p_s - ca.tanh(x.xv / p.eps) * x.dp)
    return {
        "pos": x.vel,
        "vel": (p.A * x.dp - p.b * x.vel - p.k * x.pos) / p.m,
        "dp": p.c_h * (flow - p.A * x.vel - p.c_l * x.dp),
        "xv": x.xv_dot,
        "xv_dot": p.w_v**2 * (p.K_v * u.u - x.xv) - 2 * p.zeta_v * p.w_v * x.xv_dot,
    }


def hydraulic_model() -> PlantModel:
    """A 5-state electro-hydraulic actuator in scaled units (benchmark only)."""

    def par(name: str, value: float, description: str) -> Parameter:
        return Parameter(name, value, "1", description, "benchmark", lower=0.0, lower_strict=True)

    return PlantModel(
        name="hydraulic_actuator",
        description="valve-controlled cylinder, scaled units, tanh-smoothed orifice law",
        states=tuple(Variable(n, "1") for n in STATES),
        controls=(Variable("u", "1", "valve command", -1.0, 1.0),),
        parameters=(
            par("m", 1.0, "moving mass"),
            par("A", 1.0, "piston area"),
            par("b", 2.0, "viscous friction"),
            par("k", 5.0, "load spring"),
            par("c_h", 50.0, "hydraulic capacitance 4 beta / V"),
            par("K_q", 2.0, "valve flow gain"),
            par("p_s", 10.0, "supply pressure"),
            par("c_l", 1.0, "leakage"),
            par("w_v", 30.0, "valve natural frequency"),
            par("zeta_v", 0.7, "valve damping"),
            par("K_v", 1.0, "valve gain"),
            par("eps", 0.05, "width of the tanh sign"),
        ),
        rhs=_rhs,
        outputs=(Variable("y_pos", "1"), Variable("y_dp", "1")),
        output_map=lambda x, u, p: {"y_pos": x.pos, "y_dp": x.dp},
    )


def trajectory(model: PlantModel, F: ca.Function, n: int, seed: int = 0):
    """Controls and noisy measurements of a simulated run (the filter's inputs)."""
    rng = np.random.default_rng(seed)
    p = model.default_parameters().as_array()
    t = DT * np.arange(n)
    us = np.clip(0.6 * np.sin(2 * np.pi * 0.7 * t) + 0.2 * rng.standard_normal(n), -1, 1)
    us = us.reshape(n, 1)
    x, ys = X0_TRUE.copy(), np.zeros((n, 2))
    e = ca.DM(0, 1)
    for i in range(n):
        x = np.array(F(x, us[i], e, e, p, e, e)[0]).ravel()
        ys[i] = [x[0], x[2]] + R_STD * rng.standard_normal(2)
    return us, ys


class PlainCasadiEKF:
    """Textbook EKF in numpy around plain CasADi Function calls (the second anchor)."""

    def __init__(self, model: PlantModel, simulator, p: np.ndarray):
        x, u = model.x, model.u
        e = ca.SX(0, 1)
        xn, _ = simulator.transition(x, u, e, e, ca.DM(p), e, e)
        yh = model.output_expr(x, u, ca.DM(p))
        self.F = ca.Function("F", [x, u], [xn])
        self.A = ca.Function("A", [x, u], [ca.jacobian(xn, x)])
        self.h = ca.Function("h", [x, u], [yh])
        self.H = ca.Function("H", [x, u], [ca.jacobian(yh, x)])
        self.Q, self.R = np.diag(Q_STD**2), np.diag(R_STD**2)

    def reset(self, x0: np.ndarray, P0: np.ndarray) -> None:
        self.x, self.P = x0.copy(), P0.copy()

    def step(self, u: np.ndarray, y: np.ndarray) -> np.ndarray:
        A = self.A(self.x, u).full()
        x = self.F(self.x, u).full().ravel()
        P = A @ self.P @ A.T + self.Q
        H = self.H(x, u).full()
        S = H @ P @ H.T + self.R
        K = np.linalg.solve(S, H @ P).T
        self.x = x + K @ (y - self.h(x, u).full().ravel())
        IKH = np.eye(x.size) - K @ H
        self.P = IKH @ P @ IKH.T + K @ self.R @ K.T
        return self.x


def make_dompc_ekf(model: PlantModel, simulator, p: np.ndarray):
    """do-mpc's EKF on a discrete do-mpc model whose right-hand side is the same RK4 map."""
    do_mpc = _import_dompc()

    m = do_mpc.model.Model("discrete", "SX")
    xs = [m.set_variable("_x", n) for n in STATES]
    u = m.set_variable("_u", "u")
    e = ca.SX(0, 1)
    xn, _ = simulator.transition(ca.vertcat(*xs), u, e, e, ca.DM(p), e, e)
    for i, n in enumerate(STATES):
        m.set_rhs(n, xn[i])
    # measurement noise symbols kept: do-mpc's discrete EKF always passes v of size ny
    m.set_meas("y_pos", xs[0])
    m.set_meas("y_dp", xs[2])
    m.setup()
    ekf = do_mpc.estimator.EKF(m)
    ekf.settings.t_step = DT
    ekf.setup()
    return ekf


def reset_dompc(ekf) -> None:
    ekf.reset_history()
    ekf.t0 = 0.0  # do-mpc keeps the time of its last step across reset_history()
    ekf.x0 = X0_EST.copy()
    ekf.P0 = np.diag(P0_STD**2)
    ekf.set_initial_guess()


def time_per_step(run, n: int) -> float:
    t0 = time.perf_counter()
    run()
    return (time.perf_counter() - t0) / n


def _empty(path) -> None:
    shutil.rmtree(path, ignore_errors=True)
    path.mkdir(parents=True, exist_ok=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1000, help="filter steps per run (all three)")
    ap.add_argument("--rounds", type=int, default=11)
    args = ap.parse_args()
    cache = use_local_cache("ekf_step")
    rep = Report("ekf_step")

    model = hydraulic_model()
    sim = default_simulator(model, DT)
    p = model.default_parameters().as_array()
    n = args.steps
    us, ys = trajectory(model, sim.function(), n)
    u_list, y_list = list(us), list(ys)
    Q, R = np.diag(Q_STD**2), np.diag(R_STD**2)

    # ---- builds, each from a fresh cache ------------------------------------------------------
    built: dict[str, object] = {}
    makers = {
        "ours": lambda: ExtendedKalmanFilter(
            model, DT, Q=Q_STD, R=R_STD, x0=X0_EST, P0=P0_STD, simulator=sim
        ),
        "numpy EKF": lambda: PlainCasadiEKF(model, sim, p),
        "do-mpc EKF": lambda: make_dompc_ekf(model, sim, p),
    }
    dompc_error = None
    try:
        makers["do-mpc EKF"]()
    except Exception as exc:  # do-mpc missing or its API changed: report, keep the other anchor
        dompc_error = f"{type(exc).__name__}: {exc}"
        del makers["do-mpc EKF"]

    def build(name: str) -> None:
        _empty(cache)
        built[name] = makers[name]()

    print(
        f"EKF step (predict + update), 5-state hydraulic actuator, RK4 10 substeps, {n} steps "
        f"per run (all filters), {args.rounds} interleaved rounds",
        flush=True,
    )
    b = interleave({k: (lambda k=k: build(k)) for k in makers}, args.rounds, warmup=1)
    for name, series in b.items():
        rep.add(Series(f"{name}: build (fresh cache)", series.values, "s"))
    ours, plain = built["ours"], built["numpy EKF"]
    dompc = built.get("do-mpc EKF")

    # ---- agreement on the timed run ------------------------------------------------------------
    pairs = list(zip(u_list, y_list, strict=True))
    ours.reset()
    est_ours = np.array([ours.step(u, y) for u, y in pairs])
    plain.reset(X0_EST, np.diag(P0_STD**2))
    est_plain = np.array([plain.step(u, y).copy() for u, y in pairs])
    est = {"numpy EKF": est_plain}
    if dompc is not None:
        reset_dompc(dompc)
        est["do-mpc EKF"] = np.array(
            [dompc.make_step(y.reshape(-1, 1), u.reshape(-1, 1), Q, R).ravel() for u, y in pairs]
        )

    # ---- timing --------------------------------------------------------------------------------
    def run_ours() -> None:
        ours.reset()
        step = ours.step
        for u, y in pairs:
            step(u, y)

    def run_plain() -> None:
        plain.reset(X0_EST, np.diag(P0_STD**2))
        for u, y in pairs:
            plain.step(u, y)

    def run_dompc() -> None:
        reset_dompc(dompc)
        for u, y in pairs:
            dompc.make_step(y.reshape(-1, 1), u.reshape(-1, 1), Q, R)

    evaluate = ours.step_function.evaluate

    def run_eval() -> None:
        for _ in range(n):
            evaluate()

    methods = {
        "ours": lambda: time_per_step(run_ours, n),
        "numpy EKF": lambda: time_per_step(run_plain, n),
        "ours: compiled function alone": lambda: time_per_step(run_eval, n),
    }
    if dompc is not None:
        methods["do-mpc EKF"] = lambda: time_per_step(run_dompc, n)
    got = interleave(methods, args.rounds, warmup=1)
    us_ = {k: Series(k, [t * 1e6 for t in v.values], "us") for k, v in got.items()}
    t_ours = rep.add(
        Series("ours (baselines.ekf, one SX function, buffer call)", us_["ours"].values, "us")
    )
    rep.add(us_["ours: compiled function alone"])
    rep.add(us_["numpy EKF"], "numpy EKF around plain CasADi calls")
    if dompc is not None:
        rep.add(
            Series(
                f"do-mpc {_dompc_version()} EKF (discrete model, same RK4 map)",
                us_["do-mpc EKF"].values,
                "us",
            )
        )
    for name in ("numpy EKF", "do-mpc EKF"):
        if name in us_:
            rep.add(ratio(us_[name], t_ours, f"{name} / ours"))
            rep.note(f"{name}: max |x - ours| {np.max(np.abs(est[name] - est_ours)):.1e}")
    if dompc_error is not None:
        rep.note(f"do-mpc EKF unavailable ({dompc_error}); anchor: the numpy EKF")
    rep.note(f"ours: {ours.step_function.function.n_instructions()} instructions per step")
    rep.target("ours at most 0.1 ms per EKF step", t_ours, 100.0, "<=")
    rep.emit()


def _import_dompc():
    with warnings.catch_warnings():  # its optional features (ONNX, OPC UA) warn on import
        warnings.simplefilter("ignore", UserWarning)
        import do_mpc
    return do_mpc


def _dompc_version() -> str:
    return getattr(_import_dompc(), "__version__", "?")


if __name__ == "__main__":
    main()
