"""RL baselines: hyperparameter files, seeded training, the saved run and ``RLPolicy``.

The agents train for a few thousand steps only (the whole module takes well under a minute on
two cores); the tests check what the leaderboard relies on, not how well they learn.
"""

from __future__ import annotations

import importlib
import json
import shutil
import subprocess
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecNormalize

from baselines.rl import (
    ALGOS,
    RLPolicy,
    load_hyperparams,
    make_training_env,
    train,
)
from leaderboards.evaluate import run_episode

# the training module (``baselines.rl.train`` is the function)
train_module = importlib.import_module("baselines.rl.training")

ENV_ID = "ocp_envs/BatchReactor-v0"
J_STAR = 0.5732976  # N = 20, the env's certified optimum (an upper bound for every policy)
REPO = Path(__file__).resolve().parents[1]
PPO_STEPS = 2048
SAC_STEPS = 1500


def _grid() -> np.ndarray:
    """Fixed observations (x1, x2, t) inside the observation space, corners included."""
    rng = np.random.default_rng(123)
    pts = rng.uniform(0.0, 1.0, size=(40, 3))
    corners = np.array([[a, b, c] for a in (0.0, 1.0) for b in (0.0, 1.0) for c in (0.0, 1.0)])
    return np.vstack([pts, corners, [[1.0, 0.0, 0.0], [0.3, 0.5, 0.95]]])


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo0")
    return train(ENV_ID, "ppo", seed=0, timesteps=PPO_STEPS, out_dir=out)


@pytest.fixture(scope="module")
def sac_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sac0")
    return train(ENV_ID, "sac", seed=0, timesteps=SAC_STEPS, out_dir=out, tensorboard=False)


# ---- hyperparameter files -------------------------------------------------------------------
@pytest.mark.parametrize("algo", ALGOS)
def test_hyperparameter_files_are_complete_and_valid(algo):
    for env_id in (ENV_ID, "default"):
        hp = load_hyperparams(algo, env_id)
        assert hp["policy"] == "MlpPolicy"
        assert 0.99 <= hp["gamma"] <= 1.0  # finite horizon: the return must be the objective
        full, quick = int(hp["n_timesteps"]), int(hp["quick_n_timesteps"])
        assert 1000 <= quick < full
        # every key is an argument of the algorithm or one of ours, and the strings parse
        kwargs = train_module.algorithm_kwargs(algo, hp, 1, f"{algo}/{env_id}")
        assert isinstance(kwargs["policy_kwargs"], dict)
    text = train_module.hyperparams_file(algo).read_text()
    assert "# version: " in text.splitlines()[1]


def test_batch_reactor_budgets():
    assert int(load_hyperparams("ppo", ENV_ID)["n_timesteps"]) == 200_000
    for algo in ("sac", "td3"):
        assert int(load_hyperparams(algo, ENV_ID)["n_timesteps"]) == 100_000
    assert load_hyperparams("ppo", ENV_ID)["normalize"] is True
    assert load_hyperparams("sac", ENV_ID)["normalize"] is False


def test_env_without_entry_falls_back_to_default():
    assert load_hyperparams("sac", "Pendulum-v1") == load_hyperparams("sac", "default")


def test_unknown_algo_and_env_are_rejected():
    with pytest.raises(ValueError, match=r"unknown algorithm 'a2c'; allowed: ppo, sac, td3"):
        load_hyperparams("a2c", ENV_ID)
    with pytest.raises(ValueError, match=r"'a2c'.*ppo, sac, td3"):
        train(ENV_ID, "a2c", seed=0, timesteps=100)
    with pytest.raises(ValueError, match=r"'ocp_envs/Nope-v0' is not a registered env"):
        load_hyperparams("ppo", "ocp_envs/Nope-v0")
    with pytest.raises(ValueError, match=r"budget = 'huge'; allowed: quick, full"):
        train(ENV_ID, "ppo", seed=0, budget="huge")
    with pytest.raises(ValueError, match=r"timesteps = 0 must be a whole number"):
        train(ENV_ID, "ppo", seed=0, timesteps=0)


