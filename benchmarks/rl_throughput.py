"""PPO training throughput: the project's training set-up on BatchReactor-v0 against SB3.

Ours: :func:`baselines.rl.train` on ``ocp_envs/BatchReactor-v0`` with the hyperparameters of its
entry in ``hyperparams/ppo.yml`` (its ``n_envs`` copies, ``RescaleAction``, ``Monitor``,
``DummyVecEnv``, ``VecNormalize`` of the observations, the objective-recording callback), with
TensorBoard off and on, and with the sbx (JAX) backend (``train(..., backend="sbx")``; skipped,
saying so, where sbx is not installed). Anchor: plain stable-baselines3 PPO on ``Pendulum-v1``
(``Monitor`` + ``DummyVecEnv`` + ``VecNormalize`` of the observations, as ``make_vec_env``
builds it) with the same PPO arguments, the same policy network and the same ``n_envs``. Equal
work: every call trains a fresh model for ``--steps`` env steps (seed = the round) and returns
env steps per second of ``model.learn`` alone (set-up and saving excluded for all); torch and
JAX each run on one CPU thread. Each method first trains once for 1024 env steps, untimed
(imports, CasADi's and torch's first calls); then the methods are interleaved round by round
(``benchmarks/harness.py``) and the ratios ours / anchor, TensorBoard on / off and sbx / SB3
(both through ``train``) are taken per round. sbx compiles the functions of every fresh agent
inside ``learn`` (they are not reused across agents), so its rate includes that compilation,
as every training run pays it (the second-half rates of ``benchmarks/rl_backends.py`` exclude
it). Ours has no advantage over the anchor: the same library, arguments and threads; its env
differs (the batch reactor, not the pendulum), which is the point: the ratio says what our env
and training stack cost against a standard Gymnasium task. ``--profile`` adds a breakdown of
where one run's time goes (rollout collection: env steps and policy forward passes; the
gradient updates).

Target: at least 1500 env steps/s of PPO training on BatchReactor-v0 with ``train`` (SB3,
TensorBoard off; issue 4).

    .venv/bin/python benchmarks/rl_throughput.py [--steps 8192] [--rounds 5] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import importlib
import importlib.util
import pstats
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import torch
from harness import CallCount, Report, Series, interleave, ratio, use_local_cache
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

import ocp_envs  # noqa: F401
from baselines.rl import load_hyperparams, train

rl_train = importlib.import_module("baselines.rl.training")

ENV_ID = "ocp_envs/BatchReactor-v0"
ANCHOR_ID = "Pendulum-v1"
TARGET = 1500.0
"""Env steps/s of PPO training on BatchReactor-v0 (issue 4)."""
WARMUP_STEPS = 1024


def ours(steps: int, seed: int, tensorboard: bool, backend: str = "sb3") -> float:
    """Env steps/s of ``train``'s ``model.learn`` (its own clock)."""
    with tempfile.TemporaryDirectory() as d:
        res = train(
            ENV_ID,
            "ppo",
            seed,
            timesteps=steps,
            out_dir=Path(d),
            tensorboard=tensorboard,
            backend=backend,
        )
    return res.env_steps / res.wall_seconds


def anchor_model(seed: int) -> PPO:
    hp = load_hyperparams("ppo", ENV_ID)
    venv = make_vec_env(ANCHOR_ID, n_envs=hp.get("n_envs", 1), seed=seed)
    nk = rl_train.normalize_kwargs(hp.get("normalize", False))
    if nk is not None:
        venv = VecNormalize(venv, **nk)
    kwargs = rl_train.algorithm_kwargs("ppo", hp, 1, "ppo.yml")
    return PPO(hp["policy"], venv, seed=seed, device="cpu", verbose=0, **kwargs)


def anchor(steps: int, seed: int) -> float:
    """Env steps/s of plain SB3 PPO's ``model.learn`` on the anchor env."""
    model = anchor_model(seed)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    model.get_env().close()
    return model.num_timesteps / wall


