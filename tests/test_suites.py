"""The leaderboard's suites: which entries and references each env family gets, the per-seed
replay of the certified entry, and the ranking of infeasible entries."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.replay import SeedReplayPolicy
from leaderboards.metrics import scores
from leaderboards.suites import (
    all_suites,
    batch_reactor,
    default_env_ids,
    entries_for,
    get_entry,
    hydraulic_rig,
    suite_for,
)
from ocp_envs.registry import env_ids


def test_every_registered_env_has_a_suite_with_a_reference_and_floors():
    for env_id in env_ids():
        names = list(entries_for(env_id))
        assert names[0] == "certified-optimum", env_id
        for needed in ("random", "constant", "ppo", "sac", "td3"):
            assert needed in names, (env_id, needed)


def test_plant_entries_replace_the_generic_ocp_ones():
    rig = entries_for("ocp_envs/HydraulicRigSine-v0")
    assert {"p-loop", "ff-fb", "nmpc"} <= set(rig)
    assert "nmpc-ekf" not in rig and "cmsc-open-loop" not in rig
    # the rig's "nmpc" is the rig's tracking NMPC, not the generic shrinking-horizon one
    assert rig["nmpc"] is not get_entry("nmpc")
    robot = entries_for("ocp_envs/ManutecR3MinEnergy-v0")
    assert {"tracking", "replay-closed-form"} <= set(robot)
    assert suite_for("ocp_envs/BatchReactor-v0") is batch_reactor.SUITE
    assert suite_for(hydraulic_rig.SINE) is hydraulic_rig.SUITE


def test_every_registered_env_is_in_exactly_one_suite_and_its_arguments_are_valid():
    import gymnasium as gym

    owners = {e: [s.name for s in all_suites() if e in s.env_ids] for e in env_ids()}
    assert all(len(v) == 1 for v in owners.values()), owners
    assert default_env_ids() == [e for s in all_suites() for e in s.env_ids]  # every env
    assert sorted(default_env_ids()) == sorted(env_ids())
    for suite in all_suites():
        for env_id in suite.env_ids:
            robust = suite.robust(env_id)
            assert robust, (env_id, "every env has a robustness split")
            env = gym.make(env_id, **robust)  # valid with the robust split on top
            env.reset(seed=1000)
            env.close()


def test_a_suite_refuses_repeated_entries_and_stray_env_arguments():
    from leaderboards.entries import GENERIC
    from leaderboards.suites import Suite, certified_references

    e = GENERIC["random"]
    with pytest.raises(ValueError, match="entry names repeat"):
        Suite("x", ("ocp_envs/BatchReactor-v0",), (e, e), certified_references)
    with pytest.raises(ValueError, match="robust_kwargs names envs not in it"):
        Suite("x", ("a",), (e,), certified_references, robust_kwargs={"b": {}})
    with pytest.raises(ValueError, match="score_scale"):
        Suite("x", ("a",), (e,), certified_references, score_scale="cubic")


def test_unknown_env_and_entry_are_clear_errors():
    with pytest.raises(ValueError, match="unknown env id"):
        suite_for("ocp_envs/Nope-v0")
    with pytest.raises(ValueError, match=r"'tracking'.*BatchReactor"):
        get_entry("tracking", "ocp_envs/BatchReactor-v0")


def test_seed_replay_policy_replays_each_seeds_controls_and_holds_the_last():
    p = SeedReplayPolicy(
        {1: np.array([[1.0], [2.0]]), 2: np.array([[5.0]])}, action_space=([0.0], [5.0])
    )
    p.reset(1)
    assert [p.predict(None)[0][0] for _ in range(3)] == [1.0, 2.0, 2.0]
    p.reset(2)
    assert p.predict(None)[0][0] == 5.0
    with pytest.raises(ValueError, match="no controls for episode seed 3"):
        p.reset(3)
    with pytest.raises(ValueError, match="finite"):
        SeedReplayPolicy({0: np.array([[np.nan]])}, action_space=([0.0], [5.0]))


def _row(entry, j, viol, key):
    return {
        "env_id": "e",
        "split": "nominal",
        "entry": entry,
        "objective": j,
        "reference": 1.0,
        "episode_seed": 1000,
        "train_seed": 0,
        "job_key": key,
        "max_violation": viol,
        "integrated_violation": viol,
        "step_seconds_median": 0.0,
        "step_seconds_p95": 0.0,
    }


def test_infeasible_entries_rank_after_feasible_ones_whatever_their_score():
    # minimised objective: the "lazy" entry saves energy by violating its terminal constraint
    rows = [
        _row("random", 10.0, 5.0, "r"),
        _row("good", 1.5, 0.0, "g"),
        _row("lazy", 0.0, 3.0, "l"),
    ]
    jobs = [
        {"job_key": k, "kind": "controller", "train_env_steps": None, "train_seconds": None}
        for k in "rgl"
    ]
    lin = {"e": "linear"}
    ranked = [s.entry for s in scores(rows, jobs, lin)]
    assert ranked == ["good", "lazy", "random"]
    # among violating entries, the one violating in fewer episodes ranks first
    rows2 = [*rows, _row("rare", 9.0, 0.0, "x"), _row("rare", 9.0, 1e-3, "x")]
    jobs2 = [*jobs, {**jobs[0], "job_key": "x"}]
    assert [s.entry for s in scores(rows2, jobs2, lin)] == ["good", "rare", "lazy", "random"]
    lazy = next(s for s in scores(rows, jobs, lin) if s.entry == "lazy")
    # its objective is below J* (uncapped 111), but it violates: 0 points, marked infeasible
    assert lazy.score == 0 and lazy.share_violating == 1.0 and not lazy.feasible


def test_training_seeds_per_budget_come_from_the_suite():
    import dataclasses

    br, rig = batch_reactor.SUITE, hydraulic_rig.SUITE
    sac, nmpc = get_entry("sac"), rig.entry_map()["nmpc"]
    assert br.seeds_of(sac, "quick") == (0, 1, 2) and br.seeds_of(sac, "full") == tuple(range(10))
    assert rig.seeds_of(sac, "quick") == (0,) and rig.seeds_of(sac, "full") == tuple(range(5))
    assert rig.seeds_of(nmpc, "quick") == rig.seeds_of(nmpc, "full") == (0,)
    with pytest.raises(ValueError, match=r"quick_rl_seeds = 0 must be in \[1, 100\]"):
        dataclasses.replace(rig, quick_rl_seeds=0)
