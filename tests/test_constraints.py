"""The wheels' Pfaffian constraint A(q) q' = 0, its basis F(q) and the drift F'v."""

from __future__ import annotations

import numpy as np

import mm_dyn

from .conftest import make_robot, random_state


def test_F_spans_the_null_space_of_A(robot, rng):
    for _ in range(5):
        q = robot.random_configuration(rng)
        A = robot.constraint_matrix(q)
        F = robot.F(q)
        assert A.shape == (robot.k, robot.n)
        assert F.shape == (robot.n, robot.nv)
        np.testing.assert_allclose(A @ F, 0.0, atol=1e-12)
        assert np.linalg.matrix_rank(A) == robot.k
        assert np.linalg.matrix_rank(F) == robot.nv == robot.n - robot.k
        # coordinate partitioning: v is a subset of q'
        np.testing.assert_array_equal(F[robot.independent_indices], np.eye(robot.nv))


def test_Fdot_v_matches_finite_difference(robot, rng):
    for _ in range(3):
        q, v, _ = random_state(robot, rng)
        qdot = robot.qdot(q, v)
        eps = 1e-6
        dF = (robot.F(q + eps * qdot) - robot.F(q - eps * qdot)) / (2 * eps)
        np.testing.assert_allclose(robot.F_dot(q, v) @ v, dF @ v, atol=1e-8)


def test_differential_drive_matches_paper_eq14_eq15(rng):
    """The paper's closed forms as oracles: G(q) F(q) = 0 and Fᵀ E_p = (2/r) I."""
    robot = make_robot("planar_2dof")
    r, b = 0.1, 0.2
    iR, iL = robot.index("right_wheel_joint"), robot.index("left_wheel_joint")
    cols = [list(robot.independent_indices).index(i) for i in (iR, iL)]
    for _ in range(10):
        q = robot.random_configuration(rng, base_range=5.0)
        phi = q[2]
        F = robot.F(q)
        # rows (x, y, theta_r, theta_l) of our F, per unit of the paper's v = (r/2) * wheel speed
        F_ours = F[np.ix_([0, 1, iR, iL], cols)] * (2 / r)
        G14 = np.array([[-np.sin(phi), np.cos(phi), 0, 0], [-np.cos(phi), -np.sin(phi), r / 2, r / 2]])
        np.testing.assert_allclose(G14 @ F_ours, 0.0, atol=1e-12)
        F15 = np.array([[np.cos(phi), np.cos(phi)], [np.sin(phi), np.sin(phi)], [2 / r, 0], [0, 2 / r]])
        np.testing.assert_allclose(F_ours, F15, atol=1e-12)
        E_p = np.array([[0, 0], [0, 0], [1, 0], [0, 1]])
        np.testing.assert_allclose(F15.T @ E_p, (2 / r) * np.eye(2), atol=1e-12)
        # heading rate of a differential drive: phi' = r (w_r - w_l) / (2 b)
        np.testing.assert_allclose(F[2, cols], [r / (2 * b), -r / (2 * b)], atol=1e-12)
        # and the lateral no-slip constraint of Eq. (5)
        G5 = np.zeros(robot.n)
        G5[:3] = [np.sin(phi), -np.cos(phi), 0.0]
        np.testing.assert_allclose(G5 @ F, 0.0, atol=1e-12)


def test_omni_wheel_speeds_match_inverse_kinematics(rng):
    """Orthogonal wheels at 90, 210, 330 deg, L = 0.178 m: r w_i = -(-sin(a_i+phi) x' + cos(a_i+phi) y' + L phi')."""
    robot = make_robot("omni_3dof")
    r, L = 0.0245, 0.178
    for _ in range(10):
        q = robot.random_configuration(rng, base_range=5.0)
        F = robot.F(q)
        phi = q[2]
        for k, a in zip((1, 2, 3), np.radians([90.0, 210.0, 330.0]), strict=True):
            row = F[robot.index(f"wheel{k}_joint"), :3]
            expected = -np.array([-np.sin(a + phi), np.cos(a + phi), L]) / r
            np.testing.assert_allclose(row, expected, atol=1e-10)


def test_constraint_rows_come_from_geometry_not_from_phi_alone(rng):
    """A(q) from frame Jacobians at a rotated platform equals the platform-frame rows rotated."""
    robot = make_robot("planar_2dof")
    q = robot.random_configuration(rng)
    A = robot.constraint_matrix(q)
    phi = q[2]
    # lateral no-slip of the axle midpoint (Eq. 5) lies in the row space of A
    G5 = np.zeros(robot.n)
    G5[:3] = [np.sin(phi), -np.cos(phi), 0.0]
    coeff, *_ = np.linalg.lstsq(A.T, G5, rcond=None)
    np.testing.assert_allclose(A.T @ coeff, G5, atol=1e-12)


def test_kinematic_no_slip_and_wheel_reconstruction(robot, rng):
    """Eliminating the wheels: G(q) q'_k = 0 holds for every admissible motion, and the wheels roll."""
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    kin = robot.kinematic_indices
    G = robot.no_slip_matrix(q)
    expected_rows = 1 if isinstance(robot.platform, mm_dyn.DifferentialDrive) else 0
    assert G.shape == (expected_rows, len(kin))
    np.testing.assert_allclose(G @ qdot[kin], 0.0, atol=1e-12)
    rebuilt = robot.complete_qdot(q, qdot[kin])
    np.testing.assert_allclose(rebuilt, qdot, atol=1e-12)
    if expected_rows:
        phi = q[2]
        lateral = np.array([np.sin(phi), -np.cos(phi), 0.0])
        np.testing.assert_allclose(np.cross(G[0, :3], lateral), 0.0, atol=1e-12)


def test_no_slip_matrix_derivative_matches_finite_differences(robot, rng):
    """∂G/∂q_k against central differences of no_slip_matrix along every kinematic coordinate."""
    q, _, _ = random_state(robot, rng)
    kin = robot.kinematic_indices
    dG = robot.no_slip_matrix_derivative(q)
    G = robot.no_slip_matrix(q)
    assert dG.shape == (len(kin), G.shape[0], len(kin))
    h = 1e-6
    for i, idx in enumerate(kin):
        e = np.zeros(robot.n)
        e[idx] = h
        fd = (robot.no_slip_matrix(q + e) - robot.no_slip_matrix(q - e)) / (2 * h)
        np.testing.assert_allclose(dG[i], fd, atol=1e-8)
