"""Derivatives of the reduced dynamics for a basis F(q) that depends on more than the heading.

With casters, F depends on the heading phi and on the caster swivel angles β
(:attr:`~mm_dyn.constraints.PlatformConstraint.configuration_indices`), so the
chain rule through q' = F v and q'' = F v' + F'v needs every ∂F/∂q_k and the
second partials ∂²F/∂q_j∂q_k. With T_k = ∂F/∂q_k,

.. math::
    F'v = \\sum_k T_k v\\, \\dot q_k,\\qquad
    P = \\frac{\\partial (F v)}{\\partial q} = [T_0 v, \\dots, T_{n-1} v],\\qquad
    \\frac{\\partial (F'v)}{\\partial v} = F' + P F,\\qquad
    \\frac{\\partial (F'v)}{\\partial q_j} = \\sum_k \\frac{\\partial^2 F}{\\partial q_j \\partial q_k} v\\, \\dot q_k
    + P\\, P_{:,j},

and the residual r = Fᵀ(ID(q, F v, F v' + F'v) - Eτ) has

.. math::
    \\frac{\\partial r}{\\partial q_j} = F^T\\Big(\\frac{\\partial \\mathrm{ID}}{\\partial q_j}
    + \\frac{\\partial \\mathrm{ID}}{\\partial \\dot q} P_{:,j} + M \\frac{\\partial \\ddot q}{\\partial q_j}\\Big)
    + T_j^T A^T\\lambda,\\qquad
    \\frac{\\partial r}{\\partial v} = F^T\\Big(\\frac{\\partial \\mathrm{ID}}{\\partial \\dot q} F
    + M (F' + P F)\\Big),

with Aᵀλ = ID - Eτ the constraint force and ∂q''/∂q_j = T_j v' + ∂(F'v)/∂q_j.
The basis is F = T(phi) Ñ(β) P(phi)ᵀ in closed form (:mod:`mm_dyn.caster_basis`);
with the generator 𝒟(X) = J X + X Jᵀ of the rotation (J = [[0, -1], [1, 0]] on
the base rows, and on the base columns when v holds the base rates),
∂^a/∂phi^a ∂^b/∂β^b F = T 𝒟^a(∂^b Ñ/∂β^b) Pᵀ, all exact: Ñ's caster rows and their
first two β-derivatives are closed forms (:meth:`~mm_dyn.caster_basis.CasterGeometry.rows_second`).
No finite differences.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .caster_basis import rotate
from .dynamics import _spd_solve


@dataclass(frozen=True)
class BasisJet:
    """F(q) and its first and second partials along the coordinates it depends on, at one q.

    Attributes:
        F: F(q) ∈ R^{n×nv}.
        indices: The coordinates F depends on (the heading 2 and the caster swivel angles).
        dF: {k: ∂F/∂q_k ∈ R^{n×nv}} for k in ``indices``.
        d2F: {(j, k): ∂²F/∂q_j∂q_k ∈ R^{n×nv}} for j, k in ``indices`` (both orders; zero pairs omitted).
    """

    F: np.ndarray
    indices: tuple[int, ...]
    dF: dict[int, np.ndarray]
    d2F: dict[tuple[int, int], np.ndarray]


def _generator(X: np.ndarray, base_in_v: bool) -> np.ndarray:
    """𝒟(X) = J X (+ X Jᵀ when v holds the base rates): d/dphi of T X Pᵀ is T 𝒟(X) Pᵀ."""
    out = np.zeros_like(X)
    out[0], out[1] = -X[1], X[0]
    if base_in_v:
        out[:, 0] -= X[:, 1]
        out[:, 1] += X[:, 0]
    return out


def basis_jet(constraint, q: np.ndarray) -> BasisJet:
    """The :class:`BasisJet` of a :class:`~mm_dyn.constraints.PlatformConstraint` at minimal coordinates q."""
    phi = q[2]
    c, s = math.cos(phi), math.sin(phi)
    if constraint.platform_frame_constant:
        Fk, Fc, Fs = constraint.heading_parts
        return BasisJet(Fk + c * Fc + s * Fs, (2,), {2: c * Fs - s * Fc}, {(2, 2): -c * Fc - s * Fs})
    cb = constraint.caster_basis
    base_in_v = cb.base_in_v
    N, parts = cb.body_and_partials(q)
    seconds = cb.second_partials(q)

    def rot(X):
        return rotate(X, c, s, base_in_v)

    DN = _generator(N, base_in_v)
    dF = {2: rot(DN)}
    d2F = {(2, 2): rot(_generator(DN, base_in_v))}
    for i, Ni in parts.items():
        dF[i] = rot(Ni)
        d2F[(2, i)] = d2F[(i, 2)] = rot(_generator(Ni, base_in_v))
        d2F[(i, i)] = rot(seconds[i])
    return BasisJet(rot(N), tuple(dF), dF, d2F)


@dataclass(frozen=True)
class _Kinematics:
    """q' = F v, P = ∂(F v)/∂q, F', F'v and ∂(F'v)/∂q at (q, v) (v' terms added by the caller)."""

    jet: BasisJet
    qdot: np.ndarray
    P: np.ndarray
    Fdot: np.ndarray
    Fdot_v: np.ndarray
    dFdotv_dq: np.ndarray


def kinematics(constraint, q: np.ndarray, v: np.ndarray) -> _Kinematics:
    """The velocity-level chain-rule terms through F(q) at (q, v) (see the module docstring)."""
    jet = basis_jet(constraint, q)
    F = jet.F
    n = F.shape[0]
    qdot = F @ v
    P = np.zeros((n, n))
    Fdot = np.zeros_like(F)
    for k in jet.indices:
        P[:, k] = jet.dF[k] @ v
        Fdot += jet.dF[k] * qdot[k]
    H = np.zeros((n, n))
    for (j, k), d2 in jet.d2F.items():
        H[:, j] += (d2 @ v) * qdot[k]
    return _Kinematics(jet, qdot, P, Fdot, Fdot @ v, H + P @ P)


def _id_partials(robot, q, v, vdot, variant):
    """(kinematics, ID, ∂ID(q, F v, F v' + F'v)/∂q, ... /∂v, M) of a model variant."""
    kin = kinematics(robot.constraint, q, v)
    jet = kin.jet
    F = jet.F
    a = F @ vdot + kin.Fdot_v
    tau_id, Jq, Jv, M = robot._variant_id_derivatives(robot._to_pin(q), kin.qdot, a, variant)
    da_dq = kin.dFdotv_dq.copy()
    for k in jet.indices:
        da_dq[:, k] += jet.dF[k] @ vdot
    dID_dq = Jq + Jv @ kin.P + M @ da_dq
    dID_dv = Jv @ F + M @ (kin.Fdot + kin.P @ F)
    return kin, tau_id, dID_dq, dID_dv, M


def forward_derivatives(robot, q, v, tau, variant):
    """(v', ∂v'/∂q, ∂v'/∂v, ∂v'/∂τ, K) of K v' = S τ + C at checked arguments (any F(q))."""
    if variant == "full" and robot._fast:
        vdot = robot._fd_full(q, v, tau)
    else:
        vdot = robot._reduced(q, v, variant).forward(tau)
    kin, tau_id, dID_dq, dID_dv, M = _id_partials(robot, q, v, vdot, variant)
    jet = kin.jet
    F = jet.F
    E = robot._E_rows
    f_c = tau_id.copy()
    f_c[E] -= tau  # the constraint force Aᵀλ = ID - E τ
    dr_dq = F.T @ dID_dq
    for k in jet.indices:
        dr_dq[:, k] += jet.dF[k].T @ f_c
    dr_dv = F.T @ dID_dv
    S = F[E].T
    K = F.T @ M @ F
    K = 0.5 * (K + K.T)
    sol = _spd_solve(K, np.hstack([dr_dq, dr_dv, S]))
    n, nv = robot.n, robot.nv
    return vdot, -sol[:, :n], -sol[:, n : n + nv], sol[:, n + nv :], K, kin


def inverse_derivatives(robot, q, v, vdot, variant):
    """(τ, ∂τ/∂q, ∂τ/∂v, ∂τ/∂v') of S τ = K v' - C (least-norm τ where nu > nv), any F(q).

    S = Fᵀ E depends on q through F: ∂τ/∂q_j = S⁺(∂b/∂q_j - ∂S/∂q_j τ)
    + (I - S⁺S) ∂Sᵀ/∂q_j (S Sᵀ)⁻¹ b with b = Fᵀ ID, the derivative of the least-norm solution.
    """
    tau = robot._reduced(q, v, variant).inverse(vdot)
    kin, tau_id, dID_dq, dID_dv, M = _id_partials(robot, q, v, vdot, variant)
    jet = kin.jet
    F = jet.F
    E = robot._E_rows
    S = F[E].T
    b = F.T @ tau_id
    S_pinv = np.linalg.pinv(S)
    over = S.shape[1] > S.shape[0]
    y = np.linalg.solve(S @ S.T, b) if over else None
    dtau_dq = S_pinv @ (F.T @ dID_dq)
    for k in jet.indices:
        dS = jet.dF[k][E].T
        col = S_pinv @ (jet.dF[k].T @ tau_id - dS @ tau)
        if over:
            col += (np.eye(S.shape[1]) - S_pinv @ S) @ (dS.T @ y)
        dtau_dq[:, k] += col
    K = F.T @ M @ F
    return tau, dtau_dq, S_pinv @ (F.T @ dID_dv), S_pinv @ K


__all__ = ["BasisJet", "basis_jet", "forward_derivatives", "inverse_derivatives", "kinematics"]
