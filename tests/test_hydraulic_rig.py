"""The hydraulic test rig (docs/models/hydraulic_rig.md): model, simulator, envs, controllers.

Every number below is computed here: closed-loop rollouts in the envs, a tight-tolerance LSODA
reference solution, the EKF identification, the offline optimum.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import ocp_envs  # noqa: F401
from baselines.hydraulic_rig import (
    FeedforwardFeedback,
    IdentifyingPolicy,
    ProportionalLoop,
    TrackingNMPC,
    build_ff_fb,
    build_p_loop,
    build_p_loop_ekf_id,
    certified_optimum,
)
from ocp_envs.plants.hydraulic_rig.env import HydraulicRigEnv
from ocp_envs.plants.hydraulic_rig.model import hydraulic_rig_model
from ocp_envs.plants.hydraulic_rig.tasks import EVALUATION_RECORDS, evaluation_record, sine_task
from ocp_envs.registry import env_ids

SINE = "ocp_envs/HydraulicRigSine-v0"
SEISMIC = "ocp_envs/HydraulicRigSeismic-v0"
A = 0.05  # m, the default sine amplitude
LITERATURE = {"duration": 5.0}  # the seed's 5 s run (the default is the scored 1 s period)
T_TRANSIENT = 2.0  # s: "after the transient" = the last 3 of the 5 periods


def rollout(env, policy, seed=0):
    """Closed loop; returns the true states (after each step), references, actions, last info."""
    obs, _ = env.reset(seed=seed)
    policy.reset(seed)
    xs, refs, us, infos = [], [], [], []
    while True:
        u, _ = policy.predict(obs)
        us.append(np.asarray(u, dtype=float).ravel())
        obs, _, term, trunc, info = env.step(u)
        xs.append(env.unwrapped.state)
        refs.append(info["reference"])
        infos.append(info)
        if term or trunc:
            break
    return np.array(xs), np.array(refs), np.array(us), infos


def steady(xs, refs):
    t = 1e-3 * np.arange(1, len(refs) + 1)
    sel = t >= T_TRANSIENT
    e = xs[sel, 0] - refs[sel]
    return {
        "rms_mm": 1e3 * np.sqrt(np.mean(e**2)),
        "max_mm": 1e3 * np.max(np.abs(e)),
        "amplitude_ratio": (xs[sel, 0].max() - xs[sel, 0].min()) / (2 * A),
        "max_speed": np.max(np.abs(xs[sel, 1])),
    }


def assert_bounds(xs, us, infos):
    assert np.all(np.abs(xs[:, 0]) <= 0.2)
    assert np.all(np.abs(us) <= 10.0)
    assert max(i["violation"] for i in infos) == 0.0
    assert max(i["action_violation"] for i in infos) == 0.0


@pytest.fixture(scope="module")
def sine_runs():
    """P-loop (with the EKF identification on it), FF+FB and NMPC on the seed's 5 s sine."""
    env = gym.make(SINE, **LITERATURE)
    ident = IdentifyingPolicy(ProportionalLoop())
    out = {"p": rollout(env, ident), "ident": ident}
    out["ff"] = rollout(env, build_ff_fb(env))
    nmpc = TrackingNMPC(jit=False)
    out["nmpc"] = rollout(env, nmpc)
    out["nmpc_ctrl"] = nmpc
    return out


def test_registered():
    assert SINE in env_ids() and SEISMIC in env_ids()
    for env_id in (SINE, SEISMIC):
        env = gym.make(env_id, duration=2.0)
        obs, info = env.reset(seed=0)
        assert obs.shape == env.observation_space.shape == (25,)
        assert info["reference"] == 0.0
        assert "Action Space" in type(env.unwrapped).__doc__


def test_controllers_run_in_the_leaderboard_harness():
    from leaderboards.evaluate import run_episode

    env = gym.make(SEISMIC, duration=2.0)
    for pol in (build_p_loop_ekf_id(env), build_ff_fb(env), TrackingNMPC(jit=False)):
        ep = run_episode(env, pol, seed=1000)
        assert ep.steps == 2000 and ep.max_violation == 0.0
        assert ep.episode_return == pytest.approx(-ep.objective, rel=1e-9)


