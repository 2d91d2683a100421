"""Reduced dynamics against the Lagrange-multiplier form, physics invariants and finite differences."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn

from .conftest import make_robot, random_state

_Z = np.array([0.0, 0.0, 1.0])
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def test_mass_matrix_spd_and_K_spd(robot, rng):
    q, v, _ = random_state(robot, rng)
    M = robot.mass_matrix(q)
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0
    for variant in mm_dyn.MODEL_VARIANTS:
        K = robot.reduced_dynamics(q, v, variant).K
        np.testing.assert_allclose(K, K.T, atol=1e-12)
        assert np.linalg.eigvalsh(K).min() > 0, variant


def test_Mdot_minus_2C_is_skew(robot, rng):
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    eps = 1e-6
    Mdot = (robot.mass_matrix(q + eps * qdot) - robot.mass_matrix(q - eps * qdot)) / (2 * eps)
    N = Mdot - 2 * robot.coriolis_matrix(q, qdot)
    np.testing.assert_allclose(N + N.T, 0.0, atol=1e-6)
    # and C q' + g + D q' is the RNEA bias
    h = robot.coriolis_matrix(q, qdot) @ qdot + robot.gravity(q) + robot.friction(qdot)
    np.testing.assert_allclose(robot.bias_forces(q, qdot), h, atol=1e-9)


def test_Kdot_minus_2Cr_is_skew(robot, rng):
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    eps = 1e-6

    def K(qq):
        F = robot.F(qq)
        return F.T @ robot.mass_matrix(qq) @ F

    Kdot = (K(q + eps * qdot) - K(q - eps * qdot)) / (2 * eps)
    N = Kdot - 2 * robot.reduced_coriolis_matrix(q, v)
    np.testing.assert_allclose(N + N.T, 0.0, atol=1e-6)


def _all_constraint_rows_and_drift(robot, q, qdot):
    """A(q) and A'(q, q') q' written out independently of mm_dyn's constraint module."""
    model = robot.model
    data = model.createData()
    qp = robot.to_pinocchio(q)
    pin.forwardKinematics(model, data, qp, qdot, np.zeros(robot.n))
    pin.computeJointJacobians(model, data, qp)
    phidot = qdot[2]
    rows, drift = [], []
    for w in robot.wheels:
        J = pin.getJointJacobian(model, data, w.joint_id, LWA)
        a = J[3:, w.index] / np.linalg.norm(J[3:, w.index])  # spin axis, world
        t = np.cross(_Z, a)
        Jc = J[:3] + w.radius * np.cross(_Z, J[3:].T).T  # contact offset -r z
        acc = pin.getClassicalAcceleration(model, data, w.joint_id, LWA)
        dJc_qdot = acc.linear + w.radius * np.cross(_Z, acc.angular)
        vc = Jc @ qdot
        dirs = [t] if w.kind == "omni" else [t, a]
        for e in dirs:
            rows.append(e @ Jc)
            drift.append(np.cross(phidot * _Z, e) @ vc + e @ dJc_qdot)
    keep = robot.constraint.row_indices
    return np.array(rows)[keep], np.array(drift)[keep]


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "omni_3dof_real", "tiago", "omni_ur5"])
def test_forward_dynamics_equals_kkt_form(name):
    """[[M, Aᵀ], [A, 0]] [q''; λ] = [Eτ - h; -A'q'] at 100 random states, to 1e-9."""
    robot = make_robot(name)
    rng = np.random.default_rng(11)
    n, k = robot.n, robot.k
    E = np.zeros((n, robot.nu))
    E[robot.input_indices, np.arange(robot.nu)] = 1.0
    worst = 0.0
    for _ in range(100):
        q, v, tau = random_state(robot, rng)
        qdot = robot.qdot(q, v)
        A, Adot_qdot = _all_constraint_rows_and_drift(robot, q, qdot)
        np.testing.assert_allclose(A, robot.constraint_matrix(q), atol=1e-12)
        M = robot.mass_matrix(q)
        h = robot.bias_forces(q, qdot)
        KKT = np.block([[M, A.T], [A, np.zeros((k, k))]])
        sol = np.linalg.solve(KKT, np.concatenate([E @ tau - h, -Adot_qdot]))
        qddot_kkt = sol[:n]
        vdot = robot.forward_dynamics(q, v, tau)
        qddot = robot.F(q) @ vdot + robot.F_dot(q, v) @ v
        err = np.abs(qddot - qddot_kkt).max() / max(1.0, np.abs(qddot_kkt).max())
        worst = max(worst, err)
    assert worst < 1e-9, worst


def test_reduced_terms_and_fast_path_agree(robot, rng):
    for _ in range(5):
        q, v, tau = random_state(robot, rng)
        r = robot.reduced_dynamics(q, v)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), r.forward(tau), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(r.S, r.F[robot.input_indices].T)
        # inverse dynamics undoes forward dynamics
        vdot = r.forward(tau)
        np.testing.assert_allclose(robot.inverse_dynamics(q, v, vdot), tau, rtol=1e-8, atol=1e-8)
        # state-space form x' = a(x) + B(x) tau
        a, B = robot.state_space(np.concatenate([q, v]))
        np.testing.assert_allclose(a + B @ tau, np.concatenate([robot.qdot(q, v), vdot]), rtol=1e-9, atol=1e-9)


def test_paper_blocks_match_eq13(rng):
    """K, S, C assembled from the Eq. (9) blocks as printed in Eq. (13b), arm coordinates last."""
    robot = make_robot("planar_2dof")
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    P = robot.partition(q, qdot)
    p, m = robot.platform_indices, robot.arm_indices
    F = robot.F(q)
    vp = [list(robot.independent_indices).index(i) for i in robot.wheel_indices]
    vm = [list(robot.independent_indices).index(i) for i in m]
    Fp = F[np.ix_(p, vp)]  # platform rows, platform columns: Eq. (10)
    Fdv = (robot.F_dot(q, v) @ v)[p]
    Cp = P.C_p + P.g_p + P.friction_p
    Cm = P.C_m + P.g_m + P.friction_m
    K13 = np.block([[Fp.T @ P.M_p @ Fp, Fp.T @ P.D_p], [P.D_m @ Fp, P.M_m]])
    C13 = np.concatenate([-Fp.T @ P.M_p @ Fdv - Fp.T @ Cp, -Cm - P.D_m @ Fdv])
    r = robot.reduced_dynamics(q, v)
    order = vp + vm
    np.testing.assert_allclose(r.K[np.ix_(order, order)], K13, atol=1e-12)
    np.testing.assert_allclose(r.C[order], C13, atol=1e-10)


def test_partial_state_variants_drop_exactly_their_blocks(robot, rng):
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    p, m = robot.platform_indices, robot.arm_indices
    M, h = robot.variant_terms(q, qdot, "full")
    M_nc, h_nc = robot.variant_terms(q, qdot, "no_coupling")
    # inertia: only the interaction blocks D_p, D_m differ
    diff = M - M_nc
    np.testing.assert_array_equal(diff[np.ix_(p, p)], 0.0)
    np.testing.assert_array_equal(diff[np.ix_(m, m)], 0.0)
    np.testing.assert_allclose(diff[np.ix_(p, m)], M[np.ix_(p, m)], atol=0)
    # velocity terms: h - h_nc = [C_p2; C_m2], with the coupling written via the Coriolis matrix
    C = robot.coriolis_matrix
    qd_p = np.where(np.isin(np.arange(robot.n), p), qdot, 0.0)
    qd_m = qdot - qd_p
    c_full = C(q, qdot) @ qdot
    C_p2 = (c_full - C(q, qd_p) @ qd_p)[p]
    C_m2 = (c_full - C(q, qd_m) @ qd_m)[m]
    np.testing.assert_allclose((h - h_nc)[p], C_p2, atol=1e-9)
    np.testing.assert_allclose((h - h_nc)[m], C_m2, atol=1e-9)
    # decoupled: arm block as in no_coupling; platform block differs (unless the arm is massless)
    M_dc, h_dc = robot.variant_terms(q, qdot, "decoupled")
    np.testing.assert_array_equal(M_dc[np.ix_(m, m)], M_nc[np.ix_(m, m)])
    np.testing.assert_array_equal(h_dc[m], h_nc[m])
    np.testing.assert_array_equal(M_dc[np.ix_(p, m)], 0.0)


def test_decoupled_platform_block_equals_an_armless_robot(tmp_path):
    """The 'decoupled' platform block is that of the same URDF with the arm's links deleted."""
    import xml.etree.ElementTree as ET

    robot = make_robot("planar_2dof")
    tree = ET.parse(mm_dyn.urdf_directory() / "planar_2dof.urdf")
    root = tree.getroot()
    for tag, names in (("link", {"link1", "link2", "tool"}), ("joint", {"joint1", "joint2", "end_effector_joint"})):
        for el in list(root.findall(tag)):
            if el.get("name") in names:
                root.remove(el)
    path = tmp_path / "platform_only.urdf"
    tree.write(path)
    armless = mm_dyn.load(
        path, platform=mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"), end_effector="arm_mount"
    )
    rng = np.random.default_rng(3)
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    M_dc, h_dc = robot.variant_terms(q, qdot, "decoupled")
    sel = [robot.index(n) for n in armless.coordinate_names]
    q2, qdot2 = q[sel], qdot[sel]
    np.testing.assert_allclose(M_dc[np.ix_(sel, sel)], armless.mass_matrix(q2), atol=1e-12)
    np.testing.assert_allclose(h_dc[sel], armless.bias_forces(q2, qdot2), atol=1e-10)


