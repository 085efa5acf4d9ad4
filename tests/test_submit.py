"""Bring your own policy (leaderboards/submit.py, docs/submitting.md): the documented examples
run as they stand, a submitted entry is scored exactly as a built-in one, bad policies are
reported at the step they fail and lose nothing already computed."""

from __future__ import annotations

import json
import math
import re
import shlex
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from leaderboards import evaluate_policy
from leaderboards.metrics import scores
from leaderboards.store import ResultsStore
from leaderboards.submit import PolicyError, StoreConflict
from leaderboards.sweep import run_sweep

DOC = Path(__file__).resolve().parent.parent / "docs" / "submitting.md"
BATCH = "ocp_envs/BatchReactor-v0"


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", DOC.read_text(), flags=re.S)


def test_the_pid_example_scores_the_pid_loop_against_the_rigs_optimum(capsys):
    ns: dict = {}
    exec(compile(_blocks("python")[0], "docs/submitting.md PID example", "exec"), ns)
    result, score = ns["result"], ns["score"]
    assert score.entry == "my-pid" and score.kind == "submitted" and score.episodes == 2
    assert [r["episode_seed"] for r in result.rows] == [1000, 1001]
    # against each episode's certified optimum and the random floor on the same episode
    assert score.reference == pytest.approx(np.mean(list(result.references["nominal"].values())))
    assert 0 < score.reference < score.mean < score.random_mean
    assert 0.0 < score.score < 100.0 and score.max_violation == 0.0
    assert "my-pid on ocp_envs/HydraulicRigSine-v0 (nominal, 2 episodes): score" in (
        capsys.readouterr().out
    )


