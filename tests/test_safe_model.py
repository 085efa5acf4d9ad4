"""The safe model format (baselines/rl/safe_model.py): a model as JSON + weights, loaded without
unpickling anything; tampered, hostile and mismatched models refused."""

from __future__ import annotations

import hashlib
import json
import pathlib
import pickle
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.wrappers import RescaleAction

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from baselines.rl import RLPolicy, train
from baselines.rl.safe_model import (
    JSON_NAME,
    SafeModelError,
    SafePolicy,
    check_spaces,
    export_safe,
    load_safe,
    policy_spaces,
)

ENV_ID = "ocp_envs/BatchReactor-v0"
ALGOS = {"ppo": PPO, "sac": SAC, "td3": TD3}
# a different network per algorithm, so that every kind of net_arch and a few activations are
# exercised
POLICY_KWARGS = {
    "ppo": {"net_arch": {"pi": [32, 16], "vf": [8]}, "activation_fn": torch.nn.Tanh},
    "sac": {"net_arch": [32, 32], "activation_fn": torch.nn.ELU, "log_std_init": -1.5},
    "td3": {"net_arch": {"pi": [16], "qf": [24, 8]}, "activation_fn": torch.nn.LeakyReLU},
}


def _model(algo: str, env_id: str = ENV_ID):
    env = gym.make(env_id)
    return ALGOS[algo]("MlpPolicy", env, seed=0, device="cpu", policy_kwargs=POLICY_KWARGS[algo])


def _observations(space: gym.spaces.Box, n: int = 20, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(space.low, space.high, size=(n, *space.shape)).astype(space.dtype)


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> Path:
    """One exported PPO model on the batch reactor, copied by the tests that edit it."""
    out = tmp_path_factory.mktemp("ppo_safe")
    export_safe(_model("ppo"), out)
    return out


@pytest.fixture
def copy(exported, tmp_path) -> Path:
    return Path(shutil.copytree(exported, tmp_path / "model"))


def _edit(directory: Path, change) -> None:
    path = directory / JSON_NAME
    d = json.loads(path.read_text(encoding="utf-8"))
    change(d)
    path.write_text(json.dumps(d), encoding="utf-8")


def _set_weights(directory: Path, data: bytes) -> None:
    """Replace the weights file and make the description's hash and size agree with it."""
    (directory / "policy.pt").write_bytes(data)

    def change(d):
        d["weights"]["sha256"] = hashlib.sha256(data).hexdigest()
        d["weights"]["bytes"] = len(data)

    _edit(directory, change)


# ---- round trips -------------------------------------------------------------------------------
@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_round_trip_gives_the_models_actions(algo, tmp_path):
    model = _model(algo)
    json_path = export_safe(model, tmp_path)
    assert json_path == tmp_path / JSON_NAME
    d = json.loads(json_path.read_text(encoding="utf-8"))  # plain, strict JSON
    assert d["algo"] == algo and d["env_id"] == ENV_ID
    assert (
        d["weights"]["sha256"]
        == hashlib.sha256((tmp_path / d["weights"]["file"]).read_bytes()).hexdigest()
    )
    assert d["policy_kwargs"]["activation_fn"] == POLICY_KWARGS[algo]["activation_fn"].__name__
    assert d["observation_normalization"] is None and d["action_rescale"] is None

    torch.manual_seed(123)  # the rebuilt networks start from other weights than the model's
    policy = load_safe(tmp_path, env=gym.make(ENV_ID))
    assert isinstance(policy, SafePolicy) and type(policy.policy) is type(model.policy)
    obs = _observations(model.observation_space)
    want, _ = model.predict(obs, deterministic=True)
    got, state = policy.predict(obs, state=None, episode_start=None, deterministic=True)
    assert state is None and got.shape == want.shape == (20, 1)
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-7)
    for o in obs[:3]:  # one observation at a time, as the leaderboard's single episodes do
        np.testing.assert_allclose(
            policy.predict(o)[0], model.predict(o, deterministic=True)[0], rtol=1e-6, atol=1e-7
        )


