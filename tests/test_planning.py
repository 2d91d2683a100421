"""Tests of mm_dyn.planning: the costs β, the ESMV equations (27), plans, Powell's search, the references."""

from __future__ import annotations

import dataclasses
import json
import os

import numpy as np
import pytest

import mm_dyn
from mm_dyn.planning import (
    CallableCost,
    JointLimitDistance,
    Manipulability,
    ObstacleDistance,
    Planner,
    PlanningModel,
    Task,
    TaskSystem,
    TorqueNorm,
    transcribe,
)
from mm_dyn.planning.esmv import orthonormal_columns

from .conftest import make_robot

EQ53_START = np.array([0.889, 0.389])
EQ53_V1 = np.array([0.707, 0.707])


def planar_q0(robot) -> np.ndarray:
    from mm_dyn.experiments.planning import initial_configuration

    return initial_configuration(robot)


def double_task(robot, force: float, T: float, *, sigma=1.0):
    """Eq. (53)'s paths over [0, T] and [T, 2T], V2 with ½τᵀτ under f = [0, force] N."""
    p2 = EQ53_START + EQ53_V1 * T
    t1 = Task.line(0.0, T, EQ53_START, EQ53_V1, sigma=sigma, name="task 1")
    t2 = Task.line(T, 2 * T, p2, [1.0, 0.0], sigma=sigma, beta=TorqueNorm(robot), force=[0, force, 0], name="task 2")
    return [t1, t2]


def fd_gradient(fun, q, h=1e-6):
    g = np.zeros(q.size)
    for i in range(q.size):
        e = np.zeros(q.size)
        e[i] = h
        g[i] = (fun(q + e) - fun(q - e)) / (2 * h)
    return g


# -- costs ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "tiago"])
def test_torque_norm_gradient_matches_finite_differences(name, rng):
    robot = make_robot(name)
    kin = robot.kinematic_indices
    for force in ([0.0, 10.0, 0.0], [3.0, -2.0, 5.0], [1.0, 2.0, -3.0, 0.5, -0.4, 0.3]):
        cost = TorqueNorm(robot, force)
        q = robot.random_configuration(rng)[kin]
        val, g = cost.value_and_gradient(q)
        assert val == pytest.approx(cost.value(q))
        J = robot.jacobian(_full(robot, q))
        f = np.asarray(force)
        ref_tau = J[: f.size][:, kin].T @ f
        assert np.allclose(cost.torque(q), ref_tau, atol=1e-12)
        fd = fd_gradient(cost.value, q)
        assert np.allclose(g, fd, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(fd).max()))


def _full(robot, qk):
    q = np.zeros(robot.n)
    q[robot.kinematic_indices] = qk
    return q


def test_manipulability_closed_form_and_gradient(rng):
    robot = make_robot("planar_2dof")
    cost = Manipulability(robot, weight=2.0)
    for _ in range(5):
        q = robot.random_configuration(rng)[robot.kinematic_indices]
        # planar 2-link arm: sqrt(det(J Jᵀ)) = l1 l2 |sin θ2| with l1 = 0.5 m, l2 = 0.3 m
        assert cost.measure(q) == pytest.approx(0.5 * 0.3 * abs(np.sin(q[4])), rel=1e-9)
        val, g = cost.value_and_gradient(q)
        assert val == pytest.approx(-2.0 * cost.measure(q))
        assert np.allclose(g, fd_gradient(cost.value, q), atol=1e-7)
    omni = make_robot("omni_3dof")
    cost = Manipulability(omni)
    q = omni.random_configuration(rng)[omni.kinematic_indices]
    assert np.allclose(cost.gradient(q), fd_gradient(cost.value, q), atol=1e-7)


def test_obstacle_and_joint_limit_gradients(rng):
    robot = make_robot("planar_2dof")
    for _ in range(5):
        q = robot.random_configuration(rng)[robot.kinematic_indices]
        ee = robot.end_effector_position(_full(robot, q))
        obstacles = [(q[0] + 0.3, q[1] - 0.2, 0.1), (ee[0] - 0.25, ee[1] + 0.1, 0.05)]
        cost = ObstacleDistance(robot, obstacles, influence=0.6, weight=3.0, frame_radii=[0.1, 0.0])
        val, g = cost.value_and_gradient(q)
        assert val > 0
        assert val == pytest.approx(cost.value(q))
        assert np.allclose(g, fd_gradient(cost.value, q), atol=1e-6)
        d = cost.clearances(q)
        assert d.shape == (2, 2)
        assert d[0, 0] == pytest.approx(np.hypot(0.3, 0.2) - 0.1 - 0.1)
    tiago = make_robot("tiago")
    cost = JointLimitDistance(tiago)
    q = tiago.random_configuration(rng)[tiago.kinematic_indices]
    assert np.allclose(cost.gradient(q), fd_gradient(cost.value, q), atol=1e-8)
    assert cost.value(q) > 0
    mid = q.copy()
    mid[cost.select] = cost.middle
    assert cost.value(mid) == 0.0


def test_callable_cost_with_and_without_gradient(rng):
    fun = lambda q: float(np.sin(q[2]) * q[3] ** 2 + q[0] * q[4])  # noqa: E731
    grad = lambda q: np.array([q[4], 0.0, np.cos(q[2]) * q[3] ** 2, 2 * np.sin(q[2]) * q[3], q[0]])  # noqa: E731
    q = rng.normal(size=5)
    with_grad = CallableCost(fun, grad, weight=2.0)
    without = CallableCost(fun, weight=2.0)
    assert np.allclose(with_grad.gradient(q), 2 * grad(q))
    assert np.allclose(without.gradient(q), 2 * grad(q), atol=1e-7)
    assert with_grad.value(q) == pytest.approx(2 * fun(q))
    # a user's cost is not known to be ≥ 0 unless the user says so (it decides the L-BFGS cut-off)
    robot = make_robot("planar_2dof")
    tasks = double_task(robot, 10.0, 1.0)
    for nonnegative in (False, True):
        square = CallableCost(lambda q: float(q @ q), nonnegative=nonnegative)
        tasks[1] = dataclasses.replace(tasks[1], beta=[TorqueNorm(robot), square])
        assert Planner(robot, tasks, planar_q0(robot)).nondecreasing_cost is nonnegative


