"""Replay a results store's episodes from their stored actions and check what the store claims.

The store keeps, for each episode of a job, the actions the controller sent
(:class:`~leaderboards.evaluate.Episode`'s ``actions``; table ``actions`` of
:mod:`leaderboards.store`). :func:`verify_store` plays them back on ``gym.make(env_id,
**env_kwargs)``, with the env arguments of the episode's split as the store's reference record
of the env holds them (``env_kwargs``; the robust split adds ``robust_kwargs``: what the sweep
and ``ocp-envs evaluate`` ran), from ``reset(seed=episode_seed)``, through
:func:`leaderboards.evaluate.replay_episode`, which is :func:`~leaderboards.evaluate.run_episode`
itself: the objective, the largest violation and the integrated violation are recomputed by the
code that computed them in the evaluation. Each episode row gets a verdict:

- ``"verified"``: the replay gives the stored objective, largest violation and integrated
  violation within ``rtol`` (:data:`RTOL`, 1e-6) relative (the violations also within
  ``atol``, 1e-12, where they are ~0) and the same number of steps;
- ``"mismatch"``: it does not (the stored and the replayed values are kept), or the stored
  actions do not make one whole episode (the env ends before they are all played, or wants
  more);
- ``"not verifiable"``: nothing to replay. The rows of stores written before actions were kept
  (the committed ``leaderboards/full-store`` among them) have none; rows of a deterministic
  built-in controller could in principle be recomputed by running it again, which this module
  does not do: they stay "not verifiable" too. So is an episode whose env has no reference
  record with its arguments, or whose env cannot be made any more.

An episode of a batch (:func:`~leaderboards.evaluate.run_batch`, the RL policies) is replayed on
the single env: the vector env's copy equals the single env to rounding, bit for bit on the
CasADi map; on MuJoCo (``mujoco.rollout`` for the copies, ``mj_step`` for the single env) the
rounding grows along an episode that flails (the quick sweep's PPO on ManutecR3Reach-v0,
robust seed 1001: 1.5e-9 relative in its violation of ~493), which is why :data:`RTOL` is the
certification's own replay agreement rather than machine precision.

The verdicts go into the store's ``verdicts`` table (``record=True``), with the stored values
they were checked against, so that the report (:mod:`leaderboards.sections`) can mark each row,
and so that a row changed after its check no longer counts as verified.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from baselines.certified import REPLAY_RTOL
from leaderboards.evaluate import replay_episode
from leaderboards.store import ResultsStore, StoreError

VERIFIED, MISMATCH, NOT_VERIFIABLE = "verified", "mismatch", "not verifiable"
CHECKED = ("objective", "max_violation", "integrated_violation", "steps")
"""The stored values of an episode row that a replay recomputes."""
RTOL = REPLAY_RTOL
"""Relative tolerance of a verified row: the certification's replay agreement (a reference's
replayed and solver objectives, :data:`baselines.certified.REPLAY_RTOL`), far below what moves
a score (printed to 0.01 points), above the rounding of a MuJoCo batch against the single env."""
ATOL = 1e-12
"""Absolute tolerance of the violations only (0 for a feasible episode); the objective is
compared relatively alone (the truck's optimum is ~1e-9)."""


@dataclass(frozen=True)
class Verdict:
    """The outcome of replaying one stored episode."""

    job_key: str
    entry: str
    env_id: str
    split: str
    episode_seed: int
    verdict: str  # VERIFIED, MISMATCH or NOT_VERIFIABLE
    stored: dict[str, float]
    replayed: dict[str, float] | None = None
    reason: str = ""

    def detail(self) -> dict[str, Any]:
        """What the store's ``verdicts`` table keeps besides the verdict."""
        return {"stored": self.stored, "replayed": self.replayed, "reason": self.reason}

    def line(self) -> str:
        """One line: the episode and, for a mismatch, what differs."""
        where = f"{self.split} seed {self.episode_seed}"
        if self.verdict == VERIFIED:
            return f"{where}: verified"
        return f"{where}: {self.verdict} ({self.reason})"


def _close(key: str, a: float, b: float, rtol: float) -> bool:
    if key == "steps":
        return int(a) == int(b)
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        return a == b
    atol = 0.0 if key == "objective" else ATOL
    return abs(a - b) <= rtol * max(abs(a), abs(b)) + atol


def env_kwargs_of(reference: Mapping[str, Any], split: str) -> dict[str, Any] | None:
    """The env arguments of ``split`` as an env's reference record keeps them (``None`` where
    it does not): ``env_kwargs``, for the robust split updated by ``robust_kwargs``."""
    kwargs = reference.get("env_kwargs")
    if not isinstance(kwargs, dict):
        return None
    if split == "nominal":
        return dict(kwargs)
    robust = reference.get("robust_kwargs")
    if split == "robust" and isinstance(robust, dict) and robust:
        return {**kwargs, **robust}
    return None


def _stored(row: Mapping[str, Any]) -> dict[str, float]:
    return {k: (int(row[k]) if k == "steps" else float(row[k])) for k in CHECKED}


def _describe(
    stored: Mapping[str, float], replayed: Mapping[str, float], keys: Sequence[str]
) -> str:
    return "; ".join(f"{k} stored {stored[k]!r}, replayed {replayed[k]!r}" for k in keys)


class _Envs:
    """The replay envs, one per env id and arguments, made once and closed at the end."""

    def __init__(self) -> None:
        self.envs: dict[tuple[str, str], gym.Env] = {}

    def get(self, env_id: str, kwargs: Mapping[str, Any]) -> gym.Env:
        key = (env_id, json.dumps(kwargs, sort_keys=True, default=str))
        if key not in self.envs:
            self.envs[key] = gym.make(env_id, **kwargs)
        return self.envs[key]

    def close(self) -> None:
        for env in self.envs.values():
            env.close()


def verify_job(
    rows: Sequence[Mapping[str, Any]],
    actions: Mapping[tuple[str, int], Any],
    references: Mapping[str, Mapping[str, Any]],
    envs: _Envs,
    rtol: float = RTOL,
) -> list[Verdict]:
    """The verdicts of one job's episode ``rows``, given its stored ``actions`` by ``(split,
    episode seed)`` and the store's reference records (for the env arguments)."""
    out = []
    for row in rows:
        split, seed = row["split"], int(row["episode_seed"])
        base = {
            "job_key": row["job_key"],
            "entry": row["entry"],
            "env_id": row["env_id"],
            "split": split,
            "episode_seed": seed,
            "stored": _stored(row),
        }
        played = actions.get((split, seed))
        if played is None:
            out.append(Verdict(**base, verdict=NOT_VERIFIABLE, reason="no stored actions"))
            continue
        kwargs = env_kwargs_of(references.get(row["env_id"], {}), split)
        if kwargs is None:
            reason = f"the store holds no env arguments of {row['env_id']}'s {split} split"
            out.append(Verdict(**base, verdict=NOT_VERIFIABLE, reason=reason))
            continue
        try:
            env = envs.get(row["env_id"], kwargs)
        except Exception as exc:  # an env id or argument this ocp-envs no longer has
            reason = f"cannot make the env ({type(exc).__name__}: {exc})"
            out.append(Verdict(**base, verdict=NOT_VERIFIABLE, reason=reason))
            continue
        try:
            ep = replay_episode(env, played, seed)
        except Exception as exc:  # the actions do not make the episode the row claims
            reason = f"the replay failed ({type(exc).__name__}: {exc})"
            out.append(Verdict(**base, verdict=MISMATCH, reason=reason))
            continue
        replayed = _stored(ep.row())
        differ = [k for k in CHECKED if not _close(k, base["stored"][k], replayed[k], rtol)]
        if differ:
            reason = _describe(base["stored"], replayed, differ)
            out.append(Verdict(**base, verdict=MISMATCH, replayed=replayed, reason=reason))
        else:
            out.append(Verdict(**base, verdict=VERIFIED, replayed=replayed))
    return out


def verify_store(
    store: ResultsStore,
    jobs: Iterable[str] | None = None,
    rtol: float = RTOL,
    record: bool = True,
    log: Callable[[str], None] | None = None,
) -> list[Verdict]:
    """Replay every stored episode of ``jobs`` (default: every job) and return one
    :class:`Verdict` per episode row (module docstring), in job order.

    ``record``: write each job's verdicts into the store's ``verdicts`` table as it is done
    (replacing earlier ones). ``log``: gets one line per job (its counts, and a line per
    episode that is not verified). Unknown job keys, or ``rtol`` not in (0, 1), are a
    ValueError before anything is replayed."""
    if not (isinstance(rtol, int | float) and 0.0 < rtol < 1.0):
        raise ValueError(f"rtol = {rtol!r} must be a number in (0, 1)")
    per_job: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in store.episodes():
        per_job[row["job_key"]].append(row)
    done = store.done_jobs()
    if jobs is None:
        keys = sorted(done)
    else:
        keys = list(dict.fromkeys(jobs))
        unknown = [k for k in keys if k not in done]
        if unknown:
            raise StoreError(f"{store.where} holds no finished job {unknown[0]!r}")
    references = store.references()
    envs = _Envs()
    out: list[Verdict] = []
    try:
        for key in keys:
            verdicts = verify_job(
                per_job.get(key, []), store.episode_actions(key), references, envs, rtol
            )
            if record:
                store.write_verdicts(
                    [
                        {
                            "job_key": v.job_key,
                            "split": v.split,
                            "episode_seed": v.episode_seed,
                            "verdict": v.verdict,
                            "detail": v.detail(),
                        }
                        for v in verdicts
                    ]
                )
            if log is not None:
                log(job_line(key, verdicts))
                for v in verdicts:
                    if v.verdict == MISMATCH:
                        log(f"  {v.line()}")
            out += verdicts
    finally:
        envs.close()
    return out


def counts(verdicts: Iterable[Verdict]) -> dict[str, int]:
    """How many of each verdict, in the order verified, mismatch, not verifiable."""
    n = {VERIFIED: 0, MISMATCH: 0, NOT_VERIFIABLE: 0}
    for v in verdicts:
        n[v.verdict] += 1
    return n


def job_line(key: str, verdicts: Sequence[Verdict]) -> str:
    """``key: 20 verified`` (the verdicts that occur, with the reason of the unverifiable)."""
    n = counts(verdicts)
    parts = [f"{c} {name}" for name, c in n.items() if c]
    reasons = sorted({v.reason for v in verdicts if v.verdict == NOT_VERIFIABLE})
    tail = f" ({'; '.join(reasons)})" if reasons else ""
    return f"{key}: {', '.join(parts) or 'no episode rows'}{tail}"


def summary_line(verdicts: Sequence[Verdict]) -> str:
    """The totals over every replayed row."""
    n = counts(verdicts)
    jobs = len({v.job_key for v in verdicts})
    return (
        f"{len(verdicts)} episode rows of {jobs} jobs: {n[VERIFIED]} verified, "
        f"{n[MISMATCH]} mismatch, {n[NOT_VERIFIABLE]} not verifiable"
    )
