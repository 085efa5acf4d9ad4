"""Combined multiple shooting and collocation (CMSC), after seed 000 (Lazutkin, Geletu,
Hopfgarten, Li: *Sensitivity computation based on CasADi for dynamic optimization problems*,
2014; Tamimi and Li 2010).

The NLP sees only the shooting-node states ``s_k`` and the controls ``q_k``. On every shooting
interval the collocation equations ``G(Z; s_k, q_k) = 0`` for the interval's collocation states
``Z`` are solved by an inner Newton method (CasADi ``rootfinder``); the interval's end state
``x_end(Z(s_k, q_k))``, its path-constraint values at the collocation points and its running
cost follow. Their first-order sensitivities with respect to ``s_k`` and ``q_k`` come from the
implicit function theorem on the collocation equations,

    dZ/d(s, q) = -(dG/dZ)^{-1} dG/d(s, q),

which CasADi's rootfinder provides (and differentiates again for the exact Hessian). The
intervals are independent and are evaluated by a mapped function, in threads if asked.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from baselines.collocation import check_collocation, collocation_coefficients
from baselines.ocp import Transcription
from ocp_envs.core.task import Problem
from ocp_envs.core.validation import check_int

HESSIANS = ("exact", "limited-memory")


class CMSC(Transcription):
    """Combined multiple shooting and collocation of a :class:`~ocp_envs.core.task.Problem`.

    Args (beyond :class:`~baselines.ocp.Transcription`'s):
        degree, scheme, elements: the collocation on each shooting interval (as in
            :class:`~baselines.collocation.DirectCollocation`); the control is constant per
            shooting interval.
        hessian: ``"exact"`` (through the implicit function theorem) or ``"limited-memory"``
            (quasi-Newton, Ipopt's L-BFGS).
        parallel: ``"serial"`` or ``"thread"`` evaluation of the mapped interval function.
        threads: number of threads for ``parallel="thread"``.
        newton_tol: absolute tolerance of the inner Newton method.
    """

    method = "cmsc"
    symbolic = ca.MX

    def __init__(
        self,
        problem: Problem,
        n_intervals: int | None = None,
        degree: int = 3,
        scheme: str = "radau",
        elements: int = 1,
        hessian: str = "exact",
        parallel: str = "serial",
        threads: int = 2,
        newton_tol: float = 1e-13,
        **kwargs: Any,
    ):
        self.degree, self.scheme, self.elements = check_collocation(degree, scheme, elements)
        if hessian not in HESSIANS:
            raise ValueError(f"hessian = {hessian!r} is not supported; allowed: {HESSIANS}")
        if parallel not in ("serial", "thread"):
            raise ValueError(f"parallel = {parallel!r} is not supported; allowed: serial, thread")
        if problem.task.final_time_bounds is not None:
            raise ValueError("CMSC here needs a fixed final time; use DirectCollocation")
        self.hessian = hessian
        self.parallel = parallel
        self.threads = check_int("threads", threads, 1, 256)
        self.newton_tol = newton_tol
        opts = dict(kwargs.pop("solver_options", None) or {})
        if hessian == "limited-memory" and kwargs.get("solver", "ipopt") == "ipopt":
            opts.setdefault("ipopt.hessian_approximation", "limited-memory")
        super().__init__(problem, n_intervals, solver_options=opts, **kwargs)

    @property
    def name(self) -> str:
        return (
            f"cmsc[{self.scheme} d={self.degree} M={self.elements} {self.hessian}]"
            f"/{self.solver_name}"
        )

    # ---- the interval: collocation equations solved by Newton ------------------------------
    def _interval_functions(self) -> tuple[ca.Function, ca.Function]:
        """``G(Z, a) = 0`` and ``E(Z, a) -> (x_end, g_points, q)`` with ``a = (s, q, p, w, r)``."""
        pr, m = self.problem, self.problem.model
        d, M = self.degree, self.elements
        tau, C, D, B = collocation_coefficients(d, self.scheme)
        h = self.horizon / (self.N * M)
        s, q, p = ca.SX.sym("s", m.nx), ca.SX.sym("q", m.nu), ca.SX.sym("p", m.np)
        w0, w1 = ca.SX.sym("w0", m.nw), ca.SX.sym("w1", m.nw)
        r0, r1 = ca.SX.sym("r0", pr.nr), ca.SX.sym("r1", pr.nr)
        a = ca.vertcat(s, q, p, w0, w1, r0, r1)
        nz = m.nx * (d * M + M - 1)
        Z = ca.SX.sym("Z", nz)
        res, g_pts, quad = [], [], 0
        start, off = s, 0
        for e in range(M):
            pts = [start]
            for _ in range(d):
                pts.append(Z[off : off + m.nx])
                off += m.nx
            for j in range(1, d + 1):
                sj = (e + tau[j]) / M
                wj, rj = (1 - sj) * w0 + sj * w1, (1 - sj) * r0 + sj * r1
                xp = sum(C[i, j] * pts[i] for i in range(d + 1))
                res.append(xp - h * m.rhs_expr(pts[j], q, wj, p))
                g_pts.append(pr.path_expr(pts[j], q, wj, p, rj, state_bounds=False))
                if pr.task.lagrange is not None:
                    quad += h * B[j] * pr.lagrange_expr(pts[j], q, wj, p, rj)
            x_end = sum(D[i] * pts[i] for i in range(d + 1))
            if e < M - 1:
                start = Z[off : off + m.nx]
                off += m.nx
                res.append(start - x_end)
        G = ca.Function("G", [Z, a], [ca.vertcat(*res)])
        E = ca.Function("E", [Z, a], [x_end, ca.vertcat(*g_pts), ca.SX(quad)])
        return G, E

    def interval_function(self) -> ca.Function:
        """``I(s, q, p, w0, w1, r0, r1) -> (x_end, g_points, quad)`` over one shooting interval,
        with the collocation states eliminated by Newton's method (an MX Function whose
        derivatives come from the implicit function theorem)."""
        if getattr(self, "_interval", None) is not None:
            return self._interval
        pr, m = self.problem, self.problem.model
        G, E = self._interval_functions()
        rf = ca.rootfinder(
            "collocation_newton",
            "newton",
            G,
            {
                "abstol": self.newton_tol,
                "abstolStep": 1e-14,
                "max_iter": 50,
                "error_on_fail": False,
            },
        )
        s, q, p = ca.MX.sym("s", m.nx), ca.MX.sym("q", m.nu), ca.MX.sym("p", m.np)
        w0, w1 = ca.MX.sym("w0", m.nw), ca.MX.sym("w1", m.nw)
        r0, r1 = ca.MX.sym("r0", pr.nr), ca.MX.sym("r1", pr.nr)
        a = ca.vertcat(s, q, p, w0, w1, r0, r1)
        n_blocks = G.size1_in(0) // m.nx
        Z = rf(ca.repmat(s, n_blocks, 1), a)  # Newton from the node state held constant
        x_end, g_pts, quad = E(Z, a)
        self._interval = ca.Function(
            "cmsc_interval",
            [s, q, p, w0, w1, r0, r1],
            [x_end, g_pts, quad],
            ["s", "q", "p", "w0", "w1", "r0", "r1"],
            ["x_end", "g_points", "quad"],
        )
        return self._interval

    # ---- the NLP over nodes and controls -----------------------------------------------------
    def _build(self) -> ca.MX:
        pr, m, b = self.problem, self.problem.model, self.nlp_builder
        N = self.N
        x_lo, x_hi = m.state_bounds
        u_lo, u_hi = m.control_bounds
        interval = self.interval_function()
        if self.parallel == "thread":
            mapped = interval.map(N, "thread", self.threads)
        else:
            mapped = interval.map(N, "serial")
        S = [ca.MX.sym(f"s_{k}", m.nx) for k in range(N + 1)]
        Q = [ca.MX.sym(f"q_{k}", m.nu) for k in range(N)]
        p = self._p
        W = ca.horzcat(*self._w_grid) if m.nw else ca.MX(0, N + 1)
        R = ca.horzcat(*self._r_grid) if pr.nr else ca.MX(0, N + 1)
        XE, GP, QU = mapped(
            ca.horzcat(*S[:N]),
            ca.horzcat(*Q),
            ca.repmat(p, 1, N),
            W[:, :N],
            W[:, 1:],
            R[:, :N],
            R[:, 1:],
        )
        path = ca.Function(
            "path",
            [m.x, m.u, m.w, m.p, pr.r],
            [pr.path_expr(m.x, m.u, m.w, m.p, pr.r, state_bounds=False)],
        )
        b.variable("x", S[0], x_lo, x_hi, 0.0)
        for k in range(N):
            w_before, g_before = b.n, len(b.lbg)
            b.variable("u", Q[k], u_lo, u_hi, 0.0)
            b.variable("x", S[k + 1], x_lo, x_hi, 0.0)
            b.equal(S[k + 1] - XE[:, k])
            b.below_zero(path(S[k], Q[k], self._w_grid[k], p, self._r_grid[k]))
            b.below_zero(GP[:, k])
            if k == 0:
                self._mark_stages(w_before, g_before)
        b.below_zero(pr.terminal_fun(S[N], p))
        J = pr.mayer_fun(S[N], p) + ca.sum2(QU)
        return -pr.task.sign * J
