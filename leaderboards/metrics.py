"""The shared metrics, computed the same way for every entry from the stored episode rows.

For each (env, split, entry):

- ``mean``: mean objective ``J`` over all episodes (and training seeds);
- ``ci95``: half-width of the 95 % t-interval of the mean; across training-seed means for
  learned entries (3 seeds), across episodes otherwise;
- ``score``: ``100 (J - J_random) / (J* - J_random)``, with ``J*`` the certified optimum of the
  env's own discretised objective (on the robustness split: the mean of each perturbed plant's
  own optimum) and ``J_random`` the random policy's mean on the same split;
- ``gap``: optimality gap ``|J* - J| / |J*|``;
- ``max_violation``, ``integrated_violation`` (mean per episode) and ``share_violating``
  (episodes whose largest violation exceeds :data:`VIOLATION_TOL`);
- ``step_ms_median``, ``step_ms_p95``: controller compute time per control step;
- ``train_env_steps``, ``train_seconds``: training cost of learned entries (mean over seeds).

Ranking: entries without any violating episode first, by descending score; then the entries
that violate a constraint (an infeasible entry may have a "better" objective, e.g. a robot that
saves energy by never reaching its target), by ascending share of violating episodes, then by
score.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

VIOLATION_TOL = 1e-9
"""A constraint value above this counts as violated (rounding noise below it does not)."""


@dataclass(frozen=True)
class Score:
    env_id: str
    split: str
    entry: str
    kind: str
    episodes: int
    seeds: int
    mean: float
    ci95: float
    reference: float
    random_mean: float
    score: float
    gap: float
    max_violation: float
    integrated_violation: float
    share_violating: float
    step_ms_median: float
    step_ms_p95: float
    train_env_steps: float | None
    train_seconds: float | None


def t_interval(values: np.ndarray) -> float:
    """Half-width of the 95 % t-interval of the mean (0 for fewer than 2 or equal values)."""
    v = np.asarray(values, dtype=float)
    if v.size < 2 or np.all(v == v[0]):
        return 0.0
    return float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))


def normalised_score(j: float, j_star: float, j_random: float) -> float:
    """100 at the certified optimum, 0 at the random policy."""
    if j_star == j_random:
        return math.nan
    return 100.0 * (j - j_random) / (j_star - j_random)


def scores(episodes: Iterable[Mapping[str, Any]], jobs: Iterable[Mapping[str, Any]]) -> list[Score]:
    """Every (env, split, entry) scored; sorted by env, split and descending score."""
    job_info = {j["job_key"]: j for j in jobs}
    groups: dict[tuple[str, str, str], list[Mapping[str, Any]]] = defaultdict(list)
    for e in episodes:
        groups[(e["env_id"], e["split"], e["entry"])].append(e)
    random_mean = {
        (env, split): float(np.mean([r["objective"] for r in rows]))
        for (env, split, entry), rows in groups.items()
        if entry == "random"
    }
    out = []
    for (env, split, entry), rows in groups.items():
        j = np.array([r["objective"] for r in rows])
        ref = float(np.mean([r["reference"] for r in rows]))
        j_rand = random_mean.get((env, split), math.nan)
        kinds = {job_info[r["job_key"]]["kind"] for r in rows}
        kind = kinds.pop() if len(kinds) == 1 else "mixed"
        by_seed: dict[int, list[float]] = defaultdict(list)
        for r in rows:
            by_seed[r["train_seed"]].append(r["objective"])
        seed_means = np.array([np.mean(v) for v in by_seed.values()])
        ci = t_interval(seed_means) if kind == "learned" else t_interval(j)
        seeds_jobs = {r["job_key"] for r in rows}
        steps = [job_info[k]["train_env_steps"] for k in seeds_jobs]
        secs = [job_info[k]["train_seconds"] for k in seeds_jobs]
        mean = float(j.mean())
        out.append(
            Score(
                env_id=env,
                split=split,
                entry=entry,
                kind=kind,
                episodes=len(rows),
                seeds=len(by_seed),
                mean=mean,
                ci95=ci,
                reference=ref,
                random_mean=j_rand,
                score=normalised_score(mean, ref, j_rand),
                gap=abs(ref - mean) / abs(ref) if ref else math.nan,
                max_violation=float(max(r["max_violation"] for r in rows)),
                integrated_violation=float(np.mean([r["integrated_violation"] for r in rows])),
                share_violating=float(np.mean([r["max_violation"] > VIOLATION_TOL for r in rows])),
                step_ms_median=1e3 * float(np.median([r["step_seconds_median"] for r in rows])),
                step_ms_p95=1e3 * float(np.percentile([r["step_seconds_p95"] for r in rows], 95)),
                train_env_steps=float(np.mean(steps))
                if all(s is not None for s in steps)
                else None,
                train_seconds=float(np.mean(secs)) if all(s is not None for s in secs) else None,
            )
        )
    out.sort(key=lambda s: (s.env_id, s.split != "nominal", s.share_violating, -_finite(s.score)))
    return out


def _finite(x: float) -> float:
    return x if math.isfinite(x) else -math.inf
