"""The training backends of ``baselines.rl.train``: stable-baselines3 (torch) and sbx (JAX).

The sbx tests need the optional ``jax`` extra (``pip install 'ocp-envs[jax]'``) and are skipped
without it; the argument checks run everywhere."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

from baselines.rl import train

ID = "ocp_envs/BatchReactor-v0"


def test_an_unknown_backend_is_refused_before_anything_is_written(tmp_path):
    with pytest.raises(ValueError, match=r"backend = 'jax'; allowed: sb3, sbx"):
        train(ID, "sac", 0, timesteps=10, out_dir=tmp_path / "run", backend="jax")
    assert not (tmp_path / "run").exists()


def test_sbx_trains_from_the_same_yaml_and_its_run_loads_as_a_policy(tmp_path):
    """An sbx SAC run writes the same files as SB3's, records its backend, and ``RLPolicy``
    plays it: its episode (the leaderboard's runner) is the one of the sbx model's own
    deterministic actions through the training wrapper, step by step."""
    pytest.importorskip("sbx")
    from gymnasium.wrappers import RescaleAction

    from baselines.rl import RLPolicy
    from leaderboards.evaluate import run_episode

    res = train(ID, "sac", 0, timesteps=600, out_dir=tmp_path, tensorboard=False, backend="sbx")
    config = json.loads((tmp_path / "config.json").read_text())
    assert config["backend"] == "sbx" and res.env_steps == 600
    assert (tmp_path / "model.zip").is_file() and (tmp_path / "episodes.csv").is_file()
    policy = RLPolicy(tmp_path)
    assert policy.backend == "sbx" and type(policy.model).__module__.startswith("sbx")
    episode = run_episode(gym.make(ID), policy, 1000)

    env = RescaleAction(gym.make(ID), -1.0, 1.0)  # the training wrapper, by hand
    obs, _ = env.reset(seed=1000)
    while True:
        action, _ = policy.model.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(np.asarray(action, dtype=np.float64))
        if terminated or truncated:
            break
    assert info["objective"] == pytest.approx(episode.objective, rel=1e-6)


def test_sbx_refuses_torch_classes_in_policy_kwargs(tmp_path):
    pytest.importorskip("sbx")
    with pytest.raises(ValueError, match="names torch classes, which sbx"):
        train(
            ID,
            "sac",
            0,
            timesteps=10,
            out_dir=tmp_path,
            backend="sbx",
            hyperparams={"policy_kwargs": "dict(net_arch=[8], activation_fn=nn.Tanh)"},
        )


def test_a_sweep_trains_its_learned_entry_with_the_chosen_backend(tmp_path, monkeypatch):
    """``ocp-envs leaderboard --rl-backend sac=sbx``: the learned job trains with sbx (its
    saved run and the job's config say so), the sweep's arguments record it, and the report's
    budget line names it."""
    pytest.importorskip("sbx")
    from leaderboards.cli import budget_note
    from leaderboards.sweep import run_sweep

    monkeypatch.setenv("OCP_ENVS_CACHE", str(tmp_path / "cache"))
    store = run_sweep(
        [ID], ["sac"], db=tmp_path / "s.sqlite", workers=1, seeds=(1000,),
        work_dir=tmp_path / "runs", log=lambda s: None, rl_backends={"sac": "sbx"},
    )  # fmt: skip
    jobs = [j for j in store.jobs() if j["entry"] == "sac"]  # beside them: the random floor
    assert len(jobs) == 3  # the batch reactor's training seeds at the quick budget
    assert {json.loads(j["config"])["backend"] for j in jobs} == {"sbx"}
    run = json.loads((tmp_path / "runs" / "models" / ID.replace("/", "__") / "sac-0" /
                      "config.json").read_text())  # fmt: skip
    assert run["backend"] == "sbx"
    assert store.sweep_args()["rl_backends"] == {"sac": "sbx"}
    assert "SAC trained with sbx" in budget_note("quick", [ID], {"sac": "sbx"})