def test_variant_name_is_checked():
    robot = make_robot("planar_2dof")
    with pytest.raises(mm_dyn.ModelVariantError, match="no_coupling"):
        robot.reduced_dynamics(robot.neutral(), np.zeros(robot.nv), model="partial")


@pytest.mark.parametrize("variant", ["no_coupling", "decoupled"])
def test_partial_state_forward_inverse_and_state_space(variant):
    """The variants' K v' = S tau + C assembled by hand from the variant's M and h, and F, F'v."""
    robot = make_robot("omni_3dof")
    rng = np.random.default_rng(21)
    for _ in range(5):
        q, v, tau = random_state(robot, rng)
        qdot = robot.qdot(q, v)
        M, h = robot.variant_terms(q, qdot, variant)
        F = robot.F(q)
        Fdv = robot.F_dot(q, v) @ v
        E = np.zeros((robot.n, robot.nu))
        E[robot.input_indices, np.arange(robot.nu)] = 1.0
        K = F.T @ M @ F
        rhs = F.T @ (E @ tau - M @ Fdv - h)
        vdot = np.linalg.solve(K, rhs)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau, model=variant), vdot, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(robot.inverse_dynamics(q, v, vdot, model=variant), tau, rtol=1e-8, atol=1e-8)
        a, B = robot.state_space(np.concatenate([q, v]), model=variant)
        np.testing.assert_allclose(a + B @ tau, np.concatenate([qdot, vdot]), rtol=1e-9, atol=1e-9)


