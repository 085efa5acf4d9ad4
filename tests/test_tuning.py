"""baselines/rl/tuning.py: a tiny real Optuna study (PPO on the batch reactor, a few hundred env
steps a trial) that runs, resumes from its SQLite storage, and whose best trial's entry is
written into a copy of the hyperparameter files, read back by ``load_hyperparams`` and trained
by rl-zoo3; the YAML writer keeps the rest of the file; bad arguments are refused by name."""

from __future__ import annotations

import importlib
import re
import shutil
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip("stable_baselines3")
pytest.importorskip("optuna")

from baselines.rl import tuning
from baselines.rl.training import HYPERPARAMS_DIR, load_hyperparams
from leaderboards.cli import main

training = importlib.import_module("baselines.rl.training")

ENV_ID = "ocp_envs/BatchReactor-v0"
STEPS = 512


@pytest.fixture()
def hp_dir(tmp_path, monkeypatch):
    """A copy of the hyperparameter files that ``load_hyperparams`` and ``train`` read."""
    folder = tmp_path / "hyperparams"
    folder.mkdir()
    for name in ("ppo.yml", "sac.yml", "td3.yml", "quick.yml"):
        shutil.copy(HYPERPARAMS_DIR / name, folder / name)
    monkeypatch.setattr(training, "HYPERPARAMS_DIR", folder)
    monkeypatch.setattr(training, "QUICK_FILE", folder / "quick.yml")
    return folder


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("study")


def _tiny(study_dir: Path, n_trials: int, **kw) -> tuning.TuneResult:
    return tuning.tune(
        ENV_ID,
        "ppo",
        n_trials=n_trials,
        train_steps=STEPS,
        eval_seeds=(2000,),
        sampler_seed=3,
        storage=study_dir / "ppo.sqlite",
        summary_path=study_dir / "summary.yml",
        **kw,
    )


@pytest.fixture(scope="module")
def first(study_dir):
    return _tiny(study_dir, 2)


def test_a_tiny_study_runs_with_the_current_entry_as_trial_0(first, study_dir):
    trials = first.study.get_trials()
    assert len(trials) == 2
    assert trials[0].user_attrs["role"] == tuning.CURRENT_ROLE
    assert trials[0].user_attrs["hyperparams"] == {}  # the entry as it is
    base, _ = tuning._raw_entry("ppo", ENV_ID)
    assert trials[0].params == tuning.current_params("ppo", base)
    s = yaml.safe_load((study_dir / "summary.yml").read_text())
    assert s == yaml.safe_load(yaml.safe_dump(first.summary))  # what was written is returned
    assert s["trials"]["total"] == 2 and s["train_steps_per_run"] == STEPS
    assert s["trials"].get("complete", 0) + s["trials"].get("fail", 0) == 2
    assert s["eval_seeds"] == [2000] and s["optuna_version"] and s["git_revision"]
    assert s["search_space"] == tuning.search_space("ppo") and s["core_seconds"] > 0
    assert s["current_entry"]["trial"] == 0
    best, cur = s["best"], s["current_entry"]
    assert best["value"] >= cur["value"]
    assert s["written"] is False  # write=False: the repository's files are never touched
    # the value is sign * J of a feasible episode (the reactor has no constraints to violate)
    assert cur["infeasible_episodes"] == 0 and cur["value"] == pytest.approx(cur["mean_objective"])


def test_the_study_resumes_from_its_storage(first, study_dir):
    again = _tiny(study_dir, 1)
    trials = again.study.get_trials()
    assert len(trials) == 3  # added to, not restarted
    assert [t.number for t in trials] == [0, 1, 2]
    assert sum(t.user_attrs.get("role") == tuning.CURRENT_ROLE for t in trials) == 1
    assert trials[2].params != trials[1].params  # the resumed sampler draws anew
    assert again.summary["trials"]["this_call"] == 1
    with pytest.raises(ValueError, match=r"other settings .*train_steps"):
        tuning.tune(ENV_ID, "ppo", 1, STEPS + 1, storage=study_dir / "ppo.sqlite")


