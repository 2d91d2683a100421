"""Skid steer (the ICR kinematic approximation): KKT against the written model, kinematics, derivatives, errors."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn

from .derivative_checks import forward_jacobians_by_differences, rel

URDF = mm_dyn.urdf_directory() / "mecanum_5dof.urdf"  # four wheels at (±0.228, ±0.158) m, axles along y
LEFT = ["wheel_front_left_joint", "wheel_rear_left_joint"]
RIGHT = ["wheel_front_right_joint", "wheel_rear_right_joint"]
ALPHA, X0 = 1.6, 0.05


@pytest.fixture(scope="module")
def husky_like():
    return mm_dyn.load(URDF, mm_dyn.SkidSteer(LEFT, RIGHT, track_factor=ALPHA, icr_offset=X0), "tool")


def _written_rows(robot, q, qdot):
    """Mandow et al.'s model written out in world coordinates at q, with its drift (φ' d/dφ of the rows) · q'."""
    m = robot.model
    d = m.createData()
    pin.forwardKinematics(m, d, pin.neutral(m))
    y = {j: d.oMi[m.getJointId(j)].translation[1] for j in LEFT + RIGHT}
    B = np.mean([y[j] for j in LEFT]) - np.mean([y[j] for j in RIGHT])
    r = 0.0475  # the URDF's wheel radius (make_urdf.py)
    i = {j: robot.index(j) for j in LEFT + RIGHT}
    c, s = math.cos(q[2]), math.sin(q[2])
    n = robot.n
    rows, dphi = [], []
    row = np.zeros(n)  # forward speed of the midline = mean rim speed
    row[:3] = [c, s, 0.0]
    row[i[LEFT[0]]] = row[i[RIGHT[0]]] = -r / 2
    rows.append(row)
    dphi.append(np.r_[-s, c, np.zeros(n - 2)])
    row = np.zeros(n)  # φ' = r (ω_R - ω_L) / (α B)
    row[2] = 1.0
    row[i[RIGHT[0]]], row[i[LEFT[0]]] = -r / (ALPHA * B), r / (ALPHA * B)
    rows.append(row)
    dphi.append(np.zeros(n))
    row = np.zeros(n)  # lateral velocity zero at x = x_0
    row[:3] = [-s, c, X0]
    rows.append(row)
    dphi.append(np.r_[-c, -s, np.zeros(n - 2)])
    for side in (LEFT, RIGHT):
        row = np.zeros(n)
        row[i[side[1]]], row[i[side[0]]] = 1.0, -1.0
        rows.append(row)
        dphi.append(np.zeros(n))
    A = np.array(rows)
    drift = qdot[2] * (np.array(dphi) @ qdot)
    return A, drift


def test_reduced_dynamics_match_a_kkt_solve_of_the_written_model(husky_like, rng):
    robot = husky_like
    E = np.zeros((robot.n, robot.nu))
    E[robot.input_indices, np.arange(robot.nu)] = 1.0
    for _ in range(3):
        q = robot.random_configuration(rng)
        v, tau = rng.normal(size=robot.nv), rng.normal(size=robot.nu)
        qdot = robot.qdot(q, v)
        A, drift = _written_rows(robot, q, qdot)
        assert np.abs(A @ qdot).max() < 1e-12
        M = robot.mass_matrix(q)
        k = A.shape[0]
        sol = np.linalg.solve(
            np.block([[M, A.T], [A, np.zeros((k, k))]]),
            np.concatenate([E @ tau - robot.bias_forces(q, qdot), -drift]),
        )
        got = robot.constrained_acceleration(q, v, tau)
        assert np.abs(got - sol[: robot.n]).max() < 1e-9 * max(1.0, np.abs(sol).max())
        # the body-frame fast path and the reduced form agree
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), robot.reduced_dynamics(q, v).forward(tau))


def test_turning_on_the_spot_turns_about_the_icr_line(husky_like):
    """Opposite side speeds: φ' = 2 r ω / (α B), the body's lateral velocity zero at x = x_0."""
    robot = husky_like
    q = robot.neutral()
    v = np.zeros(robot.nv)
    v[robot.reduced_velocity_names.index(LEFT[0])] = -2.0
    v[robot.reduced_velocity_names.index(RIGHT[0])] = 2.0
    qdot = robot.qdot(q, v)
    assert qdot[2] == pytest.approx(2 * 0.0475 * 2.0 / (ALPHA * 0.316), rel=1e-12)
    assert qdot[1] + X0 * qdot[2] == pytest.approx(0.0, abs=1e-14)
    assert qdot[robot.index(LEFT[1])] == pytest.approx(-2.0) and qdot[robot.index(RIGHT[1])] == pytest.approx(2.0)


def test_derivatives_match_central_differences(husky_like, rng):
    robot = husky_like
    q, v, tau = robot.random_configuration(rng), rng.normal(size=robot.nv), rng.normal(size=robot.nu)
    d = robot.forward_dynamics_derivatives(q, v, tau)
    Jq, Jv, Jt = forward_jacobians_by_differences(robot, q, v, tau, "full")
    assert max(rel(d.dvdot_dq, Jq), rel(d.dvdot_dv, Jv), rel(d.dvdot_dtau, Jt)) < 1e-6


def test_bad_skid_steer_input_is_a_clear_error():
    with pytest.raises(mm_dyn.InvalidArgumentError, match=r"left.*DifferentialDrive"):
        mm_dyn.SkidSteer(["wheel_front_left_joint"], RIGHT)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="track_factor"):
        mm_dyn.SkidSteer(LEFT, RIGHT, track_factor=0.8)
    with pytest.raises(mm_dyn.PlatformError, match="swap left= and right="):
        mm_dyn.load(URDF, mm_dyn.SkidSteer(RIGHT, LEFT), "tool")
    # four fixed wheels declared as rolling wheels: the error points to SkidSteer
    wheels = [mm_dyn.Wheel(j, "conventional") for j in LEFT + RIGHT]
    with pytest.raises(mm_dyn.PlatformError, match=r"SkidSteer\(left="):
        mm_dyn.load(URDF, mm_dyn.Omnidirectional(wheels), "tool")
