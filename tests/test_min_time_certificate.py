"""The certificate of the MinTime reference's step count (baselines.manutec_r3.episode_optimum):
K - 1 steps of 5 ms cannot reach the target ball, because the smallest common step length h*
with which K - 1 steps reach it exceeds dt (the free-step-length NLP on the reference's own
transcription). On the benchmark episode (seed 0): K = 98, h* = 5.0455 ms."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ocp_envs  # noqa: F401  (registers the envs)
from baselines.manutec_r3 import episode_optimum as eo

ID = "ocp_envs/ManutecR3MinTime-v0"


@pytest.fixture(scope="module")
def episode():
    """The benchmark episode (the env's defaults, seed 0): start, target, dt, tol and the
    leaderboard's reference of it."""
    env = gym.make(ID)
    u = env.unwrapped
    _, info = env.reset(seed=0)
    q0, qT = np.asarray(info["q0"], float), np.asarray(info["q_target"], float)
    ref = eo.episode_references(ID, None, [0])[0]
    env.close()
    return u.dt, u.tol, q0, qT, float(info["payload"]), ref


def test_the_benchmark_episodes_98_steps_are_certified_by_the_free_step_length_bound(episode):
    dt, _, _, _, _, ref = episode
    assert ref.success, ref.message
    assert len(ref.controls) == 98 and ref.objective == pytest.approx(0.49, abs=1e-12)
    cert = ref.certificate
    assert isinstance(cert, eo.MinTimeCertificate)
    assert cert.converged and cert.holds and cert.steps == 97 and cert.K == 98
    assert cert.dt == dt and cert.margin == eo.MIN_TIME_CERTIFICATE_MARGIN
    # the bound: h* = 5.04553 ms, 0.9 % above dt (the margin asks 0.01 %)
    assert cert.h_star > dt * (1 + cert.margin)
    assert cert.h_star == pytest.approx(5.04553e-3, abs=2e-8)
    # both documented starts converge to the same local optimum
    assert len(cert.starts) == 2 and all(s.startswith("Solve_Succeeded") for s in cert.statuses)
    assert max(cert.h_starts) - min(cert.h_starts) <= 1e-9 * cert.h_star
    # cross-check with the search's free-time NLP (100 intervals, the tightened ball): two
    # independent solves of nearly the same problem, a fiftieth of a step apart at most
    assert cert.steps * cert.h_star == pytest.approx(cert.tf_free, abs=1e-4)
    assert cert.tf_free > cert.steps * dt
    assert "K - 1 = 97 steps cannot reach the target ball: h* = 5.0455" in cert.message
    assert cert.message in ref.message
    assert cert.as_dict()["K"] == 98 and cert.as_dict()["h_star"] == cert.h_star


def test_the_certificate_refuses_a_step_count_that_reaches(episode):
    """98 steps reach the ball (the reference): asked whether 98 steps are unreachable, the
    certificate must find h* <= dt and prove nothing."""
    dt, tol, q0, qT, payload, ref = episode
    cert = eo.min_time_certificate(98, dt, tol, q0, qT, payload, tf_free=ref.certificate.tf_free)
    assert cert.converged and not cert.holds
    assert cert.h_star <= dt
    assert 98 * cert.h_star == pytest.approx(cert.tf_free, abs=1e-4)  # the same motion again
    assert "K - 1 = 98 steps may reach" in cert.message and cert.message.endswith("no proof")
    # outside the NLP's final-time bounds (0.2 ... 1 s) the bound would be theirs: refused unsolved
    for steps in (1, 30, 250):
        c = eo.min_time_certificate(steps, dt, tol, q0, qT, payload)
        assert not c.converged and not c.holds and c.starts == () and "no proof" in c.message


def test_a_failed_certificate_leaves_the_reference_uncertified(episode, monkeypatch):
    """A certificate that does not converge: the leaderboard's reference is not a success and
    `ocp-envs solve` does not certify (the certificate is the failed check)."""
    from baselines.certified import solve_reference

    def failed(steps, dt, *args, **kwargs):
        return eo.MinTimeCertificate(
            steps, dt, float("nan"), 1e-4, ("zero voltages",), (float("nan"),),
            ("Restoration_Failed",), False, False, float("nan"), 0, 0.0,
            f"K - 1 = {steps} steps not excluded: test; no proof",
        )  # fmt: skip

    monkeypatch.setattr(eo, "min_time_certificate", failed)
    out = solve_reference(ID, time_limit=120)  # through episode_references
    assert not out.success and out.status.startswith("not certified: cross-check failed")
    assert "K - 1 = 97 steps not excluded" in out.status and "K - 1 certificate" in out.check
    # the episode's reference (its message is the run's) says why; the search is unchanged
    assert "not certified: K - 1 = 97 steps are not proved unreachable" in out.message
    assert len(out.controls) == 98 and out.replayed == pytest.approx(0.49, abs=1e-12)
