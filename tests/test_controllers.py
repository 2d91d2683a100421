"""Controllers against closed forms, finite differences and the core's independent formulations."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn
from mm_dyn.controllers import (
    Circle,
    ComputedTorqueController,
    Constant,
    ControlLawNotApplicableError,
    FrameInPlatform,
    FramePosition,
    JointPosition,
    LinearizingDecouplingController,
    Oscillation,
    OutputMap,
    ParameterUncertainty,
    PlatformPoint,
    Ramp,
    SlidingModeController,
    SmoothStart,
    Stack,
    StraightLine,
    TwoStepController,
    arm_target,
)
from mm_dyn.controllers._model import ReferenceDynamics, dynamic_parameters, variant_matrices
from mm_dyn.exceptions import (
    FrameNotFoundError,
    InvalidArgumentError,
    JointNotFoundError,
    MmDynError,
    ModelVariantError,
    ShapeError,
    SingularConfigurationError,
)

from .conftest import make_robot


def eq32(e0, edot0, lam, t):
    """Closed-form solution of e'' + 2λe' + λ²e = 0 (Eq. 32), per coordinate; t (N,) -> (N, d)."""
    t = np.asarray(t)[:, None]
    return (e0 + (edot0 + lam * e0) * t) * np.exp(-lam * t)


def omni_reference(robot, rng):
    """A reference of q[independent_indices] for an omnidirectional robot: line, heading ramp, joint motions."""
    n_arm = robot.nv - 3
    arm = [Oscillation(0.2 * rng.normal(), 0.1, 0.3 + 0.1 * i, phase=i) for i in range(n_arm)]
    return Stack([StraightLine([0.1, -0.2], [0.1, 0.05]), Ramp(0.1, np.deg2rad(1.0)), *arm])


# -- computed torque (Eq. 29-32) ---------------------------------------------------------------
@pytest.mark.parametrize(("name", "t_final"), [("omni_3dof", 2.0), ("omni_ur5", 1.5)])
def test_computed_torque_on_the_true_model_follows_eq32(name, t_final):
    robot = make_robot(name)  # with its friction; the plant is the controller's robot
    rng = np.random.default_rng(11)
    ref = omni_reference(robot, rng)
    lam = 3.0
    ctrl = ComputedTorqueController(robot, ref, lam)
    idx = robot.independent_indices
    q0 = robot.random_configuration(rng, base_range=0.2)
    q0[idx] = ref.position(0.0) + 0.05 * rng.normal(size=robot.nv)
    v0 = ref.velocity(0.0) + 0.1 * rng.normal(size=robot.nv)
    traj = mm_dyn.simulate(robot, ctrl, q0, v0, t_final, 1e-3)
    e = traj.q[:, idx] - ref.position(traj.t)
    e0, edot0 = q0[idx] - ref.position(0.0), v0 - ref.velocity(0.0)
    assert np.abs(e - eq32(e0, edot0, lam, traj.t)).max() < 1e-6
    assert np.abs(e0).max() > 1e-3  # the test starts off the reference


def test_computed_torque_with_a_wrong_model_does_not_follow_eq32():
    plant, est = make_robot("omni_3dof_real"), make_robot("omni_3dof")
    ref = Constant([0.0, 0.0, 0.0, 0.0, 0.4, -0.8])
    ctrl = ComputedTorqueController(est, ref, 3.0)
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    traj = mm_dyn.simulate(plant, ctrl, q0, np.zeros(6), 0.5, 2e-3)
    # heavier links sag under the estimated gravity compensation
    assert np.abs(traj.q[-1, est.independent_indices] - ref.position(0.0)).max() > 1e-2