def test_refresh_after_editing_the_model():
    """Edits of robot.model reach every path after refresh(); the fast path agrees with the general one."""
    robot = mm_dyn.load("omni_3dof")
    rng = np.random.default_rng(4)
    q, v, tau = random_state(robot, rng)
    robot.model.inertias[robot.model.getJointId("joint2")].mass *= 1.3
    robot.model.armature[robot.index("wheel1_joint")] = 0.01
    robot.refresh()
    np.testing.assert_allclose(
        robot.forward_dynamics(q, v, tau), robot.reduced_dynamics(q, v).forward(tau), rtol=1e-10, atol=1e-10
    )
    assert robot.mass_matrix(q)[robot.index("wheel1_joint"), robot.index("wheel1_joint")] > 0.01


def test_massless_link_is_named_as_a_singular_reduced_inertia():
    """The fast path's KKT solve meets a singular M: the error names K, not NaN in the result."""
    robot = mm_dyn.load("planar_2dof")  # its own copy: the model is edited
    robot.model.inertias[robot.model.getJointId("joint2")] = pin.Inertia.Zero()
    robot.model.armature[:] = 0.0
    robot.refresh()
    q, v = robot.neutral(), np.ones(robot.nv)
    with pytest.raises(mm_dyn.SingularConfigurationError, match="K = Fᵀ M F"):
        robot.forward_dynamics(q, v, np.zeros(robot.nu))


def _wheel_joint_ids(robot):
    return [robot.model.getJointId(w.joint) for w in robot.wheels]


@pytest.mark.parametrize(
    "name, edit, folded",
    [
        ("omni_3dof", None, True),
        ("mecanum_5dof", None, True),
        ("omni_platform", "armature", True),  # the same rotor inertia on every wheel and joint: still diagonal G
        ("omni_3dof", "one_wheel_armature", False),  # G couples x' and phi': the KKT solve
        ("mecanum_5dof", "lopsided_wheel", False),  # a wheel's centre of mass off its axle
        ("planar_2dof", None, False),  # a differential drive: the lateral rate is constrained
    ],
)
def test_folded_wheel_aba_equals_the_reduced_form(name, edit, folded):
    """Omnidirectional bases by one ABA on the tree with the wheels welded (mm_dyn.body_frame): the K-form agrees."""
    robot = mm_dyn.load(name)
    m = robot.model
    if edit == "armature":
        m.armature[:] = 0.0
        m.armature[[robot.index(w.joint) for w in robot.wheels]] = 0.02
        m.armature[robot.arm_indices] = 0.05
    elif edit == "one_wheel_armature":
        m.armature[robot.index(robot.wheels[0].joint)] = 0.02
    elif edit == "lopsided_wheel":
        jid = _wheel_joint_ids(robot)[1]
        inertia = m.inertias[jid]
        m.inertias[jid] = pin.Inertia(inertia.mass, inertia.lever + np.array([0.004, 0.0, 0.003]), inertia.inertia)
    robot.refresh()
    assert (robot._body.folded is not None) == folded
    rng = np.random.default_rng(8)
    for _ in range(50):
        q, v, tau = random_state(robot, rng)
        np.testing.assert_allclose(
            robot.forward_dynamics(q, v, tau), robot.reduced_dynamics(q, v).forward(tau), rtol=1e-10, atol=1e-10
        )
    if edit == "armature":  # the wheels' rotor inertia reaches the reduced inertia K
        K = robot.reduced_dynamics(robot.neutral(), np.zeros(robot.nv)).K
        m.armature[:] = 0.0
        robot.refresh()
        K0 = robot.reduced_dynamics(robot.neutral(), np.zeros(robot.nv)).K
        assert np.abs(K - K0).max() > 1.0
