"""Direct multiple shooting on the env's own discrete map.

The NLP's variables are the states on the control grid and the piecewise-constant controls;
each interval is closed by the simulator's one-interval map, the very map the env steps with
(closed form where the model has one, else RK4). Its optimum is therefore the optimum of the
env's own discretised objective: replaying its controls in the env returns the same ``J`` to
solver tolerance. Path constraints are imposed at the grid points, as the env reports them.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from baselines.ocp import Transcription
from ocp_envs.core.simulator import Simulator, default_simulator
from ocp_envs.core.task import Problem

MAPPED_FROM = 200
"""Grids of at least this many intervals are built mapped (see :class:`MultipleShooting`)."""


class MultipleShooting(Transcription):
    """Multiple shooting with a :class:`~ocp_envs.core.simulator.Simulator`'s discrete map.

    Args (beyond :class:`~baselines.ocp.Transcription`'s):
        simulator: the one-interval map; default: the one the env uses,
            :func:`~ocp_envs.core.simulator.default_simulator`. With a free final time the
            map is rebuilt for ``h = tf / N`` symbolically.
        mapped: build the NLP as one CasADi ``map`` of the stage function over the grid (MX,
            the decision variables one vector in stage order) instead of ``N`` inlined copies
            of the map (SX). The same NLP, rows and variables in the same order; the build
            time no longer grows with the stage's expression size times ``N`` (the truck's long
            episodes build in seconds instead of minutes), an iteration costs more on small
            problems.
            Default (None): mapped from :data:`MAPPED_FROM` intervals on.
        hold: control blocking, one control for every ``hold`` intervals (an env's
            ``action_hold``): the NLP keeps every grid state, the gap constraints and the path
            constraints of all ``N`` intervals, and has ``N / hold`` controls, so that its
            optimum is the optimum of the env that holds each action ``hold`` plant steps (the
            controls of a solution are one per held action, ``N / hold`` rows).
    """

    method = "shooting"

    def __init__(
        self,
        problem: Problem,
        n_intervals: int | None = None,
        simulator: Simulator | None = None,
        mapped: bool | None = None,
        hold: int = 1,
        **kwargs: Any,
    ):
        from ocp_envs.core.env import check_action_hold

        self._simulator = simulator
        if mapped not in (None, True, False):
            raise ValueError(f"mapped = {mapped!r} must be True, False or None (by the grid size)")
        n = problem.task.n_steps if n_intervals is None else n_intervals
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise ValueError(f"n_intervals = {n!r} must be an integer >= 1")
        self.hold = check_action_hold(hold, n)
        if self.hold > 1 and kwargs.get("solver", "ipopt") == "fatrop":
            raise ValueError("hold > 1 has no uniform stage structure: use solver='ipopt'")
        self.mapped = bool(
            mapped if mapped is not None else (isinstance(n, int) and n >= MAPPED_FROM)
        )
        if self.mapped:
            self.symbolic = ca.MX
        super().__init__(problem, n_intervals, **kwargs)

    def _build(self) -> ca.SX:
        pr, m, b = self.problem, self.problem.model, self.nlp_builder
        N = self.N
        tf = self._final_time()
        sim = self._simulator or default_simulator(m, self.horizon / N)
        if not self.free_time and abs(sim.dt - self.horizon / N) > 1e-12 * self.horizon:
            raise ValueError(f"simulator dt = {sim.dt} != horizon / N = {self.horizon / N}")
        self.simulator = sim
        h = tf / N  # symbolic with a free final time
        # the one-interval map as a Function with the step length as input, built once
        xs, us, ps = ca.SX.sym("x", m.nx), ca.SX.sym("u", m.nu), ca.SX.sym("p", m.np)
        w0, w1 = ca.SX.sym("w0", m.nw), ca.SX.sym("w1", m.nw)
        r0, r1, hs = ca.SX.sym("r0", pr.nr), ca.SX.sym("r1", pr.nr), ca.SX.sym("h")
        integrand = pr.lagrange_fun if pr.task.lagrange is not None else None
        step = ca.Function(
            "step",
            [xs, us, w0, w1, ps, r0, r1, hs],
            list(sim.transition(xs, us, w0, w1, ps, r0, r1, integrand, dt=hs)),
        )
        x_lo, x_hi = m.state_bounds
        u_lo, u_hi = m.control_bounds
        if self.mapped:
            return self._build_mapped(step, h, xs, us, w0, ps, r0)
        p = self._p
        J = 0
        X = b.variable("x", ca.SX.sym("x_0", m.nx), x_lo, x_hi, 0.0)
        for k in range(N):
            w_before, g_before = b.n, len(b.lbg)
            if k % self.hold == 0:  # a new control every `hold` intervals
                U = b.variable("u", ca.SX.sym(f"u_{k // self.hold}", m.nu), u_lo, u_hi, 0.0)
            xn, q = step(
                X,
                U,
                self._w_grid[k],
                self._w_grid[k + 1],
                p,
                self._r_grid[k],
                self._r_grid[k + 1],
                h,
            )
            J += q
            # gap-closing constraint first, then the stage's path constraints (fatrop's order)
            g_path = pr.path_expr(X, U, self._w_grid[k], p, self._r_grid[k], state_bounds=False)
            X = b.variable("x", ca.SX.sym(f"x_{k + 1}", m.nx), x_lo, x_hi, 0.0)
            b.equal(X - xn)  # x_{k+1} - F(x_k, u_k), as fatrop expects
            b.below_zero(g_path)
            if k == 0 and self.hold == 1:
                self._mark_stages(w_before, g_before)
        b.below_zero(pr.path_expr(X, U, self._w_grid[N], p, self._r_grid[N], state_bounds=False))
        b.below_zero(pr.terminal_expr(X, p))
        J += pr.mayer_expr(X, p)
        self._register_final_time()
        return -pr.task.sign * J

    def _build_mapped(self, step, h, xs, us, w0, ps, r0) -> ca.MX:
        """The NLP of :meth:`_build` as one ``map`` of the stage over the grid (``mapped``)."""
        pr, m, b, N = self.problem, self.problem.model, self.nlp_builder, self.N
        x_lo, x_hi = m.state_bounds
        u_lo, u_hi = m.control_bounds
        k = self.hold
        M = N // k  # held controls
        nz = m.nu + k * m.nx
        # the decision variables x_0, (u_0, x_1 .. x_k), (u_1, x_k+1 .. x_2k), ...: one symbol,
        # stage order (a stage: one held control and the k grid states it reaches)
        V = ca.MX.sym("V", m.nx + nz * M)
        b.w.append(V)
        block_lo = np.concatenate([u_lo, np.tile(x_lo, k)])
        block_hi = np.concatenate([u_hi, np.tile(x_hi, k)])
        b.lbw += [*x_lo, *np.tile(block_lo, M)]
        b.ubw += [*x_hi, *np.tile(block_hi, M)]
        b.w0 += [0.0] * V.numel()
        b.slices["x"] = [slice(0, m.nx)] + [
            slice(
                m.nx + (j // k) * nz + m.nu + (j % k) * m.nx,
                m.nx + (j // k) * nz + m.nu + (j % k + 1) * m.nx,
            )
            for j in range(N)
        ]
        b.slices["u"] = [slice(m.nx + j * nz, m.nx + j * nz + m.nu) for j in range(M)]
        b.n = V.numel()
        Z = ca.reshape(V[m.nx :], nz, M)
        Uh = Z[: m.nu, :]
        U = Uh if k == 1 else ca.reshape(ca.repmat(Uh, k, 1), m.nu, N)  # u_j on k intervals
        X = ca.horzcat(V[: m.nx], ca.reshape(Z[m.nu :, :], m.nx, N))
        path = ca.Function(
            "path", [xs, us, w0, ps, r0], [pr.path_expr(xs, us, w0, ps, r0, state_bounds=False)]
        )
        off = m.np
        W = ca.reshape(self.P[off : off + (N + 1) * m.nw], m.nw, N + 1)
        off += (N + 1) * m.nw
        R = ca.reshape(self.P[off : off + (N + 1) * pr.nr], pr.nr, N + 1)
        P = ca.repmat(self._p, 1, N)
        Xn, Q = step.map(N, "thread", 2)(
            X[:, :N], U, W[:, :N], W[:, 1:], P, R[:, :N], R[:, 1:], ca.repmat(h, 1, N)
        )
        G = path.map(N, "thread", 2)(X[:, :N], U, W[:, :N], P, R[:, :N])
        ng = G.shape[0]
        # per stage: the gap x_{k+1} - F(x_k, u_k), then its path constraints (fatrop's order)
        b.g.append(ca.vec(ca.vertcat(X[:, 1:] - Xn, G)))  # rows in grid order
        b.lbg += ([0.0] * m.nx + [-math.inf] * ng) * N
        b.ubg += [0.0] * ((m.nx + ng) * N)
        if k == 1:
            self._stage_w, self._stage_g = nz, m.nx + ng
        b.below_zero(path(X[:, N], U[:, N - 1], W[:, N], self._p, R[:, N]))
        terminal = ca.Function("terminal", [xs, ps], [pr.terminal_expr(xs, ps)])
        b.below_zero(terminal(X[:, N], self._p))
        mayer = ca.Function("mayer", [xs, ps], [pr.mayer_expr(xs, ps)])
        J = ca.sum2(Q) + mayer(X[:, N], self._p)
        self._register_final_time()
        return -pr.task.sign * J

    def _guess(self, x0, p, w, r, u=None):
        """As the base's, with ``u`` one row per held control (``N / hold``) or per interval."""
        if u is not None and self.hold > 1:
            u = np.asarray(u, dtype=float).reshape(-1, self.problem.model.nu)
            if u.shape[0] == self.N // self.hold:
                u = np.repeat(u, self.hold, axis=0)
        return super()._guess(x0, p, w, r, u)

    def guess_from_trajectory(self, xs: np.ndarray, u: np.ndarray) -> np.ndarray:
        """As the base's; with ``hold > 1``, ``u`` has one row per interval (the first of each
        held block is taken) or one per held control."""
        if self.hold == 1:
            return super().guess_from_trajectory(xs, u)
        m = self.problem.model
        xs = np.asarray(xs, dtype=float).reshape(self.N + 1, m.nx)
        u = np.asarray(u, dtype=float).reshape(-1, m.nu)
        if u.shape[0] == self.N:
            u = u[:: self.hold]
        if u.shape[0] != self.N // self.hold:
            raise ValueError(
                f"u has {u.shape[0]} rows; expected {self.N} (intervals) or "
                f"{self.N // self.hold} (held controls)"
            )
        b = self.nlp_builder
        w0 = self.default_guess()
        for j, idx in enumerate(b.index("x")):
            w0[idx] = xs[j]
        for j, idx in enumerate(b.index("u")):
            w0[idx] = u[j]
        return w0

    def stage_length(self) -> tuple[int, int]:
        if self.hold > 1:
            raise ValueError("hold > 1: the stages are not uniform (no shifted warm start)")
        return super().stage_length()


