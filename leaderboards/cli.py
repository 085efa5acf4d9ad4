"""The ``ocp-envs`` command line (the top layer: it may use every package).

- ``list``: every registered env with its action and observation sizes and reference value;
- ``solve``: compute (or read from the cache) an env's certified optimum
  (:mod:`baselines.certified`);
- ``train``: train an RL agent on an env (:mod:`baselines.rl`);
- ``tune``: tune an RL agent's hyperparameters on an env with Optuna, resumably, and
  (``--write``) write the winner into ``baselines/rl/hyperparams/<algo>.yml``
  (:mod:`baselines.rl.tuning`);
- ``identify``: estimate a plant's unknown parameters from a seeded experiment
  (:mod:`baselines.identification`) and print the estimate, its errors and the metrics;
- ``evaluate``: score your own policy (``--policy module:factory`` or ``--sb3 model.zip``) on an
  env's leaderboard episodes, optionally into a results store (:mod:`leaderboards.submit`);
- ``report``: render the report of a results store without running anything;
- ``store dump`` / ``store load``: a results store as a folder of per-job files and back, to
  carry a long sweep from one machine to the next (:meth:`leaderboards.store.ResultsStore.dump`);
- ``verify``: replay the stored actions of a store's episodes and check the stored objectives and
  violations (:mod:`leaderboards.verify`);
- ``leaderboard``: run the sweep of :mod:`leaderboards.sweep`, score every entry, write the
  report.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def _cmd_list(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from ocp_envs.registry import ENVS

    rows = []
    for info in ENVS:
        env = gym.make(info.id)
        rows.append(
            (
                info.id,
                str(env.action_space.shape[0]),
                str(env.observation_space.shape[0]),
                info.reference,
                info.summary,
            )
        )
        env.close()
    header = ("env id", "act", "obs", "reference value", "description")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    for r in [header, *rows]:
        print("  ".join(c.ljust(w) for c, w in zip(r[:4], widths, strict=True)) + "  " + r[4])
    return 0


def parse_env_args(pairs: Sequence[str] | None) -> dict:
    """``["n_steps=100", "p1=1.2"]`` -> ``{"n_steps": 100, "p1": 1.2}`` (values read as JSON
    where they parse, else kept as strings; a name given twice is refused)."""
    import json

    out = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.isidentifier():
            raise ValueError(f"--arg {pair!r} must look like name=value (e.g. n_steps=100)")
        if key in out:
            raise ValueError(f"--arg {key} is given twice ({key}={out[key]!r} and {pair!r})")
        try:
            out[key] = json.loads(value)
        except ValueError:
            out[key] = value
    return out


SOLVE_EXIT_CODES = {"certified": 0, "not certified": 1, "infeasible": 3, "limit": 4, "failed": 5}
"""``ocp-envs solve``'s exit status by outcome (2: bad arguments)."""


def _cmd_solve(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from baselines.certified import DEFAULT_TIME_LIMIT, cache_dir, solve_limited
    from baselines.ocp import SOLVERS
    from ocp_envs.registry import get_info

    kwargs = parse_env_args(args.arg)
    get_info(args.env_id)
    if "render_mode" in kwargs:
        raise ValueError(
            f"--arg render_mode={kwargs['render_mode']} : solve renders nothing (the optimum is "
            "computed, not shown); drop it"
        )
    if args.solver not in SOLVERS:
        raise ValueError(
            f"--solver {args.solver!r} is not supported; allowed: {', '.join(SOLVERS)}"
        )
    if args.time_limit is None:
        args.time_limit = DEFAULT_TIME_LIMIT
    if not args.time_limit > 0:
        raise ValueError(f"--time-limit {args.time_limit:g} must be > 0 seconds")
    if args.max_iter is not None and args.max_iter < 1:
        raise ValueError(f"--max-iter {args.max_iter} must be >= 1")
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} must be >= 0")
    gym.make(args.env_id, **kwargs).close()  # a bad --arg fails here, in one line
    progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    ref = solve_limited(
        args.env_id,
        kwargs,
        seed=args.seed,
        solver=args.solver,
        time_limit=args.time_limit,
        max_iter=args.max_iter,
        use_cache=not args.no_cache,
        progress=progress,
    )
    print(ref)
    if not args.no_cache and ref.success:
        print(f"cached in {cache_dir()}")
    return SOLVE_EXIT_CODES[ref.outcome]


