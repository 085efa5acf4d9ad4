"""Evaluation-harness overhead per env step: ``run_episode`` against a bare loop.

Anchor: a bare loop over ``gym.make("ocp_envs/BatchReactor-v0")`` with a constant policy
(``policy.reset``, ``env.reset(seed)``, then ``policy.predict`` and ``env.step`` until the
episode ends); ours: the leaderboard's ``leaderboards.evaluate.run_episode`` on the same env
object with the same policy and seeds, which in addition times every ``predict`` call and
accumulates the constraint violations from ``info``. Equal work: each call runs ``--episodes``
episodes (seeds 0, 1, ...) and returns the wall time per env step; the two are interleaved
round by round (``benchmarks/harness.py``) after one untimed warm-up call each (the env is built
once before, not timed), and the overhead ``harness / bare - 1`` is taken per round. Neither has
an advantage: the same env, policy, seeds and steps.

Target: the harness at most 20 % above the bare env loop per env step (issue 4).

    .venv/bin/python benchmarks/harness_overhead.py [--episodes 2000] [--rounds 7]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache

import ocp_envs  # noqa: F401
from baselines.policies import ConstantPolicy
from leaderboards.evaluate import run_episode


def bare(env: gym.Env, policy: ConstantPolicy, episodes: int) -> float:
    """Seconds per env step of a plain loop over ``episodes`` episodes."""
    steps = 0
    t0 = time.perf_counter()
    for ep in range(episodes):
        policy.reset(ep)
        obs, _ = env.reset(seed=ep)
        done = False
        while not done:
            action, _ = policy.predict(obs, deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            steps += 1
            done = terminated or truncated
    return (time.perf_counter() - t0) / steps


def harness(env: gym.Env, policy: ConstantPolicy, episodes: int) -> float:
    """Seconds per env step of ``run_episode`` over the same episodes."""
    steps = 0
    t0 = time.perf_counter()
    for ep in range(episodes):
        steps += run_episode(env, policy, ep).steps
    return (time.perf_counter() - t0) / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=2000, help="episodes per call")
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    use_local_cache("harness_overhead")
    rep = Report("harness_overhead")
    env = gym.make("ocp_envs/BatchReactor-v0")
    policy = ConstantPolicy(env.action_space, np.array([2.0]))
    got = interleave(
        {
            "bare": lambda: bare(env, policy, args.episodes),
            "harness": lambda: harness(env, policy, args.episodes),
        },
        args.rounds,
        warmup=1,
    )
    b = rep.add(Series("bare loop, per env step", [v * 1e6 for v in got["bare"].values], "us"))
    h = rep.add(Series("run_episode, per env step", [v * 1e6 for v in got["harness"].values], "us"))
    r = ratio(h, b, "run_episode / bare loop")
    over = rep.add(Series("harness overhead", [100 * (v - 1) for v in r.values], "%"))
    rep.target("the harness at most 20 % above the bare env loop (issue 4)", over, 20.0, "<=")
    rep.emit()


if __name__ == "__main__":
    main()
