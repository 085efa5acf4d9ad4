"""The sweep: results store, SIGKILL and --resume, Ray backend, report in a browser."""

from __future__ import annotations

import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from leaderboards.report import render
from leaderboards.store import DETERMINISTIC, ResultsStore, StoreError
from leaderboards.sweep import run_sweep

ID = "ocp_envs/BatchReactor-v0"
CHEAP = ["certified-optimum", "nmpc", "cmsc-open-loop", "constant", "zero", "random"]
SEEDS = (1000, 1001, 1002)


def rows(store: ResultsStore) -> list[tuple]:
    return [tuple(r[c] for c in DETERMINISTIC) for r in store.episodes()]


def _jobs_done(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(db) as con:
            return con.execute("select count(*) from jobs").fetchone()[0]
    except sqlite3.OperationalError:
        return 0


def _cli(db: Path, tmp_path: Path, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "leaderboards.cli",
        "leaderboard",
        "--env",
        ID,
        "--entries",
        ",".join(CHEAP),
        "--episodes",
        str(len(SEEDS)),
        "--db",
        str(db),
        "--workers",
        "1",
        "--report-dir",
        str(tmp_path / "report"),
        "--work-dir",
        str(tmp_path / "runs"),
        *extra,
    ]


@pytest.fixture(scope="module")
def reference_store(tmp_path_factory) -> ResultsStore:
    tmp = tmp_path_factory.mktemp("uninterrupted")
    os.environ.setdefault("OCP_ENVS_CACHE", str(tmp / "cache"))
    return run_sweep(
        [ID],
        CHEAP,
        db=tmp / "full.sqlite",
        workers=1,
        seeds=SEEDS,
        work_dir=tmp / "runs",
        log=lambda s: None,
    )


def test_uninterrupted_sweep_rows(reference_store):
    r = reference_store.episodes()
    assert len(r) == len(CHEAP) * len(SEEDS) * 2  # nominal and robust splits
    opt = [e for e in r if e["entry"] == "certified-optimum" and e["split"] == "nominal"]
    assert all(abs(e["objective"] - 0.5732976) < 1e-6 for e in opt)
    # on the robust split each episode has its own perturbed plant and its own optimum
    rob = [e for e in r if e["entry"] == "certified-optimum" and e["split"] == "robust"]
    assert len({e["reference"] for e in rob}) == len(SEEDS)
    assert all(e["objective"] <= e["reference"] + 1e-9 for e in rob)


def test_sigkill_midway_then_resume_gives_the_same_rows(tmp_path, reference_store):
    db = tmp_path / "killed.sqlite"
    proc = subprocess.Popen(
        _cli(db, tmp_path), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    deadline = time.time() + 120
    while _jobs_done(db) < 1 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done_when_killed = _jobs_done(db)
    assert 1 <= done_when_killed < len(CHEAP), "the kill must land in the middle of the sweep"
    # the rows written before the kill are whole jobs, nothing half-written
    partial = ResultsStore(db).episodes()
    assert len(partial) == done_when_killed * len(SEEDS) * 2
    out = subprocess.run(
        _cli(db, tmp_path, "--resume"), capture_output=True, text=True, check=True
    ).stdout
    assert f"({done_when_killed} already done)" in out
    assert rows(ResultsStore(db)) == rows(reference_store)


def test_ray_backend_gives_the_same_rows(tmp_path, reference_store):
    pytest.importorskip("ray")
    store = run_sweep(
        [ID],
        CHEAP,
        db=tmp_path / "ray.sqlite",
        backend="ray",
        workers=2,
        seeds=SEEDS,
        work_dir=tmp_path / "runs",
        log=lambda s: None,
    )
    assert rows(store) == rows(reference_store)


def test_two_local_workers_plan_and_run_the_same_rows(tmp_path, reference_store):
    # the env's planning (its references) runs as a task on the pool, then its jobs
    lines: list[str] = []
    store = run_sweep(
        [ID],
        CHEAP,
        db=tmp_path / "pool.sqlite",
        workers=2,
        seeds=SEEDS,
        work_dir=tmp_path / "runs",
        log=lines.append,
    )
    assert rows(store) == rows(reference_store)
    assert lines[0] == f"{len(CHEAP)} jobs to run (0 already done) on local with 2 workers"
    assert lines[1].startswith(f"{ID}: J* = 0.57329762")  # recorded before any job is done
    assert store.references()[ID]["objective"] == pytest.approx(0.5732976, abs=1e-6)
    # the planning is timed, and the report's compute counts it beside the jobs
    from leaderboards.sections import compute_hours, compute_line

    plan_s = store.references()[ID]["plan_seconds"]
    assert plan_s > 0
    line = compute_line(store.jobs(), store.references())
    total = compute_hours(store.jobs()) + plan_s / 3600
    assert line.startswith(f"{total:.2f} core-hours, one core each: ")
    assert "in the reference solves and random floors" in line
    assert "not timed" in compute_line(store.jobs(), {ID: {"objective": 0.57}})


def test_a_failed_reference_solve_stops_only_its_env(tmp_path, monkeypatch, reference_store):
    import leaderboards.sweep as sweep

    robot = "ocp_envs/ManutecR3MinEnergy-v0"
    real = sweep.plan_env

    def plan_env(env_id, *args):
        if env_id == robot:
            raise RuntimeError(f"{env_id}: the reference solve failed (test)")
        return real(env_id, *args)

    monkeypatch.setattr(sweep, "plan_env", plan_env)
    lines: list[str] = []
    db = tmp_path / "half.sqlite"
    with pytest.raises(RuntimeError, match="1 of the sweep's jobs or reference") as err:
        run_sweep(
            [robot, ID],
            CHEAP,
            db=db,
            workers=1,
            seeds=SEEDS,
            work_dir=tmp_path / "runs",
            log=lines.append,
        )
    assert f"{robot} (references)" in str(err.value) and "(test)" in str(err.value)
    assert any(line.startswith(f"  FAILED {robot} (references)") for line in lines)
    # the batch reactor's jobs ran and are in the store, the robot has none
    store = ResultsStore(db)
    assert {j["env_id"] for j in store.jobs()} == {ID}
    assert rows(store) == rows(reference_store)


def test_corrupt_and_foreign_files_are_refused(tmp_path):
    bad = tmp_path / "bad.sqlite"
    bad.write_text("not sqlite at all")
    with pytest.raises(StoreError, match="not a results database"):
        ResultsStore(bad)
    foreign = tmp_path / "foreign.sqlite"
    with sqlite3.connect(foreign) as con:
        con.execute("create table customers (id integer)")
    with pytest.raises(StoreError, match="foreign database"):
        ResultsStore(foreign)
    with pytest.raises(ValueError, match="budget = 'huge' is not supported"):
        run_sweep([ID], ["random"], budget="huge", db=tmp_path / "x.sqlite")
    with pytest.raises(ValueError, match="unknown entry or algorithm 'a2c'"):
        run_sweep([ID], ["a2c"], db=tmp_path / "y.sqlite")


def test_export_round_trip(tmp_path, reference_store):
    import csv
    import json

    n = len(reference_store.episodes())
    rows_json = json.loads(reference_store.export(tmp_path / "r.json").read_text())
    with (reference_store.export(tmp_path / "r.csv")).open() as fh:
        rows_csv = list(csv.DictReader(fh))
    assert len(rows_json) == len(rows_csv) == n
    assert {"git_revision", "versions", "machine", "config"} <= set(rows_json[0])
    with pytest.raises(ValueError, match=r"must end in \.csv or \.json"):
        reference_store.export(tmp_path / "r.txt")


def _tables(store: ResultsStore) -> tuple:
    """Everything a sweep writes, provenance and timings included (row ids excluded)."""
    eps = [{k: v for k, v in e.items() if k != "id"} for e in store.episodes()]
    curves = [{k: v for k, v in c.items() if k != "id"} for c in store.curves()]
    return eps, store.jobs(), curves, store.trajectories(), store.references(), store.sweep_args()


def test_store_dump_and_load_round_trip_exactly(tmp_path, reference_store):
    with (
        sqlite3.connect(reference_store.url.removeprefix("sqlite:///")) as a,
        sqlite3.connect(tmp_path / "src.sqlite") as b,
    ):
        a.backup(b)  # a copy that includes what is still in the -wal file
    src = ResultsStore(tmp_path / "src.sqlite")
    # one job with a learning curve, as a learned entry's job has (the sweep here has none)
    job = {**src.jobs()[0], "job_key": "curve-job", "entry": "ppo-like"}
    src.write_job(job, [], [(100, 0.25), (200, 0.5)], {"t": [0.0, 1.0], "x": [[1.0], [2.0]]})
    assert src.dump(tmp_path / "dump") == {"written": len(src.jobs()), "kept": 0}
    names = sorted(p.name for p in (tmp_path / "dump" / "jobs").iterdir())
    assert len(names) == len(src.jobs()) and all(n.endswith(".json.gz") for n in names)

    dst = ResultsStore(tmp_path / "dst.sqlite")
    assert dst.load(tmp_path / "dump") == len(src.jobs())
    assert _tables(dst) == _tables(src)
    assert rows(dst) == rows(reference_store)
    # loading again adds nothing; dumping the loaded store again rewrites no job file
    before = {n: (tmp_path / "dump" / "jobs" / n).read_bytes() for n in names}
    assert dst.load(tmp_path / "dump") == 0
    assert dst.dump(tmp_path / "dump") == {"written": 0, "kept": len(names)}
    assert {n: (tmp_path / "dump" / "jobs" / n).read_bytes() for n in names} == before


def test_a_sweep_resumes_from_a_partial_dump_with_the_same_rows(tmp_path, reference_store):
    """The long-sweep workflow across machines: the finished jobs committed as a dump, loaded
    into a fresh store on another machine (`--dump`), the rest run by --resume and dumped."""
    dump = tmp_path / "dump"
    reference_store.dump(dump)
    jobs = sorted((dump / "jobs").iterdir())
    for p in jobs[: len(jobs) // 2]:  # the jobs the first machine did not get to
        p.unlink()
    kept = len(jobs) - len(jobs) // 2
    db = tmp_path / "fresh.sqlite"
    out = subprocess.run(
        _cli(db, tmp_path, "--resume", "--dump", str(dump)), capture_output=True, text=True,
        check=True,
    ).stdout  # fmt: skip
    assert f"{kept} finished job(s) loaded from {dump}" in out
    assert f"({kept} already done)" in out
    assert "note: the stored jobs ran at" not in out  # the same revision as this sweep's
    assert rows(ResultsStore(db)) == rows(reference_store)
    # every job is in the dump again, and a store loaded from it alone has every row
    assert sorted(p.name for p in (dump / "jobs").iterdir()) == [p.name for p in jobs]
    out = subprocess.run(
        [sys.executable, "-m", "leaderboards.cli", "store", "load", str(dump), "--db",
         str(tmp_path / "again.sqlite")],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    assert f"{len(jobs)} job(s) loaded" in out
    assert rows(ResultsStore(tmp_path / "again.sqlite")) == rows(reference_store)


def test_a_dump_inside_the_checkout_is_not_counted_as_a_change(tmp_path, monkeypatch):
    """The sweep's dump folder fills with job files while it runs: when it lies inside the
    checkout, every job's revision is taken ignoring it (else every job after the first would
    be recorded at ``-dirty``); without a dump nothing is ignored."""
    from leaderboards import sweep

    calls: list[tuple[str, ...]] = []

    def revision(path=None, ignore=(), untracked=True):
        calls.append(tuple(ignore))
        return "rev"

    monkeypatch.setattr(sweep, "git_revision", revision)
    monkeypatch.setattr(sweep, "path_in_checkout", lambda p: f"in-checkout/{Path(p).name}")
    kw = dict(workers=1, seeds=SEEDS[:1], log=lambda s: None)
    store = run_sweep(
        [ID], ["certified-optimum"], db=tmp_path / "a.sqlite", work_dir=tmp_path / "r1",
        dump=tmp_path / "dump", **kw,
    )  # fmt: skip
    assert calls and set(calls) == {("in-checkout/dump",)}
    assert [j["git_revision"] for j in store.jobs()] == ["rev"]
    # the report rendered after such a sweep takes its revision the same way
    from leaderboards import report

    calls.clear()
    monkeypatch.setattr(report, "git_revision", revision)
    ignore = sweep.dump_in_checkout(tmp_path / "dump")
    report.render(store, tmp_path / "out", "cmd", "budget", figures=False, revision_ignore=ignore)
    assert calls == [("in-checkout/dump",)]
    assert "report rendered at rev" in (tmp_path / "out" / "README.md").read_text()
    calls.clear()
    run_sweep([ID], ["certified-optimum"], db=tmp_path / "b.sqlite", work_dir=tmp_path / "r2", **kw)
    assert calls and set(calls) == {()}


def test_dump_and_load_refuse_another_sweep_and_damaged_files(tmp_path, reference_store):
    reference_store.dump(tmp_path / "dump")
    other = ResultsStore(tmp_path / "other.sqlite")
    other.claim_sweep({"budget": "full", "seeds": [7]}, resume=False)
    with pytest.raises(StoreError, match="dump of another sweep"):
        other.dump(tmp_path / "dump")
    with pytest.raises(StoreError, match="other arguments than the dump"):
        other.load(tmp_path / "dump")
    with pytest.raises(StoreError, match="not a store dump"):
        other.load(tmp_path)
    victim = sorted((tmp_path / "dump" / "jobs").iterdir())[0]
    victim.write_bytes(victim.read_bytes()[:20])
    fresh = ResultsStore(tmp_path / "fresh.sqlite")
    with pytest.raises(StoreError, match=f"{victim.name} is damaged"):
        fresh.load(tmp_path / "dump")
    assert fresh.done_jobs() == set()
    # a job file that differs from the store's job of that key: another run's, refused
    with pytest.raises(StoreError, match="other rows than this store's"):
        reference_store.dump(tmp_path / "dump")
    from leaderboards.cli import main

    assert main(["store", "dump", str(tmp_path / "d2"), "--db", str(tmp_path / "no.sqlite")]) == 2
    assert not (tmp_path / "no.sqlite").exists() and not (tmp_path / "d2").exists()


def test_html_report_opens_in_headless_chromium(tmp_path, reference_store):
    readme, index, scores = render(reference_store, tmp_path / "rep", "test", "quick")
    text = readme.read_text()
    assert "| 1 | certified-optimum |" in text
    nominal = {s.entry: s for s in scores if s.split == "nominal"}
    assert nominal["certified-optimum"].score == pytest.approx(100.0, abs=1e-9)
    assert nominal["random"].score == pytest.approx(0.0, abs=1e-9)
    assert nominal["nmpc"].score >= 99.9
    for f in ("trajectories", "score-vs-compute"):
        assert (tmp_path / "rep" / "figures" / f"ocp_envs__BatchReactor-v0-{f}.svg").is_file()
    import re

    for src in re.findall(r'<img src="([^"]+)"', index.read_text()):
        assert (index.parent / src).is_file(), src
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("chromium is not installed (.ci/run installs it)")
    proc = subprocess.run(
        [
            browser,
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={tmp_path / 'profile'}",
            "--enable-logging=stderr",
            "--v=0",
            "--dump-dom",
            index.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "<table>" in proc.stdout and "certified-optimum" in proc.stdout
    log = proc.stderr
    assert "CONSOLE" not in log and "Uncaught" not in log, log[-2000:]
    assert "ERR_FILE_NOT_FOUND" not in log, log[-2000:]


def _stored(argv: list[str]) -> dict:
    """The arguments a ``leaderboard`` command line stores with its rows."""
    from leaderboards.cli import build_parser, sweep_of
    from leaderboards.sweep import sweep_args

    a = build_parser().parse_args(["leaderboard", *argv])
    env_ids, entries, seeds, backends = sweep_of(a)
    return sweep_args(env_ids, entries, a.budget, seeds, backends)


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["--budget", "full"],
        ["--env", "ocp_envs/BatchReactor-v0", "--entries", "nmpc,random", "--episodes", "3"],
        ["--env", "ocp_envs/TruckRideComfort-v0", "--env", "ocp_envs/BatchReactor-v0"],
        ["--budget", "full", "--rl-backend", "sac=sbx", "--rl-backend", "td3=sbx"],
        ["--episodes", "12", "--rl-backend", "ppo=sb3"],
    ],
)
def test_the_reports_runs_command_makes_the_stored_arguments_again(argv):
    """The report's "runs" line is a command whose stored arguments are the store's own."""
    import shlex

    from leaderboards.sweep import sweep_command

    stored = _stored(argv)
    command = sweep_command(stored)
    assert command.startswith("ocp-envs leaderboard --budget ")
    assert _stored(shlex.split(command)[2:]) == stored
    assert "--db" not in command and "--workers" not in command


def test_the_committed_full_store_was_made_by_make_leaderboard_full():
    """The committed dump's stored arguments are those of the Makefile's recipe, and the report
    names them as that recipe's sweep."""
    import json
    import re
    import shlex

    from leaderboards.sweep import sweep_command

    root = Path(__file__).resolve().parent.parent
    meta = json.loads((root / "leaderboards" / "full-store" / "meta.json").read_text())
    recipe = re.search(
        r"^leaderboard-full:.*?\n((?:\t.*\n)+)", (root / "Makefile").read_text(), re.M
    ).group(1)
    argv = shlex.split(recipe.replace("\\\n", " ").replace("$(VENV)/bin/", ""))
    assert argv[:2] == ["ocp-envs", "leaderboard"]
    assert _stored(argv[2:]) == meta["sweep"]
    assert _stored(shlex.split(sweep_command(meta["sweep"]))[2:]) == meta["sweep"]


def test_seeds_no_option_gives_are_named_in_the_runs_command():
    from leaderboards.sweep import sweep_command

    command = sweep_command({"budget": "quick", "seeds": [7, 8], "envs": [], "entries": None})
    assert command.endswith("--episodes 2 (evaluation seeds 7, 8)")


def test_the_committed_full_leaderboard_covers_every_env_from_one_clean_revision(tmp_path):
    """The committed full store, and so its report, holds every registered env with its
    certified optimum and random floor, 5 training seeds per learned entry (10 on the batch
    reactor), all at the full budget and at one git revision without local changes, which the
    committed report names."""
    import re

    import gymnasium as gym

    import ocp_envs  # noqa: F401  (registers the envs)
    from leaderboards.entries import LEARNED

    root = Path(__file__).resolve().parent.parent
    store = ResultsStore(tmp_path / "full.sqlite")
    added = store.load(root / "leaderboards" / "full-store")
    jobs = store.jobs()
    store.close()
    assert added == len(jobs) > 0
    revisions = {j["git_revision"] for j in jobs}
    assert len(revisions) == 1, revisions
    (revision,) = revisions
    assert re.fullmatch(r"[0-9a-f]{40}", revision), revision  # no "-dirty", no "unknown"
    assert {j["budget"] for j in jobs} == {"full"}
    registered = {k for k in gym.registry if k.startswith("ocp_envs/")}
    assert {j["env_id"] for j in jobs} == registered
    for env_id in sorted(registered):
        mine = [j for j in jobs if j["env_id"] == env_id]
        assert {"certified-optimum", "random"} <= {j["entry"] for j in mine}, env_id
        for algo in (e.name for e in LEARNED):
            seeds = {j["train_seed"] for j in mine if j["entry"] == algo}
            assert len(seeds) >= (10 if env_id == ID else 5), (env_id, algo, seeds)
    report = (root / "leaderboards" / "README.md").read_text()
    assert f"- git revision of the runs: {revision};" in report
    assert f" from {len(jobs)} jobs," in report
    for env_id in registered:
        assert f"\n## {env_id}\n" in report, env_id
