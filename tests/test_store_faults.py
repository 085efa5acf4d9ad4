"""The results store and the ``ocp-envs leaderboard`` command under faults: a SIGKILLed sweep
leaves no process behind, a resume with other arguments is refused, a damaged, read-only or
shared file gives one clear error (or works), and bad arguments fail before any work."""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from leaderboards.store import DETERMINISTIC, ResultsStore, StoreError
from leaderboards.sweep import job_key, run_sweep

ID = "ocp_envs/BatchReactor-v0"
FLOORS = ["constant", "zero", "random"]  # the cheapest entries: no solver, no training
SEEDS = (1000, 1001)  # what --episodes 2 evaluates


def rows(store: ResultsStore) -> list[tuple]:
    return [tuple(r[c] for c in DETERMINISTIC) for r in store.episodes()]


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def cli(db: str | Path, tmp_path: Path, entries=FLOORS, episodes: int = 2, *extra: str):
    return [
        sys.executable,
        "-m",
        "leaderboards.cli",
        "leaderboard",
        "--env",
        ID,
        "--entries",
        ",".join(entries),
        "--episodes",
        str(episodes),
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


def run_cli(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(args, capture_output=True, text=True, timeout=300)


def assert_clear_error(proc: subprocess.CompletedProcess, *phrases: str) -> None:
    assert proc.returncode != 0, proc.stdout[-2000:]
    assert "\nocp-envs: error: " in "\n" + proc.stderr, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr and "sqlalchemy" not in proc.stderr.lower()
    for phrase in phrases:
        assert phrase in proc.stderr, proc.stderr


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A finished sweep (BatchReactor, the three floors, 2 episodes): a closed results file."""
    tmp = tmp_path_factory.mktemp("finished")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("OCP_ENVS_CACHE", str(tmp / "cache"))
        store = run_sweep(
            [ID], FLOORS, db=tmp / "done.sqlite", workers=1, seeds=SEEDS, work_dir=tmp / "runs",
            log=lambda s: None,
        )  # fmt: skip
    store.close()
    assert not (tmp / "done.sqlite-wal").exists()  # folded back in: the file is all of it
    return tmp / "done.sqlite"


@pytest.fixture
def copy(finished, tmp_path) -> Path:
    dst = tmp_path / "results.sqlite"
    shutil.copy(finished, dst)
    return dst


# ---- processes ---------------------------------------------------------------------------------
def _stat(pid: int) -> tuple[str, int, int] | None:
    """(state, parent pid, start time) of a process, None if there is none."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return fields[0], int(fields[1]), int(fields[19])


def _children(ppid: int) -> dict[int, tuple[int, str]]:
    """{pid: (start time, command line)} of the processes whose parent is ``ppid``."""
    out = {}
    for d in os.listdir("/proc"):
        st = _stat(int(d)) if d.isdigit() else None
        if st is not None and st[1] == ppid:
            try:
                cmd = Path(f"/proc/{d}/cmdline").read_bytes().replace(b"\0", b" ").decode()
            except OSError:
                cmd = ""
            out[int(d)] = (st[2], cmd)
    return out


def _alive(pid: int, start: int) -> bool:
    st = _stat(pid)
    return st is not None and st[2] == start and st[0] != "Z"  # a zombie has exited


def _wait_gone(procs: dict[int, tuple[int, str]], timeout: float) -> dict[int, float]:
    """Seconds until each of ``procs`` was gone (those still alive at ``timeout`` missing)."""
    t0 = time.monotonic()
    gone: dict[int, float] = {}
    while len(gone) < len(procs) and time.monotonic() - t0 < timeout:
        for pid, (start, _) in procs.items():
            if pid not in gone and not _alive(pid, start):
                gone[pid] = time.monotonic() - t0
        time.sleep(0.01)
    return gone


def _kill_left(procs: dict[int, tuple[int, str]]) -> None:
    for pid, (start, _) in procs.items():
        if _alive(pid, start):
            os.kill(pid, signal.SIGKILL)


def _jobs_done(db: Path) -> int:
    try:
        with sqlite3.connect(db, timeout=5) as con:
            return con.execute("select count(*) from jobs").fetchone()[0]
    except sqlite3.Error:
        return 0


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_sigkilled_sweep_leaves_no_worker_and_no_resource_tracker(tmp_path):
    db = tmp_path / "killed.sqlite"
    # two workers; after the floors come slower jobs, so the pool is still up at the kill
    entries = [*FLOORS, "nmpc", "cmsc-open-loop", "nmpc-ekf", "certified-optimum"]
    args = cli(db, tmp_path, entries, 1)
    args[args.index("--workers") + 1] = "2"
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    kids: dict[int, tuple[int, str]] = {}
    try:
        deadline = time.monotonic() + 180
        while _jobs_done(db) < 1 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        assert proc.poll() is None, "the sweep ended before the kill"
        # stopped, the sweep cannot change its children: the list is the one at the kill
        os.kill(proc.pid, signal.SIGSTOP)
        kids = _children(proc.pid)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        workers = [p for p, (_, cmd) in kids.items() if "spawn_main" in cmd]
        trackers = [p for p, (_, cmd) in kids.items() if "resource_tracker" in cmd]
        assert workers and trackers, f"no pool running at the kill: {kids}"
        assert 1 <= _jobs_done(db) < len(entries)
        gone = _wait_gone(kids, timeout=5.0)
        left = {p: cmd for p, (_, cmd) in kids.items() if p not in gone}
        assert not left, f"alive 5 s after the sweep was killed: {left}"
        print(
            "seconds from the kill until gone:",
            {kids[p][1][-30:]: round(t, 3) for p, t in gone.items()},
        )
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        _kill_left(kids)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_watchdog_ends_a_worker_whose_parent_is_gone_without_prctl(tmp_path):
    """The portable fallback alone (no PR_SET_PDEATHSIG): the worker's thread sees its parent
    go and ends it."""
    code = (
        "import os, time\n"
        "from concurrent.futures import ProcessPoolExecutor\n"
        "from multiprocessing import get_context\n"
        "from leaderboards.sweep import die_with_parent\n"
        "with ProcessPoolExecutor(1, mp_context=get_context('spawn'),\n"
        "        initializer=die_with_parent, initargs=(os.getpid(), False, 0.1)) as pool:\n"
        "    print(pool.submit(os.getpid).result(), flush=True)\n"
        "    time.sleep(300)\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
    )
    kids: dict[int, tuple[int, str]] = {}
    try:
        worker = int(proc.stdout.readline())
        kids = _children(proc.pid)
        assert worker in kids
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        gone = _wait_gone(kids, timeout=5.0)
        assert set(gone) == set(kids), f"alive after the parent was killed: {kids}"
        assert gone[worker] < 2.0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        _kill_left(kids)
        proc.stdout.close()


# ---- resuming with other arguments ------------------------------------------------------------
def test_resume_with_other_episodes_is_refused_and_changes_nothing(copy, tmp_path):
    before, before_rows = digest(copy), rows(ResultsStore(copy))
    proc = run_cli(cli(copy, tmp_path, FLOORS, 5, "--resume"))
    assert_clear_error(
        proc, "episodes: stored 2 (seeds 1000, 1001), requested 5 (seeds 1000..1004)"
    )
    assert "J* =" not in proc.stdout  # refused before the references are computed
    assert digest(copy) == before
    assert rows(ResultsStore(copy)) == before_rows


def test_resume_checks_budget_entries_envs_also_in_files_without_recorded_arguments(copy):
    def resume(entries=FLOORS, budget="quick", seeds=SEEDS, env=ID):
        return run_sweep([env], entries, budget=budget, db=copy, resume=True, seeds=seeds,
                         log=lambda s: None)  # fmt: skip

    with pytest.raises(StoreError, match="budget: stored 'quick', requested 'full'"):
        resume(budget="full")
    with pytest.raises(StoreError, match="entries: stored constant, random, zero, requested "):
        resume(entries=["constant", "zero"])
    with pytest.raises(StoreError, match="envs: stored ocp_envs/BatchReactor-v0, requested"):
        resume(env="ocp_envs/HydraulicRigSine-v0")
    n = len(rows(ResultsStore(copy)))
    # the same arguments in another order: nothing to run, nothing changed
    assert len(rows(resume(entries=FLOORS[::-1], seeds=SEEDS[::-1]))) == n
    # a file from before the arguments were recorded: its rows tell the seeds and budget
    with sqlite3.connect(copy) as con:
        con.execute("delete from meta where key = 'sweep'")
    with pytest.raises(StoreError, match=r"episodes: stored 2 \(seeds 1000, 1001\), requested 1"):
        resume(seeds=SEEDS[:1])
    assert len(rows(resume())) == n
    with pytest.raises(StoreError, match="already holds 3 finished jobs: pass --resume"):
        run_sweep([ID], FLOORS, db=copy, seeds=SEEDS, log=lambda s: None)


# ---- damaged, read-only and shared files ------------------------------------------------------
def test_resume_with_another_rl_backend_is_refused(copy):
    """The RL backends are recorded only where they are not SB3: a store of an SB3 sweep (the
    floors here) refuses a resume that trains SAC with sbx, and takes one that asks for sb3."""
    from leaderboards.sweep import sweep_args

    store = ResultsStore(copy)
    with pytest.raises(
        StoreError, match="RL backends: stored sb3 for every algorithm, requested sac=sbx"
    ):
        store.claim_sweep(sweep_args([ID], FLOORS, "quick", SEEDS, {"sac": "sbx"}), resume=True)
    assert store.claim_sweep(sweep_args([ID], FLOORS, "quick", SEEDS, {"sac": "sb3"}), True)
    assert "rl_backends" not in store.sweep_args()


def test_bad_rl_backends_are_named_before_any_work(tmp_path):
    from leaderboards.sweep import check_rl_backends

    with pytest.raises(ValueError, match="'a2c': unknown algorithm"):
        check_rl_backends({"a2c": "sbx"})
    with pytest.raises(ValueError, match="RL backend 'jax' for sac: allowed: sb3, sbx"):
        check_rl_backends({"sac": "jax"})
    db = tmp_path / "never.sqlite"
    proc = run_cli(cli(db, tmp_path, FLOORS, 2, "--rl-backend", "sac"))
    assert_clear_error(proc, "--rl-backend 'sac': expected ALGO=BACKEND")
    proc = run_cli(cli(db, tmp_path, FLOORS, 2, "--rl-backend", "sac=torch"))
    assert_clear_error(proc, "RL backend 'torch' for sac: allowed: sb3, sbx")
    assert not db.exists()


def test_damaged_file_gives_one_clear_error_and_is_left_as_it_is(copy, tmp_path):
    data = bytearray(copy.read_bytes())
    n = len(data)
    data[n // 3 : 2 * n // 3] = b"\xa5" * (2 * n // 3 - n // 3)  # the header is intact
    copy.write_bytes(data)
    before = digest(copy)
    with pytest.raises(StoreError, match="is damaged"):
        ResultsStore(copy)
    proc = run_cli(cli(copy, tmp_path, FLOORS, 2, "--resume"))
    assert_clear_error(proc, f"{copy} is damaged", "restore it from a copy")
    assert digest(copy) == before


def _make_read_only(path: Path) -> tuple[str, bool]:
    """``(--db value, immutable flag set)`` for a file this process cannot write. Root ignores
    file modes; there the file is made immutable (``chattr +i``, which binds root too), else,
    where the file system has no such flag, SQLite is told to open it read-only (``mode=ro``):
    the same 'attempt to write a readonly database' either way."""
    if os.geteuid() != 0:
        path.chmod(0o444)
        return str(path), False
    chattr = shutil.which("chattr")
    if chattr and subprocess.run([chattr, "+i", str(path)], capture_output=True).returncode == 0:
        return str(path), True
    return f"sqlite:///file:{path}?mode=ro&uri=true", False


def test_read_only_file_is_refused_before_any_work_and_stays_readable(copy, tmp_path):
    expected = rows(ResultsStore(copy))
    before = digest(copy)
    db, immutable = _make_read_only(copy)
    try:
        proc = run_cli(cli(db, tmp_path, FLOORS, 2, "--resume"))
        assert_clear_error(proc, "is read-only", "attempt to write a readonly database")
        assert "J* =" not in proc.stdout  # refused before the references are computed
        assert rows(ResultsStore(db)) == expected  # reading it is fine
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(copy)], check=True)
        copy.chmod(0o644)
    assert digest(copy) == before


def test_two_sweeps_at_once_on_one_new_file_both_finish_with_each_row_once(finished, tmp_path):
    db = tmp_path / "shared.sqlite"
    procs = [
        subprocess.Popen(
            cli(db, tmp_path / f"p{i}", FLOORS, 2, "--resume"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for i in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0 and "Traceback" not in err, err[-3000:]
    store = ResultsStore(db)
    assert sorted(j["job_key"] for j in store.jobs()) == sorted(
        job_key(ID, e, "quick", 0) for e in FLOORS
    )
    # every job's episode rows once, the same rows as one sweep alone
    assert rows(store) == rows(ResultsStore(finished))
    # each job written by one of them; the other skipped it, dropped its copy, or found it done
    assert sum(out.count("  done ") for out, _ in outs) == len(FLOORS)


def _open_at_once(path: Path, n: int) -> list[BaseException]:
    barrier = threading.Barrier(n)
    errors: list[BaseException] = []

    def open_it() -> None:
        barrier.wait()
        try:
            ResultsStore(path).close()
        except Exception as exc:
            errors.append(exc)

    threads = [threading.Thread(target=open_it) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return errors


def test_new_file_opened_by_several_at_once(tmp_path):
    """The creation race: every opener gets the store, none a 'table exists' or 'locked'
    error (SQLite refuses a concurrent WAL switch at once, about 1 in 60 tries here)."""
    for rep in range(40):
        path = tmp_path / f"new-{rep}.sqlite"
        assert not _open_at_once(path, 4)
        with sqlite3.connect(path) as con:
            assert con.execute("select count(*) from meta").fetchone()[0] == 2
            assert con.execute("pragma journal_mode").fetchone()[0] == "wal"


def test_locked_and_unopenable_files_give_clear_errors(copy, tmp_path):
    holder = sqlite3.connect(copy, isolation_level=None)
    try:
        holder.execute("BEGIN IMMEDIATE")  # another process's long write transaction
        store = ResultsStore(copy, busy_timeout=0.2)  # reading still works (WAL)
        assert len(store.jobs()) == len(FLOORS)
        t0 = time.monotonic()
        with pytest.raises(StoreError, match=r"stayed locked by another process for more than 0.2"):
            store.claim_sweep({"budget": "quick"}, resume=True)
        assert 0.15 < time.monotonic() - t0 < 10
    finally:
        holder.close()
    with pytest.raises(StoreError, match=r"cannot be opened .* does its folder exist"):
        ResultsStore(tmp_path / "no" / "such" / "folder" / "r.sqlite")


def test_a_job_written_twice_is_kept_once(copy):
    store = ResultsStore(copy)
    job = store.jobs()[0]
    eps = [
        {k: v for k, v in e.items() if k != "id"}
        for e in store.episodes()
        if e["job_key"] == job["job_key"]
    ]
    n_rows, n_jobs = len(store.episodes()), len(store.jobs())
    assert store.write_job(job, eps) is False
    assert (len(store.episodes()), len(store.jobs())) == (n_rows, n_jobs)


# ---- arguments --------------------------------------------------------------------------------
def test_bad_export_path_fails_before_any_work(tmp_path):
    db = tmp_path / "never.sqlite"
    t0 = time.monotonic()
    proc = run_cli(cli(db, tmp_path, FLOORS, 2, "--export", str(tmp_path / "x.txt")))
    elapsed = time.monotonic() - t0
    assert_clear_error(proc, "export path", "must end in .csv or .json")
    assert proc.stdout == "" and not db.exists()  # no store, no reference, no job
    assert elapsed < 30, elapsed  # the interpreter's start and imports, not a sweep

    from leaderboards.cli import main

    assert main([*cli(db, tmp_path, FLOORS, 2, "--export", "/no/such/dir/x.csv")[3:]]) == 2
    assert main([*cli(db, tmp_path, FLOORS, 2, "--address", "ray://x:10001")[3:]]) == 2
    assert not db.exists()


def test_report_of_a_stored_sweep_states_its_budget(copy, tmp_path, monkeypatch):
    """``ocp-envs report`` (no run) heads the report with the stored sweep's budget, the line
    ``leaderboard`` writes for the same arguments; ``--budget-note`` overrides it."""
    from leaderboards.cli import budget_note, main

    monkeypatch.setattr(sys, "argv", ["ocp-envs", "report"])
    out = tmp_path / "rep"
    assert main(["report", "--db", str(copy), "--report-dir", str(out)]) == 0
    line = next(x for x in (out / "README.md").read_text().splitlines() if x.startswith("- budget"))
    assert line.startswith(f"- budget: {budget_note('quick', [ID])}; read from the hyperparameter")

    assert main(["report", "--db", str(copy), "--report-dir", str(out), "--budget-note", "B"]) == 0
    assert "\n- budget: B\n" in (out / "README.md").read_text()

    bare = tmp_path / "bare.sqlite"
    shutil.copy(copy, bare)
    with sqlite3.connect(bare) as con:  # a file from before the sweep's arguments were kept
        con.execute("DELETE FROM meta WHERE key = 'sweep'")
    assert main(["report", "--db", str(bare), "--report-dir", str(out)]) == 0
    assert (
        "\n- budget: as stored (the store records no sweep budget)\n"
        in (out / "README.md").read_text()
    )


# ---- dumps edited by hand, and first tries of the store and report commands --------------------
def _job_file(dump: Path, entry: str) -> Path:
    (path,) = [p for p in (dump / "jobs").iterdir() if f"_{entry}_" in p.name]
    return path


def _edit(path: Path, change, rehash: bool = False) -> None:
    """Rewrite a dump's job file with ``change(record)`` applied (its hash recomputed, as a
    forger would, when ``rehash``)."""
    import gzip
    import json

    from leaderboards.store import content_hash

    rec = json.loads(gzip.decompress(path.read_bytes()))
    change(rec)
    if rehash:
        rec["sha256"] = content_hash(rec)
    path.write_bytes(gzip.compress(json.dumps(rec, allow_nan=True).encode()))


def _claim_optimum(rec: dict) -> None:
    for e in rec["episodes"]:
        e["objective"] = e["reference"]


def test_a_job_file_edited_to_claim_the_optimum_is_refused_by_its_content_hash(
    copy, tmp_path, capsys
):
    from leaderboards.cli import main

    dump = tmp_path / "dump"
    ResultsStore(copy).dump(dump)
    honest = tmp_path / "honest.sqlite"
    assert main(["store", "load", str(dump), "--db", str(honest)]) == 0
    victim = _job_file(dump, "random")
    _edit(victim, _claim_optimum)  # the objectives edited, the hash left as it was
    capsys.readouterr()
    db = tmp_path / "loaded.sqlite"
    assert main(["store", "load", str(dump), "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert f"{victim}: the content hash does not match" in err and "nothing was loaded" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not db.exists()  # checked before the store is opened

    # whoever recomputes the hash gets it loaded: the replay of the stored actions catches it
    _edit(victim, lambda rec: None, rehash=True)
    assert main(["store", "load", str(dump), "--db", str(db)]) == 0
    capsys.readouterr()
    assert main(["verify", "--db", str(db)]) == 1
    out = capsys.readouterr().out
    true = {
        (e["split"], e["episode_seed"]): e["objective"]
        for e in ResultsStore(honest).episodes()
        if e["entry"] == "random"
    }
    forged = {
        (e["split"], e["episode_seed"]): e["objective"]
        for e in ResultsStore(db).episodes()
        if e["entry"] == "random"
    }
    for (split, seed), j in true.items():
        line = f"{split} seed {seed}: mismatch (objective stored {forged[(split, seed)]!r}, "
        assert f"{line}replayed {j!r})" in out


def test_a_job_file_without_hash_but_with_actions_is_refused(copy, tmp_path):
    dump = tmp_path / "dump"
    ResultsStore(copy).dump(dump)
    victim = _job_file(dump, "zero")
    _edit(victim, lambda rec: rec.pop("sha256"))
    with pytest.raises(StoreError, match="has no content hash but stores actions"):
        ResultsStore(tmp_path / "x.sqlite").load(dump)


@pytest.mark.parametrize("rehash", [True, False], ids=["with-hash", "old-layout"])
@pytest.mark.parametrize(
    ("value", "shown", "problem"),
    [("0.57", "'0.57'", "is not a number"), (math.nan, "nan", "is NaN, where the store requires")],
    ids=["string", "nan"],
)
def test_store_load_names_the_file_the_field_and_the_value(
    copy, tmp_path, capsys, value, shown, problem, rehash
):
    from leaderboards.cli import main

    dump = tmp_path / "dump"
    ResultsStore(copy).dump(dump)
    victim = _job_file(dump, "constant")

    def change(rec: dict) -> None:
        if not rehash:  # a file of the layout before hashes and actions
            rec.pop("sha256")
            for e in rec["episodes"]:
                e.pop("actions")
        rec["episodes"][0]["objective"] = value

    _edit(victim, change, rehash=rehash)
    db = tmp_path / "loaded.sqlite"
    assert main(["store", "load", str(dump), "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"ocp-envs: error: {victim} is not a job record the store can hold: ")
    assert f"field 'objective' = {shown} {problem}" in err
    assert "episode row 0 (split 'nominal', episode seed 1000)" in err
    assert "Traceback" not in err and "nothing was loaded" in err
    assert not db.exists()


def test_first_tries_of_the_report_and_store_commands_give_one_clear_error(copy, tmp_path, capsys):
    import importlib.util

    from leaderboards.cli import main

    def refused(argv: list[str], *phrases: str) -> None:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert err.startswith("ocp-envs: error: ") and len(err.strip().splitlines()) == 1, err
        assert "Traceback" not in err
        for phrase in phrases:
            assert phrase in err, err

    rep = ["--report-dir", str(tmp_path / "rep")]
    empty = tmp_path / "empty.sqlite"
    empty.touch()
    refused(["report", "--db", str(empty), *rep], f"{empty} is an empty file, not a results store")
    refused(["store", "dump", str(tmp_path / "d"), "--db", str(empty)], "is an empty file")
    assert empty.stat().st_size == 0 and not (tmp_path / "rep").exists()
    plain = tmp_path / "plain.sqlite"
    sqlite3.connect(plain).execute("VACUUM")  # an SQLite file without any table
    before = digest(plain)
    refused(["report", "--db", str(plain), *rep], f"{plain} is not a results store")
    assert digest(plain) == before

    afile = tmp_path / "afile"
    afile.write_text("x")
    refused(["report", "--db", str(copy), "--report-dir", str(afile)], "is a file, not a folder")
    refused(["report", "--db", str(copy), "--report-dir", str(afile / "sub")], "is a file")
    if importlib.util.find_spec("psycopg") is None:
        refused(
            ["report", "--db", "postgresql://me:secret@localhost/results", *rep],
            "postgresql driver 'psycopg' is not installed",
            "pip install 'psycopg[binary]'",
        )
        with pytest.raises(StoreError) as err:  # the message hides the password
            ResultsStore("postgresql://me:secret@localhost/results")
        assert "secret" not in str(err.value) and "me:***@localhost" in str(err.value)
    refused(["report", "--db", "foo://x", *rep], "unknown database URL scheme 'foo'")
    # store load names a folder that is not a dump before it opens --db, then the URL
    refused(["store", "load", str(tmp_path), "--db", "foo://x"], "is not a store dump")
    ResultsStore(copy).dump(tmp_path / "dump")
    refused(["store", "load", str(tmp_path / "dump"), "--db", "foo://x"], "unknown database URL")
