"""Analytic derivatives for Swedish/mecanum wheels and mimic joints, against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn

from .conftest import random_state
from .derivative_checks import VARIANTS, worst_forward_derivative_error
from .derivative_checks import central as _central
from .derivative_checks import rel as _rel
from .test_wheels import build

#: states per robot (the variant cycles over them); TIAGo Pro (n = 36) is slower per state
N_STATES = {"mecanum_5dof": 100, "tiago_pro": 100}


@pytest.mark.parametrize("name", ["mecanum_5dof", "tiago_pro"])
def test_forward_derivatives_of_platform_frame_constant_robots(name):
    """Mecanum wheels (and TIAGo Pro's mimic rows): ∂v'/∂(q, v, τ) within 1e-6 of central differences."""
    robot = build(name)
    assert robot.constraint.platform_frame_constant
    assert {w.kind for w in robot.wheels} == {"swedish"}
    worst = worst_forward_derivative_error(robot, np.random.default_rng(5), N_STATES[name])
    assert worst < 1e-6, worst


@pytest.mark.parametrize("name", ["mecanum_5dof", "tiago_pro"])
@pytest.mark.parametrize("variant", VARIANTS)
def test_inverse_derivatives_of_platform_frame_constant_robots(name, variant):
    """Inverse map against central differences of inverse_dynamics and the K-form of the forward map."""
    robot = build(name)
    rng = np.random.default_rng(13)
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
        # S τ = K v' - C: S ∂τ/∂v' = K, and along the forward map S ∂τ/∂x = -K ∂v'/∂x
        S = robot.reduced_dynamics(q, v, model=variant).S
        np.testing.assert_allclose(S @ d.dtau_dvdot, f.K, rtol=1e-9, atol=1e-9 * np.abs(f.K).max())
        scale = np.abs(f.K @ f.dvdot_dq).max() + 1.0
        np.testing.assert_allclose(S @ d.dtau_dq, -f.K @ f.dvdot_dq, atol=1e-8 * scale)
        np.testing.assert_allclose(S @ d.dtau_dv, -f.K @ f.dvdot_dv, atol=1e-8 * scale)


@pytest.mark.parametrize("name", ["omni_3dof", "mecanum_5dof"])
def test_folded_wheel_derivatives_with_rotor_inertia(name):
    """The ABA-derivatives path of symmetric omnidirectional bases (mm_dyn.body_frame), wheels with armature."""
    robot = mm_dyn.load(name)
    robot.model.armature[[robot.index(w.joint) for w in robot.wheels]] = 0.01
    robot.model.armature[robot.arm_indices] = 0.03
    robot.refresh()
    assert robot._body.folded is not None
    worst = worst_forward_derivative_error(robot, np.random.default_rng(21), 30)
    assert worst < 1e-6, worst
    q, v, tau = random_state(robot, np.random.default_rng(22))
    d = robot.forward_dynamics_derivatives(q, v, tau)
    np.testing.assert_allclose(d.K, robot.reduced_dynamics(q, v).K, rtol=1e-12, atol=1e-12)