# -- the planning model and the ESMV equations --------------------------------------------------------
@pytest.mark.parametrize("name", ["planar_2dof", "tiago"])
def test_no_slip_rows_jacobian_and_derivatives(name, rng):
    robot = make_robot(name)
    q_full = robot.random_configuration(rng)
    model = PlanningModel(robot, q_full)
    kin = robot.kinematic_indices
    rows = np.array([0, 1, 2])
    for _ in range(3):
        q_full = robot.random_configuration(rng)
        q = q_full[kin]
        G, dG = model.no_slip(q[2])
        assert np.allclose(G, robot.no_slip_matrix(q_full), atol=1e-14)
        e = np.zeros(robot.n)
        e[2] = 1e-6
        fd = (robot.no_slip_matrix(q_full + e) - robot.no_slip_matrix(q_full - e)) / 2e-6
        assert np.allclose(dG, fd, atol=1e-9)
        x, J = model.task_jacobian(q, rows)
        assert np.allclose(x, robot.end_effector_position(_full(robot, q)), atol=1e-14)
        assert np.allclose(J, robot.position_jacobian(_full(robot, q))[:, kin], atol=1e-14)
        v = rng.normal(size=len(kin))
        Jd = model.task_jacobian_dot(q, v, rows)
        h = 1e-6
        fdJ = (model.task_jacobian(q + h * v, rows)[1] - model.task_jacobian(q - h * v, rows)[1]) / (2 * h)
        assert np.allclose(Jd, fdJ, atol=1e-7)


def _independent_h(robot, system, g, s, c, lam, P, t, q, rows):
    """h = ∇β - Σ q'' + H λ_g - Gᵀ λ_g' with q'' and H by finite differences (not from the planner)."""

    def qdot_at(eps):
        gg = system.geometry(t + eps, q + eps * s.qdot)
        return system.velocity(gg, c + eps * s.cdot, P)

    def central(e):
        return (qdot_at(e) - qdot_at(-e)) / (2 * e)

    e = 3e-4
    qdd = (4 * central(e / 2) - central(e)) / 3  # Richardson: O(e⁴)
    kin = robot.kinematic_indices
    full = lambda qq: _full(robot, qq)  # noqa: E731
    n = len(q)
    hstep = 1e-6
    qd = s.qdot
    dGqd = np.zeros((robot.no_slip_matrix(full(q)).shape[0], n))
    for i in range(n):
        ei = np.zeros(n)
        ei[i] = hstep
        dGqd[:, i] = (robot.no_slip_matrix(full(q + ei)) @ qd - robot.no_slip_matrix(full(q - ei)) @ qd) / (2 * hstep)
    Gdot = (robot.no_slip_matrix(full(q + hstep * qd)) - robot.no_slip_matrix(full(q - hstep * qd))) / (2 * hstep)
    H = dGqd.T - Gdot.T
    G = robot.no_slip_matrix(full(q))
    grad = system.cost.gradient(q) if system.cost.costs else np.zeros(n)
    h = grad - system.Sigma @ qdd + H @ lam - G.T @ s.lamdot
    J = robot.position_jacobian(full(q))[np.ix_(rows, kin)]
    Q = np.linalg.svd(J)[2][len(rows) :]  # orthonormal rows with Q Jᵀ = 0
    return Q @ h, h


@pytest.mark.parametrize("solver", ["kkt", "nullspace"])
@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof"])
def test_esmv_satisfies_premultiplied_euler_lagrange(name, solver, rng):
    robot = make_robot(name)
    kin = robot.kinematic_indices
    rows = (0, 1) if name == "planar_2dof" else (0, 1, 2)
    n = len(kin)
    sigma = rng.uniform(0.5, 2.0, size=n)
    force = [0.0, 10.0, 0.0] if name == "planar_2dof" else [2.0, -3.0, 8.0]
    m = len(rows)
    checked = 0
    while checked < 4:
        q = robot.random_configuration(rng)[kin]
        t = rng.uniform(0.0, 2.0)
        # a path through f(q) at time t, 1 cm off so that the task-error feedback acts too
        x_t = robot.end_effector_position(_full(robot, q))[list(rows)] + 0.01 * np.array([1.0, -1.0, 1.0][:m])

        def a(tt):
            return np.array([0.3 * tt, np.sin(tt), 0.1 * tt**2][:m])

        task = Task(
            0.0,
            2.0,
            lambda tt, x_t=x_t, t=t: x_t + a(tt) - a(t),
            lambda tt: np.array([0.3, np.cos(tt), 0.2 * tt][:m]),
            lambda tt: np.array([0.0, -np.sin(tt), 0.2][:m]),
            sigma=sigma,
            beta=TorqueNorm(robot, force),
        )
        system = TaskSystem(PlanningModel(robot, _full(robot, q)), task, rows, gain=5.0, solver=solver)
        g = system.geometry(t, q)
        if np.linalg.cond(g.A) > 20:
            continue
        P = orthonormal_columns(system.basis(g, rng.normal(size=(n, system.r))))[0]
        P = P + 0.05 * rng.normal(size=P.shape)  # the basis field N(q) P need not be orthonormal
        c = 0.5 * rng.normal(size=system.r)
        lam = rng.normal(size=system.k)
        s = system.stage(g, c, lam, P)
        Qh, h = _independent_h(robot, system, g, s, c, lam, P, t, q, list(rows))
        assert np.abs(Qh).max() < 1e-9, (np.abs(Qh).max(), np.abs(h).max())
        # and the velocity satisfies both constraints: J q' = x_d' + K_p (x_d - f), G q' = 0
        assert np.allclose(g.J @ s.qdot, g.vd + 5.0 * (g.xd - g.x), atol=1e-12)
        assert np.abs(g.G @ s.qdot).max(initial=0.0) < 1e-13
        checked += 1


def test_kkt_and_nullspace_solvers_agree(rng):
    robot = make_robot("planar_2dof")
    tasks = double_task(robot, 3.0, 1.0)
    q0 = planar_q0(robot)
    a = Planner(robot, tasks, q0, solver="kkt")
    b = Planner(robot, tasks, q0, solver="nullspace")
    p = 0.1 * rng.normal(size=a.n_parameters)
    assert a.cost(p) == pytest.approx(b.cost(p), rel=1e-9)


