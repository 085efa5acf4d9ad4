"""A submitted policy in a worker process or thread: the cost per env step of each deadline.

Anchor: ``ocp-envs evaluate``'s checks with the policy called in this process and no deadline
(``leaderboards.submit._Checked`` over a :class:`leaderboards.sandbox.Adapter`): the evaluation
of a trusted policy object from Python. Ours: the same checks with the policy in a worker thread
(``ThreadRunner``: a policy object with ``step_time_limit``) and in a worker process
(``PolicyWorker``: ``ocp-envs evaluate --policy``, and ``evaluate_policy("module:factory")``),
one pipe round trip per action. Equal work: the same constant policy (``zero`` of
``benchmarks/policy_worker.py`` itself, imported by the worker as ``policy_worker:zero``), the
same env object and episodes (seeds 0, 1, ...) through ``leaderboards.evaluate.run_episode``;
each call returns the wall time per env step, the three interleaved round by round
(``benchmarks/harness.py``) after one untimed warm-up call each; the worker is started once
before the rounds (its start, a fresh interpreter importing the project, is timed separately).

Target: the worker process adds at most 200 us per env step to the in-process evaluation
(a leaderboard env step of the truck or the rig at 1 kHz takes tens of microseconds; a policy's
own step time is measured with the round trip, docs/submitting.md says so).

    .venv/bin/python benchmarks/policy_worker.py [--episodes 200] [--rounds 7]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache

import ocp_envs  # noqa: F401
from leaderboards.evaluate import run_episode
from leaderboards.sandbox import Adapter, PolicySource, PolicyWorker, ThreadRunner
from leaderboards.submit import _Checked

ENV = "ocp_envs/BatchReactor-v0"


def zero(env: gym.Env):
    """The constant policy of every method (also the worker's factory)."""
    a = np.zeros(env.action_space.shape)
    return lambda obs: a


def per_step(env: gym.Env, checked: _Checked, episodes: int) -> float:
    steps = 0
    t0 = time.perf_counter()
    for ep in range(episodes):
        steps += run_episode(env, checked, ep).steps
    return (time.perf_counter() - t0) / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200, help="episodes per call")
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    use_local_cache("policy_worker")
    rep = Report("policy_worker")
    env = gym.make(ENV)
    source = PolicySource("factory", "policy_worker:zero", path=(str(Path(__file__).parent),))
    starts = []
    for _ in range(3):
        t0 = time.perf_counter()
        PolicyWorker(source, ENV, {}, 60.0).close()
        starts.append(time.perf_counter() - t0)
    worker = PolicyWorker(source, ENV, {}, 60.0)
    thread = ThreadRunner(Adapter(zero(env)), 60.0)
    checked = {
        "in process": _Checked(Adapter(zero(env)), "bench", env, ENV, None),
        "thread": _Checked(thread, "bench", env, ENV, 60.0),
        "process": _Checked(worker, "bench", env, ENV, 60.0),
    }
    try:
        got = interleave(
            {k: (lambda c=c: per_step(env, c, args.episodes)) for k, c in checked.items()},
            args.rounds,
            warmup=1,
        )
    finally:
        worker.close()
        thread.close()
    base = rep.add(
        Series("in process, per env step", [v * 1e6 for v in got["in process"].values], "us")
    )
    th = rep.add(
        Series("worker thread, per env step", [v * 1e6 for v in got["thread"].values], "us")
    )
    pr = rep.add(
        Series("worker process, per env step", [v * 1e6 for v in got["process"].values], "us")
    )
    rep.add(ratio(th, base, "worker thread / in process"))
    rep.add(ratio(pr, base, "worker process / in process"))
    added = rep.add(
        Series(
            "worker process, added per env step",
            [p - b for p, b in zip(pr.values, base.values, strict=True)],
            "us",
        )
    )
    rep.add(Series("worker process start (import and build)", starts, "s"))
    rep.target("the worker process adds at most 200 us per env step", added, 200.0, "<=")
    rep.emit()


if __name__ == "__main__":
    sys.exit(main())