def _cmd_train(args: argparse.Namespace) -> int:
    from pathlib import Path

    from baselines.rl import train
    from ocp_envs.registry import get_info

    get_info(args.env_id)
    out = Path(
        args.out or Path("runs") / args.env_id.replace("/", "__") / f"{args.algo}-{args.seed}"
    )
    res = train(
        args.env_id,
        args.algo,
        args.seed,
        timesteps=args.timesteps,
        out_dir=out,
        env_kwargs=parse_env_args(args.arg),
        budget=args.budget,
        progress_bar=not args.no_progress and sys.stdout.isatty(),
        backend=args.backend,
        hyperparams={"n_envs": args.n_envs} if args.n_envs else None,
        native=bool(args.n_envs),
    )
    last = res.learning_curve[-1] if res.learning_curve else None
    print(
        f"trained {args.algo} on {args.env_id} (seed {args.seed}): {res.env_steps} env steps "
        f"in {res.wall_seconds:.1f} s ({res.steps_per_second:.0f} steps/s)"
        + (f"; last training episodes' mean J = {last[2]:.6f}" if last else "")
    )
    print(f"model: {res.model_path}\nconfig: {res.config_path} (git {res.git_revision})")
    return 0


def _cmd_tune(args: argparse.Namespace) -> int:
    from baselines.rl.algorithms import ALGOS

    algo = args.algo.lower()
    if algo not in ALGOS:  # checked before torch and optuna are imported
        raise ValueError(f"unknown algorithm {args.algo!r}; allowed: {', '.join(ALGOS)}")
    from baselines.rl.training import load_hyperparams
    from baselines.rl.tuning import STEPS_RANGE, TRIALS_RANGE, TUNE_EVAL_SEEDS, tune
    from ocp_envs.registry import get_info

    get_info(args.env)
    lo, hi = TRIALS_RANGE
    if not lo <= args.trials <= hi:
        raise ValueError(f"--trials {args.trials} must be in [{lo}, {hi}]")
    steps = args.steps
    if steps is None:
        steps = int(load_hyperparams(algo, args.env)["quick_n_timesteps"])
    lo, hi = STEPS_RANGE
    if not lo <= steps <= hi:
        raise ValueError(f"--steps {steps} must be in [{lo}, {hi}] env steps")
    if args.eval_episodes < 1:
        raise ValueError(f"--eval-episodes {args.eval_episodes} must be >= 1")
    if args.timeout is not None and not args.timeout > 0:
        raise ValueError(f"--timeout {args.timeout:g} must be > 0 seconds")
    if any(s < 0 for s in args.train_seed or []):
        raise ValueError(f"--train-seed {min(args.train_seed)} must be >= 0")
    start = TUNE_EVAL_SEEDS[0]
    res = tune(
        args.env,
        algo,
        n_trials=args.trials,
        train_steps=steps,
        train_seeds=tuple(args.train_seed or (0,)),
        eval_seeds=tuple(range(start, start + args.eval_episodes)),
        sampler_seed=args.sampler_seed,
        storage=args.storage,
        write=args.write,
        timeout=args.timeout,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
        backend=args.backend,
        env_kwargs=parse_env_args(args.arg),
    )
    s = res.summary
    best, cur = s["best"], s["current_entry"]
    if best is not None:
        print(f"best: trial {best['trial']}, value {best['value']:.6g}, params {best['params']}")
    if cur is not None:
        print(f"current entry (trial {cur['trial']}): value {cur['value']:.6g}")
    print(f"{'written' if res.written else 'not written'}: {s['written_why']}")
    print(f"summary: {res.summary_path}")
    return 0


def _grouped(values: dict[str, int], unit: str) -> str:
    """``{env_id: n}`` as one phrase: ``"3,000 env steps"`` when all agree, else the most
    common value for "the other envs" and the rest named, e.g. ``"3,000 env steps (5,000 on
    BatchReactor-v0)"``."""
    counts: dict[int, int] = {}
    for v in values.values():
        counts[v] = counts.get(v, 0) + 1
    common = max(counts, key=lambda v: (counts[v], -v))
    others = [
        f"{v:,} on {', '.join(e.split('/')[-1] for e, w in values.items() if w == v)}"
        for v in counts
        if v != common
    ]
    plural = unit if common != 1 else unit.removesuffix("s")
    return f"{common:,} {plural}" + (f" ({'; '.join(others)})" if others else "")