def test_p_loop_reproduces_models_md(sine_runs):
    xs, refs, us, infos = sine_runs["p"]
    s = steady(xs, refs)
    print(f"P-loop on the sine: {s}")
    assert s["amplitude_ratio"] == pytest.approx(0.966, abs=0.01)
    assert s["max_mm"] == pytest.approx(8.5, abs=0.5)
    assert s["max_speed"] == pytest.approx(0.31, abs=0.02)  # §Reference values: 0.31 m/s
    # §Reference values: 43 kN, the peak of the whole run (the pressure spike at breakaway)
    max_force_kN = 0.0125 * 1e3 * np.max(np.abs(xs[:, 2]))
    assert max_force_kN == pytest.approx(43.0, abs=3.0)
    assert_bounds(xs, us, infos)
    # info carries the episode metrics (whole episode, transient included)
    e = 1e3 * (xs[:, 0] - refs)
    assert infos[-1]["rms_error_mm"] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-9)
    assert infos[-1]["max_error_mm"] == pytest.approx(np.max(np.abs(e)), rel=1e-9)


def test_ekf_identifies_first_order_model(sine_runs):
    ident = sine_runs["ident"].identifier
    k, tau = ident.estimate
    xs, refs, _, _ = sine_runs["p"]
    r = np.concatenate([[0.0], refs])  # r_k at t_k (r_0 = 0)
    y = np.concatenate([[0.0], xs[:, 0]])
    err = ident.model_error(r, y, start=int(T_TRANSIENT / 1e-3))
    innov = 1e3 * np.sqrt(np.mean(np.square(ident.innovations[2000:])))
    print(
        f"EKF identification: k = {k:.4f}, tau = {1e3 * tau:.2f} ms; identification error: "
        f"output-error RMS {1e3 * err:.3f} mm, innovation RMS {innov:.4f} mm"
    )
    assert k == pytest.approx(1.00, abs=0.03)
    assert 0.027 <= tau <= 0.031
    assert err < 1e-3  # the first-order model reproduces the loop to < 1 mm RMS
    hist = np.array(ident.history)
    assert np.ptp(hist[-1000:, 1]) < 1e-3  # converged: tau moves < 1 ms over the last second


def test_ff_fb_and_nmpc_beat_the_p_loop(sine_runs):
    s = {k: steady(*sine_runs[k][:2]) for k in ("p", "ff", "nmpc")}
    J = {k: sine_runs[k][3][-1]["objective"] for k in ("p", "ff", "nmpc")}
    print({k: (round(s[k]["rms_mm"], 4), round(s[k]["max_mm"], 4), J[k]) for k in s})
    assert s["ff"]["rms_mm"] * 5 <= s["p"]["rms_mm"]
    assert s["nmpc"]["rms_mm"] < s["ff"]["rms_mm"]
    assert s["nmpc"]["max_mm"] < s["ff"]["max_mm"]
    assert J["nmpc"] < J["ff"] < J["p"]
    for k in ("p", "ff", "nmpc"):
        xs, _, us, infos = sine_runs[k]
        assert_bounds(xs, us, infos)
    # rewards are -dJ: the return is -J
    env = gym.make(SINE, duration=0.3)
    obs, _ = env.reset(seed=0)
    ctrl, ret = ProportionalLoop(), 0.0
    while True:
        obs, rew, term, _, info = env.step(ctrl.predict(obs)[0])
        ret += rew
        if term:
            break
    assert ret == pytest.approx(-info["objective"], rel=1e-12)


def test_nmpc_timing_is_recorded(sine_runs):
    ctrl = sine_runs["nmpc_ctrl"]
    assert len(ctrl.solve_times) == 5000
    assert np.all(np.isfinite(ctrl.costs))


def test_seismic_record_with_specimen():
    env = gym.make(SEISMIC, duration=3.0, record=1)
    J = {}
    for name, pol in (
        ("p", build_p_loop(env)),
        ("ff", build_ff_fb(env)),
        ("nmpc", TrackingNMPC(jit=False)),
    ):
        xs, _, us, infos = rollout(env, pol)
        assert_bounds(xs, us, infos)
        assert np.max(np.abs(xs[:, 5])) > 0.5  # the specimen yields (hysteresis is active)
        J[name] = (infos[-1]["objective"], infos[-1]["rms_error_mm"])
    print(f"seismic record 1 (3 s): {J}")
    assert J["nmpc"][0] < J["ff"][0] < J["p"][0]
    assert J["nmpc"][1] < 0.2 * J["p"][1]


