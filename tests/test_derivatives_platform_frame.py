"""The platform-frame derivatives with casters and steered wheels (mm_dyn.body_frame_general_derivatives).

Against the general chain rule on the full model (mm_dyn.general_derivatives, a second
implementation), central differences of forward_dynamics, and the kernels against the NumPy code.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import mm_dyn
from mm_dyn.body_frame_general_derivatives import frame_general_path
from mm_dyn.general_derivatives import forward_derivatives, reference_forward_derivatives
from mm_dyn.testing import random_robot

from .derivative_checks import forward_jacobians_by_differences, rel
from .test_derivatives_casters import _powered
from .test_steered import class_21, tricycle
from .test_wheels import tiago_dual

BUNDLED = ("caster_2dof", "car_2dof", "swerve_2dof", "pr2_base_2dof")
#: random robots of every arrangement with casters or steered wheels (seed, kind)
RANDOM = tuple(
    (seed, kind)
    for kind in ("differential_drive", "powered_casters", "steered_casters", "car_like", "swerve")
    for seed in (0, 1)
)


@functools.cache
def _robot(name):
    if name == "powered_casters":
        return _powered()
    if name == "tiago_dual":
        return tiago_dual()
    if isinstance(name, tuple):
        return random_robot(name[0], kind=name[1]).load()
    return mm_dyn.load(name)


def _state(robot, rng):
    q = robot.random_configuration(rng)
    return q, rng.normal(size=robot.nv), rng.normal(size=robot.nu)


def _path_of(robot):
    path = frame_general_path(robot)
    if path is None:
        pytest.fail("random robot without casters or steered wheels")  # a regression of the generator
    return path


def _assert_equal_to_reference(robot, states, seed):
    path = _path_of(robot)
    rng = np.random.default_rng(seed)
    for _ in range(states):
        q, v, tau = _state(robot, rng)
        *got, kin = forward_derivatives(robot, q, v, tau, "full")  # the dispatch: the platform-frame path
        *ref, ref_kin = reference_forward_derivatives(robot, q, v, tau, "full")
        for a, b in zip(got, ref, strict=True):
            assert rel(a, b) < 1e-9, (robot.name, rel(a, b))
        for a, b in ((kin.P, ref_kin.P), (kin.jet.F, ref_kin.jet.F), (kin.qdot, ref_kin.qdot)):
            assert rel(a, b) < 1e-12
        d = robot.forward_dynamics_derivatives(q, v, tau)
        for a, b in zip((d.vdot, d.dvdot_dq, d.dvdot_dv, d.dvdot_dtau, d.K), ref, strict=True):
            assert rel(a, b) < 1e-9
    return path


@pytest.mark.parametrize("name", [*BUNDLED, "powered_casters", *RANDOM])
def test_platform_frame_path_equals_the_general_path(name):
    """(v', ∂v'/∂q, ∂v'/∂v, ∂v'/∂τ, K) and the q' rows' kinematics against the full-model chain rule."""
    robot = _robot(name)
    _assert_equal_to_reference(robot, 3, 5)


def test_platform_frame_path_equals_the_general_path_on_tiago_dual():
    """tiago_dual's four passive casters (n = 30), as above, and against central differences."""
    robot = _robot("tiago_dual")
    _assert_equal_to_reference(robot, 5, 6)
    q, v, tau = _state(robot, np.random.default_rng(7))
    d = robot.forward_dynamics_derivatives(q, v, tau)
    for got, diff in zip(
        (d.dvdot_dq, d.dvdot_dv, d.dvdot_dtau), forward_jacobians_by_differences(robot, q, v, tau, "full"), strict=True
    ):
        assert rel(got, diff) < 1e-6


@pytest.mark.parametrize("name", [*BUNDLED, "powered_casters", (2, "swerve"), (3, "steered_casters")])
def test_platform_frame_derivatives_against_central_differences(name, monkeypatch):
    """∂v'/∂(q, v, τ) of forward_dynamics_derivatives (through the new path) against differences of forward_dynamics."""
    robot = _robot(name)
    path = _path_of(robot)
    calls = []
    derivatives = path.derivatives
    monkeypatch.setattr(path, "derivatives", lambda *a: calls.append(1) or derivatives(*a))
    q, v, tau = _state(robot, np.random.default_rng(11))
    d = robot.forward_dynamics_derivatives(q, v, tau)
    assert calls == [1]
    np.testing.assert_allclose(d.vdot, robot.forward_dynamics(q, v, tau), rtol=1e-10, atol=1e-10)
    for got, diff in zip(
        (d.dvdot_dq, d.dvdot_dv, d.dvdot_dtau), forward_jacobians_by_differences(robot, q, v, tau, "full"), strict=True
    ):
        assert rel(got, diff) < 1e-6
    lin = robot.linearize(q, v, tau)  # the q' rows: ∂(F(q) v)/∂q through phi and β
    n = robot.n
    x = np.concatenate([q, v])
    h = 1e-6
    for i in range(n + robot.nv):
        e = np.zeros(n + robot.nv)
        e[i] = h
        col = (robot.qdot((x + e)[:n], (x + e)[n:]) - robot.qdot((x - e)[:n], (x - e)[n:])) / (2 * h)
        np.testing.assert_allclose(lin.A[:n, i], col, atol=1e-7 * max(1.0, np.abs(col).max()))


