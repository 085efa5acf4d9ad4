"""Manutec r3 (docs/models/manutec_r3.md): closed form, Pinocchio and MuJoCo views, optima,
envs, controllers.

Reference numbers are from docs/models/manutec_r3.md §Reference values; every value checked
here is computed in the test.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering (before mujoco is imported)

import importlib.util
from pathlib import Path

import casadi as ca
import gymnasium as gym
import numpy as np
import pinocchio as pin
import pytest

import ocp_envs  # noqa: F401
from baselines import manutec_r3 as mr
from ocp_envs.plants.manutec_r3.mjcf import manutec_r3_mjcf, manutec_r3_mujoco, mujoco_mass_and_bias
from ocp_envs.plants.manutec_r3.model import (
    acceleration_function,
    closed_form_coefficients,
    coriolis_vector,
    forward_kinematics_np,
    gravity_vector,
    mass_matrix,
)
from ocp_envs.plants.manutec_r3.parameters import NOMINAL, START, TARGET, ManutecR3Parameters
from ocp_envs.plants.manutec_r3.pinocchio_model import (
    PinocchioDynamics,
    build_pinocchio_model,
    mass_and_bias,
    pinocchio_acceleration_function,
    rnea_sx,
)
from ocp_envs.plants.manutec_r3.tasks import (
    COLLISION_POINTS,
    COLLISION_RADIUS,
    REACH_EVAL_SEEDS,
    box_signed_distance_np,
    straight_line,
)

IDS = [f"ocp_envs/ManutecR3{k}-v0" for k in ("MinEnergy", "MinTime", "Reach", "Obstacle")]


def opti_anchor():
    """``opti_collocation`` of benchmarks/manutec_r3_opti.py (the benchmark's plain Opti
    collocation; ``benchmarks/`` is not a package)."""
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "manutec_r3_opti.py"
    spec = importlib.util.spec_from_file_location("manutec_r3_opti", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.opti_collocation


def closed_form_numeric(q, qd, m_L, prm=NOMINAL):
    """M, C qd + G of the closed form at numbers (through fresh CasADi symbols)."""
    qs, qds = ca.SX.sym("q", 3), ca.SX.sym("qd", 3)
    f = ca.Function(
        "mb",
        [qs, qds],
        [
            mass_matrix(qs, m_L, prm),
            coriolis_vector(qs, qds, m_L, prm) + gravity_vector(qs, m_L, prm),
        ],
    )
    M, b = f(q, qd)
    return np.array(M), np.array(b).ravel()


def models_md_closed_form(q, m_L):
    """The literal M and G of docs/models/manutec_r3.md §Dynamics (typed in, not the code)."""
    _, q2, q3 = q
    c = np.cos
    M11 = (
        31.846218
        - 9.7697062 * c(2 * q2)
        + 6.0903 * c(q3)
        - 6.0903 * c(2 * q2 + q3)
        - 3.8352406 * c(2 * q2 + 2 * q3)
        + m_L
        * (
            0.6052
            - 0.125 * c(2 * q2)
            + 0.49 * c(q3)
            - 0.49 * c(2 * q2 + q3)
            - 0.4802 * c(2 * q2 + 2 * q3)
        )
    )
    M12 = -3.29639 * c(q2) - 0.0110568 * c(q2 + q3)
    M13 = -0.0110568 * c(q2 + q3)
    M22 = 85.229894 + 12.1806 * c(q3) + m_L * (1.2104 + 0.98 * c(q3))
    M23 = 7.9484812 + 6.0903 * c(q3) + m_L * (0.9604 + 0.49 * c(q3))
    M33 = 12.550481 + 0.9604 * m_L
    G3 = -(119.49169 + 9.6138 * m_L) * np.sin(q2 + q3)
    G2 = -(409.39582 + 4.905 * m_L) * np.sin(q2) + G3
    M = np.array([[M11, M12, M13], [M12, M22, M23], [M13, M23, M33]])
    return M, np.array([0.0, G2, G3])


def run_episode(env, controller, seed=0):
    obs, _ = env.reset(seed=seed)
    controller.reset(seed)
    worst_path, total, steps = -np.inf, 0.0, 0
    while True:
        a, _ = controller.predict(obs)
        obs, r, term, trunc, info = env.step(a)
        total += r
        steps += 1
        path = max(v for k, v in info["constraints"].items() if not k.startswith("terminal:"))
        worst_path = max(worst_path, path)
        if term or trunc:
            return info, total, steps, worst_path, term


# ---- the three views of one parameter set -------------------------------------------------------
def test_closed_form_coefficients_from_parameters_match_models_md():
    k = closed_form_coefficients(NOMINAL)
    assert k["M11"] == pytest.approx((31.846218, -9.7697062, 6.0903, -6.0903, -3.8352406), abs=1e-6)
    assert k["M11_L"] == pytest.approx((0.6052, -0.125, 0.49, -0.49, -0.4802), abs=1e-12)
    assert k["M12"] == pytest.approx((-3.29639, -0.0110568), abs=1e-7)
    assert k["M22"] == pytest.approx((85.229894, 12.1806), abs=1e-6)
    assert k["M23"] == pytest.approx((7.9484812, 6.0903), abs=1e-7)
    assert k["M33"] == pytest.approx(12.550481, abs=1e-6)
    assert k["G2"] == pytest.approx((409.39582, 119.49169), abs=1e-5)
    assert k["G3_L"] == pytest.approx(9.6138, abs=1e-12)
    rng = np.random.default_rng(0)
    for m_L in (0.0, 15.0):
        for _ in range(5):
            q = rng.uniform(-2, 2, 3)
            M, b = closed_form_numeric(q, np.zeros(3), m_L)
            M_ref, G_ref = models_md_closed_form(q, m_L)
            assert np.abs(M - M_ref).max() < 1e-5
            assert np.abs(b - G_ref).max() < 1e-4


def rel_err(a, ref):
    """Largest deviation relative to the largest entry of ``ref``."""
    a, ref = np.asarray(a, dtype=float), np.asarray(ref, dtype=float)
    return float(np.abs(a - ref).max() / np.abs(ref).max())


def rnea_sx_numeric(prm):
    """M (column by column) and b = C qd + G of the CasADi SX RNEA over the Pinocchio model."""
    model = build_pinocchio_model(prm)
    q, v, z = ca.SX.sym("q", 3), ca.SX.sym("v", 3), ca.SX.zeros(3)
    cols = [rnea_sx(model, q, z, ca.SX(np.eye(3)[:, j]), gravity=False) for j in range(3)]
    f = ca.Function("mb", [q, v], [ca.horzcat(*cols), rnea_sx(model, q, v, z)])

    def mb(qn, vn):
        M, b = f(qn, vn)
        return np.array(M), np.array(b).ravel()

    return mb


def test_rotor_coupling_in_the_rigid_body_numbers():
    """The parameter table's rigid-body rotor representation: armatures J_m r_i^2 less J_m r3 on
    joints 2 and 3, J_m r3 more in arm 3's Ixx (x, the axis of joints 2 and 3), in both the
    compiled MuJoCo model and the Pinocchio model."""
    jm, (r1, r2, r3) = 1.3e-3, (-105.0, 210.0, 60.0)  # docs/models/manutec_r3.md §Parameters
    expected = [jm * r1**2, jm * r2**2 - jm * r3, jm * r3**2 - jm * r3]
    np.testing.assert_allclose(NOMINAL.armature, expected, rtol=1e-15)
    assert NOMINAL.rotor_coupling == pytest.approx(0.078, rel=1e-14)
    J3 = NOMINAL.body_inertia(3)
    assert J3[0, 0] == pytest.approx(5.41 + 0.078, rel=1e-15)
    np.testing.assert_array_equal(J3[1:, 1:], NOMINAL.inertia_matrix(3)[1:, 1:])
    np.testing.assert_array_equal(NOMINAL.body_inertia(2), NOMINAL.inertia_matrix(2))
    mj_m, _ = manutec_r3_mujoco()
    np.testing.assert_allclose(mj_m.dof_armature, expected, rtol=1e-15)
    # MuJoCo diagonalises fullinertia: its principal moments are those of the table's matrix
    np.testing.assert_allclose(np.sort(mj_m.body_inertia[3]), np.linalg.eigvalsh(J3), rtol=1e-12)
    pm = build_pinocchio_model()
    np.testing.assert_allclose(pm.armature, expected, rtol=1e-15)
    np.testing.assert_allclose(pm.inertias[3].inertia, J3, rtol=1e-15)
    # a gear ratio that would need a negative armature is refused
    with pytest.raises(ValueError, match="must not be negative"):
        ManutecR3Parameters(gear=(-105.0, 210.0, 0.5))


def test_mujoco_pinocchio_and_closed_form_agree_exactly():
    """M(q) and C(q, qd) qd + G(q) of the closed form (coefficients of §Dynamics, checked above),
    MuJoCo (mj_fullM, qfrc_bias), Pinocchio (crba, rnea at zero acceleration) and the CasADi SX
    RNEA over the Pinocchio model agree to 1e-12 relative on random states and payloads: the
    rotor-3 coupling J_m r3 in M23 (8e-4 of the largest entry of M, 1e-3 of M23) is represented
    exactly."""
    rng = np.random.default_rng(1)
    for m_L in (0.0, 7.5, 15.0):
        prm = NOMINAL.with_payload(m_L)
        mj_m, mj_d = manutec_r3_mujoco(prm)
        pm = build_pinocchio_model(prm)
        pd = pm.createData()
        sx = rnea_sx_numeric(prm)
        qm, vm = np.asarray(prm.q_max), np.asarray(prm.qd_max)
        for _ in range(10):
            q, v = rng.uniform(-qm, qm), rng.uniform(-vm, vm)
            M_cf, b_cf = closed_form_numeric(q, v, m_L)
            for name, (M, b) in (
                ("mujoco", mujoco_mass_and_bias(mj_m, mj_d, q, v)),
                ("pinocchio", mass_and_bias(pm, pd, q, v)),
                ("rnea_sx", sx(q, v)),
            ):
                assert rel_err(M, M_cf) < 1e-12, (name, m_L, rel_err(M, M_cf))
                assert rel_err(b, b_cf) < 1e-12, (name, m_L, rel_err(b, b_cf))
            # the gravity part alone (qd = 0) and the velocity part alone (no gravity)
            _, g_cf = closed_form_numeric(q, np.zeros(3), m_L)
            _, g_mj = mujoco_mass_and_bias(mj_m, mj_d, q, np.zeros(3))
            assert rel_err(g_mj, g_cf) < 1e-12
            c_pin = pin.nonLinearEffects(pm, pd, q, v) - pin.computeGeneralizedGravity(pm, pd, q)
            assert rel_err(c_pin, b_cf - g_cf) < 1e-12


def test_pinocchio_dynamics_for_casadi_sx_and_callback_with_aba_derivatives():
    rng = np.random.default_rng(2)
    pm = build_pinocchio_model()
    pd = pm.createData()
    f_sx = pinocchio_acceleration_function()
    f_cf = acceleration_function()
    fc = np.asarray(NOMINAL.Fc)
    for _ in range(10):
        q, v, u = rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3), rng.uniform(-7.5, 7.5, 3)
        aba = pin.aba(pm, pd, q, v, fc * u)
        assert np.abs(np.array(f_sx(q, v, u)).ravel() - aba).max() < 1e-10
        assert rel_err(aba, np.array(f_cf(q, v, u, 0.0)).ravel()) < 1e-12
    # the Callback: values by aba, Jacobian by computeABADerivatives, against the SX Jacobian
    n = 3
    cb = PinocchioDynamics(n=n)
    X, U = ca.MX.sym("X", 6, n), ca.MX.sym("U", 3, n)
    z = ca.vertcat(ca.vec(X), ca.vec(U))
    jac_cb = ca.Function("jc", [X, U], [ca.jacobian(ca.vec(cb(X, U)), z)])
    xs, us = ca.SX.sym("x", 6), ca.SX.sym("u", 3)
    rhs = ca.vertcat(xs[3:], f_sx(xs[:3], xs[3:], us))
    jac_sx = ca.Function("js", [xs, us], [ca.jacobian(rhs, ca.vertcat(xs, us))])
    x = rng.uniform(-1.5, 1.5, (6, n))
    u = rng.uniform(-7.5, 7.5, (3, n))
    J = np.array(jac_cb(x, u))
    for k in range(n):
        Jk = np.array(jac_sx(x[:, k], u[:, k]))
        rows = slice(6 * k, 6 * k + 6)
        assert np.abs(J[rows, 6 * k : 6 * k + 6] - Jk[:, :6]).max() < 1e-9
        cols_u = 6 * n + 3 * k
        assert np.abs(J[rows, cols_u : cols_u + 3] - Jk[:, 6:]).max() < 1e-9
        assert (
            np.abs(
                np.array(cb(x, u))[:, k]
                - np.array(ca.Function("r", [xs, us], [rhs])(x[:, k], u[:, k])).ravel()
            ).max()
            < 1e-10
        )


# ---- optima -------------------------------------------------------------------------------------
def test_closed_form_min_time_and_min_energy():
    res = mr.solve_min_time("closed", 100)
    sol = res.solution
    assert sol.success, sol.message
    assert sol.tf == pytest.approx(0.4952, abs=2e-4)
    # all three speed bounds active (at the collocation points)
    peak = np.abs(sol.x_points[:, 3:]).max(axis=0)
    assert np.all(peak > np.asarray(NOMINAL.qd_max) - 1e-5), peak
    assert np.all(peak < np.asarray(NOMINAL.qd_max) + 1e-5), peak
    assert np.allclose(sol.x[-1], [*TARGET, 0, 0, 0]) and np.allclose(sol.x[0], [*START, 0, 0, 0])
    en = mr.solve_min_energy("closed", 100)
    assert en.solution.success, en.solution.message
    assert en.objective == pytest.approx(20.405, abs=0.01)
    assert en.objective == pytest.approx(20.4058, abs=2e-4)  # §Reference values [V], N = 100
    # speed bounds inactive in the minimum-energy motion (§Reference values)
    assert np.all(
        np.abs(en.solution.x_points[:, 3:]).max(axis=0) < np.asarray(NOMINAL.qd_max) - 0.05
    )


def test_pinocchio_model_optima_equal_the_closed_form_optima():
    """The Pinocchio model (the MuJoCo robot, rotor-3 coupling in the armatures and arm 3's Ixx)
    has the closed form's dynamics, so its optima are the closed-form optima (NLP tolerance
    1e-9)."""
    t_cf = mr.solve_min_time("closed", 100).solution
    t_pin = mr.solve_min_time("pinocchio", 100).solution
    e_cf = mr.solve_min_energy("closed", 100).solution
    e_pin = mr.solve_min_energy("pinocchio", 100).solution
    assert all(s.success for s in (t_cf, t_pin, e_cf, e_pin))
    assert t_pin.tf == pytest.approx(0.4952, abs=2e-4)
    assert t_pin.tf == pytest.approx(t_cf.tf, rel=1e-9)
    assert e_pin.objective == pytest.approx(20.4058, abs=2e-4)  # §Reference values [V], N = 100
    assert e_pin.objective == pytest.approx(e_cf.objective, rel=1e-9)
    assert np.abs(e_pin.u - e_cf.u).max() < 1e-6
    # the Pinocchio Callback (pin.aba + computeABADerivatives) in a plain Opti collocation
    # finds the same optimum as the SX RNEA of the Pinocchio model
    cb = opti_anchor()("min_energy", 100, "pinocchio-callback")
    assert cb["success"]
    assert cb["objective"] == pytest.approx(e_pin.objective, abs=1e-5)


# ---- MuJoCo execution ---------------------------------------------------------------------------
def test_replay_of_the_literature_tasks_optimum_in_mujoco():
    """The literature task's optimum (exact rest at the target, docs/models/manutec_r3.md
    §Reference values) replayed open loop lands on the target; its return is -J, nothing
    hidden. (The env's certified J*, inside the target ball, is replayed in the env by
    tests/test_contract.py.)"""
    env = gym.make(IDS[0])
    env.reset(seed=0)
    # the closed-form optimum on the env's 5 ms grid, open loop: MuJoCo has the same dynamics,
    # so it lands on the target up to the integrator (RK4, 2.5 ms, vs Radau collocation)
    plan = mr.plan_for_env(env, "closed")
    assert plan.solution.success
    info, total, steps, worst, term = run_episode(env, mr.make_replay_controller(env, "closed"))
    assert term and steps == 106 and info["success"]
    assert info["distance"] < 1e-7
    assert info["objective"] == pytest.approx(plan.objective, rel=1e-8)
    assert info["objective"] == pytest.approx(20.4058, abs=2e-3)  # §Reference values [V], N = 100
    assert info["l1_violation"] == 0.0  # inside the target ball, no bound crossed
    assert total == pytest.approx(-info["objective"], abs=1e-9)
    assert worst <= 0
    # the optimum of the Pinocchio model: the same controls, the same landing
    env.reset(seed=0)
    info_pin, _, _, worst, _ = run_episode(env, mr.make_replay_controller(env, "pinocchio"))
    assert info_pin["distance"] < 1e-7 and worst <= 0
    assert info_pin["objective"] == pytest.approx(info["objective"], rel=1e-9)


def test_tracking_controller_meets_the_success_tolerance_with_bounds_respected():
    for env_id in (IDS[0], IDS[1]):
        env = gym.make(env_id)
        env.reset(seed=0)
        ctrl = mr.make_tracking_controller(env, "closed")  # plan on the closed form
        info, _, steps, worst, term = run_episode(env, ctrl)
        assert term and info["success"], (env_id, info["distance"])
        assert info["distance"] < 1e-3
        assert worst <= 0, (env_id, worst)
        if env_id == IDS[1]:
            assert steps == 100  # 0.5 s: tf* = 0.4952 s rounded up to the 5 ms grid


def test_reach_env_eval_set_and_tracking_with_payload():
    env = gym.make(IDS[2], payload=10.0)
    other = gym.make(IDS[2])
    draws = []
    for s in REACH_EVAL_SEEDS[:3]:
        _, i1 = env.reset(seed=s)
        _, i2 = other.reset(seed=s)
        assert np.array_equal(i1["q0"], i2["q0"]) and np.array_equal(i1["q_target"], i2["q_target"])
        assert np.all(np.abs(i1["q_target"]) <= 0.8 * np.asarray(NOMINAL.q_max))
        draws.append(i1["q_target"])
    assert not np.allclose(draws[0], draws[1])
    ctrl = mr.make_tracking_controller(env, "closed")
    info, _, steps, worst, term = run_episode(env, ctrl, seed=REACH_EVAL_SEEDS[0])
    assert term and steps == 300 and info["success"] and worst <= 0
    # open-loop replay of the Pinocchio-model optimum (planned per episode) lands as well
    replay = mr.make_replay_controller(env, "pinocchio")
    info, _, _, worst, _ = run_episode(env, replay, seed=REACH_EVAL_SEEDS[1])
    assert info["distance"] < 1e-4 and worst <= 0


def test_obstacle_straight_motion_collides_and_the_optimum_avoids_the_box():
    env = gym.make(IDS[3])
    box = env.unwrapped.box

    def clearance(q):
        elbow, tip = forward_kinematics_np(q)
        pts = np.array([(1 - s) * elbow + s * tip for s in COLLISION_POINTS])
        return float((box_signed_distance_np(pts, box) - COLLISION_RADIUS).min())

    assert min(clearance(q) for q in straight_line(START, TARGET)) < -0.05
    env.reset(seed=0)
    ctrl = mr.make_tracking_controller(env, "closed")
    sol = ctrl.reference
    assert min(clearance(x[:3]) for x in sol.x) > -1e-6
    info, _, _, worst, term = run_episode(env, ctrl)
    assert term and info["success"] and worst <= 1e-4
    assert info["objective"] > mr.solve_min_energy("closed", 160, horizon=0.8).objective


def test_mujoco_integration_converged():
    """The env's RK4 with 2.5 ms steps against 0.25 ms: the same motion to 1e-6 rad."""
    import mujoco

    u = np.array([[2.0, 3.0, -1.0], [-3.0, 1.0, 2.0]])
    finals = []
    for dt, sub in ((0.0025, 2), (0.00025, 20)):
        m = mujoco.MjModel.from_xml_string(manutec_r3_mjcf(timestep=dt))
        d = mujoco.MjData(m)
        d.qpos[:] = START
        for k in range(100):
            d.ctrl[:] = u[(k // 25) % 2]
            mujoco.mj_step(m, d, sub)
        finals.append(np.concatenate([d.qpos, d.qvel]))
    assert np.abs(finals[0] - finals[1]).max() < 1e-6


# ---- env contract -------------------------------------------------------------------------------
def test_env_constraints_match_the_problem_and_rewards_match_the_objective():
    env = gym.make(IDS[3])
    env.reset(seed=0)
    problem = env.unwrapped.problem
    rng = np.random.default_rng(3)
    for _ in range(20):
        obs, r, _, _, info = env.step(rng.uniform(-7.5, 7.5, 3))
        x = env.unwrapped.state
        g_path = np.array(problem.path_fun(x, np.zeros(3), [], problem.p, [])).ravel()
        g_term = np.array(problem.terminal_fun(x, problem.p)).ravel()
        names = problem.task.path_constraint_names
        got = [info["constraints"][n] for n in names]
        assert np.allclose(got, g_path, atol=1e-9)
        assert info["constraints"]["terminal:target_distance"] == pytest.approx(g_term[0], abs=1e-9)
        assert np.allclose(
            obs[:6], np.clip(x, env.observation_space.low[:6], env.observation_space.high[:6])
        )
        assert r <= 0


def test_rendered_frame_is_a_real_image():
    env = gym.make(IDS[3], render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    try:
        frame = env.render()
    except Exception as exc:  # only a missing GL backend may skip
        msg = str(exc)
        if "EGL" in msg or "gl" in msg.lower() or "display" in msg.lower():
            pytest.skip(f"no OpenGL (EGL) context available here: {msg}")
        raise
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 5 and len(np.unique(frame.reshape(-1, 3), axis=0)) > 20
    env.step(np.array([7.5, 7.5, 7.5]))
    for _ in range(20):
        env.step(np.array([7.5, 7.5, 7.5]))
    assert np.abs(env.render().astype(int) - frame.astype(int)).sum() > 0  # the robot moved
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"payload": 20.0}, "payload = 20.0"),
        ({"payload": -1}, "payload = -1"),
        ({"tol": 0.0}, "tol = 0.0"),
        ({"render_mode": "depth_array"}, "render_mode = 'depth_array'"),
        ({"width": 10000}, "width = 10000"),
        ({"payload_max": 99}, "payload_max = 99"),
        ({"random_payload": "yes"}, "random_payload = 'yes'"),
    ],
)
def test_bad_env_arguments_raise_value_error_naming_the_value(kwargs, needle):
    with pytest.raises(ValueError, match=needle.replace("(", r"\(").replace(".", r"\.")):
        gym.make(IDS[0], **kwargs)