# -- plans --------------------------------------------------------------------------------------------------
def test_plans_keep_the_path_and_the_no_slip_constraint(rng):
    robot = make_robot("planar_2dof")
    planner = Planner(robot, double_task(robot, 10.0, 3.0), planar_q0(robot), segments=(1, 6), rtol=1e-6, atol=1e-6)
    plans = [planner.evaluate_pseudoinverse(), planner.evaluate()]
    plans.append(planner.evaluate(0.05 * rng.normal(size=planner.n_parameters)))
    for plan in plans:
        assert plan.max_path_error < 1e-6
        assert plan.max_no_slip_violation < 1e-8
        assert plan.q.shape == (len(plan.t), robot.n)
        # the commutation configuration is where task 2 starts, on both paths
        comm = plan.commutation_configurations[0]
        assert np.allclose(robot.end_effector_position(comm)[:2], EQ53_START + 3 * EQ53_V1, atol=1e-6)
        # wheel angles integrate the rolling speeds (trapezoidal check on the samples)
        w = robot.wheel_indices
        dt = np.diff(plan.t)
        integral = np.concatenate(
            [[0.0], np.cumsum(0.5 * dt[:, None] * (plan.qdot[1:, w] + plan.qdot[:-1, w]), 0)[:, 0]]
        )
        assert np.allclose(plan.q[:, w[0]] - plan.q[0, w[0]], integral, atol=2e-4 * max(1.0, np.abs(integral).max()))
        traj = plan.to_trajectory()
        assert np.all(np.diff(traj.t) > 0)
        assert np.abs(traj.constraint_violation()).max() < 1e-8
    # the initial solution has no self-motion: V_o equals the cost of q' = J_e⁺[x_d'; 0]
    assert plans[0].total_cost == pytest.approx(375.59, abs=0.05)


def test_rk4_and_adaptive_integration_agree(rng):
    robot = make_robot("planar_2dof")
    tasks = double_task(robot, 3.0, 1.0)
    q0 = planar_q0(robot)
    p = 0.1 * rng.normal(size=6)
    adaptive = Planner(robot, tasks, q0, rtol=1e-10, atol=1e-10).cost(p)
    rk4 = Planner(robot, tasks, q0, method="rk4", dt=0.0025).cost(p)
    assert rk4 == pytest.approx(adaptive, rel=1e-9)


@pytest.mark.slow
def test_powell_beats_the_initial_solution_and_matches_direct_transcription():
    """Eq. (53)'s double task shortened to 1 s per task, f = [0, 3] N (well conditioned for single shooting)."""
    robot = make_robot("planar_2dof")
    planner = Planner(robot, double_task(robot, 3.0, 1.0), planar_q0(robot), rtol=1e-7, atol=1e-7, max_step=0.25)
    assert planner.suggest_segments() == (1, 1)  # the paper's method: one set of initial values per task
    # two rounds of three Powell iterations: +2.7 % above the transcription after the first, +0.006 % after the second
    result = planner.optimize(maxiter=3, rounds=2, xtol=1e-4, ftol=1e-7, progress=False)
    reference = transcribe(planner, intervals=20, initial=result.initial_plan)
    assert reference.success
    assert reference.path_error < 1e-9 and reference.no_slip_violation < 1e-9
    assert result.final_cost < result.initial_cost
    assert result.final_cost < reference.initial_cost
    rel = (result.final_cost - reference.cost) / reference.cost
    print(f"Powell {result.final_cost:.5f}, transcription {reference.cost:.5f}: {100 * rel:+.3f} %")
    assert abs(rel) < 2e-4, f"Powell's optimum is {100 * rel:+.4f} % from the transcription optimum"
    assert result.plan.max_path_error < 1e-6 and result.plan.max_no_slip_violation < 1e-8


def test_powell_integrates_no_point_twice_in_a_round(monkeypatch):
    """Each of Powell's line searches asks again for the point it starts from: the value comes from memory."""
    robot = make_robot("planar_2dof")
    planner = Planner(robot, double_task(robot, 3.0, 1.0), planar_q0(robot), rtol=1e-7, atol=1e-7, max_step=0.25)
    seen, original = [], planner._integrate

    def integrate(params, *args, **kwargs):
        if not kwargs.get("record", True):
            seen.append((np.asarray(params, dtype=float).tobytes(), id(kwargs.get("coordinates"))))
        return original(params, *args, **kwargs)

    monkeypatch.setattr(planner, "_integrate", integrate)
    result = planner.optimize(maxiter=1, maxfev=40, progress=False)
    # no point twice but the start, whose V_o the search computes before Powell asks for it
    start = (np.asarray(result.initial_parameters, dtype=float).tobytes(), id(None))
    assert {k: seen.count(k) for k in set(seen) if seen.count(k) > 1} == {start: 2}
    repeated = result.info["repeated_evaluations"]
    assert repeated >= 1
    assert result.evaluations - repeated <= len(seen) <= result.evaluations


def _stiff_planner(robot, segments=(1, 2)):
    """Eq. (53)'s paths over 1 s per task with f = [0, 10] N, task 2 shot in segments."""
    return Planner(robot, double_task(robot, 10.0, 1.0), planar_q0(robot), segments=segments, rtol=1e-8, atol=1e-8)


def _segment_ends(planner, params):
    """End configuration of every segment, chaining plain segment integrations (no search machinery)."""
    q = planner.q0[planner.model.kin.kinematic_indices][planner.model.planned].copy()
    ends, o = [], 0
    for j, (_, s, _, _) in enumerate(planner.segment_list):
        x = params[o : o + s.r + s.k]
        o += s.r + s.k
        q = planner.run_segment(j, q, x[: s.r], x[s.r :]).q_final
        ends.append(q)
    return ends


