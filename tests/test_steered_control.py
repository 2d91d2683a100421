"""Steered bases under the existing control laws, a trajectory optimisation and an MPC run (parking-like goals)."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn
from mm_dyn.controllers import (
    ComputedTorqueController,
    Constant,
    ControlLawNotApplicableError,
    SlidingModeController,
    TwoStepController,
)


@pytest.mark.parametrize("name", ["car_2dof", "swerve_2dof", "pr2_base_2dof"])
def test_joint_space_laws_are_refused_with_their_reason(name):
    robot = mm_dyn.load(name)
    ref = Constant(np.zeros(robot.nv))
    with pytest.raises(ControlLawNotApplicableError, match="does not integrate to the platform pose"):
        ComputedTorqueController(robot, ref)
    with pytest.raises(ControlLawNotApplicableError, match="does not integrate to the platform pose"):
        SlidingModeController(robot, ref, gain=1.0)


def _start(robot, steer: float) -> np.ndarray:
    q0 = robot.neutral()
    for s in robot.steered:
        if s.independent:
            q0[s.steer_index] = steer
    return robot.consistent_steering(q0)


def _parking(robot, q0, horizon, nodes, iterations, goal=(0.0, 0.4, 0.0)):
    oc = pytest.importorskip("mm_dyn.optimal_control")
    opt = oc.TrajectoryOptimizer(
        robot,
        lambda: [oc.TorqueRegularization(1e-2), oc.VelocityRegularization(1e-3), oc.JointPositionLimits(1e3)],
        lambda: [oc.PlatformPoseCost(goal, 1e3), oc.VelocityRegularization(1e1)],
        horizon=horizon,
        nodes=nodes,
        integrator="rk4",
    )
    return opt, opt.solve(q0, np.zeros(robot.nv), max_iterations=iterations)


@pytest.mark.slow
def test_swerve_base_moves_sideways_by_trajectory_optimisation_and_replays_without_slip():
    """Goal 0.4 m beside the start, heading kept: the swerve base crabs there; replayed open loop at 2 ms."""
    oc = pytest.importorskip("mm_dyn.optimal_control")
    robot = mm_dyn.load("swerve_2dof")
    q0 = _start(robot, 0.3)
    opt, res = _parking(robot, q0, 2.0, 20, 100)
    assert res.converged
    np.testing.assert_allclose(res.xs[-1, :3], [0.0, 0.4, 0.0], atol=2e-3)
    traj = mm_dyn.simulate(robot, oc.ReplayController(res), q0, np.zeros(robot.nv), opt.horizon, 2e-3)
    assert np.abs(traj.constraint_violation()).max() < 1e-8
    np.testing.assert_allclose(traj.q[-1, :3], [0.0, 0.4, 0.0], atol=2e-2)


@pytest.mark.slow
def test_car_parks_beside_its_start_by_trajectory_optimisation():
    """Parallel parking 0.4 m to the left: the optimiser backs up with one lock and comes in with the other."""
    robot = mm_dyn.load("car_2dof")
    q0 = _start(robot, 0.3)
    iL = robot.index("front_left_steer_joint")
    _, res = _parking(robot, q0, 3.0, 30, 150)
    np.testing.assert_allclose(res.xs[-1, :3], [0.0, 0.4, 0.0], atol=5e-3)
    assert res.xs[:, 0].min() < -0.2  # it reversed
    assert res.xs[:, iL].max() > 0.3 and res.xs[:, iL].min() < -0.3  # with both locks


@pytest.mark.slow
def test_mpc_drives_the_swerve_base_to_a_goal_beside_it():
    """Receding horizon (1.5 s, 15 nodes, 3 iterations per period) towards 0.3 m to the left, heading kept."""
    oc = pytest.importorskip("mm_dyn.optimal_control")
    robot = mm_dyn.load("swerve_2dof")
    q0 = _start(robot, 0.3)
    goal = (0.0, 0.3, 0.0)
    ctrl = oc.MPCController(
        robot,
        lambda: [oc.TorqueRegularization(1e-2), oc.VelocityRegularization(1e-2)],
        lambda: [oc.PlatformPoseCost(goal, 1e3), oc.VelocityRegularization(1e1)],
        horizon=1.5,
        nodes=15,
        iterations=3,
        first_iterations=50,
    )
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 3.0, 1e-2)
    assert np.abs(traj.constraint_violation()).max() < 1e-8
    distance = np.linalg.norm(traj.q[:, :2] - goal[:2], axis=1)
    assert distance[-1] < 0.08 and np.all(np.diff(distance[::25]) < 0)  # closing in, every 0.25 s
    assert np.abs(traj.q[:, 2]).max() < 0.15


@pytest.mark.parametrize(
    ("name", "integrated"),
    [("swerve_2dof", False), pytest.param("car_2dof", True, marks=pytest.mark.slow)],
)
def test_action_models_against_crocoddyl_numdiff(name, integrated):
    """The Crocoddyl models of a steered base (the general path, F(q) of the steering angles) against NumDiff."""
    crocoddyl = pytest.importorskip("crocoddyl")
    oc = pytest.importorskip("mm_dyn.optimal_control")
    from .derivative_checks import numdiff_errors

    robot = mm_dyn.load(name)
    costs = [oc.TorqueRegularization(1e-2), oc.VelocityRegularization(1e-2), oc.PlatformPoseCost((0.3, 0.2, 0.1))]
    if integrated:
        model = oc.integrated_action_model(robot, costs, 0.05, integrator="rk4")
        numdiff = crocoddyl.ActionModelNumDiff(model)
    else:
        model = oc.differential_action_model(robot, costs)
        numdiff = crocoddyl.DifferentialActionModelNumDiff(model)
    data, ndata = model.createData(), numdiff.createData()
    rng = np.random.default_rng(17)
    x = np.concatenate([robot.random_configuration(rng), rng.normal(size=robot.nv)])
    errors = numdiff_errors(model, numdiff, data, ndata, x, rng.normal(size=robot.nu))
    assert max(errors.values()) < 1e-4, errors
    steer = [s.steer_index for s in robot.steered]
    rows = slice(robot.n, None) if integrated else slice(None)
    assert np.abs(data.Fx[rows, steer]).max() > 1e-3  # v' (v⁺) moves with the steering angles


def test_inverse_dynamics_derivatives_of_the_over_actuated_swerve_base(rng):
    """Least-norm τ of eight inputs for five reduced velocities: its derivatives against central differences."""
    from .derivative_checks import central, rel

    robot = mm_dyn.load("swerve_2dof")
    q, v, vd = robot.random_configuration(rng), rng.normal(size=robot.nv), rng.normal(size=robot.nv)
    d = robot.inverse_dynamics_derivatives(q, v, vd)
    Jq = central(lambda x: robot.inverse_dynamics(x, v, vd), q, 1e-6)
    Jv = central(lambda x: robot.inverse_dynamics(q, x, vd), v, 1e-6)
    Ja = central(lambda x: robot.inverse_dynamics(q, v, x), vd, 1e-6)
    assert max(rel(d.dtau_dq, Jq), rel(d.dtau_dv, Jv), rel(d.dtau_dvdot, Ja)) < 1e-6


@pytest.mark.parametrize("name", ["car_2dof", "swerve_2dof", "pr2_base_2dof"])
def test_two_step_decoupling_is_refused_on_a_base_of_mobility_one(name, rng):
    robot = mm_dyn.load(name)
    with pytest.raises(ControlLawNotApplicableError, match=r"degree of mobility 1.*singular at every configuration"):
        TwoStepController(robot, end_effector_reference=Constant(np.zeros(2)))
    # the reason holds: the base rates (x', y', phi') = F[:3] v span one direction at any steering
    for _ in range(3):
        assert np.linalg.matrix_rank(robot.F(robot.random_configuration(rng))[:3], tol=1e-9) == 1
