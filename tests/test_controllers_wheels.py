"""Control laws on the new bases: computed torque and sliding mode on mecanum, two-step on casters."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn
from mm_dyn.controllers import (
    ComputedTorqueController,
    Constant,
    ControlLawNotApplicableError,
    Ramp,
    SlidingModeController,
    Stack,
    StraightLine,
    TwoStepController,
)
from mm_dyn.controllers.references import Circle, SmoothStart

from .test_controllers import planar_setup


def _mecanum_reference():
    return Stack([StraightLine([0, 0], [0.1, 0.2]), Ramp(0.0, 0.1)] + [Ramp(0.2, 0.05) for _ in range(5)])


def test_computed_torque_on_mecanum_gives_the_designed_error_dynamics():
    """Plant = model: each error follows e'' + 2λe' + λ²e = 0, e(t) = (e0 + (e0' + λ e0) t) e^{-λt}."""
    robot = mm_dyn.load("mecanum_5dof")
    assert robot.nu == 9 and robot.nv == 8  # four wheels drive three base rates: least-norm τ
    ref = _mecanum_reference()
    lam = 3.0
    ctrl = ComputedTorqueController(robot, ref, lam)
    idx = robot.independent_indices
    q0 = robot.neutral()
    e0 = np.array([0.05, -0.04, 0.03, 0.1, -0.1, 0.05, 0.08, -0.05])
    q0[idx] = ref.position(0.0) + e0
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 1.0, 1e-3)
    edot0 = -ref.velocity(0.0)
    t = traj.t[:, None]
    e_pred = (e0 + (edot0 + lam * e0) * t) * np.exp(-lam * t)
    e_sim = traj.q[:, idx] - ref.position(traj.t)
    assert np.abs(e_sim - e_pred).max() < 1e-6


def test_sliding_mode_on_mecanum_decreases_the_lyapunov_function():
    """V = ½ sᵀ K s with V' ≤ -Σ η_i |s_i| (Eq. 46) along a simulated trajectory (sgn law)."""
    robot = mm_dyn.load("mecanum_5dof")
    ref = _mecanum_reference()
    idx = robot.independent_indices
    q0 = robot.neutral()
    q0[idx] = ref.position(0.0) + 0.02
    eta = 0.5 * np.diag(robot.reduced_dynamics(q0, np.zeros(robot.nv)).K)
    ctrl = SlidingModeController(robot, ref, 2.0, gain=eta, eta=eta, boundary_layer=None)
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 0.03, 1e-4)
    V = np.empty(len(traj.t))
    bound = np.empty(len(traj.t))
    for i, (t, q, v) in enumerate(zip(traj.t, traj.q, traj.v, strict=True)):
        s = ctrl.sliding_surface(t, q, v)
        V[i] = 0.5 * s @ robot.reduced_dynamics(q, v).K @ s
        bound[i] = eta @ np.abs(s)
    dV = np.gradient(V, traj.t)
    assert np.all(dV[1:-1] <= -0.9 * bound[1:-1])


def test_two_step_on_the_caster_robot_tracks_with_the_designed_dynamics():
    """caster_2dof: step 1 (61) gives v' = u on the true model; the set point tracks a circle."""
    robot = mm_dyn.load("caster_2dof")
    sp, th1, th2 = planar_setup(robot)  # same arm and platform as planar_2dof
    ref = SmoothStart(Circle.through(sp, sp + np.array([0.0, 0.8]), 0.25), 1.0)
    ctrl = TwoStepController(robot, sp, end_effector_reference=ref, alpha=(9.0, 6.0))
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = robot.random_configuration(rng)
        q[3], q[4] = th1 + 0.2 * rng.normal(), th2 + 0.2 * rng.normal()
        v = rng.normal(size=robot.nv)
        u = ctrl.step2(0.5, q, v)
        np.testing.assert_allclose(robot.forward_dynamics(q, v, ctrl(0.5, q, v)), u, atol=1e-9)
    q0 = robot.neutral()
    q0[3], q0[4] = th1, th2
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 2.0, 2e-3)
    ee_err = np.linalg.norm(traj.ee_position[:, :2] - ref.position(traj.t), axis=1)
    assert ee_err[-1] < 1e-3


def test_laws_that_do_not_apply_say_why():
    ref = Constant(np.zeros(4))
    with pytest.raises(ControlLawNotApplicableError, match="nonholonomic"):
        ComputedTorqueController(mm_dyn.load("caster_2dof"), ref)
    passive = mm_dyn.load("mecanum_5dof", passive_joints=["arm_joint5"])
    with pytest.raises(ControlLawNotApplicableError, match=r"under-actuated.*arm_joint5"):
        ComputedTorqueController(passive, Constant(np.zeros(passive.nv)))
    with pytest.raises(ControlLawNotApplicableError, match="under-actuated"):
        SlidingModeController(passive, Constant(np.zeros(passive.nv)), gain=1.0)
