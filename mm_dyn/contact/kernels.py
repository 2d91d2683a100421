"""Compiled kernel of the ground forces on bolted contacts: every result from the multipliers, in one call.

After the KKT solve on the free-flyer body model (:mod:`mm_dyn.contact.free_flyer`), every
ground quantity of :meth:`~mm_dyn.contact.forces.GroundModel.compute` at one state is a few
dozen scalar operations on its multipliers λ: o = Z λ (longitudinal, lateral and normal forces,
μ N, the wrench in the platform frame), the utilisation |f_t| / (μ N), the wrench about the
world origin and the ZMP. :func:`ground_from_multipliers` does them in one call, compiled by numba
where available (:mod:`mm_dyn._jit`); the NumPy code of ``compute`` is the reference and the
fallback, and both give the same results to rounding.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import KERNELS_AVAILABLE, njit


@njit
def ground_from_multipliers(Z, lam, x, y, c, s, h, m):  # pragma: no cover - compiled; the NumPy code is tested beside
    """(o, utilisation, wrench and ZMP, finite) of the ground forces from the multipliers λ.

    Args:
        Z: Rows (longitudinal, lateral, normal, μ N, F, M) on λ, shape (4m + 6, k).
        lam: The KKT multipliers, shape (k,).
        x, y, c, s: Platform position [m] and cos, sin of its heading.
        h: Floor height [m].
        m: Contacts.

    Returns:
        o = Z λ (4m + 6,); |f_t| / (μ N) per contact (m,) (inf where N ≤ 0 with traction, 0 without);
        (F, M about the world origin, ZMP) in the world (9,); whether F_z and the ZMP are finite.
    """
    rows, k = Z.shape
    o = np.empty(rows)
    for i in range(rows):
        acc = 0.0
        for j in range(k):
            acc += Z[i, j] * lam[j]
        o[i] = acc
    util = np.empty(m)
    for i in range(m):
        t = math.hypot(o[i], o[m + i])
        if o[2 * m + i] > 0.0:
            util[i] = t / o[3 * m + i]
        elif t > 0.0:
            util[i] = math.inf
        else:
            util[i] = 0.0
    b = 4 * m
    fx, fy, fz, mx, my, mz = o[b], o[b + 1], o[b + 2], o[b + 3], o[b + 4], o[b + 5]
    mpx, mpy = mx + h * fy, my - h * fx  # about the floor point below the platform origin
    zx, zy = -mpy / fz, mpx / fz
    w = np.empty(9)
    w[6] = x + c * zx - s * zy
    w[7] = y + s * zx + c * zy
    w[8] = h
    w[0] = c * fx - s * fy
    w[1] = s * fx + c * fy
    w[2] = fz
    mxw, myw = c * mx - s * my, s * mx + c * my
    w[3] = mxw + y * fz  # about the world origin: + (x, y, 0) × F
    w[4] = myw - x * fz
    w[5] = mz + x * w[1] - y * w[0]
    return o, util, w, math.isfinite(fz + w[6] + w[7])


__all__ = ["KERNELS_AVAILABLE", "ground_from_multipliers"]