def test_computed_torque_rejects_a_nonholonomic_platform():
    robot = make_robot("planar_2dof")
    with pytest.raises(ControlLawNotApplicableError, match="nonholonomic"):
        ComputedTorqueController(robot, Constant(np.zeros(robot.nv)), 2.0)
    with pytest.raises(ControlLawNotApplicableError):
        SlidingModeController(robot, Constant(np.zeros(robot.nv)), 2.0, gain=1.0)


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"lam": [1.0, 2.0]}, ShapeError),
        ({"lam": -1.0}, InvalidArgumentError),
        ({"lam": np.ones((6, 6))}, InvalidArgumentError),
        ({"lam": np.triu(np.ones((6, 6)))}, InvalidArgumentError),
        ({"lam": [1, 1, 1, 1, 1, np.nan]}, MmDynError),
        ({"model": "rigid"}, ModelVariantError),
        ({"reference": Constant(np.zeros(5))}, ShapeError),
    ],
)
def test_computed_torque_bad_input(kwargs, error):
    robot = make_robot("omni_3dof")
    args = {"reference": Constant(np.zeros(6)), "lam": 2.0, **kwargs}
    model = args.pop("model", "full")
    with pytest.raises(error) as info:
        ComputedTorqueController(robot, args["reference"], args["lam"], model=model)
    assert isinstance(info.value, MmDynError)


# -- outputs -----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "tiago", "omni_ur5"])
def test_output_jacobian_and_drift_match_finite_differences(name):
    robot = make_robot(name)
    rng = np.random.default_rng(4)
    om = OutputMap(
        robot,
        [
            FramePosition(axes="xyz"),
            PlatformPoint((0.3, -0.2, 0.1), "xyz"),
            FrameInPlatform(axes="xyz"),
            JointPosition(robot.coordinate_names[4]),
            JointPosition("platform_yaw"),
        ],
    )
    q = robot.random_configuration(rng)
    qdot = robot.qdot(q, rng.normal(size=robot.nv))
    terms = om.evaluate(q, qdot)
    h = 1e-6
    H_fd = np.column_stack([(om.value(q + h * e) - om.value(q - h * e)) / (2 * h) for e in np.eye(robot.n)])
    assert np.abs(H_fd - terms.H).max() < 1e-8
    h2 = 1e-4  # d²/ds² y(q + s q') at s = 0 is Ḣ q'
    drift_fd = (om.value(q + h2 * qdot) - 2 * om.value(q) + om.value(q - h2 * qdot)) / h2**2
    assert np.abs(drift_fd - terms.drift).max() < 1e-5 * (1 + np.abs(terms.drift).max())
    # independent values: world position and position in the platform frame from the core
    np.testing.assert_allclose(terms.y[:3], robot.end_effector_position(q), atol=1e-12)
    np.testing.assert_allclose(terms.y[6:9], robot.frame_position_in_platform(q), atol=1e-12)
    T = robot.transform_platform_to_world(q)
    np.testing.assert_allclose(terms.y[3:6], T[:3, :3] @ [0.3, -0.2, 0.1] + T[:3, 3], atol=1e-12)


def test_outputs_with_unknown_names_raise():
    robot = make_robot("planar_2dof")
    with pytest.raises(FrameNotFoundError):
        OutputMap(robot, [FramePosition("no_such_frame")])
    with pytest.raises(FrameNotFoundError):
        OutputMap(robot, [FrameInPlatform("gripper")])
    with pytest.raises(JointNotFoundError):
        OutputMap(robot, [JointPosition("elbow")])
    with pytest.raises(InvalidArgumentError):
        FramePosition(axes="xw")
    with pytest.raises(ShapeError):
        PlatformPoint((1.0, 2.0, 3.0, 4.0))
    with pytest.raises(InvalidArgumentError):
        OutputMap(robot, ["tool"])


# -- linearizing-decoupling (Eq. 33-38) --------------------------------------------------------
def omni_outputs():
    return [FramePosition(axes="xyz"), PlatformPoint((0.2, 0.1)), JointPosition("platform_yaw")]


