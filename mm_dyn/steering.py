"""Steering consistency: the instantaneous centre of rotation (ICR) of several steered axles.

A base moves without slip only when the axle lines of all its fixed and steered
wheels meet in one point, the ICR (or are all parallel: the ICR at infinity).
Campion, Bastin and d'Andréa-Novel (1996): at most δs = 2 steering angles are
independent; with a fixed axle line, one. Every further steered wheel k is
coordinated: its steering angle β_k is tied to two defining lines i, j (the fixed
axle line and/or the independent steered axles) by the holonomic concurrency
condition. In the platform frame the axle line of wheel m is t_m · x = c_m, with
t_m = z × n_m the normal of the axle direction n_m (the rolling direction) and
c_m = t_m · p_m (p_m the steering axis point, or a fixed wheel's centre); with
l_m = (t_m, c_m) ∈ R³,

.. math::
    g_k(\\beta) = \\det[l_i;\\, l_j;\\, l_k] = (l_i \\times l_j) \\cdot l_k = 0,

smooth, trilinear in (cos β, sin β) of the three wheels and valid for parallel
axles. A steered line turns with its angle, t_m = R(σ_m β_m) t_m⁰, so
l_m' = σ_m (z × t_m, (z × t_m)·p_m) and l_m'' = -l_m: every partial derivative of g
is a determinant of the lines' derivatives,
∂^{a+b+c} g / ∂β_i^a ∂β_j^b ∂β_k^c = det[l_i^{(a)}; l_j^{(b)}; l_k^{(c)}]. Its velocity
form Σ_m ∂g_k/∂β_m β'_m = 0 is a row of A (steering columns only); the lateral rows
of the coordinated wheels are then implied and dropped. With u = w_xy + w_z p_k and
w = l_i × l_j (the ICR in homogeneous coordinates), g_k = u · t_k: the consistent β_k
puts the axle n_k along u, in closed form (:meth:`Concurrency.solve`), up to the half turn
that gives the same line (the nearer one is kept).

:class:`SteeredBasis` is the platform-frame null-space basis Ñ(β) of such a base:
every contact row is affine in (cos β, sin β) of the joint that carries it
(the caster's swivel or the steering joint), A_body(β) = R_0 + cos β R_c + sin β R_s
row by row, identified from the Pinocchio rows and checked against them at load; with
Ñ[independent] = I and A_d Ñ_d = -A_i, ∂Ñ_d/∂β_i = -A_d⁻¹ (∂A/∂β_i) Ñ and
∂²Ñ_d/∂β_i∂β_j = -A_d⁻¹ (∂²A/∂β_i∂β_j Ñ + ∂A/∂β_i ∂Ñ/∂β_j + ∂A/∂β_j ∂Ñ/∂β_i), all exact.
F = T(φ) Ñ(β) as for casters (:mod:`mm_dyn.caster_basis`).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from .exceptions import InconsistentSteeringError, SingularConfigurationError


def _apply(inv: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    return inv @ rhs


def _zc(v: np.ndarray) -> np.ndarray:
    return np.array([-v[1], v[0]])


@dataclass(frozen=True)
class AxleLine:
    """An axle line n·x = c in the platform frame: fixed (``index < 0``) or turning with a steering angle.

    Attributes:
        name: The joint it belongs to (the steering joint, or a fixed wheel), for messages.
        index: Index of the steering angle β in q, or -1 for a fixed axle.
        point: A point of the line: the steering axis point or the fixed wheel's centre (x, y) [m], shape (2,).
        axle: The axle direction n at β = 0 (x, y), unit, shape (2,).
        sign: σ = ±1, the sign of the steering axis along the vertical.
    """

    name: str
    index: int
    point: np.ndarray
    axle: np.ndarray
    sign: float = 1.0

    def direction(self, beta: float) -> np.ndarray:
        """n(β) = R(σβ) n⁰, shape (2,)."""
        if self.index < 0:
            return self.axle.copy()
        c, s = math.cos(self.sign * beta), math.sin(self.sign * beta)
        a = self.axle
        return np.array([c * a[0] - s * a[1], s * a[0] + c * a[1]])

    def jet(self, beta: float) -> np.ndarray:
        """(l, l') at β, shape (2, 3) (l' = 0 for a fixed line): :meth:`derivative` of orders 0 and 1, in scalars."""
        ax, ay = self.axle.tolist()
        px, py = self.point.tolist()
        if self.index < 0:
            return np.array([[-ay, ax, -ay * px + ax * py], [0.0, 0.0, 0.0]])
        sg = self.sign
        c, s = math.cos(sg * beta), math.sin(sg * beta)
        nx, ny = c * ax - s * ay, s * ax + c * ay
        mx, my = -ny, nx
        dx, dy = -sg * my, sg * mx
        return np.array([[mx, my, mx * px + my * py], [dx, dy, dx * px + dy * py]])

    def derivative(self, beta: float, order: int) -> np.ndarray:
        """d^order l / dβ^order, l = (m, m·p) ∈ R³ with m = z × n the line's normal (m^{(d)} = σ^d (z×)^d m)."""
        if self.index < 0 and order:
            return np.zeros(3)
        m = _zc(self.direction(beta))
        for _ in range(order):
            m = self.sign * _zc(m)
        return np.array([m[0], m[1], m @ self.point])


