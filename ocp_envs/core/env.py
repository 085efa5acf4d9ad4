"""The generic Gymnasium env built from (model, task, simulator), reused by every ODE plant.

The project-wide contract (README, "The env contract") that every env keeps:

- ``env.unwrapped.problem``: the :class:`~ocp_envs.core.task.Problem` (model, task, nominal
  parameters) that the optimisers consume;
- ``env.unwrapped.state``: the true plant state, a float64 copy in model order (names and units
  on ``problem.model.states``);
- ``env.unwrapped.parameters``: the true parameters of the current episode (perturbed ones too);
- ``info["objective"]``: the task objective accumulated so far, ``phi(x(t)) + int_0^t L dt``, in
  the task's own sense, so that ``sum(rewards) == sign * (info["objective"] - phi(x(0)))``;
- ``info["constraints"]``: signed constraint values by name, ``g <= 0`` satisfied. Path
  constraints are evaluated at the state reached by the step; terminal constraints, whose names
  start with ``terminal:``, at the current state (they count at the final step only).

Every step's ``info`` also carries ``time``, ``action_clipped`` and ``action_violation`` (the
largest distance of the requested action outside its bounds; the applied action is clipped).
Non-finite actions raise ``ValueError``.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from ocp_envs.core.fastfun import FastFunction
from ocp_envs.core.model import ParameterSet
from ocp_envs.core.simulator import Simulator, default_simulator
from ocp_envs.core.task import Problem


class SimulationError(RuntimeError):
    """The simulated plant left the domain where the model is valid (a non-finite state)."""


class OCPEnv(gym.Env[np.ndarray, np.ndarray]):
    """A finite-horizon optimal-control task as a Gymnasium env.

    Observation: the model outputs (with the task's measurement noise, clipped to the sensor range
    given by the output bounds), then the time ``t`` if the task observes it. Action: the controls,
    bounded by the model's control bounds. Reward: ``sign * (J_{k+1} - J_k)``, the increase of the
    task objective over the step (``sign`` = +1 when maximised, -1 when minimised). The episode
    terminates after ``n_steps`` steps: the horizon is part of the problem and ``t`` is in the
    observation, so that end is terminal, not a truncation.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [], "render_fps": 10}

    def __init__(
        self,
        problem: Problem,
        simulator: Simulator | None = None,
        render_mode: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode = {render_mode!r} is not supported; "
                f"allowed: {self.metadata['render_modes'] or 'none (None only)'}"
            )
        self.render_mode = render_mode
        self.problem = problem
        model, task = problem.model, problem.task
        self.simulator = simulator or default_simulator(model, task.dt)
        if abs(self.simulator.dt - task.dt) > 1e-12 * task.dt:
            raise ValueError(f"simulator dt = {self.simulator.dt} != task dt = {task.dt}")

        # ---- spaces -------------------------------------------------------------------------
        u_lo, u_hi = model.control_bounds
        self._u_lo, self._u_hi = u_lo, u_hi
        self.action_space = gym.spaces.Box(u_lo, u_hi, dtype=np.float64)
        y_lo, y_hi = model.output_bounds
        if task.observe_time:
            y_lo, y_hi = np.append(y_lo, 0.0), np.append(y_hi, task.horizon)
        self._y_lo, self._y_hi = y_lo[: model.ny], y_hi[: model.ny]
        self.observation_space = gym.spaces.Box(y_lo, y_hi, dtype=np.float64)

        # ---- compiled step: simulator + objective increment + constraints + outputs ------------
        self._step_fn = FastFunction(self._build_step_function())
        self._init_fn = FastFunction(self._build_init_function())
        self._noise_std = np.array(
            [task.measurement_noise_std.get(n, 0.0) for n in model.output_names]
        )
        self._noisy = bool(np.any(self._noise_std > 0))
        self._x0_std = np.array([task.initial_state_std.get(n, 0.0) for n in model.state_names])
        perturbed = task.perturbed if task.perturbed is not None else model.parameter_names
        self._perturbed_mask = np.array([n in perturbed for n in model.parameter_names])
        self._path_names = task.path_constraint_names
        self._term_names = tuple(f"terminal:{n}" for n in task.terminal_constraint_names)
        self._zero_u = np.clip(np.zeros(model.nu), u_lo, u_hi)
        self._empty = np.zeros(0)

        # episode state (set by reset)
        self._x = problem.x0.copy()
        self._p = problem.p.copy()
        self.parameters: ParameterSet = problem.parameters
        self._k = 0
        self._J = math.nan
        self._phi0 = math.nan
        self._signal = None
        self._w0 = self._empty
        self._r0 = self._empty
        self._needs_reset = True
        self._noise_rng: np.random.Generator | None = None

    # ---- construction helpers -------------------------------------------------------------------
    def _build_step_function(self):
        import casadi as ca

        pr = self.problem
        m = pr.model
        integrand = pr.lagrange_fun if pr.task.lagrange is not None else None
        w0, w1 = ca.SX.sym("w0", m.nw), ca.SX.sym("w1", m.nw)
        r0, r1 = ca.SX.sym("r0", pr.nr), ca.SX.sym("r1", pr.nr)
        xn, q = self.simulator.transition(m.x, m.u, w0, w1, m.p, r0, r1, integrand)
        dj = pr.mayer_expr(xn, m.p) - pr.mayer_expr(m.x, m.p) + q
        g_path = pr.path_expr(xn, m.u, w1, m.p, r1)
        g_term = pr.terminal_expr(xn, m.p)
        y = m.output_expr(xn, m.u, m.p)
        return ca.Function(
            f"{m.name}_env_step",
            [m.x, m.u, w0, w1, m.p, r0, r1],
            [xn, dj, g_path, g_term, y],
            ["x", "u", "w0", "w1", "p", "r0", "r1"],
            ["x_next", "dJ", "g_path", "g_terminal", "y"],
        )

    def _build_init_function(self):
        import casadi as ca

        pr = self.problem
        m = pr.model
        w, r = ca.SX.sym("w", m.nw), ca.SX.sym("r", pr.nr)
        return ca.Function(
            f"{m.name}_env_init",
            [m.x, m.u, w, m.p, r],
            [
                pr.mayer_expr(m.x, m.p),
                pr.path_expr(m.x, m.u, w, m.p, r),
                pr.terminal_expr(m.x, m.p),
                m.output_expr(m.x, m.u, m.p),
            ],
            ["x", "u", "w", "p", "r"],
            ["phi", "g_path", "g_terminal", "y"],
        )

    # ---- public contract ---------------------------------------------------------------------
    @property
    def state(self) -> np.ndarray:
        """The true plant state (a copy), in model order."""
        return self._x.copy()

    @property
    def time(self) -> float:
        """Current time ``t_k`` (model time unit)."""
        task = self.problem.task
        return min(task.horizon * self._k / task.n_steps, task.horizon)

    @property
    def step_index(self) -> int:
        return self._k

    # ---- Gymnasium API ---------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode. ``seed`` fixes every random draw of the episode.

        Independent streams are spawned for the parameter perturbation, the initial state, the
        signals and the measurement noise, so that e.g. the perturbed plant of a seed does not
        depend on whether noise is switched on.

        ``options`` may hold ``initial_state`` (array in model order) and ``parameters``
        (mapping of parameter values) to override this episode's draw.
        """
        super().reset(seed=seed)
        pr, task, model = self.problem, self.problem.task, self.problem.model
        streams = [
            np.random.Generator(np.random.PCG64(s))
            for s in np.random.SeedSequence(
                self.np_random.integers(0, 2**63, size=4).tolist()
            ).spawn(4)
        ]
        rng_p, rng_x0, rng_sig, self._noise_rng = streams
        options = dict(options or {})
        unknown = set(options) - {"initial_state", "parameters"}
        if unknown:
            raise ValueError(
                f"unknown reset options {sorted(unknown)}; allowed: 'initial_state', 'parameters'"
            )

        # parameters
        params = pr.parameters
        if task.parameter_perturbation > 0:
            a = task.parameter_perturbation
            d = rng_p.uniform(-a, a, size=model.np) * self._perturbed_mask
            params = params.replace(
                **{n: v * (1 + di) for (n, v), di in zip(params.items(), d, strict=True)}
            )
        if "parameters" in options:
            params = params.replace(**options["parameters"])
        self.parameters = params
        self._p = params.as_array().copy()

        # initial state
        x_lo, x_hi = model.state_bounds
        x0 = pr.x0
        if np.any(self._x0_std > 0):
            x0 = np.clip(x0 + self._x0_std * rng_x0.standard_normal(model.nx), x_lo, x_hi)
        if "initial_state" in options:
            x0 = np.asarray(options["initial_state"], dtype=float)
            if x0.shape != (model.nx,) or not np.all(np.isfinite(x0)):
                raise ValueError(
                    f"options['initial_state'] = {options['initial_state']!r} must be "
                    f"{model.nx} finite numbers ({', '.join(model.state_names)})"
                )
            if np.any(x0 < x_lo) or np.any(x0 > x_hi):
                raise ValueError(
                    f"options['initial_state'] = {x0.tolist()} is outside the state bounds "
                    f"[{x_lo.tolist()}, {x_hi.tolist()}]"
                )
        self._x = np.array(x0, dtype=float)
        self._k = 0

        # signals
        if task.signals is not None:
            self._signal = task.signals(rng_sig)
            w, r = self._signal(0.0)
            self._w0, self._r0 = np.asarray(w, dtype=float), np.asarray(r, dtype=float)
        phi, g_path, g_term, y = self._init_fn(self._x, self._zero_u, self._w0, self._p, self._r0)
        self._phi0 = self._J = float(phi[0])
        self._needs_reset = False
        info = {
            "objective": self._J,
            "constraints": self._constraint_dict(g_path, g_term),
            "time": 0.0,
            "parameters": dict(params),
            "initial_state": self._x.copy(),
        }
        return self._observe(y, 0.0), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise RuntimeError(
                "step() called on a finished or never-started episode; call reset() first"
            )
        u = np.asarray(action, dtype=np.float64)
        if u.shape != self._u_lo.shape:
            if u.size == self._u_lo.size:
                u = u.reshape(self._u_lo.shape)
            else:
                raise ValueError(
                    f"action {action!r} has shape {np.shape(action)}, expected {self._u_lo.shape}"
                )
        if not np.isfinite(u).all():
            raise ValueError(
                f"action {action!r} is not finite; allowed range "
                f"[{self._u_lo.tolist()}, {self._u_hi.tolist()}]"
            )
        uc = np.minimum(np.maximum(u, self._u_lo), self._u_hi)
        violation = float(np.max(np.abs(u - uc)))

        task = self.problem.task
        k1 = self._k + 1
        t1 = min(task.horizon * k1 / task.n_steps, task.horizon)
        if self._signal is not None:
            w1, r1 = self._signal(t1)
            w1, r1 = np.asarray(w1, dtype=float), np.asarray(r1, dtype=float)
        else:
            w1 = r1 = self._empty
        xn, dj, g_path, g_term, y = self._step_fn(self._x, uc, self._w0, w1, self._p, self._r0, r1)
        if not math.isfinite(xn.sum()):
            self._needs_reset = True
            raise SimulationError(
                f"non-finite state {xn.tolist()} after step {k1} (t = {t1:g}) from state "
                f"{self._x.tolist()} with control {uc.tolist()}"
            )
        self._x = xn.copy()
        self._w0, self._r0 = w1, r1
        self._k = k1
        d = float(dj[0])
        self._J += d
        terminated = k1 >= task.n_steps
        self._needs_reset = terminated
        info = {
            "objective": self._J,
            "constraints": self._constraint_dict(g_path, g_term),
            "time": t1,
            "action_clipped": violation > 0.0,
            "action_violation": violation,
        }
        return self._observe(y, t1), task.sign * d, terminated, False, info

    # ---- helpers -----------------------------------------------------------------------------
    def _constraint_dict(self, g_path: np.ndarray, g_term: np.ndarray) -> dict[str, float]:
        out = dict(zip(self._path_names, g_path.tolist(), strict=True))
        out.update(zip(self._term_names, g_term.tolist(), strict=True))
        return out

    def _observe(self, y: np.ndarray, t: float) -> np.ndarray:
        if self._noisy:
            y = y + self._noise_std * self._noise_rng.standard_normal(y.shape[0])
        y = np.minimum(np.maximum(y, self._y_lo), self._y_hi)
        if self.problem.task.observe_time:
            return np.append(y, t)
        return y.copy()