def test_nmpc_output_feedback_on_noisy_perturbed_rig():
    env = gym.make(SINE, duration=2.0, measurement_noise=1.0, parameter_perturbation=0.1)
    res = {}
    for name, pol in (
        ("p", ProportionalLoop()),
        ("nmpc", TrackingNMPC(measurement_noise=1.0, jit=False)),
    ):
        xs, refs, us, infos = rollout(env, pol, seed=3)
        res[name] = 1e3 * np.sqrt(np.mean((xs[1000:, 0] - refs[1000:]) ** 2))
        assert_bounds(xs, us, infos)
    print(f"noisy, perturbed (seed 3): RMS error after 1 s, mm: {res}")
    assert res["nmpc"] < 0.1 * res["p"]


def test_bounds_of_the_action_are_respected_when_saturating():
    """A large step-like demand saturates the NMPC and FF+FB at exactly +-10 V."""
    env = gym.make(SINE, amplitude=0.15, frequency=2.0, duration=0.3)
    for pol in (build_ff_fb(env), TrackingNMPC(horizon=10, jit=False)):
        xs, _, us, infos = rollout(env, pol)
        assert np.max(np.abs(us)) == pytest.approx(10.0)
        assert_bounds(xs, us, infos)


def test_smoothed_and_exact_models_agree():
    """Documented tolerance: closed-loop positions within 0.1 mm over the 5 s sine (the P-loop's
    error is 8.5 mm), episode metrics within 0.02 mm."""
    env = gym.make(SINE, **LITERATURE)
    ms = hydraulic_rig_model(smooth=True)
    env_s = HydraulicRigEnv(ms, sine_task(ms, **LITERATURE), 20)
    for pol in (ProportionalLoop(), build_ff_fb(env)):
        xa, _, _, ia = rollout(env, pol)
        xb, _, _, ib = rollout(env_s, pol)
        dy = np.max(np.abs(xa[:, 0] - xb[:, 0]))
        print(f"{pol.name}: max |y_exact - y_smooth| = {1e3 * dy:.4f} mm")
        assert dy < 1e-4
        assert abs(ia[-1]["rms_error_mm"] - ib[-1]["rms_error_mm"]) < 0.02
        assert abs(ia[-1]["max_error_mm"] - ib[-1]["max_error_mm"]) < 0.02


@pytest.mark.parametrize("env_id", [SINE, SEISMIC])
def test_integrator_against_tight_reference_solution(env_id):
    """RK4 with 4 substeps per 1 ms vs LSODA at rtol 1e-10 on the exact model, the P-loop's
    controls replayed (breakaway from stiction at the start, friction reversals, valve dead
    zone); every control interval integrated separately with the control held."""
    T = 0.3
    env = gym.make(env_id, duration=2.0)
    _, _, us, _ = rollout(env, ProportionalLoop())
    n = round(T / 1e-3)
    m, p = env.unwrapped.problem.model, env.unwrapped.problem.p
    f = m.f

    def rhs(t, x, u):
        return np.array(f(x, u, [], p)).ravel()

    x = np.zeros(m.nx)
    ref = [x]
    for k in range(n):
        sol = solve_ivp(rhs, (0, 1e-3), x, "LSODA", rtol=1e-10, atol=1e-13, args=(us[k],))
        x = sol.y[:, -1]
        ref.append(x)
    ref = np.array(ref)
    errs = {}
    for sub in (1, 4):
        e = gym.make(env_id, duration=2.0, substeps=sub)
        e.reset(seed=0)
        xs = [e.unwrapped.state]
        for k in range(n):
            e.step(us[k])
            xs.append(e.unwrapped.state)
        xs = np.array(xs)
        errs[sub] = (np.max(np.abs(xs[:, 0] - ref[:, 0])), np.max(np.abs(xs[:, 2] - ref[:, 2])))
    print(f"{env_id}: max |y - y_ref| [m], |P - P_ref| [MPa] by substeps: {errs}")
    assert errs[4][0] < 1e-7 and errs[4][1] < 1e-3
    assert errs[4][0] < errs[1][0]


