"""Stored actions and their replay (``leaderboards/verify.py``, ``ocp-envs verify``): every
episode of a sweep replays to its stored values, a tampered objective or tampered actions are a
mismatch that names the true replayed value, rows without actions are "not verifiable", and the
report marks each row."""

from __future__ import annotations

import gzip
import json
import shutil
import sqlite3
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from leaderboards.cli import main
from leaderboards.evaluate import ReplayError, replay_episode, run_batch, run_episode
from leaderboards.store import ResultsStore, pack_actions
from leaderboards.sweep import run_sweep
from leaderboards.verify import MISMATCH, NOT_VERIFIABLE, VERIFIED, verify_store

ID = "ocp_envs/BatchReactor-v0"
ENTRIES = ["constant", "random"]  # no solver, no training; random's actions differ per step
SEEDS = (1000, 1001)
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def swept(tmp_path_factory) -> Path:
    """A closed results file of a small sweep (both splits, 2 episodes each)."""
    tmp = tmp_path_factory.mktemp("verify")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("OCP_ENVS_CACHE", str(tmp / "cache"))
        store = run_sweep(
            [ID], ENTRIES, db=tmp / "s.sqlite", workers=1, seeds=SEEDS, work_dir=tmp / "runs",
            log=lambda s: None,
        )  # fmt: skip
    store.close()
    return tmp / "s.sqlite"


@pytest.fixture
def db(swept, tmp_path) -> Path:
    dst = tmp_path / "r.sqlite"
    shutil.copy(swept, dst)
    return dst


def _table_row(readme: str, entry: str) -> list[str]:
    line = next(x for x in readme.splitlines() if x.startswith("| ") and f"| {entry} |" in x)
    return [c.strip() for c in line.strip("|").split("|")]


def _header(readme: str) -> list[str]:
    line = next(x for x in readme.splitlines() if x.startswith("| rank |"))
    return [c.strip() for c in line.strip("|").split("|")]


def _verified_cell(readme: str, entry: str) -> str:
    return _table_row(readme, entry)[_header(readme).index("verified")]


def test_every_episode_of_a_sweep_stores_its_actions_and_replays_exactly(db):
    store = ResultsStore(db)
    episodes = store.episodes()
    assert len(episodes) == len(ENTRIES) * len(SEEDS) * 2  # nominal and robust
    keys = {(e["job_key"], e["split"], e["episode_seed"]) for e in episodes}
    assert store.action_keys() == keys
    job = next(e["job_key"] for e in episodes if e["entry"] == "random")
    actions = store.episode_actions(job)
    assert all(a.shape == (20, 1) and a.dtype == np.float64 for a in actions.values())
    assert not np.array_equal(actions[("nominal", 1000)], actions[("nominal", 1001)])

    verdicts = verify_store(store)
    assert [v.verdict for v in verdicts] == [VERIFIED] * len(episodes)
    by_key = {(e["job_key"], e["split"], e["episode_seed"]): e for e in episodes}
    for v in verdicts:  # the same code on the same actions: the same floats
        row = by_key[(v.job_key, v.split, v.episode_seed)]
        assert v.replayed == {
            k: row[k] for k in ("objective", "max_violation", "integrated_violation", "steps")
        }
    assert {k: v["verdict"] for k, v in store.verdicts().items()} == dict.fromkeys(keys, VERIFIED)


