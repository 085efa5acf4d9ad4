"""Native vector env (ocp_envs/core/vector.py) against Gymnasium's SyncVectorEnv of the same N.

Interleaved rounds (native, sync, then sync, native, ...): each round times ``--seconds`` of
stepping with a fixed action after a warm-up (the compiled map is built and cached before),
and the ratio native / sync is taken per round; reported as median (min-max) over rounds, in
env steps per second (all copies), plant steps for held envs alike.

    .venv/bin/python benchmarks/vector_env.py [--rounds 3] [--seconds 2]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import ocp_envs  # noqa: F401

CASES = (
    ("ocp_envs/BatchReactor-v0", {}, 4096),
    ("ocp_envs/HydraulicRigSine-v0", {"duration": 1.0}, 1024),
    ("ocp_envs/TruckRideComfort-v0", {"duration": 1.0, "substeps": 1}, 256),
)


def rate(vec: gym.vector.VectorEnv, seconds: float) -> float:
    """Env steps per second (all copies) of ``vec`` under a fixed action."""
    vec.reset(seed=0)
    a = np.broadcast_to(vec.single_action_space.sample(), vec.action_space.shape).copy()
    for _ in range(3):
        vec.step(a)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        vec.step(a)
        n += 1
    return n * vec.num_envs / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=2.0)
    args = ap.parse_args()
    for env_id, kwargs, n in CASES:
        native = gym.make_vec(env_id, n, vectorization_mode="vector_entry_point", **kwargs)
        sync = gym.make_vec(env_id, n, vectorization_mode="sync", **kwargs)
        rn, rs, ratios = [], [], []
        for r in range(args.rounds):
            order = [(native, rn), (sync, rs)] if r % 2 == 0 else [(sync, rs), (native, rn)]
            for vec, out in order:
                out.append(rate(vec, args.seconds))
            ratios.append(rn[-1] / rs[-1])
        print(
            f"{env_id:32s} N={n:5d}: native {statistics.median(rn) / 1e6:6.2f} M steps/s, "
            f"sync {statistics.median(rs) / 1e6:6.3f} M steps/s; native / sync median "
            f"{statistics.median(ratios):6.1f} (min {min(ratios):.1f}, max {max(ratios):.1f}; "
            f"{args.rounds} rounds of {args.seconds:g} s; jit={native.unwrapped.jit})"
        )
        native.close()
        sync.close()


if __name__ == "__main__":
    main()