def test_bad_inputs_elsewhere_raise_value_error():
    from ocp_envs.plants.manutec_r3.env import ManutecR3Env

    with pytest.raises(ValueError, match="render_mode = 'human'"):
        ManutecR3Env(render_mode="human")  # gym.make would wrap it in HumanRendering
    with pytest.raises(ValueError, match="task_name = 'fly'"):
        ManutecR3Env(task_name="fly")
    with pytest.raises(ValueError, match="dynamics = 'mujoco'"):
        mr.robot_model("mujoco")
    with pytest.raises(ValueError, match="task = 'fastest'"):
        mr.make_problem("fastest")
    with pytest.raises(ValueError, match=r"payload = 16"):
        NOMINAL.with_payload(16)
    with pytest.raises(ValueError, match=r"q0\[1\] = 2\.5"):
        mr.make_problem("min_energy", q0=(0.0, 2.5, 0.0))
    with pytest.raises(ValueError, match=r"speed_margin = 0\.5"):
        mr.make_problem("min_energy", speed_margin=0.5)


# ---- leaderboard: per-episode references and entries ---------------------------------------------
REFERENCE_VS_ENTRY_TOL = 1e-6
"""An entry may match the per-episode reference up to this [V^2 s] (solver tolerance 1e-9)."""


def test_payload_acceleration_function_equals_pinocchio_aba_for_any_payload():
    f = mr.payload_acceleration_function()
    rng = np.random.default_rng(3)
    for m in (0.0, 2.3, 15.0):
        model = build_pinocchio_model(NOMINAL.with_payload(m))
        data = model.createData()
        q, v, u = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3), rng.uniform(-7, 7, 3)
        a = pin.aba(model, data, q, v, np.asarray(NOMINAL.Fc) * u)
        np.testing.assert_allclose(np.array(f(q, v, u, m)).ravel(), a, atol=1e-10)