def test_the_best_entry_is_written_read_back_and_trained_by_rl_zoo3(
    first, hp_dir, tmp_path, monkeypatch
):
    pytest.importorskip("rl_zoo3")
    import rl_zoo3.train

    best = max(
        (t for t in first.study.get_trials() if t.value is not None and t.number > 0),
        key=lambda t: t.value,
    )
    overrides = best.user_attrs["hyperparams"]
    path = hp_dir / "ppo.yml"
    before = path.read_text()
    tuning.write_entry("ppo", ENV_ID, overrides, "a test", ["tuned in a test"], path)
    after = path.read_text()
    # header kept, version bumped with the reason, the default entry untouched
    version = int(re.match(r"# version: (\d+)", before.splitlines()[1]).group(1)) + 1
    assert after.splitlines()[0] == before.splitlines()[0]
    assert after.splitlines()[1].startswith(f"# version: {version} (")
    assert after.splitlines()[2] == f"# version {version}: a test"
    assert yaml.safe_load(after)["default"] == yaml.safe_load(before)["default"]
    assert after.endswith(before[before.index("# For envs without an entry") :])
    hp = load_hyperparams("ppo", ENV_ID)
    for key, value in overrides.items():
        assert hp[key] == value
    assert (
        hp["quick_n_timesteps"] == yaml.safe_load((hp_dir / "quick.yml").read_text())["ppo"][ENV_ID]
    )
    # rl-zoo3 trains with the written file as it is
    argv = ["rl_zoo3.train", "--algo", "ppo", "--env", ENV_ID, "--gym-packages", "ocp_envs"]
    argv += ["-n", "256", "--seed", "0", "--device", "cpu", "--conf-file", str(path)]
    argv += ["-f", str(tmp_path / "zoo"), "--eval-freq", "-1", "--verbose", "0"]
    monkeypatch.setattr(sys, "argv", argv)
    rl_zoo3.train.train()
    saved = list((tmp_path / "zoo" / "ppo").glob("*/ocp_envs-BatchReactor-v0.zip"))
    assert len(saved) == 1
    config = yaml.unsafe_load((saved[0].parent / "ocp_envs-BatchReactor-v0" / "config.yml").open())
    used = dict(config)
    assert used["policy_kwargs"] == overrides.get("policy_kwargs", used["policy_kwargs"])
    for key in ("learning_rate", "batch_size", "n_steps", "gamma"):
        if key in overrides:
            assert used[key] == overrides[key]


def test_written_only_when_the_best_beats_the_current_entry(first, study_dir, hp_dir):
    """tune(write=True) on a copy of the files: the entry changes exactly when the best trial
    beats trial 0, and the summary says which."""
    path = hp_dir / "ppo.yml"
    before = path.read_text()
    storage = hp_dir / "copy.sqlite"
    shutil.copy(study_dir / "ppo.sqlite", storage)
    res = tuning.tune(
        ENV_ID,
        "ppo",
        n_trials=1,
        train_steps=STEPS,
        eval_seeds=(2000,),
        sampler_seed=3,
        storage=storage,
        summary_path=hp_dir / "written.yml",
        hyperparams_path=path,
        write=True,
    )
    s = res.summary
    beats = s["best"]["trial"] != s["current_entry"]["trial"]
    assert res.written is beats and s["written"] is beats
    if beats:
        assert s["best"]["value"] > s["current_entry"]["value"]
        hp = load_hyperparams("ppo", ENV_ID)
        assert all(hp[k] == v for k, v in s["best"]["hyperparams"].items())
        assert "beats the current entry" in s["written_why"]
    else:
        assert path.read_text() == before and "no trial beats" in s["written_why"]


