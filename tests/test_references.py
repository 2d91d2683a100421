"""References: derivatives against finite differences, composition, scalar and vector evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from mm_dyn.controllers.references import (
    Circle,
    Constant,
    FunctionReference,
    Oscillation,
    Ramp,
    Reference,
    SmoothStart,
    Stack,
    StraightLine,
    as_reference,
)
from mm_dyn.exceptions import InvalidArgumentError, MmDynError, NonFiniteError, ShapeError

REFERENCES = {
    "line": lambda: StraightLine([0.5, -1.0, 0.2], [0.1, 0.3, -0.2], t0=0.7),
    "line_between": lambda: StraightLine.between([0.0, 0.0], [1.0, 2.0], 4.0),
    "circle": lambda: Circle((1.0, -0.5), 0.8, -0.7, phase=0.3, t0=0.2),
    "circle_through": lambda: Circle.through((0.0, 0.0), (0.0, 0.5), 0.2),
    "ramp": lambda: Ramp(0.3, -0.2, t0=-1.0, hold_before=False),
    "oscillation": lambda: Oscillation([0.6, 0.0], [0.1, 0.05], 0.4, phase=0.5),
    "smooth_start": lambda: SmoothStart(Stack([Circle((0, 0), 0.5, 0.3), Ramp(0.0, 0.1)]), 1.5, t0=0.2),
    "stack": lambda: Stack(
        [StraightLine([0, 0], [0.1, 0.05]), Ramp(0.0, np.deg2rad(1)), Oscillation(0.2, 0.1, 0.5), Constant([1, 2])]
    ),
    "function": lambda: FunctionReference(
        lambda t: np.array([np.sin(t), t**3]),
        lambda t: np.array([np.cos(t), 3 * t**2]),
        lambda t: np.array([-np.sin(t), 6 * t]),
        2,
    ),
}


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_derivatives_match_finite_differences(name):
    ref = REFERENCES[name]()
    # times away from the ramp/smooth-start corners, where r' or r'' is discontinuous by design
    t = np.array([0.05, 0.45, 1.1, 2.3, 3.7, 5.0])
    h = 1e-5
    s = ref.evaluate(t)
    dp = (ref.position(t + h) - ref.position(t - h)) / (2 * h)
    dv = (ref.velocity(t + h) - ref.velocity(t - h)) / (2 * h)
    scale = 1.0 + np.abs(s.velocity).max() + np.abs(s.acceleration).max()
    assert np.abs(dp - s.velocity).max() < 1e-8 * scale
    assert np.abs(dv - s.acceleration).max() < 1e-8 * scale
    assert s.position.shape == (t.size, ref.dim)


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_scalar_and_vector_evaluation_agree(name):
    ref = REFERENCES[name]()
    t = np.array([-0.3, 0.0, 0.2, 1.3, 1.7, 4.2])
    vec = ref.evaluate(t)
    for i, ti in enumerate(t):
        one = ref.evaluate(float(ti))
        assert one.position.shape == (ref.dim,)
        np.testing.assert_allclose(one.position, vec.position[i], rtol=0, atol=1e-14)
        np.testing.assert_allclose(one.velocity, vec.velocity[i], rtol=0, atol=1e-14)
        np.testing.assert_allclose(one.acceleration, vec.acceleration[i], rtol=0, atol=1e-14)


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_a_repeated_time_gives_the_same_read_only_sample(name):
    """The sample kept for the last scalar time: every kind of time argument, in RK4's order of stages."""
    ref = REFERENCES[name]()
    times = [0.4, 0.45, 0.45, 0.5, 0.5, np.float64(0.55), 0.55, 0.4, 2, np.array(0.5)]
    vec = ref.evaluate(np.array([float(t) for t in times]))
    for i, t in enumerate(times):
        one = ref.evaluate(t)
        assert one.t == float(t)
        for got, want in zip(
            (one.position, one.velocity, one.acceleration),
            (vec.position[i], vec.velocity[i], vec.acceleration[i]),
            strict=True,
        ):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-14)
            assert not got.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        ref.evaluate(0.5).position[0] = 1.0
    np.testing.assert_allclose(ref.evaluate(0.5).position, vec.position[3], rtol=0, atol=1e-14)


