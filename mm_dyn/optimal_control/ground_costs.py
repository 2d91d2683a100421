"""The stability terms of one node, valued together: ½ w Σ min(g, 0)² of every term from the node's multipliers.

An action model's stability terms (:mod:`mm_dyn.optimal_control.stability`) all read the same
ground values at a node. In the line search their cost is only a value, and at most nodes every
inequality holds, so each term's share of the node's time is Python overhead around a few
operations on arrays of a handful of entries. :class:`GroundCosts` values all of a node's terms
in one call of :func:`node_costs` (compiled by numba where available, :mod:`mm_dyn._jit`) from
o = Z λ of :meth:`~mm_dyn.optimal_control.stability.GroundTerms.dynamics`:

- ZMP margin (margin d): g_i = n_i · (zmp - v_i) - d per polygon edge;
- friction (margin ε): g_j = (1 - ε) μ_j N_j - |f_t,j| per wheel;
- minimum load N_min: g_j = N_j - N_min per contact.

Without numba, or where a node's values did not come from that solve, each term's own
:meth:`~mm_dyn.optimal_control.costs.CostTerm.value` is summed instead (the reference: equal to
rounding, tested).
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import KERNELS_AVAILABLE, njit

#: The term kinds of :func:`node_costs`.
ZMP, FRICTION, MIN_NORMAL = 0, 1, 2


@njit
def node_costs(o, mu, consts, layout):  # pragma: no cover - compiled; the terms' own values are tested beside
    """½ w Σ min(g, 0)² of each term at a node, shape (T,), from o = Z λ (see the module docstring).

    Args:
        o: (longitudinal, lateral, normal, μ N, F, M) of the node, shape (4m + 6,) [N, N·m].
        mu: μ_j per contact, shape (m,).
        consts: (h, the k inward edge normals n_i row by row, the k n_i · v_i, then per term its margin
            d / ε / N_min and its weight w), float64 (:meth:`GroundCosts.__init__` lays it out).
        layout: (m, k, T, traction per contact (1 or 0), kind per term (ZMP, FRICTION, MIN_NORMAL)), int64.
    """
    m, k, n_terms = layout[0], layout[1], layout[2]
    h = consts[0]
    b = 4 * m
    fx, fy, fz, mx, my = o[b], o[b + 1], o[b + 2], o[b + 3], o[b + 4]
    mpx, mpy = mx + h * fy, my - h * fx
    if fz != 0.0:
        zx, zy = -mpy / fz, mpx / fz
    else:  # only at a diverged trial state of a line search: NaN costs, which the solver rejects
        zx = zy = math.nan
    off = 1 + 3 * k  # the terms' margins, then their weights
    out = np.empty(n_terms)
    for t in range(n_terms):
        acc = 0.0
        p = consts[off + t]
        kind = layout[3 + m + t]
        if kind == 0:
            for i in range(k):
                g = consts[1 + 2 * i] * zx + consts[2 + 2 * i] * zy - consts[1 + 2 * k + i] - p
                if g < 0.0 or g != g:  # NaN: a diverged trial state, whose cost the solver rejects
                    acc += g * g
        elif kind == 1:
            for j in range(m):
                if layout[3 + j]:
                    g = (1.0 - p) * mu[j] * o[2 * m + j] - math.hypot(o[j], o[m + j])
                    if g < 0.0 or g != g:
                        acc += g * g
        else:
            for j in range(m):
                g = o[2 * m + j] - p
                if g < 0.0 or g != g:
                    acc += g * g
        out[t] = 0.5 * consts[off + n_terms + t] * acc
    return out


class GroundCosts:
    """The stability terms of one action model and their node values together (see the module docstring).

    Args:
        terms: The model's stability terms (bound to one robot, so sharing one
            :class:`~mm_dyn.optimal_control.stability.GroundTerms`).
    """

    def __init__(self, terms) -> None:
        from .stability import FrictionCost, MinNormalForceCost, ZMPMarginCost  # noqa: PLC0415 (a cycle)

        self.terms = list(terms)
        self.shared = self.terms[0].terms
        self._node = None
        kinds = []
        for c in self.terms:
            if isinstance(c, ZMPMarginCost):
                kinds.append(ZMP)
            elif isinstance(c, FrictionCost):
                kinds.append(FRICTION)
            elif isinstance(c, MinNormalForceCost):
                kinds.append(MIN_NORMAL)
            else:  # a term of another kind: each term's own value
                kinds = None
                break
        self.kernel = KERNELS_AVAILABLE and kinds is not None
        self.kinds = kinds
        self.stale = True  # the constants are (re)built from the terms' weights and margins on the next values()
        for c in self.terms:  # a term's __setattr__ marks its owners stale when a weight or margin changes
            c.__dict__.setdefault("_owners", []).append(self)

    def _build(self) -> None:
        """The kernel's constants from the terms' current weights and margins (see :func:`node_costs`)."""
        from .stability import FrictionCost, ZMPMarginCost  # noqa: PLC0415 (a cycle)

        t = self.shared
        params = [c.margin if isinstance(c, (ZMPMarginCost, FrictionCost)) else c.minimum for c in self.terms]
        weights = [c.weight for c in self.terms]
        self.consts = np.concatenate(([t.h], t.inward.ravel(), t.inward_offset, params, weights)).astype(float)
        traction = t.traction.astype(np.int64)
        self.layout = np.concatenate(([t.m, len(t.inward_offset), len(self.kinds)], traction, self.kinds))
        self.layout = self.layout.astype(np.int64)
        self.stale = False

    def keep(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> None:
        """After the node's calc (its :meth:`~mm_dyn.optimal_control.stability.GroundTerms.dynamics`): keep its
        values for the calcDiff at the same point (the shared terms hold the last node's alone)."""
        self._node = ((q.tobytes(), v.tobytes(), u.tobytes()), self.shared.values(q, v, u, named=False))

    def hold(self, q: np.ndarray, v: np.ndarray, u: np.ndarray, derivatives=None) -> None:
        """Start of the node's calcDiff: the shared terms hold this node's values (kept by :meth:`keep`)."""
        key = (q.tobytes(), v.tobytes(), u.tobytes())
        node = self._node
        self.shared.hold(q, v, u, key, derivatives, node[1] if node is not None and node[0] == key else None)

    def values(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> list[float]:
        """Each term's ½ w Σ min(g, 0)² at (q, v, u) (the kernel where the node's o is known)."""
        t = self.shared
        o = t.values(q, v, u, named=False).get("o")
        if not self.kernel or o is None:
            return [c.value(q, v, u) for c in self.terms]
        if self.stale:
            self._build()
        return node_costs(o, t.gm.mu, self.consts, self.layout).tolist()


__all__ = ["FRICTION", "MIN_NORMAL", "ZMP", "GroundCosts", "node_costs"]
