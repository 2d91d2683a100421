"""Crocoddyl action models against Crocoddyl's own finite differences; trajectory optimisation and MPC."""

from __future__ import annotations

import sys

import crocoddyl  # in the test extra
import numpy as np
import pytest

import mm_dyn
from mm_dyn.optimal_control import (
    FramePlacementCost,
    FramePositionCost,
    JointPositionLimits,
    JointVelocityLimits,
    MPCController,
    PlatformPoseCost,
    ReplayController,
    StateCost,
    TorqueRegularization,
    TrajectoryOptimizer,
    VelocityRegularization,
    differential_action_model,
    integrated_action_model,
)
from mm_dyn.optimal_control.replay import _SampleAndHold

from .conftest import make_robot
from .derivative_checks import numdiff_errors


def _all_costs(robot):
    return [
        FramePositionCost([1.0, 0.5, 0.3], 10.0),
        FramePlacementCost(np.eye(4), 1.0),
        PlatformPoseCost([0.1, 0.2, 0.3], 1.0),
        StateCost(robot.arm_indices[:2], np.zeros(2), np.zeros(robot.nv), 2.0),
        TorqueRegularization(1e-2),
        VelocityRegularization(1e-2),
        JointPositionLimits(10.0, margin=1.0),
        JointVelocityLimits(1.0, scale=0.05),
    ]


def _state(robot, rng):
    return np.concatenate([robot.random_configuration(rng), 2.0 * rng.normal(size=robot.nv)]), rng.normal(size=robot.nu)


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "omni_ur5"])
@pytest.mark.parametrize("variant", ["full", "no_coupling", "decoupled"])
def test_differential_calc_diff_against_crocoddyl_numdiff(name, variant):
    """calcDiff against DifferentialActionModelNumDiff (its Hessians by differences cost O(nx²) calcs: small trees)."""
    robot = make_robot(name)
    model = differential_action_model(robot, _all_costs(robot), model=variant)
    numdiff = crocoddyl.DifferentialActionModelNumDiff(model)
    data, ndata = model.createData(), numdiff.createData()
    rng = np.random.default_rng(5)
    for _ in range(3):
        x, u = _state(robot, rng)
        errors = numdiff_errors(model, numdiff, data, ndata, x, u)
        np.testing.assert_allclose(data.xout, robot.forward_dynamics(x[: robot.n], x[robot.n :], u, model=variant))
        assert data.cost == pytest.approx(ndata.cost, rel=1e-12)
        assert max(errors.values()) < 1e-4, errors


def test_input_offset_enters_the_dynamics_only():
    """x' = f(x, τ + τ_b): xout and Fx move with τ_b, the cost does not; calcDiff still matches NumDiff."""
    robot = make_robot("omni_3dof")
    model = differential_action_model(robot, _all_costs(robot))
    data = model.createData()
    rng = np.random.default_rng(4)
    x, u = _state(robot, rng)
    tau_b = rng.normal(size=robot.nu)
    model.calc(data, x, u)
    cost0 = data.cost
    model.input_offset = tau_b
    model.calc(data, x, u)
    model.calcDiff(data, x, u)
    q, v = x[: robot.n], x[robot.n :]
    np.testing.assert_allclose(data.xout, robot.forward_dynamics(q, v, u + tau_b), rtol=1e-12)
    assert data.cost == cost0
    numdiff = crocoddyl.DifferentialActionModelNumDiff(model)
    errors = numdiff_errors(model, numdiff, data, numdiff.createData(), x, u, keys=("Fx", "Fu"))
    assert max(errors.values()) < 1e-4, errors


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_integrated_calc_diff_against_crocoddyl_numdiff(integrator):
    robot = make_robot("omni_3dof")
    model = integrated_action_model(robot, _all_costs(robot), 0.05, integrator=integrator)
    numdiff = crocoddyl.ActionModelNumDiff(model)
    data, ndata = model.createData(), numdiff.createData()
    rng = np.random.default_rng(9)
    for _ in range(3):
        x, u = _state(robot, rng)
        errors = numdiff_errors(model, numdiff, data, ndata, x, u)
        assert max(errors.values()) < 1e-4, errors
    # Euler step is x + dt [F v; v']
    x, u = _state(robot, rng)
    if integrator == "euler":
        model.calc(data, x, u)
        q, v = x[: robot.n], x[robot.n :]
        expected = x + 0.05 * np.concatenate([robot.qdot(q, v), robot.forward_dynamics(q, v, u)])
        np.testing.assert_allclose(data.xnext, expected, rtol=1e-12, atol=1e-12)


