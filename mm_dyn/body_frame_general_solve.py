"""Compiled kernels of the platform-frame derivatives with casters and steered wheels: the solve, the q' rows.

After the Pinocchio call of :mod:`mm_dyn.body_frame_general_derivatives`, :func:`solve` forms the
partials of the reduced residual r = Ñᵀ(ID_b - τ_b) along (q, μ, τ) and solves them with
K = Ñᵀ M_b Ñ (Cholesky); :func:`frame_kinematics` gives the linearisation's q' rows from the same
Ñ. Both are compiled by :func:`mm_dyn._jit.njit` (numba) and equal the NumPy code they replace to
rounding (tested); a K that is not positive definite comes back as a flag, and the caller raises
the named error as the NumPy code does.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .body_frame_general_kernels import _copy, _views, _zero


@njit
def solve(W, sizes, mu, mudot, dq, dnu, M_upper, tau_id, D, tau, X, K):
    """X ← -K⁻¹ [∂r/∂q, ∂r/∂μ, ∂r/∂τ] and K of :mod:`mm_dyn.body_frame_general_derivatives`; returns info.

    ``W`` is the jet kernel's work array (Ñ, ∂Ñ/∂β, H and ν at q,
    :func:`~mm_dyn.body_frame_general_kernels.work_views`); ``sizes`` = (n, nv, p, k, nu, the
    indices of β in q, those of the inputs). ``M_upper`` is Pinocchio's M_b (its upper triangle is
    read). X has shape (nv, n + nv + nu), K (nv, nv); ``info`` is non-zero where K is not positive
    definite (the caller raises). Ñ is sparse (unit rows of the independent coordinates) and
    ∂Ñ/∂β, H have few non-zero rows: the products skip the zeros, and run row by row (contiguous,
    vectorisable).
    """
    n0, nv0, p, k0, nu_ = sizes[0], sizes[1], sizes[2], sizes[3], sizes[4]
    idx = sizes[5 : 5 + p]
    E_rows = sizes[5 + p : 5 + p + nu_]
    N, dN, H, nu, _, _, _ = _views(W, n0, nv0, p, k0)
    n, nv = N.shape
    w = n + nv + nu_
    M = np.empty((n, n))
    for i in range(n):
        for j in range(i, n):
            M[i, j] = M_upper[i, j]
            M[j, i] = M_upper[i, j]
    # Ñ's non-zeros, row by row
    nz_row = np.empty(n * nv, dtype=np.int64)
    nz_col = np.empty(n * nv, dtype=np.int64)
    nz_val = np.empty(n * nv)
    nnz = 0
    for i in range(n):
        for j in range(nv):
            x = N[i, j]
            if x != 0.0:
                nz_row[nnz] = i
                nz_col[nnz] = j
                nz_val[nnz] = x
                nnz += 1
    f = np.empty(n)  # ID_b - τ_b
    for i in range(n):
        f[i] = tau_id[i] + D[i] * nu[i]
    for t in range(nu_):
        f[E_rows[t]] -= tau[t]
    # the rows where ∂Ñ/∂β or H is non-zero (dependent rows moved by β)
    live = np.zeros(n, dtype=np.int64)
    nlive = 0
    for i in range(n):
        hit = False
        for k in range(p):
            if H[i, k] != 0.0:
                hit = True
            for j in range(nv):
                if dN[k, i, j] != 0.0:
                    hit = True
        if hit:
            live[nlive] = i
            nlive += 1
    # Pb = [T_k μ], Qh = [T_k μ'] + H + Pb Pb[idx] (= ∂a/∂β), B = Σ_k T_k β'_k + Pb Ñ[idx] (= ∂(Ñ'μ)/∂μ)
    Pb = np.zeros((n, p))
    Qh = np.zeros((n, p))
    B = np.zeros((n, nv))
    for t in range(nlive):
        i = live[t]
        for k in range(p):
            bd = nu[idx[k]]
            s = 0.0
            u = 0.0
            for j in range(nv):
                x = dN[k, i, j]
                s += x * mu[j]
                u += x * mudot[j]
                B[i, j] += bd * x
            Pb[i, k] = s
            Qh[i, k] = u + H[i, k]
    for t in range(nlive):
        i = live[t]
        for k in range(p):
            x = Pb[i, k]
            for j in range(p):
                Qh[i, j] += x * Pb[idx[k], j]
            for j in range(nv):
                B[i, j] += x * N[idx[k], j]
    # MN = M Ñ, K = Ñᵀ M Ñ; (M Ñ)ᵀ Y = Ñᵀ M Y (M symmetric)
    MN = np.zeros((n, nv))
    GN = np.zeros((n, nv))  # (∂ID_b/∂ν + D) Ñ
    for e in range(nnz):
        k, j, x = nz_row[e], nz_col[e], nz_val[e]
        for i in range(n):
            MN[i, j] += M[i, k] * x
            GN[i, j] += dnu[i, k] * x
        GN[k, j] += D[k] * x
    _zero(K)
    _zero(X)
    for e in range(nnz):
        k, j, x = nz_row[e], nz_col[e], nz_val[e]
        for c in range(nv):
            K[j, c] += x * MN[k, c]
            X[j, n + c] += x * GN[k, c]
        for c in range(n):
            X[j, c] += x * dq[k, c]
    for i in range(nv):
        for j in range(i + 1, nv):
            s = 0.5 * (K[i, j] + K[j, i])
            K[i, j] = s
            K[j, i] = s
    GP = np.zeros((n, p))  # (∂ID_b/∂ν + D) Pb
    for t in range(nlive):
        k = live[t]
        for c in range(p):
            x = Pb[k, c]
            if x != 0.0:
                for i in range(n):
                    GP[i, c] += dnu[i, k] * x
                GP[k, c] += D[k] * x
    for t in range(nlive):
        k = live[t]
        for a in range(nv):
            m = MN[k, a]
            for c in range(nv):
                X[a, n + c] += m * B[k, c]
            for c in range(p):
                X[a, idx[c]] += m * Qh[k, c]
        for c in range(p):  # T_cᵀ f
            fc = f[k]
            for j in range(nv):
                X[j, idx[c]] += dN[c, k, j] * fc
    for e in range(nnz):
        k, j, x = nz_row[e], nz_col[e], nz_val[e]
        for c in range(p):
            X[j, idx[c]] += x * GP[k, c]
    for t in range(nu_):
        for j in range(nv):
            X[j, n + nv + t] = -N[E_rows[t], j]
    # Cholesky K = L Lᵀ, then X ← -K⁻¹ X row by row
    L = np.zeros((nv, nv))
    for j in range(nv):
        s = K[j, j]
        for m in range(j):
            s -= L[j, m] * L[j, m]
        if not (s > 0.0):
            return 1
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, nv):
            t = K[i, j]
            for m in range(j):
                t -= L[i, m] * L[j, m]
            L[i, j] = t / L[j, j]
    for i in range(nv):  # L y = -X
        for m in range(i):
            x = L[i, m]
            for c in range(w):
                X[i, c] += x * X[m, c]
        d = -1.0 / L[i, i]
        for c in range(w):
            X[i, c] *= d
    for i in range(nv - 1, -1, -1):  # Lᵀ x = y
        for m in range(i + 1, nv):
            x = L[m, i]
            for c in range(w):
                X[i, c] -= x * X[m, c]
        d = 1.0 / L[i, i]
        for c in range(w):
            X[i, c] *= d
    return 0


@njit
def frame_kinematics(q, v, N, dN, idx, base_in_v, qdot, P, F):
    """q' = T ν, P = ∂(F v)/∂q and F = T Ñ Pᵀ at (q, v) from Ñ, ∂Ñ/∂β at q, into ``qdot``, ``P``, ``F``.

    As :meth:`~mm_dyn.body_frame_general_derivatives.FrameGeneralPath.kinematics` (the NumPy code).
    """
    n, nv = N.shape
    c, s = math.cos(q[2]), math.sin(q[2])
    mu = v.copy()
    if base_in_v:
        mu[0] = c * v[0] + s * v[1]
        mu[1] = -s * v[0] + c * v[1]
    nu = np.zeros(n)
    for i in range(n):
        for j in range(nv):
            nu[i] += N[i, j] * mu[j]
    _copy(qdot, nu)
    qdot[0] = c * nu[0] - s * nu[1]
    qdot[1] = s * nu[0] + c * nu[1]
    _zero(P)
    col = np.empty(n)
    for k in range(len(idx)):
        for i in range(n):
            t = 0.0
            for j in range(nv):
                t += dN[k, i, j] * mu[j]
            col[i] = t
        x0, x1 = col[0], col[1]
        col[0] = c * x0 - s * x1
        col[1] = s * x0 + c * x1
        for i in range(n):
            P[i, idx[k]] = col[i]
    # the heading column: T' ν, and T Ñ ∂μ/∂phi with ∂μ/∂phi = (μ_1, -μ_0, 0, ...) where v holds the base rates
    for i in range(n):
        col[i] = N[i, 0] * mu[1] - N[i, 1] * mu[0] if base_in_v else 0.0
    x0, x1 = col[0], col[1]
    col[0] = c * x0 - s * x1 - s * nu[0] - c * nu[1]
    col[1] = s * x0 + c * x1 + c * nu[0] - s * nu[1]
    for i in range(n):
        P[i, 2] += col[i]
    _copy(F, N)
    for j in range(nv):
        F[0, j] = c * N[0, j] - s * N[1, j]
        F[1, j] = s * N[0, j] + c * N[1, j]
    if base_in_v:
        for i in range(n):
            f0, f1 = F[i, 0], F[i, 1]
            F[i, 0] = c * f0 - s * f1
            F[i, 1] = s * f0 + c * f1


__all__ = ["frame_kinematics", "solve"]
