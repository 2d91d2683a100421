"""Analytic derivatives where F depends on the caster swivel angles, against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn
from mm_dyn.general_derivatives import basis_jet, forward_derivatives

from .conftest import make_robot, random_state
from .derivative_checks import VARIANTS, worst_forward_derivative_error
from .derivative_checks import central as _central
from .derivative_checks import rel as _rel
from .test_wheels import build


def _powered():
    casters = [
        mm_dyn.Caster(f"caster_{s}_swivel_joint", f"caster_{s}_wheel_joint", actuated=True) for s in ("front", "rear")
    ]
    platform = mm_dyn.Omnidirectional([], casters=casters)
    return mm_dyn.load("caster_2dof", platform, locked_joints=["left_wheel_joint", "right_wheel_joint"])


def _robot(name):
    return _powered() if name == "powered_casters" else build(name)


#: passive casters on a differential drive; powered casters (v holds the base rates, least-norm τ); tiago_dual
ROBOTS = ("caster_2dof", "powered_casters", "tiago_dual")
N_STATES = {"caster_2dof": 100, "powered_casters": 100, "tiago_dual": 40}


def test_second_swivel_derivative_of_the_caster_rows_converges_to_the_difference_of_the_first():
    robot = build("caster_2dof")
    rng = np.random.default_rng(2)
    for g in robot.constraint.caster_basis.casters:
        for beta in rng.uniform(-np.pi, np.pi, 5):
            exact = g.rows_second(beta)
            err = [np.abs((g.rows(beta + h)[1] - g.rows(beta - h)[1]) / (2 * h) - exact).max() for h in (1e-3, 1e-4)]
            assert err[1] < 1e-6 * np.abs(exact).max()
            assert err[1] < 0.02 * err[0]  # second order: a tenth of the step, a hundredth of the error


@pytest.mark.parametrize("name", ROBOTS)
def test_basis_jet_against_the_jacobian_basis_and_differences_of_its_partials(name):
    """F against -A_d⁻¹ A_i (Pinocchio Jacobians), ∂F/∂q against F_partials, ∂²F against differences of them."""
    robot = _robot(name)
    cons = robot.constraint
    rng = np.random.default_rng(4)
    for _ in range(3):
        q = robot.random_configuration(rng)
        jet = basis_jet(cons, q)
        assert set(jet.indices) == set(cons.configuration_indices.tolist())
        np.testing.assert_allclose(jet.F, cons.basis_general(q), atol=1e-12)
        dF = robot.F_partials(q)
        for k in range(robot.n):
            np.testing.assert_allclose(jet.dF.get(k, 0.0 * jet.F), dF[k], atol=1e-12)
        h = 1e-5
        for j in jet.indices:
            e = np.zeros(robot.n)
            e[j] = h
            ref = (robot.F_partials(q + e) - robot.F_partials(q - e)) / (2 * h)  # ref[k] = ∂²F/∂q_j∂q_k
            for k in range(robot.n):
                got = jet.d2F.get((j, k), 0.0 * jet.F)
                np.testing.assert_allclose(got, ref[k], atol=1e-7 * max(1.0, np.abs(ref).max()))


@pytest.mark.parametrize("name", ROBOTS)
def test_forward_derivatives_with_casters(name):
    """∂v'/∂(q, v, τ) within 1e-6 (relative, Frobenius) at random swivel angles; the variant cycles."""
    robot = _robot(name)
    assert not robot.constraint.platform_frame_constant
    worst = worst_forward_derivative_error(robot, np.random.default_rng(9), N_STATES[name], vdot_tol=1e-9)
    assert worst < 1e-6, worst


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_inverse_derivatives_with_casters(name, variant):
    """Inverse map against central differences of inverse_dynamics and the K-form of the forward map."""
    robot = _robot(name)
    rng = np.random.default_rng(21)
    inv = robot.inverse_dynamics
    for _ in range(2):
        q, v, tau = random_state(robot, rng)
        vdot = robot.forward_dynamics(q, v, tau, model=variant)
        d = robot.inverse_dynamics_derivatives(q, v, vdot, model=variant)
        f = robot.forward_dynamics_derivatives(q, v, d.tau, model=variant)  # at the τ the inverse returns
        np.testing.assert_allclose(d.tau, inv(q, v, vdot, model=variant), rtol=1e-10, atol=1e-10)
        assert _rel(d.dtau_dq, _central(lambda x, v=v, a=vdot: inv(x, v, a, model=variant), q, 1e-6)) < 1e-6
        assert _rel(d.dtau_dv, _central(lambda x, q=q, a=vdot: inv(q, x, a, model=variant), v, 1e-6)) < 1e-6
        assert _rel(d.dtau_dvdot, _central(lambda x, q=q, v=v: inv(q, v, x, model=variant), vdot, 1e-6)) < 1e-6
        S = robot.reduced_dynamics(q, v, model=variant).S
        np.testing.assert_allclose(S @ d.dtau_dvdot, f.K, rtol=1e-9, atol=1e-9 * np.abs(f.K).max())
        scale = np.abs(f.K @ f.dvdot_dq).max() + 1.0
        np.testing.assert_allclose(S @ d.dtau_dq, -f.K @ f.dvdot_dq, atol=1e-8 * scale)
        np.testing.assert_allclose(S @ d.dtau_dv, -f.K @ f.dvdot_dv, atol=1e-8 * scale)


@pytest.mark.parametrize("name", ROBOTS)
def test_linearize_with_casters(name):
    """(A, B) of x' = [F(q) v; v'] against central differences, ∂(F(q) v)/∂q through phi and the swivels."""
    robot = _robot(name)
    rng = np.random.default_rng(17)
    n = robot.n

    def f(x, tau):
        q, v = x[:n], x[n:]
        return np.concatenate([robot.qdot(q, v), robot.forward_dynamics(q, v, tau)])

    for _ in range(2):
        q, v, tau = random_state(robot, rng)
        lin = robot.linearize(q, v, tau)
        A, B = lin
        x = np.concatenate([q, v])
        np.testing.assert_allclose(lin.f, f(x, tau), rtol=1e-10, atol=1e-10)
        assert _rel(A, _central(lambda y, tau=tau: f(y, tau), x, 1e-6)) < 1e-6
        assert _rel(B, _central(lambda u, x=x: f(x, u), tau, 1e-6)) < 1e-6
        dFv = _central(lambda y, v=v: robot.qdot(y, v), q, 1e-6)
        np.testing.assert_allclose(A[:n, :n], dFv, atol=1e-8 * max(1.0, np.abs(dFv).max()))
        swivels = [c.swivel_index for c in robot.casters]
        assert np.abs(A[:n, swivels]).max() > 1e-3  # the swivel columns carry ∂F/∂β v


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "mecanum_5dof"])
def test_general_path_equals_the_heading_only_path(name):
    """Two implementations: the general chain rule (F_k, F_c, F_s as a jet) against the heading-only fast path."""
    robot = build(name) if name == "mecanum_5dof" else make_robot(name)
    rng = np.random.default_rng(23)
    for variant in VARIANTS:
        q, v, tau = random_state(robot, rng)
        d = robot.forward_dynamics_derivatives(q, v, tau, model=variant)
        vdot, dq, dv, dtau, K, _ = forward_derivatives(robot, q, v, tau, variant)
        for got, ref in ((vdot, d.vdot), (dq, d.dvdot_dq), (dv, d.dvdot_dv), (dtau, d.dvdot_dtau), (K, d.K)):
            np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(ref).max()))
