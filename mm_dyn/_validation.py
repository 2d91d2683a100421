"""Checks on user input, shared by every public entry point."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .exceptions import InvalidArgumentError, NonFiniteError, ShapeError


def as_vector(
    name: str, value: object, size: int, labels: Sequence[str] = (), hint: str | Callable[[], str] = ""
) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``size``.

    ``hint`` (the shape error's advice) may be a callable, called only when the shape is wrong:
    the robot's checks pass one, so that the hot paths do not build the string per call.

    Raises:
        ShapeError: if ``value`` is not one-dimensional of length ``size``.
        NonFiniteError: if it holds NaN or inf.
    """
    if np.iscomplexobj(value):
        raise InvalidArgumentError(name, value, "real numbers (got a complex array)")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, (size,), (), f"not a numeric array: {exc}") from exc
    if arr.shape != (size,):
        raise ShapeError(name, (size,), arr.shape, hint() if callable(hint) else hint)
    if not np.isfinite(arr).all():
        bad = np.flatnonzero(~np.isfinite(arr))
        raise NonFiniteError(name, bad, [labels[i] for i in bad] if len(labels) == size else ())
    return arr


def as_matrix(name: str, value: object, shape: tuple[int, int]) -> np.ndarray:
    """Return ``value`` as a finite float matrix of the given shape."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(name, shape, (), f"not a numeric array: {exc}") from exc
    if arr.shape != tuple(shape):
        raise ShapeError(name, shape, arr.shape)
    if not np.isfinite(arr).all():
        raise NonFiniteError(name, np.flatnonzero(~np.isfinite(arr.ravel())))
    return arr


def as_positive(name: str, value: object) -> float:
    """Return ``value`` as a finite float > 0."""
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(name, value, "a positive number") from exc
    if not np.isfinite(out) or out <= 0.0:
        raise InvalidArgumentError(name, value, "a finite positive number")
    return out
