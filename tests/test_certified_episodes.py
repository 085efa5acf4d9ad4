"""Certified on every episode: the rig's per-episode references are cross-checked, a suite's
replacement rule swaps an episode whose reference is not certified for the first certified
substitute, and the report says per episode which references are certified.

The rule is exercised on a real case: the rig sine's robustness split, seed 1008, whose
reference does not certify (IPOPT cycles across the stick-slip law's kinks from both starts,
200 iterations and 2 restarts each; measured at 952d33f). Each episode costs seconds on CasADi's
virtual machine, the failing one about a minute (its runs go to the iteration limit)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ocp_envs  # noqa: F401

SINE = "ocp_envs/HydraulicRigSine-v0"


@pytest.fixture(scope="module")
def scored():
    from leaderboards.suites import scored_episodes

    return scored_episodes(SINE, [1000, 1008])


def test_an_uncertified_episode_is_replaced_by_the_first_certified_substitute(scored):
    from leaderboards.suites import REPLACEMENT_STRIDE, suite_for

    assert scored.replaced, (
        "seed 1008's robust reference certifies now: the test needs an uncertified episode "
        f"(summary: {scored.summary['messages']})"
    )
    assert list(scored.replaced) == [1008]  # seed 1000 certifies on both splits: kept
    tried = scored.summary["replacement_tried"]["1008"]
    tries = suite_for(SINE).replace_uncertified[SINE]
    assert tried == [1008 + j * REPLACEMENT_STRIDE for j in range(1, len(tried) + 1)]
    assert len(tried) <= tries and scored.replaced[1008] == tried[-1]
    assert scored.seeds == (1000, scored.replaced[1008])
    # what is scored is certified on both splits, replayed in the env of its split
    assert scored.certified
    assert set(scored.nominal) == set(scored.robust) == set(scored.seeds)
    for split, refs in (("nominal", scored.nominal), ("robust", scored.robust)):
        assert all(scored.summary["certified"][split].values())
        for seed, ref in refs.items():
            assert ref.success and ref.seed == seed, ref.message
            assert "certified" in ref.message and "cross-check gap" in ref.message
    assert scored.summary["status"] == "certified on 2 of 2 episodes"
    assert scored.summary["robust_status"] == "certified on 2 of 2 episodes"


def test_the_replaced_episode_is_another_perturbed_plant_with_its_own_optimum(scored):
    """The substitute is a new draw of the robust split (other parameters), its reference
    the replayed optimum of that plant; the nominal sine is one episode for every seed."""
    from baselines.replay import replay
    from leaderboards.suites import suite_for

    robust_kwargs = suite_for(SINE).robust(SINE)
    env = gym.make(SINE, **robust_kwargs)
    sub = scored.replaced[1008]
    _, a = env.reset(seed=1008)
    _, b = env.reset(seed=sub)
    assert a["parameters"] != b["parameters"]
    ref = scored.robust[sub]
    assert replay(env, ref.controls, sub) == pytest.approx(ref.objective, rel=1e-12)
    nominal = [r.objective for r in scored.nominal.values()]
    assert nominal[0] == nominal[1]  # the nominal sine: the same episode
    assert np.all(np.abs(ref.controls) <= 10.0)


def test_the_report_names_each_episodes_certification_and_the_replaced_seeds(scored):
    from leaderboards.report import _reference_line, certified_everywhere

    record = {**scored.summary, "nominal": {s: r.objective for s, r in scored.nominal.items()}}
    line = _reference_line(record)
    sub = scored.replaced[1008]
    assert f"nominal: 1000 ✓ {sub} ✓; robust: 1000 ✓ {sub} ✓" in line
    assert f"1008 → {sub}" in line
    assert certified_everywhere(record) is True
    # one episode not certified: the record says so, and the report will not call it certified
    record["certified"]["robust"][sub] = False
    assert certified_everywhere(record) is False
    assert f"robust: 1000 ✓ {sub} ✗" in _reference_line(record)
    assert certified_everywhere({"per_episode": True}) is None  # a record from before
