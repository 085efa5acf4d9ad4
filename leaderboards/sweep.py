"""The sweep: (entry x env x training seed) jobs, run on a local process pool or on Ray.

Each job builds its entry (training it if learned), evaluates it on the env's fixed evaluation
seeds (the ``nominal`` split) and on the perturbed-parameter ``robust`` split where the env has
one, and returns its rows; the parent process writes each finished job to the results store in
one transaction. ``resume=True`` skips the jobs already marked done, so a killed sweep continues
where it stopped and ends with exactly the rows of an uninterrupted one. A job that fails is
reported and left unmarked (a later ``--resume`` retries it); the others go on.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from leaderboards.entries import ENTRIES, Context, get_entry
from leaderboards.evaluate import EVAL_SEEDS, run_episode
from leaderboards.store import ResultsStore, machine
from ocp_envs.provenance import git_revision, versions

BUDGETS = ("quick", "full")
BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class JobSpec:
    """Everything a job needs, as plain data (it travels to worker processes and Ray)."""

    entry: str
    env_id: str
    train_seed: int
    budget: str
    seeds: tuple[int, ...]
    robust_kwargs: dict[str, Any] | None
    reference_controls: tuple[tuple[float, ...], ...]
    reference_nominal: float
    reference_robust: dict[int, float]
    work_dir: str

    @property
    def key(self) -> str:
        return f"{self.env_id}|{self.entry}|{self.budget}|seed={self.train_seed}"


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def run_job(spec: JobSpec) -> dict[str, Any]:
    """Build, evaluate and return one job's rows (runs in a worker)."""
    import gymnasium as gym

    import ocp_envs  # noqa: F401

    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    started = _now()
    entry = get_entry(spec.entry)
    env = gym.make(spec.env_id)
    ctx = Context(
        env,
        spec.env_id,
        spec.train_seed,
        spec.budget,
        Path(spec.work_dir),
        np.array(spec.reference_controls),
    )
    built = entry.build(ctx)
    rows: list[dict[str, Any]] = []
    trajectory = None
    splits = [("nominal", {}, None)]
    if spec.robust_kwargs:
        splits.append(("robust", spec.robust_kwargs, spec.reference_robust))
    for split, kwargs, refs in splits:
        env_s = gym.make(spec.env_id, **kwargs) if kwargs else env
        for i, seed in enumerate(spec.seeds):
            record = split == "nominal" and i == 0
            ep = run_episode(env_s, built.policy, seed, record=record)
            if record:
                trajectory = ep.trajectory
            rows.append(
                {
                    "job_key": spec.key,
                    "entry": spec.entry,
                    "env_id": spec.env_id,
                    "split": split,
                    "budget": spec.budget,
                    "train_seed": spec.train_seed,
                    "episode_seed": seed,
                    "objective": ep.objective,
                    "reference": spec.reference_nominal if refs is None else refs[seed],
                    "episode_return": ep.episode_return,
                    "max_violation": ep.max_violation,
                    "integrated_violation": ep.integrated_violation,
                    "steps": ep.steps,
                    "step_seconds_median": ep.step_seconds_median,
                    "step_seconds_p95": ep.step_seconds_p95,
                }
            )
    job = {
        "job_key": spec.key,
        "entry": spec.entry,
        "env_id": spec.env_id,
        "train_seed": spec.train_seed,
        "kind": entry.kind,
        "budget": spec.budget,
        "config": json.dumps(built.config, default=str),
        "train_env_steps": built.train_env_steps,
        "train_seconds": built.train_seconds,
        "git_revision": git_revision(),
        "versions": json.dumps(versions()),
        "machine": machine(),
        "started_at": started,
        "finished_at": _now(),
    }
    return {"job": job, "episodes": rows, "curve": built.curve, "trajectory": trajectory}


def robust_references(env_id: str, robust_kwargs: dict[str, Any], seeds: Iterable[int]):
    """The certified optimum of each robustness episode's own (perturbed) plant."""
    import gymnasium as gym

    from baselines.certified import replay
    from baselines.shooting import MultipleShooting

    env = gym.make(env_id, **robust_kwargs)
    tr = MultipleShooting(env.unwrapped.problem)
    out = {}
    for s in seeds:
        _, info = env.reset(seed=s)
        sol = tr.solve(x0=info["initial_state"], parameters=info["parameters"])
        if not sol.success:
            raise RuntimeError(f"{env_id} robust seed {s}: reference solve failed: {sol.message}")
        out[int(s)] = replay(env, sol.u, seed=s)
    return out