def test_node_coordinates_move_the_segment_ends_and_decouple_the_segments(rng):
    from mm_dyn.planning.node_coordinates import NodeCoordinates

    robot = make_robot("planar_2dof")
    planner = _stiff_planner(robot)
    pbar = 0.05 * rng.normal(size=planner.n_parameters)
    lin = NodeCoordinates.linearize(planner, pbar)
    ends_ref = _segment_ends(planner, pbar)
    assert lin.reference_cost == pytest.approx(planner.cost(pbar), rel=1e-12)
    # w = 0 gives back the reference initial values
    _, _, used = planner._integrate(np.zeros(lin.size), record=False, coordinates=lin)
    assert np.allclose(used, pbar, atol=1e-14)
    # a small w moves each segment end by w in its null(J) basis, whatever came before: to first
    # order, so the error falls like |w|² (ten times smaller for a ten times smaller w)
    direction = rng.normal(size=lin.size)
    errors = []
    for scale in (1e-3, 1e-4):
        w = scale * direction
        _, _, used = planner._integrate(w, record=False, coordinates=lin)
        ends = _segment_ends(planner, used)
        o, err = 0, 0.0
        for E, e_ref, e in zip(lin.end_basis, ends_ref, ends, strict=True):
            d = E.shape[1]
            err = max(err, np.linalg.norm(E.T @ (e - e_ref) - w[o : o + d]) / np.linalg.norm(w[o : o + d]))
            o += d
        errors.append(err)
    assert errors[1] < 1e-2
    assert 0.03 < errors[1] / errors[0] < 0.3, errors
    # moving only the first node leaves the next one in place (to first order) ...
    w = np.zeros(lin.size)
    w[:3] = 1e-4 * rng.normal(size=3)
    _, _, used = planner._integrate(w, record=False, coordinates=lin)
    moved_next = np.linalg.norm(lin.end_basis[1].T @ (_segment_ends(planner, used)[1] - ends_ref[1]))
    # ... while the same first-segment change with raw initial values drags it along
    raw = pbar.copy()
    raw[:3] = used[:3]
    dragged = np.linalg.norm(lin.end_basis[1].T @ (_segment_ends(planner, raw)[1] - ends_ref[1]))
    assert moved_next < 0.05 * np.linalg.norm(w[:3]) and moved_next < 0.05 * dragged, (moved_next, dragged)


@pytest.mark.parametrize(("differences", "tolerance"), [("central", 1e-6), ("forward", 1e-3)])
def test_node_coordinates_gradient_matches_central_differences_of_the_cost(rng, differences, tolerance):
    """∇_w V_o from the linearisation's own perturbed runs vs central differences of V_o(w) in node coordinates."""
    from mm_dyn.planning.node_coordinates import NodeCoordinates

    robot = make_robot("planar_2dof")
    planner = _stiff_planner(robot, segments=(2, 2))
    pbar = 0.05 * rng.normal(size=planner.n_parameters)
    lin = NodeCoordinates.linearize(planner, pbar, differences=differences)

    def cost(w):
        runs, _, _ = planner._integrate(w, record=False, coordinates=lin)
        return sum(r.cost for r in runs)

    fd = fd_gradient(cost, np.zeros(lin.size), h=1e-5)
    assert lin.gradient.shape == (planner.n_parameters,)
    err = np.abs(lin.gradient - fd).max() / np.abs(fd).max()
    assert err < tolerance, err


@pytest.mark.parametrize("shared_steps", [True, False])
def test_linearization_reuses_the_runs_of_the_plan_it_is_given(rng, shared_steps):
    """The search's accepted plan as the reference runs: the same coordinates as integrating them again."""
    from mm_dyn.planning.node_coordinates import NodeCoordinates

    planner = _stiff_planner(make_robot("planar_2dof"), segments=(2, 2))
    pbar = 0.05 * rng.normal(size=planner.n_parameters)
    runs, _, used = planner._integrate(pbar, record=False)
    calls = []
    integrate = planner.run_segment

    def counted(*args, **kwargs):
        calls.append(args[0])
        return integrate(*args, **kwargs)

    planner.run_segment = counted  # an instance attribute: this planner only
    fresh = NodeCoordinates.linearize(planner, used, differences="forward", shared_steps=shared_steps)
    n_fresh = len(calls)
    reused = NodeCoordinates.linearize(planner, used, differences="forward", runs=runs, shared_steps=shared_steps)
    assert n_fresh - (len(calls) - n_fresh) == len(planner.segment_list)  # one reference run per segment saved
    np.testing.assert_array_equal(reused.gradient, fresh.gradient)
    np.testing.assert_array_equal(reused.q_end, fresh.q_end)
    assert reused.reference_cost == fresh.reference_cost
    for a, b in zip(reused.gain_inverse, fresh.gain_inverse, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="runs"):
        NodeCoordinates.linearize(planner, used, runs=runs[:1])


@pytest.mark.slow
def test_lbfgs_reaches_the_transcription_optimum():
    """L-BFGS in node coordinates from a coarse transcription against an independent fine one."""
    robot = make_robot("planar_2dof")
    planner = _stiff_planner(robot)
    initial = planner.evaluate_pseudoinverse()
    reference = transcribe(planner, intervals=20, initial=initial)
    coarse = transcribe(planner, intervals=8, initial=initial)
    result = planner.optimize(start=coarse, method="l-bfgs", ftol=1e-7, step=0.05, progress=False)
    assert reference.success
    rel = (result.final_cost - reference.cost) / reference.cost
    print(f"L-BFGS {result.final_cost:.6f} ({result.iterations} iterations), transcription {reference.cost:.6f}")
    assert result.success, result.message
    assert result.info["method"] == "l-bfgs" and result.info["linearizations"] >= result.iterations >= 1
    assert result.final_cost < result.start_cost
    assert abs(rel) < 1e-4, rel  # 20 against 40 intervals differ by 7e-6
    assert result.history == sorted(result.history, reverse=True)
    assert len(result.info["gradient_norms"]) == result.info["linearizations"]
    assert result.plan.max_path_error < 1e-6 and result.plan.max_no_slip_violation < 1e-8