def breakdown(label: str, env_step: str, run) -> None:
    """cProfile one run; print the shares of the rollout (env, policy) and of the updates."""
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    run()
    prof.disable()
    total = time.perf_counter() - t0
    st = pstats.Stats(prof)
    cum: dict[str, float] = {}
    for (file, _, func), (_, _, _, ct, _) in st.stats.items():  # type: ignore[attr-defined]
        key = f"{Path(file).parent.name}/{Path(file).name}:{func}"
        cum[key] = max(cum.get(key, 0.0), ct)

    def get(*keys: str) -> float:
        return sum(cum.get(k, 0.0) for k in keys)

    learn = get("common/on_policy_algorithm.py:learn")
    rollout = get("common/on_policy_algorithm.py:collect_rollouts")
    update = get("ppo/ppo.py:train")
    env = get("vec_env/dummy_vec_env.py:step_wait")
    raw_env = get(env_step)
    forward = get("common/policies.py:forward")
    print(
        f"  {label}: learn {learn:.2f} s profiled ({total:.2f} s wall with profiler) = "
        f"rollouts {rollout:.2f} s [vec-env step {env:.2f} s, of which the env's own step "
        f"{raw_env:.2f} s; policy forward {forward:.2f} s] + PPO updates {update:.2f} s"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=8192, help="env steps per training run")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--profile", action="store_true")
    args = ap.parse_args()
    use_local_cache("rl_throughput")
    rep = Report("rl_throughput")
    torch.set_num_threads(1)  # the anchor as train() runs torch
    has_sbx = importlib.util.find_spec("sbx") is not None

    seeds = CallCount()
    methods = {
        "anchor": lambda: anchor(args.steps, seeds("anchor")),
        "ours": lambda: ours(args.steps, seeds("ours"), tensorboard=False),
        "ours-tb": lambda: ours(args.steps, seeds("ours-tb"), tensorboard=True),
    }
    if has_sbx:
        methods["ours-sbx"] = lambda: ours(args.steps, seeds("ours-sbx"), False, "sbx")
    else:
        print("sbx is not installed (pip install 'ocp-envs[jax]'): the sbx backend is skipped")
    # untimed warm-up, the same for every method
    anchor(WARMUP_STEPS, 0)
    ours(WARMUP_STEPS, 0, False)
    ours(WARMUP_STEPS, 0, True)
    if has_sbx:
        ours(WARMUP_STEPS, 0, False, "sbx")
    seeds.n.clear()
    got = interleave(methods, args.rounds, warmup=0, unit="steps/s")

    hp = load_hyperparams("ppo", ENV_ID)
    print(
        f"PPO, {args.steps} env steps per run, {args.rounds} rounds (n_envs={hp['n_envs']}, "
        f"n_steps={hp['n_steps']}, batch_size={hp['batch_size']}, n_epochs={hp['n_epochs']}, "
        f"one CPU thread; gymnasium {gym.__version__}, torch {torch.__version__})",
        flush=True,
    )
    sa = rep.add(Series(f"SB3 PPO on {ANCHOR_ID} (anchor)", got["anchor"].values, "steps/s"))
    so = rep.add(Series("ours, train(), SB3, no TensorBoard", got["ours"].values, "steps/s"))
    st = rep.add(Series("ours, train(), SB3, TensorBoard", got["ours-tb"].values, "steps/s"))
    rep.add(ratio(so, sa, "ours / anchor"))
    rep.add(ratio(st, so, "TensorBoard on / off"))
    rep.target(f"at least {TARGET:.0f} env steps/s on BatchReactor-v0 (issue 4)", so, TARGET)
    if has_sbx:
        sx = rep.add(
            Series("ours, train(), sbx, no TensorBoard", got["ours-sbx"].values, "steps/s")
        )
        rep.add(ratio(sx, so, "train(): sbx / SB3"))
    else:
        rep.note("sbx not installed: the sbx backend was not measured")
    rep.note(
        f"the anchor trains on {ANCHOR_ID}, ours on BatchReactor-v0, with the same PPO "
        "arguments, network and n_envs"
    )
    if args.profile:
        print("where the time goes (cProfile, one run each; cumulative times):")
        with tempfile.TemporaryDirectory() as d:
            breakdown(
                "ours on BatchReactor-v0",
                "core/env.py:step",
                lambda: train(
                    ENV_ID, "ppo", 0, timesteps=args.steps, out_dir=Path(d), tensorboard=False
                ),
            )
        model = anchor_model(0)
        breakdown(
            f"SB3 on {ANCHOR_ID}",
            "classic_control/pendulum.py:step",
            lambda: model.learn(total_timesteps=args.steps),
        )
    rep.emit()


if __name__ == "__main__":
    main()
