"""Closed-form null-space basis of a platform with castor wheels, in the platform frame.

With casters the constraint is no longer constant in the platform frame, but
it depends on the heading phi and the caster swivel angles β alone, and the
dependence on phi is a rotation:

.. math:: F(q) = T(\\varphi)\\,\\tilde N(\\beta)\\,P(\\varphi)^T

where T rotates the base rows (x', y') from the platform frame to the world,
P the base part of v (for a reduced velocity that holds the base rates), and
Ñ(β) is the basis in the platform frame. Its bolted-wheel, base and mimic rows
are constant; the rows of caster c are G_c(β_c) ν_b with ν_b = (ẋ_b, ẏ_b, φ')
the platform-frame base velocity. For a caster with swivel axis through s
(sign σ = ±1 of its vertical axis), contact offset ρ(β) = R(σβ) ρ_0 from the
axis, wheel axle a(β) = R(σβ) a_0, rolling direction t = z × a and radius r,
the contact centre c = s + ρ moves at u = U(c) ν_b, U = [[1, 0, -c_y], [0, 1, c_x]], and
rolling without slip in both directions gives

.. math::
    \\dot\\beta = -\\frac{a^T U \\nu_b}{\\sigma\\, a\\cdot(z\\times\\rho)}, \\qquad
    \\dot\\theta = -\\frac{t^T U \\nu_b + \\sigma\\, t\\cdot(z\\times\\rho)\\,\\dot\\beta}{r}

(a zero trail, ρ = 0, leaves β̇ undetermined). ∂G_c/∂β_c follows by the
product and quotient rules with a' = σ z×a, t' = σ z×t, ρ' = c' = σ z×ρ, so Ñ'
and ∂F/∂β are exact. Used by :class:`~mm_dyn.constraints.PlatformConstraint`
as its fast path with casters, checked there against the Jacobian-based basis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _zc(a: np.ndarray) -> np.ndarray:
    """z × a for a planar vector a, shape (2,)."""
    return np.array([-a[1], a[0]])


@dataclass(frozen=True)
class CasterGeometry:
    """Planar geometry of one caster in the platform frame at β = 0.

    Attributes:
        swivel_index: Index of β in q.
        wheel_index: Index of θ in q.
        axis_point: Swivel axis position s, shape (2,) [m].
        sign: σ = +1 (swivel axis +z) or -1.
        offset: Contact offset ρ_0 from the swivel axis, shape (2,) [m].
        axle: Wheel axle a_0 (signed like the joint axis), shape (2,).
        radius: Wheel radius r [m].
    """

    swivel_index: int
    wheel_index: int
    axis_point: np.ndarray
    sign: float
    offset: np.ndarray
    axle: np.ndarray
    radius: float

    def rows(self, beta: float) -> tuple[np.ndarray, np.ndarray]:
        """G(β) ∈ R^{2×3} (rows β', θ' per unit ν_b) and dG/dβ."""
        flat = np.array(self.rows_flat(beta))
        return flat[:6].reshape(2, 3), flat[6:].reshape(2, 3)

    def rows_flat(self, beta: float) -> tuple[float, ...]:
        """G(β) and dG/dβ as 12 floats, row-major (scalar arithmetic: called per step)."""
        sg = self.sign
        cb, sb = math.cos(sg * beta), math.sin(sg * beta)
        a0x, a0y = self.axle
        r0x, r0y = self.offset
        ax, ay = cb * a0x - sb * a0y, sb * a0x + cb * a0y
        rx, ry = cb * r0x - sb * r0y, sb * r0x + cb * r0y
        tx, ty = -ay, ax  # t = z × a
        cx, cy = self.axis_point[0] + rx, self.axis_point[1] + ry
        dax, day = -sg * ay, sg * ax  # a' = σ z × a
        dtx, dty = -sg * ty, sg * tx
        drx, dry = -sg * ry, sg * rx  # ρ' = c' = σ z × ρ
        zrx, zry = -ry, rx  # z × ρ
        dzrx, dzry = -dry, drx
        den = sg * (ax * zrx + ay * zry)
        dden = sg * (dax * zrx + day * zry + ax * dzrx + ay * dzry)
        # a^T U and its derivative, U = [[1, 0, -c_y], [0, 1, c_x]]
        n0, n1, n2 = ax, ay, -ax * cy + ay * cx
        dn0, dn1, dn2 = dax, day, -dax * cy + day * cx - ax * dry + ay * drx
        inv = 1.0 / den
        gb = (-n0 * inv, -n1 * inv, -n2 * inv)
        dgb = tuple(-(dn * den - nn * dden) * inv * inv for nn, dn in ((n0, dn0), (n1, dn1), (n2, dn2)))
        k = sg * (tx * zrx + ty * zry)
        dk = sg * (dtx * zrx + dty * zry + tx * dzrx + ty * dzry)
        m0, m1, m2 = tx, ty, -tx * cy + ty * cx
        dm0, dm1, dm2 = dtx, dty, -dtx * cy + dty * cx - tx * dry + ty * drx
        ir = 1.0 / self.radius
        gt = (-(m0 + k * gb[0]) * ir, -(m1 + k * gb[1]) * ir, -(m2 + k * gb[2]) * ir)
        dgt = tuple(
            -(dm + dk * g + k * dg) * ir
            for dm, g, dg in ((dm0, gb[0], dgb[0]), (dm1, gb[1], dgb[1]), (dm2, gb[2], dgb[2]))
        )
        return (*gb, *gt, *dgb, *dgt)

    def affine(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(G0, Gc, Gs) of G(β) = G0 + cos(σβ) Gc + sin(σβ) Gs, each ∈ R^{2×3}.

        G is affine in (cos σβ, sin σβ): the denominators σ a·(z×ρ) and σ t·(z×ρ)
        do not change as a, t and ρ turn together, and every numerator is linear
        in a, t, ρ (each R(σβ) times a constant vector). So ∂G/∂β = σ (cos(σβ) Gs - sin(σβ) Gc).
        The three matrices come from G at σβ = 0, π/2 and π.
        """
        g0, g90, g180 = (self.rows(self.sign * a)[0] for a in (0.0, math.pi / 2, math.pi))
        G0 = 0.5 * (g0 + g180)
        return G0, 0.5 * (g0 - g180), g90 - G0

    def rows_second(self, beta: float) -> np.ndarray:
        """d²G/dβ² ∈ R^{2×3}, exact (for the second derivatives of the dynamics, not per step).

        Every planar vector X ∈ {a, t, ρ} turns with β: X' = σ z×X, X'' = -X
        (σ² = 1), c' = ρ', c'' = -ρ; the quotients g = -n/d follow from
        (n/d)' = (n' - (n/d) d')/d and (n/d)'' = (n'' - 2 (n/d)' d' - (n/d) d'')/d.
        """
        sg = self.sign
        cb, sb = math.cos(sg * beta), math.sin(sg * beta)
        rot = np.array([[cb, -sb], [sb, cb]])
        a, rho = rot @ self.axle, rot @ self.offset
        c = self.axis_point + rho

        def jet(x):  # (x, x', x'') of a vector turning with the swivel
            return x, sg * _zc(x), -x

        def dot(u, w):  # (u·w, (u·w)', (u·w)'')
            return u[0] @ w[0], u[1] @ w[0] + u[0] @ w[1], u[2] @ w[0] + 2.0 * u[1] @ w[1] + u[0] @ w[2]

        def cross(u, w):  # (-u_x w_y + u_y w_x) and its two derivatives
            def cr(x, y):
                return -x[0] * y[1] + x[1] * y[0]

            d2 = cr(u[2], w[0]) + 2.0 * cr(u[1], w[1]) + cr(u[0], w[2])
            return cr(u[0], w[0]), cr(u[1], w[0]) + cr(u[0], w[1]), d2

        A = jet(a)
        T = jet(_zc(a))
        R = jet(rho)
        C = (c, R[1], R[2])
        ZR = (_zc(rho), _zc(R[1]), _zc(R[2]))
        den = tuple(sg * x for x in dot(A, ZR))
        kk = tuple(sg * x for x in dot(T, ZR))

        def vec3(X):  # (X_x, X_y, cross(X, c)) with its derivatives, each shape (3,)
            cr = cross(X, C)
            return tuple(np.array([X[j][0], X[j][1], cr[j]]) for j in range(3))

        n0, n1, n2 = vec3(A)
        m2 = vec3(T)[2]
        q0 = n0 / den[0]
        q1 = (n1 - q0 * den[1]) / den[0]
        q2 = (n2 - 2.0 * q1 * den[1] - q0 * den[2]) / den[0]
        gb, dgb, ddgb = -q0, -q1, -q2
        ddgt = -(m2 + kk[2] * gb + 2.0 * kk[1] * dgb + kk[0] * ddgb) / self.radius
        return np.array([ddgb, ddgt])


