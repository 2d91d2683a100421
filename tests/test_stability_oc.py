"""Stability terms for mm_dyn.optimal_control: values against ground_forces, analytic derivatives, solves."""

from __future__ import annotations

import crocoddyl  # in the test extra
import numpy as np
import pytest

import mm_dyn
from mm_dyn.exceptions import InvalidArgumentError, PlatformError
from mm_dyn.optimal_control import (
    FramePositionCost,
    FrictionCost,
    MinNormalForceCost,
    MPCController,
    TorqueRegularization,
    TrajectoryOptimizer,
    VelocityRegularization,
    ZMPMarginCost,
    differential_action_model,
)
from mm_dyn.optimal_control.stability import GroundTerms

from .conftest import make_robot
from .derivative_checks import numdiff_errors


def _state(robot, seed):
    rng = np.random.default_rng(seed)
    return robot.random_configuration(rng), rng.normal(size=robot.nv), 3.0 * rng.normal(size=robot.nu)


def _platform(points, q):
    x, y, phi = q[:3]
    d = np.asarray(points)[..., :2] - (x, y)
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


@pytest.mark.parametrize("name", ["planar_2dof", "mecanum_5dof"])
def test_ground_terms_are_ground_forces_and_their_jacobians_match_differences(name):
    robot = make_robot(name)
    q, v, u = _state(robot, 3)
    terms = GroundTerms(robot)
    values, jac = terms.evaluate(q, v, u)
    g = robot.ground_forces(q, v, u)
    assert np.abs(values["normal"] - g.normal).max() <= 1e-9 * np.abs(g.normal).max()
    assert np.abs(values["ll"] - np.r_[g.longitudinal, g.lateral]).max() <= 1e-9 * np.abs(g.normal).max()
    assert np.abs(values["zmp"] - _platform(g.zmp, q)).max() <= 1e-12
    n, nv = robot.n, robot.nv
    z = np.concatenate([q, v, u])

    def stacked(zz):
        terms._key = None
        val, _ = terms.evaluate(zz[:n], zz[n : n + nv], zz[n + nv :])
        return np.concatenate([val["g"], val["ll"], val["normal"], val["zmp"]])

    J = np.vstack([jac["g"], jac["ll"], jac["normal"], jac["zmp"]])
    eps = 1e-6
    J_fd = np.column_stack([(stacked(z + eps * e) - stacked(z - eps * e)) / (2 * eps) for e in np.eye(len(z))])
    assert np.abs(J - J_fd).max() <= 1e-6 * max(1.0, np.abs(J_fd).max())


def test_the_terms_are_the_barriers_of_ground_forces_inequalities():
    """½ w Σ min(g_i, 0)² from ground_forces' polygon, ZMP, loads and tangential forces (written here)."""
    robot = make_robot("mecanum_5dof")
    q, v, u = _state(robot, 8)
    g = robot.ground_forces(q, v, u)
    verts = _platform(g.polygon, q)
    zmp = _platform(g.zmp, q)
    edges = np.roll(verts, -1, axis=0) - verts
    inward = np.column_stack([-edges[:, 1], edges[:, 0]]) / np.linalg.norm(edges, axis=1)[:, None]
    s = np.einsum("ij,ij->i", inward, zmp - verts)
    margin, w = 0.5, 3.0  # a margin larger than the polygon: every edge active
    expected = {
        "zmp": 0.5 * w * np.sum(np.minimum(s - margin, 0.0) ** 2),
        "friction": 0.5 * w * np.sum(np.minimum(0.6 * g.normal - np.linalg.norm(g.tangential, axis=1), 0.0) ** 2),
        "normal": 0.5 * w * np.sum(np.minimum(g.normal - 80.0, 0.0) ** 2),
    }
    terms = {"zmp": ZMPMarginCost(margin, w), "friction": FrictionCost(w), "normal": MinNormalForceCost(80.0, w)}
    for key, term in terms.items():
        term.bind(robot)
        assert term.value(q, v, u) == pytest.approx(expected[key], rel=1e-9, abs=1e-12)
        assert term.value(q, v, None) == 0.0  # a terminal node has no inputs: no ground-force term
    assert expected["zmp"] > 0 and expected["normal"] > 0


def test_crocoddyl_derivatives_of_the_action_model_with_stability_terms():
    robot = make_robot("mecanum_5dof")
    costs = [ZMPMarginCost(0.5, 10.0), FrictionCost(1.0, margin=0.5), MinNormalForceCost(80.0, 1.0)]
    model = differential_action_model(robot, costs)
    numdiff = crocoddyl.DifferentialActionModelNumDiff(model)
    data, ndata = model.createData(), numdiff.createData()
    q, v, u = _state(robot, 5)
    errors = numdiff_errors(model, numdiff, data, ndata, np.concatenate([q, v]), u, keys=("Lx", "Lu"))
    assert data.cost > 0
    assert max(errors.values()) < 1e-4, errors


