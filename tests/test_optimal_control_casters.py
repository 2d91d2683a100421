"""Crocoddyl action models where F depends on the caster swivel angles (caster_2dof), and a solve through them."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import mm_dyn

crocoddyl = pytest.importorskip("crocoddyl")  # in the test extra; the skip only guards a bare install

from mm_dyn.optimal_control import (  # noqa: E402
    FramePositionCost,
    ReplayController,
    TorqueRegularization,
    TrajectoryOptimizer,
    VelocityRegularization,
    differential_action_model,
    integrated_action_model,
)

from .derivative_checks import numdiff_errors  # noqa: E402
from .test_derivatives_casters import _robot  # noqa: E402
from .test_optimal_control import _all_costs, _state  # noqa: E402

#: passive casters on a differential drive (caster_2dof); powered casters (v holds the base rates)
ROBOTS = ("caster_2dof", "powered_casters")


@functools.cache
def _load(name):
    r = _robot(name)
    assert not r.constraint.platform_frame_constant  # F(q) depends on the swivel angles
    return r


@pytest.fixture(scope="module")
def robot():
    return _load("caster_2dof")


def _swivels(robot):
    return [i for i in robot.constraint.configuration_indices.tolist() if i != 2]


def _costs(robot):
    if robot.n > 20:  # tiago_dual: the frame, torque and velocity terms (NumDiff's cost grows with nx)
        return [FramePositionCost([1.0, 0.5, 0.8], 10.0), TorqueRegularization(1e-2), VelocityRegularization(1e-2)]
    return _all_costs(robot)


@pytest.mark.parametrize(
    ("name", "variant", "states"),
    [(name, variant, 3) for name in ROBOTS for variant in ("full", "no_coupling", "decoupled")]
    + [("tiago_dual", "full", 1)],
)
def test_differential_calc_diff_against_crocoddyl_numdiff(name, variant, states):
    """calcDiff at random states (random swivel angles) against DifferentialActionModelNumDiff."""
    robot = _load(name)
    model = differential_action_model(robot, _costs(robot), model=variant)
    numdiff = crocoddyl.DifferentialActionModelNumDiff(model)
    data, ndata = model.createData(), numdiff.createData()
    rng = np.random.default_rng(11)
    n = robot.n
    for _ in range(states):
        x, u = _state(robot, rng)
        errors = numdiff_errors(model, numdiff, data, ndata, x, u)
        np.testing.assert_allclose(data.xout, robot.forward_dynamics(x[:n], x[n:], u, model=variant))
        assert data.cost == pytest.approx(ndata.cost, rel=1e-12)
        assert max(errors.values()) < 1e-4, errors
        assert np.abs(data.Fx[:, _swivels(robot)]).max() > 1e-3  # v' depends on the swivel angles


@pytest.mark.parametrize(
    ("name", "integrator", "variant"),
    [
        ("caster_2dof", "euler", "full"),
        ("caster_2dof", "rk4", "full"),
        ("caster_2dof", "euler", "decoupled"),
        ("powered_casters", "rk4", "full"),
    ],
)  # the RK4 chain rule is the variant's f, A, B per stage: RK4 with a partial model adds no new code path
def test_integrated_calc_diff_against_crocoddyl_numdiff(name, integrator, variant):
    """∂x⁺/∂x, ∂x⁺/∂τ through q' = F(q) v with ∂(F v)/∂β against ActionModelNumDiff."""
    robot = _load(name)
    dt = 0.05
    model = integrated_action_model(robot, _costs(robot), dt, integrator=integrator, model=variant)
    numdiff = crocoddyl.ActionModelNumDiff(model)
    data, ndata = model.createData(), numdiff.createData()
    rng = np.random.default_rng(13)
    n = robot.n
    for _ in range(3):
        x, u = _state(robot, rng)
        errors = numdiff_errors(model, numdiff, data, ndata, x, u)
        assert max(errors.values()) < 1e-4, errors
        # the q⁺ rows move with the swivel angles (∂(F(q) v)/∂β ≠ 0), not only with the heading
        assert np.abs(data.Fx[:n, _swivels(robot)]).max() > 1e-3 * dt
    if integrator == "euler":  # x⁺ = x + dt [F(q) v; v']
        x, u = _state(robot, rng)
        model.calc(data, x, u)
        q, v = x[:n], x[n:]
        expected = x + dt * np.concatenate([robot.qdot(q, v), robot.forward_dynamics(q, v, u, model=variant)])
        np.testing.assert_allclose(data.xnext, expected, rtol=1e-12, atol=1e-12)


def test_reach_a_goal_with_casters_and_replay(robot):
    """caster_2dof, casters swivelled off the rolling direction: end effector 0.5 m ahead, replayed open loop."""
    q0 = robot.neutral()
    q0[robot.arm_indices[1]] = 1.0
    swivels = _swivels(robot)
    q0[swivels] = [0.7, -1.2]
    v0 = np.zeros(robot.nv)
    goal = robot.end_effector_position(q0) + np.array([0.5, 0.0, 0.0])
    opt = TrajectoryOptimizer(
        robot,
        lambda: [TorqueRegularization(1e-2), VelocityRegularization(1e-3)],
        lambda: [FramePositionCost(goal, 1e4), VelocityRegularization(1e2)],
        horizon=1.5,
        nodes=10,
        integrator="rk4",
    )
    res = opt.solve(q0, v0, max_iterations=200)
    assert res.converged and res.iterations < 200 and res.stop < opt.threshold
    assert np.all(np.abs(res.us) <= opt.u_ub + 1e-9)
    assert np.linalg.norm(res.trajectory.ee_position[-1] - goal) < 1e-3
    n = robot.n
    for k in (0, 5, 10):
        np.testing.assert_allclose(res.trajectory.qdot[k], robot.qdot(res.xs[k, :n], res.xs[k, n:]), atol=1e-12)
    # open loop through the simulator (RK4 at 1 ms, τ held over each node)
    traj = mm_dyn.simulate(robot, ReplayController(res), q0, v0, opt.horizon, 1e-3)
    assert np.linalg.norm(traj.ee_position[-1] - goal) < 1e-2
    np.testing.assert_allclose(traj.tau[::150][:-1], res.us, atol=0)
    assert np.abs(traj.constraint_violation()).max() < 1e-8
    assert np.abs(traj.q[-1, swivels] - q0[swivels]).min() > 0.5  # the casters swung round on the way
    np.testing.assert_allclose(traj.q[-1], res.xs[-1, :n], atol=2e-2)  # the node states, integrated at 1 ms
