"""Castor wheels: passive casters swinging round, powered casters (least-norm τ), bad casters, tiago_dual."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import simpson

import mm_dyn

CASTERS = [
    mm_dyn.Caster(swivel="caster_front_swivel_joint", wheel="caster_front_wheel_joint"),
    mm_dyn.Caster(swivel="caster_rear_swivel_joint", wheel="caster_rear_wheel_joint"),
]


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_casters_swing_round_to_trail_the_motion_with_the_energy_balance_holding():
    """From 90° off the direction of travel, both casters turn to trail (contact behind the swivel axis)."""
    robot = mm_dyn.load("caster_2dof")
    assert not robot.constraint.platform_frame_constant
    q0 = robot.neutral()
    sw = [robot.index(c.swivel) for c in CASTERS]
    q0[sw] = [math.pi / 2, -math.pi / 2]
    wheels = [robot.index("left_wheel_joint"), robot.index("right_wheel_joint")]
    cols = [robot.input_names.index("left_wheel_joint"), robot.input_names.index("right_wheel_joint")]
    arm = [robot.input_names.index("joint1"), robot.input_names.index("joint2")]

    def controller(t, q, v):  # drive forward at 0.5 m/s, hold the arm
        qdot = robot.qdot(q, v)
        tau = np.zeros(robot.nu)
        tau[cols] = 5.0 * (5.0 - qdot[wheels])
        tau[arm] = -20.0 * q[[robot.index("joint1"), robot.index("joint2")]] - 5.0 * qdot[[3, 4]]
        return tau

    traj = mm_dyn.simulate(robot, controller, q0, np.zeros(robot.nv), 3.0, 2e-3)
    # the contact trails the swivel axis at swivel angle 0 in this URDF (wheel 0.03 m behind the axis)
    for i in sw:
        assert abs(_wrap(traj.q[-1, i])) < 1e-3
    assert traj.q[-1, 0] > 1.0 and abs(traj.q[-1, 1]) < 0.05
    # energy balance: E(T) - E(0) = ∫ (input power - dissipated power) dt (no joint damping here)
    energy = traj.energy()
    work = simpson(traj.input_power() - traj.dissipated_power(), x=traj.t)  # 4th order, like RK4
    assert abs(energy[-1] - energy[0] - work) < 1e-4 * max(1.0, abs(work))


def test_zero_trail_is_a_clear_error(tmp_path):
    text = (mm_dyn.urdf_directory() / "caster_2dof.urdf").read_text()
    bad = tmp_path / "zero_trail.urdf"
    bad.write_text(text.replace('<origin xyz="-0.03 0 -0.07999999999999999"', '<origin xyz="0 0 -0.07999999999999999"'))
    platform = mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint", casters=CASTERS)
    with pytest.raises(mm_dyn.WheelError, match="zero trail"):
        mm_dyn.load(bad, platform, "tool")


def test_caster_joints_must_form_a_caster():
    with pytest.raises(mm_dyn.WheelError, match="carried directly by its swivel"):
        mm_dyn.load(
            "caster_2dof",
            mm_dyn.DifferentialDrive(
                "left_wheel_joint",
                "right_wheel_joint",
                casters=[mm_dyn.Caster("caster_front_swivel_joint", "caster_rear_wheel_joint")],
            ),
        )
    with pytest.raises(mm_dyn.WheelError, match=r"joint2.*not horizontal"):  # the planar arm's joints are vertical
        mm_dyn.load(
            "caster_2dof",
            mm_dyn.DifferentialDrive(
                "left_wheel_joint", "right_wheel_joint", casters=[mm_dyn.Caster("joint1", "joint2")]
            ),
        )
    with pytest.raises(mm_dyn.InvalidArgumentError, match="casters"):
        mm_dyn.DifferentialDrive("a", "b", casters=mm_dyn.Caster("c", "d"))


def test_powered_casters_make_an_over_actuated_omnidirectional_base_with_least_norm_torques():
    platform = mm_dyn.Omnidirectional([], casters=[mm_dyn.Caster(c.swivel, c.wheel, actuated=True) for c in CASTERS])
    robot = mm_dyn.load("caster_2dof", platform, locked_joints=["left_wheel_joint", "right_wheel_joint"])
    assert robot.reduced_velocity_names[:3] == ("platform_x", "platform_y", "platform_yaw")
    assert robot.nu == 6 and robot.nv == 5  # four caster joints and the arm drive five velocities
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        vdot = rng.normal(size=robot.nv)
        tau = robot.inverse_dynamics(q, v, vdot)
        r = robot.reduced_dynamics(q, v)
        np.testing.assert_allclose(r.S @ tau, r.K @ vdot - r.C, atol=1e-9)
        np.testing.assert_allclose(tau, np.linalg.pinv(r.S) @ (r.K @ vdot - r.C), atol=1e-9)  # least norm
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), vdot, atol=1e-9)


@pytest.mark.parametrize("name", ["caster_2dof", "tiago_dual"])
def test_closed_form_caster_basis_equals_the_jacobian_based_one(name):
    """F, F' in closed form (fast path) against -A_d⁻¹ A_i and -A_d⁻¹ Ȧ F from Pinocchio Jacobians."""
    from .test_wheels import build

    robot = build(name)
    cons = robot.constraint
    assert not cons.platform_frame_constant and cons.caster_basis is not None
    rng = np.random.default_rng(8)
    for _ in range(10):
        q = robot.random_configuration(rng)
        qdot = robot.qdot(q, rng.normal(size=robot.nv))
        np.testing.assert_allclose(cons.basis_at(q), cons.basis_general(q), atol=1e-12)
        np.testing.assert_allclose(cons.basis_dot(q, qdot), cons.basis_dot_general(q, qdot), atol=1e-11)
    with pytest.raises(mm_dyn.PlatformError, match="swivel angles"):
        cons.basis(0.3)