def test_a_tampered_objective_is_a_mismatch_that_names_the_true_replayed_value(
    db, tmp_path, capsys, monkeypatch
):
    monkeypatch.setattr("sys.argv", ["ocp-envs", "report"])
    assert main(["verify", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert f"{ID}|random|quick|seed=0: 4 verified" in out
    assert "8 episode rows of 2 jobs: 8 verified, 0 mismatch, 0 not verifiable" in out
    rep = tmp_path / "rep"
    assert main(["report", "--db", str(db), "--report-dir", str(rep)]) == 0
    readme = (rep / "README.md").read_text()
    assert _verified_cell(readme, "random") == _verified_cell(readme, "constant") == "yes"
    assert "- verified: 8 of 8 episode rows replayed from their stored actions and verified" in (
        readme
    )

    # claim the optimum for one episode of the random policy
    with sqlite3.connect(db) as con:
        true_j, optimum = con.execute(
            "SELECT objective, reference FROM episodes WHERE entry = 'random' "
            "AND split = 'nominal' AND episode_seed = 1000"
        ).fetchone()
        con.execute(
            "UPDATE episodes SET objective = reference WHERE entry = 'random' "
            "AND split = 'nominal' AND episode_seed = 1000"
        )
    assert optimum > true_j + 0.1
    # before verify runs again, the changed row is no longer counted as verified
    assert main(["report", "--db", str(db), "--report-dir", str(rep)]) == 0
    readme = (rep / "README.md").read_text()
    assert _verified_cell(readme, "random") == "partly (3 of 4 rows)"
    assert "1 not checked yet" in readme

    assert main(["verify", "--db", str(db)]) == 1
    out = capsys.readouterr().out
    assert f"{ID}|random|quick|seed=0: 3 verified, 1 mismatch" in out
    assert f"nominal seed 1000: mismatch (objective stored {optimum!r}, replayed {true_j!r})" in out
    assert "8 episode rows of 2 jobs: 7 verified, 1 mismatch, 0 not verifiable" in out
    store = ResultsStore(db)
    v = store.verdicts()[(f"{ID}|random|quick|seed=0", "nominal", 1000)]
    assert v["verdict"] == MISMATCH
    assert v["stored"]["objective"] == optimum and v["replayed"]["objective"] == true_j
    assert main(["report", "--db", str(db), "--report-dir", str(rep)]) == 0
    readme = (rep / "README.md").read_text()
    assert _verified_cell(readme, "random") == "no (mismatch)"
    assert _verified_cell(readme, "constant") == "yes"
    assert "1 differ from their replay" in readme


def test_tampered_or_truncated_actions_are_a_mismatch(db):
    store = ResultsStore(db)
    job = f"{ID}|random|quick|seed=0"
    row = next(e for e in store.episodes() if e["job_key"] == job and e["split"] == "nominal")
    seed = row["episode_seed"]
    actions = store.episode_actions(job)[("nominal", seed)]

    def put(a: np.ndarray) -> None:
        steps, width, data = pack_actions(a)
        with sqlite3.connect(db) as con:
            con.execute(
                "UPDATE actions SET steps = ?, width = ?, data = ? WHERE job_key = ? "
                "AND split = 'nominal' AND episode_seed = ?",
                (steps, width, data, job, seed),
            )

    put(np.full_like(actions, 5.0))  # another control: another objective
    (v,) = [v for v in verify_store(store, [job]) if (v.split, v.episode_seed) == ("nominal", seed)]
    assert v.verdict == MISMATCH and v.replayed["objective"] != row["objective"]
    assert v.reason.startswith(f"objective stored {row['objective']!r}, replayed ")

    put(actions[:-1])  # one action short: the env wants one more
    (v,) = [v for v in verify_store(store, [job]) if (v.split, v.episode_seed) == ("nominal", seed)]
    assert v.verdict == MISMATCH and "goes on past its 19 stored actions" in v.reason

    put(np.vstack([actions, actions[-1:]]))  # one too many: the episode ends before
    (v,) = [v for v in verify_store(store, [job]) if (v.split, v.episode_seed) == ("nominal", seed)]
    assert v.verdict == MISMATCH and "ended after 20 of its 21 stored actions" in v.reason


def test_actions_travel_in_dumps_and_verify_in_the_loaded_store(db, tmp_path):
    src = ResultsStore(db)
    src.dump(tmp_path / "dump")
    for path in (tmp_path / "dump" / "jobs").iterdir():
        rec = json.loads(gzip.decompress(path.read_bytes()))
        assert len(rec["sha256"]) == 64
        assert all(e["actions"]["shape"] == [20, 1] for e in rec["episodes"])
    dst = ResultsStore(tmp_path / "loaded.sqlite")
    assert dst.load(tmp_path / "dump") == len(ENTRIES)
    assert dst.unverified_jobs() == {}
    assert dst.action_keys() == src.action_keys()
    for job in dst.done_jobs():
        a, b = src.episode_actions(job), dst.episode_actions(job)
        assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    assert {v.verdict for v in verify_store(dst)} == {VERIFIED}
    assert dst.verdicts() and src.dump(tmp_path / "dump") == {"written": 0, "kept": 2}


def test_rows_of_the_committed_store_load_unverified_and_are_not_verifiable(tmp_path, capsys):
    """Files of the committed full store (from before hashes and actions) load, their jobs
    marked unverified; verify calls their rows "not verifiable" (exit 0), the report "not
    replayable"; dumped again they stay byte for byte what they were."""
    full = ROOT / "leaderboards" / "full-store"
    dump = tmp_path / "old"
    (dump / "jobs").mkdir(parents=True)
    shutil.copytree(full / "refs", dump / "refs")
    shutil.copy(full / "meta.json", dump / "meta.json")
    names = [p.name for p in (full / "jobs").glob("ocp_envs_BatchReactor-v0_*seed=0-*")]
    names = sorted(n for n in names if "_random_" in n or "_zero_" in n)
    assert len(names) == 2
    for n in names:
        shutil.copy(full / "jobs" / n, dump / "jobs" / n)
    before = {p.relative_to(dump): p.read_bytes() for p in dump.rglob("*.gz")}

    db = tmp_path / "old.sqlite"
    assert main(["store", "load", str(dump), "--db", str(db)]) == 0
    store = ResultsStore(db)
    assert set(store.unverified_jobs()) == store.done_jobs() and len(store.done_jobs()) == 2
    assert all("without content hash" in r for r in store.unverified_jobs().values())
    capsys.readouterr()
    assert main(["verify", "--db", str(db)]) == 0
    out = capsys.readouterr().out
    assert f"{ID}|random|full|seed=0: 20 not verifiable (no stored actions)" in out
    assert "40 episode rows of 2 jobs: 0 verified, 0 mismatch, 40 not verifiable" in out
    assert {v["verdict"] for v in store.verdicts().values()} == {NOT_VERIFIABLE}

    assert main(["store", "dump", str(dump), "--db", str(db)]) == 0
    assert {p.relative_to(dump): p.read_bytes() for p in dump.rglob("*.gz")} == before
    store.dump(tmp_path / "again")  # into a new folder: the same files, still without hash
    for n in names:
        assert (tmp_path / "again" / "jobs" / n).read_bytes() == (dump / "jobs" / n).read_bytes()

    rep = tmp_path / "rep"
    assert main(["report", "--db", str(db), "--report-dir", str(rep)]) == 0
    readme = (rep / "README.md").read_text()
    assert _verified_cell(readme, "random") == _verified_cell(readme, "zero") == "not replayable"
    assert (
        "- verified: 0 of 40 episode rows replayed from their stored actions and verified "
        "(`ocp-envs verify`); 40 not replayable (no stored actions); 2 jobs loaded from dump "
        "files without content hash (written before hashes)"
    ) in readme


def test_a_version_1_store_is_upgraded_and_a_read_only_one_still_reads(db, tmp_path):
    with sqlite3.connect(db) as con:  # the layout before actions, verdicts and hashes
        for t in ("actions", "verdicts", "unverified_jobs"):
            con.execute(f"DROP TABLE {t}")
        con.execute("UPDATE meta SET value = '1' WHERE key = 'schema_version'")
        (n,) = con.execute("SELECT count(*) FROM episodes").fetchone()
    ro = ResultsStore(f"sqlite:///file:{db}?mode=ro&uri=true")  # cannot be upgraded: read it
    assert len(ro.episodes()) == n and ro.action_keys() == set() and ro.verdicts() == {}
    assert {v.verdict for v in verify_store(ro, record=False)} == {NOT_VERIFIABLE}
    with pytest.raises(ValueError, match=r"is read-only .* schema version 1"):
        verify_store(ro)
    ro.close()
    ResultsStore(db).close()  # upgraded in place: the tables added, no row changed
    with sqlite3.connect(db) as con:
        assert con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone() == (
            "2",
        )
        assert con.execute("SELECT count(*) FROM actions").fetchone() == (0,)
        assert con.execute("SELECT count(*) FROM episodes").fetchone() == (n,)


class _Batched:
    """A batched float32 policy whose action depends on the observation (a feedback law)."""

    name = "batched-feedback"
    batched = True

    def reset(self, seed=None) -> None:
        pass

    def predict(self, obs, state=None, **kw):
        obs = np.asarray(obs)
        return (5.0 * obs[:, :1] + 0.5 * np.sin(7.0 * obs[:, 1:2])).astype(np.float32), None


def test_actions_of_a_batch_replay_on_the_single_env():
    """``run_batch`` keeps each copy's actions; replayed on ``gym.make`` they give what the
    single env's ``run_episode`` gives for that seed."""
    batch = run_batch(ID, _Batched(), SEEDS)
    env = gym.make(ID)
    for ep in batch:
        assert ep.actions.shape == (ep.steps, 1) and ep.actions.dtype == np.float64
        again = replay_episode(env, ep.actions, ep.seed)
        one = run_episode(env, _Single(), ep.seed)
        assert again.objective == pytest.approx(ep.objective, rel=1e-12, abs=0)
        assert again.objective == one.objective
        assert (again.max_violation, again.integrated_violation) == (
            one.max_violation,
            one.integrated_violation,
        )
        assert np.array_equal(one.actions, ep.actions)
        assert ep.row(job_key="k")["actions"] == ep.actions.tolist()
    with pytest.raises(ReplayError, match="past its 0 stored actions"):
        replay_episode(env, np.zeros((0, 1)), SEEDS[0])


class _Single(_Batched):
    batched = False

    def predict(self, obs, state=None, **kw):
        action, _ = super().predict(np.asarray(obs)[None])
        return action[0], None


def test_verify_command_refuses_bad_arguments(db, tmp_path, capsys):
    before = db.read_bytes()
    assert main(["verify", "--db", str(tmp_path / "none.sqlite")]) == 2
    assert "no such results file" in capsys.readouterr().err
    assert main(["verify", "--db", str(db), "--rtol", "0"]) == 2
    assert "--rtol 0.0 must be in (0, 1)" in capsys.readouterr().err
    assert main(["verify", "--db", str(db), "--job", "no|such|job"]) == 2
    assert "holds no finished job 'no|such|job'" in capsys.readouterr().err
    assert db.read_bytes() == before  # nothing replayed, nothing recorded
    assert not (tmp_path / "none.sqlite").exists()