def budget_note(
    budget: str, env_ids: Sequence[str], rl_backends: dict[str, str] | None = None
) -> str:
    """The RL training budgets of a sweep, read from the hyperparameter files: each
    algorithm's env steps per training seed and the training seeds, per env where they
    differ, and the training library of each algorithm that is not SB3."""
    from pathlib import Path

    import yaml

    from baselines.rl.algorithms import ALGOS
    from leaderboards.entries import GENERIC
    from leaderboards.suites import suite_for

    key = "n_timesteps" if budget == "full" else "quick_n_timesteps"
    folder = Path(__file__).resolve().parent.parent / "baselines" / "rl" / "hyperparams"
    quick_path = folder / "quick.yml"  # the quick budgets, {algo: {entry: steps}}
    quick = (yaml.safe_load(quick_path.read_text()) or {}) if quick_path.is_file() else {}
    parts = []
    for algo in ALGOS:
        path = folder / f"{algo}.yml"
        if not path.is_file():
            continue
        data = yaml.safe_load(path.read_text()) or {}
        budgets = quick.get(algo) or {}
        for name in data:  # an entry the quick file does not list takes its default
            steps = budgets.get(name, budgets.get("default"))
            if isinstance(data.get(name), dict) and steps is not None:
                data[name] = {**data[name], "quick_n_timesteps": steps}
        steps_of = {}
        for env_id in env_ids:
            hp = data.get(env_id) or data.get("default") or {}
            if key in hp:
                steps_of[env_id] = int(float(hp[key]))
        if steps_of:
            parts.append(f"{algo.upper()} {_grouped(steps_of, 'env steps')}")
    where = f"`{key}` of baselines/rl/hyperparams/*.yml"
    if budget != "full":
        where = "baselines/rl/hyperparams/quick.yml"
    seeds_of = {e: len(suite_for(e).seeds_of(GENERIC[ALGOS[0]], budget)) for e in env_ids}
    seeds = _grouped(seeds_of, "training seeds") if seeds_of else "no training seeds"
    cap = ", each a cap: training stops at its plateau" if parts else ""
    other = sorted((a, b) for a, b in (rl_backends or {}).items() if b != "sb3")
    libs = [f"{a.upper()} trained with {b}" for a, b in other]
    lib = f"; {', '.join(libs)} (the others with stable-baselines3)" if libs else ""
    return f"{budget} ({'; '.join(parts)} per training seed{cap}; {seeds}{lib}; {where})"


def sweep_of(
    args: argparse.Namespace,
) -> tuple[list[str], list[str] | None, tuple[int, ...], dict[str, str]]:
    """The arguments of ``ocp-envs leaderboard`` that define its rows: env ids, entries
    (``None``: each suite's own), evaluation seeds and RL backends, checked."""
    from leaderboards.evaluate import SWEEP_EPISODES, eval_seeds
    from leaderboards.suites import default_env_ids

    episodes = SWEEP_EPISODES[args.budget] if args.episodes is None else args.episodes
    if episodes < 1:
        raise ValueError(f"--episodes {episodes} must be >= 1")
    backends = {}
    for item in args.rl_backend or []:
        algo, sep, backend = item.partition("=")
        if not sep or not algo or not backend:
            raise ValueError(f"--rl-backend {item!r}: expected ALGO=BACKEND, e.g. sac=sbx")
        backends[algo.strip().lower()] = backend.strip().lower()
    entries = [e for part in (args.entries or []) for e in part.split(",") if e] or None
    return list(args.env or default_env_ids()), entries, eval_seeds(episodes), backends