def test_bad_hyperparameters_are_named(tmp_path):
    with pytest.raises(ValueError, match=r"'n_stepz' is not a hyperparameter of PPO; allowed:.*"):
        train(ENV_ID, "ppo", 0, timesteps=64, out_dir=tmp_path, hyperparams={"n_stepz": 8})
    with pytest.raises(ValueError, match=r"unsupported expression .__import__\('os'\).; allowed"):
        train_module._literal("dict(a=__import__('os'))", "policy_kwargs")
    with pytest.raises(ValueError, match=r"noise_type = 'pink'; allowed: normal"):
        train_module.algorithm_kwargs("td3", {"noise_type": "pink"}, 1, "td3.yml")


def test_policy_kwargs_strings_parse_like_rl_zoo3():
    import torch

    pk = train_module._literal(
        "dict(log_std_init=-2, ortho_init=False, activation_fn=nn.ReLU, "
        "net_arch=dict(pi=[256], vf=[256]), optimizer_class=th.optim.Adam)",
        "policy_kwargs",
    )
    assert pk == {
        "log_std_init": -2,
        "ortho_init": False,
        "activation_fn": torch.nn.ReLU,
        "net_arch": {"pi": [256], "vf": [256]},
        "optimizer_class": torch.optim.Adam,
    }
    assert train_module.normalize_kwargs("{'norm_obs': True, 'norm_reward': False}") == {
        "norm_obs": True,
        "norm_reward": False,
    }
    sched = train_module._schedule("lin_0.001", "learning_rate")
    assert sched(1.0) == pytest.approx(1e-3) and sched(0.0) == 0.0


def test_learning_curve_windows():
    eps = [(20 * (i + 1), 0.1 * i, 0.1 * i) for i in range(50)]  # one episode per 20 steps
    curve = train_module.learning_curve(eps, 1000, points=10, window=5)
    assert [c[0] for c in curve] == list(range(100, 1001, 100))
    # at 100 steps episodes 0..4 have ended: mean of 0.0 ... 0.4
    assert curve[0][1] == pytest.approx(0.2) and curve[0][2] == pytest.approx(0.2)
    assert curve[-1][1] == pytest.approx(0.1 * np.mean(range(45, 50)))


