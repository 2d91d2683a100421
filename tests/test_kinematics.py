"""End-effector kinematics against finite differences and the paper's closed form (Eq. 47)."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn

from .conftest import make_robot, random_state


def _fd_jacobian(f, q, eps=1e-6):
    cols = []
    for i in range(q.size):
        dq = np.zeros_like(q)
        dq[i] = eps
        cols.append((f(q + dq) - f(q - dq)) / (2 * eps))
    return np.array(cols).T


def test_position_jacobian_matches_finite_differences(robot, rng):
    for _ in range(3):
        q = robot.random_configuration(rng)
        J = robot.position_jacobian(q)
        J_fd = _fd_jacobian(robot.end_effector_position, q)
        np.testing.assert_allclose(J, J_fd, atol=1e-7)


def test_angular_jacobian_matches_finite_differences(robot, rng):
    """Angular rows: log of the relative rotation, differentiated numerically."""
    import pinocchio as pin

    q = robot.random_configuration(rng)
    R0 = robot.transform_end_effector_to_world(q)[:3, :3]
    J = robot.jacobian(q)[3:]

    def rot_vec(qq):
        return pin.log3(robot.transform_end_effector_to_world(qq)[:3, :3] @ R0.T)

    np.testing.assert_allclose(J, _fd_jacobian(rot_vec, q), atol=1e-7)


def test_jacobian_dot_qdot_matches_finite_differences(robot, rng):
    q, v, _ = random_state(robot, rng)
    qdot = robot.qdot(q, v)
    eps = 1e-6
    Jd_fd = (robot.jacobian(q + eps * qdot) - robot.jacobian(q - eps * qdot)) / (2 * eps)
    np.testing.assert_allclose(robot.jacobian_dot_qdot(q, qdot), Jd_fd @ qdot, atol=1e-6)


def _planar_closed_form(q, robot):
    d, l1, l2 = 0.25, 0.5, 0.3
    x, y, phi = q[0], q[1], q[2]
    t1, t2 = q[robot.index("joint1")], q[robot.index("joint2")]
    pos = np.array(
        [
            x + d * np.cos(phi) + l1 * np.cos(phi + t1) + l2 * np.cos(phi + t1 + t2),
            y + d * np.sin(phi) + l1 * np.sin(phi + t1) + l2 * np.sin(phi + t1 + t2),
        ]
    )
    s, s1, s12 = np.sin(phi), np.sin(phi + t1), np.sin(phi + t1 + t2)
    c, c1, c12 = np.cos(phi), np.cos(phi + t1), np.cos(phi + t1 + t2)
    # Eq. (48) with the sign of its second row corrected (ERRATA), columns x, y, phi, th1, th2
    J = np.array(
        [
            [1, 0, -d * s - l1 * s1 - l2 * s12, -l1 * s1 - l2 * s12, -l2 * s12],
            [0, 1, d * c + l1 * c1 + l2 * c12, l1 * c1 + l2 * c12, l2 * c12],
        ]
    )
    return pos, J


def test_planar_kinematics_match_eq47():
    robot = make_robot("planar_2dof")
    rng = np.random.default_rng(47)
    cols = [0, 1, 2, robot.index("joint1"), robot.index("joint2")]
    for _ in range(20):
        q = robot.random_configuration(rng, base_range=3.0)
        pos, J47 = _planar_closed_form(q, robot)
        np.testing.assert_allclose(robot.end_effector_position(q)[:2], pos, atol=1e-12)
        J = robot.position_jacobian(q)[:2]
        np.testing.assert_allclose(J[:, cols], J47, atol=1e-12)
        others = np.setdiff1d(np.arange(robot.n), cols)
        np.testing.assert_allclose(J[:, others], 0.0, atol=1e-14)  # wheel angles do not move the hand


def test_omni_kinematics_match_eq54():
    robot = make_robot("omni_3dof")
    rng = np.random.default_rng(54)
    l1, l2, l3, R_r, H = 0.155, 0.5, 0.10, 0.0245, 0.2
    for _ in range(10):
        q = robot.random_configuration(rng)
        x, y, phi = q[:3]
        t1, t2, t3 = (q[robot.index(f"joint{k}")] for k in (1, 2, 3))
        reach = l2 * np.cos(t2) + l3 * np.cos(t2 + t3)
        expected = [
            x + reach * np.cos(phi + t1),
            y + reach * np.sin(phi + t1),
            R_r + H + l1 + l2 * np.sin(t2) + l3 * np.sin(t2 + t3),
        ]
        np.testing.assert_allclose(robot.end_effector_position(q), expected, atol=1e-12)


def test_platform_transform_and_frame_in_platform():
    robot = make_robot("planar_2dof")
    q = robot.neutral()
    q[:3] = [1.0, -2.0, 0.7]
    T = robot.transform_platform_to_world(q)
    np.testing.assert_allclose(T[:3, 3], [1.0, -2.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(T[:2, :2], [[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]], atol=1e-14)
    p = robot.frame_position_in_platform(q)
    np.testing.assert_allclose(p[:2], [0.25 + 0.5 + 0.3, 0.0], atol=1e-12)


def test_unknown_frame_lists_valid_frames():
    robot = make_robot("planar_2dof")
    with pytest.raises(mm_dyn.FrameNotFoundError, match="tool") as info:
        robot.jacobian(robot.neutral(), frame="hand")
    assert "hand" in str(info.value)
    assert isinstance(info.value, mm_dyn.MmDynError)
