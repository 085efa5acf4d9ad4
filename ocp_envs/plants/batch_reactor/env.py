"""``ocp_envs/BatchReactor-v0``."""

from __future__ import annotations

from collections.abc import Sequence

from ocp_envs.core.env import OCPEnv
from ocp_envs.core.task import Problem
from ocp_envs.core.validation import check_int, check_number, real_number
from ocp_envs.plants.batch_reactor.model import batch_reactor_model
from ocp_envs.plants.batch_reactor.tasks import max_yield_task


class BatchReactorEnv(OCPEnv):
    """Maximise the yield of B in a batch reactor with parallel reactions A -> B, A -> C.

    ## Description
    The classic batch-reactor optimal-control problem (docs/models/batch_reactor.md; seed 000, after
    Cuthrell and Biegler 1989). Two parallel reactions consume A: the wanted A -> B with rate
    ``p1 u`` and the unwanted A -> C with rate ``p2 u^2``. A high ``u`` converts A quickly but
    wastes it on C; the optimal control starts near ``u = 0.74`` and rises to the bound ``u = 5``
    at the end::

        dx1/dt = -(p1 u + p2 u^2) x1,   dx2/dt = p1 u x1,   x(0) = (1, 0),   tf = 1

    The control is piecewise constant on ``n_steps`` equal intervals and the plant is simulated
    exactly (closed-form solution per interval), so the env's optimum is the ``n_steps``-interval
    optimum of docs/models/batch_reactor.md §Reference values. All quantities are dimensionless:
    concentrations relative to the initial concentration of A, time in units of the batch duration.

    ## Action Space
    ``Box(0.0, 5.0, (1,), float64)``

    | Num | Action | Min | Max | Unit |
    |-----|--------|-----|-----|------|
    | 0   | reaction-rate control ``u`` | 0 | 5 | 1 (dimensionless) |

    Actions outside the bounds are clipped; ``info["action_clipped"]`` and
    ``info["action_violation"]`` report it. NaN or infinite actions raise ``ValueError``.

    ## Observation Space
    ``Box([0, 0, 0], [1, 1, 1], (3,), float64)``

    | Num | Observation | Min | Max | Unit |
    |-----|-------------|-----|-----|------|
    | 0   | ``x1``, concentration of A (measured) | 0 | 1 | 1 |
    | 1   | ``x2``, concentration of B (measured) | 0 | 1 | 1 |
    | 2   | time ``t`` | 0 | 1 | batch time |

    With ``measurement_noise > 0`` the concentrations carry additive Gaussian noise, clipped to
    the sensor range [0, 1]; the true state is ``env.unwrapped.state``.

    ## Rewards
    The increase of ``x2`` over the step, so the undiscounted return of an episode is
    ``J = x2(tf) - x2(0)``, which is the task objective ``x2(tf)`` for the default ``x2(0) = 0``.
    The state bounds ``0 <= x1, x2 <= 1`` are path constraints in the reward's exact l1 penalty
    (``rho`` = 10 per unit s, ``constraint_penalty=``; the dynamics never leave the bounds, so
    the return is the yield on every episode): no shaping. ``info["objective"]`` carries
    ``x2(t)`` (the objective so far), ``info["l1_violation"]`` the penalised violation.

    ## Starting State
    ``x(0) = initial_state`` (default ``(1, 0)``), plus Gaussian noise of standard deviation
    ``initial_state_std`` clipped to [0, 1] when that is > 0. With
    ``parameter_perturbation = a > 0`` each episode draws ``p_i <- p_i (1 + d_i)``,
    ``d_i ~ U(-a, a)``; ``info["parameters"]`` of ``reset`` gives the episode's values.

    ## Episode End
    Terminated after ``n_steps`` steps (at ``t = tf = 1``). There is no truncation: the horizon is
    part of the problem and the time is observed.

    ## Arguments
    ```python
    gym.make("ocp_envs/BatchReactor-v0", n_steps=20, p1=1.0, p2=0.5, initial_state=(1.0, 0.0),
             measurement_noise=0.0, parameter_perturbation=0.0, initial_state_std=0.0)
    ```

    | Argument | Default | Allowed | Meaning |
    |----------|---------|---------|---------|
    | ``n_steps`` | 20 | integer 1 ... 100000 | control intervals on [0, 1] |
    | ``p1`` | 1.0 | > 0 | rate coefficient of A -> B |
    | ``p2`` | 0.5 | >= 0 | rate coefficient of A -> C |
    | ``initial_state`` | (1, 0) | each in [0, 1] | ``(x1(0), x2(0))`` |
    | ``measurement_noise`` | 0 | [0, 1] | std of the measurement noise on ``x1``, ``x2`` |
    | ``parameter_perturbation`` | 0 | [0, 1) | relative half-width of the ``p`` perturbation |
    | ``initial_state_std`` | 0 | [0, 1] | std of the Gaussian spread of ``x(0)`` |
    | ``render_mode`` | None | None, ``"rgb_array"`` | plot of the episode: ``x1``, ``x2``, ``u`` |
    | ``constraint_penalty`` | 10 | [0, 1e12] | ``rho`` of the state bounds' exact penalty |

    ## Reference values
    For the nominal parameters (docs/models/batch_reactor.md §Reference values; [V]:
    shooting with the closed form):
    ``J*`` with ``n_steps`` piecewise-constant controls: N = 20: 0.5732976, N = 50: 0.5735005,
    N = 100: 0.5735342, N = 200: 0.5735423, N = 400: 0.5735444. The continuous-control optimum
    0.5735450575 is an upper bound for every N.

    ## Version History
    - v0: initial release.
    """

    def __init__(
        self,
        n_steps: int = 20,
        p1: float = 1.0,
        p2: float = 0.5,
        initial_state: Sequence[float] = (1.0, 0.0),
        measurement_noise: float = 0.0,
        parameter_perturbation: float = 0.0,
        initial_state_std: float = 0.0,
        render_mode: str | None = None,
        constraint_penalty: float | None = None,
    ):
        n_steps = check_int("n_steps", n_steps, 1, 100000)
        noise = check_number("measurement_noise", measurement_noise, 0.0, 1.0)
        spread = check_number("initial_state_std", initial_state_std, 0.0, 1.0)
        pert = check_number(
            "parameter_perturbation", parameter_perturbation, 0.0, 1.0, high_open=True
        )
        try:
            x0 = [real_number(v) for v in initial_state]
        except TypeError:
            x0 = [None]
        if None in x0:  # strings, booleans and complex numbers are refused, not coerced
            raise ValueError(
                f"initial_state = {initial_state!r} must be two numbers (x1(0), x2(0))"
            )
        model = batch_reactor_model()
        task = max_yield_task(
            model,
            n_steps=n_steps,
            initial_state=x0,
            measurement_noise=noise,
            parameter_perturbation=pert,
            initial_state_std=spread,
        )
        problem = Problem(model, task, model.default_parameters(p1=p1, p2=p2))
        super().__init__(problem, render_mode=render_mode, constraint_penalty=constraint_penalty)
