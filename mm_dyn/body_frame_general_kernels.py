"""Compiled kernels of the platform-frame derivatives with casters and steered wheels: the basis' jet.

The glue of :mod:`mm_dyn.body_frame_general_derivatives` before its Pinocchio call, as
scalar-loop functions compiled by :func:`mm_dyn._jit.njit` (numba): Ñ(β), ∂Ñ/∂β, the contracted
second partials H, ν = Ñ μ, ν' = Ñ μ' + Ñ'μ and the body model's configuration, in one kernel
per basis kind (casters: :meth:`~mm_dyn.caster_basis.CasterBasis.stacked_jet`; steered wheels:
:meth:`~mm_dyn.steering.SteeredBasis.stacked_jet`). The partials of the residual and their solve
are in :mod:`mm_dyn.body_frame_general_solve`. Each equals the NumPy code it replaces to rounding
(tested); a singular A_d comes back as its condition number, and the caller raises the basis'
named error as the NumPy code does.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .body_frame_kernels import axle_line_jet


@njit
def _zero(a):
    """a[...] = 0 for a C-contiguous array (an explicit loop: cheaper to compile than a slice assignment)."""
    f = a.reshape(a.size)
    for i in range(f.size):
        f[i] = 0.0


@njit
def _copy(dst, src):
    """dst[...] = src for C-contiguous arrays of one shape (an explicit loop, as :func:`_zero`)."""
    d = dst.reshape(dst.size)
    s = src.reshape(src.size)
    for i in range(d.size):
        d[i] = s[i]


@njit
def _velocities(N, dN, idx, mu, mudot, nu, a, Pb):
    """ν = Ñ μ and a = Ñ μ' + Ñ'μ, Ñ' = Σ_k ∂Ñ/∂β_k ν[β_k], into ``nu`` and ``a``; Pb[k] = ∂Ñ/∂β_k μ, shape (p, n)."""
    n, nv = N.shape
    p = dN.shape[0]
    for i in range(n):
        s = 0.0
        t = 0.0
        for j in range(nv):
            s += N[i, j] * mu[j]
            t += N[i, j] * mudot[j]
        nu[i] = s
        a[i] = t
    for k in range(p):
        bd = nu[idx[k]]
        for i in range(n):
            s = 0.0
            for j in range(nv):
                s += dN[k, i, j] * mu[j]
            Pb[k, i] = s
            a[i] += bd * s


@njit
def _caster_jet(q, mu, mudot, consts, bufs):
    """Ñ, ∂Ñ/∂β, H, ν, ν' and q_b of a caster basis into ``bufs``; returns 0 (as :func:`_steered_jet`, never singular).

    Each caster's rows are G(β) ν_b, affine in (cos σβ, sin σβ); H[:, j] = Σ_k ∂²Ñ/∂β_j∂β_k μ β'_k is
    here β'_j ∂²Ñ/∂β_j² μ (each caster's rows depend on its own β).
    """
    N0, H0, Hc, Hs, sign, swivels, wheels = consts
    N, dN, H, nu, acc, _, qb = bufs
    _body_configuration(q, qb)
    nv = N0.shape[1]
    p = len(swivels)
    _copy(N, N0)
    _zero(dN)
    _zero(H)
    d2 = np.empty((p, 2, nv))
    for c in range(p):
        sg = sign[c]
        co = math.cos(sg * q[swivels[c]])
        si = math.sin(sg * q[swivels[c]])
        for r in range(2):
            row = swivels[c] if r == 0 else wheels[c]
            for j in range(nv):
                hc = Hc[c, r, j]
                hs = Hs[c, r, j]
                N[row, j] = H0[c, r, j] + co * hc + si * hs
                dN[c, row, j] = sg * (co * hs - si * hc)
                d2[c, r, j] = -(co * hc + si * hs)
    _velocities(N, dN, swivels, mu, mudot, nu, acc, np.empty((p, len(nu))))
    for c in range(p):
        bd = nu[swivels[c]]
        for r in range(2):
            row = swivels[c] if r == 0 else wheels[c]
            s = 0.0
            for j in range(nv):
                s += d2[c, r, j] * mu[j]
            H[row, c] = bd * s
    return 0.0