def test_wheel_free_planning_form_refuses_casters_instead_of_ignoring_them():
    robot = mm_dyn.load("caster_2dof")
    with pytest.raises(mm_dyn.PlatformError, match="casters"):
        robot.no_slip_matrix(robot.neutral())
    with pytest.raises(mm_dyn.PlatformError, match="casters"):
        robot.kinematic_indices  # noqa: B018


@pytest.mark.parametrize("name", ["caster_2dof", "tiago_dual"])
def test_caster_rows_are_affine_in_the_swivel_angle(name):
    """G(β) = G0 + cos(σβ) Gc + sin(σβ) Gs and its β-derivative, against the product/quotient-rule form."""
    from .test_wheels import build

    robot = build(name)
    rng = np.random.default_rng(11)
    for g in robot.constraint.caster_basis.casters:
        G0, Gc, Gs = g.affine()
        for beta in rng.uniform(-2 * np.pi, 2 * np.pi, 20):
            G, dG = g.rows(beta)
            sb = g.sign * beta
            np.testing.assert_allclose(G0 + np.cos(sb) * Gc + np.sin(sb) * Gs, G, atol=1e-12)
            np.testing.assert_allclose(g.sign * (np.cos(sb) * Gs - np.sin(sb) * Gc), dG, atol=1e-12)
        # and the derivative against a central difference of rows()
        h = 1e-6
        beta = rng.uniform(-np.pi, np.pi)
        fd = (g.rows(beta + h)[0] - g.rows(beta - h)[0]) / (2 * h)
        np.testing.assert_allclose(g.rows(beta)[1], fd, atol=1e-7)


@pytest.mark.parametrize("name", ["caster_2dof", "tiago_dual"])
def test_platform_frame_kkt_solve_equals_the_reduced_form_with_casters(name):
    """forward_dynamics (Pinocchio's KKT solve on the platform-frame model) against K v' = S τ + C."""
    from .test_wheels import build

    robot = build(name)
    rng = np.random.default_rng(12)
    for _ in range(10):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        tau = rng.normal(size=robot.nu)
        ref = robot.reduced_dynamics(q, v).forward(tau)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, tau), ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
