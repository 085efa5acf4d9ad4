"""The native vector env (ocp_envs/core/vector.py): N copies in one mapped CasADi call reproduce
N single envs step by step, resets included, with every source of randomness switched on."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from ocp_envs.core.vector import OCPVectorEnv
from ocp_envs.registry import ENVS

N = 8
SEED = 40
RANDOM = {"measurement_noise": 1.0, "parameter_perturbation": 0.1}
CONFIGS = {
    "ocp_envs/BatchReactor-v0": [
        {},  # nothing random: autoresets copy the start
        {"measurement_noise": 0.01, "parameter_perturbation": 0.2, "initial_state_std": 0.05},
    ],
    "ocp_envs/HydraulicRigSine-v0": [{"duration": 0.05, **RANDOM}],
    "ocp_envs/HydraulicRigSine10ms-v0": [{"duration": 0.2, **RANDOM}],
    "ocp_envs/HydraulicRigSeismic-v0": [{"duration": 2.0, **RANDOM}],  # a record per episode
    "ocp_envs/TruckRideComfort-v0": [{"duration": 0.3, "substeps": 1, **RANDOM}],  # a road
    "ocp_envs/TruckRideComfort10ms-v0": [{"duration": 0.3, "substeps": 1, **RANDOM}],
    # the robot on MuJoCo (one rollout call for the copies)
    "ocp_envs/ManutecR3MinEnergy-v0": [{}, {"random_payload": True}],
    "ocp_envs/ManutecR3MinTime-v0": [{"random_payload": True}],  # free final time
    "ocp_envs/ManutecR3Obstacle-v0": [{}],
    "ocp_envs/ManutecR3Reach-v0": [{"random_payload": True}],  # start and target per episode
}
VECTOR = [e.id for e in ENVS if e.vector]
CASES = [(env_id, kw) for env_id in VECTOR for kw in CONFIGS[env_id]]


def test_every_registered_env_has_a_native_vector_env_and_is_covered():
    assert set(CONFIGS) == set(VECTOR) == {info.id for info in ENVS}


@pytest.mark.parametrize(("env_id", "kwargs"), CASES)
def test_n_copies_reproduce_n_single_envs_step_by_step_across_resets(env_id, kwargs):
    """Copy i of a vector env reset with seed s is the single env reset with s + i: the same
    observations, rewards, terminations and objective at every step (to 1e-12), and after an
    episode's end the next step resets it (Gymnasium's next-step autoreset: reward 0, the
    action ignored) as ``reset()`` does the single env. A free final time ends each copy at
    its own step (or truncates it at the limit), as the single env."""
    vec = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", **kwargs)
    assert isinstance(vec, OCPVectorEnv)
    singles = [gym.make(env_id, **kwargs) for _ in range(N)]
    obs, info = vec.reset(seed=SEED)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=SEED + i)
        np.testing.assert_allclose(obs[i], o, rtol=1e-12, atol=1e-12)
        assert info["objective"][i] == pytest.approx(inf["objective"], rel=1e-12, abs=1e-12)
    rng = np.random.default_rng(0)
    space = vec.single_action_space
    steps = singles[0].unwrapped.problem.task.n_steps // vec.unwrapped._hold
    ended, resets = np.zeros(N, dtype=bool), 0
    for _ in range(2 * steps + 2):  # two episodes and the start of a third
        actions = rng.uniform(space.low, space.high, (N, *space.shape))
        obs, rew, term, trunc, info = vec.step(actions)
        assert obs in vec.observation_space
        for i, env in enumerate(singles):
            if ended[i]:
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, inf = env.step(actions[i])
            np.testing.assert_allclose(obs[i], o, rtol=1e-12, atol=1e-12)
            assert rew[i] == pytest.approx(r, rel=1e-12, abs=1e-12)
            assert (term[i], trunc[i]) == (te, tr)
            assert info["objective"][i] == pytest.approx(inf["objective"], rel=1e-12, abs=1e-12)
        ended = term | trunc
    free_time = singles[0].unwrapped.problem.task.end_when_feasible
    assert resets >= 2 * N if free_time else resets == 2 * N


def test_same_step_autoreset_returns_the_reset_observation_and_keeps_the_final_one():
    kwargs = {"duration": 0.05}
    vec = OCPVectorEnv("ocp_envs/HydraulicRigSine-v0", 2, autoreset_mode="SameStep", **kwargs)
    single = gym.make("ocp_envs/HydraulicRigSine-v0", **kwargs)
    vec.reset(seed=1)
    single.reset(seed=1)
    a = np.full((2, 1), 2.0)
    for _ in range(50):
        obs, _, term, _, info = vec.step(a)
        o, _, te, _, inf = single.step(a[0])
    assert te and term.all()
    np.testing.assert_array_equal(info["final_obs"][0], o)
    assert info["final_info"][0]["objective"] == inf["objective"]
    np.testing.assert_array_equal(obs[0], single.reset()[0])


def test_bad_actions_and_arguments_name_the_value_and_the_allowed_range():
    vec = OCPVectorEnv("ocp_envs/BatchReactor-v0", 3)
    with pytest.raises(RuntimeError, match="before reset"):
        vec.step(np.zeros((3, 1)))
    vec.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions of shape \(2, 1\); expected \(3, 1\)"):
        vec.step(np.zeros((2, 1)))
    bad = np.zeros((3, 1))
    bad[1] = np.nan
    allowed = r"copy 1 is not finite; allowed range \[\[0.0\], \[5.0\]\]"
    with pytest.raises(ValueError, match=allowed):
        vec.step(bad)
    with pytest.raises(ValueError, match="num_envs = 0 is outside"):
        OCPVectorEnv("ocp_envs/BatchReactor-v0", 0)
    with pytest.raises(ValueError, match="autoreset_mode = 'Later'; allowed: NextStep, SameStep"):
        OCPVectorEnv("ocp_envs/BatchReactor-v0", 2, autoreset_mode="Later")
    with pytest.raises(ValueError, match="seed has 2 entries; expected one per copy"):
        vec.reset(seed=[1, 2])


def test_the_sb3_adapter_gives_the_dummy_vec_env_stacks_episodes():
    """``NativeVecEnv`` (SB3's VecEnv over the native vector env) and the ``DummyVecEnv`` stack
    of training (RescaleAction, Monitor) return the same observations, rewards, dones, final
    observations, Monitor returns and objectives for the same actions in [-1, 1]."""
    pytest.importorskip("stable_baselines3")
    from baselines.rl.training import make_training_env

    kw = {"measurement_noise": 0.01, "parameter_perturbation": 0.2}
    ref = make_training_env("ocp_envs/BatchReactor-v0", 4, kw)
    nat = make_training_env("ocp_envs/BatchReactor-v0", 4, kw, native=True)
    for venv in (ref, nat):
        venv.seed(7)
    np.testing.assert_array_equal(ref.reset(), nat.reset())
    rng = np.random.default_rng(1)
    episodes = 0
    for _ in range(45):
        a = rng.uniform(-1, 1, (4, 1))
        for venv in (ref, nat):
            venv.step_async(a)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = ref.step_wait(), nat.step_wait()
        np.testing.assert_allclose(o1, o2, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(r1, r2, rtol=1e-6)
        np.testing.assert_array_equal(d1, d2)
        for a_info, b_info, done in zip(i1, i2, d1, strict=True):
            assert a_info["objective"] == pytest.approx(b_info["objective"], rel=1e-12)
            if done:
                episodes += 1
                np.testing.assert_allclose(
                    a_info["terminal_observation"], b_info["terminal_observation"], rtol=1e-12
                )
                assert a_info["episode"]["r"] == b_info["episode"]["r"]
                assert a_info["episode"]["l"] == b_info["episode"]["l"] == 20
    assert episodes == 8


@pytest.mark.parametrize(
    ("env_id", "kwargs"),
    [
        ("ocp_envs/BatchReactor-v0", {"parameter_perturbation": 0.2}),
        ("ocp_envs/HydraulicRigSine10ms-v0", {"duration": 0.2}),  # a held action
        ("ocp_envs/ManutecR3MinTime-v0", {"random_payload": True}),  # episodes of own lengths
    ],
)
def test_the_leaderboard_runs_a_learned_entrys_seeds_as_one_batch_as_it_runs_them_singly(
    env_id, kwargs, tmp_path
):
    """``run_batch`` (one vector env, one batched ``predict`` per step) scores every seed as
    ``run_episode`` does on the single env: objective, return, violations, steps, and the first
    seed's trajectory, to the network's batch-versus-single float32 rounding."""
    from baselines.rl import RLPolicy, train
    from leaderboards.evaluate import run_batch, run_episode

    train(
        env_id,
        "ppo",
        0,
        timesteps=64,
        out_dir=tmp_path,
        env_kwargs=kwargs,
        tensorboard=False,
        hyperparams={"n_steps": 32, "batch_size": 32},
    )
    policy = RLPolicy(tmp_path)
    seeds = (1000, 1001, 1002, 1003)
    batch = run_batch(env_id, policy, seeds, kwargs, record=True)
    env = gym.make(env_id, **kwargs)
    for i, (seed, ep) in enumerate(zip(seeds, batch, strict=True)):
        one = run_episode(env, policy, seed, record=i == 0)
        assert ep.seed == seed and ep.steps == one.steps
        assert ep.objective == pytest.approx(one.objective, rel=1e-5, abs=1e-9)
        assert ep.episode_return == pytest.approx(one.episode_return, rel=1e-5, abs=1e-9)
        assert ep.max_violation == pytest.approx(one.max_violation, rel=1e-5, abs=1e-9)
        assert ep.integrated_violation == pytest.approx(
            one.integrated_violation, rel=1e-5, abs=1e-9
        )
        assert len(ep.step_seconds) == ep.steps
    first = run_episode(env, policy, seeds[0], record=True)
    np.testing.assert_allclose(
        batch[0].trajectory["x"], first.trajectory["x"], rtol=1e-4, atol=1e-7
    )
    assert batch[0].parameters == pytest.approx(first.parameters, rel=1e-15)
    assert batch[1].trajectory is None
    with pytest.raises(ValueError, match="does not predict batches"):
        run_batch(env_id, type("P", (), {"name": "nmpc", "batched": False})(), seeds, kwargs)


def test_mujocos_batched_rollout_steps_the_copies_as_mj_step_does_one_by_one():
    """The robot's batch physics (one ``mujoco.rollout`` call, two threads, a payload per copy)
    against the generic batch (deep copies of the env's physics, ``mj_step`` one by one)."""
    from ocp_envs.core.simulator import SerialBatch
    from ocp_envs.plants.manutec_r3.physics import MuJoCoBatch

    physics = gym.make("ocp_envs/ManutecR3MinEnergy-v0").unwrapped.physics
    n, rng = 5, np.random.default_rng(3)
    fast, slow = MuJoCoBatch(physics, n, threads=2), SerialBatch(physics, n)
    assert fast.threads == 2
    for i in range(n):
        x, p = rng.uniform(-1, 1, 6), np.array([rng.uniform(0, 10.0)])
        fast.reset(i, x, p)
        slow.reset(i, x, p)
    a, b = np.zeros((n, 6)), np.zeros((n, 6))
    for _ in range(20):
        u = rng.uniform(-7.5, 7.5, (n, 3))
        fast.step(u, a)
        slow.step(u, b)
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13)
    assert np.ptp(a[:, 3:], axis=0).max() > 0.1  # the copies went their own ways
    fast.close()
