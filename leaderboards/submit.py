"""Score your own controller or agent against the certified optimum, as the leaderboard does.

:func:`evaluate_policy` runs a policy on the leaderboard's evaluation episodes of an env (the
same seeds and splits as ``ocp-envs leaderboard``; the nominal split is ``gym.make(env_id)``,
the registered id with no arguments, the task an agent trained on ``gym.make(env_id)`` trained
on), and scores it with the same
code (:func:`leaderboards.metrics.scores`) against the same references: the certified optimum of
each episode (``J*_i``, computed and cached on first use) and the random policy's objective on the
same episode (the score's 0). Without a results store nothing is written; with one
(``store=``, or ``ocp-envs evaluate --db``) the rows land in it as one job of kind
``"submitted"`` with provenance, and the leaderboard's report shows the entry beside the
built-in ones.

A policy is anything with stable-baselines3's ``predict(obs, state, episode_start,
deterministic) -> (action, state)``, or a plain callable ``obs -> action``; an optional
``reset(seed)`` is called before every episode. Every action is checked: it must be finite and
have the action space's shape (a number is accepted for a one-dimensional action space); a
policy that raises, returns NaN or a wrong shape, or (``step_time_limit``) takes too long, stops
the evaluation with a :class:`PolicyError` naming the env, the episode seed and the step; the
episodes finished before it are kept in the error's ``evaluation``.
"""

from __future__ import annotations

import inspect
import json
import math
import numbers
import re
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import ocp_envs  # noqa: F401  (registers the envs)
from leaderboards.evaluate import EVAL_SEEDS, eval_seeds, run_episode
from leaderboards.metrics import Score, scores
from leaderboards.sandbox import (  # the model loading lives there (no import cycle)
    MODEL_KINDS,
    UNTRUSTED_ZIP,
    Adapter,
    PolicyFailure,
    PolicySource,
    PolicyWorker,
    ThreadRunner,
    _file_provenance,
    as_action,
    as_failure,
    load_model,
    module_provenance,
)
from leaderboards.store import ResultsStore, machine
from leaderboards.sweep import job_key
from ocp_envs.provenance import git_revision, utc_now, versions

__all__ = [
    "MODEL_KINDS",
    "SPLITS",
    "UNTRUSTED_ZIP",
    "Evaluation",
    "EvaluationError",
    "PolicyError",
    "PolicySource",
    "StoreConflict",
    "evaluate_policy",
    "load_model",
    "module_provenance",
    "provenance_of",
    "safe_file_name",
]

SPLITS = ("nominal", "robust", "both")
SUBMITTED = "submitted"
"""The kind (and the budget column) of a submitted entry's rows."""


class EvaluationError(RuntimeError):
    """An evaluation that could not finish; ``evaluation`` holds the episodes finished before."""

    def __init__(self, message: str, evaluation: Evaluation | None = None):
        super().__init__(message)
        self.evaluation = evaluation


class PolicyError(EvaluationError):
    """The policy failed, hung or exited at a step (the message names the env, the episode seed
    and the step); ``evaluation`` holds the episodes finished before."""


class StoreConflict(EvaluationError):
    """Another evaluation wrote the same entry into the store first: this one's rows are in
    ``evaluation`` and were not written."""


@dataclass
class Evaluation:
    """What :func:`evaluate_policy` measured.

    Attributes:
        name: the entry's name.
        env_id: the env.
        rows: one dict per episode, the columns of the leaderboard's episode rows.
        floor_rows: the random policy's rows on the same episodes (the score's 0).
        references: ``{split: {seed: J*}}``, the certified optimum of each episode.
        reference_summary: how the references were computed (method, status).
        scores: the scored summary per split (:class:`leaderboards.metrics.Score`).
        provenance: what identifies the policy (hash, version, notes).
    """

    name: str
    env_id: str
    rows: list[dict[str, Any]] = field(default_factory=list)
    floor_rows: list[dict[str, Any]] = field(default_factory=list)
    references: dict[str, dict[int, float]] = field(default_factory=dict)
    reference_summary: dict[str, Any] = field(default_factory=dict)
    scores: dict[str, Score] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)

    def score(self, split: str = "nominal") -> Score:
        """The scored summary of ``split``."""
        if split not in self.scores:
            raise ValueError(f"no {split!r} split was evaluated; splits: {list(self.scores)}")
        return self.scores[split]

    def summary(self) -> str:
        """A few lines: score, gap, violations and step time per split, with the references."""
        lines = []
        for split, s in self.scores.items():
            lines.append(
                f"{self.name} on {self.env_id} ({split}, {s.episodes} episodes): score "
                f"{s.score:.2f}, mean J {s.mean:.6g} (J* {s.reference:.6g}, random "
                f"{s.random_mean:.6g}), gap {s.gap:.3g}, max violation {s.max_violation:.3g} "
                f"({s.share_violating:.0%} of episodes), {s.step_ms_median:.3f} ms/step"
            )
        return "\n".join(lines)