def test_the_terms_reuse_the_action_models_dynamics(monkeypatch):
    """In a node's calc and calcDiff the terms take v' and its derivatives from the action model (no second
    forward-dynamics call), and give the cost and derivatives of a fresh evaluation."""
    from mm_dyn.optimal_control.action import IntegratedReducedModel, ReducedDynamicsModel
    from mm_dyn.optimal_control.costs import CostEvaluation

    robot = make_robot("mecanum_5dof")
    costs = [ZMPMarginCost(0.5, 10.0), FrictionCost(1.0, margin=0.5), MinNormalForceCost(80.0, 1.0)]
    h = 0.02
    model = IntegratedReducedModel(ReducedDynamicsModel(robot, costs), h, "rk4")
    data = model.createData()
    q, v, u = _state(robot, 4)
    x = np.concatenate([q, v])
    calls = []
    for name in ("forward_dynamics", "forward_dynamics_derivatives"):
        original = getattr(robot, name)
        monkeypatch.setattr(robot, name, lambda *a, _f=original, _n=name, **k: calls.append(_n) or _f(*a, **k))
    model.calc(data, x, u)
    model.calcDiff(data, x, u)
    assert calls == []
    monkeypatch.undo()
    terms = costs[0].terms
    terms._key = terms._offered = None
    nx, nu = robot.n + robot.nv, robot.nu
    acc = CostEvaluation(0.0, np.zeros(nx), np.zeros(nu), np.zeros((nx, nx)), np.zeros((nu, nu)), np.zeros((nx, nu)))
    for c in costs:
        terms._key = None
        c.accumulate(q, v, u, acc)
    assert acc.value > 0
    assert data.cost == pytest.approx(h * acc.value, rel=1e-12)
    assert np.abs(data.Lx - h * acc.Lx).max() <= 1e-12 * np.abs(h * acc.Lx).max()
    assert np.abs(data.Lu - h * acc.Lu).max() <= 1e-12 * np.abs(h * acc.Lu).max()
    assert np.abs(data.Luu - h * acc.Luu).max() <= 1e-12 * np.abs(h * acc.Luu).max()


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof_real", "mecanum_5dof"])
def test_one_solve_gives_the_nodes_dynamics_and_stability_costs(name, monkeypatch):
    """The fused node (one free-flyer KKT solve for x' and every ground value, the terms valued together,
    compiled or not) equals the node evaluated term by term on the planar dynamics and one RNEA per value."""
    from mm_dyn.optimal_control.action import IntegratedReducedModel, ReducedDynamicsModel

    robot = make_robot(name)
    h = 0.02
    for seed, margins in ((1, (0.02, 0.0, 1.0)), (2, (0.5, 0.5, 80.0))):  # inactive, then active terms
        costs = [
            FramePositionCost(robot.end_effector_position(robot.neutral())[:2], 10.0, axes="xy"),
            ZMPMarginCost(margins[0], 10.0),
            FrictionCost(1.0, margin=margins[1]),
            MinNormalForceCost(margins[2], 1.0),
        ]
        model = IntegratedReducedModel(ReducedDynamicsModel(robot, costs), h, "euler")
        assert model.differential._reusable
        if seed == 1:  # at rest, held there: every inequality holds
            q, v = robot.neutral(), np.zeros(robot.nv)
            u = robot.inverse_dynamics(q, v, np.zeros(robot.nv))
        else:
            q, v, u = _state(robot, seed)
        x = np.concatenate([q, v])
        stability = [c.value(q, v, u) for c in costs[1:]]  # each term on its own
        assert (max(stability) > 0.0) == (seed == 2)
        out = []
        for fused, kernel in ((True, True), (True, False), (False, True)):
            monkeypatch.setattr(model.differential, "_reusable", fused)
            monkeypatch.setattr(
                model.differential._ground_costs, "kernel", kernel and model.differential._ground_costs.kernel
            )
            costs[1].terms._key = costs[1].terms._offered = None  # no values kept from another evaluation
            data = model.createData()
            model.calc(data, x, u)
            model.calcDiff(data, x, u)
            out.append(
                {
                    k: np.array(getattr(data, k), dtype=float)
                    for k in ("xnext", "cost", "Lx", "Lu", "Lxx", "Luu", "Fx", "Fu")
                }
            )
            monkeypatch.undo()
        ref = out[-1]
        for got in out[:-1]:
            for k, r in ref.items():
                assert np.abs(got[k] - r).max() <= 1e-9 * max(1.0, np.abs(r).max()), (name, seed, k)


def test_weights_and_margins_changed_after_the_model_is_built_apply():
    """The node's combined value (kernel constants, cached offsets) follows each term's weight and margin."""
    from mm_dyn.optimal_control.action import IntegratedReducedModel, ReducedDynamicsModel

    robot = make_robot("planar_2dof")
    costs = [ZMPMarginCost(0.5, 10.0), FrictionCost(1.0, margin=0.5), MinNormalForceCost(80.0, 1.0)]
    model = IntegratedReducedModel(ReducedDynamicsModel(robot, costs), 0.02, "euler")
    data = model.createData()
    q, v, u = _state(robot, 2)
    x = np.concatenate([q, v])
    for change in (None, ("weight", 10.0), ("margin", 0.3), ("minimum", 60.0)):
        if change is not None:
            for c in costs:
                if hasattr(c, change[0]):
                    setattr(c, change[0], change[1] if change[0] != "weight" else c.weight * change[1])
        model.calc(data, x, u)
        ref = 0.02 * sum(c.value(q, v, u) for c in costs)  # each term on its own, after the change
        assert ref > 0
        assert data.cost == pytest.approx(ref, rel=1e-10), change