def test_decoupling_terms_give_the_second_derivative_of_the_outputs():
    """y'' = c* + M* τ (Eq. 35-36) against the core's constrained acceleration q'' = F v' + F'v."""
    robot = make_robot("omni_3dof")
    ctrl = LinearizingDecouplingController(robot, omni_outputs(), w=np.zeros(6))
    rng = np.random.default_rng(2)
    for _ in range(3):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        tau = rng.normal(size=robot.nu)
        d = ctrl.terms(q, v)
        qddot = robot.constrained_acceleration(q, v, tau)
        ydd = d.outputs.H @ qddot + d.outputs.drift
        np.testing.assert_allclose(d.c_star + d.M_star @ tau, ydd, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(d.relative_degree, 2)


@pytest.mark.parametrize("stepped", [1, 2, 5])
def test_decoupled_step_moves_only_its_own_output(stepped):
    robot = make_robot("omni_3dof")
    p = 2.0
    alpha = (p * p, 2 * p)
    q0 = robot.neutral()
    q0[3:6] = [0.3, 0.4, 0.6]
    y0 = OutputMap(robot, omni_outputs()).value(q0)
    w_rest = alpha[0] * y0  # w that holds every output at rest (Eq. 38 with Λ = 1)
    dw = 0.2

    def w(t):
        out = w_rest.copy()
        out[stepped] += dw
        return out

    ctrl = LinearizingDecouplingController(robot, omni_outputs(), w=w, alpha=alpha)
    # dt = 0.5 ms keeps RK4's truncation error (the state moves nonlinearly) below 1e-9
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 0.8, 5e-4)
    Y = np.array([ctrl.outputs.value(q) for q in traj.q])
    others = np.delete(np.abs(Y - y0), stepped, axis=1)
    assert others.max() < 1e-8
    # the stepped output obeys y'' + α1 y' + α0 y = λ w from rest
    pred = (dw / alpha[0]) * (1 - (1 + p * traj.t) * np.exp(-p * traj.t))
    assert np.abs(Y[:, stepped] - y0[stepped] - pred).max() < 1e-8
    assert np.abs(Y[-1, stepped] - y0[stepped]) > 1e-2


def test_decoupling_on_tiago_leaves_the_other_outputs_at_rest():
    """The same law unchanged on TIAGo (example-robot-data URDF, differential drive, 48 inputs)."""
    robot = make_robot("tiago")
    free = ["arm_1_joint", "arm_2_joint", "arm_4_joint"]
    held = [n for n in robot.reduced_velocity_names if n not in free and n not in robot.wheel_names]
    outputs = [PlatformPoint((0.5, 0.0)), FrameInPlatform(axes="xyz"), *[JointPosition(n) for n in held]]
    q0 = robot.neutral()
    for name, value in (("arm_1_joint", 0.3), ("arm_2_joint", 0.2), ("arm_4_joint", 1.2), ("torso_lift_joint", 0.15)):
        q0[robot.index(name)] = value
    y0 = OutputMap(robot, outputs).value(q0)
    w = 4.0 * y0
    w[4] += 0.1  # the end effector's height in the platform frame
    ctrl = LinearizingDecouplingController(robot, outputs, w=w, alpha=(4.0, 4.0))
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 1.0, 1e-3)
    Y = np.array([ctrl.outputs.value(q) for q in traj.q])
    assert np.delete(np.abs(Y - y0), 4, axis=1).max() < 1e-8
    pred = (0.1 / 4.0) * (1 - (1 + 2.0 * traj.t) * np.exp(-2.0 * traj.t))
    assert np.abs(Y[:, 4] - y0[4] - pred).max() < 1e-8


def test_decoupling_reference_tracking_error_decays_as_designed():
    robot = make_robot("omni_3dof")
    q0 = robot.neutral()
    q0[3:6] = [0.3, 0.4, 0.6]
    y0 = OutputMap(robot, omni_outputs()).value(q0)
    start = y0[:3] + np.array([-0.02, 0.01, -0.01])  # the end effector starts 2.4 cm off its path
    ref = Stack([StraightLine(start, [0.0, 0.03, 0.0]), Constant(y0[3:5]), Ramp(0.0, 0.1)])
    lam = 2.5
    ctrl = LinearizingDecouplingController(robot, omni_outputs(), reference=ref, alpha=(lam * lam, 2 * lam))
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(6), 1.0, 1e-3)
    e = np.array([ctrl.outputs.value(q) for q in traj.q]) - ref.position(traj.t)
    e0 = y0 - ref.position(0.0)
    assert np.abs(e - eq32(e0, -ref.velocity(0.0), lam, traj.t)).max() < 1e-7


