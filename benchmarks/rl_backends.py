"""RL training speed: stable-baselines3 (torch) against sbx (JAX) for the same algorithms and
settings, in one run (issue 12, item 1).

For each algorithm and env, rounds alternate the two backends (the order swapping every round);
each round trains a fresh agent for ``--steps`` env steps (SAC / TD3: one gradient step per env
step after 100 random steps; PPO: ``n_steps`` 1024, 10 epochs of minibatches of 64, the libraries'
defaults) and times ``learn`` alone. The first round of each backend is a warm-up (JAX compiles
its update functions then) and is not counted. Reported: env steps per second, median over the
counted rounds, and the ratio sbx / SB3 per round, median (min-max). Default networks of each
library (both 256-256 for SAC / TD3, 64-64 for PPO).

    python benchmarks/rl_backends.py [--algos sac,td3,ppo] [--envs Pendulum-v1,...]
        [--steps 2000] [--ppo-steps 8192] [--rounds 4]

``--to-plateau SEEDS``: instead, for each of the project's envs in ``--envs``, train with
``baselines.rl.train`` (the env's YAML entry, the full budget as the cap, the leaderboard's
plateau criterion) on each backend, seeds interleaved (SB3 then sbx for seed 0, sbx then SB3
for seed 1, ...), and report per backend the env steps to the plateau, the training steps per
second and the final score (the leaderboard's score on its ten evaluation episodes): the speed
at equal final score.

Needs ``pip install sbx-rl`` (JAX); the project does not depend on it.
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym

import ocp_envs  # noqa: F401


def _classes(backend: str) -> dict[str, type]:
    if backend == "sb3":
        from stable_baselines3 import PPO, SAC, TD3
    else:
        from sbx import PPO, SAC, TD3
    return {"sac": SAC, "td3": TD3, "ppo": PPO}


def steps_per_second(backend: str, algo: str, env_id: str, steps: int, seed: int) -> float:
    cls = _classes(backend)[algo]
    env = gym.make(env_id)
    kwargs = {"learning_starts": 100} if algo in ("sac", "td3") else {"n_steps": 1024}
    model = cls("MlpPolicy", env, seed=seed, verbose=0, **kwargs)
    t0 = time.perf_counter()
    model.learn(steps)
    return steps / (time.perf_counter() - t0)


def to_plateau(env_id: str, algo: str, seeds: int) -> None:
    """Both backends trained to the plateau on ``env_id`` (see the module docstring)."""
    import tempfile

    from baselines.certified import certified_reference
    from baselines.rl import RLPolicy, train
    from leaderboards.entries import plateau_criterion
    from leaderboards.evaluate import EVAL_SEEDS, run_episode
    from leaderboards.metrics import VIOLATION_TOL, episode_scores, normalised_score
    from leaderboards.suites import suite_for
    from leaderboards.sweep import random_floor

    j_star = certified_reference(env_id).replayed
    j_rand = random_floor(env_id, {}, EVAL_SEEDS)
    scale = suite_for(env_id).score_scale
    anchors = {"j_star": j_star, "j_random": j_rand, "scale": scale}
    out: dict[str, list[tuple[int, float, float, str]]] = {"sb3": [], "sbx": []}
    env = gym.make(env_id)
    for seed in range(seeds):
        for backend in ("sb3", "sbx") if seed % 2 == 0 else ("sbx", "sb3"):
            with tempfile.TemporaryDirectory() as tmp:
                res = train(
                    env_id,
                    algo,
                    seed,
                    out_dir=tmp,
                    tensorboard=False,
                    plateau=plateau_criterion(anchors),
                    backend=backend,
                )
                policy = RLPolicy(tmp)
                eps = [run_episode(env, policy, s) for s in EVAL_SEEDS]
            raw = [normalised_score(e.objective, j_star, j_rand, scale) for e in eps]
            bad = [e.max_violation > VIOLATION_TOL for e in eps]
            score = float(statistics.mean(episode_scores(raw, bad)))
            out[backend].append(
                (res.env_steps, res.steps_per_second, score, res.plateau["verdict"])
            )
            print(
                f"  {backend} seed {seed}: {res.env_steps} env steps, "
                f"{res.steps_per_second:.0f} steps/s, score {score:.2f} ({res.plateau['verdict']})",
                flush=True,
            )
    med = statistics.median
    for backend, rows in out.items():
        print(
            f"{env_id:28s} {algo} {backend}: median {med(r[0] for r in rows):.0f} env steps to "
            f"the plateau, {med(r[1] for r in rows):.0f} steps/s, score median "
            f"{med(r[2] for r in rows):.2f} (min {min(r[2] for r in rows):.2f}); "
            f"{sum(r[3] == 'plateau' for r in rows)}/{len(rows)} at plateau"
        )
    ratio = [b[1] / a[1] for a, b in zip(out["sb3"], out["sbx"], strict=True)]
    print(f"sbx / SB3 steps/s per seed: {', '.join(f'{r:.2f}' for r in ratio)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algos", default="sac,td3,ppo")
    ap.add_argument("--envs", default="Pendulum-v1,ocp_envs/BatchReactor-v0")
    ap.add_argument("--steps", type=int, default=2000, help="env steps per SAC / TD3 round")
    ap.add_argument("--ppo-steps", type=int, default=8192, help="env steps per PPO round")
    ap.add_argument("--rounds", type=int, default=4, help="counted rounds (plus one warm-up)")
    ap.add_argument("--to-plateau", type=int, metavar="SEEDS", help="train to the plateau")
    args = ap.parse_args()
    import jax
    import sbx
    import stable_baselines3
    import torch

    print(
        f"stable-baselines3 {stable_baselines3.__version__} (torch {torch.__version__}, "
        f"{torch.get_num_threads()} threads) against sbx {sbx.__version__} (jax "
        f"{jax.__version__}, {jax.devices()[0].platform})"
    )
    if args.to_plateau:
        for env_id in args.envs.split(","):
            for algo in args.algos.split(","):
                to_plateau(env_id, algo, args.to_plateau)
        return
    med = statistics.median
    for env_id in args.envs.split(","):
        for algo in args.algos.split(","):
            steps = args.ppo_steps if algo == "ppo" else args.steps
            rates: dict[str, list[float]] = {"sb3": [], "sbx": []}
            for r in range(args.rounds + 1):
                order = ("sb3", "sbx") if r % 2 == 0 else ("sbx", "sb3")
                for backend in order:
                    rate = steps_per_second(backend, algo, env_id, steps, seed=r)
                    if r:  # round 0 is the warm-up
                        rates[backend].append(rate)
            ratios = [x / s for x, s in zip(rates["sbx"], rates["sb3"], strict=True)]
            print(
                f"{env_id:28s} {algo}: SB3 {med(rates['sb3']):7.0f} steps/s, sbx "
                f"{med(rates['sbx']):7.0f} steps/s; sbx / SB3 median {med(ratios):.2f} (min "
                f"{min(ratios):.2f}, max {max(ratios):.2f}; {args.rounds} rounds of {steps} steps)"
            )


if __name__ == "__main__":
    main()
