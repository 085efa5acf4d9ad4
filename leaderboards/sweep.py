"""The sweep: (entry x env x training seed) jobs, run on a local process pool or on Ray.

Each env is planned first: its references on both splits (the suite's optimum of every
evaluation episode) and the random floor, written to the store before any of its jobs runs. On
the local pool the planning of each env is itself a task on the workers, ahead of every job:
the reference solves of all envs spread over the workers, and the jobs follow as workers free
up, the controllers first, then the learned jobs (:data:`_ORDER`).

Each job builds its entry (training it if learned), evaluates it on the env's fixed evaluation
seeds (the ``nominal`` split) and on the perturbed-parameter ``robust`` split where the env has
one, and returns its rows; the parent process writes each finished job to the results store in
one transaction. ``resume=True`` skips the jobs already marked done, so a killed sweep continues
where it stopped and ends with exactly the rows of an uninterrupted one; a resume must repeat
the sweep's budget, evaluation seeds, envs and entries (kept in the store), else it is refused.
A job that fails is reported and left unmarked (a later ``--resume`` retries it); the others go
on. Two sweeps (``--resume``) may share one store: each skips the jobs that the other has
finished before it starts them, and a job that both ran is written once.

The local pool's workers die with the sweep: a SIGKILLed sweep leaves no worker behind (on
Linux the kernel kills them, ``PR_SET_PDEATHSIG``; elsewhere a watchdog thread in each worker
exits when its parent is gone), and the multiprocessing resource tracker then exits too.
"""

from __future__ import annotations

import ctypes
import heapq
import itertools
import json
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from baselines.rl.algorithms import BUDGETS
from leaderboards.entries import EntryContext
from leaderboards.evaluate import EVAL_SEEDS, run_batch, run_episode
from leaderboards.store import ResultsStore, StoreError, machine
from ocp_envs.provenance import git_revision, path_in_checkout, utc_now, versions

BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class JobSpec:
    """Everything a job needs, as plain data (it travels to worker processes and Ray)."""

    entry: str
    env_id: str
    train_seed: int
    budget: str
    seeds: tuple[int, ...]
    robust_kwargs: dict[str, Any] | None  # the robust split's env arguments (all of them)
    reference_controls: dict[str, dict[int, tuple[tuple[float, ...], ...]]]  # certified entry
    reference_nominal: dict[int, float]  # J* per evaluation seed
    reference_robust: dict[int, float]
    work_dir: str
    plateau: dict[str, Any] | None = None  # a learned job's score anchors (plateau criterion)
    rl_backend: str = "sb3"  # a learned job's training library (baselines.rl.train's backend)
    # checkout paths the job's git revision does not count as changes: the sweep's own dump
    # folder, which fills with the finished jobs while the sweep runs
    revision_ignore: tuple[str, ...] = ()

    @property
    def key(self) -> str:
        return job_key(self.env_id, self.entry, self.budget, self.train_seed)


def job_key(env_id: str, entry: str, budget: str, train_seed: int) -> str:
    """The results store's key of one job."""
    return f"{env_id}|{entry}|{budget}|seed={train_seed}"