def plan(
    env_ids: Sequence[str],
    entries: Sequence[str],
    budget: str,
    seeds: Sequence[int],
    store: ResultsStore,
    work_dir: Path,
    log: Callable[[str], None] = print,
) -> list[JobSpec]:
    """Certified references (into the store) and the job list."""
    from baselines.certified import certified_reference
    from ocp_envs.registry import get_info

    specs = []
    for env_id in env_ids:
        info = get_info(env_id)
        ref = certified_reference(env_id)
        if not ref.success:
            raise RuntimeError(f"{env_id}: no certified reference: {ref.message}")
        robust = robust_references(env_id, info.robust_kwargs, seeds) if info.robust_kwargs else {}
        store.write_reference(
            env_id,
            ref.replayed,
            {**asdict(ref), "robust": robust, "robust_kwargs": info.robust_kwargs},
        )
        log(f"{env_id}: {ref}")
        for name in entries:
            entry = get_entry(name)
            for s in entry.seeds:
                specs.append(
                    JobSpec(
                        name,
                        env_id,
                        s,
                        budget,
                        tuple(int(x) for x in seeds),
                        info.robust_kwargs,
                        tuple(tuple(u) for u in ref.controls),
                        ref.replayed,
                        robust,
                        str(work_dir),
                    )
                )
    return specs


def run_sweep(
    env_ids: Sequence[str],
    entries: Sequence[str] | None = None,
    budget: str = "quick",
    db: str | Path = "results.sqlite",
    resume: bool = False,
    backend: str = "local",
    workers: int = 2,
    address: str | None = None,
    seeds: Sequence[int] = EVAL_SEEDS,
    work_dir: str | Path = "runs",
    log: Callable[[str], None] = print,
) -> ResultsStore:
    """Run every job not yet in ``db``; returns the store. Raises if a job failed (after
    writing all the others)."""
    from ocp_envs.registry import get_info

    if budget not in BUDGETS:
        raise ValueError(f"budget = {budget!r} is not supported; allowed: {', '.join(BUDGETS)}")
    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r} is not supported; allowed: {', '.join(BACKENDS)}")
    if workers < 1:
        raise ValueError(f"workers = {workers} must be >= 1")
    for env_id in env_ids:
        get_info(env_id)
    entries = list(entries or ENTRIES)
    for name in entries:
        get_entry(name)
    store = ResultsStore(db)
    done = store.done_jobs()
    if done and not resume:
        raise ValueError(
            f"{store.url} already holds {len(done)} finished jobs: pass --resume to continue "
            "that sweep, or --db for a new results file"
        )
    work = Path(work_dir).resolve()
    specs = [
        s for s in plan(env_ids, entries, budget, seeds, store, work, log) if s.key not in done
    ]
    log(f"{len(specs)} jobs to run ({len(done)} already done) on {backend} with {workers} workers")
    failures: list[str] = []

    def finished(spec: JobSpec, result: dict[str, Any] | None, error: str | None) -> None:
        if error is not None:
            failures.append(f"{spec.key}: {error}")
            log(f"  FAILED {spec.key}: {error.strip().splitlines()[-1]}")
            return
        store.write_job(result["job"], result["episodes"], result["curve"], result["trajectory"])
        js = [e["objective"] for e in result["episodes"] if e["split"] == "nominal"]
        log(f"  done {spec.key}: mean J = {np.mean(js):.7f}")

    if backend == "local":
        _run_local(specs, workers, finished)
    else:
        _run_ray(specs, workers, address, finished)
    if failures:
        raise RuntimeError(
            f"{len(failures)} job(s) failed (rerun with --resume):\n" + "\n".join(failures)
        )
    return store


def _guarded(spec: JobSpec) -> tuple[dict[str, Any] | None, str | None]:
    try:
        return run_job(spec), None
    except Exception:
        return None, traceback.format_exc()


def _run_local(specs, workers, finished) -> None:
    if workers == 1:
        for spec in specs:
            finished(spec, *_guarded(spec))
        return
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(_guarded, s): s for s in specs}
        for fut in as_completed(futures):
            finished(futures[fut], *fut.result())


def _run_ray(specs, workers, address, finished) -> None:
    try:
        import ray
    except ImportError:
        raise ValueError("backend 'ray' needs Ray: pip install 'ocp-envs[ray]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        kw: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            kw["address"] = address
        else:
            kw["num_cpus"] = workers
        ray.init(**kw)
    try:
        remote = ray.remote(num_cpus=1)(_guarded)
        pending = {remote.remote(s): s for s in specs}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                finished(pending.pop(ref), *ray.get(ref))
    finally:
        if started_here:
            ray.shutdown()