def test_the_sb3_example_trains_saves_submits_and_appears_in_the_report(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(_blocks("python")[1], "docs/submitting.md SB3 example", "exec"), {})
    assert (tmp_path / "ppo-batch.zip").is_file()
    for line in _blocks("bash")[0].strip().splitlines():
        argv = shlex.split(line)
        assert argv[0] == "ocp-envs"
        done = subprocess.run(
            [sys.executable, "-m", "leaderboards.cli", *argv[1:]],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-3000:]
    readme = (tmp_path / "my-report" / "README.md").read_text()
    row = next(r for r in readme.splitlines() if "| my-ppo |" in r)
    assert "| submitted |" in row
    store = ResultsStore(tmp_path / "my-results.sqlite")
    job = next(j for j in store.jobs() if j["entry"] == "my-ppo")
    prov = json.loads(job["config"])["provenance"]
    digest = __import__("hashlib").sha256((tmp_path / "ppo-batch.zip").read_bytes()).hexdigest()
    assert prov["sha256"] == digest and prov["algo"] == "ppo"
    assert prov["name"] == "my-ppo" and prov["notes"] == "PPO, 2000 steps"
    assert prov["version"].startswith("stable-baselines3 ")
    assert len([e for e in store.episodes() if e["entry"] == "my-ppo"]) == 10
    # the weights-only export of the same zip scores exactly the same, loading nothing pickled
    exec(compile(_blocks("python")[2], "docs/submitting.md safe export", "exec"), {})
    (line,) = _blocks("bash")[1].strip().splitlines()
    done = subprocess.run(
        [sys.executable, "-m", "leaderboards.cli", *shlex.split(line)[1:], "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    safe = json.loads(done.stdout)
    trusted = {
        e["episode_seed"]: e["objective"] for e in store.episodes() if e["entry"] == "my-ppo"
    }
    assert {r["episode_seed"]: r["objective"] for r in safe["rows"]} == pytest.approx(trusted)
    assert safe["provenance"]["loaded"] == "weights only"


def test_a_submitted_policy_scores_as_the_same_built_in_entry(tmp_path):
    """The zero action as a callable, submitted, against the leaderboard's own 'zero' floor."""
    store = run_sweep(
        [BATCH], ["zero", "random"], db=tmp_path / "r.sqlite", seeds=(1000, 1001), log=str
    )
    # without `episodes`, the evaluation seeds of the store's sweep (each has its random floor)
    ev = evaluate_policy(lambda obs: np.zeros(1), BATCH, name="my-zero", store=store)
    assert sorted({r["episode_seed"] for r in ev.rows}) == [1000, 1001]
    built = next(s for s in scores(store.episodes(), store.jobs()) if s.entry == "zero")
    mine = ev.score("nominal")
    assert mine.mean == pytest.approx(built.mean, rel=1e-12)
    assert mine.score == pytest.approx(built.score, rel=1e-12)
    assert mine.reference == pytest.approx(built.reference, rel=1e-12)
    # in the store the entry sits beside the built-in ones, the floor not written twice
    again = {s.entry: s for s in scores(store.episodes(), store.jobs())}
    assert again["my-zero"].kind == "submitted"
    assert again["my-zero"].score == pytest.approx(built.score, rel=1e-12)
    assert sum(j["entry"] == "random" for j in store.jobs()) == 1
    with pytest.raises(ValueError, match="already holds entry 'my-zero'"):
        evaluate_policy(lambda obs: np.zeros(1), BATCH, episodes=2, name="my-zero", store=store)
    # the sweep resumes on that store (nothing to do) and its report ranks the entry
    resumed = run_sweep(
        [BATCH],
        ["zero", "random"],
        db=tmp_path / "r.sqlite",
        seeds=(1000, 1001),
        resume=True,
        log=str,
    )
    from leaderboards.report import render

    readme, _, _ = render(resumed, tmp_path / "report", "test", "quick", figures=False)
    row = next(r for r in readme.read_text().splitlines() if "| my-zero |" in r)
    assert "| submitted |" in row and f"{mine.score:.2f}" in row


class _FailsIn:
    """Zero actions, then a failure at ``step`` of the episode ``seed``."""

    def __init__(self, seed, step, kind):
        self.seed, self.step, self.kind = seed, step, kind

    def reset(self, seed=None):
        self.current, self.k = seed, 0

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.k += 1
        if self.current == self.seed and self.k == self.step + 1:
            if self.kind == "raise":
                raise ZeroDivisionError("boom")
            if self.kind == "nan":
                return np.array([np.nan]), state
            if self.kind == "shape":
                return np.zeros(3), state
            time.sleep(0.05)
        return np.zeros(1), state


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        ("raise", r"the policy raised ZeroDivisionError\('boom'\)"),
        ("nan", r"action \[nan\] is not finite"),
        ("shape", r"action of shape \(3,\), the action space has shape \(1,\)"),
        ("slow", r"did not return within the step time limit of 0.02 s for an action"),
    ],
)
def test_a_failing_policy_is_named_at_its_step_and_keeps_the_finished_episodes(kind, message):
    with pytest.raises(PolicyError, match=message) as err:
        evaluate_policy(
            _FailsIn(1001, 7, kind), BATCH, episodes=3, name="bad", step_time_limit=0.02
        )
    assert "'bad' on ocp_envs/BatchReactor-v0, episode seed 1001, step 7" in str(err.value)
    assert [r["episode_seed"] for r in err.value.evaluation.rows] == [1000]


def test_the_command_line_keeps_the_finished_episodes_of_a_failing_policy(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.py").write_text(
        "import numpy as np\n"
        "def factory(env):\n"
        "    calls = {'n': 0}\n"
        "    def act(obs):\n"
        "        calls['n'] += 1\n"
        "        return np.zeros(1) if calls['n'] <= 25 else np.zeros(2)\n"
        "    return act\n"
    )
    from leaderboards.cli import main

    code = main(["evaluate", "--policy", "mine.py:factory", "--env", BATCH, "--name", "mine"])
    assert code == 2
    kept = json.loads((tmp_path / "mine-partial.json").read_text())
    assert [r["episode_seed"] for r in kept] == [1000]  # 20 steps an episode: episode 2 failed


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"split": "both!"}, "split = 'both!' must be one of nominal, robust, both"),
        ({"episodes": 0}, r"episodes = 0 must be an integer in \[1, 1000\]"),
        ({"name": "zero"}, "name = 'zero' is a built-in entry"),
        ({"name": "a|b"}, "must be a non-empty string of at most 100 printable characters"),
        ({"step_time_limit": -1.0}, "step_time_limit = -1.0 must be a number of seconds > 0"),
    ],
)
def test_bad_arguments_are_refused_before_anything_runs(kwargs, match):
    with pytest.raises(ValueError, match=match):
        evaluate_policy(lambda obs: np.zeros(1), BATCH, **kwargs)