def _cmd_leaderboard(args: argparse.Namespace) -> int:
    import shlex

    from leaderboards.report import print_table, render
    from leaderboards.store import check_export_path
    from leaderboards.sweep import dump_in_checkout, run_sweep

    # every argument is checked here or in run_sweep before any work starts
    env_ids, entries, seeds, backends = sweep_of(args)
    if args.workers < 1:
        raise ValueError(f"--workers {args.workers} must be >= 1")
    if args.address and args.backend != "ray":
        raise ValueError("--address is a Ray cluster's: it needs --backend ray")
    if args.export:
        check_export_path(args.export)
    db = args.db or f"results-{args.budget}.sqlite"
    store = run_sweep(
        env_ids,
        entries,
        budget=args.budget,
        db=db,
        resume=args.resume,
        backend=args.backend,
        workers=args.workers,
        address=args.address,
        seeds=seeds,
        work_dir=args.work_dir,
        dump=args.dump,
        rl_backends=backends,
    )
    command = "ocp-envs " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    readme, index, scores = render(
        store,
        args.report_dir or f"leaderboard-{args.budget}",
        command,
        budget_note(args.budget, env_ids, backends),
        revision_ignore=dump_in_checkout(args.dump),
    )
    print_table(scores, "nominal")
    print_table(scores, "robust")
    print(f"\nreport: {readme} and {index}; results: {store.url}")
    if args.export:
        print(f"exported {store.export(args.export)}")
    return 0


def _keep_partial(name: str, rows: list) -> str:
    """The finished rows of a failed evaluation in ``<name>-partial.json`` of the current folder
    (the name made a plain file name; an existing file is never overwritten: -1, -2, ...)."""
    import json
    import os

    from leaderboards.submit import safe_file_name

    base = safe_file_name(name)
    for k in range(1000):
        path = f"{base}-partial{'' if k == 0 else f'-{k}'}.json"
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)
        return path
    raise RuntimeError(f"1000 partial files of {base!r} exist already: remove some")


EVALUATE_STEP_TIME_LIMIT = 60.0
"""``ocp-envs evaluate``'s default seconds per action (a policy that hangs is stopped there)."""


def _cmd_evaluate(args: argparse.Namespace) -> int:
    import json

    from leaderboards.sandbox import PolicySource, cwd_path
    from leaderboards.submit import UNTRUSTED_ZIP, EvaluationError, evaluate_policy

    given = [f for f in ("policy", "sb3", "model") if getattr(args, f) is not None]
    if len(given) != 1:
        raise ValueError(
            "give exactly one of --policy module:factory, --model EXPORT (weights only) and "
            "--sb3 model.zip (with --trust-model)"
            + (f"; got {', '.join('--' + g for g in given)}" if given else "")
        )
    if args.algo is not None and args.policy is not None:
        raise ValueError("--algo goes with --sb3 or --model")
    if args.trust_model and args.sb3 is None:
        raise ValueError("--trust-model goes with --sb3 (a --model export needs no trust)")
    if args.sb3 is not None and not args.trust_model:
        raise ValueError(f"--sb3 {args.sb3!r} {UNTRUSTED_ZIP}")
    limit = args.step_time_limit
    if limit is not None and not limit > 0:  # NaN too
        raise ValueError(f"--step-time-limit {limit} must be > 0 seconds")
    if args.policy is not None:
        source = PolicySource("factory", args.policy, path=cwd_path())
    elif args.sb3 is not None:
        source = PolicySource("sb3", args.sb3, args.algo, trust=True)
    else:
        source = PolicySource("safe", args.model, args.algo)
    try:
        ev = evaluate_policy(
            source,
            args.env,
            split=args.split,
            episodes=args.episodes,
            name=args.name,
            step_time_limit=EVALUATE_STEP_TIME_LIMIT if limit is None else limit,
            store=args.db,
            notes=args.notes or "",
        )
    except EvaluationError as exc:
        done = exc.evaluation.rows if exc.evaluation is not None else []
        if done:
            path = _keep_partial(args.name, done)
            print(f"ocp-envs: {len(done)} finished episodes kept in {path}", file=sys.stderr)
        raise RuntimeError(str(exc)) from exc
    if args.json:
        print(
            json.dumps(
                {
                    "rows": ev.rows,
                    "scores": {k: vars(v) for k, v in ev.scores.items()},
                    "provenance": ev.provenance,
                },
                indent=1,
                default=str,
            )
        )
    else:
        print(ev.summary())
        if args.db:
            print(f"rows written to {args.db}: `ocp-envs report --db {args.db}` shows the entry")
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    import shlex
    from pathlib import Path

    from leaderboards.report import print_table, render
    from leaderboards.store import ResultsStore
    from leaderboards.suites import default_env_ids

    if "://" not in args.db and not Path(args.db).is_file():
        raise ValueError(f"--db {args.db!r}: no such results file")
    out = Path(args.report_dir)
    above = next((d for d in (out, *out.parents) if d.exists()), None)
    if above is not None and not above.is_dir():
        raise ValueError(
            f"--report-dir {args.report_dir!r}: {str(above)!r} is a file, not a folder"
        )
    store = ResultsStore(args.db, create=False)  # refuses a file that is not a results store
    command = "ocp-envs " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    note = args.budget_note
    if note is None:  # the stored sweep's budget, as `leaderboard` writes it
        sweep = store.sweep_args() or {}
        if sweep.get("budget") in ("quick", "full"):
            note = budget_note(
                sweep["budget"], sweep.get("envs") or default_env_ids(), sweep.get("rl_backends")
            ) + (
                "; read from the hyperparameter files at the revision the report is "
                "rendered at (the training column has each run's own steps)"
            )
        else:
            note = "as stored (the store records no sweep budget)"
    readme, index, scores = render(store, args.report_dir, command, note)
    print_table(scores, "nominal")
    print_table(scores, "robust")
    print(f"\nreport: {readme} and {index}")
    return 0