def run_job(spec: JobSpec) -> dict[str, Any]:
    """Build, evaluate and return one job's rows (runs in a worker); each episode row carries
    the actions of its episode (:meth:`~leaderboards.evaluate.Episode.row`), which the store
    keeps for ``ocp-envs verify``."""
    import gymnasium as gym

    import ocp_envs  # noqa: F401
    from leaderboards.suites import get_entry

    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    started = utc_now()
    entry = get_entry(spec.entry, spec.env_id)
    env = gym.make(spec.env_id)  # the nominal split: the registered id, no arguments
    ctx = EntryContext(
        env,
        spec.env_id,
        spec.train_seed,
        spec.budget,
        Path(spec.work_dir),
        {
            split: {int(k): np.array(u) for k, u in per_seed.items()}
            for split, per_seed in spec.reference_controls.items()
        },
        {},
        spec.plateau,
        spec.rl_backend,
    )
    built = entry.build(ctx)
    rows: list[dict[str, Any]] = []
    trajectory = None
    splits = [("nominal", None, spec.reference_nominal)]
    if spec.robust_kwargs:
        splits.append(("robust", spec.robust_kwargs, spec.reference_robust))
    for split, kwargs, refs in splits:
        policy = built.per_split.get(split, built.policy)
        nominal = split == "nominal"
        if getattr(policy, "batched", False):  # every seed in one vector env, one batch a step
            episodes = run_batch(spec.env_id, policy, spec.seeds, kwargs or {}, record=nominal)
        else:
            env_s = gym.make(spec.env_id, **kwargs) if kwargs is not None else env
            episodes = [
                run_episode(env_s, policy, seed, record=nominal and i == 0)
                for i, seed in enumerate(spec.seeds)
            ]
        if nominal:
            trajectory = episodes[0].trajectory
        for seed, ep in zip(spec.seeds, episodes, strict=True):
            rows.append(
                ep.row(
                    job_key=spec.key,
                    entry=spec.entry,
                    env_id=spec.env_id,
                    split=split,
                    budget=spec.budget,
                    train_seed=spec.train_seed,
                    reference=refs[seed],
                )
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
        "git_revision": git_revision(ignore=spec.revision_ignore),
        "versions": json.dumps(versions()),
        "machine": machine(),
        "started_at": started,
        "finished_at": utc_now(),
    }
    return {"job": job, "episodes": rows, "curve": built.curve, "trajectory": trajectory}


@dataclass(frozen=True)
class EnvPlan:
    """One env's part of a sweep, as plain data: its reference record for the store and its
    jobs. Computing it (the references, the random floor) is the costly part of planning; on
    the local pool it runs on the sweep's workers (:func:`plan_env`)."""

    env_id: str
    j_star: float  # mean J* over the nominal evaluation seeds
    details: dict[str, Any]  # the reference record's details (leaderboards.store)
    specs: tuple[JobSpec, ...]

    @property
    def message(self) -> str:
        return f"{self.env_id}: J* = {self.j_star:.10g} ({self.details['suite']})"


def _names(
    env_id: str, entries: Sequence[str] | None, log: Callable[[str], None] = print
) -> list[str]:
    """The entries of ``env_id``'s suite that the sweep runs (all, or those of ``entries``)."""
    from leaderboards.suites import suite_for

    suite = suite_for(env_id)
    own = suite.entry_map()
    if entries is None:
        return list(own)
    skipped = [n for n in entries if n not in own]
    if skipped:
        log(f"{env_id}: entries {skipped} do not apply (suite {suite.name!r}); skipped")
    return [n for n in entries if n in own]


def env_job_keys(env_id: str, names: Sequence[str], budget: str) -> list[str]:
    """The keys of ``env_id``'s jobs for entries ``names`` at ``budget``."""
    from leaderboards.suites import suite_for

    suite = suite_for(env_id)
    own = suite.entry_map()
    return [job_key(env_id, n, budget, s) for n in names for s in suite.seeds_of(own[n], budget)]