def largest_multipliers(tr: MultipleShooting, sol: Any) -> dict[str, float]:
    """The largest Lagrange multipliers of a multiple-shooting optimum, by the kind of constraint
    the env penalises: ``"path"`` (the state bounds of ``x_1 .. x_N`` and the path constraints at
    the grid points: each an unweighted NLP row, so the env's weight ``rho dt`` must exceed it)
    and ``"terminal"`` (the terminal constraints: ``rho`` must exceed it). Control bounds and the
    fixed initial state are left out (the env clips the controls; ``x_0`` is given)."""
    import numpy as np

    b = tr.nlp_builder
    lam_x = np.abs(np.asarray(sol.raw["lam_x"], dtype=float).ravel())
    lam_g = np.abs(np.asarray(sol.raw["lam_g"], dtype=float).ravel())
    states = b.index("x")[1:].ravel()  # x_1 .. x_N
    inequality = np.flatnonzero(~np.asarray(b.equality, dtype=bool))
    n_term = len(tr.problem.task.terminal_constraints)
    terminal = inequality[len(inequality) - n_term :] if n_term else inequality[:0]
    path = inequality[: len(inequality) - n_term]
    biggest = lambda v: float(v.max()) if v.size else 0.0  # noqa: E731
    return {
        "path": max(biggest(lam_x[states]), biggest(lam_g[path])),
        "terminal": biggest(lam_g[terminal]),
    }