# ---- training and the saved run ---------------------------------------------------------------
@pytest.mark.parametrize("fixture", ["ppo_run", "sac_run"])
def test_trained_policy_scores_in_range_with_return_equal_objective(fixture, request):
    res = request.getfixturevalue(fixture)
    assert res.env_steps >= (PPO_STEPS if res.algo == "ppo" else SAC_STEPS)
    assert res.wall_seconds > 0
    policy = RLPolicy(res.config_path.parent)
    assert policy.name == f"{res.algo}(seed=0)"
    env = gym.make(ENV_ID)
    for seed in (1000, 1001):
        ep = run_episode(env, policy, seed)
        assert ep.steps == 20
        assert 0.0 <= ep.objective <= J_STAR + 1e-9
        assert ep.episode_return == pytest.approx(ep.objective, abs=1e-12)
        assert ep.max_violation == 0.0
    # the learning curve: (env steps, mean return, mean objective), increasing steps, same range
    curve = res.learning_curve
    assert len(curve) >= 5
    steps = [c[0] for c in curve]
    assert steps == sorted(steps) and steps[-1] == res.env_steps
    for _, ret, obj in curve:
        assert 0.0 <= obj <= J_STAR + 1e-9
        assert ret == pytest.approx(obj, abs=1e-6)  # x2(0) = 0: return = objective
    episodes = (res.out_dir / "episodes.csv").read_text().splitlines()
    assert episodes[0] == "env_steps,return,objective"
    n_envs = res.hyperparams.get("n_envs", 1)
    assert len(episodes) - 1 == n_envs * (res.env_steps // n_envs // 20)


def test_td3_trains_and_acts_inside_bounds(tmp_path):
    res = train(
        ENV_ID,
        "td3",
        0,
        timesteps=400,
        out_dir=tmp_path,
        tensorboard=False,
        hyperparams={"learning_starts": 100},
    )
    cfg = json.loads(res.config_path.read_text())
    assert cfg["hyperparams"]["learning_starts"] == 100
    assert cfg["hyperparams_source"]["overrides"] == {"learning_starts": 100}
    assert cfg["algorithm_kwargs"]["action_noise"].startswith("NormalActionNoise")
    policy = RLPolicy(tmp_path)
    assert policy.name == "td3(seed=0)"
    acts, _ = policy.predict(_grid())
    assert np.all((acts >= 0.0) & (acts <= 5.0))
    ep = run_episode(gym.make(ENV_ID), policy, 1000)
    assert 0.0 <= ep.objective <= J_STAR + 1e-9
    assert ep.episode_return == pytest.approx(ep.objective, abs=1e-12)


def test_model_path_loads_like_the_directory(ppo_run):
    obs = _grid()
    a_dir, _ = RLPolicy(ppo_run.out_dir).predict(obs)
    a_zip, _ = RLPolicy(ppo_run.model_path).predict(obs)
    assert np.array_equal(a_dir, a_zip)


@pytest.mark.parametrize("fixture", ["ppo_run", "sac_run"])
def test_actions_are_in_env_units_inside_bounds(fixture, request):
    res = request.getfixturevalue(fixture)
    policy = RLPolicy(res.out_dir)
    acts, state = policy.predict(_grid())
    assert state is None
    assert acts.shape == (len(_grid()), 1) and acts.dtype == np.float64
    assert np.all(acts >= 0.0) and np.all(acts <= 5.0)
    # the model acts in [-1, 1]; the policy undoes the rescaling: u = 2.5 (a + 1)
    raw, _ = policy.model.predict(policy.normalize(_grid()), deterministic=True)
    assert np.all(np.abs(raw) <= 1.0)
    np.testing.assert_allclose(acts, 2.5 * (raw.astype(np.float64) + 1.0), rtol=0, atol=1e-12)
    a1, _ = policy.predict(_grid()[0])
    assert a1.shape == (1,) and 0.0 <= a1[0] <= 5.0
    # stochastic actions stay inside the bounds too, and are reproducible from reset(seed)
    policy.reset(7)
    s1 = np.array([policy.predict(o, deterministic=False)[0] for o in _grid()])
    policy.reset(7)
    s2 = np.array([policy.predict(o, deterministic=False)[0] for o in _grid()])
    assert np.array_equal(s1, s2) and np.all((s1 >= 0.0) & (s1 <= 5.0))


def test_policy_matches_the_training_env_stack(ppo_run):
    """RLPolicy on the raw env == the model inside the training stack (VecNormalize frozen,
    RescaleAction): the same actions, and the same episode."""
    policy = RLPolicy(ppo_run.out_dir)
    assert ppo_run.vecnormalize_path is not None and ppo_run.vecnormalize_path.is_file()
    venv = make_training_env(ENV_ID, 1, normalize=False)
    venv = VecNormalize.load(str(ppo_run.vecnormalize_path), venv)
    venv.training = False
    rescale = venv.venv.envs[0].env  # Monitor -> RescaleAction
    assert isinstance(rescale, gym.wrappers.RescaleAction)
    model = policy.model
    obs = _grid()
    a_model, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    expected = np.array([rescale.action(a.astype(np.float64)) for a in a_model])
    actual, _ = policy.predict(obs)
    assert np.array_equal(actual, expected)
    assert not np.array_equal(venv.normalize_obs(obs), obs)  # statistics were applied

    venv.seed(1000)
    o = venv.reset()
    total = 0.0
    while True:
        a, _ = model.predict(o, deterministic=True)
        o, _, done, info = venv.step(a)
        total += float(venv.get_original_reward()[0])
        if done[0]:
            break
    ep = run_episode(gym.make(ENV_ID), policy, 1000)
    assert ep.objective == pytest.approx(info[0]["objective"], abs=1e-12)
    assert ep.episode_return == pytest.approx(total, abs=1e-6)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_same_seed_gives_identical_actions(algo, tmp_path, request):
    first = request.getfixturevalue(f"{algo}_run")
    steps = PPO_STEPS if algo == "ppo" else SAC_STEPS
    again = train(ENV_ID, algo, 0, timesteps=steps, out_dir=tmp_path / "again", tensorboard=False)
    obs = _grid()
    a1, _ = RLPolicy(first.out_dir).predict(obs)
    a2, _ = RLPolicy(again.out_dir).predict(obs)
    assert np.array_equal(a1, a2)  # bit-identical on the CPU with one torch thread
    assert first.learning_curve == again.learning_curve
    if algo == "ppo":
        other = train(ENV_ID, algo, 1, timesteps=steps, out_dir=tmp_path / "s1", tensorboard=False)
        a3, _ = RLPolicy(other.out_dir).predict(obs)
        assert not np.array_equal(a1, a3)
        assert RLPolicy(other.out_dir).name == "ppo(seed=1)"


def test_config_records_the_run(ppo_run):
    import stable_baselines3
    import torch

    import ocp_envs

    cfg = json.loads(ppo_run.config_path.read_text())
    assert cfg["algo"] == "ppo" and cfg["env_id"] == ENV_ID and cfg["seed"] == 0
    assert cfg["timesteps"] == PPO_STEPS and cfg["env_steps"] == ppo_run.env_steps
    assert cfg["timesteps_from"] == "argument" and cfg["env_kwargs"] == {}
    assert cfg["hyperparams"] == load_hyperparams("ppo", ENV_ID)
    assert cfg["hyperparams_source"]["entry"] == ENV_ID
    assert cfg["hyperparams_source"]["file"] == "baselines/rl/hyperparams/ppo.yml"
    version_line = (REPO / "baselines/rl/hyperparams/ppo.yml").read_text().splitlines()[1]
    assert version_line == f"# version: {cfg['hyperparams_source']['version']}"
    hp = load_hyperparams("ppo", ENV_ID)  # the entry is tuned (baselines/rl/tuning.py): read it
    assert cfg["algorithm_kwargs"]["gamma"] == hp["gamma"]
    arch = train_module._literal(hp["policy_kwargs"], "policy_kwargs")["net_arch"]
    assert cfg["algorithm_kwargs"]["policy_kwargs"]["net_arch"] == arch
    assert cfg["normalize"] == {"norm_obs": True, "norm_reward": False}
    assert cfg["action_space"]["low"] == [0.0] and cfg["action_space"]["high"] == [5.0]
    assert cfg["files"] == {
        "model": "model.zip",
        "vecnormalize": "vecnormalize.pkl",
        "episodes": "episodes.csv",
        "tensorboard": "tb",
    }
    v = cfg["versions"]  # ocp_envs.provenance.versions(): distribution names
    assert v["stable-baselines3"] == stable_baselines3.__version__
    assert v["torch"] == torch.__version__
    assert v["gymnasium"] == gym.__version__
    assert v["ocp-envs"] == ocp_envs.__version__
    assert cfg["started"] <= cfg["finished"]
    assert cfg["learning_curve"] == [list(c) for c in ppo_run.learning_curve]
    assert "NaN" not in ppo_run.config_path.read_text()  # strict JSON
    # git revision: HEAD of this checkout (+ "-dirty" when it has changes), or "unknown"
    assert cfg["git_revision"] == ppo_run.git_revision
    try:
        head = subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True, text=True
        ).stdout.strip()
    except OSError:
        head = ""
    if head:
        assert cfg["git_revision"] in (head, f"{head}-dirty")
    else:
        assert cfg["git_revision"] == "unknown"