def test_closed_forms():
    c = Circle((1.0, 2.0), 0.5, 2.0)
    s = c.evaluate(np.linspace(0, 3, 7))
    np.testing.assert_allclose(np.linalg.norm(s.position - [1.0, 2.0], axis=1), 0.5)
    np.testing.assert_allclose(np.linalg.norm(s.velocity, axis=1), 1.0)
    np.testing.assert_allclose(s.acceleration, -4.0 * (s.position - [1.0, 2.0]), atol=1e-14)
    c2 = Circle.through((0.0, 0.0), (0.0, 0.5), 0.2)
    np.testing.assert_allclose(c2.position(0.0), [0.0, 0.0], atol=1e-15)
    line = StraightLine.between([0.0, 1.0], [2.0, 3.0], 4.0)
    np.testing.assert_allclose(line.position(4.0), [2.0, 3.0])
    r = Ramp(1.0, 0.5, t0=1.0, duration=2.0)
    np.testing.assert_allclose(r.position(np.array([0.0, 2.0, 5.0]))[:, 0], [1.0, 1.5, 2.0])
    np.testing.assert_allclose(r.velocity(np.array([0.0, 2.0, 5.0]))[:, 0], [0.0, 0.5, 0.0])


def test_smooth_start_starts_at_rest_and_joins_the_reference():
    inner = StraightLine([0.0], [2.0])
    ref = SmoothStart(inner, 1.0)
    s = ref.evaluate(0.0)
    assert s.position[0] == 0.0 and s.velocity[0] == 0.0 and s.acceleration[0] == 0.0
    # after the blend the warped reference is the original delayed by T/2
    t = np.array([1.0, 2.5, 7.0])
    np.testing.assert_allclose(ref.position(t), inner.position(t - 0.5), atol=1e-14)
    np.testing.assert_allclose(ref.velocity(t), inner.velocity(t), atol=1e-14)
    # C² at the corners: velocity and acceleration continuous
    for tc in (0.0, 1.0):
        lo, hi = ref.evaluate(tc - 1e-9), ref.evaluate(tc + 1e-9)
        assert abs(lo.velocity[0] - hi.velocity[0]) < 1e-7
        assert abs(lo.acceleration[0] - hi.acceleration[0]) < 1e-6


def test_stack_composes_in_order():
    a, b = Circle((0, 0), 1.0, 1.0), Ramp(0.2, 0.1, name="yaw")
    st = Stack([a, b])
    assert st.dim == 3 and st.names == ("x", "y", "yaw")
    t = np.array([0.3, 1.2])
    np.testing.assert_array_equal(st.position(t)[:, :2], a.position(t))
    np.testing.assert_array_equal(st.acceleration(t)[:, 2:], b.acceleration(t))
    assert isinstance(as_reference([1.0, 2.0, 3.0], 3), Reference)


@pytest.mark.parametrize(
    ("make", "error"),
    [
        (lambda: Circle((0, 0, 0), 1.0, 1.0), ShapeError),
        (lambda: Circle((0, 0), -1.0, 1.0), InvalidArgumentError),
        (lambda: StraightLine([0, 0], [1.0]), ShapeError),
        (lambda: StraightLine([0, np.nan], [1.0, 0.0]), NonFiniteError),
        (lambda: Oscillation(0.0, 1.0, 0.0), InvalidArgumentError),
        (lambda: Stack([]), InvalidArgumentError),
        (lambda: Stack([Ramp(0, 1), "x"]), InvalidArgumentError),
        (lambda: SmoothStart(Ramp(0, 1), 0.0), InvalidArgumentError),
        (lambda: as_reference(Ramp(0, 1), 2), ShapeError),
        (lambda: as_reference(lambda t: t, 1), InvalidArgumentError),
        (lambda: StraightLine.between([0, 0], [1, 1], -1.0), InvalidArgumentError),
        (lambda: Ramp(0.0, 1.0).evaluate(np.ones((2, 2))), ShapeError),
        (lambda: Ramp(0.0, 1.0).evaluate(np.nan), NonFiniteError),
    ],
)
def test_bad_input_raises_mm_dyn_errors(make, error):
    with pytest.raises(error) as info:
        make()
    assert isinstance(info.value, MmDynError)
