"""Analytic derivatives of the reduced dynamics against central finite differences of forward_dynamics."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn
from mm_dyn.derivatives import DerivativesNotAvailableError

from .conftest import make_robot, random_state
from .derivative_checks import VARIANTS, worst_forward_derivative_error
from .derivative_checks import central as _central
from .derivative_checks import rel as _rel

ROBOTS = ("planar_2dof", "omni_3dof", "omni_3dof_real", "omni_platform", "free_base", "tiago", "omni_ur5")
N_STATES = 100


@pytest.mark.parametrize("name", ROBOTS)
def test_forward_derivatives_match_central_differences(name):
    """∂v'/∂q, ∂v'/∂v, ∂v'/∂τ within 1e-6 (relative, Frobenius) at 100 random states per robot.

    The model variant cycles over the states (34 full, 33 each partial model).
    """
    robot = make_robot(name)
    worst = worst_forward_derivative_error(robot, np.random.default_rng(7), N_STATES)
    assert worst < 1e-6, worst


def test_massless_wheels_take_the_reduced_form():
    """Wheels without mass or inertia: the body model's M_b is singular (its KKT solve gives NaN), K is not.

    forward_dynamics falls back to the reduced form there; so must its derivatives, which are
    compared with central differences of it. An infinite heading is named, not a math domain error.
    """
    import pinocchio as pin  # noqa: PLC0415

    robot = mm_dyn.load("planar_2dof")
    for w in robot.wheel_names:
        robot.model.inertias[robot.model.getJointId(w)] = pin.Inertia.Zero()
    robot.refresh()
    rng = np.random.default_rng(2)
    q, v, tau = random_state(robot, rng)
    d = robot.forward_dynamics_derivatives(q, v, tau)
    np.testing.assert_array_equal(d.vdot, robot.forward_dynamics(q, v, tau))
    fd = _central(lambda x: robot.forward_dynamics(x, v, tau), q, 1e-6)
    assert _rel(d.dvdot_dq, fd) < 1e-6
    assert _rel(d.dvdot_dv, _central(lambda x: robot.forward_dynamics(q, x, tau), v, 1e-6)) < 1e-6
    q[2] = np.inf
    with pytest.raises(mm_dyn.NonFiniteError, match="platform_yaw"):
        robot.forward_dynamics_derivatives(q, v, tau)


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "mecanum_5dof"])
def test_forward_derivatives_with_joint_damping(name):
    """The same bound with viscous damping on every joint (planar_2dof's URDF has none, the others' less).

    planar_2dof takes the KKT-inverse path, omni_3dof and mecanum_5dof the folded tree:
    each adds the damping's D Ñ to ∂ID/∂ν its own way.
    """
    robot = mm_dyn.load(name)
    robot.damping = np.where(np.arange(robot.n) >= 3, np.linspace(0.2, 1.5, robot.n), 0.0)
    worst = worst_forward_derivative_error(robot, np.random.default_rng(5), 30)
    assert worst < 1e-6, worst


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "free_base", "tiago", "omni_ur5"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_inverse_derivatives(name, variant):
    """Inverse map: central differences of inverse_dynamics, and the K-form consistency with the forward map."""
    robot = make_robot(name)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, v, tau = random_state(robot, rng)
        vdot = robot.forward_dynamics(q, v, tau, model=variant)
        d = robot.inverse_dynamics_derivatives(q, v, vdot, model=variant)
        f = robot.forward_dynamics_derivatives(q, v, tau, model=variant)
        Jq = _central(lambda x, v=v, a=vdot, inv=robot.inverse_dynamics: inv(x, v, a, model=variant), q, 1e-6)
        Jv = _central(lambda x, q=q, a=vdot, inv=robot.inverse_dynamics: inv(q, x, a, model=variant), v, 1e-6)
        Ja = _central(lambda x, q=q, v=v, inv=robot.inverse_dynamics: inv(q, v, x, model=variant), vdot, 1e-6)
        assert _rel(d.dtau_dq, Jq) < 1e-6
        assert _rel(d.dtau_dv, Jv) < 1e-6
        assert _rel(d.dtau_dvdot, Ja) < 1e-6
        # S τ = K v' - C: S ∂τ/∂v' = K, and along the forward map S ∂τ/∂x = -K ∂v'/∂x
        S = robot.reduced_dynamics(q, v, model=variant).S
        np.testing.assert_allclose(S @ d.dtau_dvdot, f.K, rtol=1e-9, atol=1e-9 * np.abs(f.K).max())
        scale = np.abs(f.K @ f.dvdot_dq).max() + 1.0
        np.testing.assert_allclose(S @ d.dtau_dq, -f.K @ f.dvdot_dq, atol=1e-8 * scale)
        np.testing.assert_allclose(S @ d.dtau_dv, -f.K @ f.dvdot_dv, atol=1e-8 * scale)
        if S.shape[0] == S.shape[1]:
            np.testing.assert_allclose(d.dtau_dvdot @ f.dvdot_dtau, np.eye(robot.nu), atol=1e-9)


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "tiago"])
def test_linearize(name):
    """(A, B) of x' = [F v; v'] against central differences, including ∂(F(q) v)/∂q."""
    robot = make_robot(name)
    rng = np.random.default_rng(3)
    n = robot.n

    def f(x, tau):
        q, v = x[:n], x[n:]
        return np.concatenate([robot.qdot(q, v), robot.forward_dynamics(q, v, tau)])

    for _ in range(3):
        q, v, tau = random_state(robot, rng)
        lin = robot.linearize(q, v, tau)
        A, B = lin
        x = np.concatenate([q, v])
        np.testing.assert_allclose(lin.f, f(x, tau), rtol=1e-12, atol=1e-12)
        assert _rel(A, _central(lambda y, tau=tau: f(y, tau), x, 1e-6)) < 1e-6
        assert _rel(B, _central(lambda u, x=x: f(x, u), tau, 1e-6)) < 1e-6
        # the kinematic rows alone: ∂(F v)/∂q only through the heading
        dFv = _central(lambda y, v=v: robot.qdot(y, v), q, 1e-6)
        np.testing.assert_allclose(A[:n, :n], dFv, atol=1e-8)


def test_bad_input_and_unsupported_basis():
    robot = make_robot("planar_2dof")
    q, v, tau = robot.neutral(), np.zeros(robot.nv), np.zeros(robot.nu)
    with pytest.raises(mm_dyn.ShapeError):
        robot.forward_dynamics_derivatives(q[:-1], v, tau)
    with pytest.raises(mm_dyn.NonFiniteError):
        robot.linearize(q, np.full(robot.nv, np.nan), tau)
    with pytest.raises(mm_dyn.NonFiniteError, match="tau"):
        robot.forward_dynamics_derivatives(q, v, np.array([0.0, 0.0, np.inf, 0.0]))
    with pytest.raises(mm_dyn.NonFiniteError, match="vdot"):
        robot.inverse_dynamics_derivatives(q, v, np.full(robot.nv, np.nan))
    with pytest.raises(mm_dyn.ModelVariantError):
        robot.forward_dynamics_derivatives(q, v, tau, model="rigid")
    # the heading-only form F = F_k + cos(phi) F_c + sin(phi) F_s (the fast path) is refused for
    # casters, not answered wrongly; their derivatives (and the Crocoddyl action models) take the general path
    other = mm_dyn.load("caster_2dof")
    with pytest.raises(DerivativesNotAvailableError, match="caster_front_swivel_joint"):
        other._basis_parts()
