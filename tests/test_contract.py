"""The env contract on every registered env: the return is ``sign (J - phi(x0)) - rho V`` exactly,
and the certified optimum maximises it.

- For random, zero and optimal actions, the sum of the rewards equals
  ``sign * (info["objective"] - phi(x(0))) - rho * info["l1_violation"]`` at the end.
- Random small perturbations of the certified optimum's controls never raise the return (the
  exact l1 penalty: rho above the optimum's largest multipliers, which the NLP gives and the
  test checks).

Episodes are shortened where that keeps the test fast (the rig's sine: 0.2 s; the seismic
record: its shortest, 2 s); the robot and the reactor run their defaults.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines.certified import env_shooting
from baselines.shooting import largest_multipliers
from ocp_envs.registry import env_ids

KWARGS = {
    "ocp_envs/HydraulicRigSine-v0": {"duration": 0.2},
    "ocp_envs/HydraulicRigSeismic-v0": {"duration": 2.0},
    # the bump (the same road every episode: the NLP's signals are the episode's), 0.5 s, one
    # RK4 substep: the optimum on that map in ~30 s
    "ocp_envs/TruckRideComfort-v0": {"road": "bump", "speed": 40.0, "duration": 0.5, "substeps": 1},
}
for _base in ("HydraulicRigSine", "TruckRideComfort"):  # held 10 ms
    KWARGS[f"ocp_envs/{_base}10ms-v0"] = KWARGS[f"ocp_envs/{_base}-v0"]
SEED = 1000
GENERIC = (  # certified by multiple shooting on the env's map: the NLP's multipliers are there
    "ocp_envs/BatchReactor-v0",
    "ocp_envs/ManutecR3MinEnergy-v0",
    "ocp_envs/ManutecR3Obstacle-v0",
    "ocp_envs/ManutecR3Reach-v0",
    "ocp_envs/TruckRideComfort-v0",
    "ocp_envs/TruckRideComfort10ms-v0",
)


def _episode(env: gym.Env, controls) -> tuple[float, dict, dict]:
    """(return, reset info, last info) of replaying ``controls`` (a callable k -> u or an
    array) from ``reset(seed=SEED)``; the last control is held if the episode outlasts them."""
    _, info0 = env.reset(seed=SEED)
    ret, k, info = 0.0, 0, {}
    while True:
        u = controls(k) if callable(controls) else controls[min(k, len(controls) - 1)]
        _, r, term, trunc, info = env.step(u)
        ret += r
        k += 1
        if term or trunc:
            return ret, info0, info


@pytest.fixture(scope="module")
def optimum():
    """Each env's optimum of episode SEED, by env id: ``(controls, largest multipliers)``, the
    multipliers for the envs certified by multiple shooting on their map (``None`` otherwise).
    The same solvers as ``ocp-envs solve`` and the leaderboard, without their cross-checks."""
    from baselines import hydraulic_rig, manutec_r3

    out = {}
    for env_id in env_ids():
        kwargs = KWARGS.get(env_id, {})
        if env_id in GENERIC:
            env = gym.make(env_id, **kwargs)
            _, info = env.reset(seed=SEED)
            tr = env_shooting(env)
            sol = tr.solve(x0=info["initial_state"], parameters=info["parameters"])
            assert sol.success, (env_id, sol.status)
            out[env_id] = (np.asarray(sol.u, dtype=float), largest_multipliers(tr, sol))
            continue
        module = hydraulic_rig if "HydraulicRig" in env_id else manutec_r3
        ref = module.episode_references(env_id, kwargs, [SEED])[SEED]
        assert ref.success, (env_id, ref.message)
        out[env_id] = (np.asarray(ref.controls, dtype=float), None)
    return out


@pytest.mark.parametrize("env_id", env_ids())
def test_return_is_signed_objective_less_the_exact_penalty(env_id, optimum):
    env = gym.make(env_id, **KWARGS.get(env_id, {}))
    u = env.unwrapped
    space = env.action_space
    rng = np.random.default_rng(0)
    zero = np.clip(np.zeros(space.shape), space.low, space.high)
    policies = {
        "random": lambda k: rng.uniform(space.low, space.high),
        "zero": lambda k: zero,
        "optimal": optimum[env_id][0],
    }
    for name, controls in policies.items():
        ret, info0, info = _episode(env, controls)
        expected = u.problem.task.sign * (info["objective"] - info0["objective"])
        expected -= u.constraint_penalty * info["l1_violation"]
        assert ret == pytest.approx(expected, rel=1e-11, abs=1e-11), (env_id, name)
        if name == "optimal":  # a feasible episode: the return is the signed objective
            assert info["l1_violation"] <= 1e-9, (env_id, info["l1_violation"])
    # the floors of the robot violate (they never reach the target), so the identity is
    # checked with the penalty active, not only on feasible episodes
    if "ManutecR3" in env_id:
        _, _, info = _episode(env, policies["zero"])
        assert info["l1_violation"] > 1.0


@pytest.mark.parametrize("env_id", env_ids())
def test_perturbations_of_the_certified_optimum_never_raise_the_return(env_id, optimum):
    env = gym.make(env_id, **KWARGS.get(env_id, {}))
    space = env.action_space
    u_opt = optimum[env_id][0]
    best, _, _ = _episode(env, u_opt)
    rng = np.random.default_rng(1)
    width = space.high - space.low
    for scale in (1e-4, 1e-3, 1e-2):
        for _ in range(4):
            u = np.clip(
                u_opt + scale * width * rng.standard_normal(u_opt.shape), space.low, space.high
            )
            ret, _, _ = _episode(env, u)
            assert ret <= best + 1e-9 * max(1.0, abs(best)), (env_id, scale, ret, best)


@pytest.mark.parametrize("env_id", GENERIC)
def test_the_penalty_weight_exceeds_the_certified_optimums_multipliers(env_id, optimum):
    """``rho dt`` above every path multiplier (the env weighs path violations by ``dt``) and
    ``rho`` above every terminal multiplier of the optimum on the env's map (twice, at least)."""
    env = gym.make(env_id)
    lam = optimum[env_id][1]
    rho, dt = env.unwrapped.constraint_penalty, env.unwrapped.problem.dt
    assert rho * dt > 2 * lam["path"], (env_id, rho, dt, lam)
    assert rho > 2 * lam["terminal"], (env_id, rho, lam)
    if "ManutecR3" in env_id:  # the target is active at a minimum-energy optimum
        assert lam["terminal"] > 1.0