def plan_env(
    env_id: str,
    names: Sequence[str],
    budget: str,
    seeds: Sequence[int],
    work_dir: str | Path,
    rl_backends: Mapping[str, str] | None = None,
) -> EnvPlan:
    """References and jobs of one env: its suite's (:mod:`leaderboards.suites`) references on
    both splits, the random floor if a learned entry needs it, one job per entry and training
    seed. Pure computation (no store, no log): it may run in a worker."""
    from leaderboards.suites import scored_episodes, suite_for

    t0 = time.perf_counter()
    suite = suite_for(env_id)
    own = suite.entry_map()
    # the nominal split is gym.make(id); the robust one the suite's robust_kwargs; an episode
    # whose reference is not certified is replaced by the suite's rule, if it has one
    scored = scored_episodes(env_id, seeds)
    seeds, nominal, robust, summary = scored.seeds, scored.nominal, scored.robust, scored.summary
    robust_own = suite.robust(env_id)
    robust_kwargs = dict(robust_own) if robust_own else None
    j_nominal = {s: r.objective for s, r in nominal.items()}
    j_robust = {s: r.objective for s, r in robust.items()}
    j_star = float(np.mean(list(j_nominal.values())))
    details = {
        **summary,
        "suite": suite.name,
        "env_kwargs": {},  # the nominal split's (none: gym.make(id); ocp-envs verify reads it)
        "nominal": j_nominal,
        "robust": j_robust,
        "robust_kwargs": robust_own,
    }
    controls = {
        "nominal": {s: tuple(map(tuple, r.controls)) for s, r in nominal.items()},
        "robust": {s: tuple(map(tuple, r.controls)) for s, r in robust.items()},
    }
    anchors = None
    if any(own[n].kind == "learned" for n in names):
        anchors = {
            "j_star": j_star,
            "j_random": random_floor(env_id, {}, seeds),
            "scale": suite.score_scale,
        }
    details["plan_seconds"] = time.perf_counter() - t0  # one core: the report's compute
    specs = [
        JobSpec(
            name,
            env_id,
            s,
            budget,
            tuple(int(x) for x in seeds),
            robust_kwargs,
            controls if name == "certified-optimum" else {},
            j_nominal,
            j_robust,
            str(work_dir),
            anchors if own[name].kind == "learned" else None,
            (rl_backends or {}).get(name, "sb3"),
        )
        for name in names
        for s in suite.seeds_of(own[name], budget)
    ]
    return EnvPlan(env_id, j_star, details, tuple(specs))


def _record(store: ResultsStore, p: EnvPlan, log: Callable[[str], None]) -> None:
    """Write ``p``'s reference record; the planning time adds to that of earlier runs of the
    sweep (a resume plans again), so that the report's compute counts every one."""
    before = float(store.references().get(p.env_id, {}).get("plan_seconds", 0.0))
    details = {**p.details, "plan_seconds": before + float(p.details.get("plan_seconds", 0.0))}
    store.write_reference(p.env_id, p.j_star, details)
    log(p.message)


def random_floor(env_id: str, env_kwargs: dict[str, Any], seeds: Sequence[int]) -> float:
    """The mean objective of the ``random`` entry (training seed 0) over the nominal evaluation
    episodes ``seeds``: the score's 0, as the plateau criterion of the learned jobs needs it
    before the random entry's own job has run (the same policy and episodes: the same
    number)."""
    import gymnasium as gym

    from baselines.policies import RandomPolicy

    env = gym.make(env_id, **env_kwargs)
    try:
        policy = RandomPolicy(env.action_space, seed=0)
        return float(np.mean([run_episode(env, policy, int(s)).objective for s in seeds]))
    finally:
        env.close()


