"""Compiled kernels of the body-frame fast path: everything between Pinocchio's calls, in one call each.

The forward dynamics of a base with casters (:class:`~mm_dyn.body_frame.BodyFrameDynamics`)
or steered wheels (:class:`~mm_dyn.body_frame_steered.SteeredBodyFrame`) is CRBA, the bias
forces and ``pin.forwardDynamics`` on the body model, around a few dozen operations on
arrays of a dozen entries: q_b, ν = Ñ(β) μ, the rows A(β) and their drift γ, and
τ_b = E τ - D ν. Each kernel here does all of them in one call (scalar loops, compiled by
numba where available, :mod:`mm_dyn._jit`), writing into one preallocated work array whose
views (:class:`KernelBuffers`) the caller hands to Pinocchio. The NumPy code of the two
classes stays the reference and the fallback; both give the same results to rounding.

A kernel's constant data are two flat arrays: ``data`` (float64: the row matrices, the axle
lines) and ``idx`` (int64: sizes, then index arrays), laid out by :func:`steered_layout` and
:func:`caster_layout`; fewer arguments keep numba's per-call dispatch short.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import KERNELS_AVAILABLE, njit

#: 1-norm condition of A_d above which the compiled steered path hands the call to the NumPy
#: path, whose basis check decides (it raises above 1e12): a margin of ten for rounding.
COND_HANDOVER = 1e11


class KernelBuffers:
    """The work array of a kernel and its views: q_b, ν, A (Fortran-ordered), γ, τ_b, then scratch.

    The views are rebuilt on unpickling and copying (which would otherwise give each view its
    own array, apart from the work array the kernel writes).

    Args:
        n: Coordinates of the body model's velocity.
        k: Rows of A.
        scratch: Further float64 entries for the kernel's own use.
    """

    def __init__(self, n: int, k: int, scratch: int) -> None:
        self._sizes = (n, k)
        self._views(np.zeros((n + 1) + n + k * n + k + n + scratch))

    def _views(self, work: np.ndarray) -> None:
        (n, k), o = self._sizes, 0
        self.work = work
        self.qb = work[o : o + n + 1]
        o += n + 1
        self.nu = work[o : o + n]
        o += n
        self.A = work[o : o + k * n].reshape(n, k).T  # A[r, j] = work[o + r + k j]: column-major, as Pinocchio takes it
        o += k * n
        self.gamma = work[o : o + k]
        o += k
        self.tau_b = work[o : o + n]

    def __getstate__(self):
        return self._sizes, self.work

    def __setstate__(self, state) -> None:
        self._sizes = state[0]
        self._views(state[1].copy())


def steered_layout(basis, independent, input_rows) -> tuple[np.ndarray, np.ndarray, KernelBuffers]:
    """(data, idx, buffers) of :func:`steered_forward` for a :class:`~mm_dyn.steering.SteeredBasis`.

    The contact rows are kept by their nonzeros (the union of R0's, Rc's and Rs's): a row
    touches the base rates and its wheel's few coordinates, a fraction of n; A's other
    entries stay zero in the work array.

    Args:
        basis: The steered base's basis (rows R0, Rc, Rs, ``row_coord``, concurrency, partition).
        independent: Indices of v's coordinates in ν, shape (nv,).
        input_rows: Rows of τ_b that the inputs τ act on (E), shape (nu,).
    """
    R0, Rc, Rs = basis.R0, basis.Rc, basis.Rs
    k, n = R0.shape
    dep = np.asarray(basis.dep, dtype=np.int64)
    independent = np.asarray(independent, dtype=np.int64)
    rows, cols = np.nonzero((R0 != 0) | (Rc != 0) | (Rs != 0))  # row by row
    row_ptr = np.searchsorted(rows, np.arange(k + 1))
    slot = np.empty(n, dtype=np.int64)  # column j of A: A_d's column m >= 0, or -1 - (its index in v)
    slot[dep] = np.arange(k)
    slot[independent] = -1 - np.arange(len(independent))
    lines = []
    conc = []
    for row, c in basis.concurrency:
        conc.append(row)
        for ln in c.lines:
            conc.append(ln.index)
            lines.extend((*ln.axle.tolist(), *ln.point.tolist(), float(ln.sign)))
    data = np.concatenate((R0[rows, cols], Rc[rows, cols], Rs[rows, cols], np.array(lines, dtype=float)))
    row_coord = np.where(basis.row_coord >= 0, basis.row_coord, -1)
    sizes = [n, k, len(basis.concurrency), len(input_rows), len(cols)]
    parts = (sizes, row_coord, dep, slot, np.asarray(input_rows), conc, row_ptr, cols)
    idx = np.concatenate([np.asarray(x, dtype=np.int64) for x in parts])
    # scratch: A_d's LU (k²), the right-hand side (k), cos and sin per row (2k), four jet terms per concurrency row
    return data.astype(float), idx, KernelBuffers(n, k, k * k + 3 * k + 4 * len(basis.concurrency))


def caster_layout(N0, W, caster_rows, swivel2, a_rows, input_rows, k_all):
    """(data, idx, buffers) of :func:`caster_forward` (the casters of :class:`~mm_dyn.body_frame.BodyFrameDynamics`).

    Args:
        N0: Ñ at β = 0, shape (n, nv).
        W: vec G_c = W t(β) of :class:`~mm_dyn.body_frame.BodyFrameDynamics`, shape (k2, 3, 1 + 2 k2).
        caster_rows: The casters' (swivel, wheel) coordinates in ν, shape (k2,).
        swivel2: The swivel angle's index in q of each caster row, shape (k2,).
        a_rows: The caster rows' indices in A, shape (k2,).
        input_rows: Rows of τ_b that the inputs τ act on (E), shape (nu,).
        k_all: Rows of A.
    """
    n, nv = N0.shape
    k2 = len(caster_rows)
    r = np.arange(k2)
    W0, Wc, Ws = W[:, :, 0], W[r, :, 1 + r], W[r, :, 1 + k2 + r]
    data = np.concatenate((np.ravel(N0), W0.ravel(), Wc.ravel(), Ws.ravel())).astype(float)
    idx = np.concatenate(
        ([n, nv, k2, k_all, len(input_rows)], caster_rows, swivel2, a_rows, np.asarray(input_rows))
    ).astype(np.int64)
    return data, idx, KernelBuffers(n, k_all, 2 * k2)


@njit
def _configuration_and_forces(q, tau, neg_damping, erows, n, work, o_qb, o_nu, o_tau):
    """q_b = (x, y, cos φ, sin φ, q[3:]) and τ_b = E τ - D ν into ``work`` (ν already there)."""
    work[o_qb] = q[0]
    work[o_qb + 1] = q[1]
    work[o_qb + 2] = math.cos(q[2])
    work[o_qb + 3] = math.sin(q[2])
    for j in range(3, n):
        work[o_qb + 1 + j] = q[j]
    for j in range(n):
        d = neg_damping[j]
        work[o_tau + j] = d * work[o_nu + j] if d != 0.0 else 0.0
    for m in range(erows.shape[0]):
        work[o_tau + erows[m]] += tau[m]


@njit
def _line_jet(geom, g, beta_index, q):
    """(l, l') of an axle line (a_x, a_y, p_x, p_y, σ) = geom[g:g + 5] at q, as six floats."""
    return axle_line_jet(geom[g], geom[g + 1], geom[g + 2], geom[g + 3], geom[g + 4], beta_index, q)


@njit
def axle_line_jet(ax, ay, px, py, sg, beta_index, q):
    """(l, l') of the axle line of direction (a_x, a_y) through (p_x, p_y) [m], steered by σ q[beta_index].

    As :func:`mm_dyn.steering._jet_scalars`: l = (m, m · p) with m = ẑ × the axle direction at
    the angle, l' its derivative in the angle (zero for a fixed axle, ``beta_index`` < 0); six floats.
    """
    if beta_index < 0:
        return -ay, ax, -ay * px + ax * py, 0.0, 0.0, 0.0
    b = sg * q[beta_index]
    c, s = math.cos(b), math.sin(b)
    mx, my = -(s * ax + c * ay), c * ax - s * ay
    dx, dy = -sg * my, sg * mx
    return mx, my, mx * px + my * py, dx, dy, dx * px + dy * py


@njit
def _det(a0, a1, a2, b0, b1, b2, c0, c1, c2):
    """det[a; b; c] = (a × b) · c."""
    return (a1 * b2 - a2 * b1) * c0 + (a2 * b0 - a0 * b2) * c1 + (a0 * b1 - a1 * b0) * c2


@njit
def _put(work, o_A, o_lu, o_rhs, k, slot, v, r, j, a):
    """A[r, j] = a, and into A_d's row-major copy (A_d's column) or the right-hand side -A_i v (v's column)."""
    work[o_A + r + k * j] = a
    m = slot[j]
    if m >= 0:
        work[o_lu + r * k + m] = a
    else:
        work[o_rhs + r] -= a * v[-1 - m]


@njit
def _inverse_norm(work, o_lu, o_y, k, exact):
    """‖(L U)⁻¹‖₁ from the LU factors (row-major at ``o_lu``; ``k`` entries of scratch at ``o_y``).

    With ``exact`` from the k columns (O(k³)); otherwise an upper bound in O(k²):
    ‖(L U)⁻¹‖₁ <= ‖U⁻¹‖₁ ‖L⁻¹‖₁, and ‖T⁻¹‖₁ = ‖T⁻ᵀ‖_∞ <= ‖M(Tᵀ)⁻¹ e‖_∞ for a triangular T with
    comparison matrix M (|t_ii| on the diagonal, -|t_ij| off it; M⁻¹ >= 0), one substitution each.
    """
    y = work[o_y : o_y + k]
    if not exact:
        u = 0.0
        for i in range(k):  # M(Uᵀ) y = e: y_i = (1 + Σ_{j<i} |u_ji| y_j) / |u_ii|
            acc = 1.0
            for j in range(i):
                acc += abs(work[o_lu + j * k + i]) * y[j]
            y[i] = acc / abs(work[o_lu + i * k + i])
            u = max(u, y[i])
        low = 0.0
        for i in range(k - 1, -1, -1):  # M(Lᵀ) y = e, L unit lower: y_i = 1 + Σ_{j>i} |l_ji| y_j
            acc = 1.0
            for j in range(i + 1, k):
                acc += abs(work[o_lu + j * k + i]) * y[j]
            y[i] = acc
            low = max(low, acc)
        return u * low
    out = 0.0
    for e in range(k):
        for r in range(k):
            y[r] = 0.0
        y[e] = 1.0
        for r in range(e + 1, k):
            acc = 0.0
            for j in range(e, r):
                acc -= work[o_lu + r * k + j] * y[j]
            y[r] = acc
        col = 0.0
        for r in range(k - 1, -1, -1):
            acc = y[r]
            for j in range(r + 1, k):
                acc -= work[o_lu + r * k + j] * y[j]
            y[r] = acc / work[o_lu + r * k + r]
            col += abs(y[r])
        out = max(out, col)
    return out


@njit
def steered_forward(q, v, tau, neg_damping, data, idx, work):
    """q_b, ν = Ñ(β) v, A_b(β), γ = Ȧ_b ν and τ_b into ``work`` (:class:`KernelBuffers`) in one call.

    As :meth:`~mm_dyn.body_frame_steered.SteeredBodyFrame.velocity` and ``_body_forces``:
    A_b's contact rows R0 + cos β Rc + sin β Rs (their nonzeros), the concurrency rows ∂g/∂β,
    ν[dependent] by an LU solve of A_d (partial pivoting), the drift (row r:
    β'_r (-sin β Rc + cos β Rs) ν; concurrency rows: β'ᵀ ∇²g β').

    Returns:
        The 1-norm condition ‖A_d‖₁ ‖A_d⁻¹‖₁, or an upper bound of it where that is below
        :data:`COND_HANDOVER` (inf for a zero pivot, NaN for NaN input): above
        :data:`COND_HANDOVER` the outputs are not to be used.
    """
    n, k, nc, ne, nnz = idx[0], idx[1], idx[2], idx[3], idx[4]
    o = 5
    row_coord = idx[o : o + k]
    o += k
    dep = idx[o : o + k]
    o += k
    slot = idx[o : o + n]
    o += n
    erows = idx[o : o + ne]
    o += ne
    conc = idx[o : o + 4 * nc]
    o += 4 * nc
    row_ptr = idx[o : o + k + 1]
    o += k + 1
    cols = idx[o : o + nnz]
    geom = data[3 * nnz :]
    o_qb = 0
    o_nu = n + 1
    o_A = o_nu + n
    o_g = o_A + k * n
    o_tau = o_g + k
    o_lu = o_tau + n
    o_rhs = o_lu + k * k
    o_cs = o_rhs + k
    o_jet = o_cs + 2 * k
    for i in range(k * k):
        work[o_lu + i] = 0.0
    for r in range(k):
        work[o_rhs + r] = 0.0
    # A_b's contact rows, into A, A_d and -A_i v
    for r in range(k):
        rc = row_coord[r]
        c, s = 0.0, 0.0
        if rc >= 0:
            c = math.cos(q[rc])
            s = math.sin(q[rc])
        work[o_cs + 2 * r] = c
        work[o_cs + 2 * r + 1] = s
        for a in range(row_ptr[r], row_ptr[r + 1]):
            _put(work, o_A, o_lu, o_rhs, k, slot, v, r, cols[a], data[a] + c * data[nnz + a] + s * data[2 * nnz + a])
    # the concurrency rows: ∂g/∂β_m = D with a one at line m (D_abc = det[l_i^(a); l_j^(b); l_k^(c)])
    for m in range(nc):
        row, ii, ij, ik = conc[4 * m], conc[4 * m + 1], conc[4 * m + 2], conc[4 * m + 3]
        a0, a1, a2, da0, da1, da2 = _line_jet(geom, 15 * m, ii, q)
        b0, b1, b2, db0, db1, db2 = _line_jet(geom, 15 * m + 5, ij, q)
        c0, c1, c2, dc0, dc1, dc2 = _line_jet(geom, 15 * m + 10, ik, q)
        if ii >= 0:
            _put(work, o_A, o_lu, o_rhs, k, slot, v, row, ii, _det(da0, da1, da2, b0, b1, b2, c0, c1, c2))
        if ij >= 0:
            _put(work, o_A, o_lu, o_rhs, k, slot, v, row, ij, _det(a0, a1, a2, db0, db1, db2, c0, c1, c2))
        if ik >= 0:
            _put(work, o_A, o_lu, o_rhs, k, slot, v, row, ik, _det(a0, a1, a2, b0, b1, b2, dc0, dc1, dc2))
        work[o_jet + 4 * m] = _det(a0, a1, a2, b0, b1, b2, c0, c1, c2)
        work[o_jet + 4 * m + 1] = _det(da0, da1, da2, db0, db1, db2, c0, c1, c2)
        work[o_jet + 4 * m + 2] = _det(da0, da1, da2, b0, b1, b2, dc0, dc1, dc2)
        work[o_jet + 4 * m + 3] = _det(a0, a1, a2, db0, db1, db2, dc0, dc1, dc2)
    a_norm = 0.0
    for m in range(k):
        col = 0.0
        for r in range(k):
            col += abs(work[o_lu + r * k + m])
        a_norm = max(a_norm, col)
    # LU with partial pivoting, rows (and the right-hand side) swapped in place: P A_d = L U
    for c in range(k):
        p = c
        big = abs(work[o_lu + c * k + c])
        for r in range(c + 1, k):
            a = abs(work[o_lu + r * k + c])
            if a > big:
                big, p = a, r
        if not big > 0.0:
            return math.inf if big == 0.0 else math.nan
        if p != c:
            for j in range(k):
                t = work[o_lu + c * k + j]
                work[o_lu + c * k + j] = work[o_lu + p * k + j]
                work[o_lu + p * k + j] = t
            t = work[o_rhs + c]
            work[o_rhs + c] = work[o_rhs + p]
            work[o_rhs + p] = t
        piv = work[o_lu + c * k + c]
        for r in range(c + 1, k):
            f = work[o_lu + r * k + c] / piv
            work[o_lu + r * k + c] = f
            if f != 0.0:
                for j in range(c + 1, k):
                    work[o_lu + r * k + j] -= f * work[o_lu + c * k + j]
    # ν[independent] = v, ν[dependent] = U⁻¹ L⁻¹ (P rhs)
    for r in range(k):
        acc = work[o_rhs + r]
        for j in range(r):
            acc -= work[o_lu + r * k + j] * work[o_rhs + j]
        work[o_rhs + r] = acc
    for r in range(k - 1, -1, -1):
        acc = work[o_rhs + r]
        for j in range(r + 1, k):
            acc -= work[o_lu + r * k + j] * work[o_rhs + j]
        work[o_rhs + r] = acc / work[o_lu + r * k + r]
    for m in range(k):
        work[o_nu + dep[m]] = work[o_rhs + m]
    for j in range(n):
        m = slot[j]
        if m < 0:
            work[o_nu + j] = v[-1 - m]
    # ‖A_d⁻¹‖₁ = ‖U⁻¹ L⁻¹‖₁ (A_d⁻¹ = U⁻¹ L⁻¹ P: the same columns, permuted); the bound first
    cond = a_norm * _inverse_norm(work, o_lu, o_rhs, k, False)
    if not cond <= COND_HANDOVER:
        cond = a_norm * _inverse_norm(work, o_lu, o_rhs, k, True)
        if not cond <= COND_HANDOVER:
            return cond
    # the drift γ = Ȧ_b ν
    for r in range(k):
        rc = row_coord[r]
        acc = 0.0
        if rc >= 0:
            c = work[o_cs + 2 * r]
            s = work[o_cs + 2 * r + 1]
            for a in range(row_ptr[r], row_ptr[r + 1]):
                acc += (c * data[2 * nnz + a] - s * data[nnz + a]) * work[o_nu + cols[a]]
            acc *= work[o_nu + rc]
        work[o_g + r] = acc
    for m in range(nc):
        row, ii, ij, ik = conc[4 * m], conc[4 * m + 1], conc[4 * m + 2], conc[4 * m + 3]
        ri = work[o_nu + ii] if ii >= 0 else 0.0
        rj = work[o_nu + ij] if ij >= 0 else 0.0
        rk = work[o_nu + ik] if ik >= 0 else 0.0
        d000, d110 = work[o_jet + 4 * m], work[o_jet + 4 * m + 1]
        d101, d011 = work[o_jet + 4 * m + 2], work[o_jet + 4 * m + 3]
        mixed = ri * rj * d110 + ri * rk * d101 + rj * rk * d011
        work[o_g + row] = -d000 * (ri * ri + rj * rj + rk * rk) + 2.0 * mixed
    _configuration_and_forces(q, tau, neg_damping, erows, n, work, o_qb, o_nu, o_tau)
    return cond


@njit
def caster_forward(q, mu, tau, neg_damping, data, idx, work):
    """q_b, ν = Ñ(β) μ, A's caster rows, γ and τ_b into ``work`` (:class:`KernelBuffers`) in one call.

    As :meth:`~mm_dyn.body_frame.BodyFrameDynamics.velocity` and ``_body_forces``: ν = Ñ_0 μ,
    then per caster row G(β) ν_b into ν, -G(β) into A's base columns and
    γ = β' (-∂G/∂β) ν_b (the rest of A is constant, in the work array from the start).
    """
    n, nv, k2, k, ne = idx[0], idx[1], idx[2], idx[3], idx[4]
    o = 5
    caster_rows = idx[o : o + k2]
    o += k2
    swivel = idx[o : o + k2]
    o += k2
    a_rows = idx[o : o + k2]
    o += k2
    erows = idx[o : o + ne]
    o_W = n * nv
    o_qb = 0
    o_nu = n + 1
    o_A = o_nu + n
    o_g = o_A + k * n
    o_tau = o_g + k
    o_s = o_tau + n
    for i in range(n):
        acc = 0.0
        for j in range(nv):
            acc += data[i * nv + j] * mu[j]
        work[o_nu + i] = acc
    b0, b1, b2 = work[o_nu], work[o_nu + 1], work[o_nu + 2]
    for r in range(k2):
        beta = q[swivel[r]]
        c, s = math.cos(beta), math.sin(beta)
        g = 0.0
        dg = 0.0
        for j in range(3):
            w0 = data[o_W + 3 * r + j]
            wc = data[o_W + 3 * k2 + 3 * r + j]
            ws = data[o_W + 6 * k2 + 3 * r + j]
            G = w0 + c * wc + s * ws
            b = b0 if j == 0 else (b1 if j == 1 else b2)
            g += G * b
            dg += (s * wc - c * ws) * b
            work[o_A + a_rows[r] + k * j] = -G
        work[o_s + 2 * r] = g
        work[o_s + 2 * r + 1] = dg
    for r in range(k2):
        work[o_nu + caster_rows[r]] = work[o_s + 2 * r]
        work[o_g + a_rows[r]] = work[o_s + 2 * (r - r % 2)] * work[o_s + 2 * r + 1]
    _configuration_and_forces(q, tau, neg_damping, erows, n, work, o_qb, o_nu, o_tau)
    return 0.0


__all__ = [
    "COND_HANDOVER",
    "KERNELS_AVAILABLE",
    "KernelBuffers",
    "caster_forward",
    "caster_layout",
    "steered_forward",
    "steered_layout",
]