def test_episode_references_are_the_replayed_optimum_and_beat_the_entries():
    eid = IDS[0]  # MinEnergy, robust split: the payload of each episode is drawn by its seed
    kw = {"random_payload": True, "payload_max": 3.0}
    refs = mr.episode_references(eid, kw, [1000, 1001])
    assert set(refs) == {1000, 1001}
    env = gym.make(eid, **kw)
    payloads = []
    for seed, ref in refs.items():
        assert ref.seed == seed and ref.success, ref.message
        assert ref.controls.shape == (106, 3)
        assert np.all(np.abs(ref.controls) <= NOMINAL.u_max)
        _, info0 = env.reset(seed=seed)
        payloads.append(info0["payload"])
        info = None
        for u in ref.controls:
            _, _, term, _, info = env.step(u)
        assert term and info["success"]
        assert ref.objective == pytest.approx(info["objective"], abs=1e-12)
        assert ref.objective == pytest.approx(ref.solver_objective, rel=1e-6)
    assert payloads[0] != payloads[1]
    assert refs[1000].objective != pytest.approx(refs[1001].objective, rel=1e-3)
    # no controller of the robot does better on the same episode
    controllers = {
        "tracking": mr.make_tracking_controller,
        "replay-closed-form": lambda env: mr.make_replay_controller(env, dynamics="closed"),
    }
    for name, build in controllers.items():
        policy = build(env)
        assert isinstance(policy.name, str)
        info, _, _, _, _ = run_episode(env, policy, seed=1000)
        if name == "tracking":
            assert info["success"]
        if info["success"]:
            assert refs[1000].objective <= info["objective"] + REFERENCE_VS_ENTRY_TOL, name
    with pytest.raises(ValueError, match="seeds"):
        mr.episode_references(eid, kw, [])
    with pytest.raises(ValueError, match="not a Manutec r3 env"):
        mr.episode_references("ocp_envs/BatchReactor-v0", {}, [1000])