@pytest.mark.slow  # 2-5 s: two L-BFGS searches
def test_lbfgs_cutoff_stops_rejected_trials_without_changing_the_search():
    """The line search's cut-off against the same search with every trial plan run to its end."""
    import math

    from mm_dyn.planning.lbfgs import lbfgs

    outcomes = []
    for cutoff in (4.0, math.inf):
        planner = _stiff_planner(make_robot("planar_2dof"))
        assert planner.nondecreasing_cost  # V = ½ q'ᵀq' and a torque norm: ≥ 0
        x0 = planner.initial_parameters()
        outcomes.append(lbfgs(planner, x0, planner.cost(x0), maxiter=4, step=0.05, progress=False, cutoff=cutoff))
    cut, full = outcomes
    assert cut.cut_evaluations >= 1 and full.cut_evaluations == 0
    assert cut.history == full.history and np.array_equal(cut.parameters, full.parameters)
    assert (cut.evaluations, cut.iterations) == (full.evaluations, full.iterations)


def test_no_cutoff_where_a_cost_can_be_negative(monkeypatch):
    """Manipulability's β < 0: a running cost can come back down, so no trial may stop early."""
    import math

    from mm_dyn.planning.lbfgs import lbfgs

    robot = make_robot("planar_2dof")
    tasks = double_task(robot, 10.0, 1.0)
    assert Planner(robot, tasks, planar_q0(robot)).nondecreasing_cost
    tasks[1] = dataclasses.replace(tasks[1], beta=[TorqueNorm(robot), Manipulability(robot)])
    planner = Planner(robot, tasks, planar_q0(robot), segments=(1, 2), rtol=1e-8, atol=1e-8)
    assert not planner.nondecreasing_cost
    limits = []
    integrate = planner._integrate

    def recording(*args, cost_limit=math.inf, **kwargs):
        limits.append(cost_limit)
        return integrate(*args, cost_limit=cost_limit, **kwargs)

    monkeypatch.setattr(planner, "_integrate", recording)
    x0 = planner.initial_parameters()
    out = lbfgs(planner, x0, planner.cost(x0), maxiter=1, step=0.05, progress=False)
    assert out.evaluations >= 1 and len(limits) >= out.evaluations
    assert all(limit == math.inf for limit in limits), limits  # with the guard gone: v + 4 |slope| alpha


def test_lbfgs_ends_on_ftol_only_from_a_unit_first_step():
    """A small decrease after a first trial capped at 2 alpha_prev < 1 is the cap's: the search goes on."""
    from mm_dyn.planning.lbfgs import STEP_GROWTH, lbfgs

    robot = make_robot("planar_2dof")
    planner = Planner(robot, double_task(robot, 3.0, 1.0), planar_q0(robot), rtol=1e-7, atol=1e-7, max_step=0.25)
    x0 = planner.initial_parameters()
    ftol = 1e-2
    out = lbfgs(planner, x0, planner.cost(x0), maxiter=30, step=0.05, ftol=ftol, progress=False)
    assert out.success, out.message
    h = out.history
    small = [h[i] - h[i + 1] < ftol * abs(h[i + 1]) for i in range(out.iterations)]
    first = [1.0]  # each line search's first trial, from the rule
    for i in range(1, out.iterations):
        first.append(1.0 if small[i - 1] else min(1.0, STEP_GROWTH * out.steps[i - 1]))
    assert small[-1] and first[-1] == 1.0
    capped = [i for i in range(out.iterations - 1) if small[i]]
    assert capped and all(first[i] < 1.0 for i in capped)  # those went on, to a lower V_o
    assert out.cost < h[capped[0] + 1]


def test_lbfgs_rejects_a_cutoff_that_would_change_the_search():
    from mm_dyn.planning.lbfgs import CUTOFF, lbfgs

    planner = _stiff_planner(make_robot("planar_2dof"))
    x0 = planner.initial_parameters()
    for bad in (CUTOFF / 2, -1.0, float("nan"), "4"):
        with pytest.raises(mm_dyn.InvalidArgumentError, match="cutoff"):
            lbfgs(planner, x0, 1.0, cutoff=bad, progress=False)


def test_cost_limit_error_names_the_plans_limit_and_cost():
    """A limit passed in a later segment: the error carries the plan's limit, not the segment's share."""
    planner = _stiff_planner(make_robot("planar_2dof"))
    assert len(planner.segment_list) == 3
    x0 = planner.initial_parameters()
    runs, _, _ = planner._integrate(x0, record=False)
    costs = [run.cost for run in runs]
    limit = costs[0] + costs[1] + 0.5 * costs[2]  # passed inside the last segment
    with pytest.raises(mm_dyn.CostLimitError) as info:
        planner.cost(x0 + 1e-9, limit=limit)  # a new plan: no segment comes from the cache
    err = info.value
    assert err.limit == limit
    assert limit < err.cost <= sum(costs) * (1 + 1e-6)
    assert planner.segment_list[2][2] <= err.time <= planner.tasks[-1].tf
    assert f"{limit:.6g}" in str(err)


def test_default_penalty_stays_above_a_costly_starting_plan():
    """A user's x0 dearer than twice the initial solution: failed plans must not look like progress."""
    robot = make_robot("planar_2dof")
    planner = Planner(robot, double_task(robot, 3.0, 1.0), planar_q0(robot), rtol=1e-7, atol=1e-7, max_step=0.25)
    initial = planner.cost()
    x0 = np.full(planner.n_parameters, -2.0)
    start = planner.cost(x0)
    assert start > 2 * initial + 1  # the case the default must cover
    result = planner.optimize(x0=x0, method="l-bfgs", maxiter=1, progress=False)
    assert result.start_cost == pytest.approx(start)
    assert result.info["penalty"] > start
    assert result.final_cost <= start


def _plan_to_fit(rng):
    """(planner, initial values, their plan, the plan as a LocalPlan of planned coordinates) on the stiff task."""
    from mm_dyn.planning.shooting import LocalPlan

    robot = make_robot("planar_2dof")
    planner = _stiff_planner(robot)
    p_true = 0.1 * rng.normal(size=planner.n_parameters)
    plan = planner.evaluate(p_true)
    kin = np.asarray(robot.kinematic_indices)[planner.model.planned]
    keep = np.ones(len(plan.t), dtype=bool)
    keep[:-1] = np.diff(plan.t) > 0
    return planner, p_true, plan, LocalPlan(plan.t[keep], plan.q[keep][:, kin], plan.total_cost)