# ---- policies ---------------------------------------------------------------------------------
class _Checked:
    """A user's policy in the leaderboard's interface, every action checked.

    ``runner`` is what calls the policy: an :class:`~leaderboards.sandbox.Adapter` in this
    process, a :class:`~leaderboards.sandbox.ThreadRunner` (a step time limit in this process)
    or a :class:`~leaderboards.sandbox.PolicyWorker` (a worker process); each failure of it is
    raised as a :class:`PolicyError` naming the entry, the env, the episode seed and the step."""

    def __init__(
        self,
        runner: Adapter | ThreadRunner | PolicyWorker,
        name: str,
        env: gym.Env,
        env_id: str,
        step_time_limit: float | None,
    ):
        self.runner, self.name, self.env_id = runner, name, env_id
        space = env.action_space
        self._shape, self._low, self._high = space.shape, space.low, space.high
        self._limit = step_time_limit
        self._seed: int | None = None
        self._k = 0

    def _where(self) -> str:
        return f"{self.name!r} on {self.env_id}, episode seed {self._seed}, step {self._k}"

    def reset(self, seed: int | None = None) -> None:
        self._seed, self._k = seed, 0
        try:
            self.runner.reset(seed)
        except PolicyFailure as exc:
            raise PolicyError(f"{self._where()}: {exc}") from exc
        except BaseException as exc:  # (sys.exit in a policy is reported)
            raise PolicyError(f"{self._where()}: reset({seed}) raised {exc!r}") from exc

    def predict(self, obs: np.ndarray, state: Any = None, **_: Any) -> tuple[np.ndarray, Any]:
        t0 = time.perf_counter()
        try:
            raw = self.runner.act(obs)
            seconds = time.perf_counter() - t0
            a = as_action(raw)
        except PolicyFailure as exc:
            raise PolicyError(f"{self._where()}: {exc}") from exc
        except BaseException as exc:  # (sys.exit in a policy is reported)
            msg = str(as_failure(exc, "for an action"))
            raise PolicyError(f"{self._where()}: {msg}") from exc
        if self._limit is not None and seconds > self._limit:
            raise PolicyError(
                f"{self._where()}: the policy took {seconds:.3g} s for one action, more than "
                f"the step time limit of {self._limit:g} s"
            )
        if a.shape != self._shape:
            if a.size == int(np.prod(self._shape)) and (a.ndim == 0 or a.squeeze().ndim <= 1):
                a = a.reshape(self._shape)  # a number, or (1, n) from a vectorised predict
            else:
                raise PolicyError(
                    f"{self._where()}: action of shape {a.shape}, the action space has shape "
                    f"{self._shape} (bounds {self._low.tolist()} .. {self._high.tolist()})"
                )
        if not np.all(np.isfinite(a)):
            raise PolicyError(f"{self._where()}: action {a.tolist()} is not finite")
        self._k += 1
        return a, state


def provenance_of(policy: Any, source: str | Path | None = None) -> dict[str, Any]:
    """What identifies a policy: the SHA-256 of ``source`` (a file), or of the source file of the
    policy's class or function, its module and version (``__version__`` of the policy or of its
    package) where there is one."""
    plain = inspect.isfunction(policy) or inspect.ismethod(policy) or inspect.isclass(policy)
    target = policy if plain else type(policy)
    out: dict[str, Any] = {"object": f"{target.__module__}.{target.__qualname__}"}
    if source is None:
        try:
            source = inspect.getfile(target)
        except (TypeError, OSError):
            source = None
    out.update(_file_provenance(source))
    version = getattr(policy, "__version__", None)
    if version is None:
        root = sys.modules.get(target.__module__.split(".")[0])
        version = getattr(root, "__version__", None)
    if version is not None:
        out["version"] = str(version)
    return out