def _cmd_identify(args: argparse.Namespace) -> int:
    import json

    from baselines.identification import METHODS, convergence_basin, identify
    from ocp_envs.identification import identification_data

    if args.method not in METHODS:
        raise ValueError(f"--method {args.method!r} is not one of {', '.join(METHODS)}")
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} must be >= 0")
    data = identification_data(args.experiment, args.seed, noise=not args.noise_free)
    options = {} if args.method == "ekf" else {"jit": None if args.jit else False}
    result = identify(data, args.method, **options)
    summary = result.summary(data)
    if args.basin:
        summary["basin"] = convergence_basin(data, args.method, guesses=args.basin, **options)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0 if result.success else 1
    noise = "noise-free" if args.noise_free else "noisy"
    print(
        f"{data.name} (seed {data.seed}, {data.n_samples} samples of {data.dt:g} s, {noise}), "
        f"method {args.method}: {result.message}"
    )
    print(f"{'parameter':<10} {'unit':<8} {'true':>13} {'estimate':>13} {'rel. error':>10}")
    for name, unit, true, est, err in zip(
        data.unknowns,
        data.units,
        data.true_values,
        result.estimate,
        summary["relative_error"],
        strict=True,
    ):
        print(f"{name:<10} {unit:<8} {true:>13.6g} {est:>13.6g} {err:>10.2e}")
    rms = ", ".join(f"{k} {v:.4g}" for k, v in summary["output_rms"].items())
    print(
        f"iterations {result.iterations}, wall time {result.wall_time:.2f} s, "
        f"cost {result.cost:.6g}, output RMS: {rms}"
    )
    if args.basin:
        b = summary["basin"]
        print(
            f"basin: {b['converged']} of {b['guesses']} guesses within +-{b['spread']:.0%} of "
            "the truth converge to the truth's minimum"
        )
    return 0 if result.success else 1


def _cmd_identification_leaderboard(args: argparse.Namespace) -> int:
    import shlex

    from leaderboards.identification import identification_jobs, render_report, run_jobs
    from ocp_envs.identification import EXPERIMENTS

    if args.seeds < 1:
        raise ValueError(f"--seeds {args.seeds} must be >= 1")
    jobs = identification_jobs(
        args.experiment or tuple(EXPERIMENTS),
        seeds=tuple(range(args.seeds)),
        guesses=args.guesses,
    )
    run_jobs(args.out, jobs, resume=args.resume, jit=False if args.no_jit else None)
    command = "ocp-envs " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    print(f"report: {render_report(args.out, command)}")
    return 0


def _cmd_store(args: argparse.Namespace) -> int:
    from pathlib import Path

    from leaderboards.store import ResultsStore

    if args.action == "dump":
        if "://" not in args.db and not Path(args.db).is_file():
            raise ValueError(f"--db {args.db!r}: no such results file")
        store = ResultsStore(args.db, create=False)
        try:
            n = store.dump(args.folder)
        finally:
            store.close()
        print(f"{args.folder}: {n['written']} job file(s) written, {n['kept']} already there")
    else:
        from leaderboards.store import read_dump

        dump = read_dump(args.folder)  # every file checked before --db is opened or created
        store = ResultsStore(args.db)
        try:
            added = store.load(dump)
            total = len(store.done_jobs())
        finally:
            store.close()
        print(f"{args.db}: {added} job(s) loaded from {args.folder}, {total} finished in all")
    return 0


