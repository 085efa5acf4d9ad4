"""The leaderboard's score: linear and log scales, the cap at 100, infeasible entries ranked
last, references beaten on an episode flagged, and the definition in the report header.

Rows are built synthetically; the expected numbers are the formulas of
``leaderboards/metrics.py`` evaluated by hand here."""

from __future__ import annotations

import itertools
import math

import pytest

from leaderboards.metrics import (
    CAP,
    VIOLATION_TOL,
    Score,
    capped,
    normalised_score,
    scores,
)


def _row(entry, j, ref, seed=1000, viol=0.0, env="e", split="nominal", train_seed=0):
    return {
        "env_id": env,
        "split": split,
        "entry": entry,
        "objective": j,
        "reference": ref,
        "episode_seed": seed,
        "train_seed": train_seed,
        "job_key": f"{env}/{entry}/{train_seed}",
        "max_violation": viol,
        "integrated_violation": viol,
        "step_seconds_median": 1e-4,
        "step_seconds_p95": 2e-4,
    }


def _jobs(rows, kind="controller"):
    return [
        {"job_key": k, "kind": kind, "train_env_steps": None, "train_seconds": None}
        for k in sorted({r["job_key"] for r in rows})
    ]


def _by_entry(all_scores: list[Score]) -> dict[str, Score]:
    return {s.entry: s for s in all_scores}


def _log(j, j_star, j_rand):  # the log score by hand
    return 100.0 * (math.log(j_rand) - math.log(j)) / (math.log(j_rand) - math.log(j_star))


def _lin(j, j_star, j_rand):  # the linear score by hand
    return 100.0 * (j_rand - j) / (j_rand - j_star)


# the rig: HydraulicRigSine-v0's costs on a quick leaderboard (leaderboards/quick/README.md)
RIG = {
    "certified-optimum": 0.0154,
    "nmpc": 0.0195,
    "ff-fb": 0.098,
    "p-loop": 37.0,
    "random": 1794.0,
}


def test_rig_tracking_costs_are_separated_on_the_log_scale():
    j_star = RIG["certified-optimum"]
    rows = [_row(e, j, j_star, seed) for e, j in RIG.items() for seed in (1000, 1001, 1002)]
    got = _by_entry(scores(rows, _jobs(rows), scales={"e": "log"}))
    for entry, j in RIG.items():
        assert got[entry].score == pytest.approx(_log(j, j_star, RIG["random"]), abs=1e-9)
        assert got[entry].scale == "log" and got[entry].status == "feasible"
    assert got["certified-optimum"].score == 100.0 and got["random"].score == 0.0
    order = ["certified-optimum", "nmpc", "ff-fb", "p-loop", "random"]
    assert [s.entry for s in scores(rows, _jobs(rows), scales={"e": "log"})] == order
    s = [got[e].score for e in order]
    assert all(a > b for a, b in itertools.pairwise(s))
    # the controllers, and the P-loop from the floor, are more than 5 points apart
    assert all(a - b > 5.0 for a, b in itertools.pairwise(s[1:])), s
    # on the linear scale the random floor (5 decades up) squeezes them within 2.1 points
    lin = _by_entry(scores(rows, _jobs(rows), scales={"e": "linear"}))
    assert lin["nmpc"].score - lin["p-loop"].score < 2.1
    assert f"{lin['nmpc'].score:.2f}" == f"{lin['ff-fb'].score:.2f}" == "100.00"
    # the gap J - J* stays in the table, unchanged by the scale
    assert got["p-loop"].gap == pytest.approx((37.0 - j_star) / j_star)


def test_min_energy_zero_floor_scores_zero_is_infeasible_and_ranked_last():
    """ManutecR3MinEnergy-v0: the zero floor has J = 0 by never moving, which violates the
    terminal target; uncapped it scored 292."""
    j_star, j_rand = 19.5241238, 29.6772024
    rows = []
    for seed in (1000, 1001):
        rows += [
            _row("certified-optimum", j_star, j_star, seed),
            _row("tracking", 20.4212925, j_star, seed),
            _row("zero", 0.0, j_star, seed, viol=190.0),
            _row("ppo", 0.0891021, j_star, seed, viol=210.0),
            _row("random", j_rand, j_star, seed, viol=310.0),
            _row("sac", 80.2538162, j_star, seed),  # feasible but worse than random
            _row("td3", 87.9208280, j_star, seed, viol=3.5),  # violating and worse than random
        ]
    assert normalised_score(0.0, j_star, j_rand) == pytest.approx(292.30, abs=0.01)
    ranked = scores(rows, _jobs(rows), scales={"e": "linear"})
    got = _by_entry(ranked)
    assert all(s.score <= CAP for s in ranked)
    # J = 0 by never moving: uncapped 292 points, but a violating episode earns none
    assert got["zero"].score == 0.0 and got["ppo"].score == 0.0
    assert got["tracking"].score == pytest.approx(_lin(20.4212925, j_star, j_rand), abs=1e-9)
    assert got["sac"].score == pytest.approx(_lin(80.2538162, j_star, j_rand), abs=1e-9)
    assert got["sac"].score < 0
    # a violating episode's negative score stays: it is not lifted to 0
    assert got["td3"].score == pytest.approx(_lin(87.9208280, j_star, j_rand), abs=1e-9)
    assert got["td3"].score < 0
    assert got["zero"].status == "infeasible (100% of episodes violate)"
    assert not got["zero"].feasible and got["zero"].share_beats_reference == 0.0
    # every feasible entry, the one worse than random included, ranks before the violators
    names = [s.entry for s in ranked]
    assert names[:3] == ["certified-optimum", "tracking", "sac"]
    assert set(names[3:]) == {"zero", "ppo", "random", "td3"}