def test_decoupling_errors():
    planar = make_robot("planar_2dof")
    with pytest.raises(ControlLawNotApplicableError, match="square"):
        LinearizingDecouplingController(planar, [FramePosition(axes="xy")], w=np.zeros(2))
    with pytest.raises(InvalidArgumentError):
        LinearizingDecouplingController(planar, [PlatformPoint((0.5, 0)), FrameInPlatform(axes="xy")])
    with pytest.raises(ShapeError):
        LinearizingDecouplingController(
            planar, [PlatformPoint((0.5, 0)), FrameInPlatform(axes="xy")], w=np.zeros(4), alpha=(1, 2, 3)
        )
    with pytest.raises(ShapeError):
        LinearizingDecouplingController(
            planar, [PlatformPoint((0.5, 0)), FrameInPlatform(axes="xy")], reference=Constant([0, 0, 0])
        )
    # a set point on the wheel axis: M* singular at every configuration
    ctrl = LinearizingDecouplingController(planar, [PlatformPoint((0.0, 0.1)), FrameInPlatform(axes="xy")], w=0.0)
    q = planar.neutral()
    q[4] = 1.0
    with pytest.raises(SingularConfigurationError, match="M\\*"):
        ctrl(0.0, q, np.zeros(4))
    # the arm stretched out (joint2 = 0): singular
    ctrl = LinearizingDecouplingController(planar, [PlatformPoint((0.6, 0.0)), FrameInPlatform(axes="xy")], w=0.0)
    with pytest.raises(SingularConfigurationError):
        ctrl(0.0, planar.neutral(), np.zeros(4))
    # an output that no input moves (relative degree > 2)
    omni = make_robot("omni_3dof")
    outs = [FramePosition(axes="xyz"), PlatformPoint((0.2, 0.1)), FrameInPlatform("base_link", axes="x")]
    with pytest.raises(ControlLawNotApplicableError, match="relative degree"):
        LinearizingDecouplingController(omni, outs, w=0.0)


# -- two-step decoupling (Eq. 55-65) -------------------------------------------------------------
def planar_setup(robot):
    """Set point of Eq. (56) and the preferred configuration of planar_2dof."""
    l1, l2, d = 0.5, 0.3, 0.25
    return np.array([d + np.hypot(l1, l2), 0.0]), -np.arctan2(l2, l1), np.pi / 2


def test_arm_target_derivatives_match_finite_differences():
    rng = np.random.default_rng(9)
    n = 7
    q0, q1, q2 = rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)
    ref = Circle((0.5, 0.2), 0.7, 0.4)

    def state(t):
        return q0 + q1 * t + q2 * t * t, q1 + 2 * q2 * t

    def r_of(t):
        q, qd = state(t)
        p = ref.evaluate(t)
        return arm_target(q, qd, p.position, p.velocity, p.acceleration)

    t, h = 0.8, 1e-5
    _, rdot, a_r, B = r_of(t)
    rd_fd = (r_of(t + h)[0] - r_of(t - h)[0]) / (2 * h)
    rdd_fd = (r_of(t + h)[1] - r_of(t - h)[1]) / (2 * h)
    np.testing.assert_allclose(rdot, rd_fd, atol=1e-8)
    np.testing.assert_allclose(a_r + B @ (2 * q2), rdd_fd, atol=1e-7)