@njit
def _body_configuration(q, qb):
    """q_b = (x, y, cos phi, sin phi, q[3:]), as :meth:`~mm_dyn.body_frame.BodyFrameDynamics.body_configuration`."""
    qb[0] = q[0]
    qb[1] = q[1]
    qb[2] = math.cos(q[2])
    qb[3] = math.sin(q[2])
    for i in range(3, len(q)):
        qb[i + 1] = q[i]


@njit
def _line(lines, c, m, q):
    """(l, l') of line m of concurrency c at q (:func:`mm_dyn.steering._jet_scalars`), 6 floats."""
    ln = lines[c, m]
    return axle_line_jet(ln[1], ln[2], ln[3], ln[4], ln[5], int(ln[0]), q)


@njit
def _cross_dot(u0, u1, u2, y0, y1, y2, z0, z1, z2):
    """u · (y × z)."""
    return u0 * (y1 * z2 - y2 * z1) + u1 * (y2 * z0 - y0 * z2) + u2 * (y0 * z1 - y1 * z0)


@njit
def _steered_jet(q, mu, mudot, consts, bufs):
    """Ñ, ∂Ñ/∂β, H, ν, ν', A_body and q_b of a steered basis into ``bufs``; returns the 1-norm condition of A_d.

    As :meth:`~mm_dyn.steering.SteeredBasis.stacked_jet`, with the second partials contracted:
    H_j = Σ_k ∂²Ñ/∂β_j∂β_k μ β'_k = -A_d⁻¹ (Σ_k β'_k D_jk ν + D_j Ñ'μ + (Σ_k β'_k D_k) ∂Ñ/∂β_j μ) on the
    dependent rows (D_j = ∂A/∂β_j, D_jk = ∂²A/∂β_j∂β_k). A contact row depends on its own joint's
    angle alone; a concurrency row has at most 3, 9 and 27 entries in A, D and D_jk. The condition
    is inf where A_d is singular (the buffers are then not written in full).
    """
    R0, Rc_m, Rs_m, moving, moving_coord, moving_pos, dep, indep, idx, conc_rows, lines, tables, live = consts
    N, dN, H, nu, acc, A, qb = bufs
    _body_configuration(q, qb)
    p = len(idx)
    k, n = R0.shape
    nv = len(indep)
    nm = len(moving)
    nc = len(conc_rows)
    _copy(A, R0)
    Dm = np.empty((nm, n))  # ∂A/∂β of contact row t along its own angle, and the second derivative
    D2m = np.empty((nm, n))
    for t in range(nm):
        r = moving[t]
        b = q[moving_coord[t]]
        cb, sb = math.cos(b), math.sin(b)
        for j in range(n):
            rc, rs = Rc_m[t, j], Rs_m[t, j]
            A[r, j] += cb * rc + sb * rs
            Dm[t, j] = cb * rs - sb * rc
            D2m[t, j] = -(cb * rc + sb * rs)
    Dv = np.empty(8)
    g1 = np.empty((max(nc, 1), 3))
    g2 = np.empty((max(nc, 1), 3, 3))
    g3 = np.empty((max(nc, 1), 3, 3, 3))
    for c in range(nc):
        r = conc_rows[c]
        i0, i1, i2, di0, di1, di2 = _line(lines, c, 0, q)
        j0, j1, j2, dj0, dj1, dj2 = _line(lines, c, 1, q)
        k0, k1, k2, dk0, dk1, dk2 = _line(lines, c, 2, q)
        for a in range(2):
            u0, u1, u2 = (i0, i1, i2) if a == 0 else (di0, di1, di2)
            for bb in range(2):
                y0, y1, y2 = (j0, j1, j2) if bb == 0 else (dj0, dj1, dj2)
                for cc in range(2):
                    z0, z1, z2 = (k0, k1, k2) if cc == 0 else (dk0, dk1, dk2)
                    Dv[a * 4 + bb * 2 + cc] = _cross_dot(u0, u1, u2, y0, y1, y2, z0, z1, z2)
        # tables[c]: factors, then indices into Dv, of the derivatives of orders 1 (3), 2 (9), 3 (27)
        for e in range(3):
            g1[c, e] = tables[c, 0, e] * Dv[int(tables[c, 1, e])]
        for e in range(9):
            g2[c, e // 3, e % 3] = tables[c, 0, 3 + e] * Dv[int(tables[c, 1, 3 + e])]
        for e in range(27):
            g3[c, e // 9, (e // 3) % 3, e % 3] = tables[c, 0, 12 + e] * Dv[int(tables[c, 1, 12 + e])]
        for x in range(live[c, 0, 0]):
            A[r, live[c, 1 + x, 2]] = g1[c, live[c, 1 + x, 0]]
    kd = len(dep)
    Ad = np.empty((kd, kd))
    for i in range(kd):
        for j in range(kd):
            Ad[i, j] = A[i, dep[j]]
    norm = 0.0
    for j in range(kd):
        s = 0.0
        for i in range(kd):
            s += abs(Ad[i, j])
        norm = max(norm, s)
    inv, ok = _inverse(Ad)
    if not ok:
        return math.inf
    ninv = 0.0
    for j in range(kd):
        s = 0.0
        for i in range(kd):
            s += abs(inv[i, j])
        ninv = max(ninv, s)
    cond = norm * ninv
    if not (cond <= 1e12):
        return cond
    _zero(N)
    for j in range(nv):
        N[indep[j], j] = 1.0
    for i in range(kd):  # Ñ_d = -A_d⁻¹ A_i
        for j in range(nv):
            s = 0.0
            for m in range(kd):
                s += inv[i, m] * A[m, indep[j]]
            N[dep[i], j] = -s
    DN = np.zeros((p, k, nv))  # D_a Ñ
    for t in range(nm):
        a, r = moving_pos[t], moving[t]
        for m in range(n):
            x = Dm[t, m]
            if x != 0.0:
                for j in range(nv):
                    DN[a, r, j] += x * N[m, j]
    for c in range(nc):
        r = conc_rows[c]
        nl = live[c, 0, 0]
        for x in range(nl):
            ax, col = live[c, 1 + x, 0], live[c, 1 + x, 2]
            for y in range(nl):
                by, pb = live[c, 1 + y, 0], live[c, 1 + y, 1]
                gv = g2[c, ax, by]
                for j in range(nv):
                    DN[pb, r, j] += gv * N[col, j]
    _zero(dN)
    for a in range(p):
        for i in range(kd):
            for r in range(k):
                x = inv[i, r]
                if x != 0.0:
                    for j in range(nv):
                        dN[a, dep[i], j] -= x * DN[a, r, j]
    # H: Pb_a = ∂Ñ/∂β_a μ (from _velocities), Ñ'μ = Σ_a β'_a Pb_a
    Pb = np.empty((p, n))
    _velocities(N, dN, idx, mu, mudot, nu, acc, Pb)
    ndm = np.zeros(n)
    for a in range(p):
        bd = nu[idx[a]]
        for i in range(n):
            ndm[i] += bd * Pb[a, i]
    rhs = np.zeros((p, k))
    for t in range(nm):
        at, r = moving_pos[t], moving[t]
        bt = nu[idx[at]]
        s1 = 0.0
        for m in range(n):
            s1 += Dm[t, m] * ndm[m] + bt * D2m[t, m] * nu[m]
        rhs[at, r] += s1
        for a in range(p):
            s2 = 0.0
            for m in range(n):
                s2 += Dm[t, m] * Pb[a, m]
            rhs[a, r] += bt * s2
    for c in range(nc):
        r = conc_rows[c]
        nl = live[c, 0, 0]
        for x in range(nl):
            ax, col = live[c, 1 + x, 0], live[c, 1 + x, 2]
            dd = 0.0  # (Σ_b β'_b D_b)[r, col]
            for y in range(nl):
                by, pb = live[c, 1 + y, 0], live[c, 1 + y, 1]
                gv = g2[c, ax, by]
                dd += nu[idx[pb]] * gv
                rhs[pb, r] += gv * ndm[col]
                for z in range(nl):
                    bz, pd = live[c, 1 + z, 0], live[c, 1 + z, 1]
                    rhs[pb, r] += nu[idx[pd]] * g3[c, ax, by, bz] * nu[col]
            for a in range(p):
                rhs[a, r] += dd * Pb[a, col]
    _zero(H)
    for a in range(p):
        for i in range(kd):
            s = 0.0
            for r in range(k):
                s += inv[i, r] * rhs[a, r]
            H[dep[i], a] = -s
    return cond


@njit
def _inverse(A):
    """(A⁻¹, ok) by Gauss-Jordan elimination with partial pivoting (ok false for a zero pivot)."""
    n = A.shape[0]
    W = A.copy()
    inv = np.eye(n)
    for col in range(n):
        piv = col
        best = abs(W[col, col])
        for i in range(col + 1, n):
            if abs(W[i, col]) > best:
                best = abs(W[i, col])
                piv = i
        if best == 0.0 or not math.isfinite(best):
            return inv, False
        if piv != col:
            for j in range(n):
                W[col, j], W[piv, j] = W[piv, j], W[col, j]
                inv[col, j], inv[piv, j] = inv[piv, j], inv[col, j]
        d = 1.0 / W[col, col]
        for j in range(n):
            W[col, j] *= d
            inv[col, j] *= d
        for i in range(n):
            if i != col:
                f = W[i, col]
                if f != 0.0:
                    for j in range(n):
                        W[i, j] -= f * W[col, j]
                        inv[i, j] -= f * inv[col, j]
    return inv, True


def _steered_tables(cb):
    """The per-concurrency arrays of :func:`_steered_jet` from a :class:`~mm_dyn.steering.SteeredBasis`."""
    nc = len(cb.concurrency)
    lines = np.zeros((max(nc, 1), 3, 6))
    tables = np.zeros((max(nc, 1), 2, 39))
    live = np.zeros((max(nc, 1), 4, 3), dtype=np.int64)
    rows = np.zeros(nc, dtype=np.int64)
    pos = {i: a for a, i in enumerate(cb.configuration_indices)}
    for c, (r, conc) in enumerate(cb.concurrency):
        rows[c] = r
        lines[c] = np.array(conc._line_scalars, dtype=float)
        (f1, i1), (f2, i2), (f3, i3) = conc._flat_tables
        tables[c, 0] = np.concatenate((f1, f2, f3))
        tables[c, 1] = np.concatenate((i1, i2, i3))
        lv = [(a, pos[ln.index], ln.index) for a, ln in enumerate(conc.lines) if ln.index >= 0]
        live[c, 0, 0] = len(lv)
        for x, e in enumerate(lv):
            live[c, 1 + x] = e
    return rows, lines, tables, live


def work_layout(n: int, nv: int, p: int, k: int) -> tuple[int, ...]:
    """Offsets of (Ñ, ∂Ñ/∂β, H, ν, ν', A_body, q_b) in the jet kernels' work array, then its length.

    Shapes (n, nv), (p, n, nv), (n, p), (n,), (n,), (k, n) and (n + 1,): one float64 array, so that a
    kernel call unboxes one argument for them (a tuple of arrays costs about 0.1 µs per entry).
    """
    sizes = (n * nv, p * n * nv, n * p, n, n, k * n, n + 1)
    offsets = [0]
    for size in sizes:
        offsets.append(offsets[-1] + size)
    return tuple(offsets)


def work_views(W: np.ndarray, n: int, nv: int, p: int, k: int) -> tuple[np.ndarray, ...]:
    """(Ñ, ∂Ñ/∂β, H, ν, ν', A_body, q_b) as views of the work array ``W`` (:func:`work_layout`)."""
    o = work_layout(n, nv, p, k)
    shapes = ((n, nv), (p, n, nv), (n, p), (n,), (n,), (k, n), (n + 1,))
    return tuple(W[o[i] : o[i + 1]].reshape(shape) for i, shape in enumerate(shapes))


@njit
def _views(W, n, nv, p, k):
    """:func:`work_views` in a kernel."""
    o0 = n * nv
    o1 = o0 + p * n * nv
    o2 = o1 + n * p
    o3 = o2 + n
    o4 = o3 + n
    o5 = o4 + k * n
    return (
        W[:o0].reshape((n, nv)),
        W[o0:o1].reshape((p, n, nv)),
        W[o1:o2].reshape((n, p)),
        W[o2:o3],
        W[o3:o4],
        W[o4:o5].reshape((k, n)),
        W[o5 : o5 + n + 1],
    )


@njit
def _caster_packed(q, mu, mudot, fc, ic, W):
    """:func:`_caster_jet` with its constants packed: ic = (n, nv, p, swivels, wheels), fc = (Ñ_0, H0, Hc, Hs, σ)."""
    n, nv, p = ic[0], ic[1], ic[2]
    m = p * 2 * nv
    consts = (
        fc[: n * nv].reshape((n, nv)),
        fc[n * nv : n * nv + m].reshape((p, 2, nv)),
        fc[n * nv + m : n * nv + 2 * m].reshape((p, 2, nv)),
        fc[n * nv + 2 * m : n * nv + 3 * m].reshape((p, 2, nv)),
        fc[n * nv + 3 * m : n * nv + 3 * m + p],
        ic[3 : 3 + p],
        ic[3 + p : 3 + 2 * p],
    )
    return _caster_jet(q, mu, mudot, consts, _views(W, n, nv, p, 1))


@njit
def _steered_packed(q, mu, mudot, fc, ic, W):
    """:func:`_steered_jet` with its constants packed (:func:`_pack_steered`)."""
    n, nv, p, k, nm, nc, kd = ic[0], ic[1], ic[2], ic[3], ic[4], ic[5], ic[6]
    o = 7
    moving = ic[o : o + nm]
    coord = ic[o + nm : o + 2 * nm]
    mpos = ic[o + 2 * nm : o + 3 * nm]
    o += 3 * nm
    dep = ic[o : o + kd]
    indep = ic[o + kd : o + kd + nv]
    idx = ic[o + kd + nv : o + kd + nv + p]
    o += kd + nv + p
    rows = ic[o : o + nc]
    o += nc
    ncl = max(nc, 1)
    live = ic[o : o + ncl * 12].reshape((ncl, 4, 3))
    f = k * n
    g = f + nm * n
    h = g + nm * n
    e = h + ncl * 18
    consts = (
        fc[:f].reshape((k, n)),
        fc[f:g].reshape((nm, n)),
        fc[g:h].reshape((nm, n)),
        moving,
        coord,
        mpos,
        dep,
        indep,
        idx,
        rows,
        fc[h:e].reshape((ncl, 3, 6)),
        fc[e : e + ncl * 78].reshape((ncl, 2, 39)),
        live,
    )
    return _steered_jet(q, mu, mudot, consts, _views(W, n, nv, p, k))


def _pack(floats, ints) -> tuple[np.ndarray, np.ndarray]:
    """The constants as one float64 and one int64 array (raveled in order)."""
    fc = np.concatenate([np.ascontiguousarray(x, dtype=float).ravel() for x in floats])
    ic = np.concatenate([np.ascontiguousarray(x, dtype=np.int64).ravel() for x in ints])
    return fc, ic


def jet_kernel(cb):
    """(kernel, float constants, int constants, work array, its views) of a caster or steered basis.

    ``kernel(q, μ, μ', fc, ic, W)`` writes Ñ (n, nv), ∂Ñ/∂β (p, n, nv), H (n, p) with
    H[:, j] = Σ_k ∂²Ñ/∂β_j∂β_k μ β'_k, ν, ν' (n,), A_body (k, n) and q_b (n + 1,) into the work
    array W (the views, :func:`work_views`), and returns the 1-norm condition number of A_d (0 for
    casters; above 1e12 or NaN the caller raises the basis' named error from A_body).
    """
    if hasattr(cb, "_H"):  # CasterBasis
        n, nv = cb.N0.shape
        p = len(cb.casters)
        k = 1
        fc, ic = _pack((cb.N0, *cb._H, cb._sign), ((n, nv, p), cb._swivels, cb._rows[1::2]))
        kernel = _caster_packed
    else:
        n, nv, p = cb.n, cb.nv, len(cb.configuration_indices)
        k = cb.R0.shape[0]
        m = cb._moving
        rows, lines, tables, live = _steered_tables(cb)
        header = (n, nv, p, k, len(m), len(cb.concurrency), len(cb.dep))
        ints = (header, m, cb._moving_coord, cb._moving_pos, cb.dep, cb.indep, cb.configuration_indices, rows, live)
        fc, ic = _pack((cb.R0, cb.Rc[m], cb.Rs[m], lines, tables), ints)
        kernel = _steered_packed
    W = np.zeros(work_layout(n, nv, p, k)[-1])
    return kernel, fc, ic, W, work_views(W, n, nv, p, k)


__all__ = ["jet_kernel", "work_layout", "work_views"]
