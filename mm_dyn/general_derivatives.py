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
first two β-derivatives are closed forms (affine in (cos σβ, sin σβ):
:meth:`~mm_dyn.caster_basis.CasterBasis.stacked_jet`).
With steered wheels Ñ(β) is :class:`~mm_dyn.steering.SteeredBasis`, whose coordinated steering
angles couple the β's: its mixed partials ∂²Ñ/∂β_i∂β_j enter as well. No finite differences.
The partials are stacked arrays (:attr:`BasisJet.dF_stack`, :attr:`BasisJet.d2F_stack`), so that
every sum over k above is one array product.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .body_frame_general_derivatives import frame_general_path
from .dynamics import _spd_solve


@dataclass(frozen=True)
class BasisJet:
    """F(q) and its first and second partials along the coordinates it depends on, at one q.

    Attributes:
        F: F(q) ∈ R^{n×nv}.
        indices: The coordinates F depends on (the heading 2, then the caster swivel and steering angles).
        dF_stack: ∂F/∂q_k stacked over ``indices``, shape (m, n, nv).
        d2F_stack: ∂²F/∂q_j∂q_k stacked over ``indices`` twice, shape (m, m, n, nv).
    """

    F: np.ndarray
    indices: tuple[int, ...]
    dF_stack: np.ndarray
    d2F_stack: np.ndarray

    @functools.cached_property
    def dF(self) -> dict[int, np.ndarray]:
        """{k: ∂F/∂q_k ∈ R^{n×nv}} for k in ``indices``."""
        return dict(zip(self.indices, self.dF_stack, strict=True))

    @functools.cached_property
    def d2F(self) -> dict[tuple[int, int], np.ndarray]:
        """{(j, k): ∂²F/∂q_j∂q_k ∈ R^{n×nv}} for j, k in ``indices`` (both orders; zero pairs omitted)."""
        out = {}
        for a, j in enumerate(self.indices):
            for b, k in enumerate(self.indices):
                if np.any(self.d2F_stack[a, b]):
                    out[(j, k)] = self.d2F_stack[a, b]
        return out


def _generator(X: np.ndarray, base_in_v: bool) -> np.ndarray:
    """𝒟(X) = J X (+ X Jᵀ when v holds the base rates): d/dphi of T X Pᵀ is T 𝒟(X) Pᵀ (X stacked: (..., n, nv))."""
    out = np.zeros_like(X)
    out[..., 0, :] = -X[..., 1, :]
    out[..., 1, :] = X[..., 0, :]
    if base_in_v:
        out[..., :, 0] -= X[..., :, 1]
        out[..., :, 1] += X[..., :, 0]
    return out


def _rotate(X: np.ndarray, c: float, s: float, base_in_v: bool) -> np.ndarray:
    """T(phi) X P(phi)ᵀ of :func:`~mm_dyn.caster_basis.rotate` for stacked X, shape (..., n, nv)."""
    out = X.copy()
    x0, x1 = X[..., 0, :], X[..., 1, :]
    out[..., 0, :] = c * x0 - s * x1
    out[..., 1, :] = s * x0 + c * x1
    if base_in_v:
        o0, o1 = out[..., :, 0].copy(), out[..., :, 1].copy()
        out[..., :, 0] = c * o0 - s * o1
        out[..., :, 1] = s * o0 + c * o1
    return out


def basis_jet(constraint, q: np.ndarray) -> BasisJet:
    """The :class:`BasisJet` of a :class:`~mm_dyn.constraints.PlatformConstraint` at minimal coordinates q."""
    phi = q[2]
    c, s = math.cos(phi), math.sin(phi)
    if constraint.platform_frame_constant:
        Fk, Fc, Fs = constraint.heading_parts
        return BasisJet(Fk + c * Fc + s * Fs, (2,), (c * Fs - s * Fc)[None], (-c * Fc - s * Fs)[None, None])
    cb = constraint.caster_basis
    base_in_v = cb.base_in_v
    # casters (mm_dyn.caster_basis) and steered wheels (mm_dyn.steering), whose coordinated steering
    # angles couple the β's (∂²Ñ/∂β_i∂β_j ≠ 0): Ñ and its partials stacked over the angles
    N, dN, d2N, _ = cb.stacked_jet(q)
    cfg = tuple(cb.configuration_indices)
    m = 1 + len(cfg)
    S1 = np.empty((m, *N.shape))
    S1[0] = _generator(N, base_in_v)
    S1[1:] = dN
    S2 = np.empty((m, m, *N.shape))
    S2[0] = _generator(S1, base_in_v)  # ∂²/∂phi², then ∂²/∂phi∂β_i
    S2[1:, 0] = S2[0, 1:]
    S2[1:, 1:] = d2N
    return BasisJet(_rotate(N, c, s, base_in_v), (2, *cfg), _rotate(S1, c, s, base_in_v), _rotate(S2, c, s, base_in_v))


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
    idx = list(jet.indices)
    qdot = F @ v
    qd = qdot[idx]
    P = np.zeros((n, n))
    P[:, idx] = (jet.dF_stack @ v).T  # T_k v
    m = len(idx)
    Fdot = qd.dot(jet.dF_stack.reshape(m, -1)).reshape(F.shape)  # Σ_k T_k q'_k
    H = np.zeros((n, n))
    H[:, idx] = (qd @ (jet.d2F_stack @ v)).T  # Σ_k ∂²F/∂q_j∂q_k v q'_k
    return _Kinematics(jet, qdot, P, Fdot, Fdot @ v, H + P @ P)


def _id_partials(robot, q, v, vdot, variant):
    """(kinematics, ID, ∂ID(q, F v, F v' + F'v)/∂q, ... /∂v, M) of a model variant."""
    kin = kinematics(robot.constraint, q, v)
    jet = kin.jet
    F = jet.F
    a = F @ vdot + kin.Fdot_v
    tau_id, Jq, Jv, M = robot._variant_id_derivatives(robot._to_pin(q), kin.qdot, a, variant)
    da_dq = kin.dFdotv_dq.copy()
    da_dq[:, list(jet.indices)] += (jet.dF_stack @ vdot).T
    dID_dq = Jq + Jv @ kin.P + M @ da_dq
    dID_dv = Jv @ F + M @ (kin.Fdot + kin.P @ F)
    return kin, tau_id, dID_dq, dID_dv, M


def forward_derivatives(robot, q, v, tau, variant):
    """(v', ∂v'/∂q, ∂v'/∂v, ∂v'/∂τ, K, kinematics) of K v' = S τ + C at checked arguments (any F(q)).

    The full model takes the platform-frame path of :mod:`mm_dyn.body_frame_general_derivatives`
    where it applies (the same results, faster); :func:`reference_forward_derivatives` otherwise.
    The kinematics hold ``qdot``, ``P`` = ∂(F v)/∂q and ``jet.F``.
    """
    if variant == "full":
        path = frame_general_path(robot)
        if path is not None:
            return path.derivatives_and_kinematics(q, v, tau)
    return reference_forward_derivatives(robot, q, v, tau, variant)


def reference_forward_derivatives(robot, q, v, tau, variant):
    """:func:`forward_derivatives` by the chain rule on the full model (the module docstring), any variant."""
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
    dr_dq[:, list(jet.indices)] += (f_c @ jet.dF_stack).T  # ∂Fᵀ/∂q_k Aᵀλ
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


__all__ = [
    "BasisJet",
    "basis_jet",
    "forward_derivatives",
    "inverse_derivatives",
    "kinematics",
    "reference_forward_derivatives",
]