def test_two_step_full_model_end_effector_error_follows_the_designed_dynamics():
    """Plant = controller's robot: p_e - p_d = R(y_34 - r) with e'' + 2λe' + λ²e = 0 (Eq. 58, 64b, 65)."""
    robot = make_robot("planar_2dof")
    sp, th1, th2 = planar_setup(robot)
    ref = SmoothStart(Circle.through(sp, sp + np.array([0.0, 0.8]), 0.25), 1.0)
    lam = 3.0
    ctrl = TwoStepController(robot, sp, end_effector_reference=ref, alpha=(lam * lam, 2 * lam))
    q0 = robot.neutral()
    q0[3], q0[4] = th1 + 0.05, th2 - 0.08  # the arm starts off its preferred configuration
    v0 = np.array([0.1, -0.05, 0.5, 0.3])
    traj = mm_dyn.simulate(robot, ctrl, q0, v0, 2.0, 1e-3)
    out0 = ctrl.outputs.evaluate(q0, traj.qdot[0])
    p = ref.evaluate(0.0)
    r0, rdot0, *_ = arm_target(q0, traj.qdot[0], p.position, p.velocity, p.acceleration)
    e_pred = eq32(out0.y[2:] - r0, out0.ydot[2:] - rdot0, lam, traj.t)
    ee_err = np.linalg.norm(traj.ee_position[:, :2] - ref.position(traj.t), axis=1)
    assert np.abs(ee_err - np.linalg.norm(e_pred, axis=1)).max() < 1e-6
    assert ee_err[0] > 1e-2


def test_two_step_model_switch_acts_on_step_one():
    robot = make_robot("planar_2dof")
    sp, th1, th2 = planar_setup(robot)
    ref = Circle.through(sp, sp + np.array([0.0, 0.8]), 0.25)
    q = robot.neutral()
    q[2:5] = [0.3, th1 + 0.1, th2 - 0.2]
    v = np.array([0.2, -0.3, 1.0, 2.0])
    gaps = {}
    for model in ("full", "no_coupling", "decoupled"):
        ctrl = TwoStepController(robot, sp, end_effector_reference=ref, model=model)
        u = ctrl.step2(0.7, q, v)
        vdot = robot.forward_dynamics(q, v, ctrl(0.7, q, v))  # the full plant's response
        gaps[model] = np.abs(vdot - u).max()
    assert gaps["full"] < 1e-9  # step 1 (61) gives v' = u on the true model
    assert gaps["no_coupling"] > 1e-3 and gaps["decoupled"] > 1e-3


def test_two_step_new_input_gives_lambda_w():
    """With w given, y'' = Λ w (Eq. 64b) on the true model, independently of the state."""
    robot = make_robot("planar_2dof")
    sp, th1, th2 = planar_setup(robot)
    w = np.array([0.3, -0.2, 0.1, 0.4])
    lam = np.array([1.0, 2.0, 0.5, 3.0])
    ctrl = TwoStepController(robot, sp, w=w, Lambda=lam)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = robot.random_configuration(rng)
        q[3], q[4] = th1 + 0.3 * rng.normal(), th2 + 0.3 * rng.normal()
        v = rng.normal(size=4)
        qddot = robot.constrained_acceleration(q, v, ctrl(0.0, q, v))
        out = ctrl.outputs.evaluate(q, robot.qdot(q, v))
        np.testing.assert_allclose(out.H @ qddot + out.drift, lam * w, atol=1e-9)


def test_two_step_singularities_raise():
    robot = make_robot("planar_2dof")
    ref = StraightLine([1.0, 0.0], [0.1, 0.0])
    with pytest.raises(SingularConfigurationError, match="wheel axis"):
        TwoStepController(robot, (0.0, 0.3), end_effector_reference=ref)
    ctrl = TwoStepController(robot, (0.8, 0.0), end_effector_reference=ref)
    with pytest.raises(SingularConfigurationError, match="singular"):
        ctrl(0.0, robot.neutral(), np.zeros(4))  # joint2 = 0: the arm stretched out
    with pytest.raises(InvalidArgumentError):
        TwoStepController(robot, (0.8, 0.0))
    with pytest.raises(ShapeError):
        TwoStepController(robot, (0.8, 0.0, 0.1), end_effector_reference=ref)
    with pytest.raises(ShapeError):
        TwoStepController(robot, (0.8, 0.0), end_effector_reference=Constant([0.0, 0.0, 0.0]))
    with pytest.raises(ModelVariantError):
        TwoStepController(robot, (0.8, 0.0), end_effector_reference=ref, model="partial")
    with pytest.raises(ControlLawNotApplicableError):
        TwoStepController(make_robot("tiago"), (0.5, 0.0), end_effector_reference=ref)
    with pytest.raises(FrameNotFoundError):
        TwoStepController(robot, (0.8, 0.0), end_effector_reference=ref, frame="hand")