def test_fit_recovers_the_initial_values_of_a_plan(rng):
    from mm_dyn.planning.shooting import fit_initial_values

    planner, p_true, plan, reference = _plan_to_fit(rng)
    fit = fit_initial_values(planner, reference)
    assert fit.residuals.max() < 1e-8
    assert np.allclose(fit.params, p_true, atol=1e-5), np.abs(fit.params - p_true).max()
    assert fit.cost == pytest.approx(plan.total_cost, rel=1e-6)
    # Planner.starting_values accepts the Plan itself (full coordinates, duplicated commutation samples)
    x, info = planner.starting_values(plan)
    assert np.allclose(x, p_true, atol=1e-5) and max(info["fit_residuals"]) < 1e-8


def test_fit_stops_at_the_first_iterate_within_its_tolerance(rng):
    """Levenberg-Marquardt ends once a segment end is within ``tol``; to its own stop it gains nothing real."""
    from mm_dyn.planning.shooting import fit_initial_values

    planner, _, _, reference = _plan_to_fit(rng)
    early = fit_initial_values(planner, reference, tol=1e-9)
    full = fit_initial_values(planner, reference, tol=1e-300)  # no residual is that small: LM's own stop
    assert early.residuals.max() <= 1e-9
    assert early.iterations.sum() < full.iterations.sum()
    # the iterates it skips move the initial values by no more than the fit's own accuracy
    assert np.allclose(early.params, full.params, atol=1e-6)
    assert early.cost == pytest.approx(full.cost, rel=1e-9)


def test_fit_spends_at_most_its_budget_of_runs_and_keeps_the_best_it_evaluated(rng, monkeypatch):
    """max_iterations·(r+k+1) segment runs per segment after the starting guess's, whatever SciPy's max_nfev
    counts (from SciPy 1.16 on it leaves the forward-difference Jacobian out); no run is made twice."""
    from mm_dyn.planning.node_coordinates import path_null_basis
    from mm_dyn.planning.shooting import fit_initial_values

    planner, _, _, reference = _plan_to_fit(rng)
    runs, original = [], planner.run_segment

    def counted(j, *args, **kwargs):
        runs.append(j)
        return original(j, *args, **kwargs)

    monkeypatch.setattr(planner, "run_segment", counted)
    fit = fit_initial_values(planner, reference, max_iterations=1, tol=1e-300)  # no residual that small
    monkeypatch.undo()
    for j, (_, s, _, _) in enumerate(planner.segment_list):
        assert 0 < fit.iterations[j] <= s.r + s.k + 1
        assert runs.count(j) == fit.iterations[j] + 1  # and the starting guess's; the kept values ran already
    # the residuals and the cost it reports are those of the initial values it returns (plain runs)
    ends = _segment_ends(planner, fit.params)
    for j, (_, s, _, tf) in enumerate(planner.segment_list):
        target = reference.at(tf)
        expected = np.linalg.norm(path_null_basis(s, tf, target).T @ (ends[j] - target))
        assert fit.residuals[j] == pytest.approx(expected, rel=1e-9, abs=1e-15)
    assert fit.cost == pytest.approx(planner.cost(fit.params), rel=1e-12)


def test_fit_whose_every_run_fails_raises_the_planners_error(rng, monkeypatch):
    """A segment that no initial values can integrate ends in the planner's own error, not in one of the fit's."""
    from mm_dyn.planning.shooting import fit_initial_values

    planner, _, _, reference = _plan_to_fit(rng)

    def failing(j, *args, **kwargs):
        raise mm_dyn.SimulationError(0.0, "the planned motion diverged (every run, in this test)")

    monkeypatch.setattr(planner, "run_segment", failing)
    with pytest.raises(mm_dyn.SimulationError, match="in this test"):
        fit_initial_values(planner, reference, max_iterations=1)


def test_gradient_projection_keeps_the_path_and_descends_beta():
    from mm_dyn.planning.shooting import best_gradient_projection, gradient_projection

    robot = make_robot("planar_2dof")
    planner = Planner(robot, double_task(robot, 10.0, 3.0), planar_q0(robot), segments=(1, 6), rtol=1e-8, atol=1e-8)
    zero = gradient_projection(planner, 0.0)
    # k = 0 is the zero-self-motion initial solution, integrated by another integrator (RK4 here)
    assert zero.cost == pytest.approx(planner.evaluate_pseudoinverse().total_cost, rel=1e-4)
    lp = gradient_projection(planner, 0.5)
    full = np.tile(planner.q0, (len(lp.t), 1))
    full[:, np.asarray(robot.kinematic_indices)[planner.model.planned]] = lp.q
    for t, q in zip(lp.t, full, strict=True):  # a starting guess on RK4 steps of 20 ms: the path to 1e-5 m
        task = next(s.task for s in planner.systems if s.task.t0 <= t <= s.task.tf)
        assert np.linalg.norm(robot.end_effector_position(q)[:2] - task.reference(t)[0]) < 1e-5
    # the platform rolls without lateral slip: G(q) q' on central differences of the samples is O(dt²)
    kin = np.asarray(robot.kinematic_indices)
    cols = kin[planner.model.planned]

    def slip(dt: float) -> float:
        path = gradient_projection(planner, 0.5, dt=dt)
        t, Q = path.t, np.tile(planner.q0, (len(path.t), 1))
        Q[:, cols] = path.q
        v = (Q[2:] - Q[:-2]) / (t[2:] - t[:-2])[:, None]
        inner = np.abs(t[1:-1] - planner.tasks[0].tf) > 1e-9  # q' jumps where the tasks hand over
        return max(
            np.abs(robot.no_slip_matrix(q) @ vv[kin]).max() for q, vv in zip(Q[1:-1][inner], v[inner], strict=True)
        )

    coarse, fine = slip(0.02), slip(0.01)
    assert fine < 1e-3 and 2.5 < coarse / fine < 6.0, (coarse, fine)
    beta = planner.systems[1].cost
    assert beta.value(full[-1, kin]) < beta.value(planner.evaluate_pseudoinverse().q[-1, kin])
    best = best_gradient_projection(planner, (0.0, 0.5))
    assert best.gain == 0.5 and best.cost < zero.cost