# ---- the evaluation ---------------------------------------------------------------------------
NAME_MAX = 100
"""Characters an entry's name may have (it is a column of the report's tables)."""


def _check(
    env_id: str, split: str, episodes: int | None, name: str, step_time_limit: float | None
) -> None:
    from ocp_envs.registry import get_info

    get_info(env_id)  # an unknown id raises, naming the known ones
    if split not in SPLITS:
        raise ValueError(f"split = {split!r} must be one of {', '.join(SPLITS)}")
    if episodes is not None and (
        isinstance(episodes, bool | np.bool_)
        or not isinstance(episodes, numbers.Integral)
        or not 1 <= episodes <= 1000
    ):
        raise ValueError(f"episodes = {episodes!r} must be an integer in [1, 1000]")
    if (
        not isinstance(name, str)
        or not name.strip()
        or "|" in name
        or not name.isprintable()
        or len(name) > NAME_MAX
    ):
        raise ValueError(
            f"name = {name!r} must be a non-empty string of at most {NAME_MAX} printable "
            "characters, without '|' or a line break"
        )
    if step_time_limit is not None and (
        isinstance(step_time_limit, bool | np.bool_)
        or not isinstance(step_time_limit, numbers.Real)
        or not 0 < step_time_limit < math.inf
    ):
        raise ValueError(
            f"step_time_limit = {step_time_limit!r} must be a number of seconds > 0 (or None: "
            "no limit)"
        )


def safe_file_name(name: str) -> str:
    """``name`` as one file name in the current folder: every character but letters, digits,
    ``.``, ``-`` and ``_`` becomes ``_`` (no folder, no absolute path, no hidden file)."""
    out = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".") or "_"
    return out[:NAME_MAX]


def _row(
    env_id: str, name: str, split: str, ep: Any, ref: float, kind_budget: str
) -> dict[str, Any]:
    return ep.row(
        job_key=job_key(env_id, name, kind_budget, 0),
        entry=name,
        env_id=env_id,
        split=split,
        budget=kind_budget,
        train_seed=0,
        reference=ref,
    )


def _job(env_id: str, name: str, kind: str, config: Mapping[str, Any], started: str) -> dict:
    return {
        "job_key": job_key(env_id, name, SUBMITTED if kind == SUBMITTED else "floor", 0),
        "entry": name,
        "env_id": env_id,
        "train_seed": 0,
        "kind": kind,
        "budget": SUBMITTED if kind == SUBMITTED else "floor",
        "config": json.dumps(dict(config), default=str),
        "train_env_steps": None,
        "train_seconds": None,
        "git_revision": git_revision(),
        "versions": json.dumps(versions()),
        "machine": machine(),
        "started_at": started,
        "finished_at": utc_now(),
    }


def _runner(
    policy: Any,
    make_policy: Callable[[gym.Env], Any] | None,
    env: gym.Env,
    env_id: str,
    kwargs: dict[str, Any],
    step_time_limit: float | None,
) -> Adapter | ThreadRunner | PolicyWorker:
    """What calls the policy on ``env``: a worker process for a :class:`PolicySource`, else the
    object itself (in a worker thread when there is a step time limit)."""
    if isinstance(policy, PolicySource):
        try:
            return PolicyWorker(policy, env_id, kwargs, step_time_limit)
        except PolicyFailure as exc:
            raise PolicyError(f"{policy.target!r} on {env_id}: {exc}") from exc
    if make_policy is not None:
        try:
            policy = make_policy(env)
        except (Exception, SystemExit, KeyboardInterrupt) as exc:
            raise ValueError(f"make_policy raised {as_failure(exc, 'for the env')}") from exc
    adapter = Adapter(policy)
    return ThreadRunner(adapter, step_time_limit) if step_time_limit is not None else adapter