def test_certified_optimum_is_below_every_controller():
    env = gym.make(SINE, duration=0.2)
    opt = certified_optimum(env)
    print(f"certified optimum (0.2 s): {opt}")
    assert opt.success
    assert opt.replayed == pytest.approx(opt.objective, rel=1e-7)
    for pol in (ProportionalLoop(), build_ff_fb(env), TrackingNMPC(jit=False)):
        _, _, _, infos = rollout(env, pol)
        assert opt.replayed < infos[-1]["objective"]


@pytest.mark.parametrize("env_id", [SINE, "ocp_envs/HydraulicRigSine10ms-v0"])
def test_the_registrys_certified_value_is_the_default_episodes_optimum(env_id):
    """``ocp-envs list``, the README, the docstring and docs/models/hydraulic_rig.md state one
    J* for the default 1 s sine (1 ms control, and each action held 10 ms; the configuration the
    leaderboard scores): the episode NLP's optimum on the env's own map, replayed in the env
    (its objective is the replayed one)."""
    from baselines.hydraulic_rig import episode_references
    from ocp_envs.registry import get_info

    ref = episode_references(env_id, {}, [1000], jit=False)[1000]
    assert ref.success, ref.message
    assert ref.objective == pytest.approx(get_info(env_id).certified, rel=1e-9)


def test_seismic_records_stay_within_limits():
    for i in EVALUATION_RECORDS:
        d = evaluation_record(i, 10.0, 0.1, 0.5)
        v = np.gradient(d, 1e-3)
        a = np.gradient(v, 1e-3)
        assert np.max(np.abs(d)) <= 0.1 + 1e-12
        assert np.max(np.abs(v)) <= 0.5 + 1e-9
        assert np.max(np.abs(a)) <= 9.81 + 1e-6
        assert d[0] == 0.0 and abs(d[-1]) < 1e-12 and abs(v[0]) < 1e-3
    # fixed: the same record every episode and every time (the 10 s records, duration=10.0)
    env = gym.make(SEISMIC, record=3, duration=10.0)
    env.reset(seed=0)
    r0 = env.unwrapped.reference_grid
    env.reset(seed=1)
    np.testing.assert_array_equal(r0, env.unwrapped.reference_grid)
    np.testing.assert_array_equal(r0[:10001], evaluation_record(3, 10.0, 0.1, 0.5))


@pytest.mark.parametrize(
    ("env_id", "kwargs", "needle"),
    [
        (SINE, {"amplitude": 0.3}, "amplitude = 0.3"),
        (SINE, {"frequency": -1.0}, "frequency = -1.0"),
        (SINE, {"amplitude": 0.2, "frequency": 5.0}, "maximum speed"),
        (SINE, {"duration": 0.0}, "duration = 0.0"),
        (SINE, {"duration": 1.0005}, "whole number of 1 ms"),
        (SINE, {"preview_steps": -1}, "preview_steps = -1"),
        (SINE, {"measurement_noise": -1.0}, "measurement_noise = -1.0"),
        (SINE, {"parameter_perturbation": 0.7}, "parameter_perturbation = 0.7"),
        (SINE, {"substeps": 0}, "substeps = 0"),
        (SEISMIC, {"record": 10}, "record = 10"),
        (SEISMIC, {"peak_displacement": 0.3}, "peak_displacement = 0.3"),
        (SEISMIC, {"peak_velocity": 3.0}, "peak_velocity = 3.0"),
        (SEISMIC, {"duration": 1.0}, "duration = 1.0"),
        (SEISMIC, {"specimen": "yes"}, "specimen = 'yes'"),
    ],
)
def test_bad_arguments(env_id, kwargs, needle):
    with pytest.raises(ValueError, match=needle.replace("(", r"\(").replace(".", r"\.")):
        gym.make(env_id, **kwargs)


