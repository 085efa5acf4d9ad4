"""The quick leaderboard of the reference policies (random, constant) on every env.

Until the full leaderboard (RL agents, optimal-control baselines, results store) lands, this is
the project's main job: it runs each entry on the env's fixed evaluation seeds and prints the
true objectives from ``info`` next to the env's reference value.
"""

from __future__ import annotations

from collections.abc import Sequence

from baselines.simple import ConstantPolicy, RandomPolicy
from leaderboards.evaluate import EVAL_SEEDS, evaluate
from ocp_envs.registry import ENVS, get_info

ENTRIES = {
    "random": lambda env: RandomPolicy(env.action_space, seed=0),
    "constant": lambda env: ConstantPolicy(env.action_space),
}


def main(episodes: int = 10, env_ids: Sequence[str] | None = None) -> int:
    if episodes < 1:
        raise ValueError(f"episodes = {episodes} must be >= 1")
    ids = list(env_ids) if env_ids else [e.id for e in ENVS]
    infos = [get_info(i) for i in ids]  # unknown ids fail here, before any work
    seeds = EVAL_SEEDS[:episodes] if episodes <= len(EVAL_SEEDS) else range(1000, 1000 + episodes)
    for info in infos:
        print(f"\n{info.id}: {info.summary}")
        print(f"  reference: {info.reference}")
        print(f"  {'entry':<24} {'mean J':>12} {'95% CI':>10} {'max viol.':>10} {'episodes':>8}")
        for make in ENTRIES.values():
            s = evaluate(info.id, make, seeds)
            print(
                f"  {s.policy:<24} {s.mean:>12.7f} {s.ci95:>10.2e} {s.max_violation:>10.2e} "
                f"{len(s.episodes):>8d}"
            )
    return 0