def dump_in_checkout(dump: str | Path | None) -> tuple[str, ...]:
    """The ``ignore`` of :func:`~ocp_envs.provenance.git_revision` for a sweep's dump folder:
    its path in the checkout when it lies inside (it fills with job files as the sweep runs),
    else nothing."""
    inside = path_in_checkout(dump) if dump is not None else None
    return (inside,) if inside else ()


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
    dump: str | Path | None = None,
    rl_backends: Mapping[str, str] | None = None,
) -> ResultsStore:
    """Run every job not yet in ``db``; returns the store. Raises if a job failed (after
    writing all the others).

    ``dump``: a folder of :meth:`ResultsStore.dump` that carries the sweep across machines:
    what it holds is loaded into ``db`` first (a resume then skips those jobs), and every
    reference record and finished job is written into it as it lands in the store.

    ``rl_backends``: the training library of a learned entry, by algorithm (``{"sac": "sbx"}``;
    the others ``"sb3"``), part of the sweep's arguments (a resume cannot change it)."""
    from leaderboards.suites import all_entry_names
    from ocp_envs.registry import get_info

    if budget not in BUDGETS:
        raise ValueError(f"budget = {budget!r} is not supported; allowed: {', '.join(BUDGETS)}")
    if backend not in BACKENDS:
        raise ValueError(f"backend = {backend!r} is not supported; allowed: {', '.join(BACKENDS)}")
    if workers < 1:
        raise ValueError(f"workers = {workers} must be >= 1")
    for env_id in env_ids:
        get_info(env_id)
    if entries:
        known = all_entry_names()
        for name in entries:
            if name not in known:
                raise ValueError(f"unknown entry or algorithm {name!r}; known: {', '.join(known)}")
    backends = check_rl_backends(rl_backends)
    store = ResultsStore(db)
    ignore = dump_in_checkout(dump)  # a dump inside the checkout keeps its revision clean
    if dump is not None and (Path(dump) / "meta.json").is_file():
        log(f"{store.load(dump)} finished job(s) loaded from {dump}")
        revisions = sorted({j["git_revision"] for j in store.jobs()})
        here = git_revision(ignore=ignore)
        if revisions and revisions != [here]:
            log(
                f"note: the stored jobs ran at {', '.join(revisions)}; this sweep runs at {here}: "
                "the report will name every revision (run from a checkout of the stored one "
                "to keep the report to one)"
            )
    # checked against (and recorded in) the store before anything is computed
    done = store.claim_sweep(sweep_args(env_ids, entries, budget, seeds, backends), resume)
    work = Path(work_dir).resolve()
    chosen = list(entries) if entries else None
    todo: list[tuple[str, list[str]]] = []  # the envs to plan, each with its entries
    n_jobs = 0
    for env_id in env_ids:
        names = _names(env_id, chosen, log)
        left = [k for k in env_job_keys(env_id, names, budget) if k not in done]
        if left:
            todo.append((env_id, names))
            n_jobs += len(left)
    log(f"{n_jobs} jobs to run ({len(done)} already done) on {backend} with {workers} workers")
    failures: list[str] = []

    def dumped(keys: Sequence[str]) -> None:
        if dump is None:
            return
        try:
            store.dump(dump, keys)
        except (OSError, StoreError) as exc:  # the store has it: `ocp-envs store dump` redoes it
            failures.append(f"dump into {dump}: {exc}")
            log(f"  FAILED dump into {dump}: {exc}")

    dumped([])

    def finished(spec: JobSpec, result: dict[str, Any] | None, error: str | None) -> None:
        if error is not None:
            failures.append(f"{spec.key}: {error}")
            log(f"  FAILED {spec.key}: {error.strip().splitlines()[-1]}")
            return
        if not store.write_job(
            result["job"], result["episodes"], result["curve"], result["trajectory"]
        ):
            log(f"  dropped {spec.key}: another sweep on this store has written it")
            return
        js = [e["objective"] for e in result["episodes"] if e["split"] == "nominal"]
        log(f"  done {spec.key}: mean J = {np.mean(js):.7f}")
        dumped([spec.key])

    def taken(spec: JobSpec) -> bool:
        if store.has_job(spec.key):
            log(f"  skip {spec.key}: another sweep on this store has finished it")
            return True
        return False

    def planned(env_id: str, result: EnvPlan | None, error: str | None) -> list[JobSpec]:
        if error is not None:  # its jobs cannot run; the other envs go on
            failures.append(f"{env_id} (references): {error}")
            log(f"  FAILED {env_id} (references): {error.strip().splitlines()[-1]}")
            return []
        _record(store, result, log)
        dumped([])
        return [replace(s, revision_ignore=ignore) for s in result.specs if s.key not in done]

    if backend == "local":
        plans = [
            (env_id, names, budget, tuple(seeds), str(work), backends) for env_id, names in todo
        ]
        _run_local(plans, planned, workers, finished, taken)
    else:
        specs = []
        for env_id, names in todo:  # references in this process, then every job on Ray
            plan = (env_id, names, budget, seeds, str(work), backends)
            specs += planned(env_id, *_guarded_plan(plan))
        _run_ray(specs, workers, address, finished)
    if failures:
        raise RuntimeError(
            f"{len(failures)} of the sweep's jobs or reference solves failed (the rest is in "
            "the store; rerun with --resume):\n" + "\n".join(failures)
        )
    return store


