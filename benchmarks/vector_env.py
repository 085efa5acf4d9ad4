"""Native vector env (ocp_envs/core/vector.py) against Gymnasium's SyncVectorEnv of the same N.

Interleaved rounds (``benchmarks/harness.py``): each round times ``--seconds`` of stepping with
a fixed action after three untimed steps (the compiled map is built before the first round),
and the ratio native / sync is taken per round; in env steps per second (all copies). The
robot (MuJoCo) runs twice: its copies advanced by one ``mujoco.rollout`` call on every core,
and on one thread (``physics_threads=1``), against the same ``SyncVectorEnv``.

Targets: the batch reactor at least 10 M env steps/s at N = 4096 and 50x ``SyncVectorEnv``;
the rig at least 1 M env steps/s; the robot at least 3x ``SyncVectorEnv`` on the machine's
cores.

    .venv/bin/python benchmarks/vector_env.py [--rounds 5] [--seconds 1] [--ppo 16384]

``--ppo STEPS`` (0 skips it): also PPO's wall time (stable-baselines3, ``n_steps`` 256,
batch 64) for STEPS env steps on 16 batch reactors through the native vector env's SB3 adapter
against a ``SubprocVecEnv`` of 16 processes, rounds interleaved, ratio per round.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from harness import Report, Series, interleave, ratio, use_local_cache

import ocp_envs  # noqa: F401

CASES = (
    ("ocp_envs/BatchReactor-v0", {}, 4096),
    ("ocp_envs/HydraulicRigSine-v0", {"duration": 1.0}, 1024),
    ("ocp_envs/TruckRideComfort-v0", {"duration": 1.0, "substeps": 1}, 256),
    ("ocp_envs/ManutecR3MinEnergy-v0", {}, 256),  # MuJoCo: one rollout call on the cores
    ("ocp_envs/ManutecR3MinEnergy-v0", {"physics_threads": 1}, 256),  # ... on one thread
)
THRESHOLDS = {  # issue 14: (env steps/s of the native env, native / sync), 0 for none
    "ocp_envs/BatchReactor-v0": (10e6, 50.0),
    "ocp_envs/HydraulicRigSine-v0": (1e6, 0.0),
    "ocp_envs/ManutecR3MinEnergy-v0": (0.0, 3.0),
}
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
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--ppo", type=int, default=16384, metavar="STEPS", help="0: skip PPO")
    args = ap.parse_args()
    use_local_cache("vector_env")
    rep = Report("vector_env")
    for env_id, kwargs, n in CASES:
        native = gym.make_vec(env_id, n, vectorization_mode="vector_entry_point", **kwargs)
        env_kwargs = {k: v for k, v in kwargs.items() if k not in NATIVE_ONLY}
        sync = gym.make_vec(env_id, n, vectorization_mode="sync", **env_kwargs)
        label = f"{env_id.split('/')[1]} N={n}" + (
            f" {_args(kwargs)}" if _args(kwargs) != "-" else ""
        )
        got = interleave(
            {
                "native": lambda v=native: rate(v, args.seconds),
                "sync": lambda v=sync: rate(v, args.seconds),
            },
            args.rounds,
            warmup=0,
            unit="steps/s",
        )
        rn = rep.add(Series(f"{label}: native", got["native"].values, "steps/s"))
        rs = rep.add(Series(f"{label}: sync", got["sync"].values, "steps/s"))
        r = rep.add(ratio(rn, rs, f"{label}: native / sync"))
        if env_id in THRESHOLDS:
            speed, times = THRESHOLDS[env_id]
            if speed and _args(kwargs) == "-":
                rep.target(f"{label} at least {speed / 1e6:g} M env steps/s", rn, speed)
            if times and _args(kwargs) == "-":
                rep.target(f"{label} at least {times:g}x SyncVectorEnv", r, times)
        native.close()
        sync.close()
    if args.ppo:
        import torch

        torch.set_num_threads(1)
        got = interleave(
            {
                "native": lambda: ppo_seconds(True, args.ppo, 0),
                "subproc": lambda: ppo_seconds(False, args.ppo, 0),
            },
            max(1, args.rounds // 2),
            warmup=0,
        )
        tn = rep.add(
            Series(f"PPO {args.ppo} steps, 16 batch reactors: native", got["native"].values)
        )
        ts = rep.add(
            Series(f"PPO {args.ppo} steps, 16 batch reactors: SubprocVecEnv", got["subproc"].values)
        )
        rep.add(ratio(ts, tn, "PPO wall time: SubprocVecEnv / native"))
    rep.emit()


if __name__ == "__main__":
    main()