# -- sliding mode (Eq. 39-46) -----------------------------------------------------------------
@pytest.mark.parametrize("name", ["omni_3dof", "omni_ur5"])
def test_reference_terms_match_the_core_reduced_coriolis_form(name):
    """T = K v_r' + C_r v_r + D_r v_r + g_r with the core's K, C_r = Fᵀ(M F' + C F), F, g, D."""
    robot = make_robot(name)
    rd = ReferenceDynamics(robot)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = robot.random_configuration(rng)
        v, v_r, vdot_r = rng.normal(size=(3, robot.nv))
        terms = rd.evaluate(q, v, v_r, vdot_r)
        K = robot.reduced_dynamics(q, v).K
        Cr = robot.reduced_coriolis_matrix(q, v)
        F = robot.F(q)
        expected = K @ vdot_r + Cr @ v_r + F.T @ (robot.damping * (F @ v_r)) + F.T @ robot.gravity(q)
        np.testing.assert_allclose(terms.T, expected, rtol=1e-10, atol=1e-10)
        # with v_r = v, v_r' = v': T is S τ (the reduced dynamics itself)
        tau = rng.normal(size=robot.nu)
        vdot = robot.forward_dynamics(q, v, tau)
        np.testing.assert_allclose(rd.evaluate(q, v, v, vdot).T, F[robot.input_indices].T @ tau, atol=1e-9)


@pytest.mark.parametrize("model", ["no_coupling", "decoupled"])
def test_variant_matrices_reproduce_the_core_variant_terms(model):
    robot = make_robot("omni_3dof")
    rng = np.random.default_rng(6)
    data, data0 = robot.model.createData(), robot.platform_only_model.createData()
    q = robot.random_configuration(rng)
    qdot = robot.qdot(q, rng.normal(size=robot.nv))
    M, C, g = variant_matrices(robot, data, data0, robot.to_pinocchio(q), qdot, model)
    M_core, h_core = robot.variant_terms(q, qdot, model)
    np.testing.assert_allclose(M, M_core, atol=1e-12)
    np.testing.assert_allclose(C @ qdot + g + robot.damping * qdot, h_core, atol=1e-10)


def test_bound_45_covers_the_table_2_mismatch():
    est, real = make_robot("omni_3dof"), make_robot("omni_3dof_real")
    pe, pr = dynamic_parameters(est), dynamic_parameters(real)
    nz = np.abs(pe) > 1e-12
    assert np.all(np.abs(pr[~nz]) < 1e-12)
    assert np.abs(pr[nz] / pe[nz] - 1).max() <= 0.3 + 1e-12  # Table 2 inside the stated ±30 % box
    damped = est.damping > 0
    assert np.abs(real.damping[damped] / est.damping[damped] - 1).max() <= 0.3 + 1e-12
    ref = Stack([Circle((0, 0), 0.5, 0.2), Ramp(0, 0.02), Ramp(0, 0.1), Ramp(0.4, 0.05), Ramp(-0.8, 0.08)])
    ctrl = SlidingModeController(est, ref, 3.0, uncertainty=ParameterUncertainty(0.3, 0.3), eta=0.1)
    real_terms = ReferenceDynamics(real)
    rng = np.random.default_rng(12)
    slack = []
    for _ in range(20):
        q = est.random_configuration(rng)
        v, v_r, vdot_r = rng.normal(size=(3, est.nv))
        t_est = ctrl.reference_terms(q, v, v_r, vdot_r)
        bound = ctrl.bound(t_est)
        err = np.abs(real_terms.evaluate(q, v, v_r, vdot_r).T - t_est.T)
        assert np.all(err <= bound + 1e-12)
        slack.append(err.max() / bound.max())
    assert max(slack) > 0.2  # the bound is not vacuous: the true error reaches a good part of it
    # a partial estimated model: the known neglected interaction is added to the bound
    dec = SlidingModeController(est, ref, 3.0, uncertainty=0.3, eta=0.1, model="decoupled")
    for _ in range(5):
        q = est.random_configuration(rng)
        v, v_r, vdot_r = rng.normal(size=(3, est.nv))
        t_dec = dec.reference_terms(q, v, v_r, vdot_r)
        err = np.abs(real_terms.evaluate(q, v, v_r, vdot_r).T - t_dec.T)
        assert np.all(err <= dec.bound(t_dec) + 1e-12)
        assert np.abs(t_dec.T_full - t_dec.T).max() > 1e-3  # the variant does differ from the full model