def test_an_env_without_an_entry_gets_one_before_default(hp_dir):
    path = hp_dir / "sac.yml"
    env = "ocp_envs/ManutecR3MinEnergy-v0"
    before = yaml.safe_load(path.read_text())
    version = int(re.match(r"# version: (\d+)", path.read_text().splitlines()[1]).group(1))
    tuning.write_entry("sac", env, {"tau": 0.02, "learning_rate": 1e-5}, "why", (), path)
    text = path.read_text()
    data = yaml.safe_load(text)
    entries = [k for k in before if k != "default"]  # the file's own entries, kept in order
    assert env not in before and list(data) == [*entries, env, "default"]
    assert data[env] == {**before["default"], "tau": 0.02, "learning_rate": 1e-5}
    assert all(data[k] == before[k] for k in [*entries, "default"])
    assert text.index(f"{env}:") < text.index("# For envs without an entry")
    assert load_hyperparams("sac", env)["tau"] == 0.02
    # written again: replaced in place, version bumped again
    tuning.write_entry("sac", env, {"tau": 0.05}, "again", (), path)
    data = yaml.safe_load(path.read_text())
    assert list(data) == [*entries, env, "default"] and data[env]["tau"] == 0.05
    assert path.read_text().splitlines()[1].startswith(f"# version: {version + 2} (")


def _write_many(path: str, env_ids: list[str]) -> None:
    for i, env in enumerate(env_ids):
        tuning.write_entry("sac", env, {"tau": 0.01 + i * 1e-3}, f"writer {env}", (), path)


def test_studies_writing_one_file_at_once_lose_no_entry(hp_dir):
    """Two processes (two studies of other envs) write entries of one file at the same time:
    every entry lands, each with its own value, and the file still parses."""
    import multiprocessing

    path = hp_dir / "sac.yml"
    ctx = multiprocessing.get_context("spawn")
    groups = [[f"ocp_envs/Writer{w}Env{i}-v0" for i in range(12)] for w in range(2)]
    procs = [ctx.Process(target=_write_many, args=(str(path), g)) for g in groups]
    for p in procs:
        p.start()
    for p in procs:
        p.join(timeout=120)
    assert [p.exitcode for p in procs] == [0, 0]
    data = yaml.safe_load(path.read_text())
    for g in groups:
        for i, env in enumerate(g):
            assert data[env]["tau"] == pytest.approx(0.01 + i * 1e-3), env
    assert list(data)[-1] == "default"


def test_search_space_holds_every_current_entry():
    for algo in tuning.SEARCH_SPACES:
        for name in (ENV_ID, "default"):
            entry, _ = tuning._raw_entry(algo, name)
            point = tuning.current_params(algo, entry)
            assert point is not None, (algo, name)
            over = tuning.entry_overrides(algo, point, entry)
            assert {k: entry[k] for k in over if k != "policy_kwargs"} == {
                k: v for k, v in over.items() if k != "policy_kwargs"
            }


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"algo": "a2c"}, "unknown algorithm 'a2c'; allowed: ppo, sac, td3"),
        ({"env_id": "ocp_envs/Nope-v0"}, "env id 'ocp_envs/Nope-v0' is not a registered env"),
        ({"n_trials": -1}, r"n_trials = -1 must be an integer in \[0, 1000\]"),
        ({"n_trials": 2.5}, r"n_trials = 2.5 must be an integer in \[0, 1000\]"),
        ({"train_steps": 10}, r"train_steps = 10 must be an integer in \[100, 10000000\]"),
        ({"train_seeds": ()}, r"train_seeds = \(\) must be a non-empty sequence"),
        ({"train_seeds": (0, -1)}, "train_seeds element = -1 must be an integer >= 0"),
        ({"train_seeds": (1, 1)}, r"train_seeds = \[1, 1\] repeats a seed"),
        ({"eval_seeds": "x"}, "eval_seeds = 'x' must be a non-empty sequence"),
        ({"sampler_seed": -3}, "sampler_seed = -3 must be an integer >= 0"),
        ({"timeout": 0}, "timeout = 0 must be a number of seconds > 0"),
        ({"storage": "study.json"}, "storage = 'study.json' must be a SQLite file"),
        ({"backend": "jax"}, "backend = 'jax' is not supported; allowed: sb3, sbx"),
        ({"env_kwargs": {"n_steps": -3}}, r"n_steps = -3 is outside the allowed range"),
    ],
)
def test_bad_arguments_are_named(kwargs, message, tmp_path):
    args = {"env_id": ENV_ID, "algo": "ppo", "n_trials": 1, "train_steps": STEPS}
    args["storage"] = tmp_path / "s.sqlite"
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        tuning.tune(**args)
    assert not (tmp_path / "s.sqlite").exists()


