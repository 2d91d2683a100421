"""Tests of mm_dyn.planning.ensemble: segment runs integrated together, against the same runs one by one."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn
from mm_dyn.planning import Planner
from mm_dyn.planning.ensemble import _Stacked, integrate_ensemble
from mm_dyn.planning.integration import integrate_task_adaptive
from mm_dyn.planning.node_coordinates import NodeCoordinates

from .conftest import make_robot
from .test_planning import double_task, planar_q0


def _planner(segments=(1, 2)) -> Planner:
    """Eq. (53)'s paths over 1 s per task, f = [0, 10] N: a torque-norm β on task 2 (as the experiment's)."""
    robot = make_robot("planar_2dof")
    return Planner(robot, double_task(robot, 10.0, 1.0), planar_q0(robot), segments=segments, rtol=1e-8, atol=1e-8)


def _members(planner, j: int, rng, size: int = 5):
    """Start configurations near the plan's (after the first segment), and initial values, of segment j."""
    q = planner.q0[planner.model.kin.kinematic_indices][planner.model.planned].copy()
    if j > 0:
        runs, _, _ = planner._integrate(np.zeros(planner.n_parameters), record=False)
        q = runs[j - 1].q_final
    _, s, _, _ = planner.segment_list[j]
    Q = [q + (1e-3 * rng.normal(size=q.size) if j > 0 else 0.0) for _ in range(size)]
    values = 0.05 * rng.normal(size=(size, s.r + s.k))
    return s, np.array(Q), values


@pytest.mark.parametrize("j", [0, 2])
def test_stacked_stage_equals_the_stage_of_each_member(rng, j):
    """(23) and (27) on a stack of states against TaskSystem.stage, member by member."""
    planner = _planner()
    s, Q, values = _members(planner, j, rng)
    _, _, t0, tf = planner.segment_list[j]
    t = 0.5 * (t0 + tf)
    P = np.array([planner.segment_basis(j, q) for q in Q])
    st = _Stacked(s)
    g = st.geometry(t, Q)
    qd, cd, ld, rate, basis = st.stage(g, values[:, : s.r], values[:, s.r :], P)
    for b in range(len(Q)):
        one = s.stage(s.geometry(t, Q[b]), values[b, : s.r], values[b, s.r :], P[b])
        np.testing.assert_allclose(qd[b], one.qdot, rtol=0, atol=1e-12)
        np.testing.assert_allclose(cd[b], one.cdot, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(ld[b], one.lamdot, rtol=1e-10, atol=1e-10)
        assert rate[b] == pytest.approx(one.rate, rel=1e-12)
        np.testing.assert_allclose(basis[b], one.basis, rtol=0, atol=1e-12)


@pytest.mark.parametrize("j", [0, 1, 2])
def test_ensemble_ends_where_each_run_ends_on_its_own(rng, j):
    """End configurations and costs against each member integrated alone at a 1e-12 tolerance."""
    planner = _planner()
    s, Q, values = _members(planner, j, rng)
    _, _, t0, tf = planner.segment_list[j]
    P = np.array([planner.segment_basis(j, q) for q in Q])
    tol = dict(t0=t0, tf=tf, max_step=planner.max_step)
    together = integrate_ensemble(s, Q, values[:, : s.r], values[:, s.r :], P, rtol=1e-8, atol=1e-8, **tol)
    assert together.q_final.shape == Q.shape and together.cost.shape == (len(Q),)
    for b in range(len(Q)):
        alone = integrate_task_adaptive(
            s, Q[b], values[b, : s.r], values[b, s.r :], P[b], rtol=1e-12, atol=1e-12, record=False, **tol
        )
        # the integrator's error at rtol = atol = 1e-8 over a segment of at most 1 s
        np.testing.assert_allclose(together.q_final[b], alone.q_final, rtol=0, atol=1e-6)
        assert together.cost[b] == pytest.approx(alone.cost, rel=1e-6)


def test_shared_steps_give_the_linearisation_of_separate_runs(rng):
    """The node coordinates and ∇_w V_o with shared steps against those of runs integrated one by one."""
    planner = _planner(segments=(2, 2))
    pbar = 0.05 * rng.normal(size=planner.n_parameters)
    shared = NodeCoordinates.linearize(planner, pbar, differences="central", shared_steps=True)
    apart = NodeCoordinates.linearize(planner, pbar, differences="central", shared_steps=False)
    np.testing.assert_array_equal(shared.q_end, apart.q_end)  # the same reference plan
    for a, b in zip(shared.gain_inverse, apart.gain_inverse, strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-5 * np.abs(b).max())
    err = np.abs(shared.gradient - apart.gradient).max() / np.abs(apart.gradient).max()
    assert err < 1e-6, err  # both are central differences of the same flow, O(step²) = 1e-10 apart


@pytest.mark.parametrize("value", [1e3, 1e4])
def test_ensemble_and_single_run_raise_where_a_member_diverges(value):
    """A run whose self-motion runs away ends with the integrator's error (no silent NaN).

    With 1e3 the first step is accepted and the motion runs away after it; with 1e4 every
    stage of the first trial steps fails, before any error estimate exists.
    """
    planner = _planner()
    _, s, t0, tf = planner.segment_list[0]
    q = planner.q0[planner.model.kin.kinematic_indices][planner.model.planned].copy()
    P = np.array([planner.P0, planner.P0])
    values = np.array([[0.0] * (s.r + s.k), [value] * (s.r + s.k)])
    with pytest.raises(mm_dyn.SimulationError, match="diverged"):
        integrate_ensemble(
            s, np.array([q, q]), values[:, : s.r], values[:, s.r :], P, t0=t0, tf=tf, rtol=1e-8, atol=1e-8, max_steps=50
        )
    with pytest.raises(mm_dyn.SimulationError, match="diverged"):
        planner.run_segment(0, q, values[1, : s.r], values[1, s.r :])


def test_ensemble_names_the_argument_of_the_wrong_shape():
    planner = _planner()
    _, s, t0, tf = planner.segment_list[0]
    q = planner.q0[planner.model.kin.kinematic_indices][planner.model.planned].copy()
    Q, P = np.array([q, q]), np.array([planner.P0, planner.P0])
    C, L = np.zeros((2, s.r)), np.zeros((2, s.k))
    with pytest.raises(mm_dyn.ShapeError, match="C0"):
        integrate_ensemble(s, Q, C[:1], L, P, t0=t0, tf=tf)
    with pytest.raises(mm_dyn.ShapeError, match="P0"):
        integrate_ensemble(s, Q, C, L, P[:, :, :1], t0=t0, tf=tf)
    with pytest.raises(mm_dyn.ShapeError, match="Q0"):
        integrate_ensemble(s, q, C, L, P, t0=t0, tf=tf)
    with pytest.raises(mm_dyn.InvalidArgumentError, match="tf"):
        integrate_ensemble(s, Q, C, L, P, t0=tf, tf=t0)
