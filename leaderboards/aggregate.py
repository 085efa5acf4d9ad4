"""Learned entries aggregated across envs, as the RL-evaluation literature asks.

Agarwal, Schwarzer, Castro, Courville and Bellemare, "Deep Reinforcement Learning at the Edge
of the Statistical Precipice", NeurIPS 2021: report the interquartile mean (IQM) of the
normalised scores of all runs on all tasks, with stratified-bootstrap confidence intervals,
beside the mean, and the performance profile (the share of runs scoring above each threshold).

Here a *run* is one training seed of a learned entry, its score the leaderboard's score of that
seed on the env (:mod:`leaderboards.metrics`: per-episode normalised scores, capped at 100, at
most 0 when violating, averaged over the evaluation episodes of the nominal split), and a *task*
is an env. Every env weighs the same: an entry is aggregated over the envs where it has a score
and over the first ``min(runs)`` training seeds of each (the batch reactor trains ten, the
others five).

The computations follow the paper's definitions (and its reference library ``rliable``, which
does not import with pandas 3 here: its pin ``arch < 8`` breaks on pandas 3's changed
``deprecate_kwarg``): IQM = the 25 % trimmed mean of the ``runs x tasks`` scores
(``scipy.stats.trim_mean``); the stratified bootstrap resamples the runs with replacement
within each task, ``reps`` times, from a seeded generator; the intervals are the percentile
intervals of the resampled statistic; the profile at ``tau`` is the mean over tasks of the
share of runs with a score above ``tau``.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

REPS = 2000
"""Bootstrap resamples (the intervals' percentile estimates move by ~0.1 points between
seeds at this count on the leaderboard's score matrices)."""
LEVEL = 0.95
"""Coverage of the confidence intervals."""


@dataclass(frozen=True)
class Aggregate:
    """One learned entry across envs: IQM and mean with their stratified-bootstrap CIs."""

    entry: str
    envs: tuple[str, ...]
    runs: int  # training seeds per env in the aggregate
    iqm: float
    iqm_ci: tuple[float, float]
    mean: float
    mean_ci: tuple[float, float]


def iqm(scores: np.ndarray) -> float:
    """Interquartile mean of all entries of ``scores`` (the 25 % trimmed mean)."""
    return float(stats.trim_mean(np.asarray(scores, dtype=float).ravel(), 0.25))


def mean(scores: np.ndarray) -> float:
    return float(np.mean(np.asarray(scores, dtype=float)))


def stratified_bootstrap(
    scores: np.ndarray,
    statistic: Callable[[np.ndarray], Any],
    reps: int = REPS,
    seed: int = 0,
) -> np.ndarray:
    """``statistic`` of ``reps`` resamples of the ``runs x tasks`` matrix ``scores``, the runs
    of each task (column) drawn with replacement independently of the other tasks."""
    x = _matrix(scores)
    if not (isinstance(reps, int) and reps >= 1):
        raise ValueError(f"reps = {reps!r} must be an integer >= 1")
    rng = np.random.default_rng(seed)
    n, m = x.shape
    cols = np.arange(m)
    out = []
    for _ in range(reps):
        rows = rng.integers(0, n, size=(n, m))
        out.append(statistic(x[rows, cols]))
    return np.asarray(out, dtype=float)


def interval(values: np.ndarray, level: float = LEVEL) -> tuple[float, float]:
    """The percentile interval of bootstrap ``values`` at ``level``."""
    a = 100 * (1 - level) / 2
    lo, hi = np.percentile(np.asarray(values, dtype=float), [a, 100 - a], axis=0)
    return float(lo), float(hi)


def performance_profile(
    scores: np.ndarray, taus: Sequence[float], reps: int = REPS, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(profile, low, high)`` at each threshold of ``taus``: the mean over tasks of the
    share of runs scoring above ``tau``, and its stratified-bootstrap percentile interval."""
    x = _matrix(scores)
    t = np.asarray(taus, dtype=float)

    def profile(s: np.ndarray) -> np.ndarray:
        return np.mean(s[None, :, :] > t[:, None, None], axis=1).mean(axis=1)

    boot = stratified_bootstrap(x, profile, reps, seed)
    a = 100 * (1 - LEVEL) / 2
    lo, hi = np.percentile(boot, [a, 100 - a], axis=0)
    return profile(x), lo, hi


def run_matrices(
    per_seed: Mapping[tuple[str, str], Mapping[int, float]],
) -> dict[str, tuple[tuple[str, ...], np.ndarray]]:
    """``{entry: (envs, runs x envs matrix)}`` from ``{(env, entry): {train seed: score}}``:
    the first ``min(runs)`` seeds (in seed order) of every env the entry has scores on;
    non-finite scores are dropped first."""
    by_entry: dict[str, dict[str, list[float]]] = defaultdict(dict)
    for (env, entry), seeds in per_seed.items():
        vals = [float(seeds[s]) for s in sorted(seeds) if math.isfinite(seeds[s])]
        if vals:
            by_entry[entry][env] = vals
    out = {}
    for entry, envs in by_entry.items():
        names = tuple(sorted(envs))
        n = min(len(envs[e]) for e in names)
        out[entry] = (names, np.array([envs[e][:n] for e in names], dtype=float).T)
    return out


def aggregates(
    per_seed: Mapping[tuple[str, str], Mapping[int, float]], reps: int = REPS, seed: int = 0
) -> list[Aggregate]:
    """IQM and mean with stratified-bootstrap CIs of each learned entry across envs, from
    ``{(env, entry): {train seed: score}}`` (see :func:`run_matrices`), best IQM first."""
    out = []
    for entry, (envs, x) in run_matrices(per_seed).items():
        out.append(
            Aggregate(
                entry,
                envs,
                x.shape[0],
                iqm(x),
                interval(stratified_bootstrap(x, iqm, reps, seed)),
                mean(x),
                interval(stratified_bootstrap(x, mean, reps, seed)),
            )
        )
    return sorted(out, key=lambda a: -a.iqm)


def seed_scores(
    episodes: Sequence[Mapping[str, Any]], jobs: Iterable[Mapping[str, Any]]
) -> dict[tuple[str, str], dict[int, float]]:
    """``{(env, entry): {train seed: score}}`` of the learned entries on the nominal split:
    each training seed's leaderboard score (:func:`leaderboards.metrics.scores_by_seed`)."""
    from leaderboards.metrics import scores_by_seed

    kinds = {j["job_key"]: j["kind"] for j in jobs}
    learned = [e for e in episodes if kinds.get(e["job_key"]) == "learned"]
    return scores_by_seed(episodes, learned)


def _matrix(scores: np.ndarray) -> np.ndarray:
    x = np.asarray(scores, dtype=float)
    if x.ndim != 2 or 0 in x.shape:
        raise ValueError(f"scores must be a non-empty runs x tasks matrix, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("scores must be finite (drop the runs without a score first)")
    return x
