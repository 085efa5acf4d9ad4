"""The leaderboard's entries: every controller that is scored, and how to build it for an env.

An entry is built per (env, training seed) inside a job. Learned entries (``ppo``, ``sac``,
``td3``) train first, with the budget of the sweep (``quick`` or ``full``, from the YAML
hyperparameter files of :mod:`baselines.rl`), on three training seeds; the others are built
once (training seed 0).

| entry | kind | what |
|---|---|---|
| ``certified-optimum`` | reference | the certified optimal controls replayed open loop (on |
| | | the robustness split: the nominal optimum replayed on the perturbed plants) |
| ``nmpc`` | controller | shrinking-horizon NMPC on the env's map, nominal model, observed state |
| ``nmpc-ekf`` | controller | the same with an EKF that also estimates the parameters |
| ``cmsc-open-loop`` | reference | the CMSC optimum replayed open loop |
| ``ppo``, ``sac``, ``td3`` | learned | stable-baselines3 agents |
| ``constant`` | floor | the middle of the action bounds every step |
| ``zero`` | floor | the action nearest 0 every step |
| ``random`` | floor | uniform random actions (the score's 0) |
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

RL_ALGOS = ("ppo", "sac", "td3")
RL_SEEDS = (0, 1, 2)


@dataclass
class Built:
    """A policy ready to evaluate, with what it cost to make."""

    policy: Any
    train_env_steps: int | None = None
    train_seconds: float | None = None
    curve: list[tuple[int, float]] = field(default_factory=list)
    config: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Context:
    env: gym.Env
    env_id: str
    train_seed: int
    budget: str
    work_dir: Path
    reference_controls: np.ndarray


@dataclass(frozen=True)
class Entry:
    name: str
    kind: str  # reference | controller | learned | floor
    build: Callable[[Context], Built]
    seeds: tuple[int, ...] = (0,)
    description: str = ""


def _certified(ctx: Context) -> Built:
    from baselines.simple import OpenLoopPolicy

    return Built(
        OpenLoopPolicy(ctx.reference_controls, "certified-optimum"),
        config={"controls": "certified reference (multiple shooting, env's map)"},
    )


def _nmpc(ctx: Context) -> Built:
    from baselines.nmpc import NMPC

    c = NMPC(ctx.env.unwrapped.problem, solver="ipopt")
    c.prepare()  # build every horizon's transcription now: step times are solve times
    c.name = "nmpc"
    return Built(c, config={"transcription": "shooting", "horizon": "shrinking", "solver": "ipopt"})


def _nmpc_ekf(ctx: Context) -> Built:
    from baselines.ekf import ExtendedKalmanFilter
    from baselines.nmpc import NMPC

    pr = ctx.env.unwrapped.problem
    m = pr.model
    # measurement noise: the task's, else a small floor so that R is positive definite
    r = [max(pr.task.measurement_noise_std.get(n, 0.0), 1e-3) for n in m.output_names]
    # prior spread of the parameters: 20 % uniform, the robustness split's perturbation
    std0 = [0.2 / np.sqrt(3.0) * abs(v) for v in pr.p]
    ekf = ExtendedKalmanFilter(
        pr,
        Q=1e-5,
        R=r,
        P0=1e-4,
        augment=m.parameter_names,
        augment_std=1e-3,
        augment_std0=std0,
    )
    c = NMPC(pr, estimator=ekf, use_estimated_parameters=True)
    c.prepare()
    c.name = "nmpc-ekf"
    return Built(c, config={"estimator": "EKF, all parameters augmented", "Q": 1e-5, "R": r})


def _cmsc_open_loop(ctx: Context) -> Built:
    from baselines.cmsc import CMSC
    from baselines.simple import OpenLoopPolicy

    sol = CMSC(ctx.env.unwrapped.problem, elements=4).solve()
    if not sol.success:
        raise RuntimeError(f"CMSC failed on {ctx.env_id}: {sol.message}")
    return Built(
        OpenLoopPolicy(sol.u, "cmsc-open-loop"),
        config={"method": sol.method, "iterations": sol.iterations},
    )


def _constant(ctx: Context) -> Built:
    from baselines.simple import ConstantPolicy

    p = ConstantPolicy(ctx.env.action_space)
    p.name = "constant"
    return Built(p, config={"action": p.action.tolist()})


def _zero(ctx: Context) -> Built:
    from baselines.simple import ConstantPolicy

    space = ctx.env.action_space
    p = ConstantPolicy(space, np.clip(np.zeros(space.shape), space.low, space.high))
    p.name = "zero"
    return Built(p, config={"action": p.action.tolist()})


def _random(ctx: Context) -> Built:
    from baselines.simple import RandomPolicy

    return Built(RandomPolicy(ctx.env.action_space, seed=ctx.train_seed), config={"seed": 0})


def _learned(algo: str) -> Callable[[Context], Built]:
    def build(ctx: Context) -> Built:
        from baselines.rl import RLPolicy, train

        out = ctx.work_dir / "models" / ctx.env_id.replace("/", "__") / f"{algo}-{ctx.train_seed}"
        res = train(ctx.env_id, algo, ctx.train_seed, out_dir=out, budget=ctx.budget)
        policy = RLPolicy(out)
        policy.name = algo
        curve = [(int(c[0]), float(c[2])) for c in res.learning_curve]
        return Built(
            policy,
            res.env_steps,
            res.wall_seconds,
            curve,
            {"algo": algo, "model": str(res.model_path), "budget": ctx.budget},
        )

    return build


ENTRIES: dict[str, Entry] = {
    e.name: e
    for e in (
        Entry("certified-optimum", "reference", _certified),
        Entry("nmpc", "controller", _nmpc),
        Entry("nmpc-ekf", "controller", _nmpc_ekf),
        Entry("cmsc-open-loop", "reference", _cmsc_open_loop),
        *(Entry(a, "learned", _learned(a), RL_SEEDS) for a in RL_ALGOS),
        Entry("constant", "floor", _constant),
        Entry("zero", "floor", _zero),
        Entry("random", "floor", _random),
    )
}


def get_entry(name: str) -> Entry:
    try:
        return ENTRIES[name]
    except KeyError:
        raise ValueError(
            f"unknown entry or algorithm {name!r}; known: {', '.join(ENTRIES)}"
        ) from None