@pytest.mark.slow
def test_section_5_1_reproduction_both_searches_within_two_percent_of_direct_transcription(tmp_path):
    """``mm-dyn reproduce planning`` in full: both Eq. (53) searches against the fine direct transcription.

    The experiment runs Powell in node coordinates from a coarse transcription, and L-BFGS from the
    gradient-projection start (no transcription in that search), and the fine direct transcription as
    their independent reference; this checks its claims, its files and its plans' constraints. The
    searches run one after the other in this process (``parallel=False``): beside the suite's other
    worker, a second process for L-BFGS made the run take 79 s (84 s of CPU) against 63 s (63 s), for
    the same numbers. (The command line's run, with the second process, is the newcomer check's main job.)
    """
    from mm_dyn.experiments import planning

    niceness = os.nice(0)
    metrics = planning.run(tmp_path, parallel=False)
    assert os.nice(0) == niceness  # a Python caller's process keeps its priority (only the command yields)
    assert metrics["quick"] is False and metrics["settings"]["segments"] == [1, 6]
    initial, reference = metrics["initial_solution"], metrics["transcription"]
    assert reference["success"] and reference["intervals_per_task"] == [30, 30]
    assert initial["max_path_error_m"] < 1e-6

    # Powell from the coarse transcription's fitted arcs
    powell = metrics["optimized"]
    rel = (powell["V_o"] - reference["V_o"]) / reference["V_o"]
    print(f"Powell {powell['V_o']:.4f} vs transcription {reference['V_o']:.4f}: {100 * rel:+.3f} %")
    assert powell["V_o"] < initial["V_o"]
    assert rel <= planning.AGREEMENT
    assert powell["V_o"] <= powell["start_cost"] + 1e-9
    assert powell["max_path_error_m"] < 1e-6 and powell["max_no_slip_violation_m_per_s"] < 1e-8

    # L-BFGS from the gradient-projection start
    generic = metrics["optimized_generic_start"]
    assert generic["start"] == "gradient-projection" and generic["search_method"] == "l-bfgs"
    assert generic["success"], generic["message"]
    rel = (generic["V_o"] - reference["V_o"]) / reference["V_o"]
    print(f"L-BFGS {generic['V_o']:.4f} vs transcription {reference['V_o']:.4f}: {100 * rel:+.4f} %")
    assert rel <= planning.AGREEMENT  # the experiment's claim
    # and L-BFGS converges: it ends within the transcription's discretisation error of its optimum
    assert abs(rel) < 1e-3, rel
    assert generic["V_o"] < generic["start_cost"] < initial["V_o"]
    assert generic["max_path_error_m"] < 1e-6 and generic["max_no_slip_violation_m_per_s"] < 1e-8

    # the files: metrics.json as returned, both figures
    saved = json.loads((tmp_path / "metrics.json").read_text())
    assert saved["initial_solution"]["V_o"] == pytest.approx(initial["V_o"])
    assert saved["optimized_generic_start"]["V_o"] == pytest.approx(generic["V_o"])
    for f in ("fig3_motion.png", "fig4_torque.png"):
        assert (tmp_path / f).stat().st_size > 10_000
    robot = make_robot("planar_2dof")
    q = np.zeros(robot.n)
    q[robot.kinematic_indices] = list(metrics["q0"].values())
    assert np.allclose(robot.end_effector_position(q)[:2], EQ53_START, atol=1e-12)


def test_runs_unchanged_on_an_omnidirectional_platform():
    robot = make_robot("omni_3dof")
    q0 = robot.neutral()
    q0[robot.index("joint2")] = 0.6
    q0[robot.index("joint3")] = -1.0
    p0 = robot.end_effector_position(q0)
    tasks = [
        Task.line(0.0, 1.0, p0, [0.4, 0.2, 0.05], name="line"),
        Task.line(
            1.0, 2.0, p0 + np.array([0.4, 0.2, 0.05]), [0.0, 0.3, 0.0], beta=TorqueNorm(robot), force=[0, 0, -20]
        ),
    ]
    planner = Planner(robot, tasks, q0, rtol=1e-7, atol=1e-7)
    assert planner.model.k == 0 and planner.systems[0].m == 3 and planner.n_parameters == 6
    result = planner.optimize(maxiter=1, progress=False)
    assert result.final_cost < result.initial_cost
    for plan in (result.initial_plan, result.plan):
        assert plan.max_path_error < 1e-6
        assert plan.max_no_slip_violation < 1e-8


@pytest.mark.slow  # 7-20 s: the planner on a 20-coordinate robot
def test_runs_unchanged_on_tiago():
    robot = make_robot("tiago")
    q0 = robot.neutral()
    for j, v in (("arm_1_joint", 0.4), ("arm_2_joint", 0.3), ("arm_4_joint", 1.2), ("torso_lift_joint", 0.15)):
        q0[robot.index(j)] = v
    p0 = robot.end_effector_position(q0)
    task = Task.line(
        0.0, 1.0, p0, [0.3, 0.1, -0.05], beta=[TorqueNorm(robot), JointLimitDistance(robot)], force=[0, 0, -30]
    )
    planner = Planner(robot, [task], q0, rtol=1e-6, atol=1e-6)  # all 49 kinematic coordinates
    assert planner.model.n == len(robot.kinematic_indices) and planner.model.k == 1
    plan = planner.evaluate(np.r_[0.05 * np.ones(planner.n_parameters - 1), 0.1])
    assert plan.max_path_error < 1e-6 and plan.max_no_slip_violation < 1e-8
    arm = ["torso_lift_joint", *(f"arm_{i}_joint" for i in range(1, 8))]
    small = Planner(robot, [task], q0, joints=arm, rtol=1e-6, atol=1e-6)
    assert small.model.n == 11
    result = small.optimize(maxfev=20, precondition=False, progress=False)
    assert result.final_cost < result.start_cost
    assert result.plan.max_path_error < 1e-6 and result.plan.max_no_slip_violation < 1e-8
    frozen = [robot.index("head_1_joint"), robot.index("hand_index_joint")]
    assert np.allclose(result.plan.q[:, frozen], q0[frozen])