def rotate(X: np.ndarray, c: float, s: float, base_in_v: bool) -> np.ndarray:
    """T(phi) X P(phi)ᵀ: base rows 0, 1 rotated to the world; base columns too when v holds the base rates."""
    out = X.copy()
    out[0], out[1] = c * X[0] - s * X[1], s * X[0] + c * X[1]
    if base_in_v:
        o0, o1 = out[:, 0].copy(), out[:, 1].copy()
        out[:, 0], out[:, 1] = c * o0 - s * o1, s * o0 + c * o1
    return out


def rotate_dphi(X: np.ndarray, c: float, s: float, base_in_v: bool) -> np.ndarray:
    """d/dphi of :func:`rotate` at fixed X."""
    rows_d = np.zeros_like(X)
    rows_d[0], rows_d[1] = -s * X[0] - c * X[1], c * X[0] - s * X[1]
    if not base_in_v:
        return rows_d

    def cols(Y, cc, ss):
        out = Y.copy()
        y0, y1 = Y[:, 0].copy(), Y[:, 1].copy()
        out[:, 0], out[:, 1] = cc * y0 - ss * y1, ss * y0 + cc * y1
        return out

    def cols_d(Y):
        out = np.zeros_like(Y)
        y0, y1 = Y[:, 0], Y[:, 1]
        out[:, 0], out[:, 1] = -s * y0 - c * y1, c * y0 - s * y1
        return out

    rows = X.copy()
    rows[0], rows[1] = c * X[0] - s * X[1], s * X[0] + c * X[1]
    return cols(rows_d, c, s) + cols_d(rows)


