"""Every controller of the project returns actions inside ``env.action_space`` exactly.

Each leaderboard entry that is not learned (NMPC, NMPC + EKF, the CMSC replay, the rig's
P-loop, identifying P-loop, feedforward + feedback and tracking NMPC, the robot's
computed-torque tracking and closed-form replay, the floors) is built for every registered env
the way the leaderboard builds it and run for a whole (short) episode; every action must be a
member of the action space, so that the env never has to clip it. The learned entries are
checked on a briefly trained agent; the replay policies on controls one rounding step outside
the bounds (as Ipopt's bound relaxation or a Gauss-Newton step on a bound produce them).
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from baselines.actions import project
from baselines.manutec_r3 import ReplayController
from baselines.replay import OpenLoopPolicy, SeedReplayPolicy
from leaderboards.entries import EntryContext
from leaderboards.suites import entries_for
from ocp_envs.registry import env_ids

# short episodes: the check is per step, the length only costs time
SHORT = {
    "ocp_envs/HydraulicRigSine-v0": {"duration": 0.3},
    "ocp_envs/HydraulicRigSeismic-v0": {"duration": 2.0, "record": 0},
    "ocp_envs/TruckRideComfort-v0": {"duration": 0.3},
}
for _base in ("HydraulicRigSine", "TruckRideComfort"):  # held 10 ms
    SHORT[f"ocp_envs/{_base}10ms-v0"] = SHORT[f"ocp_envs/{_base}-v0"]
SKIP = {"certified-optimum", "ppo", "sac", "td3"}  # replayed / learned: checked below


def _run_checked(env: gym.Env, policy, seed: int) -> int:
    """One episode; asserts every action is in the action space; returns the step count."""
    obs, _ = env.reset(seed=seed)
    policy.reset(seed)
    steps = 0
    while True:
        a, _ = policy.predict(obs)
        assert env.action_space.contains(a), (policy.name, steps, a, env.action_space)
        obs, _, term, trunc, info = env.step(a)
        assert not info["action_clipped"], (policy.name, steps, a)
        steps += 1
        if term or trunc:
            return steps


@pytest.mark.parametrize("env_id", env_ids())
def test_every_controller_of_an_env_acts_inside_its_action_space(env_id, tmp_path):
    kwargs = SHORT.get(env_id, {})
    env = gym.make(env_id, **kwargs)
    ctx = EntryContext(env, env_id, 0, "quick", Path(tmp_path), {}, kwargs)
    names = [n for n in entries_for(env_id) if n not in SKIP]
    assert len(names) >= 4, names  # the floors and at least one real controller
    for name in names:
        policy = entries_for(env_id)[name].build(ctx).policy
        assert _run_checked(env, policy, seed=1000) > 0
    env.close()


_NOISY_RIG = """
import gymnasium as gym, numpy as np, ocp_envs
from baselines.hydraulic_rig import TrackingNMPC
env = gym.make("ocp_envs/HydraulicRigSine-v0", duration=2.0, measurement_noise=1.0,
               parameter_perturbation=0.1)
nmpc = TrackingNMPC(measurement_noise=1.0, jit=False)
obs, _ = env.reset(seed=3)
nmpc.reset(3)
at_bound, term = 0, False
while not term:
    a, _ = nmpc.predict(obs)
    assert env.action_space.contains(a), repr(a)
    at_bound += abs(a[0]) == 10.0
    obs, _, term, _, _ = env.step(a)
print(at_bound)
"""


def _openblas_kernels() -> list[str]:
    kernels = ["Haswell"]
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file() and "avx512f" in cpuinfo.read_text():
        kernels.append("SkylakeX")  # the AVX-512 kernel: the one that gave -10.000000000000002
    return kernels


@pytest.mark.parametrize("kernel", _openblas_kernels())
def test_rig_nmpc_on_the_noisy_perturbed_rig_stays_inside_the_bounds(kernel, tmp_path):
    """The case that gave ``u = -10.000000000000002`` V on machines whose OpenBLAS picks its
    AVX-512 kernel (the Gauss-Newton step that lands on the bound, ``U + (-U_MAX - U)``, rounds
    past it there, not with the Haswell kernel): checked under each kernel the CPU can run."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "OPENBLAS_CORETYPE": kernel, "OCP_ENVS_CACHE": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", _NOISY_RIG], env=env, capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert int(out.stdout.split()[-1]) > 0  # the episode does drive the valve onto its bound


def test_replay_policies_project_controls_one_rounding_step_outside():
    hi = np.nextafter(5.0, np.inf)  # one ulp above the batch reactor's bound
    controls = np.array([[hi], [-1e-300], [2.5]])
    space = gym.make("ocp_envs/BatchReactor-v0").action_space
    for policy in (
        OpenLoopPolicy(controls, action_space=space),
        SeedReplayPolicy({7: controls}, action_space=space),
    ):
        policy.reset(7)
        got = [policy.predict(None)[0] for _ in range(3)]
        assert all(space.contains(a) for a in got)
        assert [float(a[0]) for a in got] == [5.0, 0.0, 2.5]
    robot = ReplayController(np.array([[np.nextafter(7.5, np.inf), -7.5 - 1e-14, 0.1]]))
    a, _ = robot.predict(np.zeros(10))
    assert a.tolist() == [7.5, -7.5, 0.1]


def test_replay_policies_need_the_action_space_of_their_controls():
    with pytest.raises(TypeError, match="action_space"):
        OpenLoopPolicy(np.zeros((2, 1)))  # type: ignore[call-arg]
    with pytest.raises(ValueError, match=r"\(steps, 2\)"):
        OpenLoopPolicy(np.zeros((2, 1)), action_space=([0.0, 0.0], [1.0, 1.0]))
    with pytest.raises(ValueError, match="invalid"):
        OpenLoopPolicy(np.zeros((2, 1)), action_space=([1.0], [0.0]))


def test_project_is_exact_and_keeps_nan_for_the_env_to_refuse():
    lo, hi = np.array([-10.0]), np.array([10.0])
    assert project([-10.000000000000002], lo, hi).tolist() == [-10.0]
    assert project(np.float32(3.0), lo, hi).dtype == np.float64
    assert np.isnan(project([np.nan], lo, hi)[0])


@pytest.mark.parametrize("env_id", env_ids())
def test_learned_policy_acts_inside_the_action_space(env_id, tmp_path):
    """A briefly trained TD3 agent (its actions pass through the rescaling from [-1, 1] and
    the projection) on every env."""
    from baselines.rl import RLPolicy, train

    kwargs = {**SHORT.get(env_id, {}), **({"duration": 0.2} if "Sine" in env_id else {})}
    res = train(env_id, "td3", 0, timesteps=300, out_dir=tmp_path, env_kwargs=kwargs or None)
    env = gym.make(env_id, **kwargs)
    policy = RLPolicy(res.out_dir)
    _run_checked(env, policy, seed=1000)