def test_tensorboard_logs_are_written(ppo_run, sac_run):
    if not train_module.find_spec("tensorboard"):
        pytest.skip("tensorboard not installed")
    events = list((ppo_run.out_dir / "tb").rglob("events.out.tfevents.*"))
    assert events and events[0].stat().st_size > 0
    assert not (sac_run.out_dir / "tb").exists()  # tensorboard=False
    assert sac_run.vecnormalize_path is None
    assert not (sac_run.out_dir / "vecnormalize.pkl").exists()


def test_quick_budget_uses_quick_n_timesteps(tmp_path, monkeypatch):
    seen = {}

    class Recorder(PPO):
        def learn(self, total_timesteps, **kw):
            seen["steps"] = total_timesteps
            return self

    monkeypatch.setitem(train_module.ALGO_CLASSES, "ppo", Recorder)
    train(ENV_ID, "ppo", 0, out_dir=tmp_path, budget="quick", tensorboard=False)
    assert seen["steps"] == int(load_hyperparams("ppo", ENV_ID)["quick_n_timesteps"])
    train(ENV_ID, "ppo", 0, out_dir=tmp_path, tensorboard=False)
    assert seen["steps"] == int(load_hyperparams("ppo", ENV_ID)["n_timesteps"])


def test_training_without_tensorboard_package_warns_and_goes_on(tmp_path, monkeypatch):
    class NoLearning(PPO):
        def learn(self, total_timesteps, **kw):
            return self

    monkeypatch.setitem(train_module.ALGO_CLASSES, "ppo", NoLearning)
    monkeypatch.setattr(train_module, "find_spec", lambda name: None)
    with pytest.warns(UserWarning, match="tensorboard is not installed"):
        res = train(ENV_ID, "ppo", 0, timesteps=64, out_dir=tmp_path)
    assert not (tmp_path / "tb").exists()
    assert json.loads(res.config_path.read_text())["files"]["tensorboard"] is None