def test_cli_refuses_bad_values_by_name(capsys, tmp_path):
    db = str(tmp_path / "s.sqlite")
    base = ["tune", "--env", ENV_ID, "--storage", db]
    assert main([*base, "--algo", "dqn", "--trials", "2", "--steps", "512"]) == 2
    assert "unknown algorithm 'dqn'; allowed: ppo, sac, td3" in capsys.readouterr().err
    assert main([*base, "--algo", "ppo", "--trials", "-1", "--steps", "512"]) == 2
    assert "--trials -1 must be in [0, 1000]" in capsys.readouterr().err
    assert main([*base, "--algo", "ppo", "--trials", "2", "--steps", "5"]) == 2
    assert "--steps 5 must be in [100, 10000000]" in capsys.readouterr().err
    assert main([*base, "--algo", "ppo", "--trials", "2", "--eval-episodes", "0"]) == 2
    assert "--eval-episodes 0 must be >= 1" in capsys.readouterr().err


def test_cli_runs_a_study(capsys, tmp_path):
    db = tmp_path / "s.sqlite"
    argv = ["tune", "--env", ENV_ID, "--algo", "ppo", "--trials", "1", "--steps", str(STEPS)]
    assert main([*argv, "--storage", str(db), "--eval-episodes", "1"]) == 0
    out = capsys.readouterr()
    assert "trial 0 [current entry]: complete" in out.err
    assert f"summary: {db.with_suffix('.yml')}" in out.out
    assert db.with_suffix(".yml").is_file()


def test_zero_trials_summarise_the_storage(first, study_dir):
    before = len(first.study.get_trials())
    res = _tiny(study_dir, 0)
    assert len(res.study.get_trials()) >= before
    assert res.summary["trials"]["this_call"] == 0
    assert res.summary["best"]["trial"] == res.study.best_trial.number


def test_an_infeasible_best_is_never_written(hp_dir, monkeypatch):
    """A trial that beats trial 0 only by the penalised value of infeasible episodes."""
    real = tuning.evaluate_run

    def fake(run_dir, env_id, seeds, env_kwargs):
        score = real(run_dir, env_id, seeds, env_kwargs)
        if fake.calls:  # every run after trial 0's: better, but infeasible
            score = tuning.RunScore(score.value + 1.0, score.mean_objective, len(seeds), len(seeds))
        fake.calls += 1
        return score

    fake.calls = 0
    monkeypatch.setattr(tuning, "evaluate_run", fake)
    path = hp_dir / "ppo.yml"
    before = path.read_text()
    res = tuning.tune(
        ENV_ID,
        "ppo",
        n_trials=2,
        train_steps=STEPS,
        eval_seeds=(2000,),
        storage=hp_dir / "inf.sqlite",
        summary_path=hp_dir / "inf.yml",
        hyperparams_path=path,
        write=True,
    )
    assert res.summary["best"]["trial"] == 1 and res.summary["best"]["infeasible_episodes"] == 1
    assert res.written is False and "never written" in res.summary["written_why"]
    assert path.read_text() == before


def test_a_study_on_sbx_records_its_backend(tmp_path):
    """``ocp-envs tune --backend sbx``: every trial trains with sbx; the study's settings and
    summary say so, and a resume on SB3 is refused (other settings)."""
    pytest.importorskip("sbx")
    kw = {"n_trials": 1, "train_steps": STEPS, "eval_seeds": (2000,)}
    res = tuning.tune(ENV_ID, "ppo", storage=tmp_path / "s.sqlite", backend="sbx", **kw)
    assert res.summary["backend"] == "sbx"
    with pytest.raises(ValueError, match="other settings"):
        tuning.tune(ENV_ID, "ppo", storage=tmp_path / "s.sqlite", **kw)
