"""Simulation invariants: energy conservation, friction balance, constraints along the trajectory."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import simpson

import mm_dyn

from .conftest import ROBOT_NAMES, make_robot


def _rolling_invariant(robot, q):
    """A holonomic consequence of the rolling constraints, from the closed-form wheel kinematics [m]."""
    if isinstance(robot.platform, mm_dyn.DifferentialDrive):
        # phi' = r (w_right - w_left) / (2 b): b phi - r (theta_r - theta_l) / 2 is constant
        left, right = robot.wheels
        r, b = left.radius, abs(left.center_in_platform[1])
        return b * q[:, 2] - r * (q[:, right.index] - q[:, left.index]) / 2
    # three orthogonal wheels 120 deg apart at distance L: sum_i r w_i = -3 L phi'
    r, L = robot.wheels[0].radius, np.linalg.norm(robot.wheels[0].center_in_platform[:2])
    return r * q[:, robot.wheel_indices].sum(axis=1) + 3 * L * q[:, 2]


def assert_constraints_hold(robot, traj):
    """The integrated path itself (not F v re-evaluated) satisfies the wheel constraints.

    Rolling: a linear invariant of the constraints (rim travel [m]), kept by RK4 to round-off (1e-9 m).
    No slip: A(q_i) applied to a central difference of the integrated q is the
    O(dt²) truncation error of that difference: it drops 4× when the difference step halves.
    """
    if robot.k == 0:
        return
    inv = _rolling_invariant(robot, traj.q)
    assert np.abs(inv - inv[0]).max() < 1e-9
    viol = []
    for stride in (4, 2):
        i = np.arange(stride, len(traj.t) - stride, 50)
        h = traj.t[stride] - traj.t[0]
        qd = (traj.q[i + stride] - traj.q[i - stride]) / (2 * h)
        viol.append(max(np.abs(robot.constraint_matrix(traj.q[j]) @ d).max() for j, d in zip(i, qd, strict=True)))
    assert viol[1] < 1e-4
    assert 3.0 < viol[0] / viol[1] < 5.0, viol


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_energy_conserved_without_input_or_friction(name):
    robot = make_robot(name, friction=False)
    rng = np.random.default_rng(5)
    q0 = robot.random_configuration(rng)
    v0 = 0.5 * rng.normal(size=robot.nv)
    traj = mm_dyn.simulate(robot, None, q0, v0, t_final=10.0, dt=1e-3)
    E = traj.energy()
    kinetic0 = robot.kinetic_energy(q0, traj.qdot[0])
    drift = np.abs(E - E[0]).max() / kinetic0
    assert drift < 1e-6, drift
    assert_constraints_hold(robot, traj)


@pytest.mark.parametrize(
    ("name", "t_final", "dt"),
    # TIAGo's URDF damps its finger joints at ~4400 1/s: RK4 needs dt < 0.6 ms there.
    [("planar_2dof", 5.0, 1e-3), ("omni_3dof", 5.0, 1e-3), ("tiago", 1.0, 2e-4)],
)
def test_energy_lost_equals_dissipated_power(name, t_final, dt):
    robot = make_robot(name, friction=True)
    if not np.any(robot.damping):
        # planar_2dof has no joint friction in its URDF: give its joints some for this test
        robot = mm_dyn.load(name)
        robot.damping = np.where(np.arange(robot.n) >= 3, 0.3, 0.0)
    rng = np.random.default_rng(6)
    q0 = robot.random_configuration(rng)
    v0 = rng.normal(size=robot.nv)
    traj = mm_dyn.simulate(robot, None, q0, v0, t_final=t_final, dt=dt)
    E = traj.energy()
    lost = E[0] - E[-1]
    dissipated = simpson(traj.dissipated_power(), x=traj.t)
    assert lost > 0
    assert abs(lost - dissipated) < 1e-6 * dissipated, (lost, dissipated)
    assert_constraints_hold(robot, traj)


def test_work_of_inputs_balances_energy():
    """With a torque input and friction: E(T) - E(0) = ∫ τᵀ q'_u dt - ∫ q'ᵀ D q' dt."""
    robot = make_robot("omni_3dof")

    def ctrl(t, q, v):
        return 0.5 * np.sin(np.arange(robot.nu) + 2 * t)

    rng = np.random.default_rng(8)
    traj = mm_dyn.simulate(robot, ctrl, robot.random_configuration(rng), np.zeros(robot.nv), 4.0, 1e-3)
    E = traj.energy()
    balance = simpson(traj.input_power(), x=traj.t) - simpson(traj.dissipated_power(), x=traj.t)
    assert abs((E[-1] - E[0]) - balance) < 1e-6 * max(1.0, abs(balance))


def test_adaptive_integrator_agrees_with_rk4():
    robot = make_robot("planar_2dof")
    rng = np.random.default_rng(9)
    q0 = robot.random_configuration(rng)
    v0 = rng.normal(size=robot.nv)
    a = mm_dyn.simulate(robot, None, q0, v0, 1.0, 1e-3)
    b = mm_dyn.simulate(robot, None, q0, v0, 1.0, 1e-2, method="DOP853")
    np.testing.assert_allclose(a.q[::10], b.q, atol=1e-7)
    assert b.info["evaluations"] > 0


def test_trajectory_fields_have_documented_shapes():
    robot = make_robot("omni_3dof")
    traj = mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 0.05, 1e-2)
    N = 6
    assert traj.t.shape == (N,)
    assert traj.q.shape == (N, robot.n)
    assert traj.v.shape == (N, robot.nv)
    assert traj.qdot.shape == (N, robot.n)
    assert traj.tau.shape == (N, robot.nu)
    assert traj.ee_position.shape == (N, 3)
    np.testing.assert_allclose(traj.ee_position[0], robot.end_effector_position(robot.neutral()))


def test_controller_with_wrong_output_is_reported():
    robot = make_robot("planar_2dof")
    with pytest.raises(mm_dyn.ShapeError, match="controller output"):
        mm_dyn.simulate(robot, lambda t, q, v: np.zeros(3), robot.neutral(), np.zeros(robot.nv), 0.1)
    with pytest.raises(mm_dyn.SimulationError, match="non-finite"):
        mm_dyn.simulate(robot, lambda t, q, v: np.full(robot.nu, np.nan), robot.neutral(), np.zeros(robot.nv), 0.1)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="rk4"):
        mm_dyn.simulate(robot, None, robot.neutral(), np.zeros(robot.nv), 0.1, method="euler")