# -- input checks ------------------------------------------------------------------------------------------
def test_bad_input_raises_mm_dyn_errors():
    robot = make_robot("planar_2dof")
    q0 = planar_q0(robot)
    t1, t2 = double_task(robot, 10.0, 1.0)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="f\\(q0\\)"):
        Planner(robot, [t1, t2], robot.neutral())
    gap = Task.line(1.5, 2.0, [0, 0], [1, 0])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="starts when the previous ends"):
        Planner(robot, [t1, gap], q0)
    jump = Task.line(1.0, 2.0, [9.0, 9.0], [1, 0])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="starts where task 1 ends"):
        Planner(robot, [t1, jump], q0)
    with pytest.raises(mm_dyn.ShapeError):
        Planner(robot, [Task.line(0, 1, EQ53_START, EQ53_V1, sigma=[1, 2])], q0)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="rows"):
        Planner(robot, [Task.line(0, 1, EQ53_START, EQ53_V1, rows=(0, 1, 2))], q0)
    with pytest.raises(mm_dyn.InvalidArgumentError):
        Task.line(1.0, 1.0, EQ53_START, EQ53_V1)
    with pytest.raises(mm_dyn.ShapeError):
        Task.line(0.0, 1.0, EQ53_START, EQ53_V1, force=[1, 2])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="force"):
        Task.line(0.0, 1.0, EQ53_START, EQ53_V1, beta=TorqueNorm(robot))
    with pytest.raises(mm_dyn.JointNotFoundError):
        Planner(robot, [t1], q0, joints=["elbow"])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="method"):
        Planner(robot, [t1], q0, method="euler")
    with pytest.raises(mm_dyn.ShapeError):
        Planner(robot, [t1], q0).cost(np.zeros(2))
    with pytest.raises(mm_dyn.ShapeError):
        ObstacleDistance(robot, [(1.0, 2.0)])
    with pytest.raises(mm_dyn.MmDynError):
        Planner(robot, [t1], q0).evaluate(np.array([50.0, -80.0, 300.0]))
    from mm_dyn.planning import LocalPlan, gradient_projection

    one = Planner(robot, [t1], q0)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="nodes"):
        one.optimize(coordinates="joints", progress=False)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="l-bfgs"):
        one.optimize(method="newton", progress=False)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="'nodes' with method='l-bfgs'"):
        one.optimize(method="l-bfgs", coordinates="initial-values", progress=False)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="forward"):
        one.optimize(method="l-bfgs", differences="backward", progress=False)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="gradient-projection"):
        one.starting_values("transcription")
    with pytest.raises(mm_dyn.InvalidArgumentError, match="gradient-projection"):
        one.starting_values(object())
    with pytest.raises(mm_dyn.ShapeError):
        one.starting_values(LocalPlan(np.array([0.0, 1.0]), np.zeros((2, 4)), 0.0))
    with pytest.raises(mm_dyn.InvalidArgumentError, match="gain"):
        gradient_projection(one, -1.0)


def test_task_derivatives_by_finite_differences():
    task = Task(0.0, 2.0, lambda t: np.array([np.sin(t), t**3]))
    for t in (0.3, 1.1, 1.9):
        x, v, a = task.reference(t)
        assert np.allclose(x, [np.sin(t), t**3])
        assert np.allclose(v, [np.cos(t), 3 * t**2], atol=1e-7)
        assert np.allclose(a, [-np.sin(t), 6 * t], atol=1e-5)


# -- the right-hand side's shortcuts -------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "mecanum_5dof"])
def test_no_slip_rows_in_closed_form_equal_the_constraints(name, rng):
    """PlanningModel.no_slip rotates the platform-frame rows itself; the constraint object is the reference."""
    from mm_dyn.planning import PlanningModel

    robot = make_robot(name)
    model = PlanningModel(robot, robot.neutral())
    cons = robot.constraint
    for phi in rng.uniform(-4.0, 4.0, size=20):
        G, dG = model.no_slip(phi)
        assert G.shape == (model.k, model.n)
        np.testing.assert_allclose(G[:, :3], cons.no_slip_base_rows(phi), atol=1e-15)
        np.testing.assert_allclose(dG[:, :3], cons.no_slip_base_rows_derivative(phi), atol=1e-15)
        h = 1e-6
        fd = (model.no_slip(phi + h)[0] - model.no_slip(phi - h)[0]) / (2 * h)
        np.testing.assert_allclose(dG, fd, atol=1e-8)
        assert not G[:, 3:].any() and not dG[:, 3:].any()


def test_shared_frame_kinematics_answer_as_a_fresh_instance(rng):
    from mm_dyn.planning._kinematics import FrameKinematics

    robot = make_robot("planar_2dof")
    shared = FrameKinematics.shared(robot)
    assert FrameKinematics.shared(robot) is shared
    fresh = FrameKinematics(robot)
    for _ in range(5):
        qk = robot.random_configuration(rng)[shared.kinematic_indices]
        for _ in range(2):  # the second call is answered from the last result
            p, J = shared.jacobian6(qk)
            p0, J0 = fresh.jacobian6(qk.copy())
            np.testing.assert_array_equal(p, p0)
            np.testing.assert_array_equal(J, J0)
        shared.jacobian6_dot(qk, rng.normal(size=shared.n))  # overwrites the Pinocchio data, not the result
        np.testing.assert_array_equal(shared.jacobian6(qk)[1], J0)
        with pytest.raises(ValueError):
            J[0, 0] = 1.0  # read-only: a caller cannot corrupt the cached result


def test_shared_frame_kinematics_follow_refresh():
    from mm_dyn.planning._kinematics import FrameKinematics

    robot = mm_dyn.load("planar_2dof")
    before = FrameKinematics.shared(robot)
    robot.refresh()
    assert FrameKinematics.shared(robot) is not before


def test_line_task_shortcut_equals_its_functions():
    t = Task.line(1.0, 3.0, [0.5, -0.2], [0.3, 0.4])
    for tt in (1.0, 1.7, 3.0):
        x, v, a = t.reference(tt)
        np.testing.assert_array_equal(x, np.asarray(t.position(tt)))
        np.testing.assert_array_equal(v, t.velocity(tt))
        np.testing.assert_array_equal(a, t.acceleration(tt))
        np.testing.assert_allclose(x, [0.5 + 0.3 * (tt - 1.0), -0.2 + 0.4 * (tt - 1.0)], atol=1e-15)