# ---- unfinished runs --------------------------------------------------------------------------
def test_directory_without_config_is_rejected(ppo_run, tmp_path):
    shutil.copy(ppo_run.model_path, tmp_path / "model.zip")
    with pytest.raises(FileNotFoundError, match=r"has no config\.json: not a finished training"):
        RLPolicy(tmp_path)
    with pytest.raises(FileNotFoundError, match=r"has no config\.json"):
        RLPolicy(tmp_path / "model.zip")
    with pytest.raises(FileNotFoundError, match=r"no training run at"):
        RLPolicy(tmp_path / "missing")


def test_interrupted_run_leaves_no_config(ppo_run, tmp_path, monkeypatch):
    """A rerun killed during training must not leave the previous run's config.json (or its
    VecNormalize statistics) next to a half-new model."""
    out = tmp_path / "run"
    shutil.copytree(ppo_run.out_dir, out)
    assert RLPolicy(out).name == "ppo(seed=0)"

    class Killed(PPO):
        def learn(self, *args, **kwargs):
            raise KeyboardInterrupt

    monkeypatch.setitem(train_module.ALGO_CLASSES, "ppo", Killed)
    with pytest.raises(KeyboardInterrupt):
        train(ENV_ID, "ppo", 3, timesteps=512, out_dir=out, tensorboard=False)
    assert not (out / "config.json").exists()
    assert not (out / "vecnormalize.pkl").exists()
    assert not list(out.glob(".config.json.*"))
    with pytest.raises(FileNotFoundError, match=r"config\.json"):
        RLPolicy(out)


def test_every_entry_has_a_quick_budget_its_own_or_the_quick_files_default():
    """An entry that quick.yml does not list (one the tuner wrote) takes quick.yml's default,
    so that the quick leaderboard trains every env; listed ones keep their own."""
    import yaml

    from baselines.rl.algorithms import ALGOS
    from baselines.rl.training import HYPERPARAMS_DIR

    quick = yaml.safe_load((HYPERPARAMS_DIR / "quick.yml").read_text())
    checked = 0
    for algo in ALGOS:
        entries = yaml.safe_load((HYPERPARAMS_DIR / f"{algo}.yml").read_text())
        for name in entries:
            if name == "default":
                continue
            own = quick[algo].get(name)
            want = quick[algo]["default"] if own is None else own
            assert load_hyperparams(algo, name)["quick_n_timesteps"] == want, (algo, name)
            checked += own is None
    assert checked >= 1  # the tuned rig and truck entries are not in quick.yml
