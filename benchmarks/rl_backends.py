"""RL training speed: stable-baselines3 (torch) against sbx (JAX), the same algorithms and settings.

Anchor: stable-baselines3 (torch); the other backend: sbx (JAX), which ``baselines.rl.train``
offers as ``backend="sbx"`` (issue 12, item 1). Equal work: for each algorithm and env, every
call trains a fresh agent of one backend for the same env steps (SAC / TD3: ``--steps``, one
gradient step per env step after 100 random steps; PPO: ``--ppo-steps``, ``n_steps`` 1024, 10
epochs of minibatches of 64), with the same seed (the round), each library's default network
(256-256 for SAC / TD3, 64-64 for PPO) and its other defaults, torch and JAX on the same number
of CPU threads (``--threads``, default one each, as ``train`` runs them). Building the env and
the agent is outside the clock for both; each backend first trains once, untimed, for a short
run (imports and first calls), and then the backends are interleaved round by round
(``benchmarks/harness.py``) and the ratio sbx / SB3 is taken per round. Two rates per call, both
in env steps per second: over the whole ``learn`` call, and over its second half (from the
first rollout at or after half the steps to the end). sbx compiles the functions of every fresh
agent (they are not reused across agents) inside ``learn``: the whole-run rate includes that
cost, as any training run pays it; the second-half rate excludes it, and excludes the same
first half (random steps, first updates) for SB3. No target is claimed: the README quotes the
measured ratios.

The default env is ``ocp_envs/BatchReactor-v0``; ``--envs Pendulum-v1,ocp_envs/BatchReactor-v0``
adds Gymnasium's pendulum (and doubles the time). Without sbx installed (``pip install -e
".[jax]"``; the project does not depend on it) only the SB3 series are measured, and the run
says so.

Trained to the plateau, at equal final score (``make bench`` runs it once, as its own section
``rl_backends_plateau``, with every variant below: each run trains for minutes):

    .venv/bin/python benchmarks/rl_backends.py --to-plateau 2 --algos sac \\
        --envs ocp_envs/BatchReactor-v0

trains with ``baselines.rl.train`` (the env's YAML entry, the full budget as the cap, the
leaderboard's plateau criterion; ``--cap STEPS`` a smaller cap; torch and JAX on one thread
each) on each backend, seed ``k``
in round ``k``, the backends' order interleaved as above (no warm-up: each run is long), and
reports per backend the training steps per second (``train``'s own clock over ``learn``, sbx's
compilation included), the env steps to the plateau and the final score (the leaderboard's
score on its ten evaluation episodes), with the ratio of steps per second per seed: the speed
at equal final score. ``--variants`` adds settings of SAC / TD3 beside the YAML entry, each on
every backend, in the same interleaved rounds: ``utd-0.5`` and ``utd-0.25`` (the update-to-data
ratio: one gradient step every 2 or 4 env steps, ``train_freq``), ``net-64`` (64-64 networks
instead of the entry's); each reports its rate, its wall time to the plateau (env steps over
the rate) and its final score, and the ratio of its wall time to the plateau to the YAML
entry's on SB3, seed by seed: which settings keep the final score for less core time.

    .venv/bin/python benchmarks/rl_backends.py [--algos sac,td3,ppo]
        [--envs ocp_envs/BatchReactor-v0] [--steps 1000] [--ppo-steps 4096] [--rounds 5]
        [--threads 1]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import tempfile
import time

import gymnasium as gym
from harness import CallCount, Report, Series, interleave, ratio, use_local_cache
from stable_baselines3.common.callbacks import BaseCallback

import ocp_envs  # noqa: F401

BACKENDS = ("sb3", "sbx")
LEARNING_STARTS = 100
PPO_N_STEPS = 1024
# --variants of SAC / TD3: overrides of the env's YAML entry (baselines/rl/hyperparams)
VARIANTS: dict[str, dict] = {
    "yaml": {},
    "utd-0.5": {"train_freq": 2, "gradient_steps": 1},
    "utd-0.25": {"train_freq": 4, "gradient_steps": 1},
    "net-64": {"policy_kwargs": "dict(net_arch=[64, 64])"},
}


def _classes(backend: str) -> dict[str, type]:
    if backend == "sb3":
        from stable_baselines3 import PPO, SAC, TD3
    else:
        from sbx import PPO, SAC, TD3
    return {"sac": SAC, "td3": TD3, "ppo": PPO}


class HalfClock(BaseCallback):
    """Marks the clock and the step count at the first rollout that starts at or after
    ``half`` env steps."""

    def __init__(self, half: int) -> None:
        super().__init__()
        self.half = half
        self.mark: tuple[float, int] | None = None

    def _on_rollout_start(self) -> None:
        if self.mark is None and self.num_timesteps >= self.half:
            self.mark = (time.perf_counter(), self.num_timesteps)

    def _on_step(self) -> bool:
        return True


def train_rates(backend: str, algo: str, env_id: str, steps: int, seed: int) -> tuple[float, float]:
    """(whole ``learn``, its second half) in env steps per second of a fresh agent."""
    cls = _classes(backend)[algo]
    env = gym.make(env_id)
    if algo in ("sac", "td3"):
        kwargs = {"learning_starts": LEARNING_STARTS}
    else:
        kwargs = {"n_steps": PPO_N_STEPS}
    model = cls("MlpPolicy", env, seed=seed, verbose=0, **kwargs)
    clock = HalfClock(steps // 2)
    t0 = time.perf_counter()
    model.learn(steps, callback=clock)
    t1 = time.perf_counter()
    env.close()
    whole = model.num_timesteps / (t1 - t0)
    if clock.mark is None:
        return whole, float("nan")
    tm, nm = clock.mark
    return whole, (model.num_timesteps - nm) / (t1 - tm)


def compare(
    rep: Report, backends: tuple[str, ...], algo: str, env_id: str, steps: int, rounds: int
) -> None:
    """The backends interleaved on one algorithm and env (see the module docstring)."""
    warm = LEARNING_STARTS + 100 if algo in ("sac", "td3") else PPO_N_STEPS
    for b in backends:  # untimed warm-up, the same for both
        train_rates(b, algo, env_id, warm, 0)
    seeds = CallCount()
    half: dict[str, list[float]] = {b: [] for b in backends}

    def call(b: str) -> float:
        whole, second = train_rates(b, algo, env_id, steps, seeds(b))
        half[b].append(second)
        return whole

    got = interleave({b: (lambda b=b: call(b)) for b in backends}, rounds, warmup=0)
    label = f"{env_id.split('/')[-1]} {algo} ({steps} steps)"
    whole = {
        b: rep.add(Series(f"{label}: {b}, whole learn", got[b].values, "steps/s"), spec=".4g")
        for b in backends
    }
    second = {
        b: rep.add(Series(f"{label}: {b}, second half", half[b], "steps/s"), spec=".4g")
        for b in backends
    }
    if "sbx" in backends:
        rep.add(ratio(whole["sbx"], whole["sb3"], f"{label}: sbx / SB3, whole learn"))
        rep.add(ratio(second["sbx"], second["sb3"], f"{label}: sbx / SB3, second half"))


def to_plateau(
    rep: Report,
    backends: tuple[str, ...],
    env_id: str,
    algo: str,
    seeds: int,
    cap: int | None,
    variants: tuple[str, ...] = ("yaml",),
) -> None:
    """The backends (each with each of ``variants``) trained to the plateau on ``env_id`` (see
    the module docstring)."""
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
    env = gym.make(env_id)
    calls = CallCount()
    methods = [b if v == "yaml" else f"{b} {v}" for v in variants for b in backends]
    rows: dict[str, list[tuple[int, float, str]]] = {m: [] for m in methods}

    def call(method: str) -> float:
        backend, _, variant = method.partition(" ")
        seed = calls(method)
        with tempfile.TemporaryDirectory() as tmp:
            res = train(
                env_id,
                algo,
                seed,
                timesteps=cap,
                out_dir=tmp,
                tensorboard=False,
                plateau=plateau_criterion(anchors),
                backend=backend,
                hyperparams=VARIANTS[variant or "yaml"],
            )
            policy = RLPolicy(tmp)
            eps = [run_episode(env, policy, s) for s in EVAL_SEEDS]
        raw = [normalised_score(e.objective, j_star, j_rand, scale) for e in eps]
        bad = [e.max_violation > VIOLATION_TOL for e in eps]
        score = float(statistics.mean(episode_scores(raw, bad)))
        verdict = res.plateau["verdict"] if res.plateau else "-"
        rows[method].append((res.env_steps, score, verdict))
        print(
            f"  {method} seed {seed}: {res.env_steps} env steps, {res.steps_per_second:.0f} "
            f"steps/s, score {score:.2f} ({verdict})",
            flush=True,
        )
        return res.steps_per_second

    got = interleave({m: (lambda m=m: call(m)) for m in methods}, seeds, warmup=0)
    label = f"{env_id.split('/')[-1]} {algo} to the plateau"
    rate = {
        m: rep.add(Series(f"{label}: {m} steps/s", got[m].values, "steps/s"), spec=".4g")
        for m in methods
    }
    wall = {}
    for m in methods:
        steps = [float(r[0]) for r in rows[m]]
        rep.add(Series(f"{label}: {m} env steps", steps, "steps"))
        wall[m] = rep.add(
            Series(
                f"{label}: {m} wall time to the plateau",
                [n / v for n, v in zip(steps, got[m].values, strict=True)],
                "s",
            ),
            spec=".4g",
        )
        rep.add(Series(f"{label}: {m} final score", [r[1] for r in rows[m]], ""), spec=".4g")
        at = sum(r[2] == "plateau" for r in rows[m])
        rep.note(f"{label}: {m} stopped at the plateau in {at} of {len(rows[m])} seeds")
    if "sbx" in backends:
        for v in variants:
            sbx, sb3 = ("sbx", "sb3") if v == "yaml" else (f"sbx {v}", f"sb3 {v}")
            rep.add(ratio(rate[sbx], rate[sb3], f"{label}: {sbx} / {sb3} steps/s"))
    for m in methods:
        if m != "sb3":
            rep.add(ratio(wall[m], wall["sb3"], f"{label}: {m} / sb3 wall time to the plateau"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--algos", default="sac,td3,ppo")
    ap.add_argument("--envs", default="ocp_envs/BatchReactor-v0")
    ap.add_argument("--steps", type=int, default=1000, help="env steps per SAC / TD3 call")
    ap.add_argument("--ppo-steps", type=int, default=4096, help="env steps per PPO call")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1, help="CPU threads of torch and of JAX")
    ap.add_argument("--to-plateau", type=int, metavar="SEEDS", help="train to the plateau")
    ap.add_argument("--cap", type=int, help="--to-plateau: env steps cap (default: full budget)")
    ap.add_argument(
        "--variants",
        default="yaml",
        help=f"--to-plateau, SAC / TD3: comma-separated settings of {', '.join(VARIANTS)}",
    )
    args = ap.parse_args()
    algos = [a for a in args.algos.split(",") if a]
    bad = sorted(set(algos) - {"sac", "td3", "ppo"})
    if bad:
        raise SystemExit(f"--algos: unknown {bad}; allowed: sac, td3, ppo")
    if args.threads < 1:
        raise SystemExit(f"--threads {args.threads} must be >= 1")
    variants = tuple(v for v in args.variants.split(",") if v)
    unknown = sorted(set(variants) - set(VARIANTS))
    if unknown or "yaml" not in variants:
        raise SystemExit(
            f"--variants {args.variants!r}: allowed {', '.join(VARIANTS)}, 'yaml' included "
            "(the anchor of every ratio)"
        )
    if variants != ("yaml",) and (not args.to_plateau or "ppo" in algos):
        raise SystemExit("--variants goes with --to-plateau and --algos sac and/or td3")
    if not args.to_plateau and (
        args.steps < 2 * (LEARNING_STARTS + 100) or args.ppo_steps < 2 * PPO_N_STEPS
    ):
        raise SystemExit(
            f"--steps {args.steps} / --ppo-steps {args.ppo_steps}: need at least "
            f"{2 * (LEARNING_STARTS + 100)} / {2 * PPO_N_STEPS}, so that the second half of a "
            "run starts after the random steps and the first 100 gradient steps / the first PPO "
            "update"
        )
    use_local_cache("rl_backends")
    rep = Report("rl_backends")
    threads = 1 if args.to_plateau else args.threads  # train() runs both on one thread
    # before JAX is first imported (as baselines.rl.training does for train(backend="sbx"))
    os.environ.setdefault(
        "XLA_FLAGS",
        f"--xla_cpu_multi_thread_eigen={'true' if threads > 1 else 'false'} "
        f"intra_op_parallelism_threads={threads}",
    )
    import stable_baselines3
    import torch

    torch.set_num_threads(threads)
    head = (
        f"stable-baselines3 {stable_baselines3.__version__} (torch {torch.__version__}, "
        f"{torch.get_num_threads()} thread(s))"
    )
    if importlib.util.find_spec("sbx") is None:
        backends: tuple[str, ...] = ("sb3",)
        print(f"{head}; sbx is not installed (pip install -e '.[jax]'): only SB3 is measured")
        rep.note("sbx not installed: only the SB3 series were measured, no ratio")
    else:
        import jax
        import sbx

        backends = BACKENDS
        print(
            f"{head} against sbx {sbx.__version__} (jax {jax.__version__}, "
            f"{jax.devices()[0].platform}, XLA_FLAGS={os.environ['XLA_FLAGS']!r})",
            flush=True,
        )
    for env_id in [e for e in args.envs.split(",") if e]:
        for algo in algos:
            if args.to_plateau:
                to_plateau(rep, backends, env_id, algo, args.to_plateau, args.cap, variants)
            else:
                steps = args.ppo_steps if algo == "ppo" else args.steps
                compare(rep, backends, algo, env_id, steps, args.rounds)
    rep.emit()


if __name__ == "__main__":
    main()
