"""Native vector env (ocp_envs/core/vector.py) against Gymnasium's SyncVectorEnv of the same N.

Interleaved rounds (native, sync, then sync, native, ...): each round times ``--seconds`` of
stepping with a fixed action after a warm-up (the compiled map is built and cached before),
and the ratio native / sync is taken per round; reported as median (min-max) over rounds, in
env steps per second (all copies), plant steps for held envs alike.

    .venv/bin/python benchmarks/vector_env.py [--rounds 3] [--seconds 2] [--ppo 16384]

``--ppo STEPS``: also PPO's wall time (stable-baselines3, the batch reactor's YAML settings
but for ``n_envs`` 16) for STEPS env steps on the native vector env's SB3 adapter against a
``SubprocVecEnv`` of 16 processes, rounds interleaved, ratio per round.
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
    ("ocp_envs/ManutecR3MinEnergy-v0", {}, 256),  # MuJoCo: one rollout call on the cores
    ("ocp_envs/ManutecR3MinEnergy-v0", {"physics_threads": 1}, 256),  # ... on one thread
)
NATIVE_ONLY = ("physics_threads",)
"""Arguments of the native vector env, not of the env (the sync one is built without them)."""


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


def ppo_seconds(native: bool, steps: int, seed: int) -> float:
    """Wall time of ``PPO.learn(steps)`` on 16 copies of the batch reactor."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import SubprocVecEnv

    from baselines.rl.training import _make_one, make_training_env

    env_id = "ocp_envs/BatchReactor-v0"
    if native:
        venv = make_training_env(env_id, 16, native=True)
    else:
        venv = SubprocVecEnv([lambda: _make_one(env_id, {}) for _ in range(16)])
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=64, seed=seed, device="cpu")
    t0 = time.perf_counter()
    model.learn(steps)
    wall = time.perf_counter() - t0
    venv.close()
    return wall


def _args(kwargs: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in kwargs.items() if k in NATIVE_ONLY) or "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--ppo", type=int, default=0, metavar="STEPS")
    args = ap.parse_args()
    for env_id, kwargs, n in CASES:
        native = gym.make_vec(env_id, n, vectorization_mode="vector_entry_point", **kwargs)
        env_kwargs = {k: v for k, v in kwargs.items() if k not in NATIVE_ONLY}
        sync = gym.make_vec(env_id, n, vectorization_mode="sync", **env_kwargs)
        rn, rs, ratios = [], [], []
        for r in range(args.rounds):
            order = [(native, rn), (sync, rs)] if r % 2 == 0 else [(sync, rs), (native, rn)]
            for vec, out in order:
                out.append(rate(vec, args.seconds))
            ratios.append(rn[-1] / rs[-1])
        print(
            f"{env_id:32s} {_args(kwargs):18s} N={n:5d}: "
            f"native {statistics.median(rn) / 1e6:6.2f} M steps/s, "
            f"sync {statistics.median(rs) / 1e6:6.3f} M steps/s; native / sync median "
            f"{statistics.median(ratios):6.1f} (min {min(ratios):.1f}, max {max(ratios):.1f}; "
            f"{args.rounds} rounds of {args.seconds:g} s; jit={native.unwrapped.jit})"
        )
        native.close()
        sync.close()
    if args.ppo:
        import torch

        torch.set_num_threads(1)
        tn, ts = [], []
        for r in range(args.rounds):
            for native in (True, False) if r % 2 == 0 else (False, True):
                (tn if native else ts).append(ppo_seconds(native, args.ppo, r))
        ratios = [s / n for n, s in zip(tn, ts, strict=True)]
        print(
            f"PPO {args.ppo} env steps on 16 batch reactors: native {statistics.median(tn):.1f} "
            f"s, SubprocVecEnv {statistics.median(ts):.1f} s; Subproc / native median "
            f"{statistics.median(ratios):.2f} (min {min(ratios):.2f}, max {max(ratios):.2f}; "
            f"{args.rounds} rounds)"
        )


if __name__ == "__main__":
    main()