def sweep_args(
    env_ids: Sequence[str],
    entries: Sequence[str] | None,
    budget: str,
    seeds: Sequence[int],
    rl_backends: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The arguments that define a sweep's rows, as the store keeps them (the RL backends only
    where one is not SB3, so that a store of a sweep from before the option resumes)."""
    out: dict[str, Any] = {
        "budget": budget,
        "seeds": sorted({int(s) for s in seeds}),
        "envs": sorted(set(env_ids)),
        "entries": sorted(set(entries)) if entries else None,
    }
    other = {a: b for a, b in sorted((rl_backends or {}).items()) if b != "sb3"}
    if other:
        out["rl_backends"] = other
    return out


def sweep_command(args: Mapping[str, Any]) -> str:
    """An ``ocp-envs leaderboard`` command that makes the rows of a sweep with the stored
    arguments ``args`` (:func:`sweep_args`): the options that differ from the defaults, in
    order. Where rows go (``--db``, ``--dump``) and how many run at once (``--workers``) do
    not change a row and are left out."""
    import shlex

    from leaderboards.evaluate import SWEEP_EPISODES, eval_seeds
    from leaderboards.suites import default_env_ids

    budget = str(args.get("budget", "quick"))
    parts = ["ocp-envs", "leaderboard", "--budget", budget]
    envs = sorted(args.get("envs") or [])
    if envs and envs != sorted(default_env_ids()):
        for env_id in envs:
            parts += ["--env", env_id]
    if args.get("entries"):
        parts += ["--entries", ",".join(args["entries"])]
    seeds = sorted(int(s) for s in args.get("seeds") or [])
    if seeds and seeds != sorted(eval_seeds(SWEEP_EPISODES.get(budget, len(seeds)))):
        parts += ["--episodes", str(len(seeds))]
        if seeds != sorted(eval_seeds(len(seeds))):  # seeds no option of the command gives
            parts += [f"(evaluation seeds {', '.join(map(str, seeds))})"]
    for algo, backend in sorted((args.get("rl_backends") or {}).items()):
        parts += ["--rl-backend", f"{algo}={backend}"]
    return " ".join(p if p.startswith("(") else shlex.quote(p) for p in parts)


def check_rl_backends(rl_backends: Mapping[str, str] | None) -> dict[str, str]:
    """``rl_backends`` checked: algorithms of :data:`~baselines.rl.algorithms.ALGOS`, backends
    of :data:`~baselines.rl.algorithms.BACKENDS`, the chosen backend installed."""
    import importlib.util

    from baselines.rl.algorithms import ALGOS, BACKENDS

    out = {}
    for algo, backend in (rl_backends or {}).items():
        if algo not in ALGOS:
            raise ValueError(f"RL backend for {algo!r}: unknown algorithm; allowed: {ALGOS}")
        if backend not in BACKENDS:
            raise ValueError(f"RL backend {backend!r} for {algo}: allowed: {', '.join(BACKENDS)}")
        if backend == "sbx" and importlib.util.find_spec("sbx") is None:
            raise ValueError(
                f"RL backend sbx for {algo}: sbx is not installed (pip install -e '.[jax]')"
            )
        out[algo] = backend
    return out


PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def die_with_parent(parent: int, use_prctl: bool = True, period: float = 0.5) -> None:
    """Pool initializer: end this worker when process ``parent`` (the sweep) is gone.

    On Linux the kernel sends SIGKILL when the parent dies (``prctl(PR_SET_PDEATHSIG)``; it
    also reaches a worker busy in C code that holds the GIL). A daemon thread polls
    ``os.getppid()`` every ``period`` seconds and exits the process when it changes: the
    portable fallback. A parent that died before this ran is seen at once. Either way the
    worker stops holding the resource tracker's pipe, and the tracker exits."""
    if use_prctl and sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(period)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="die-with-parent", daemon=True).start()