def test_sliding_mode_reaches_the_boundary_layer_and_stays():
    """Plant omni_3dof_real (Table 2), controller on omni_3dof (Table 1), k from bound (45)."""
    plant, est = make_robot("omni_3dof_real"), make_robot("omni_3dof")
    ref = SmoothStart(
        Stack([Circle.through((0, 0), (0, 0.5), 0.2), Ramp(0.0, np.deg2rad(1)), Ramp(0, 0.1), Ramp(0.4, 0.05),
               Ramp(-0.8, 0.08)]),
        1.0,
    )  # fmt: skip
    idx = est.independent_indices
    q0 = est.neutral()
    q0[idx] = ref.position(0.0) + np.array([0.05, -0.04, 0.05, 0.1, -0.1, 0.1])
    Kd = np.diag(est.reduced_dynamics(q0, np.zeros(6)).K)
    eta = 0.5 * Kd
    phi = np.array([0.005, 0.005, 0.005, 0.005, 0.08, 0.35])
    ctrl = SlidingModeController(est, ref, 3.0, uncertainty=0.3, eta=eta, boundary_layer=phi)
    traj = mm_dyn.simulate(plant, ctrl, q0, np.zeros(6), 3.0, 2e-3)
    rel = np.array(
        [np.abs(ctrl.sliding_surface(t, q, v)) / phi for t, q, v in zip(traj.t, traj.q, traj.v, strict=True)]
    )
    inside = np.all(rel <= 1.0, axis=1)
    assert not inside[0]  # starts outside the layer
    last_out = np.flatnonzero(~inside)[-1]
    t_reach = traj.t[last_out + 1]
    assert t_reach < 1.5  # reached in finite time ...
    assert inside[last_out + 1 :].all() and len(traj.t) - last_out > 0.5 * len(traj.t)  # ... and stays
    # inside the layer e' + λe = s with |s_i| ≤ Φ_i: |e_i(t)| ≤ |e_i(t_r)| e^{-λ(t-t_r)} + Φ_i/λ (1 - e^{-λ(t-t_r)})
    e = traj.q[:, idx] - ref.position(traj.t)
    after = traj.t >= t_reach
    decay = np.exp(-3.0 * (traj.t[after] - t_reach))[:, None]
    envelope = np.abs(e[last_out + 1]) * decay + phi / 3.0 * (1 - decay)
    assert np.all(np.abs(e[after]) <= envelope * (1 + 1e-6) + 1e-12)


def test_sliding_mode_on_the_true_model_decreases_v():
    """V = ½ sᵀ K s with V' ≤ -Σ η_i |s_i| (Eq. 46): checked along a simulated trajectory (sgn law)."""
    robot = make_robot("omni_3dof")
    ref = Stack([StraightLine([0, 0], [0.1, 0.0]), Ramp(0.0, 0.02), Ramp(0, 0.1), Ramp(0.4, 0.0), Ramp(-0.8, 0.0)])
    idx = robot.independent_indices
    q0 = robot.neutral()
    q0[idx] = ref.position(0.0) + np.array([0.02, 0.02, 0.02, 0.05, 0.05, 0.05])
    eta = 0.5 * np.diag(robot.reduced_dynamics(q0, np.zeros(6)).K)
    ctrl = SlidingModeController(robot, ref, 2.0, gain=eta, eta=eta, boundary_layer=None)
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(6), 0.05, 1e-4)
    V = np.empty(len(traj.t))
    bound = np.empty(len(traj.t))
    for i, (t, q, v) in enumerate(zip(traj.t, traj.q, traj.v, strict=True)):
        s = ctrl.sliding_surface(t, q, v)
        V[i] = 0.5 * s @ robot.reduced_dynamics(q, v).K @ s
        bound[i] = eta @ np.abs(s)
    dV = np.gradient(V, traj.t)
    assert np.all(dV[1:-1] <= -0.9 * bound[1:-1])