def _cmd_verify(args: argparse.Namespace) -> int:
    from pathlib import Path

    from leaderboards.store import ResultsStore
    from leaderboards.verify import MISMATCH, RTOL, summary_line, verify_store

    if "://" not in args.db and not Path(args.db).is_file():
        raise ValueError(f"--db {args.db!r}: no such results file")
    if args.rtol is None:
        args.rtol = RTOL
    if not 0.0 < args.rtol < 1.0:
        raise ValueError(f"--rtol {args.rtol!r} must be in (0, 1)")
    store = ResultsStore(args.db, create=False)
    try:
        verdicts = verify_store(store, args.job, rtol=args.rtol, log=print)
    finally:
        store.close()
    print(summary_line(verdicts))
    return 1 if any(v.verdict == MISMATCH for v in verdicts) else 0


def build_parser() -> argparse.ArgumentParser:
    from importlib.metadata import PackageNotFoundError, version

    try:
        own = version("ocp-envs")
    except PackageNotFoundError:  # a checkout that is not installed
        own = "not installed"
    parser = argparse.ArgumentParser(prog="ocp-envs", description=__doc__)
    parser.add_argument("--version", action="version", version=f"ocp-envs {own}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="print every registered env")
    p.set_defaults(func=_cmd_list)
    p = sub.add_parser(
        "solve",
        help="compute (or read from the cache) an env's certified optimum",
        description="Compute (or read from the cache) the certified optimum of an env "
        "configuration; progress goes to stderr, the result and its status line to stdout.",
        epilog="exit status: 0 certified, 1 not certified (replay or cross-check), 2 bad "
        "arguments, 3 infeasible, 4 stopped at the time or iteration limit, 5 solver failed",
    )
    p.add_argument("env_id", help="e.g. ocp_envs/BatchReactor-v0")
    p.add_argument(
        "--arg",
        action="append",
        metavar="NAME=VALUE",
        help="env argument (repeatable), e.g. --arg n_steps=100",
    )
    p.add_argument("--seed", type=int, default=0, help="the episode reset(seed) (default 0)")
    p.add_argument("--solver", default="ipopt", help="NLP solver (ipopt, fatrop, sqp-qrqp, ...)")
    p.add_argument("--no-cache", action="store_true", help="recompute, do not read or write")
    p.add_argument(
        "--time-limit",
        type=float,
        metavar="SECONDS",
        help="wall-clock limit of the whole solve, checks included (default: "
        "baselines.certified.DEFAULT_TIME_LIMIT, the Python API's; inf: no limit)",
    )
    p.add_argument(
        "--max-iter",
        type=int,
        metavar="N",
        help="iteration limit of each optimisation solve (default: the solver's own; the "
        "minimum-violation diagnosis of a failed solve keeps its 500)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.set_defaults(func=_cmd_solve)
    p = sub.add_parser("train", help="train an RL agent (stable-baselines3 or sbx) on an env")
    p.add_argument("env_id")
    p.add_argument("--algo", required=True, help="ppo, sac or td3")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, help="env steps (default: the budget's, from YAML)")
    p.add_argument("--budget", choices=("quick", "full"), default="full")
    p.add_argument("--arg", action="append", metavar="NAME=VALUE", help="env argument")
    p.add_argument("--out", help="run directory (default runs/ENV/ALGO-SEED)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--backend",
        choices=("sb3", "sbx"),
        default="sb3",
        help="stable-baselines3 (torch, default) or sbx (JAX: pip install 'ocp-envs[jax]'; "
        "SAC 1.4x, TD3 1.6x SB3's steps/s here, PPO 0.6x: BENCHMARKS.md)",
    )
    p.add_argument(
        "--n-envs",
        type=int,
        help="train on N copies in the native vector env (one compiled call per step; "
        "overrides the YAML's n_envs; envs on the CasADi map only)",
    )
    p.set_defaults(func=_cmd_train)
    p = sub.add_parser(
        "tune",
        help="tune an RL agent's hyperparameters with Optuna (resumable)",
        description="Run (or resume) an Optuna study of an algorithm on an env: trial 0 is the "
        "current YAML entry, every trial trains for --steps env steps per training seed and is "
        "scored by the true objective of deterministic evaluation episodes (seeds 2000..). With "
        "--write the best trial replaces the env's entry of baselines/rl/hyperparams/<algo>.yml "
        "if it beats trial 0, and the summary goes to baselines/rl/hyperparams/studies/.",
    )
    p.add_argument("--env", required=True, help="env id, e.g. ocp_envs/BatchReactor-v0")
    p.add_argument("--algo", required=True, help="ppo, sac or td3")
    p.add_argument(
        "--arg",
        action="append",
        metavar="NAME=VALUE",
        help="env argument of training and evaluation (repeatable), e.g. the leaderboard's: "
        "--arg duration=1.0",
    )
    p.add_argument("--trials", type=int, default=20, help="trials to run in this call (20)")
    p.add_argument("--steps", type=int, help="env steps per run (default: the quick budget)")
    p.add_argument(
        "--train-seed",
        type=int,
        action="append",
        metavar="SEED",
        help="training seed of every trial (repeatable; default 0)",
    )
    p.add_argument("--eval-episodes", type=int, default=5, help="evaluation episodes (5)")
    p.add_argument("--sampler-seed", type=int, default=0, help="seeds the TPE sampler (0)")
    p.add_argument(
        "--storage", help="the study's SQLite file (default runs/tuning/ALGO__ENV.sqlite)"
    )
    p.add_argument("--timeout", type=float, metavar="SECONDS", help="start no trial after it")
    p.add_argument(
        "--write", action="store_true", help="write the winner into the YAML, if it wins"
    )
    p.add_argument(
        "--backend",
        choices=("sb3", "sbx"),
        default="sb3",
        help="train every trial with stable-baselines3 (default) or sbx (JAX, the jax extra)",
    )
    p.set_defaults(func=_cmd_tune)
    p = sub.add_parser(
        "identify",
        help="identify a plant's unknown parameters from a seeded experiment",
        epilog="exit status: 0 the estimator converged, 1 it did not, 2 bad arguments",
    )
    p.add_argument("experiment", help="truck or manutec_r3 (ocp_envs/identification.py)")
    p.add_argument("--method", required=True, help="ms-gn, ss-lm or ekf")
    p.add_argument("--seed", type=int, default=0, help="draws the truth, inputs and noise")
    p.add_argument("--noise-free", action="store_true", help="measurements without noise")
    p.add_argument("--jit", action="store_true", help="compile the model functions to C")
    p.add_argument(
        "--basin",
        type=int,
        metavar="N",
        default=0,
        help="also the convergence basin over N guesses within +-50%% of the truth",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=_cmd_identify)
    p = sub.add_parser(
        "identification-leaderboard",
        help="run every estimator on every identification experiment, write the report",
    )
    p.add_argument("--experiment", action="append", help="truck, manutec_r3 (default: all)")
    p.add_argument("--seeds", type=int, default=3, help="seeds 0 .. N-1 of the fits")
    p.add_argument("--guesses", type=int, default=20, help="initial guesses per basin (0: none)")
    p.add_argument("--out", default="leaderboards/identification", help="results and report")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    p.add_argument("--no-jit", action="store_true", help="keep CasADi's virtual machine")
    p.set_defaults(func=_cmd_identification_leaderboard)
    p = sub.add_parser(
        "evaluate",
        help="score your own policy on an env's leaderboard episodes",
        description="Score a policy against the certified optimum on the leaderboard's "
        "evaluation episodes of an env (same seeds, arguments, splits and scores); with --db "
        "the rows go into a results store as an entry of kind 'submitted'.",
    )
    p.add_argument("--env", required=True, help="env id, e.g. ocp_envs/HydraulicRigSine-v0")
    p.add_argument(
        "--policy",
        help="module:factory or file.py:factory, factory(env) -> policy (the current folder is "
        "searched first); built and run in a worker process",
    )
    p.add_argument(
        "--model",
        metavar="EXPORT",
        help="a weights-only model (baselines.rl.safe_model.export_safe: JSON and tensors, "
        "nothing executable)",
    )
    p.add_argument(
        "--sb3",
        help="a stable-baselines3 model zip or `ocp-envs train` run: pickled, so only with "
        "--trust-model",
    )
    p.add_argument(
        "--trust-model",
        action="store_true",
        help="load the --sb3 zip although unpickling it runs code from the file (only for a "
        "file you made or trust; docs/submitting.md)",
    )
    p.add_argument("--algo", help="ppo, sac or td3 (with --sb3 or --model; default: its own)")
    p.add_argument("--name", required=True, help="the entry's name in the rows and the report")
    p.add_argument("--notes", help="free text kept with the provenance")
    p.add_argument("--db", help="results store (file or SQLAlchemy URL) to write the rows into")
    p.add_argument("--split", default="nominal", help="nominal, robust or both")
    p.add_argument(
        "--episodes",
        type=int,
        help="evaluation episodes (seeds 1000..; default: those of the --db sweep, else 10)",
    )
    p.add_argument(
        "--step-time-limit",
        type=float,
        metavar="SECONDS",
        help=f"per action or reset (default {EVALUATE_STEP_TIME_LIMIT:g}): past it the policy's "
        "worker process is stopped and the evaluation fails at that step",
    )
    p.add_argument("--json", action="store_true", help="print rows and scores as JSON")
    p.set_defaults(func=_cmd_evaluate)
    p = sub.add_parser("report", help="render the report of a results store")
    p.add_argument("--db", required=True, help="results file or SQLAlchemy URL")
    p.add_argument("--report-dir", default="leaderboard-report", help="where README.md goes")
    p.add_argument(
        "--budget-note",
        default=None,
        help="the budget line of the header (default: the stored sweep's budget)",
    )
    p.set_defaults(func=_cmd_report)
    p = sub.add_parser(
        "store", help="dump a results store into a folder of per-job files, or load one"
    )
    p.add_argument("action", choices=("dump", "load"))
    p.add_argument("folder", help="the dump's folder (dump: created if needed)")
    p.add_argument("--db", required=True, help="results file or SQLAlchemy URL")
    p.set_defaults(func=_cmd_store)
    p = sub.add_parser(
        "verify",
        help="replay the stored actions of a results store's episodes and check their values",
        description="Replay each stored episode's actions on its env from its seed and compare "
        "the objective, largest and integrated violation with the stored row; the verdicts go "
        "into the store for the report (leaderboards/verify.py).",
        epilog="exit status: 0 every replayable row verified, 1 a row differs from its replay, "
        "2 bad arguments",
    )
    p.add_argument("--db", required=True, help="results file or SQLAlchemy URL")
    p.add_argument("--job", action="append", metavar="KEY", help="only this job key (repeatable)")
    p.add_argument(
        "--rtol",
        type=float,
        help="relative tolerance of the comparison (default: leaderboards.verify.RTOL, 1e-6)",
    )
    p.set_defaults(func=_cmd_verify)
    p = sub.add_parser("leaderboard", help="run the sweep, score every entry, write the report")
    p.add_argument(
        "--budget",
        choices=("quick", "full"),
        default="quick",
        help="RL training budget (see baselines/rl/hyperparams)",
    )
    p.add_argument(
        "--episodes",
        type=int,
        help="evaluation episodes per job (default: 2 at the quick budget, 10 at the full one)",
    )
    p.add_argument(
        "--env",
        action="append",
        help="env id (repeatable; default: every env that has joined the leaderboard)",
    )
    p.add_argument(
        "--entries",
        action="append",
        help="comma-separated entries (default: all; see leaderboards/entries.py)",
    )
    p.add_argument("--db", help="results file or SQLAlchemy URL (default results-BUDGET.sqlite)")
    p.add_argument("--resume", action="store_true", help="continue a sweep in --db")
    p.add_argument("--backend", choices=("local", "ray"), default="local")
    p.add_argument("--address", help="Ray cluster address (with --backend ray)")
    p.add_argument("--workers", type=int, default=2, help="parallel jobs")
    p.add_argument("--work-dir", default="runs", help="where trained models go")
    p.add_argument(
        "--report-dir", help="where README.md, index.html, figures go (default leaderboard-BUDGET)"
    )
    p.add_argument("--export", help="also export the episode rows to this .csv or .json")
    p.add_argument(
        "--dump",
        metavar="FOLDER",
        help="carry the sweep across machines: load this store dump into --db first, and write "
        "every finished job into it as it lands (commit the folder; see `ocp-envs store`)",
    )
    p.add_argument(
        "--rl-backend",
        action="append",
        metavar="ALGO=BACKEND",
        help="train a learned entry with another library, e.g. sac=sbx (JAX, the jax extra; "
        "repeatable; default sb3 for every algorithm)",
    )
    p.set_defaults(func=_cmd_leaderboard)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, TypeError, RuntimeError) as exc:
        print(f"ocp-envs: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