def test_a_model_trained_under_vecnormalize_exports_its_statistics(tmp_path):
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID)]), norm_reward=False)
    model = PPO("MlpPolicy", venv, seed=0, device="cpu", n_steps=32, batch_size=32, n_epochs=1)
    model.learn(64)  # moves the statistics away from mean 0, variance 1
    with pytest.warns(UserWarning, match="vecnormalize="):
        export_safe(model, tmp_path / "raw")
    assert load_safe(tmp_path / "raw").description["observation_normalization"] is None
    export_safe(model, tmp_path / "norm", vecnormalize=venv)
    policy = load_safe(tmp_path / "norm")
    norm = policy.description["observation_normalization"]
    np.testing.assert_array_equal(norm["mean"], venv.obs_rms.mean)
    assert norm["clip_obs"] == venv.clip_obs and norm["epsilon"] == venv.epsilon
    obs = _observations(model.observation_space)
    want, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    np.testing.assert_allclose(policy.predict(obs)[0], want, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_a_training_run_exports_with_its_statistics_and_rescaling(algo, tmp_path):
    # normalised observations and a network acting in [-1, 1]: the safe policy must apply both
    hp = {"normalize": True, "policy_kwargs": "dict(net_arch=[16, 16])"}
    hp |= {"n_steps": 16, "batch_size": 32, "n_epochs": 1} if algo == "ppo" else {}
    hp |= {"learning_starts": 16, "batch_size": 16} if algo == "sac" else {}
    run = tmp_path / "run"
    train(ENV_ID, algo, 0, timesteps=64, out_dir=run, tensorboard=False, hyperparams=hp)
    json_path = export_safe(run, tmp_path / "safe")
    d = json.loads(json_path.read_text(encoding="utf-8"))
    assert d["name"] == f"{algo}(seed=0)" and d["source"]["seed"] == 0
    assert d["action_rescale"] == {"low": -1.0, "high": 1.0}
    assert d["policy_action_space"]["low"] == [-1.0] and d["action_space"]["high"] == [5.0]
    norm = d["observation_normalization"]
    assert norm["kind"] == "vecnormalize" and len(norm["mean"]) == 3 and norm["var"] != [1.0] * 3

    env = gym.make(ENV_ID)
    safe = load_safe(json_path, env=env)
    trusted = RLPolicy(run)
    obs = _observations(env.observation_space)
    np.testing.assert_allclose(safe.predict(obs)[0], trusted.predict(obs)[0], rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(
        safe.predict(obs[0])[0], trusted.predict(obs[0])[0], rtol=1e-6, atol=1e-7
    )
    assert safe.normalize(obs).dtype == np.float32
    np.testing.assert_array_equal(safe.normalize(obs), trusted.normalize(obs))
    # the same seed gives the same sampled actions as the trusted policy
    safe.reset(7)
    trusted.reset(7)
    np.testing.assert_allclose(
        safe.predict(obs, deterministic=False)[0],
        trusted.predict(obs, deterministic=False)[0],
        rtol=1e-6,
        atol=1e-7,
    )
    # the trusted run's env-facing spaces fit its env (its network's [-1, 1] box would not)
    check_spaces(*policy_spaces(trusted), env)
    with pytest.raises(ValueError, match="action space"):
        check_spaces(trusted.model.observation_space, trusted.model.action_space, env)


# ---- tampering ---------------------------------------------------------------------------------
def test_an_edited_weights_file_is_refused(copy):
    path = copy / "policy.pt"
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))
    with pytest.raises(SafeModelError, match=r"SHA-256 .* is not the description's"):
        load_safe(copy)


def test_a_changed_hash_is_refused(copy):
    _edit(copy, lambda d: d["weights"].update(sha256="0" * 64))
    with pytest.raises(SafeModelError, match="SHA-256"):
        load_safe(copy)


def test_a_truncated_weights_file_is_refused(copy):
    path = copy / "policy.pt"
    path.write_bytes(path.read_bytes()[:-1])
    with pytest.raises(SafeModelError, match="bytes"):
        load_safe(copy)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda d: d["policy_kwargs"].update(activation_fn="os.system"),
            "not an allowed activation",
        ),
        (lambda d: d["policy_kwargs"].update(activation_fn="torch.nn.Tanh"), "allowed activation"),
        (lambda d: d.update(algo="a2c"), "algo = 'a2c' is not allowed"),
        (lambda d: d.update(algo="sac"), "policy_class"),
        (lambda d: d.update(policy_class="builtins.eval"), "policy_class"),
        (lambda d: d["weights"].update(format="pickle"), "weights.format"),
        (lambda d: d["weights"].update(file="../policy.pt"), "plain file name"),
        (lambda d: d["weights"].update(file="/etc/passwd"), "plain file name"),
        (lambda d: d["policy_kwargs"].update(net_arch={"pi": [64, "64"]}), "width"),
        (lambda d: d["policy_kwargs"].update(net_arch=[100000]), "width"),
        (lambda d: d["policy_kwargs"].update(net_arch=[16000] * 30), "parameters"),
        (lambda d: d["policy_kwargs"].update(log_std_init="0"), "finite number"),
        (lambda d: d["policy_kwargs"].update(ortho_init=1), "true or false"),
        (lambda d: d["policy_kwargs"].update(features_extractor_class="x"), "unknown field"),
        (lambda d: d["policy_kwargs"].pop("use_sde"), "missing use_sde"),
        (lambda d: d.update(extra=1), "unknown field"),
        (lambda d: d["observation_space"].update(low=[0, 0]), "list of 3 numbers"),
        (lambda d: d["observation_space"].update(low=[0, True, 0]), "not a finite number"),
        (lambda d: d["observation_space"].update(dtype="object"), "dtype"),
        (lambda d: d["observation_space"].update(type="Discrete"), "only 'Box'"),
        (lambda d: d["action_space"].update(high=[10.0]), "policy_action_space must be"),
        (lambda d: d.update(format_version=2), "not supported"),
        (
            lambda d: d.update(
                observation_normalization={
                    "kind": "vecnormalize",
                    "mean": [0.0] * 3,
                    "var": [-1.0] * 3,
                    "epsilon": 1e-8,
                    "clip_obs": 10.0,
                }
            ),
            "negative",
        ),
    ],
)
def test_a_description_outside_the_allow_lists_is_refused(copy, change, message):
    _edit(copy, change)
    with pytest.raises(SafeModelError, match=message):
        load_safe(copy)