def _stored_episodes(
    store: ResultsStore | None, env_id: str, splits: Sequence[str]
) -> dict[str, Any] | None:
    """The reference record of ``env_id`` in ``store``'s sweep, where it names its scored
    episodes (``"seeds"``, written since the replacement rule) and has ``J*`` for every seed
    of each of ``splits``; ``None`` otherwise (the references are then solved)."""
    if store is None:
        return None
    record = store.references().get(env_id)
    if not record or not record.get("seeds"):
        return None
    seeds = {str(int(s)) for s in record["seeds"]}
    for split in splits:
        have = {str(k) for k in (record.get(split) or {})}
        if not seeds <= have:
            return None
    return {
        **record,
        **{sp: {k: v for k, v in record[sp].items() if str(k) in seeds} for sp in splits},
    }


def evaluate_policy(
    policy: Any,
    env_id: str,
    *,
    split: str = "nominal",
    episodes: int | None = None,
    name: str = "submitted",
    step_time_limit: float | None = None,
    store: ResultsStore | str | Path | None = None,
    notes: str = "",
    provenance: Mapping[str, Any] | None = None,
    make_policy: Callable[[gym.Env], Any] | None = None,
) -> Evaluation:
    """Score ``policy`` on ``env_id``'s leaderboard episodes (module docstring).

    Args:
        policy: an object with SB3's ``predict``, or a callable ``obs -> action`` (ignored when
            ``make_policy`` is given), run in this process; or a ``"module:factory"`` /
            ``"file.py:factory"`` string or a :class:`~leaderboards.sandbox.PolicySource`, built
            and run in a worker process that is stopped if it hangs, exits or crashes
            (:mod:`leaderboards.sandbox`).
        env_id: a registered env id of a leaderboard suite, e.g. ``"ocp_envs/BatchReactor-v0"``.
        split: ``"nominal"`` (``gym.make(env_id)``), ``"robust"`` (perturbed parameters;
            each episode's reference is the optimum of its own perturbed plant) or ``"both"``.
        episodes: the first ``episodes`` of the leaderboard's evaluation seeds (1000, 1001, ...);
            ``None``: the evaluation seeds of the sweep in ``store`` (so that every episode has
            its random floor there), else the leaderboard's 10.
        name: the entry's name in the rows and the report (printable, at most 100 characters,
            no ``|``).
        step_time_limit: seconds one action (or ``reset``) may take (``None``: no limit). A
            policy in this process then runs in a worker thread and the evaluation stops at the
            deadline; a worker process is killed there.
        store: a results store (or its path / URL) to write the rows into, as one job of kind
            ``"submitted"``; the random floor's rows are added when the store has none for the
            env. ``None``: nothing is written.
        notes: free text kept with the rows' provenance.
        provenance: extra provenance fields (``ocp-envs evaluate`` passes the model's hash).
        make_policy: ``env -> policy``, to build the policy for the env being evaluated.

    Returns:
        the :class:`Evaluation`: rows, references, floors and the scores per split.

    Raises:
        ValueError: bad arguments, naming the value and the allowed range; a policy that cannot
            be built (import error, factory raised).
        PolicyError: the policy failed, hung or exited (the finished episodes are in its
            ``evaluation``).
        StoreConflict: another evaluation wrote the same entry into ``store`` first (this one's
            rows are in its ``evaluation``).
    """
    from baselines.policies import RandomPolicy
    from leaderboards.sandbox import cwd_path
    from leaderboards.suites import scored_episodes, suite_for

    _check(env_id, split, episodes, name, step_time_limit)
    if isinstance(policy, str):
        policy = PolicySource("factory", policy, path=cwd_path())
    if episodes is not None:
        episodes = int(episodes)
    if step_time_limit is not None:
        step_time_limit = float(step_time_limit)
    suite = suite_for(env_id)
    if name in suite.entry_map() or name in ("random", "constant", "zero"):
        raise ValueError(
            f"name = {name!r} is a built-in entry of suite {suite.name!r}; choose another name"
        )
    nominal_kwargs: dict[str, Any] = {}  # the nominal split is gym.make(env_id) as registered
    robust_own = suite.robust(env_id)
    splits: list[tuple[str, dict[str, Any]]] = []
    if split in ("nominal", "both"):
        splits.append(("nominal", nominal_kwargs))
    if split in ("robust", "both"):
        if not robust_own:
            raise ValueError(f"{env_id} has no robust split on the leaderboard; use 'nominal'")
        splits.append(("robust", dict(robust_own)))
    if isinstance(store, str | Path):  # opened once every argument is checked
        store = ResultsStore(store)
    if episodes is not None:
        seeds = eval_seeds(episodes)
    else:  # the sweep's own seeds, so that each episode has its random floor there
        stored = (store.sweep_args() or {}).get("seeds") if store is not None else None
        seeds = tuple(int(s) for s in stored) if stored else EVAL_SEEDS
    key = job_key(env_id, name, SUBMITTED, 0)
    if store is not None and store.has_job(key):
        raise ValueError(
            f"{store.where} already holds entry {name!r} on {env_id}: choose another name, or "
            "another store"
        )

    started = utc_now()
    prov = {**(provenance or {}), "name": name, "notes": notes}
    in_process = not isinstance(policy, PolicySource)
    if in_process and make_policy is None and "sha256" not in prov:
        prov = {**provenance_of(policy), **prov}
    out = Evaluation(name, env_id, provenance=prov)
    # the sweep's episodes: an episode whose reference is not certified is replaced by the
    # suite's rule (leaderboards.suites.scored_episodes), the same seeds the sweep scores; a
    # store's sweep has them in its reference record (read, not solved again)
    record = _stored_episodes(store, env_id, [n for n, _ in splits]) if episodes is None else None
    if record is not None:
        seeds = tuple(int(s) for s in record["seeds"])
        for split_name, _ in splits:
            out.references[split_name] = {int(s): float(j) for s, j in record[split_name].items()}
            out.reference_summary[split_name] = record
    else:
        chosen = scored_episodes(env_id, seeds, robust=split in ("robust", "both"))
        seeds = chosen.seeds
        for split_name, _ in splits:
            refs = chosen.nominal if split_name == "nominal" else chosen.robust
            out.references[split_name] = {int(s): float(r.objective) for s, r in refs.items()}
            out.reference_summary[split_name] = chosen.summary
    for split_name, kwargs in splits:
        env = gym.make(env_id, **kwargs)
        runner = None
        try:
            try:
                runner = _runner(policy, make_policy, env, env_id, kwargs, step_time_limit)
            except EvaluationError as exc:
                exc.evaluation = out
                raise
            if isinstance(runner, PolicyWorker):
                out.provenance = prov = {**runner.provenance, **prov}
            checked = _Checked(runner, name, env, env_id, step_time_limit)
            floor = RandomPolicy(env.action_space, seed=0)
            for seed in seeds:
                try:
                    ep = run_episode(env, checked, seed)
                except PolicyError as exc:
                    exc.evaluation = out
                    raise
                ref = out.references[split_name][seed]
                out.rows.append(_row(env_id, name, split_name, ep, ref, SUBMITTED))
                fl = run_episode(env, floor, seed)
                out.floor_rows.append(_row(env_id, "random", split_name, fl, ref, "floor"))
        finally:
            if runner is not None and hasattr(runner, "close"):
                runner.close()
            env.close()

    job = _job(env_id, name, SUBMITTED, {"provenance": prov, "env_kwargs": nominal_kwargs}, started)
    floor_job = _job(env_id, "random", "floor", {"seed": 0}, started)
    scale = {env_id: suite.score_scale}
    scored = scores(out.rows + out.floor_rows, [job, floor_job], scale)
    out.scores = {s.split: s for s in scored if s.entry == name}
    if store is not None:
        if not store.write_job(job, out.rows):
            raise StoreConflict(
                f"{store.where}: another evaluation wrote entry {name!r} on {env_id} while this "
                "one ran; this one's rows were not written (choose another name)",
                out,
            )
        has_floor = any(j["env_id"] == env_id and j["entry"] == "random" for j in store.jobs())
        if not has_floor:
            store.write_job(floor_job, out.floor_rows)
        if not store.references().get(env_id):
            j_nom = out.references.get("nominal", {})
            store.write_reference(
                env_id,
                float(np.mean(list(j_nom.values()))) if j_nom else math.nan,
                {
                    **out.reference_summary.get("nominal", {}),
                    "suite": suite.name,
                    "env_kwargs": nominal_kwargs,
                    "nominal": j_nom,
                    "robust": out.references.get("robust", {}),
                    "robust_kwargs": robust_own,
                },
            )
    return out