@pytest.mark.parametrize("name", [*BUNDLED, "powered_casters", *RANDOM[::2]])
def test_kernels_equal_the_numpy_code(name, monkeypatch):
    """The compiled kernels against the NumPy fallback (use_kernels off), 1e-12 relative."""
    robot = _robot(name)
    path = _path_of(robot)
    assert path.use_kernels  # the [test] extra installs numba
    rng = np.random.default_rng(13)
    for _ in range(3):
        q, v, tau = _state(robot, rng)
        fast = path.derivatives_and_kinematics(q, v, tau)
        monkeypatch.setattr(path, "use_kernels", False)
        slow = path.derivatives_and_kinematics(q, v, tau)
        monkeypatch.undo()
        for a, b in zip(fast[:5], slow[:5], strict=True):
            assert rel(a, b) < 1e-12
        for a, b in ((fast[5].P, slow[5].P), (fast[5].F, slow[5].F), (fast[5].qdot, slow[5].qdot)):
            assert rel(a, b) < 1e-12


@pytest.mark.parametrize("kernels", [True, False])
def test_singular_steering_raises_the_named_error(kernels, monkeypatch):
    """A_d singular (the ICR on a drive wheel's contact): the basis' SingularConfigurationError from both paths."""
    robot = mm_dyn.load("car_2dof")
    path = _path_of(robot)
    monkeypatch.setattr(path, "use_kernels", kernels)
    q = robot.neutral()
    q[robot.index("front_left_steer_joint")] = math.pi / 2
    q = robot.consistent_steering(q)
    v, tau = np.ones(robot.nv), np.ones(robot.nu)
    with pytest.raises(mm_dyn.SingularConfigurationError, match="instantaneous centre of rotation"):
        robot.forward_dynamics_derivatives(q, v, tau)
    # past the forward dynamics: the jet itself
    solve = path._kernels if kernels else path._solve_numpy
    with pytest.raises(mm_dyn.SingularConfigurationError, match="instantaneous centre of rotation"):
        solve(q, v, v, tau)


@pytest.mark.parametrize("bad", ["q", "v", "tau"])
def test_non_finite_arguments_are_named(bad):
    """NaN or inf in an argument: NonFiniteError naming it, from the derivatives and the linearisation."""
    robot = _robot("car_2dof")
    args = dict(zip(("q", "v", "tau"), _state(robot, np.random.default_rng(2)), strict=True))
    args[bad][2 if bad == "q" else 0] = np.inf if bad == "q" else np.nan  # the heading: math.cos(inf)
    for fn in (robot.forward_dynamics_derivatives, robot.linearize):
        with pytest.raises(mm_dyn.NonFiniteError, match=f"^{bad} holds NaN or inf"):
            fn(args["q"], args["v"], args["tau"])


@pytest.mark.parametrize("name", ["caster_2dof", "car_2dof"])
def test_massless_wheels_take_the_reduced_v_dot(name):
    """Wheels without mass: the body model's KKT solve gives NaN, K = Ñᵀ M_b Ñ is still positive definite."""
    import pinocchio as pin  # noqa: PLC0415

    robot = mm_dyn.load(name)
    for w in robot.wheel_names:
        robot.model.inertias[robot.model.getJointId(w)] = pin.Inertia.Zero()
    robot.refresh()
    q, v, tau = _state(robot, np.random.default_rng(4))
    d = robot.forward_dynamics_derivatives(q, v, tau)
    np.testing.assert_allclose(d.vdot, robot.forward_dynamics(q, v, tau), rtol=1e-10, atol=1e-10)
    for got, diff in zip(
        (d.dvdot_dq, d.dvdot_dv, d.dvdot_dtau), forward_jacobians_by_differences(robot, q, v, tau, "full"), strict=True
    ):
        assert rel(got, diff) < 1e-6


def test_a_singular_reduced_inertia_is_flagged_by_the_solve_kernel():
    """K = Ñᵀ M_b Ñ with M_b = 0: the kernel's Cholesky flags it (the caller then lets LAPACK name it)."""
    from mm_dyn.body_frame_general_solve import solve  # noqa: PLC0415

    robot = _robot("car_2dof")
    path = _path_of(robot)
    q, v, tau = _state(robot, np.random.default_rng(8))
    path.derivatives(q, v, tau)  # fills the kernel buffers at q
    n, nv = robot.n, robot.nv
    out = np.empty((nv, n + nv + robot.nu))
    K = np.empty((nv, nv))
    zeros = np.zeros((n, n))
    args = (path._W, path._sizes, v, v, zeros, zeros)
    assert solve(*args, zeros, np.zeros(n), robot.damping, tau, out, K) == 1
    assert solve(*args, np.eye(n), np.zeros(n), robot.damping, tau, out, K) == 0
    N = path._bufs[0]
    np.testing.assert_allclose(K, N.T @ N, rtol=1e-14, atol=1e-14)


def test_steered_bases_without_concurrency_rows_and_with_casters(tmp_path, monkeypatch):
    """A tricycle (a fixed axle, one steered wheel: no concurrency row) and one steered wheel with casters."""
    for robot in (tricycle(), class_21(tmp_path)):
        path = _assert_equal_to_reference(robot, 3, 9)
        q, v, tau = _state(robot, np.random.default_rng(10))
        fast = path.derivatives(q, v, tau)
        monkeypatch.setattr(path, "use_kernels", False)
        slow = path.derivatives(q, v, tau)
        monkeypatch.undo()
        for a, b in zip(fast, slow, strict=True):
            assert rel(a, b) < 1e-12
