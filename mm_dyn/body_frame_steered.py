"""The full model's forward dynamics of a steered base in the platform frame, by Pinocchio's KKT solve.

As for bolted wheels and casters (:mod:`mm_dyn.body_frame`), the body model's velocity ν
holds the base rates in the platform frame, where a steered base's constraint depends on
the steering (and caster swivel) angles β alone, not on the heading:

.. math::
    A_b(\\beta)\\,\\nu = 0,\\qquad A_b = R_0 + \\cos\\beta_r\\, R_c + \\sin\\beta_r\\, R_s
    \\ \\text{(contact rows)},\\qquad A_b[r_k, \\beta_m] = \\partial g_k/\\partial \\beta_m
    \\ \\text{(concurrency rows)}

(:class:`~mm_dyn.steering.SteeredBasis`, identified from the Pinocchio rows and checked
against them at load). With v = ν[independent] (x', y' are always dependent on a steered
base, so no rotation of v), ν[dependent] = -A_d⁻¹ A_i v, and the drift of the constraint is

.. math::
    \\dot A_b \\nu = \\sum_i \\dot\\beta_i \\frac{\\partial A_b}{\\partial \\beta_i}\\nu:\\quad
    \\dot\\beta_r\\,(-\\sin\\beta_r R_c + \\cos\\beta_r R_s)\\,\\nu \\ \\text{(contact rows)},\\quad
    \\dot\\beta^T \\nabla^2 g_k\\, \\dot\\beta \\ \\text{(concurrency rows)}

so that ``pin.forwardDynamics`` solves M_b ν' + h_b = τ_b + A_bᵀλ, A_b ν' + Ȧ_b ν = 0 in C++
(one ``computeAllTerms``, the Cholesky factors of M_b and of A_b M_b⁻¹ A_bᵀ). It is the reduced
model K v' = Ñᵀ(τ_b - h_b - M_b Ñ'v) with Ñ = [-A_d⁻¹ A_i; I], solved another way, without Ñ's
partials: the same v' to rounding (tested against the reduced form).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dgecon, dgesv

from . import body_frame_kernels as kernels
from .body_frame import BodyFrameDynamics
from .steering import SteeredBasis


class SteeredBodyFrame:
    """ν and ν' of a steered base's full model on the body model (see the module docstring).

    A_b(β) is one product per call, vec(A_b) = W t(β) with t = (1, cos β_1, ..., sin β_1, ...)
    over the angles that carry rows (column-major vec, so that the result is Fortran-ordered,
    as Pinocchio takes it), and Ȧ_b = W t' with t' = (0, -β'_j sin β_j, ..., β'_j cos β_j, ...);
    the concurrency rows are written in scalars (:func:`_concurrency_terms`).

    :meth:`forward` does the same in one compiled kernel (:mod:`mm_dyn.body_frame_kernels`)
    and the three Pinocchio calls; it is used where :attr:`kernels` is set.

    Args:
        body: The :class:`~mm_dyn.body_frame.BodyFrameDynamics` of the robot (its body model,
            data and configuration buffer are shared).
        basis: The constraint's :class:`~mm_dyn.steering.SteeredBasis`.
        input_rows: Rows of τ_b that the inputs act on (E), shape (nu,), for :meth:`forward`.

    Attributes:
        kernels: Whether :meth:`forward` applies (numba available, :data:`mm_dyn._jit.KERNELS_AVAILABLE`);
            otherwise the caller takes :meth:`velocity` and :meth:`acceleration`.
    """

    def __init__(self, body: BodyFrameDynamics, basis: SteeredBasis, input_rows: np.ndarray = ()) -> None:
        self.body = body
        self.basis = basis
        R0, Rc, Rs = basis.R0, basis.Rc, basis.Rs
        k, n = R0.shape
        self.n, self.k = n, k
        moving = basis._moving
        cfg = np.unique(basis.row_coord[moving]).astype(int)
        p = len(cfg)
        self._cfg = cfg
        W = np.zeros((n, k, 1 + 2 * p))  # W[col, row, :] · t(β) = A_b[row, col]
        W[:, :, 0] = R0.T
        for j, i in enumerate(cfg.tolist()):
            rows = np.flatnonzero(basis.row_coord == i)
            W[:, rows, 1 + j] = Rc[rows].T
            W[:, rows, 1 + p + j] = Rs[rows].T
        # ∂A_b/∂β_r on each contact row r, from the same t: -sin β Rc + cos β Rs
        W_d = np.zeros_like(W)
        W_d[:, :, 1 : 1 + p] = W[:, :, 1 + p :]
        W_d[:, :, 1 + p :] = -W[:, :, 1 : 1 + p]
        self._W = np.concatenate((W.reshape(n * k, -1), W_d.reshape(n * k, -1)))
        self._t = np.zeros(1 + 2 * p)
        self._t[0] = 1.0
        self._conc = [(row, _line_data(conc)) for row, conc in basis.concurrency]
        self._dep = basis.dep
        self._indep = basis.indep
        # β'_r of each row's joint (index n of the velocity buffer holds 0: rows with no joint)
        self._rate_of_row = np.where(basis.row_coord >= 0, basis.row_coord, n)
        # a bound on max|a_ij| of A_d: the contact rows' |R0| + |Rc| + |Rs|, the concurrency rows'
        # |∂g/∂β| <= Π |l| with |l|² = 1 + (m·p)² <= 1 + |p|² per line (m the unit normal)
        bound = float((np.abs(R0) + np.abs(Rc) + np.abs(Rs)).max(initial=0.0))
        for _, lines in self._conc:
            bound = max(bound, math.prod(math.sqrt(1.0 + g[2] ** 2 + g[3] ** 2) for _, g in lines))
        self._a_max = bound
        self._rcond_flag = 10.0 * len(basis.dep) * 1e-12
        self.kernels = kernels.KERNELS_AVAILABLE
        self._kdata, self._kidx, self._kbuf = kernels.steered_layout(basis, basis.indep, input_rows)
        self._out = body.independent

    def forward(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, neg_damping: np.ndarray) -> np.ndarray | None:
        """v' = ν'[independent] at (q, v) under the inputs τ, by one kernel and Pinocchio's KKT solve, shape (nv,).

        The same as :meth:`velocity`, τ_b = E τ - D ν and :meth:`acceleration` (to rounding); ν
        stays in ``self._kbuf.nu`` until the next call.

        Args:
            q: Minimal coordinates, shape (n,).
            v: Reduced velocity, shape (nv,).
            tau: Inputs, shape (nu,) [N·m, N].
            neg_damping: -D, the viscous coefficients negated, shape (n,).

        Returns:
            v', or ``None`` where A_d(β) is ill-conditioned (1-norm condition above
            :data:`~mm_dyn.body_frame_kernels.COND_HANDOVER`) or the arguments are not finite:
            then the NumPy path decides (and raises the basis' SingularConfigurationError).
        """
        buf = self._kbuf
        cond = kernels.steered_forward(q, v, tau, neg_damping, self._kdata, self._kidx, buf.work)
        if not cond <= kernels.COND_HANDOVER:  # also NaN
            return None
        body = self.body
        model, data, qb = body.model, body.data, buf.qb
        pin.crba(model, data, qb)
        pin.nonLinearEffects(model, data, qb, buf.nu)
        return pin.forwardDynamics(model, data, buf.tau_b, buf.A, buf.gamma)[self._out]

    def velocity(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """ν = Ñ(β) v, shape (n,), a new array; writes A_b(β) and its drift Ȧ_b ν for :meth:`acceleration`.

        Raises:
            SingularConfigurationError: A_d(β) is singular or ill-conditioned (the basis names the joints).
        """
        p = len(self._cfg)
        beta = q[self._cfg]
        t = self._t
        t[1 : 1 + p] = np.cos(beta)
        t[1 + p :] = np.sin(beta)
        n, k = self.n, self.k
        both = self._W.dot(t)
        A_nk = both[: n * k].reshape(n, k)  # A_bᵀ, C-ordered: A_b = A_nk.T, Fortran-ordered (Pinocchio's layout)
        conc = []
        for row, lines in self._conc:
            g1, drift = _concurrency_terms(lines, q)
            for (i, _), g in zip(lines, g1, strict=True):
                if i >= 0:
                    A_nk[i, row] = g
            conc.append((row, drift))
        buf = np.zeros(n + 1)  # ν, then a zero (the rate of a row without a joint)
        nu = buf[:n]
        nu[self._indep] = v
        rhs = nu.dot(A_nk)  # A_i v
        np.negative(rhs, out=rhs)
        A_d = A_nk[self._dep].T
        lu, _, x, info = dgesv(A_d, rhs)
        # A singular or ill-conditioned A_d raises as the basis does (1-norm condition above 1e12): LAPACK's
        # estimate with a bound a >= max|a_ij| (so that ‖A_d‖₁ <= k a) in place of the norm flags every such
        # case (with a margin for the estimate of ‖A_d⁻¹‖₁), and the basis' exact check decides
        if info != 0 or dgecon(lu, self._a_max, norm="1")[0] < self._rcond_flag:
            self.basis._factor(A_nk.T.copy(), q)  # raises the named SingularConfigurationError
        nu[self._dep] = x
        # Ȧ_b ν: row r's ∂A_b/∂β_r ν times β'_r; the concurrency rows' in scalars
        gamma = nu.dot(both[n * k :].reshape(n, k))
        gamma *= buf[self._rate_of_row]
        for row, drift in conc:
            gamma[row] = drift(nu)
        self.A = A_nk.T
        self.gamma = gamma
        return nu

    def acceleration(self, q: np.ndarray, c: float, s: float, nu: np.ndarray, tau_b: np.ndarray) -> np.ndarray:
        """ν' of the KKT system at (q, ν) under the generalised forces τ_b = E τ - D ν, shape (n,).

        ``nu`` must come from :meth:`velocity` at the same q (which writes A_b and its drift).
        """
        body = self.body
        model, data = body.model, body.data
        qb = body.body_configuration(q, c, s)
        pin.crba(model, data, qb)  # with the bias forces: cheaper than forwardDynamics' computeAllTerms
        pin.nonLinearEffects(model, data, qb, nu)
        return pin.forwardDynamics(model, data, tau_b, self.A, self.gamma)


def _line_data(conc) -> tuple[tuple[int, tuple[float, ...]], ...]:
    """Per line of a :class:`~mm_dyn.steering.Concurrency`: (index in q or -1, (a_x, a_y, p_x, p_y, σ))."""
    return tuple((ln.index, (*ln.axle.tolist(), *ln.point.tolist(), float(ln.sign))) for ln in conc.lines)


def _line_jet(index: int, geom: tuple[float, ...], q: np.ndarray) -> tuple[float, ...]:
    """(l, l') of an axle line at q in scalars, as :meth:`~mm_dyn.steering.AxleLine.jet` (l' = 0 when fixed)."""
    ax, ay, px, py, sg = geom
    if index < 0:
        return (-ay, ax, -ay * px + ax * py, 0.0, 0.0, 0.0)
    b = sg * q[index]
    c, s = math.cos(b), math.sin(b)
    mx, my = -(s * ax + c * ay), c * ax - s * ay  # z × n(β)
    dx, dy = -sg * my, sg * mx
    return (mx, my, mx * px + my * py, dx, dy, dx * px + dy * py)


def _concurrency_terms(lines, q: np.ndarray):
    """(∂g/∂β of the three lines, ν ↦ β'ᵀ ∇²g β') of g = det[l_i; l_j; l_k] at q (:mod:`mm_dyn.steering`).

    With D_abc = det[l_i^(a); l_j^(b); l_k^(c)] and l'' = -l: ∂g/∂β_m is D with a one at m,
    ∂²g/∂β_m² = -D_000 and the mixed ones are D with ones at both lines.
    """
    (ii, gi), (ij, gj), (ik, gk) = lines
    a0, a1, a2, da0, da1, da2 = _line_jet(ii, gi, q)
    b0, b1, b2, db0, db1, db2 = _line_jet(ij, gj, q)
    c0, c1, c2, dc0, dc1, dc2 = _line_jet(ik, gk, q)

    def cross(x0, x1, x2, y0, y1, y2):
        return x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0

    x00 = cross(a0, a1, a2, b0, b1, b2)
    x10 = cross(da0, da1, da2, b0, b1, b2)
    x01 = cross(a0, a1, a2, db0, db1, db2)
    x11 = cross(da0, da1, da2, db0, db1, db2)
    lk, dlk = (c0, c1, c2), (dc0, dc1, dc2)

    def dot(x, y):
        return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]

    d000 = dot(x00, lk)
    g1 = (dot(x10, lk), dot(x01, lk), dot(x00, dlk))
    d110, d101, d011 = dot(x11, lk), dot(x10, dlk), dot(x01, dlk)

    def drift(nu: np.ndarray) -> float:
        ri = nu[ii] if ii >= 0 else 0.0
        rj = nu[ij] if ij >= 0 else 0.0
        rk = nu[ik] if ik >= 0 else 0.0
        return float(-d000 * (ri * ri + rj * rj + rk * rk) + 2.0 * (ri * rj * d110 + ri * rk * d101 + rj * rk * d011))

    return g1, drift


__all__ = ["SteeredBodyFrame"]