def test_an_input_offset_is_refused_with_the_stability_terms():
    robot = make_robot("planar_2dof")
    opt = TrajectoryOptimizer(robot, [ZMPMarginCost(0.02), TorqueRegularization(1e-3)], [], horizon=0.2, nodes=4)
    with pytest.raises(InvalidArgumentError, match="external force"):
        opt.set_input_offset(np.ones(robot.nu))
    # only the terminal costs hold a term: no model is changed
    opt = TrajectoryOptimizer(robot, [TorqueRegularization(1e-3)], [ZMPMarginCost(0.02)], horizon=0.2, nodes=4)
    with pytest.raises(InvalidArgumentError, match="external force"):
        opt.set_input_offset(np.ones(robot.nu))
    assert all(m.differential.input_offset is None for m in opt.running_models)
    with pytest.raises(InvalidArgumentError, match="external force"):  # at construction, not at the first period
        MPCController(robot, [ZMPMarginCost(0.02)], [], horizon=0.2, nodes=4, disturbance=lambda t, q, v: 0 * q)
    free = TrajectoryOptimizer(robot, [TorqueRegularization(1e-3)], [], horizon=0.2, nodes=4)
    free.set_input_offset(np.ones(robot.nu))
    assert all(np.array_equal(m.differential.input_offset, np.ones(robot.nu)) for m in free.running_models)


def test_bad_input_and_casters():
    for bad in (-0.1, float("nan")):
        with pytest.raises(InvalidArgumentError, match="margin"):
            ZMPMarginCost(bad)
    with pytest.raises(InvalidArgumentError, match="margin"):
        FrictionCost(margin=1.0)
    with pytest.raises(InvalidArgumentError, match="minimum"):
        MinNormalForceCost(-1.0)
    with pytest.raises(PlatformError, match="casters"):
        ZMPMarginCost().bind(make_robot("caster_2dof"))


@pytest.mark.slow
def test_a_zmp_margin_term_keeps_the_optimised_motion_on_its_wheels():
    """mecanum_5dof reaching 0.5 m ahead in 0.6 s: the plain optimum leaves 6.8 cm, the constrained one 13 cm."""
    robot = mm_dyn.load("mecanum_5dof")
    q0, v0 = robot.neutral(), np.zeros(robot.nv)
    goal = robot.end_effector_position(q0) + np.array([0.5, 0.0, 0.0])
    margins, errors = {}, {}
    for stab in (False, True):

        def running(stab=stab):
            extra = [ZMPMarginCost(0.13, 1e7)] if stab else []
            return [TorqueRegularization(1e-2), VelocityRegularization(1e-3), *extra]

        opt = TrajectoryOptimizer(
            robot, running, lambda: [FramePositionCost(goal, 1e4), VelocityRegularization(1e2)], horizon=0.6, nodes=10
        )
        res = opt.solve(q0, v0, max_iterations=100)
        margins[stab] = res.trajectory.tip_over_margin.min()
        errors[stab] = np.linalg.norm(res.trajectory.ee_position[-1] - goal)
    assert margins[False] < 0.1
    assert margins[True] > 0.13 - 1e-3  # the barrier is soft: within 1 mm of its setting
    assert errors[True] < 0.02 and errors[False] < 0.02


def test_mpc_controller_takes_the_stability_terms():
    """MPC with the stability terms: they enter its problem (a requirement above the polygon's inradius is
    active and changes the applied input) and the input it applies loses no margin."""
    robot = make_robot("mecanum_5dof")
    q0, v0 = robot.neutral(), np.zeros(robot.nv)
    goal = robot.end_effector_position(q0) + np.array([0.0, 0.5, 0.0])
    applied = {}
    for stab in (False, True):
        extra = [ZMPMarginCost(0.2, 1e7), MinNormalForceCost(5.0, 1.0)] if stab else []
        ctrl = mm_dyn.optimal_control.MPCController(
            robot,
            lambda extra=extra: [TorqueRegularization(1e-2), *extra],
            lambda: [FramePositionCost(goal, 1e4)],
            horizon=0.4,
            nodes=8,
            first_iterations=10,
        )
        applied[stab] = ctrl(0.0, q0, v0)
        assert np.isfinite(applied[stab]).all()
    assert np.abs(applied[True] - applied[False]).max() > 1e-3
    margins = {k: robot.ground_forces(q0, v0, tau).tip_over_margin for k, tau in applied.items()}
    assert margins[True] >= margins[False] - 1e-6