def test_a_store_is_written_only_by_a_finished_evaluation(tmp_path):
    db = tmp_path / "r.sqlite"
    with pytest.raises(PolicyError):
        evaluate_policy(_FailsIn(1000, 3, "nan"), BATCH, episodes=2, name="bad", store=db)
    with sqlite3.connect(db) as con:
        assert con.execute("select count(*) from episodes").fetchone()[0] == 0


def test_numpy_integers_are_episode_counts_and_booleans_are_not_time_limits():
    ev = evaluate_policy(lambda obs: np.zeros(1), BATCH, episodes=np.int64(2), name="np-int")
    assert [r["episode_seed"] for r in ev.rows] == [1000, 1001]
    for bad in (True, np.bool_(True), "1", math.inf, math.nan):
        with pytest.raises(ValueError, match=r"step_time_limit = .* must be a number of seconds"):
            evaluate_policy(lambda obs: np.zeros(1), BATCH, episodes=1, step_time_limit=bad)


def test_a_policy_in_this_process_that_hangs_or_exits_is_stopped_at_its_step():
    release = threading.Event()

    def hangs(obs):
        release.wait(30.0)
        return np.zeros(1)

    t0 = time.perf_counter()
    with pytest.raises(PolicyError, match=r"did not return within the step time limit of 0\.5 s"):
        evaluate_policy(hangs, BATCH, episodes=1, name="hangs", step_time_limit=0.5)
    assert time.perf_counter() - t0 < 20.0
    release.set()
    with pytest.raises(PolicyError, match=r"seed 1000, step 0: the policy called sys.exit\(0\)"):
        evaluate_policy(lambda obs: sys.exit(0), BATCH, episodes=1, name="exits")


def test_a_factory_spec_runs_in_a_worker_process_that_is_killed_at_the_deadline(
    tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "slow.py").write_text(
        "import time\nimport numpy as np\n"
        "def make(env):\n"
        "    n = {'k': 0}\n"
        "    def act(obs):\n"
        "        n['k'] += 1\n"
        "        if n['k'] == 23:\n"
        "            time.sleep(3600)\n"
        "        return np.zeros(1)\n"
        "    return act\n"
    )
    t0 = time.perf_counter()
    with pytest.raises(PolicyError, match="seed 1001, step 2: the policy did not answer") as err:
        evaluate_policy("slow:make", BATCH, episodes=2, name="slow", step_time_limit=2.0)
    assert time.perf_counter() - t0 < 60.0
    assert [r["episode_seed"] for r in err.value.evaluation.rows] == [1000]
    assert err.value.evaluation.provenance["policy"] == "slow:make"


def test_two_evaluations_of_one_name_into_one_store_never_drop_rows_silently(tmp_path):
    db = tmp_path / "r.sqlite"

    class Racer:
        """Before its first episode, another evaluation of the same name finishes first."""

        def __init__(self):
            self.raced = False

        def reset(self, seed=None):
            if not self.raced:
                self.raced = True
                evaluate_policy(lambda obs: np.zeros(1), BATCH, episodes=1, name="dup", store=db)

        def __call__(self, obs):
            return np.full(1, 0.5)

    with pytest.raises(StoreConflict, match="another evaluation wrote entry 'dup'") as err:
        evaluate_policy(Racer(), BATCH, episodes=1, name="dup", store=db)
    assert [r["episode_seed"] for r in err.value.evaluation.rows] == [1000]
    rows = [e for e in ResultsStore(db).episodes() if e["entry"] == "dup"]
    assert len(rows) == 1 and rows[0]["objective"] != err.value.evaluation.rows[0]["objective"]
