"""The quick leaderboard: every reference entry on every env, scored against the certified optimum.

Until the full leaderboard (RL agents, results store, reports) lands, this is the project's main
job. Per env it computes (or reads from the cache) the certified optimum ``J*`` of the env's
default configuration, runs each entry on the env's fixed evaluation seeds, and prints the true
objective from ``info`` with its 95 % interval, the normalised score
``100 (J - J_random) / (J* - J_random)``, the worst constraint violation and the median compute
time per control step.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import gymnasium as gym
import numpy as np

from baselines.certified import certified_reference
from baselines.nmpc import NMPC
from baselines.simple import ConstantPolicy, OpenLoopPolicy, RandomPolicy
from leaderboards.evaluate import EVAL_SEEDS, Summary, evaluate
from ocp_envs.registry import ENVS, get_info


def entries(reference_controls: np.ndarray) -> dict[str, Callable[[gym.Env], object]]:
    return {
        "certified optimum (open loop)": lambda env: OpenLoopPolicy(
            reference_controls, "certified optimum (open loop)"
        ),
        "nmpc": lambda env: NMPC(env.unwrapped.problem),
        "constant": lambda env: ConstantPolicy(env.action_space),
        "random": lambda env: RandomPolicy(env.action_space, seed=0),
    }


def score(j: float, j_star: float, j_random: float) -> float:
    """Normalised score: 100 at the certified optimum, 0 at the random policy."""
    return 100.0 * (j - j_random) / (j_star - j_random)


def main(episodes: int = 10, env_ids: Sequence[str] | None = None) -> int:
    if episodes < 1:
        raise ValueError(f"episodes = {episodes} must be >= 1")
    ids = list(env_ids) if env_ids else [e.id for e in ENVS]
    infos = [get_info(i) for i in ids]  # unknown ids fail here, before any work
    seeds = EVAL_SEEDS[:episodes] if episodes <= len(EVAL_SEEDS) else range(1000, 1000 + episodes)
    for info in infos:
        ref = certified_reference(info.id)
        print(f"\n{info.id}: {info.summary}")
        print(f"  {ref}")
        results: list[Summary] = [
            evaluate(info.id, make, seeds) for make in entries(np.array(ref.controls)).values()
        ]
        j_random = next(s.mean for s in results if s.policy == "random")
        print(
            f"  {'entry':<32} {'mean J':>12} {'95% CI':>9} {'score':>8} {'max viol.':>9} "
            f"{'ms/step':>8} {'episodes':>8}"
        )
        for s in sorted(results, key=lambda s: -s.mean * (1 if s.sense == "max" else -1)):
            ms = 1e3 * float(np.median([e.seconds_per_step for e in s.episodes]))
            print(
                f"  {s.policy:<32} {s.mean:>12.7f} {s.ci95:>9.2e} "
                f"{score(s.mean, ref.replayed, j_random):>8.2f} {s.max_violation:>9.2e} "
                f"{ms:>8.3f} {len(s.episodes):>8d}"
            )
    return 0