def test_violating_entry_below_j_star_never_scores_above_100_and_ranks_after_feasible():
    rows = [
        _row("random", 10.0, 1.0, 1000),
        _row("random", 12.0, 1.0, 1001),
        _row("good", 1.5, 1.0, 1000),
        _row("good", 1.5, 1.0, 1001),
        # violates on one episode of two, with J far below J*: uncapped 111 and 145
        _row("cheat", 0.0, 1.0, 1000, viol=VIOLATION_TOL * 10),
        _row("cheat", -4.0, 1.0, 1001),
    ]
    ranked = scores(rows, _jobs(rows), scales={"e": "linear"})
    assert [s.entry for s in ranked] == ["good", "random", "cheat"]
    cheat = ranked[-1]
    # the violating episode counts 0, the feasible one (uncapped 145) 100
    assert cheat.score == 50.0 and cheat.share_violating == 0.5
    # its feasible episode beats J* too: flagged as a reference that is not optimal there
    assert cheat.share_beats_reference == 1.0
    assert cheat.status.startswith("infeasible (50% of episodes violate); beats J* on 100%")
    # a violation at the tolerance is rounding noise, not a violation
    rows[-2] = _row("cheat", 0.0, 1.0, 1000, viol=VIOLATION_TOL)
    assert _by_entry(scores(rows, _jobs(rows), scales={"e": "linear"}))["cheat"].feasible


def test_feasible_entry_better_than_the_reference_is_flagged_not_rewarded():
    # maximised objective (BatchReactor-v0): J* = 0.5733, random 0.4039
    j_star, j_rand = 0.5732976, 0.4039091
    rows = [_row("random", j_rand, j_star, s) for s in (1000, 1001)]
    rows += [_row("sac", 0.5729099, j_star, s) for s in (1000, 1001)]
    rows += [_row("lucky", 0.60, j_star, 1000), _row("lucky", 0.55, j_star, 1001)]
    got = _by_entry(scores(rows, _jobs(rows), scales={"e": "linear"}))
    assert got["sac"].score == pytest.approx(_lin(0.5729099, j_star, j_rand), abs=1e-9)
    assert got["sac"].score == pytest.approx(99.771, abs=1e-3)
    lucky = got["lucky"]
    assert lucky.score == pytest.approx((100.0 + _lin(0.55, j_star, j_rand)) / 2)
    assert lucky.feasible and lucky.share_beats_reference == 0.5
    assert "beats J* on 50% of feasible episodes" in lucky.status


def test_each_episode_is_normalised_against_its_own_references():
    # two episodes with their own optimum and their own random-policy objective
    rows = [
        _row("certified-optimum", 0.002, 0.002, 1000),
        _row("certified-optimum", 0.004, 0.004, 1001),
        _row("random", 5000.0, 0.002, 1000),
        _row("random", 500.0, 0.004, 1001),
        _row("nmpc", 0.004, 0.002, 1000),
        _row("nmpc", 0.006, 0.004, 1001),
    ]
    got = _by_entry(scores(rows, _jobs(rows), scales={"e": "log"}))
    want = (_log(0.004, 0.002, 5000.0) + _log(0.006, 0.004, 500.0)) / 2
    assert got["nmpc"].score == pytest.approx(want, abs=1e-9)
    assert got["nmpc"].score != pytest.approx(_log(0.005, 0.003, 2750.0), abs=0.1)
    assert got["certified-optimum"].score == 100.0 and got["random"].score == 0.0
    # learned entries: every episode of every training seed counts once
    learned = [_row("ppo", j, 0.002, 1000, train_seed=t) for t, j in enumerate((0.01, 1.0, 100))]
    rows_l = [*rows, *learned]
    ppo = _by_entry(scores(rows_l, _jobs(rows_l, "learned"), scales={"e": "log"}))["ppo"]
    assert ppo.seeds == 3 and ppo.kind == "learned"
    assert ppo.score == pytest.approx(
        sum(_log(j, 0.002, 5000.0) for j in (0.01, 1.0, 100)) / 3, abs=1e-9
    )
    # an episode without a random-policy row on the same seed has no score
    rows.append(_row("nmpc", 0.01, 0.002, 1002))
    assert math.isnan(_by_entry(scores(rows, _jobs(rows), scales={"e": "log"}))["nmpc"].score)


