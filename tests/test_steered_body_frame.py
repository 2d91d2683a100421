"""The steered bases' platform-frame KKT solve (mm_dyn.body_frame_steered) against the reduced form."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mm_dyn

from .test_steered import class_21, tricycle


def _robots(tmp_path):
    yield from (mm_dyn.load(name) for name in ("car_2dof", "swerve_2dof", "pr2_base_2dof"))
    yield class_21(tmp_path)  # one steered wheel with casters: class (2,1)
    yield tricycle()


def test_the_kkt_solve_with_the_platform_frame_rows_equals_the_reduced_form(tmp_path):
    """v' of forward_dynamics (A_b(β) ν' + Ȧ_b ν = 0 in Pinocchio's KKT solve) against K⁻¹(S τ + C)."""
    rng = np.random.default_rng(7)
    for robot in _robots(tmp_path):
        assert robot._steered_body is not None
        for _ in range(3):
            q = robot.random_configuration(rng)
            v, tau = rng.normal(size=robot.nv), rng.normal(size=robot.nu)
            ref = robot.reduced_dynamics(q, v).forward(tau)
            scale = max(1.0, np.abs(ref).max())
            # the PR2-type base's K reaches cond ~1e6: rounding of the reduced form's Cholesky
            assert np.abs(robot.forward_dynamics(q, v, tau) - ref).max() < 1e-10 * scale
            qdot, vdot = robot._qdot_vdot(q, v, tau)  # the simulation's right-hand side
            np.testing.assert_allclose(qdot, robot.qdot(q, v), atol=1e-12)
            assert np.abs(vdot - ref).max() < 1e-10 * scale
            # the platform-frame rows and their drift: A_b ν = 0 where the world-frame A q' = 0
            nu = robot._steered_body.velocity(q, v)
            assert np.abs(robot._steered_body.A @ nu).max() < 1e-12 * max(1.0, np.abs(nu).max())


def test_the_kkt_solve_refuses_a_singular_steering_as_the_reduced_form_does():
    """car_2dof with the front-left axle through the rear-left (drive) wheel's contact: the ICR on it."""
    robot = mm_dyn.load("car_2dof")
    q = robot.neutral()
    q[robot.index("front_left_steer_joint")] = math.pi / 2
    q = robot.consistent_steering(q)
    v, tau = np.ones(robot.nv), np.ones(robot.nu)
    with pytest.raises(mm_dyn.SingularConfigurationError, match="instantaneous centre of rotation"):
        robot.reduced_dynamics(q, v)
    with pytest.raises(mm_dyn.SingularConfigurationError, match="instantaneous centre of rotation"):
        robot.forward_dynamics(q, v, tau)