def test_reach_two_metres_within_torque_bounds_and_replay():
    """planar_2dof: end-effector goal 2 m ahead; wheel effort limits lowered to 2.5 N·m so the bounds bind."""
    robot = mm_dyn.load("planar_2dof")
    effort = np.array(robot.model.effortLimit)
    effort[robot.wheel_indices] = 2.5
    robot.model.effortLimit = effort
    q0 = robot.neutral()
    q0[robot.index("joint2")] = 1.0
    v0 = np.zeros(robot.nv)
    goal = robot.end_effector_position(q0) + np.array([2.0, 0.0, 0.0])
    opt = TrajectoryOptimizer(
        robot,
        lambda: [TorqueRegularization(1e-2), VelocityRegularization(1e-3)],
        lambda: [FramePositionCost(goal, 1e4), VelocityRegularization(1e2)],
        horizon=3.0,
        nodes=30,
        integrator="rk4",
    )
    res = opt.solve(q0, v0, max_iterations=400)
    assert res.converged and res.iterations < 400 and res.stop < opt.threshold
    bound = effort[robot.input_indices]
    assert np.all(np.abs(res.us) <= bound + 1e-9)
    assert np.abs(res.us[:, -2:]).max() > 0.99 * 2.5  # the wheel bounds are active
    assert np.linalg.norm(res.trajectory.ee_position[-1] - goal) < 1e-3
    assert isinstance(res.trajectory, mm_dyn.Trajectory)
    # open loop through the simulator (RK4 at 1 ms, τ held over each node)
    traj = mm_dyn.simulate(robot, ReplayController(res), q0, v0, opt.horizon, 1e-3)
    assert np.linalg.norm(traj.ee_position[-1] - goal) < 1e-2
    np.testing.assert_allclose(traj.tau[::100][:-1], res.us, atol=0)
    assert np.abs(traj.constraint_violation()).max() < 1e-8


def test_sample_and_hold_follows_the_rk4_stage_pattern():
    hold = _SampleAndHold(0.01)
    h = 0.005
    samples = []
    for i in range(4):  # simulate's call order: t_i, t_i + h/2 (twice), t_i + h
        t = i * h
        for ts in (t, t + h / 2, t + h / 2, t + h):
            if hold.new_sample(ts):
                samples.append(round(ts, 9))
    assert samples == [0.0, 0.01]  # the step-end stage at 0.01 holds; the next step's first stage samples


def test_mpc_tracks_a_line_with_another_plant():
    """MPC believing in omni_3dof drives omni_3dof_real (Table 2 mismatch) along a line of the platform."""
    plant, est = mm_dyn.load("omni_3dof_real"), mm_dyn.load("omni_3dof")
    q0 = est.neutral()
    q0[est.arm_indices] = [0.0, 0.4, -0.8]
    goal = q0.copy()

    def q_ref(t):
        g = goal.copy()
        g[0] = 0.1 * t
        return g

    idx = np.arange(est.n)[np.isin(np.arange(est.n), est.independent_indices)]
    ctrl = MPCController(
        est,
        lambda: [StateCost(idx, lambda t: q_ref(t)[idx], weight=1e3, v_reference=None), TorqueRegularization(1e-3)],
        lambda: [StateCost(idx, lambda t: q_ref(t)[idx], weight=1e3)],
        horizon=0.5,
        nodes=25,
        iterations=1,
    )
    traj = mm_dyn.simulate(plant, ctrl, q0, np.zeros(est.nv), 1.0, 4e-3)
    err = traj.q[:, 0] - 0.1 * traj.t
    assert np.sqrt(np.mean(err**2)) < 5e-3
    assert len(ctrl.solve_times) == 51  # one solve per 20 ms period, t = 0, 0.02, ..., 1.0
    assert all(i <= 1 for i in ctrl.iterations_used[1:])
    assert np.abs(traj.constraint_violation()).max() < 1e-8