def test_normalised_score_edge_cases():
    assert normalised_score(0.0195, 0.0154, 1794.0, "log") == pytest.approx(
        _log(0.0195, 0.0154, 1794.0)
    )
    # log scale: J <= 0 lies beyond any positive optimum; capped at 100
    assert normalised_score(0.0, 0.0154, 1794.0, "log") == math.inf
    assert capped(normalised_score(-1.0, 0.0154, 1794.0, "log")) == 100.0
    # undefined scales: J* = J_rand, non-positive references on the log scale, NaN inputs
    assert math.isnan(normalised_score(1.0, 2.0, 2.0))
    assert math.isnan(normalised_score(1.0, 0.0, 10.0, "log"))
    assert math.isnan(normalised_score(math.nan, 1.0, 10.0))
    assert math.isnan(capped(math.nan))
    with pytest.raises(ValueError, match="scale = 'sqrt' must be one of"):
        normalised_score(1.0, 0.5, 2.0, "sqrt")  # type: ignore[arg-type]


def test_report_header_defines_the_score_of_every_env(tmp_path):
    from leaderboards.report import render
    from leaderboards.store import ResultsStore

    rig, reactor = "ocp_envs/HydraulicRigSine-v0", "ocp_envs/BatchReactor-v0"
    rows = [_row(e, j, RIG["certified-optimum"], env=rig) for e, j in RIG.items()]
    rows += [
        _row("certified-optimum", 0.5732976, 0.5732976, env=reactor),
        _row("random", 0.4039091, 0.5732976, env=reactor),
        _row("zero", 0.9, 0.5732976, env=reactor, viol=1.0),  # infeasible, uncapped 293
    ]
    store = ResultsStore(tmp_path / "r.sqlite")
    for key in sorted({r["job_key"] for r in rows}):
        env, entry, seed = key.rsplit("/", 2)
        job = {
            "job_key": key,
            "entry": entry,
            "env_id": env,
            "train_seed": int(seed),
            "kind": "controller",
            "budget": "quick",
            "config": "{}",
            "train_env_steps": None,
            "train_seconds": None,
            "git_revision": "test",
            "versions": "{}",
            "machine": "test",
            "started_at": "2026-01-01T00:00:00Z",
            "finished_at": "2026-01-01T00:00:01Z",
        }
        eps = [
            {**{k: v for k, v in r.items() if k != "job_key"}, "budget": "quick"}
            for r in rows
            if r["job_key"] == key
        ]
        for e in eps:
            e.update(job_key=key, episode_return=0.0, steps=1)
        store.write_job(job, eps)
    readme, index, all_scores = render(store, tmp_path / "out", "test", "none", figures=False)
    md, page = readme.read_text(), index.read_text()
    header = md.split("\n## ")[0]
    assert "- log (positive costs spanning decades): s_i = 100 (ln J_i − ln J_rand,i) / " in header
    assert f"for `{rig}`" in header and f"for `{reactor}`" in header
    assert "s_i = 100 (J_i − J_rand,i) / (J*_i − J_rand,i)" in header
    assert "capped at 100, so no score exceeds 100" in header
    assert "ln J_rand,i" in page and "capped at 100" in page
    assert all(s.score <= 100.0 for s in all_scores)
    zero = next(s for s in all_scores if s.entry == "zero")
    assert zero.score == 0.0 and zero.scale == "linear"
    assert "| zero | controller | 0.9000000 (1 episode) | 0.00 | infeasible (100% of " in md
    assert "an episode that violates a constraint earns no points" in header
    rig_nmpc = next(s for s in all_scores if s.env_id == rig and s.entry == "nmpc")
    assert rig_nmpc.scale == "log"
    assert f"| nmpc | controller | 0.0195000 (1 episode) | {rig_nmpc.score:.2f} | feasible |" in md


def test_one_training_seed_has_no_interval_across_seeds():
    from leaderboards.report import _mean_ci

    rows = [_row("random", 5.0, 1.0, seed) for seed in (1000, 1001)]
    one = [_row("sac", j, 1.0, seed) for seed, j in ((1000, 2.0), (1001, 3.0))]
    three = [_row("td3", j, 1.0, 1000, train_seed=t) for t, j in enumerate((2.0, 3.0, 4.0))]
    jobs = _jobs(rows) + _jobs([*one, *three], "learned")
    got = _by_entry(scores([*rows, *one, *three], jobs, scales={"e": "linear"}))
    assert math.isnan(got["sac"].ci95) and got["sac"].seeds == 1
    assert _mean_ci(got["sac"]) == "2.5000000 (1 training seed)"
    # three seed means 2, 3, 4 (standard deviation 1): t(0.975, 2) / sqrt(3)
    assert got["td3"].ci95 == pytest.approx(4.3027 / math.sqrt(3), rel=1e-4)  # t-table value
    assert _mean_ci(got["td3"]).startswith("3.0000000 ± 2.5e+00")