def test_non_json_constants_and_duplicate_keys_are_refused(copy):
    path = copy / JSON_NAME
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace('"log_std_init": 0.0', '"log_std_init": NaN'), encoding="utf-8")
    with pytest.raises(SafeModelError, match="NaN is not JSON"):
        load_safe(copy)
    path.write_text(text.replace('"algo": "ppo"', '"algo": "ppo", "algo": "ppo"'), encoding="utf-8")
    with pytest.raises(SafeModelError, match="duplicate JSON key 'algo'"):
        load_safe(copy)


def test_weights_of_another_network_are_refused(copy, tmp_path):
    export_safe(PPO("MlpPolicy", gym.make(ENV_ID), device="cpu"), tmp_path / "o")
    _set_weights(copy, (tmp_path / "o" / "policy.pt").read_bytes())
    with pytest.raises(SafeModelError, match="do not fit the described ppo policy"):
        load_safe(copy)


# ---- hostile pickles ---------------------------------------------------------------------------
class _Payload:
    """Unpickling it creates the file ``marker``: the stand-in for running a command."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (pathlib.Path.touch, (pathlib.Path(self.marker),))


@pytest.mark.parametrize("container", ["pickle protocol 2", "pickle protocol 5", "torch.save"])
def test_a_malicious_pickle_as_weights_is_refused_before_it_runs(copy, tmp_path, container):
    control = tmp_path / "control"
    marker = tmp_path / "marker"
    if container == "torch.save":
        torch.save({"w": _Payload(control)}, tmp_path / "control.pt")
        # the payload works: torch's full (legacy, pickle) loader runs it
        torch.load(tmp_path / "control.pt", weights_only=False)
        torch.save({"w": _Payload(marker)}, tmp_path / "evil.pt")
        data = (tmp_path / "evil.pt").read_bytes()
    else:
        protocol = int(container.split()[-1])
        pickle.loads(pickle.dumps({"w": _Payload(control)}, protocol=protocol))
        data = pickle.dumps({"w": _Payload(marker)}, protocol=protocol)
    assert control.exists()  # an ordinary unpickler runs the payload
    _set_weights(copy, data)  # the hash agrees: only the weights-only loader stands in the way
    with pytest.raises(SafeModelError, match="refused by the weights-only loader") as info:
        load_safe(copy)
    assert "nothing in it was run" in str(info.value)
    assert not marker.exists()


# ---- spaces ------------------------------------------------------------------------------------
def test_a_pendulum_model_is_refused_on_the_batch_reactor(tmp_path):
    pendulum = gym.make("Pendulum-v1")
    export_safe(PPO("MlpPolicy", pendulum, seed=0, device="cpu"), tmp_path)
    assert load_safe(tmp_path, env=pendulum).env_id == "Pendulum-v1"
    reactor = gym.make(ENV_ID)
    # same shapes, (3,) and (1,); other bounds and dtype
    assert reactor.observation_space.shape == pendulum.observation_space.shape
    assert reactor.action_space.shape == pendulum.action_space.shape
    with pytest.raises(ValueError, match=r"does not fit the env ocp_envs/BatchReactor-v0") as info:
        load_safe(tmp_path, env=reactor)
    text = str(info.value)
    assert "observation space: the model's Box" in text and "action space: the model's Box" in text
    assert "vs the env's Box(0.0, 1.0, (3,), float64)" in text and "low[0] -1 vs 0" in text


def test_same_shapes_and_dtype_but_other_bounds_are_refused(exported):
    reactor = gym.make(ENV_ID)
    rescaled = RescaleAction(reactor, -1.0, 1.0)  # float64 [-1, 1] against the model's [0, 5]
    assert rescaled.action_space.dtype == reactor.action_space.dtype
    with pytest.raises(ValueError, match=r"action space: .*low\[0\] 0 vs -1; high\[0\] 5 vs 1"):
        load_safe(exported, env=rescaled)
    other_obs = gym.spaces.Box(0.0, 2.0, (3,), np.float64)
    with pytest.raises(ValueError, match=r"observation space: .*high\[0\] 2 vs 1"):
        check_spaces(other_obs, reactor.action_space, reactor)
    with pytest.raises(ValueError, match=r"shape \(4,\) vs \(3,\)"):
        check_spaces(gym.spaces.Box(0.0, 1.0, (4,)), reactor.action_space, reactor)


def test_check_spaces_passes_on_matching_spaces(exported):
    reactor = gym.make(ENV_ID)
    model = _model("td3")
    check_spaces(model.observation_space, model.action_space, reactor)
    policy = load_safe(exported, env=reactor)
    check_spaces(*policy_spaces(policy), reactor)
    check_spaces(*policy_spaces(model), reactor)
