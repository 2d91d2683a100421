"""Reference trajectories with their first and second time derivatives.

A reference r(t) ∈ R^d gives the desired position r, velocity r' and acceleration
r'' at time t [s], as used by the tracking laws of Section 4 (q_d, q_d', q_d'' in
Eq. 31 and 40; y_d, y_d', y_d'' of an output). The elementary shapes are

- :class:`StraightLine`: r = r_0 + c (t - t_0), constant velocity c;
- :class:`Circle`: r = p_c + ρ [cos(ωt + θ_0), sin(ωt + θ_0)];
- :class:`Ramp`: a scalar line r = r_0 + ṙ (t - t_0), optionally held at both ends;
- :class:`Oscillation`: r = r_c + a sin(2π f t + θ_0);
- :class:`Constant` and :class:`FunctionReference` (user callables),
- :class:`SmoothStart`: any of them started from rest (a C² time warp),

and :class:`Stack` composes them per coordinate or per output, in order::

    from mm_dyn.controllers.references import Circle, Ramp, Stack
    q_d = Stack([Circle((0, 0), 0.5, 0.1), Ramp(0.0, np.deg2rad(1)), Ramp(0.2, 0.05)])
    sample = q_d.evaluate(1.5)        # ReferenceSample(position, velocity, acceleration), each (4,)
    path = q_d.position(np.linspace(0, 10, 101))   # (101, 4)

Every ``evaluate``/``position``/``velocity``/``acceleration`` accepts a scalar
time (arrays of shape (d,) come back) or a 1-D array of N times (arrays of shape
(N, d)); the interface itself, :class:`Reference`, is in :mod:`mm_dyn.controllers.reference`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from mm_dyn.exceptions import InvalidArgumentError, ShapeError

from .reference import Reference, ReferenceSample
from .reference import scalar as _scalar
from .reference import vector as _vector


class Constant(Reference):
    """r(t) = r_0, r' = r'' = 0.

    Args:
        value: r_0, shape (d,) (a scalar gives d = 1).
        names: Labels of the entries.
    """

    def __init__(self, value, names: Sequence[str] | None = None) -> None:
        self.value = _vector("value", value)
        self.dim = self.value.size
        self.names = tuple(names) if names is not None else self._default_names("constant")

    def _evaluate(self, t):
        p = np.broadcast_to(self.value, (t.size, self.dim)).copy()
        z = np.zeros_like(p)
        return p, z, z.copy()

    def _at(self, t):
        return self.value.copy(), np.zeros(self.dim), np.zeros(self.dim)


class StraightLine(Reference):
    """Motion along a straight line at constant velocity: r(t) = r_0 + c (t - t_0).

    r' = c, r'' = 0. Any dimension d (a planar path, a 3-D path, joint ramps).

    Args:
        start: r_0 = r(t_0), shape (d,) [m or rad].
        velocity: c, shape (d,) [m/s or rad/s].
        t0: Time at which r = r_0 [s].
        names: Labels of the entries.
    """

    def __init__(self, start, velocity, t0: float = 0.0, names: Sequence[str] | None = None) -> None:
        self.start = _vector("start", start)
        self.dim = self.start.size
        self.rate = _vector("velocity", velocity, self.dim)
        self.t0 = _scalar("t0", t0)
        self.names = tuple(names) if names is not None else self._default_names("line")

    @classmethod
    def between(cls, start, end, duration: float, t0: float = 0.0, names: Sequence[str] | None = None) -> StraightLine:
        """The line from ``start`` at t_0 to ``end`` at t_0 + ``duration`` [s] at constant speed."""
        start = _vector("start", start)
        end = _vector("end", end, start.size)
        duration = _scalar("duration", duration, positive=True)
        return cls(start, (end - start) / duration, t0=t0, names=names)

    def _evaluate(self, t):
        dt = (t - self.t0)[:, None]
        p = self.start + dt * self.rate
        v = np.broadcast_to(self.rate, p.shape).copy()
        return p, v, np.zeros_like(p)

    def _at(self, t):
        return self.start + (t - self.t0) * self.rate, self.rate.copy(), np.zeros(self.dim)


class Circle(Reference):
    """A planar circle at constant angular speed.

    .. math:: r(t) = p_c + \\rho\\,[\\cos\\theta(t),\\ \\sin\\theta(t)], \\quad \\theta = \\omega (t - t_0) + \\theta_0

    r' = ρω [-sin θ, cos θ], r'' = -ω² (r - p_c).

    Args:
        center: p_c, shape (2,) [m].
        radius: ρ > 0 [m].
        angular_speed: ω [rad/s] (negative runs clockwise).
        phase: θ_0 [rad].
        t0: Time at which θ = θ_0 [s].
        names: Labels (default "x", "y").
    """

    def __init__(
        self,
        center,
        radius: float,
        angular_speed: float,
        phase: float = 0.0,
        t0: float = 0.0,
        names: Sequence[str] | None = None,
    ) -> None:
        self.center = _vector("center", center, 2)
        self.radius = _scalar("radius", radius, positive=True)
        self.angular_speed = _scalar("angular_speed", angular_speed)
        self.phase = _scalar("phase", phase)
        self.t0 = _scalar("t0", t0)
        self.dim = 2
        self.names = tuple(names) if names is not None else ("x", "y")

    @classmethod
    def through(
        cls, start, center, angular_speed: float, t0: float = 0.0, names: Sequence[str] | None = None
    ) -> Circle:
        """The circle about ``center`` that passes through ``start`` at t_0."""
        start = _vector("start", start, 2)
        center = _vector("center", center, 2)
        d = start - center
        radius = float(np.hypot(*d))
        if radius == 0.0:
            raise InvalidArgumentError("start", start.tolist(), "a point different from the centre")
        return cls(center, radius, angular_speed, float(np.arctan2(d[1], d[0])), t0, names)

    def _evaluate(self, t):
        w = self.angular_speed
        th = w * (t - self.t0) + self.phase
        c, s = np.cos(th), np.sin(th)
        rho = self.radius
        p = self.center + rho * np.column_stack([c, s])
        v = rho * w * np.column_stack([-s, c])
        a = -(w * w) * rho * np.column_stack([c, s])
        return p, v, a

    def _at(self, t):
        w, rho = self.angular_speed, self.radius
        th = w * (t - self.t0) + self.phase
        c, s = np.cos(th), np.sin(th)
        cx, cy = self.center
        return (
            np.array([cx + rho * c, cy + rho * s]),
            np.array([-rho * w * s, rho * w * c]),
            np.array([-w * w * rho * c, -w * w * rho * s]),
        )


class Ramp(Reference):
    """A scalar ramp: r(t) = r_0 + ṙ (t - t_0) on [t_0, t_0 + T], held constant outside.

    r' = ṙ inside the ramp and 0 outside; r'' = 0 everywhere except at the two
    corners, where r' jumps (a tracking law sees a velocity step there). With
    ``duration=None`` the ramp never ends; with ``hold_before=False`` it is
    extended backwards before t_0 (a line).

    Args:
        start: r_0 [m or rad].
        rate: ṙ [units/s].
        t0: Start of the ramp [s].
        duration: T [s], or ``None`` for no end.
        hold_before: Hold r = r_0 for t < t_0.
        name: Label of the entry.
    """

    def __init__(
        self,
        start: float,
        rate: float,
        t0: float = 0.0,
        duration: float | None = None,
        hold_before: bool = True,
        name: str = "ramp",
    ) -> None:
        self.start = _scalar("start", start)
        self.rate = _scalar("rate", rate)
        self.t0 = _scalar("t0", t0)
        self.duration = None if duration is None else _scalar("duration", duration, positive=True)
        self.hold_before = bool(hold_before)
        self.dim = 1
        self.names = (name,)

    def _evaluate(self, t):
        lo = self.t0 if self.hold_before else -np.inf
        hi = np.inf if self.duration is None else self.t0 + self.duration
        tc = np.clip(t, lo, hi)
        p = self.start + self.rate * (tc - self.t0)
        inside = (t >= lo) & (t <= hi)
        v = np.where(inside, self.rate, 0.0)
        return p[:, None], v[:, None], np.zeros((t.size, 1))

    def _at(self, t):
        p, v, a = self._at_values(t)
        return np.array(p), np.array(v), np.array(a)

    def _at_values(self, t):
        lo = self.t0 if self.hold_before else -np.inf
        hi = np.inf if self.duration is None else self.t0 + self.duration
        tc = min(max(t, lo), hi)
        return [float(self.start + self.rate * (tc - self.t0))], [self.rate if lo <= t <= hi else 0.0], [0.0]


class Oscillation(Reference):
    """A sinusoid about a centre: r(t) = r_c + a sin(2π f (t - t_0) + θ_0).

    r' = 2πf a cos(·), r'' = -(2πf)² a sin(·). Vector centres and amplitudes
    give d entries oscillating at the same frequency.

    Args:
        center: r_c, shape (d,) or scalar [m or rad].
        amplitude: a, same shape as ``center``.
        frequency: f [Hz] (> 0).
        phase: θ_0 [rad].
        t0: Time origin [s].
        names: Labels of the entries.
    """

    def __init__(
        self,
        center,
        amplitude,
        frequency: float,
        phase: float = 0.0,
        t0: float = 0.0,
        names: Sequence[str] | None = None,
    ) -> None:
        self.center = _vector("center", center)
        self.dim = self.center.size
        self.amplitude = _vector("amplitude", np.broadcast_to(amplitude, (self.dim,)), self.dim)
        self.frequency = _scalar("frequency", frequency, positive=True)
        self.phase = _scalar("phase", phase)
        self.t0 = _scalar("t0", t0)
        self.names = tuple(names) if names is not None else self._default_names("oscillation")

    def _evaluate(self, t):
        w = 2.0 * np.pi * self.frequency
        th = (w * (t - self.t0) + self.phase)[:, None]
        s, c = np.sin(th), np.cos(th)
        a = self.amplitude
        return self.center + a * s, w * a * c, -(w * w) * a * s

    def _at(self, t):
        w = 2.0 * np.pi * self.frequency
        th = w * (t - self.t0) + self.phase
        s, c = np.sin(th), np.cos(th)
        a = self.amplitude
        return self.center + a * s, (w * c) * a, (-(w * w) * s) * a


class FunctionReference(Reference):
    """A reference from user callables r(t), r'(t), r''(t), each returning shape (d,).

    Args:
        position: t -> r(t).
        velocity: t -> r'(t).
        acceleration: t -> r''(t).
        dim: d.
        names: Labels of the entries.
    """

    def __init__(
        self,
        position: Callable[[float], np.ndarray],
        velocity: Callable[[float], np.ndarray],
        acceleration: Callable[[float], np.ndarray],
        dim: int,
        names: Sequence[str] | None = None,
    ) -> None:
        for nm, f in (("position", position), ("velocity", velocity), ("acceleration", acceleration)):
            if not callable(f):
                raise InvalidArgumentError(nm, f, "a callable t -> array of shape (dim,)")
        if int(dim) != dim or dim < 1:
            raise InvalidArgumentError("dim", dim, "a positive integer")
        self._f = (position, velocity, acceleration)
        self.dim = int(dim)
        self.names = tuple(names) if names is not None else self._default_names("r")

    def _evaluate(self, t):
        out = []
        for nm, f in zip(("position", "velocity", "acceleration"), self._f, strict=True):
            rows = np.array([_vector(f"{nm}({ti:g})", f(float(ti)), self.dim) for ti in t])
            out.append(rows.reshape(t.size, self.dim))
        return out[0], out[1], out[2]


class Stack(Reference):
    """References stacked into one vector: r = [r_1; r_2; ...] (per coordinate or output).

    Args:
        parts: The references, in order; their dimensions add up.
        names: Labels of all entries (default: the parts' own).
    """

    def __init__(self, parts: Sequence[Reference], names: Sequence[str] | None = None) -> None:
        parts = list(parts)
        if not parts:
            raise InvalidArgumentError("parts", parts, "at least one Reference")
        for i, p in enumerate(parts):
            if not isinstance(p, Reference):
                raise InvalidArgumentError(f"parts[{i}]", p, "a Reference (StraightLine, Circle, Ramp, ...)")
        self.parts = tuple(parts)
        self.dim = sum(p.dim for p in parts)
        if names is not None and len(names) != self.dim:
            raise ShapeError("names", (self.dim,), (len(names),))
        self.names = tuple(names) if names is not None else tuple(n for p in parts for n in p.names)

    def _evaluate(self, t):
        ps, vs, as_ = zip(*(p._evaluate(t) for p in self.parts), strict=True)
        return np.hstack(ps), np.hstack(vs), np.hstack(as_)

    def _at(self, t):
        # the parts' entries as floats, joined into one array each: for the few entries of a
        # coordinate reference, cheaper than an array per part and entry and three concatenations
        ps, vs, as_ = [], [], []
        for part in self.parts:
            p, v, a = part._at_values(t)
            ps += p
            vs += v
            as_ += a
        return np.array(ps), np.array(vs), np.array(as_)


class SmoothStart(Reference):
    """A reference started from rest: r̃(t) = r(σ(t)), σ' rising smoothly from 0 to 1 over T.

    With τ = t - t_0 and x = τ / T, the time warp is

    .. math::
        \\sigma'(t) = 10x^3 - 15x^4 + 6x^5 \\ (0 \\le x \\le 1), \\qquad
        \\sigma = t_0 + T\\,(2.5x^4 - 3x^5 + x^6)

    σ = t_0 before t_0 and σ = t - T/2 after t_0 + T, so r̃ starts at r(t_0) at rest
    (r̃' = r̃'' = 0), is C² everywhere, and runs as r delayed by T/2 after the blend:

    .. math::
        \\tilde r' = r'(\\sigma)\\,\\sigma', \\qquad
        \\tilde r'' = r''(\\sigma)\\,\\sigma'^2 + r'(\\sigma)\\,\\sigma''

    Args:
        reference: The reference r to start smoothly.
        duration: T > 0 [s], the blend time.
        t0: Start time [s].
    """

    def __init__(self, reference: Reference, duration: float, t0: float = 0.0) -> None:
        if not isinstance(reference, Reference):
            raise InvalidArgumentError("reference", reference, "a Reference")
        self.inner = reference
        self.duration = _scalar("duration", duration, positive=True)
        self.t0 = _scalar("t0", t0)
        self.dim = reference.dim
        self.names = reference.names

    def warp(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(σ, σ', σ'') at the times t (shape (N,))."""
        T = self.duration
        x = np.clip((t - self.t0) / T, 0.0, 1.0)
        blend = x**4 * (2.5 - 3.0 * x + x * x)
        sig = np.where(t - self.t0 >= T, t - 0.5 * T, self.t0 + T * blend)
        sd = x**3 * (10.0 - 15.0 * x + 6.0 * x * x)
        sdd = np.where((x > 0.0) & (x < 1.0), 30.0 * x * x * (1.0 - x) ** 2 / T, 0.0)
        return sig, sd, sdd

    def _evaluate(self, t):
        sig, sd, sdd = self.warp(t)
        p, v, a = self.inner._evaluate(sig)
        return p, v * sd[:, None], a * (sd * sd)[:, None] + v * sdd[:, None]

    def _at(self, t):
        T, tau = self.duration, t - self.t0
        if tau <= 0.0:
            sig, sd, sdd = self.t0, 0.0, 0.0
        elif tau >= T:
            sig, sd, sdd = t - 0.5 * T, 1.0, 0.0
        else:
            x = tau / T
            sig = self.t0 + T * x**4 * (2.5 - 3.0 * x + x * x)
            sd = x**3 * (10.0 - 15.0 * x + 6.0 * x * x)
            sdd = 30.0 * x * x * (1.0 - x) ** 2 / T
        p, v, a = self.inner._at(sig)
        return p, v * sd, a * (sd * sd) + v * sdd


def as_reference(value, dim: int, name: str = "reference") -> Reference:
    """A :class:`Reference` of dimension ``dim`` from a Reference or a constant array.

    Raises:
        ShapeError: the dimension differs from ``dim``.
        InvalidArgumentError: ``value`` is neither a Reference nor numeric.
    """
    if isinstance(value, Reference):
        ref = value
    elif callable(value):
        raise InvalidArgumentError(
            name, value, "a Reference (StraightLine, Circle, Ramp, Oscillation, Stack, FunctionReference)"
        )
    else:
        ref = Constant(value)
    if ref.dim != dim:
        raise ShapeError(f"{name} (dimension)", (dim,), (ref.dim,), "one entry per tracked coordinate or output")
    return ref


__all__ = [
    "Circle",
    "Constant",
    "FunctionReference",
    "Oscillation",
    "Ramp",
    "Reference",
    "ReferenceSample",
    "SmoothStart",
    "Stack",
    "StraightLine",
    "as_reference",
]