def test_reach_episode_references_differ_per_seed():
    eid = IDS[2]
    refs = mr.episode_references(eid, {}, [1000, 1001])
    env = gym.make(eid)
    for seed, ref in refs.items():
        assert ref.success, ref.message
        assert ref.controls.shape == (300, 3)
        _, info = env.reset(seed=seed)
        assert f"{info['payload']:.4g} kg" in ref.message
    assert not np.allclose(refs[1000].controls, refs[1001].controls)
    assert abs(refs[1000].objective - refs[1001].objective) > 1e-3


@pytest.mark.parametrize("eid", IDS)
def test_the_tolerance_argument_reaches_the_terminal_constraint(eid):
    """``tol`` is the task's target ball on every robot env: ``info["distance"]`` (from the
    terminal constraint's value) is the weighted distance itself."""
    env = gym.make(eid, tol=0.05)
    _, info = env.reset(seed=0)
    assert info["distance"] == pytest.approx(env.unwrapped.distance(), rel=1e-12)
    _, _, _, _, info = env.step(np.array([1.0, -2.0, 0.5]))
    assert info["distance"] == pytest.approx(env.unwrapped.distance(), rel=1e-12)


@pytest.mark.parametrize("payload", [0.0, 7.5])
def test_the_optimisers_rk4_map_is_mujocos_step(payload):
    """The certifier and NMPC optimise over ``env.unwrapped.simulator`` (the closed form by
    RK4, the env's substeps); MuJoCo steps the env with its own RK4 on the MJCF generated from
    the same parameter table: one control step of each from random states and voltages agree
    to rounding, so an optimum of the CasADi map is the optimum of the MuJoCo env."""
    env = gym.make(IDS[0])
    u = env.unwrapped
    m = u.problem.model
    x, v, p = ca.SX.sym("x", m.nx), ca.SX.sym("u", m.nu), ca.SX.sym("p", m.np)
    w, r = ca.SX(m.nw, 1), ca.SX(u.problem.nr, 1)
    xn, _ = u.simulator.transition(x, v, w, w, p, r, r)
    step = ca.Function("step", [x, v, p], [xn])
    pvec = u.problem.parameters.as_array().copy()
    pvec[m.parameter_names.index("m_L")] = payload
    rng = np.random.default_rng(7)
    lo, hi = m.control_bounds
    worst = 0.0
    for _ in range(10):
        x0 = np.concatenate([rng.uniform(-2.0, 2.0, 3), rng.uniform(-2.0, 2.0, 3)])
        volts = rng.uniform(lo, hi)
        u.physics.reset(x0, pvec)
        reached = np.empty(6)
        u.physics.step(volts, reached)
        ours = np.asarray(step(x0, volts, pvec)).ravel()
        worst = max(worst, float(np.max(np.abs(reached - ours) / (1.0 + np.abs(ours)))))
    assert worst < 1e-12, worst