def test_sliding_mode_bad_input():
    robot = make_robot("omni_3dof")
    ref = Constant(np.zeros(6))
    with pytest.raises(InvalidArgumentError, match="exactly one"):
        SlidingModeController(robot, ref, 2.0)
    with pytest.raises(InvalidArgumentError, match="exactly one"):
        SlidingModeController(robot, ref, 2.0, gain=1.0, uncertainty=0.3)
    with pytest.raises(InvalidArgumentError):
        SlidingModeController(robot, ref, 2.0, gain=1.0, boundary_layer=-0.1)
    with pytest.raises(ShapeError):
        SlidingModeController(robot, ref, 2.0, gain=[1.0, 2.0])
    with pytest.raises(InvalidArgumentError):
        ParameterUncertainty(-0.1, 0.3)
    with pytest.raises(InvalidArgumentError):
        SlidingModeController(robot, ref, 2.0, uncertainty="30 %")
    with pytest.raises(ModelVariantError):
        SlidingModeController(robot, ref, 2.0, gain=1.0, model="exact")
    with pytest.raises(InvalidArgumentError):
        SlidingModeController("omni_3dof", ref, 2.0, gain=1.0)


def test_two_step_on_tiago_with_extra_outputs():
    """The two-step law unchanged on TIAGo: 4 outputs of Eq. (59) plus the other joints held (M* square)."""
    robot = make_robot("tiago")
    free = ["arm_1_joint", "arm_4_joint"]
    held = [n for n in robot.reduced_velocity_names if n not in free and n not in robot.wheel_names]
    extra = [JointPosition(n) for n in held]
    q = robot.neutral()
    for name, value in (("arm_1_joint", 0.3), ("arm_2_joint", 0.2), ("arm_4_joint", 1.2)):
        q[robot.index(name)] = value
    v = np.random.default_rng(5).normal(size=robot.nv) * 0.1
    w = np.linspace(-0.2, 0.2, robot.nv)
    ctrl = TwoStepController(robot, (0.6, 0.0), w=w, extra_outputs=extra)
    qddot = robot.constrained_acceleration(q, v, ctrl(0.0, q, v))
    out = ctrl.outputs.evaluate(q, robot.qdot(q, v))
    np.testing.assert_allclose(out.H @ qddot + out.drift, w, atol=1e-8)  # y'' = Λ w, Λ = 1
    held_ref = Constant(q[[robot.index(n) for n in held]])
    ee = robot.end_effector_position(q)[:2]
    track = TwoStepController(
        robot, (0.6, 0.0), end_effector_reference=StraightLine(ee, [0.1, 0.0]), extra_outputs=extra,
        extra_reference=held_ref,
    )  # fmt: skip
    assert track(0.0, q, v).shape == (robot.nu,)
    with pytest.raises(InvalidArgumentError, match="extra_reference"):
        TwoStepController(robot, (0.6, 0.0), end_effector_reference=StraightLine(ee, [0.1, 0.0]), extra_outputs=extra)


def test_solve_inputs_is_the_exact_or_least_norm_solution_and_names_a_singular_map():
    from mm_dyn.controllers.base import solve_inputs

    rng = np.random.default_rng(3)
    S = rng.standard_normal((6, 6))
    f = rng.standard_normal(6)
    np.testing.assert_allclose(S @ solve_inputs(S, f), f, rtol=0, atol=1e-12)
    wide = rng.standard_normal((4, 6))  # more inputs than reduced coordinates
    np.testing.assert_allclose(solve_inputs(wide, f[:4]), np.linalg.pinv(wide) @ f[:4], rtol=0, atol=1e-12)
    S[:, 2] = 0.0  # an input that acts on nothing
    with pytest.raises(SingularConfigurationError, match="input map"):
        solve_inputs(S, f)
