"""The reference trajectory r(t) and its sample: the interface every tracking law reads.

A :class:`Reference` gives the desired position r, velocity r' and acceleration r'' at a
time t [s], at one time (arrays of shape (d,)) or at N times (arrays of shape (N, d)).
The shapes (lines, circles, ramps, ...) are in :mod:`mm_dyn.controllers.references`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from mm_dyn.exceptions import InvalidArgumentError, NonFiniteError, ShapeError


@dataclass(frozen=True)
class ReferenceSample:
    """A reference evaluated at one time or at N times.

    Attributes:
        t: The time(s) [s], scalar or shape (N,).
        position: r(t), shape (d,) or (N, d).
        velocity: r'(t), same shape [units/s].
        acceleration: r''(t), same shape [units/s²].
    """

    t: float | np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def vector(name: str, value, size: int | None = None) -> np.ndarray:
    """``value`` as a finite 1-D float array (of ``size`` entries, if given); raises ShapeError or NonFiniteError."""
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, (size if size is not None else -1,), (), f"not a numeric array: {exc}") from exc
    if arr.ndim != 1 or (size is not None and arr.shape != (size,)):
        raise ShapeError(name, (size if size is not None else arr.size,), arr.shape, "a 1-D array")
    if not np.isfinite(arr).all():
        raise NonFiniteError(name, np.flatnonzero(~np.isfinite(arr)))
    return arr


def scalar(name: str, value, *, positive: bool = False) -> float:
    """``value`` as a finite float (positive, if asked); raises InvalidArgumentError."""
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(name, value, "a real number") from exc
    if not np.isfinite(out) or (positive and out <= 0.0):
        raise InvalidArgumentError(name, value, "a finite positive number" if positive else "a finite number")
    return out


class Reference(ABC):
    """A desired trajectory r(t) ∈ R^d with r' and r'' (abstract).

    Subclasses implement :meth:`_evaluate` on a 1-D array of times. ``names``
    labels the d entries (for tables and plots).
    """

    dim: int
    names: tuple[str, ...]
    #: The last scalar-time sample, (t, sample): RK4's two mid-step stages, and a step's last
    #: stage and the next step's first, ask for the same time.
    _last: tuple[float, ReferenceSample] | None = None

    @abstractmethod
    def _evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(r, r', r'') at the times t (shape (N,)), each of shape (N, d)."""

    def evaluate(self, t: float | np.ndarray) -> ReferenceSample:
        """r(t), r'(t), r''(t) at a scalar time (arrays (d,)) or at N times (arrays (N, d)).

        A reference is a function of time: the sample at a scalar time is kept until the
        next scalar time is asked for, and its arrays are read-only (copy one to modify it).
        """
        if isinstance(t, float) and math.isfinite(t):  # the controllers' path: a float or np.float64
            last = self._last
            if last is not None and last[0] == t:
                return last[1]
            return self._sample(float(t))
        arr = np.asarray(t, dtype=float)
        if arr.ndim > 1:
            raise ShapeError("t", (-1,), arr.shape, "a time or a 1-D array of times [s]")
        if not np.isfinite(arr).all():
            raise NonFiniteError("t", np.flatnonzero(~np.isfinite(np.atleast_1d(arr))))
        if arr.ndim == 0:
            return self._sample(float(arr))
        p, v, a = self._evaluate(arr)
        return ReferenceSample(arr, p, v, a)

    def _sample(self, t: float) -> ReferenceSample:
        p, v, a = self._at(t)
        for arr in (p, v, a):
            arr.flags.writeable = False
        sample = ReferenceSample(t, p, v, a)
        self._last = (t, sample)
        return sample

    def _at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(r, r', r'') at one time, each (d,); subclasses may override with a faster scalar path."""
        p, v, a = self._evaluate(np.array([t]))
        return p[0], v[0], a[0]

    def _at_values(self, t: float) -> tuple[list[float], list[float], list[float]]:
        """:meth:`_at` as three lists of floats, the form a :class:`~mm_dyn.controllers.references.Stack` joins."""
        p, v, a = self._at(t)
        return p.tolist(), v.tolist(), a.tolist()

    def position(self, t: float | np.ndarray) -> np.ndarray:
        """r(t), shape (d,) or (N, d)."""
        return self.evaluate(t).position

    def velocity(self, t: float | np.ndarray) -> np.ndarray:
        """r'(t), shape (d,) or (N, d)."""
        return self.evaluate(t).velocity

    def acceleration(self, t: float | np.ndarray) -> np.ndarray:
        """r''(t), shape (d,) or (N, d)."""
        return self.evaluate(t).acceleration

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        """r(t), the same as :meth:`position`."""
        return self.position(t)

    def _default_names(self, prefix: str) -> tuple[str, ...]:
        return tuple(f"{prefix}[{i}]" for i in range(self.dim))

    def __repr__(self) -> str:
        return f"{type(self).__name__}(dim={self.dim})"


__all__ = ["Reference", "ReferenceSample"]