def _guarded(spec: JobSpec) -> tuple[dict[str, Any] | None, str | None]:
    try:
        return run_job(spec), None
    except Exception:
        return None, traceback.format_exc()


PlanArgs = tuple[str, Sequence[str], str, Sequence[int], str, Mapping[str, str]]
"""The arguments of :func:`plan_env`: env id, entries, budget, evaluation seeds, work dir."""


def _guarded_plan(args: PlanArgs) -> tuple[EnvPlan | None, str | None]:
    try:
        return plan_env(*args), None
    except Exception:
        return None, traceback.format_exc()


def _guarded_task(task: tuple[str, Any]) -> tuple[Any, str | None]:
    tag, item = task
    return _guarded_plan(item) if tag == "plan" else _guarded(item)


_ORDER = {"controller": 0, "learned": 1}
"""Jobs start in this order of their entry's kind (the rest after), so that the sweep does not
end on one long job beside an idle worker: a controller's evaluation can be the longest job of
a quick sweep (the truck's preview NMPC solves an NLP at every step), and at the full budget
the learned jobs, which then take far longer, follow the controllers within minutes."""


def _run_local(
    plans: Sequence[PlanArgs],
    planned: Callable[[str, EnvPlan | None, str | None], list[JobSpec]],
    workers: int,
    finished: Callable[[JobSpec, dict[str, Any] | None, str | None], None],
    taken: Callable[[JobSpec], bool] = lambda spec: False,
) -> None:
    """Plan every env of ``plans`` and run its jobs, in this process (``workers == 1``) or on a
    spawn pool whose workers die with this process.

    Each of ``plans`` (the arguments of :func:`plan_env`) is one task on the workers, ahead of
    every job; when it ends, ``planned(env_id, plan, error)`` records it and returns the jobs
    to queue. Jobs are handed out one at a time as workers free up, in the order of
    :data:`_ORDER` (then as queued), each after asking ``taken`` (finished meanwhile by
    another sweep on the store: skipped)."""
    from leaderboards.suites import get_entry

    todo_plans = list(plans)
    queue: list[tuple[int, int, JobSpec]] = []  # a heap of (kind order, arrival, spec)
    arrival = itertools.count()

    def next_task() -> tuple[str, Any] | None:
        if todo_plans:
            return ("plan", todo_plans.pop(0))
        while queue:
            spec = heapq.heappop(queue)[2]
            if not taken(spec):
                return ("job", spec)
        return None

    def ended(task: tuple[str, Any], result: Any, error: str | None) -> None:
        tag, item = task
        if tag == "job":
            finished(item, result, error)
            return
        for spec in planned(item[0], result, error):
            order = _ORDER.get(get_entry(spec.entry, spec.env_id).kind, len(_ORDER))
            heapq.heappush(queue, (order, next(arrival), spec))

    if workers == 1:
        while (task := next_task()) is not None:
            ended(task, *_guarded_task(task))
        return
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    with ProcessPoolExecutor(
        max_workers=workers,
        mp_context=get_context("spawn"),
        initializer=die_with_parent,
        initargs=(os.getpid(),),
    ) as pool:
        running: dict[Future, tuple[str, Any]] = {}

        def top_up() -> None:
            while len(running) < workers and (task := next_task()) is not None:
                running[pool.submit(_guarded_task, task)] = task

        top_up()
        while running:
            ready, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in ready:
                task = running.pop(fut)
                ended(task, *fut.result())
            top_up()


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