def test_controller_arguments_are_checked():
    env = gym.make(SINE, duration=0.1, preview_steps=5)
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="preview_steps >= 10"):
        FeedforwardFeedback().predict(obs)
    with pytest.raises(ValueError, match="preview_steps >= 20"):
        TrackingNMPC(jit=False).predict(obs)
    with pytest.raises(ValueError, match="horizon = 0"):
        TrackingNMPC(horizon=0)
    with pytest.raises(ValueError, match="max_steps = 2000"):
        certified_optimum(gym.make(SINE, **LITERATURE))
    with pytest.raises(ValueError, match="gain = -1"):
        ProportionalLoop(gain=-1)
    with pytest.raises(ValueError, match="parameter 'm'"):
        FeedforwardFeedback({"m": -1.0})
    with pytest.raises(ValueError, match="parameter 'm'"):
        TrackingNMPC({"m": -1.0}, jit=False)


# ---- leaderboard interface: per-episode references, kwargs, entries --------------------------
SHORT = {"duration": 0.2}
ROBUST = {"parameter_perturbation": 0.1, "measurement_noise": 1.0}


@pytest.fixture(scope="module")
def short_refs():
    """Per-episode references of the 0.2 s sine, nominal (seeds 3, 4: one episode) and robust
    split (seeds 3, 4, 5), on CasADi's virtual machine (no compilation in the tests)."""
    from baselines.hydraulic_rig import episode_references

    return {
        "nominal": episode_references(SINE, SHORT, [3, 4], jit=False),
        "robust": episode_references(SINE, {**SHORT, **ROBUST}, [3, 4, 5], jit=False),
    }


def test_episode_references_are_replayed_optima_below_every_entry(short_refs):
    from baselines.certified import replay
    from baselines.hydraulic_rig import build_ff_fb, build_nmpc, build_p_loop, build_p_loop_ekf_id
    from leaderboards.evaluate import run_episode

    controllers = {
        "p-loop": build_p_loop,
        "p-loop-ekf-id": build_p_loop_ekf_id,
        "ff-fb": build_ff_fb,
        "nmpc": build_nmpc,
    }

    assert sorted(short_refs["nominal"]) == [3, 4] and sorted(short_refs["robust"]) == [3, 4, 5]
    for split, kw in (("nominal", SHORT), ("robust", {**SHORT, **ROBUST})):
        env = gym.make(SINE, **kw)
        for seed, ref in short_refs[split].items():
            print(f"{split} seed {seed}: J* = {ref.objective:.8g} ({ref.message})")
            assert ref.success and ref.seed == seed
            assert ref.controls.shape == (200, 1) and np.all(np.abs(ref.controls) <= 10.0)
            assert ref.objective == pytest.approx(replay(env, ref.controls, seed), rel=1e-12)
            assert ref.objective == pytest.approx(ref.solver_objective, rel=1e-6)
            if seed == 5:
                continue
            for name, build in controllers.items():
                ep = run_episode(env, build(env), seed=seed)
                print(f"  {name}: J = {ep.objective:.6g}")
                assert ref.objective < ep.objective, name


def test_robust_references_differ_per_seed_and_ignore_measurement_noise(short_refs):
    from baselines.certified import replay

    refs = short_refs["robust"]
    js = [r.objective for r in refs.values()]
    assert len({round(j, 12) for j in js}) == 3  # each perturbed plant has its own optimum
    # the same perturbed plants without sensor noise: the open-loop objective is the same
    quiet = gym.make(SINE, **SHORT, parameter_perturbation=0.1)
    for seed, r in refs.items():
        assert r.success
        assert replay(quiet, r.controls, seed) == pytest.approx(r.objective, rel=1e-12)
    nominal = short_refs["nominal"]
    assert nominal[3].objective == nominal[4].objective  # the nominal sine: one episode
    assert nominal[3].objective not in js


def test_episode_nlp_is_built_once_per_structure():
    from baselines.hydraulic_rig import EpisodeNLP, episode_references

    kw = {"duration": 0.05}
    b0 = EpisodeNLP.builds
    episode_references(SINE, kw, [0], jit=False)
    assert EpisodeNLP.builds == b0 + 1
    episode_references(SINE, {**kw, **ROBUST}, [0, 1], jit=False)  # same structure: reused
    episode_references(SINE, {**kw, "amplitude": 0.03}, [0], jit=False)
    assert EpisodeNLP.builds == b0 + 1
    episode_references(SINE, {"duration": 0.04}, [0], jit=False)  # another length: new NLP
    assert EpisodeNLP.builds == b0 + 2