def test_the_rigs_stroke_constraint_is_inactive_at_the_optimum(optimum):
    """The rig's only constraint, the stroke, has multiplier 0 at the optimum (it stays away
    from +-0.2 m), so any positive weight makes the penalty exact."""
    for env_id in [e for e in KWARGS if "HydraulicRig" in e]:
        env = gym.make(env_id, **KWARGS[env_id])
        env.reset(seed=SEED)
        worst = -np.inf
        for a in optimum[env_id][0]:
            _, _, term, _, info = env.step(a)
            worst = max(worst, *info["constraints"].values())
            if term:
                break
        assert worst < -0.05  # m: 5 cm inside the stroke at least


@pytest.mark.parametrize("env_id", [e for e in env_ids() if e not in KWARGS])
def test_the_registrys_certified_value_is_the_optimum_on_the_envs_physics(env_id, optimum):
    """``ocp-envs list`` (the registry), the README and the docstrings state one J* per env
    configuration: the optimum's objective replayed in the env (default arguments)."""
    from ocp_envs.registry import get_info

    stated = get_info(env_id).certified
    env = gym.make(env_id)
    if env.unwrapped.problem.task.scenario is not None:  # Reach: an optimum per episode
        assert stated is None
        return
    _, _, info = _episode(env, optimum[env_id][0])
    assert stated is not None, env_id
    assert info["objective"] == pytest.approx(stated, rel=1e-9, abs=1e-9), env_id


def test_the_min_time_penalty_weight_exceeds_the_free_time_optimums_multipliers():
    """MinTime is certified by the fewest 5 ms steps, an integer search without multipliers;
    its free-final-time NLP (the one that locates the step count, Radau collocation on ~5 ms
    intervals) gives them: the target ball's in seconds per rad, ``rho`` must exceed it; each
    row of a path constraint weighs less than the env's ``rho dt`` per step."""
    from baselines import manutec_r3 as mr

    env = gym.make("ocp_envs/ManutecR3MinTime-v0")
    _, info = env.reset(seed=SEED)
    u = env.unwrapped
    free = mr.reference_transcription("min_time", mr.MIN_TIME_FREE_INTERVALS, 0.5, u.tol)
    sol = mr.solve_episode(
        free, np.asarray(info["q0"]), np.asarray(info["q_target"]), float(info["payload"])
    )
    assert sol.success, sol.status
    lam = largest_multipliers(free, sol)
    rho, dt = u.constraint_penalty, u.problem.dt
    assert 0.1 < lam["terminal"] < rho / 2, (lam, rho)  # the target is active: ~0.57 s/rad
    assert rho * dt > 2 * lam["path"], (lam, rho, dt)


def test_the_leaderboards_violation_is_the_envs_l1_violation():
    """The leaderboard recomputes the violation from ``info["constraints"]`` (it never trusts
    the reward): on a violating episode of every env it equals the env's ``l1_violation``, and
    the stored return is the env's."""
    from leaderboards.evaluate import run_episode

    class Zero:
        name = "zero"

        def __init__(self, space):
            self.u = np.clip(np.zeros(space.shape), space.low, space.high)

        def reset(self, seed=None):
            pass

        def predict(self, obs, state=None, **kw):
            return self.u, None

    for env_id in env_ids():
        env = gym.make(env_id, **KWARGS.get(env_id, {}))
        zero = Zero(env.action_space)
        ep = run_episode(env, zero, SEED)
        ret, _, info = _episode(env, [zero.u])
        assert ep.integrated_violation == pytest.approx(info["l1_violation"], rel=1e-12, abs=0)
        assert ep.episode_return == pytest.approx(ret, rel=1e-12, abs=1e-12)
        if "ManutecR3" in env_id:  # never reaching the target: the penalty is active
            assert ep.integrated_violation > 1.0