_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


@dataclass(frozen=True)
class ConcurrencyJet:
    """g_k's derivatives over its three lines at one q (entries of a fixed line are zero).

    Attributes:
        index: The lines' coordinate indices (-1: fixed).
        g1, g2, g3: First, second and third derivatives, shapes (3,), (3, 3), (3, 3, 3).
        mismatch: |sin| of the angle between wheel k's axle and the consistent one.
    """

    index: tuple[int, int, int]
    g1: np.ndarray
    g2: np.ndarray
    g3: np.ndarray
    mismatch: float


def _beta(line: AxleLine, q: np.ndarray) -> float:
    return float(q[line.index]) if line.index >= 0 else 0.0


def _jet_scalars(line: tuple[float, ...], q: np.ndarray) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(l, l') of :meth:`AxleLine.jet` in Python floats, from :attr:`Concurrency._line_scalars`."""
    index, ax, ay, px, py, sg = line
    if index < 0:
        return (-ay, ax, -ay * px + ax * py), (0.0, 0.0, 0.0)
    b = sg * float(q[index])
    c, s = math.cos(b), math.sin(b)
    mx, my = -(s * ax + c * ay), c * ax - s * ay  # z × n(β)
    dx, dy = -sg * my, sg * mx
    return (mx, my, mx * px + my * py), (dx, dy, dx * px + dy * py)


@dataclass(frozen=True)
class Concurrency:
    """The concurrency condition g_k = det[l_i; l_j; l_k] = 0 of a coordinated steered wheel k.

    Attributes:
        lines: The defining lines i, j, then the coordinated wheel's line k.
    """

    lines: tuple[AxleLine, AxleLine, AxleLine]

    @property
    def index(self) -> int:
        """Index of the coordinated steering angle β_k in q."""
        return self.lines[2].index

    @property
    def indices(self) -> tuple[int, ...]:
        """The steering angles g_k depends on."""
        return tuple(L.index for L in self.lines if L.index >= 0)

    def partial(self, q: np.ndarray, idxs: tuple[int, ...] = ()) -> float:
        """∂^{|idxs|} g_k / ∂q_{idxs[0]} ... (zero for coordinates g_k does not depend on)."""
        orders = [0, 0, 0]
        for i in idxs:
            for m, L in enumerate(self.lines):
                if L.index == i and i >= 0:
                    orders[m] += 1
                    break
            else:
                return 0.0
        rows = [L.derivative(_beta(L, q), d) for L, d in zip(self.lines, orders, strict=True)]
        return float(np.linalg.det(np.array(rows)))

    def _u(self, q: np.ndarray) -> np.ndarray:
        li, lj, lk = self.lines
        w = np.cross(li.derivative(_beta(li, q), 0), lj.derivative(_beta(lj, q), 0))
        return w[:2] + w[2] * lk.point, w

    def mismatch(self, q: np.ndarray) -> float:
        """|sin| of the angle [rad] between wheel k's axle and the axle the ICR of i and j asks for (0 if any fits)."""
        return self.evaluate(q).mismatch

    @functools.cached_property
    def _tables(self):
        """Per derivative order 1-3: (factor, a, b, c) with factor = ± (0 where a fixed line is differentiated)."""
        fixed = np.array([ln.index < 0 for ln in self.lines])
        eye = np.eye(3, dtype=int)
        out = []
        for order in (1, 2, 3):
            combos = np.array([sum(eye[m] for m in ms) for ms in itertools.product(range(3), repeat=order)])
            sign = np.where((combos >= 2).sum(axis=1) % 2, -1.0, 1.0)
            factor = sign * ~np.any(fixed & (combos > 0), axis=1)
            out.append((factor, combos[:, 0] % 2, combos[:, 1] % 2, combos[:, 2] % 2))
        return out

    @functools.cached_property
    def _flat_tables(self):
        """:attr:`_tables` as (factor, index into D.ravel()) per order: one take instead of three index arrays."""
        return tuple((f, a * 4 + b * 2 + c) for f, a, b, c in self._tables)

    @functools.cached_property
    def _line_scalars(self) -> tuple[tuple[float, ...], ...]:
        """Per line (index, a_x, a_y, p_x, p_y, σ) as Python numbers, for :func:`_jet_scalars`."""
        return tuple((ln.index, *ln.axle.tolist(), *ln.point.tolist(), float(ln.sign)) for ln in self.lines)

    def evaluate(self, q: np.ndarray, third: bool = True) -> ConcurrencyJet:
        """g_k's first three derivatives over its three lines and the mismatch, at q (one call per evaluation).

        With D[a, b, c] = det[l_i^{(a)}; l_j^{(b)}; l_k^{(c)}] for a, b, c ∈ {0, 1} and l'' = -l, the
        derivative of orders (o_i, o_j, o_k) is ± D[o_i mod 2, o_j mod 2, o_k mod 2], negative once per
        order ≥ 2; a fixed line's derivatives are zero. ``third=False`` leaves g3 out (zeros).
        """
        (li, dli), (lj, dlj), (lk, dlk) = (_jet_scalars(g, q) for g in self._line_scalars)
        # D[a, b, c] = l_i^(a) · (l_j^(b) × l_k^(c)), in scalars (cheaper than an einsum or np.cross), flat
        X = [
            (y1 * z2 - y2 * z1, y2 * z0 - y0 * z2, y0 * z1 - y1 * z0)
            for y0, y1, y2 in (lj, dlj)
            for z0, z1, z2 in (lk, dlk)
        ]
        D = np.array([x0 * u0 + x1 * u1 + x2 * u2 for u0, u1, u2 in (li, dli) for x0, x1, x2 in X])
        (f1, i1), (f2, i2), (f3, i3) = self._flat_tables
        g1 = f1 * D[i1]
        g2 = (f2 * D[i2]).reshape(3, 3)
        g3 = (f3 * D[i3]).reshape(3, 3, 3) if third else np.zeros((3, 3, 3))
        (a0, a1, a2), (b0, b1, b2) = li, lj
        w0, w1, w2 = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0  # l_i × l_j
        px, py = self._line_scalars[2][3:5]
        nu = math.hypot(w0 + w2 * px, w1 + w2 * py)
        mis = abs(float(D[0])) / nu if nu > 1e-12 else 0.0
        return ConcurrencyJet(tuple(ln.index for ln in self.lines), g1, g2, g3, mis)

    def solve(self, q: np.ndarray) -> float:
        """The steering angle β_k [rad] that makes g_k = 0, nearest to q[β_k] (q[β_k] itself where any fits)."""
        lk = self.lines[2]
        u, _ = self._u(q)
        if np.linalg.norm(u) < 1e-12:
            return float(q[self.index])
        target = math.atan2(u[1], u[0])  # g = u · (z × n_k) = 0: the axle n_k along u
        base = math.atan2(lk.axle[1], lk.axle[0])
        beta0 = lk.sign * (target - base)
        cur = float(q[self.index])
        # the same line every half turn: the candidate nearest to the current angle
        k = round((cur - beta0) / math.pi)
        return beta0 + k * math.pi


def _index_arrays(entries: list[tuple[int, ...]]) -> tuple[np.ndarray, ...]:
    """The columns of a list of index tuples, as integer arrays (for one fancy-indexed assignment)."""
    return tuple(np.array(col, dtype=int) for col in zip(*entries, strict=True))


class SteeredBasis:
    """Ñ(β) of a base with steered wheels, its first and second partials, in the platform frame.

    Args:
        n: Number of coordinates.
        R0, Rc, Rs: A_body(β) = R0 + cos β_row Rc + sin β_row Rs on the contact rows, each ∈ R^{k×n}.
        row_coord: For each row, the coordinate index of the joint that carries it (-1: constant row).
        concurrency: (row, :class:`Concurrency`) of the coordinated steered wheels.
        dependent, independent: The coordinate partition.
        configuration_indices: The steering and swivel angles Ñ depends on.
        labels: Coordinate names, for messages.
    """

    base_in_v = False
    casters: tuple = ()  # the body-frame fast path of casters does not apply

    def __init__(self, n, R0, Rc, Rs, row_coord, concurrency, dependent, independent, configuration_indices, labels):
        self.n = n
        self.R0, self.Rc, self.Rs = R0, Rc, Rs
        self.row_coord = np.asarray(row_coord, dtype=int)
        self._moving = np.flatnonzero(self.row_coord >= 0)
        self.concurrency = tuple(concurrency)
        self.dep = np.asarray(dependent, dtype=int)
        self.indep = np.asarray(independent, dtype=int)
        self.nv = len(self.indep)
        self.configuration_indices = tuple(int(i) for i in configuration_indices)
        self._rows_of = {i: np.flatnonzero(self.row_coord == i) for i in self.configuration_indices}
        self._cfg = np.array(self.configuration_indices, dtype=int)
        self._pos = {i: a for a, i in enumerate(self.configuration_indices)}
        self._moving_pos = np.array([self._pos[int(i)] for i in self.row_coord[self._moving]], dtype=int)
        self._moving_coord = self.row_coord[self._moving]
        self._Rc_moving = self.Rc[self._moving]
        self._Rs_moving = self.Rs[self._moving]
        # where each concurrency row's g2 and g3 entries go in ∂A/∂β and ∂²A/∂β² (index arrays, one assignment)
        self._concurrency_fills = []
        for r, c in self.concurrency:
            live = [(a, self._pos[ln.index], ln.index) for a, ln in enumerate(c.lines) if ln.index >= 0]
            first = [(a, b, pb, col) for a, _, col in live for b, pb, _ in live]
            second = [(a, b, d, pb, pd, col) for a, _, col in live for b, pb, _ in live for d, pd, _ in live]
            self._concurrency_fills.append((r, _index_arrays(first), _index_arrays(second)))
        self._last = None
        self.labels = tuple(labels)

    # -- A_body and its partials ------------------------------------------------------------
    def _jets(self, q: np.ndarray, tol: float | None = None, third: bool = True) -> list:
        """The concurrency jets at q; with ``tol``, raises :class:`InconsistentSteeringError` beyond it.

        Ñ(β) itself is defined (smooth) at any steering angles: the coordinated wheels' lateral
        rows are replaced by the concurrency rows, so off the consistent set those wheels would
        slip sideways. The dynamics does not check (a multiple-shooting optimiser visits such
        states between its iterations; finite-difference steps and integration drift leave the
        set by little), the user-facing kinematics do (:meth:`check_consistent`).
        """
        jets = []
        for _, c in self.concurrency:
            jet = c.evaluate(q, third)
            if tol is not None and jet.mismatch > tol:
                li, lj, lk = c.lines
                raise InconsistentSteeringError(
                    lk.name, (li.name, lj.name), float(q[c.index]), c.solve(q), jet.mismatch
                )
            jets.append(jet)
        return jets

    def check_consistent(self, q: np.ndarray, tol: float = 1e-4) -> None:
        """Raise :class:`InconsistentSteeringError` where a coordinated steering angle disagrees with the ICR.

        ``tol`` bounds the sine of the angle between a coordinated axle and the consistent one
        (1e-4 lets finite-difference steps and integration drift through).
        """
        self._jets(q, tol, third=False)

    def matrix(self, q: np.ndarray, jets: list | None = None) -> np.ndarray:
        """A_body(β) ∈ R^{k×n}: the rows of A at phi = 0."""
        jets = [c.evaluate(q) for _, c in self.concurrency] if jets is None else jets
        A = self.R0.copy()
        m = self._moving
        beta = q[self.row_coord[m]]
        A[m] += np.cos(beta)[:, None] * self.Rc[m] + np.sin(beta)[:, None] * self.Rs[m]
        for (r, _), jet in zip(self.concurrency, jets, strict=True):
            for a, i in enumerate(jet.index):
                if i >= 0:
                    A[r, i] = jet.g1[a]
        return A

    def matrix_partials(self, q: np.ndarray, jets: list | None = None) -> dict[int, np.ndarray]:
        """{i: ∂A_body/∂β_i} for the configuration indices."""
        jets = [c.evaluate(q) for _, c in self.concurrency] if jets is None else jets
        out = {}
        for i in self.configuration_indices:
            d = np.zeros_like(self.R0)
            rows = self._rows_of[i]
            if len(rows):
                d[rows] = -math.sin(q[i]) * self.Rc[rows] + math.cos(q[i]) * self.Rs[rows]
            out[i] = d
        for (r, _), jet in zip(self.concurrency, jets, strict=True):
            for b, i in enumerate(jet.index):
                if i >= 0:
                    for a, m in enumerate(jet.index):
                        if m >= 0:
                            out[i][r, m] = jet.g2[a, b]
        return out

    def matrix_second_partials(self, q: np.ndarray, jets: list | None = None) -> dict[tuple[int, int], np.ndarray]:
        """{(i, j): ∂²A_body/∂β_i∂β_j} (both orders; zero pairs omitted)."""
        jets = [c.evaluate(q) for _, c in self.concurrency] if jets is None else jets
        out = {}
        for i in self.configuration_indices:
            rows = self._rows_of[i]
            if len(rows):
                d = np.zeros_like(self.R0)
                d[rows] = -math.cos(q[i]) * self.Rc[rows] - math.sin(q[i]) * self.Rs[rows]
                out[(i, i)] = d
        for (r, _), jet in zip(self.concurrency, jets, strict=True):
            idx = jet.index
            for b, i in enumerate(idx):
                for c, j in enumerate(idx):
                    if i < 0 or j < 0:
                        continue
                    d = out.get((i, j))
                    if d is None:
                        d = out[(i, j)] = np.zeros_like(self.R0)
                    for a, m in enumerate(idx):
                        if m >= 0:
                            d[r, m] = jet.g3[a, b, c]
        return out

    # -- Ñ and its partials -------------------------------------------------------------------
    def _factor(self, A: np.ndarray, q: np.ndarray):
        A_d = A[:, self.dep]
        try:
            inv = np.linalg.inv(A_d)  # small (k×k): one inverse, then products
            cond = np.abs(A_d).sum(axis=0).max() * np.abs(inv).sum(axis=0).max()  # 1-norm condition
        except np.linalg.LinAlgError:
            inv, cond = None, np.inf
        if not np.isfinite(cond) or cond > 1e12:
            steer = {self.labels[i]: round(float(q[i]), 6) for i in self.configuration_indices}
            raise SingularConfigurationError(
                "the constraint block A_d of the steered base's dependent coordinates",
                cond,
                f"at the steering angles {steer} [rad] the instantaneous centre of rotation lies on the contact "
                "of a drive wheel (its speed cannot set the motion) or two defining axle lines coincide; "
                "choose other drive=[...] or independent_steering=[...] joints for such configurations",
            )
        return inv

    def body_and_partials(self, q: np.ndarray) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """(Ñ(β), {i: ∂Ñ/∂β_i}).

        F and F' are asked for at the same q in turn (the reduced dynamics): a :meth:`body` call
        leaves its result for one following call here at the same steering angles, which takes it.
        """
        cached, self._last = self._last, None
        if cached is not None and cached[0] == q[self._cfg].tobytes():
            return cached[1], cached[2]
        N, parts, _, _ = self._jet(q, second=False)
        return N, parts

    def body(self, q: np.ndarray) -> np.ndarray:
        """Ñ(β) ∈ R^{n×nv} (computed with its first partials, which the next :meth:`body_and_partials` at q takes)."""
        N, parts, _, _ = self._jet(q, second=False)
        self._last = (q[self._cfg].tobytes(), N, parts)
        return N

    def _jet(self, q: np.ndarray, second: bool):
        """(Ñ, {i: ∂Ñ/∂β_i}, {(i, j): ∂²Ñ/∂β_i∂β_j} (empty unless ``second``), A_body) at q."""
        N, dN, d2N, A = self.stacked_jet(q, second)
        cfg = self.configuration_indices
        parts = dict(zip(cfg, dN, strict=True))
        seconds = {}
        if second:
            for a, i in enumerate(cfg):
                for b, j in enumerate(cfg):
                    if np.any(d2N[a, b]):
                        seconds[(i, j)] = d2N[a, b]
        return N, parts, seconds, A

    def stacked_jet(self, q: np.ndarray, second: bool = True):
        """(Ñ, ∂Ñ/∂β, ∂²Ñ/∂β², A_body) at q, the partials stacked over :attr:`configuration_indices`.

        Shapes (n, nv), (p, n, nv), (p, p, n, nv) (zeros unless ``second``) and (k, n). With
        D_a = ∂A/∂β_a and D_ab = ∂²A/∂β_a∂β_b: ∂Ñ_d/∂β_a = -A_d⁻¹ D_a Ñ and
        ∂²Ñ_d/∂β_a∂β_b = -A_d⁻¹ (D_ab Ñ + D_a ∂Ñ/∂β_b + D_b ∂Ñ/∂β_a), every pair in one product.
        """
        jets = self._jets(q, third=second)
        A = self.matrix(q, jets)
        inv = self._factor(A, q)
        n, nv, p = self.n, self.nv, len(self.configuration_indices)
        N = np.zeros((n, nv))
        N[self.indep, np.arange(nv)] = 1.0
        N[self.dep] = -_apply(inv, A[:, self.indep])
        m, pos = self._moving, self._moving_pos
        Rc, Rs = self._Rc_moving, self._Rs_moving
        beta = q[self._moving_coord]
        cb, sb = np.cos(beta)[:, None], np.sin(beta)[:, None]
        k = A.shape[0]
        D = np.zeros((p, k, n))
        D[pos, m] = cb * Rs - sb * Rc
        fills = self._concurrency_fills
        for (r, (a1, b1, pb1, col1), _), jet in zip(fills, jets, strict=True):
            D[pb1, r, col1] = jet.g2[a1, b1]  # ∂/∂β_b of the row's entry ∂g/∂β_a
        dN = np.zeros((p, n, nv))
        dN[:, self.dep] = -(inv @ (D @ N))
        d2N = np.zeros((p, p, n, nv))
        if second:
            D2 = np.zeros((p, p, k, n))
            D2[pos, pos, m] = -(cb * Rc + sb * Rs)
            for (r, _, (a2, b2, c2, pb2, pc2, col2)), jet in zip(fills, jets, strict=True):
                D2[pb2, pc2, r, col2] = jet.g3[a2, b2, c2]
            cross = D[:, None] @ dN[None]  # [a, b] = D_a ∂Ñ/∂β_b
            rhs = D2 @ N + cross + cross.transpose(1, 0, 2, 3)
            d2N[:, :, self.dep] = -(inv @ rhs)
        return N, dN, d2N, A

    def second_partials(self, q: np.ndarray) -> dict[int, np.ndarray]:
        """{i: ∂²Ñ/∂β_i²}."""
        pairs = self.second_partials_pairs(q)
        return {i: pairs[(i, i)] for i in self.configuration_indices if (i, i) in pairs}

    def second_partials_pairs(self, q: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
        """{(i, j): ∂²Ñ/∂β_i∂β_j} over the configuration indices (both orders; zero pairs omitted)."""
        return self._jet(q, second=True)[2]

    def partials(self, q: np.ndarray) -> dict[int, np.ndarray]:
        """{i: ∂Ñ/∂β_i}."""
        return self.body_and_partials(q)[1]


__all__ = ["AxleLine", "Concurrency", "SteeredBasis"]