class CasterBasis:
    """Ñ(β), Ñ' and ∂Ñ/∂β of a platform with casters (see the module docstring).

    Args:
        N0: Platform-frame basis at phi = 0 and β = 0, shape (n, nv) (its caster rows are replaced).
        casters: The casters' :class:`CasterGeometry`.
        base_in_v: Whether v holds the base rates (x', y', phi').
    """

    def __init__(self, N0: np.ndarray, casters: list[CasterGeometry], base_in_v: bool) -> None:
        self.N0 = N0
        self.casters = casters
        self.base_in_v = base_in_v
        self._nu_b = np.ascontiguousarray(N0[:3])  # ν_b = N0[:3] mu (constant)
        self._rows = np.array([i for g in casters for i in (g.swivel_index, g.wheel_index)], dtype=int)
        #: The swivel angles Ñ depends on, in the order of the casters.
        self.configuration_indices = tuple(g.swivel_index for g in casters)
        # G_c(β) ν_b = H0 + cos(σβ) Hc + sin(σβ) Hs per caster (CasterGeometry.affine), shape (n_c, 2, nv) each
        affine = [g.affine() for g in casters]
        self._H = [np.array([a[j] @ self._nu_b for a in affine]).reshape(len(casters), 2, -1) for j in range(3)]
        self._sign = np.array([g.sign for g in casters], dtype=float)
        self._swivels = np.array(self.configuration_indices, dtype=int)

    def body(self, q: np.ndarray) -> np.ndarray:
        """Ñ(β) ∈ R^{n×nv}."""
        return self.body_and_partials(q)[0]

    def body_and_partials(self, q: np.ndarray) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """(Ñ(β), {swivel index i: ∂Ñ/∂β_i})."""
        N = self.N0.copy()
        parts = {}
        for g in self.casters:
            G, dG = g.rows(q[g.swivel_index])
            rows = [g.swivel_index, g.wheel_index]
            N[rows] = G @ self._nu_b
            d = np.zeros_like(self.N0)
            d[rows] = dG @ self._nu_b
            parts[g.swivel_index] = d
        return N, parts

    def body_and_drift(self, q: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(Ñ(β), nu = Ñ mu, Ñ' mu) along nu, with β' = nu[swivel] (the fast path's per-step call)."""
        flat = np.array([x for g in self.casters for x in g.rows_flat(q[g.swivel_index])]).reshape(-1, 12)
        G = flat[:, :6].reshape(-1, 3)  # rows (β', θ') of every caster
        dG = flat[:, 6:].reshape(-1, 3)
        N = self.N0.copy()
        N[self._rows] = G @ self._nu_b
        nu_b = self._nu_b @ mu
        drift = np.zeros(N.shape[0])
        drift[self._rows] = np.repeat(G[0::2] @ nu_b, 2) * (dG @ nu_b)
        return N, N @ mu, drift

    def stacked_jet(self, q: np.ndarray, second: bool = True):
        """(Ñ, ∂Ñ/∂β, ∂²Ñ/∂β², None) at q, the partials stacked over :attr:`configuration_indices`.

        Shapes (n, nv), (p, n, nv), (p, p, n, nv). From the affine form G = G0 + cos(σβ) Gc +
        sin(σβ) Gs of each caster's rows (:meth:`CasterGeometry.affine`): ∂G/∂β = σ (cos(σβ) Gs -
        sin(σβ) Gc) and ∂²G/∂β² = -(cos(σβ) Gc + sin(σβ) Gs) (σ² = 1), every caster at once; the
        mixed partials are zero (each caster's rows depend on its own β). Equal to
        :meth:`body_and_partials` and :meth:`second_partials` to rounding.
        """
        H0, Hc, Hs = self._H
        sb = self._sign * q[self._swivels]
        c, s = np.cos(sb)[:, None, None], np.sin(sb)[:, None, None]
        n, nv = self.N0.shape
        p = len(self.casters)
        N = self.N0.copy()
        N[self._rows] = (H0 + c * Hc + s * Hs).reshape(2 * p, nv)
        ar = np.arange(p)
        dN = np.zeros((p, n, nv))
        dN[ar, self._swivels] = (self._sign[:, None, None] * (c * Hs - s * Hc))[:, 0]
        dN[ar, self._rows[1::2]] = (self._sign[:, None, None] * (c * Hs - s * Hc))[:, 1]
        d2N = np.zeros((p, p, n, nv))
        if second:
            dd = -(c * Hc + s * Hs)
            d2N[ar, ar, self._swivels] = dd[:, 0]
            d2N[ar, ar, self._rows[1::2]] = dd[:, 1]
        return N, dN, d2N, None

    def second_partials(self, q: np.ndarray) -> dict[int, np.ndarray]:
        """{swivel index i: ∂²Ñ/∂β_i²} (∂²Ñ/∂β_i∂β_j = 0 for i ≠ j: each caster's rows depend on its own β)."""
        out = {}
        for g in self.casters:
            d = np.zeros_like(self.N0)
            d[[g.swivel_index, g.wheel_index]] = g.rows_second(q[g.swivel_index]) @ self._nu_b
            out[g.swivel_index] = d
        return out

    def partials(self, q: np.ndarray) -> dict[int, np.ndarray]:
        """{swivel index i: ∂Ñ/∂β_i}."""
        return self.body_and_partials(q)[1]