def test_bad_reference_inputs_are_clear_errors():
    from baselines.hydraulic_rig import episode_references

    for seeds, needle in (([], "non-empty"), ("12", "non-empty"), ([-1], "seed = -1")):
        with pytest.raises(ValueError, match=needle):
            episode_references(SINE, SHORT, seeds, jit=False)
    with pytest.raises(ValueError, match="hydraulic rig"):
        episode_references("ocp_envs/BatchReactor-v0", {}, [0], jit=False)
    with pytest.raises(ValueError, match="unknown env id"):
        episode_references("ocp_envs/Nope-v0", {}, [0], jit=False)
    with pytest.raises(ValueError, match="mapping"):
        episode_references(SINE, [("duration", 0.2)], [0], jit=False)


# ---- the generic pieces the rig's controllers use --------------------------------------------
def test_box_qp_meets_the_kkt_conditions_and_checks_its_arguments():
    from baselines.qp import box_qp

    rng = np.random.default_rng(0)
    A = rng.standard_normal((6, 6))
    H = A @ A.T + 0.1 * np.eye(6)
    g = 5 * rng.standard_normal(6)
    lo, hi = -np.ones(6), np.ones(6)
    d = box_qp(H, g, lo, hi)
    grad = H @ d + g
    assert np.all((d >= lo) & (d <= hi))
    free = (d > lo + 1e-9) & (d < hi - 1e-9)
    assert np.allclose(grad[free], 0.0, atol=1e-9) and not free.all()  # some bounds active
    assert np.all(grad[d <= lo + 1e-9] >= -1e-9) and np.all(grad[d >= hi - 1e-9] <= 1e-9)
    free_d = box_qp(H, g, np.full(6, -np.inf), np.full(6, np.inf))
    assert np.allclose(free_d, np.linalg.solve(H, -g), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="at indices \\[2\\]"):
        box_qp(H, g, lo, np.where(np.arange(6) == 2, -2.0, 1.0))
    with pytest.raises(ValueError, match="at indices \\[0\\]"):
        box_qp(H, g, np.where(np.arange(6) == 0, np.inf, -1.0), np.full(6, np.inf))
    with pytest.raises(ValueError, match="H \\(5, 5\\)"):
        box_qp(H[:5, :5], g, lo, hi)
    with pytest.raises(ValueError, match="must be finite"):
        box_qp(H, np.full(6, np.nan), lo, hi)


def test_compiled_library_arguments_and_no_jit():
    import casadi as ca

    from ocp_envs.core.compiled import compiled_external, compiled_library

    f = ca.Function("twice", [x := ca.SX.sym("x")], [2 * x])
    assert compiled_external(f, jit=False) is None
    with pytest.raises(ValueError, match="jit = 'yes'"):
        compiled_external(f, jit="yes")
    with pytest.raises(ValueError, match="name = 'a b'"):
        compiled_library("a b", "k1", lambda: [f], str)
    with pytest.raises(ValueError, match="key = ''"):
        compiled_library("twice", "", lambda: [f], str)


def test_forward_euler_simulator_is_one_euler_step():
    import casadi as ca

    from baselines.hydraulic_rig import first_order_model
    from ocp_envs.core.simulator import ForwardEulerSimulator

    m = first_order_model()
    sim = ForwardEulerSimulator(m, 0.01)
    L = ca.Function("L", [m.x, m.u, ca.SX(0, 1), m.p, ca.SX(0, 1)], [m.x**2])
    F = sim.function(L)
    xn, q = F(0.5, 0.2, ca.DM(0, 1), ca.DM(0, 1), [2.0, 0.1], ca.DM(0, 1), ca.DM(0, 1))
    assert float(xn) == pytest.approx(0.5 + 0.01 * (2.0 * 0.2 - 0.5) / 0.1, rel=1e-15)
    assert float(q) == pytest.approx(0.01 * 0.25, rel=1e-15)