@pytest.mark.slow  # 5-7 s each
@pytest.mark.parametrize("mu", [1e-9, None])
def test_mpc_torque_does_not_alternate_on_a_redundant_task(mu):
    """planar_2dof tracks the 5.3 circle with its end effector alone (2 of 4 inputs free).

    With one FDDP iteration per period and μ = 1e-9, the step in the nearly free directions
    overshoots after about 2 s: the applied torque changes by tenths of a N·m from one 20 ms
    period to the next. The default μ of the warm-started solves keeps the changes at the
    smooth tracking rate (a few mN·m per period).
    """
    from mm_dyn.experiments import two_step as ts_exp  # noqa: PLC0415

    robot = mm_dyn.load("planar_2dof")
    task = {t.name: t for t in ts_exp.make_tasks(robot, ts_exp.geometry(robot))}["circle"]

    def costs(running=True):
        c = [FramePositionCost(lambda t: task.desired_ee(np.atleast_1d(t))[0], 1e4, axes="xy")]
        return [*c, TorqueRegularization(1e-3), VelocityRegularization(1e-3)] if running else c

    kwargs = {} if mu is None else {"regularization": mu}
    ctrl = MPCController(robot, costs, lambda: costs(False), horizon=1.0, nodes=50, **kwargs)
    traj = mm_dyn.simulate(robot, ctrl, task.q0, np.zeros(robot.nv), 4.0, 4e-3)
    applied, t = traj.tau[::5], traj.t[::5]  # one value per 20 ms period
    change = np.abs(np.diff(applied, axis=0)).max(axis=1)[t[1:] > 3.0]
    err = np.linalg.norm(traj.ee_position[:, :2] - task.desired_ee(traj.t), axis=1)
    assert np.sqrt(np.mean(err**2)) < 1e-4  # tracking is fine either way
    if mu is None:
        assert np.median(change) < 0.02, np.median(change)
    else:
        assert np.median(change) > 0.1, np.median(change)


@pytest.mark.slow  # 5-9 s: a 2 s MPC run
def test_mpc_sampling_faster_than_the_nodes_respects_torque_bounds():
    """Period 10 ms over 20 ms nodes (the warm start shifts by half a node); tight wheel bounds stay respected."""
    robot = mm_dyn.load("planar_2dof")
    effort = np.array(robot.model.effortLimit)
    effort[robot.wheel_indices] = 1.0
    robot.model.effortLimit = effort
    q0 = robot.neutral()
    q0[robot.index("joint2")] = 1.0
    p0 = robot.end_effector_position(q0)
    goal = p0 + np.array([0.3, 0.0, 0.0])
    ctrl = MPCController(
        robot,
        lambda: [FramePositionCost(goal, 1e3), TorqueRegularization(1e-3), VelocityRegularization(1e-2)],
        lambda: [FramePositionCost(goal, 1e3)],
        horizon=1.0,
        nodes=50,
        period=0.01,
    )
    traj = mm_dyn.simulate(robot, ctrl, q0, np.zeros(robot.nv), 2.0, 2e-3)
    assert len(ctrl.solve_times) == 201  # t = 0, 0.01, ..., 2.0
    wheels = np.abs(traj.tau[:, -2:])
    assert wheels.max() <= 1.0 + 1e-12
    assert wheels.max() > 0.99  # the bound binds
    held = traj.tau[:-1].reshape(200, 5, robot.nu)  # τ held over each 10 ms period (5 simulation steps)
    np.testing.assert_array_equal(held[:, 1:], held[:, :-1])
    assert np.linalg.norm(traj.ee_position[-1] - goal) < 1e-3
    with pytest.raises(mm_dyn.InvalidArgumentError, match="period"):
        MPCController(robot, [TorqueRegularization()], horizon=1.0, nodes=50, period=0.04)
    for bad in (-1e-4, float("nan"), float("inf"), "1e-4", True):
        with pytest.raises(mm_dyn.InvalidArgumentError, match="regularization"):
            MPCController(robot, [TorqueRegularization()], horizon=1.0, nodes=50, regularization=bad)


def test_errors(monkeypatch):
    robot = make_robot("planar_2dof")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="integrator"):
        integrated_action_model(robot, [], 0.1, integrator="midpoint")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="axes"):
        FramePositionCost([0, 0], axes="xq")
    with pytest.raises(mm_dyn.FrameNotFoundError):
        differential_action_model(robot, [FramePositionCost([0, 0, 0], frame="nope")])
    with pytest.raises(mm_dyn.ModelVariantError):
        TrajectoryOptimizer(robot, [], model="rigid")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="CostTerm"):
        TrajectoryOptimizer(robot, ["torque"])
    monkeypatch.setitem(sys.modules, "crocoddyl", None)
    from mm_dyn.optimal_control import CrocoddylUnavailableError, require_crocoddyl

    with pytest.raises(CrocoddylUnavailableError, match="pip install"):
        require_crocoddyl()
