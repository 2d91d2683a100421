"""Analytic derivatives of the reduced dynamics and the linearised state-space model.

The reduced dynamics (Eq. 11-13) are the projection onto the null space F(q) of the
wheel constraints A(q) q' = 0 of the unconstrained inverse dynamics of a model variant,

.. math::
    r(q, v, \\dot v, \\tau) = F(q)^T \\big(\\mathrm{ID}(q,\\ \\dot q,\\ \\ddot q) - E\\tau\\big) = 0,
    \\qquad \\dot q = F v,\\quad \\ddot q = F\\dot v + \\dot F v,

with ID(q, q', q'') = M q'' + C q' + g + D q' (Pinocchio's RNEA plus viscous
friction; for ``"no_coupling"``/``"decoupled"`` the variant's blocks, see
:mod:`mm_dyn.dynamics`). By the implicit-function theorem, with K = Fᵀ M F,

.. math::
    \\frac{\\partial \\dot v}{\\partial x} = -K^{-1}\\frac{\\partial r}{\\partial x},\\qquad
    \\frac{\\partial r}{\\partial q} = F^T\\Big(\\frac{\\partial \\mathrm{ID}}{\\partial q}
    + \\frac{\\partial \\mathrm{ID}}{\\partial \\dot q}\\frac{\\partial (F v)}{\\partial q}
    + M \\frac{\\partial \\ddot q}{\\partial q}\\Big)
    + \\frac{\\partial F^T}{\\partial q}\\,A^T\\lambda,

where Aᵀλ = ID - Eτ is the wheels' constraint force, ∂r/∂v = Fᵀ(∂ID/∂q' F + M ∂(F'v)/∂v)
and ∂v'/∂τ = K⁻¹ S. ∂ID/∂q, ∂ID/∂q' and M come from ``pin.computeRNEADerivatives``.

When the constraint is constant in the platform frame
(:attr:`~mm_dyn.constraints.PlatformConstraint.platform_frame_constant`: conventional,
omni and Swedish/mecanum wheels bolted to the platform body, URDF mimic rows), F
depends on the heading phi alone, F = F_k + cos(phi) F_c + sin(phi) F_s, so ∂F/∂q
has one non-zero slice ∂F/∂phi, and ∂²F/∂phi² is exact as well: the fast path here.
With casters F depends on the swivel angles too; the general chain rule with every
∂F/∂q_k and ∂²F/∂q_j∂q_k (exact, closed form) is in :mod:`mm_dyn.general_derivatives`.
The full model's derivatives with casters and steered wheels run on the platform-frame body
model instead, through the swivel and steering angles alone
(:mod:`mm_dyn.body_frame_general_derivatives`, compiled kernels where numba is installed).
:class:`DerivativesNotAvailableError` remains for a constraint neither path covers
and for callers that need the heading-only form (the Crocoddyl action models).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .body_frame_general_derivatives import frame_general_path
from .constraints import PlatformConstraint
from .dynamics import _spd_solve
from .exceptions import MmDynError, SingularConfigurationError
from .general_derivatives import forward_derivatives as _forward_general
from .general_derivatives import inverse_derivatives as _inverse_general

#: Wheel kinds whose contact constraint is constant in the platform frame (F = F(phi)).
HEADING_ONLY_WHEEL_KINDS: tuple[str, ...] = ("conventional", "omni", "swedish")


class DerivativesNotAvailableError(MmDynError, NotImplementedError):
    """The analytic derivatives do not cover this robot.

    Attributes:
        robot: The robot's name.
        reason: Why not.
    """

    def __init__(self, robot: str, reason: str) -> None:
        self.robot = robot
        self.reason = reason
        super().__init__(f"analytic dynamics derivatives are not available for robot {robot!r}: {reason}")


@dataclass  # not frozen: a frozen dataclass's __init__ costs a microsecond per call here
class ForwardDynamicsDerivatives:
    """v' = f(q, v, τ) of K v' = S τ + C and its partial derivatives, at one state.

    Attributes:
        vdot: v' ∈ R^{nv} [rad/s², m/s²].
        dvdot_dq: ∂v'/∂q ∈ R^{nv×n}.
        dvdot_dv: ∂v'/∂v ∈ R^{nv×nv} [1/s].
        dvdot_dtau: ∂v'/∂τ = K⁻¹ S ∈ R^{nv×nu}.
        K: Reduced inertia Fᵀ M F ∈ R^{nv×nv}.
    """

    vdot: np.ndarray
    dvdot_dq: np.ndarray
    dvdot_dv: np.ndarray
    dvdot_dtau: np.ndarray
    K: np.ndarray


@dataclass(frozen=True)
class InverseDynamicsDerivatives:
    """τ = g(q, v, v') with S τ = K v' - C and its partial derivatives, at one state.

    Attributes:
        tau: τ ∈ R^{nu} [N·m, N] (least-norm where nu > nv).
        dtau_dq: ∂τ/∂q ∈ R^{nu×n}.
        dtau_dv: ∂τ/∂v ∈ R^{nu×nv}.
        dtau_dvdot: ∂τ/∂v' = S⁺ K ∈ R^{nu×nv}.
    """

    tau: np.ndarray
    dtau_dq: np.ndarray
    dtau_dv: np.ndarray
    dtau_dvdot: np.ndarray


@dataclass(frozen=True)
class Linearization:
    """x' ≈ f(x₀, τ₀) + A (x - x₀) + B (τ - τ₀) for x = [q; v] (Eq. 12-13 linearised).

    Attributes:
        f: x' = [F v; v'] at (x₀, τ₀), shape (n+nv,).
        A: ∂f/∂x ∈ R^{(n+nv)×(n+nv)}, including ∂(F(q) v)/∂q.
        B: ∂f/∂τ ∈ R^{(n+nv)×nu}.
    """

    f: np.ndarray
    A: np.ndarray
    B: np.ndarray

    def __iter__(self):
        """Unpack as ``A, B = robot.linearize(q, v, tau)``."""
        return iter((self.A, self.B))


def _sym(M: np.ndarray) -> np.ndarray:
    """The symmetric matrix of which Pinocchio filled the upper triangle."""
    n = M.shape[0]
    il = _TRIL.get(n)
    if il is None:
        il = _TRIL[n] = np.tril_indices(n, -1)
    out = M.copy()
    out[il] = out.T[il]
    return out


_TRIL: dict[int, tuple[np.ndarray, np.ndarray]] = {}


class DerivativesMixin:
    """Analytic derivatives of :class:`~mm_dyn.MobileManipulator`'s reduced dynamics."""

    # -- building blocks ------------------------------------------------------------------------
    def _basis_parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(F_k, F_c, F_s) of F(phi) = F_k + cos(phi) F_c + sin(phi) F_s; raises for other F."""
        cons = self.constraint
        cached = getattr(self, "_F_parts", None)
        if cached is not None and cached[0] is cons:  # rebuilt by refresh(): checked again
            return cached[1]
        if not (isinstance(cons, PlatformConstraint) and cons.platform_frame_constant):
            casters = [c.swivel for c in getattr(cons, "casters", ())]
            raise DerivativesNotAvailableError(
                self.name,
                "F(q) depends on coordinates other than the heading phi"
                + (f" (caster swivel joints {casters})" if casters else "")
                + "; the heading-only form F = F_k + cos(phi) F_c + sin(phi) F_s needs a constraint that is "
                "constant in the platform frame (conventional, omni and Swedish wheels, mimic joints)",
            )
        self._F_parts = (cons, cons.heading_parts)
        return self._F_parts[1]

    def _general_basis(self) -> bool:
        """True where F depends on more than phi (casters): the general path of :mod:`mm_dyn.general_derivatives`."""
        cons = self.constraint
        if not isinstance(cons, PlatformConstraint) or cons.platform_frame_constant:
            return False
        return cons.caster_basis is not None

    def _variant_id_derivatives(self, qp: np.ndarray, qdot: np.ndarray, a: np.ndarray, variant: str):
        """(ID, ∂ID/∂q, ∂ID/∂q', M) of the variant's inverse dynamics at (q, q', q'').

        ID = M_var q'' + h_var(q, q') (gravity and friction included), see
        :meth:`~mm_dyn.MobileManipulator.variant_terms`. For the partial models the
        platform rows are the RNEA of (the platform-only model for ``"decoupled"``)
        at the platform's speeds and accelerations, the arm rows that at the arm's.
        """
        D = self._damping
        if variant == "full":
            dq, dv, M = pin.computeRNEADerivatives(self.model, self.data, qp, qdot, a)
            tau = self.data.tau + D * qdot
            dv = dv + np.diag(D)
            return tau, dq.copy(), dv, _sym(M)
        p = self._p_mask
        m = ~p
        if variant == "no_coupling":
            model_p, data_p = self.model, self.data
        else:
            model_p, data_p = self.platform_only_model, self._data0
        dq_p, dv_p, M_p = pin.computeRNEADerivatives(model_p, data_p, qp, np.where(p, qdot, 0.0), np.where(p, a, 0.0))
        tau = np.where(p, data_p.tau, 0.0)
        dq = np.where(p[:, None], dq_p, 0.0)
        dv = np.where(np.logical_and.outer(p, p), dv_p, 0.0)
        M = np.where(np.logical_and.outer(p, p), _sym(M_p), 0.0)
        qdot_m, a_m = np.where(m, qdot, 0.0), np.where(m, a, 0.0)
        dq_m, dv_m, M_m = pin.computeRNEADerivatives(self.model, self.data, qp, qdot_m, a_m)
        tau += np.where(m, self.data.tau, 0.0)
        dq += np.where(m[:, None], dq_m, 0.0)
        mm = np.logical_and.outer(m, m)
        dv += np.where(mm, dv_m, 0.0)
        M += np.where(mm, _sym(M_m), 0.0)
        return tau + D * qdot, dq, dv + np.diag(D), M

    def _kinematic_terms(self, q: np.ndarray, v: np.ndarray):
        """F, ∂F/∂phi, ∂²F/∂phi², q' = F v, phi' and F'v = (∂F/∂phi v) phi' at (q, v)."""
        Fk, Fc, Fs = self._basis_parts()
        c, s = math.cos(q[2]), math.sin(q[2])
        F = Fk + c * Fc + s * Fs
        dF = c * Fs - s * Fc
        d2F = -c * Fc - s * Fs
        qdot = F @ v
        phidot = qdot[2]
        dFv = dF @ v
        return F, dF, d2F, qdot, phidot, dFv

    def _partials(self, q, v, vdot, variant):
        """Shared partials of ID(q, F v, F v' + F'v) along (q, v) and the kinematic terms."""
        F, dF, d2F, qdot, phidot, dFv = self._kinematic_terms(q, v)
        a = F @ vdot + phidot * dFv
        tau_id, Jq, Jv, M = self._variant_id_derivatives(self._to_pin(q), qdot, a, variant)
        # d/dphi of q' = F v, and of q'' = F v' + (dF v) phi' (with phi' = F[2] v)
        dqdot_dphi = dFv
        da_dphi = dF @ vdot + phidot * (d2F @ v) + (dF[2] @ v) * dFv
        # ∂ID(q, F v, a(q, v))/∂q and /∂v
        dID_dq = Jq.copy()
        dID_dq[:, 2] += Jv @ dqdot_dphi + M @ da_dphi
        da_dv = phidot * dF + np.outer(dFv, F[2])
        dID_dv = Jv @ F + M @ da_dv
        return F, dF, tau_id, dID_dq, dID_dv, M

    # -- public API --------------------------------------------------------------------------------
    def forward_dynamics_derivatives(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, model: str = "full"
    ) -> ForwardDynamicsDerivatives:
        """v' of K v' = S τ + C (Eq. 11) and ∂v'/∂q, ∂v'/∂v, ∂v'/∂τ, analytically.

        Args:
            q: Minimal coordinates, shape (n,).
            v: Reduced velocity, shape (nv,).
            tau: Inputs, shape (nu,) [N·m, N].
            model: ``"full"``, ``"no_coupling"`` or ``"decoupled"``.

        Returns:
            The :class:`ForwardDynamicsDerivatives`.

        Raises:
            DerivativesNotAvailableError: F(q) is of a form neither path covers.
            ShapeError, NonFiniteError: an argument of the wrong shape, or with NaN or inf.
            SingularConfigurationError: K = Fᵀ M F is not positive definite at q.
            ModelVariantError: an unknown ``model``.
        """
        if not self._plain_arrays(q, v, tau):
            q = self._check_q(q)
            v = self._check_v(v)
            tau = self._check_tau(tau)
        try:
            if model == "full" and self._fast_derivatives:
                out = self._fd_derivatives_full(q, v, tau)
            elif model == "full" and (path := frame_general_path(self)) is not None:
                # F(q) of the swivel or steering angles: the platform-frame path of
                # mm_dyn.body_frame_general_derivatives, which checks v' itself (naming a NaN or inf
                # argument; the reduced form where M_b is singular)
                return ForwardDynamicsDerivatives(*path.derivatives(q, v, tau))
            else:
                variant = self._check_variant(model)
                if self._general_basis():
                    return ForwardDynamicsDerivatives(*_forward_general(self, q, v, tau, variant)[:5])
                self._basis_parts()
                out = self._fd_derivatives(q, v, tau, variant)
        except (ValueError, SingularConfigurationError):
            # math.cos(inf), or a NaN steering angle taken for a singular A_d: name the argument
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
            raise
        if not math.isfinite(out.vdot.dot(out.vdot)):
            # NaN/inf in an input reach v' (every coordinate enters the dynamics): name the argument.
            # With finite arguments, the body-frame solves in C++ return NaN where the body model's
            # M_b is singular (massless wheels, say) though K = Fᵀ M F need not be: the reduced form
            # then gives the derivatives, or its Cholesky names a singular K (as forward_dynamics).
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
            if model == "full" and self._fast_derivatives:
                out = self._fd_derivatives_reduced(q, v, tau, "full")
        return out

    def _fd_derivatives(self, q, v, tau, variant) -> ForwardDynamicsDerivatives:
        if variant == "full":
            return self._fd_derivatives_full(q, v, tau)
        return self._fd_derivatives_reduced(q, v, tau, variant)

    def _fd_derivatives_reduced(self, q, v, tau, variant) -> ForwardDynamicsDerivatives:
        """The derivatives by the reduced form r(q, v, v', τ) = 0 of the module doc (any variant)."""
        vdot = self._reduced(q, v, variant).forward(tau)
        F, dF, tau_id, dID_dq, dID_dv, M = self._partials(q, v, vdot, variant)
        E = self._E_rows
        f_c = tau_id.copy()
        f_c[E] -= tau  # the constraint force Aᵀλ = ID - E τ
        dr_dq = F.T @ dID_dq
        dr_dq[:, 2] += dF.T @ f_c
        dr_dv = F.T @ dID_dv
        S = F[E].T
        K = F.T @ M @ F
        K = 0.5 * (K + K.T)
        rhs = np.hstack([dr_dq, dr_dv, S])
        sol = _spd_solve(K, rhs)
        n, nv = self.n, self.nv
        return ForwardDynamicsDerivatives(vdot, -sol[:, :n], -sol[:, n : n + nv], sol[:, n + nv :], K)

    def inverse_dynamics_derivatives(
        self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray, model: str = "full"
    ) -> InverseDynamicsDerivatives:
        """τ with S τ = K v' - C and ∂τ/∂q, ∂τ/∂v, ∂τ/∂v', analytically.

        τ = S⁺ Fᵀ ID(q, F v, F v' + F'v); where S = Fᵀ E ∈ R^{nv×nu} depends on phi
        (an omnidirectional platform: wheel torques), ∂S/∂phi enters by the
        derivative of the (least-norm) solution.

        Raises:
            DerivativesNotAvailableError: F(q) is of a form neither path covers.
            InvalidArgumentError: the inputs cannot produce v' (under-actuated platform).
        """
        q = self._check_q(q)
        v = self._check_v(v)
        vdot = self._check_v(vdot, "vdot")
        variant = self._check_variant(model)
        if self._general_basis():
            return InverseDynamicsDerivatives(*_inverse_general(self, q, v, vdot, variant))
        self._basis_parts()
        tau = self._reduced(q, v, variant).inverse(vdot)
        F, dF, tau_id, dID_dq, dID_dv, M = self._partials(q, v, vdot, variant)
        E = self._E_rows
        S = F[E].T
        dS = dF[E].T
        b = F.T @ tau_id
        db_dq = F.T @ dID_dq
        db_dq[:, 2] += dF.T @ tau_id
        S_pinv = np.linalg.pinv(S)
        dtau_dq = S_pinv @ db_dq
        col = -S_pinv @ (dS @ tau)
        if S.shape[1] > S.shape[0]:  # least-norm solution: d(S⁺) has a null-space part
            col += (np.eye(S.shape[1]) - S_pinv @ S) @ (dS.T @ np.linalg.solve(S @ S.T, b))
        dtau_dq[:, 2] += col
        K = F.T @ M @ F
        return InverseDynamicsDerivatives(tau, dtau_dq, S_pinv @ (F.T @ dID_dv), S_pinv @ K)

    def linearize(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, model: str = "full") -> Linearization:
        """A = ∂f/∂x and B = ∂f/∂τ of x' = f(x, τ) = [F(q) v; v'(q, v, τ)], x = [q; v].

        The q' rows hold ∂(F(q) v)/∂q = (∂F/∂phi v) e_phiᵀ and F(q) (with casters
        ∂(F(q) v)/∂q = [∂F/∂q_k v]_k over the heading and the swivel angles).
        ``A, B = robot.linearize(q, v, tau)`` unpacks the two matrices.
        """
        if self._general_basis():
            return self._linearize_general(q, v, tau, model)
        d = self.forward_dynamics_derivatives(q, v, tau, model)
        q = self._check_q(q)
        v = self._check_v(v)
        F, _, _, qdot, _, dFv = self._kinematic_terms(q, v)
        n, nv = self.n, self.nv
        A = np.zeros((n + nv, n + nv))
        A[:n, 2] = dFv
        A[:n, n:] = F
        A[n:, :n] = d.dvdot_dq
        A[n:, n:] = d.dvdot_dv
        B = np.zeros((n + nv, self.nu))
        B[n:] = d.dvdot_dtau
        return Linearization(np.concatenate([qdot, d.vdot]), A, B)

    def _linearize_general(self, q, v, tau, model) -> Linearization:
        """:meth:`linearize` where F depends on more than phi: ∂(F v)/∂q = [∂F/∂q_k v]_k (casters)."""
        if not self._plain_arrays(q, v, tau):
            q = self._check_q(q)
            v = self._check_v(v)
            tau = self._check_tau(tau)
        try:
            vdot, dq, dv, dtau, _, kin = _forward_general(self, q, v, tau, self._check_variant(model))
        except (ValueError, SingularConfigurationError):  # math.cos(inf), a NaN steering angle: name it
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
            raise
        if not math.isfinite(vdot.dot(vdot)):  # NaN or inf in an argument: name it
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
        n, nv = self.n, self.nv
        A = np.zeros((n + nv, n + nv))
        A[:n, :n] = kin.P
        A[:n, n:] = kin.jet.F
        A[n:, :n] = dq
        A[n:, n:] = dv
        B = np.zeros((n + nv, self.nu))
        B[n:] = dtau
        return Linearization(np.concatenate([kin.qdot, vdot]), A, B)


__all__ = [
    "HEADING_ONLY_WHEEL_KINDS",
    "DerivativesMixin",
    "DerivativesNotAvailableError",
    "ForwardDynamicsDerivatives",
    "InverseDynamicsDerivatives",
    "Linearization",
]
