"""The compiled kernels of the body-frame path (mm_dyn.body_frame_kernels) against the NumPy code they replace."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

import mm_dyn
from mm_dyn import body_frame_kernels

from .test_steered import class_21, tricycle
from .test_wheels import tiago_dual


def _robots(tmp_path):
    """Every bundled steered base and caster base, the test-suite steered bases, tiago_dual's four casters."""
    yield from (mm_dyn.load(name) for name in ("car_2dof", "swerve_2dof", "pr2_base_2dof", "caster_2dof"))
    yield class_21(tmp_path)  # one steered wheel with casters
    yield tricycle()  # a fixed axle and one steered wheel: no concurrency row
    yield tiago_dual()


def _path(robot):
    return robot._steered_body or robot._body


def _counted(monkeypatch, path):
    """Record what each call of ``path.forward`` returns (None: handed to the NumPy path)."""
    results = []
    forward = path.forward

    def spy(*args):
        out = forward(*args)
        results.append(out)
        return out

    monkeypatch.setattr(path, "forward", spy)
    return results


def test_the_compiled_path_equals_the_numpy_path_to_rounding(tmp_path, monkeypatch):
    """forward_dynamics and the simulation's right-hand side, kernel against NumPy, at random states with friction."""
    assert body_frame_kernels.KERNELS_AVAILABLE, "numba is in the test extra: the compiled path must be tested"
    rng = np.random.default_rng(26)
    for robot in _robots(tmp_path):
        path = _path(robot)
        assert path.kernels
        damping = np.zeros(robot.n)
        damping[3:] = rng.uniform(0.0, 0.5, robot.n - 3)
        robot.damping = damping  # τ_b = E τ - D ν in the kernel
        calls = _counted(monkeypatch, path)
        for _ in range(3):
            q = robot.random_configuration(rng)
            v, tau = rng.normal(size=robot.nv), rng.normal(size=robot.nu)
            vdot = robot.forward_dynamics(q, v, tau).copy()
            qdot, vdot_sim = (x.copy() for x in robot._qdot_vdot(q, v, tau))
            with monkeypatch.context() as m:
                m.setattr(path, "kernels", False)
                ref = robot.forward_dynamics(q, v, tau)
                qdot_ref, vdot_sim_ref = robot._qdot_vdot(q, v, tau)
            scale = np.abs(ref).max()
            np.testing.assert_allclose(vdot, ref, rtol=1e-12, atol=1e-12 * scale)
            np.testing.assert_allclose(vdot_sim, vdot_sim_ref, rtol=1e-12, atol=1e-12 * scale)
            np.testing.assert_allclose(qdot, qdot_ref, rtol=1e-12, atol=1e-12 * np.abs(qdot_ref).max())
            np.testing.assert_allclose(qdot, robot.qdot(q, v), atol=1e-12 * np.abs(qdot_ref).max())
        assert len(calls) == 6 and all(c is not None for c in calls)  # every call went through the kernel


@pytest.mark.parametrize("kernels", [True, False])
def test_singular_and_ill_conditioned_steering_raise_the_named_error_on_both_paths(kernels, monkeypatch):
    """car_2dof's front-left axle through the rear-left drive wheel's contact (β = π/2 + ε: cond A_d ≈ 1.3e2 / ε)."""
    robot = mm_dyn.load("car_2dof")
    path = _path(robot)
    monkeypatch.setattr(path, "kernels", kernels)
    calls = _counted(monkeypatch, path)
    v, tau = np.ones(robot.nv), np.ones(robot.nu)

    def state(eps):
        q = robot.neutral()
        q[robot.index("front_left_steer_joint")] = math.pi / 2 + eps
        return robot.consistent_steering(q)

    for eps in (0.0, 1e-13, 1e-10):  # singular, then 1-norm condition 1.3e15 and 1.3e12 (the basis raises above 1e12)
        q = state(eps)
        assert np.linalg.cond(path.basis.matrix(q)[:, path.basis.dep], 1) > 1e12
        with pytest.raises(mm_dyn.SingularConfigurationError, match="instantaneous centre of rotation"):
            robot.forward_dynamics(q, v, tau)
        with pytest.raises(mm_dyn.SingularConfigurationError, match="instantaneous centre of rotation"):
            robot._qdot_vdot(q, v, tau)
    assert calls == ([None] * 6 if kernels else [])  # the kernel hands such states to the NumPy path
    # condition 1.3e11: handed over (above COND_HANDOVER), the NumPy path solves it; 1.3e6: the kernel solves it
    for eps, handed in ((1e-9, True), (1e-4, False)):
        q = state(eps)
        out = robot.forward_dynamics(q, v, tau)
        ref = robot.reduced_dynamics(q, v).forward(tau)
        cond = np.linalg.cond(path.basis.matrix(q)[:, path.basis.dep], 1)
        assert np.abs(out - ref).max() < 1e-14 * cond * np.abs(ref).max()
        if kernels:
            assert (calls[-1] is None) == handed


@pytest.mark.parametrize("name", ["car_2dof", "caster_2dof"])
def test_a_copied_robot_keeps_its_kernel_buffers_consistent(name):
    """copy.deepcopy would give each view of the kernel's work array an array of its own: they are rebuilt."""
    robot = mm_dyn.load(name)
    rng = np.random.default_rng(3)
    q, v, tau = robot.random_configuration(rng), rng.normal(size=robot.nv), rng.normal(size=robot.nu)
    twin = copy.deepcopy(robot)
    buf = _path(twin)._kbuf
    assert np.shares_memory(buf.A, buf.work) and np.shares_memory(buf.nu, buf.work)
    ref = robot.reduced_dynamics(q, v).forward(tau)
    np.testing.assert_allclose(twin.forward_dynamics(q, v, tau), ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("name", ["swerve_2dof", "caster_2dof"])
def test_a_copied_robot_keeps_its_derivative_buffers_consistent(name):
    """The platform-frame derivatives' work array and its views survive copy.deepcopy of a robot that used them."""
    robot = mm_dyn.load(name)
    rng = np.random.default_rng(5)
    q, v, tau = robot.random_configuration(rng), rng.normal(size=robot.nv), rng.normal(size=robot.nu)
    robot.forward_dynamics_derivatives(q, v, tau)  # builds the path and its buffers
    twin = copy.deepcopy(robot)
    q2 = robot.random_configuration(rng)  # another state: stale buffers would show
    ref = robot.forward_dynamics_derivatives(q2, v, tau)
    got = twin.forward_dynamics_derivatives(q2, v, tau)
    for attr in ("vdot", "dvdot_dq", "dvdot_dv", "dvdot_dtau"):
        r = getattr(ref, attr)
        np.testing.assert_allclose(getattr(got, attr), r, rtol=0, atol=1e-10 * max(1.0, np.abs(r).max()))
