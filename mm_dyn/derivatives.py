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
:class:`DerivativesNotAvailableError` remains for a constraint neither path covers
and for callers that need the heading-only form (the Crocoddyl action models).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .constraints import PlatformConstraint
from .dynamics import _spd_solve, _spd_solve_in_place
from .exceptions import MmDynError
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
        """
        fast = self._plain_arrays(q, v, tau)
        if not fast:
            q = self._check_q(q)
            v = self._check_v(v)
            tau = self._check_tau(tau)
        if model == "full" and self._fast_derivatives:
            out = self._fd_derivatives_full(q, v, tau)
        else:
            variant = self._check_variant(model)
            if self._general_basis():
                return ForwardDynamicsDerivatives(*_forward_general(self, q, v, tau, variant)[:5])
            self._basis_parts()
            out = self._fd_derivatives(q, v, tau, variant)
        if not math.isfinite(out.vdot.dot(out.vdot)):
            # NaN/inf in an input reach v' (every coordinate enters the dynamics): name the argument;
            # with finite arguments, the reduced form's Cholesky names a singular K = Fᵀ M F (the KKT
            # solves in C++ return NaN there instead)
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
            if model == "full" and self._fast_derivatives:
                self._reduced(q, v, "full").forward(tau)
        return out

    def _fd_derivatives(self, q, v, tau, variant) -> ForwardDynamicsDerivatives:
        if variant == "full":
            return self._fd_derivatives_full(q, v, tau)
        else:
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

    def _fd_derivatives_full(self, q, v, tau) -> ForwardDynamicsDerivatives:
        """:meth:`_fd_derivatives` of the full model, on the platform-frame body model.

        With ν = Ñ μ and ν' = Ñ μ' from the KKT solve (:mod:`mm_dyn.body_frame`; Ñ
        constant without casters), the reduced dynamics are Ñᵀ(ID_b(q_b, ν, ν') + D ν - τ_b) = 0,
        and one ``pin.computeRNEADerivatives`` of the body model gives, with K = Ñᵀ M_b Ñ,

            ∂μ'/∂q_b = -K⁻¹ Ñᵀ (∂ID_b/∂q_b - ∂τ_b/∂q_b),  ∂μ'/∂μ = -K⁻¹ Ñᵀ (∂ID_b/∂ν + D) Ñ,
            ∂μ'/∂τ = K⁻¹ Ñᵀ ∂τ_b/∂τ,

        or equally (on large trees, where it is cheaper) the independent rows of the KKT form
        -P M_b⁻¹ (…), P = I - M_b⁻¹Aᵀ(A M_b⁻¹ Aᵀ)⁻¹A, with the same right-hand sides.

        q_b's tangent holds the base displacement in the platform frame: ∂/∂(x, y) =
        ∂/∂(x_b, y_b) Rᵀ(phi), ∂/∂phi = ∂/∂θ_b, and the joints as in q. Where v holds the
        base rates, μ = P(phi)ᵀ v and v' = P μ' + phi' P' μ add the chain rule through P.
        """
        body = self._body
        if self._plain and body.folded is None and body._blocks is None:
            return self._kkt_derivatives(q, v, tau)
        c, s = math.cos(q[2]), math.sin(q[2])
        if body.folded is not None:
            dq_, dmu, dtau, K, mudot = self._folded_derivatives(q, v, tau, c, s)
            return self._with_base_rates(q, v, c, s, dq_, dmu, dtau, K, mudot)
        _, nu, nudot = self._nudot(q, v, tau, c, s)
        N = body.N0
        qb = body.qb  # q_b at (q, c, s): BodyFrameDynamics.acceleration (the KKT solve in _nudot) wrote it
        dq, dnu, M = pin.computeRNEADerivatives(body.model, body.data, qb, nu, nudot)  # views of data
        n, nv, nu_ = self.n, self.nv, self.nu
        blocks = body._blocks  # Ñ = (Ñ_d; I) on large trees: products by blocks, fewer flops
        if blocks is None:
            K = body.N0T.dot(M.dot(N))
            dnuN = dnu.dot(N)
        else:
            ind, dep, N_dep = blocks
            MN = M[:, ind] + M[:, dep].dot(N_dep)
            K = MN[ind] + N_dep.T.dot(MN[dep])
            dnuN = dnu[:, ind] + dnu[:, dep].dot(N_dep)
        if self._has_friction:
            dnuN += self._products_with_N()[0]  # D Ñ
        # X = [∂ID_b/∂q_b, (∂ID_b/∂ν + D) Ñ, -∂τ_b/∂τ] - ∂τ_b/∂phi e_phiᵀ, in ν coordinates. q_b's base
        # columns need no turn to the world frame: ∂ID/∂(x_b, y_b) is zero (the dynamics do not depend
        # on where the platform is, in uniform gravity).
        if self._base_inputs:
            # τ_b[:2] = Rᵀ(phi) (F_x, F_y): ∂τ_b/∂τ turns with phi, and ∂τ_b/∂phi = (τ_b[1], -τ_b[0])
            negE = np.zeros((n, nu_))
            negE[self._E_rows, np.arange(nu_)] = -1.0
            negE[:2] = np.array(((c, s), (-s, c))).dot(negE[:2])
            X = np.concatenate((dq, dnuN, negE), axis=1)
            fx, fy = tau[0], tau[1]
            X[0, 2] -= -s * fx + c * fy
            X[1, 2] -= -c * fx - s * fy
        elif blocks is None:
            # -K⁻¹ Ñᵀ X: one Cholesky solve with every right-hand side, in place. The right-hand
            # side -Ñᵀ X = [-Ñᵀ ∂ID_b/∂q_b, -Ñᵀ(∂ID_b/∂ν + D)Ñ, Ñᵀ E] is written transposed into a
            # C-ordered buffer, whose transpose is the Fortran-ordered array LAPACK solves in place
            # (no concatenation, no copy); its last block is constant.
            rhs_t = np.empty((n + nv + nu_, nv))
            dq.T.dot(body.neg_N0, out=rhs_t[:n])
            dnuN.T.dot(body.neg_N0, out=rhs_t[n : n + nv])
            rhs_t[n + nv :] = self._products_with_N()[3]
            sol = rhs_t.T
            _spd_solve_in_place(K, sol)
            dq_, dmu, dtau = sol[:, :n], sol[:, n : n + nv], sol[:, n + nv :]
            return self._with_base_rates(q, v, c, s, dq_, dmu, dtau, K, nudot[body.independent])
        else:
            X = np.concatenate((dq, dnuN, self._neg_E), axis=1)
        if blocks is None:
            # -K⁻¹ Ñᵀ X: one Cholesky solve with every right-hand side, in place in Fortran order
            sol = X.T.dot(body.neg_N0).T
            _spd_solve_in_place(K, sol)
        else:
            # -(P M⁻¹ X)_i, P = I - M⁻¹Aᵀ (A M⁻¹ Aᵀ)⁻¹ A: one product with M⁻¹ (Pinocchio's, O(n²)) and
            # a (n - nv)-square solve, where K⁻¹'s triangular solves with n + nv + nu columns cost more
            Minv = pin.computeMinverse(body.model, body.data, qb)
            A = body.A
            Y = Minv.dot(X)
            MinvAT = Minv.dot(A.T)
            sol = MinvAT[ind].dot(np.linalg.solve(A.dot(MinvAT), A.dot(Y)))
            sol -= Y[ind]
        dq_, dmu, dtau = sol[:, :n], sol[:, n : n + nv], sol[:, n + nv :]
        return self._with_base_rates(q, v, c, s, dq_, dmu, dtau, K, nudot[body.independent])

    def _kkt_derivatives(self, q, v, tau) -> ForwardDynamicsDerivatives:
        """:meth:`_fd_derivatives_full` on small trees where v holds no base rates and τ no base forces.

        The rows of -K⁻¹ Ñᵀ are those of the KKT form: K⁻¹ Ñᵀ = (P M_b⁻¹)_i, the independent
        rows of the top-left block of [[M_b, Aᵀ], [A, 0]]⁻¹, which
        ``pin.getKKTContactDynamicMatrixInverse`` forms from the factorisation of the KKT
        solve that gave ν' (no second factorisation). So, with X as in
        :meth:`_fd_derivatives_full` and its input block -E,

            ∂μ'/∂q_b = -(P M_b⁻¹)_i ∂ID_b/∂q_b,  ∂μ'/∂μ = -(P M_b⁻¹)_i (∂ID_b/∂ν + D) Ñ,
            ∂μ'/∂τ = (P M_b⁻¹)_i E,

        and μ = v, v' = μ' here. Inlined, because the optimisers call it per node and iteration.
        """
        body = self._body
        c, s = math.cos(q[2]), math.sin(q[2])
        N = body.N0
        nu = N.dot(v)
        if self._has_friction:
            tau_b = self._neg_damping * nu
            tau_b[self._E_slice] += tau
        else:
            tau_b = self._tau_b  # only its input rows are ever written: zero elsewhere
            tau_b[self._E_slice] = tau
        nudot = body.acceleration(q, c, s, nu, tau_b)  # the KKT solve; it also writes q_b
        model, data = body.model, body.data
        ind = body.independent
        # before the RNEA derivatives below, which overwrite the data of the KKT solve's factorisation
        kkt_inv = pin.getKKTContactDynamicMatrixInverse(model, data, body.A)
        dq, dnu, M = pin.computeRNEADerivatives(model, data, body.qb, nu, nudot)  # views of data
        rows = kkt_inv[ind, : self.n]  # (P M_b⁻¹)_i
        neg_rows = np.negative(rows)
        dnuN = dnu.dot(N)
        if self._has_friction:
            dnuN += self._products_with_N()[0]  # D Ñ
        return ForwardDynamicsDerivatives(
            nudot[ind], neg_rows.dot(dq), neg_rows.dot(dnuN), rows[:, self._E_slice], body.N0T.dot(M.dot(N))
        )

    def _products_with_N(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(D Ñ, Ñᵀ D Ñ, Ñᵀ E, (Ñᵀ E)ᵀ C-ordered) at β = 0, kept in ``_constant_products``.

        Constant where Ñ is (no casters). The first two depend on the damping D, so the
        damping setter drops the cache; Ñᵀ E does not, and is recomputed with them (one
        small product).
        """
        products = self._constant_products
        if products is None:
            N0 = self._body.N0
            DN = self._damping[:, None] * N0
            NtE = -self._body.N0T.dot(self._neg_E)
            products = self._constant_products = (DN, self._body.N0T.dot(DN), NtE, np.ascontiguousarray(NtE.T))
        return products

    def _folded_derivatives(self, q, v, tau, c, s):
        """(∂μ'/∂q, ∂μ'/∂μ, ∂μ'/∂τ, K, μ') by Pinocchio's ABA derivatives on the folded-wheel tree.

        μ' = ABA_f(q_f, μ, f) with f = Ñᵀ(E τ - D Ñ μ) (:mod:`mm_dyn.body_frame`), so
        ∂μ'/∂μ = ∂ABA_f/∂μ - M_f⁻¹ Ñᵀ D Ñ and ∂μ'/∂τ = M_f⁻¹ Ñᵀ E; q_f's tangent is (x_b, y_b,
        phi, the kept joints) and the wheel angles do not enter (axisymmetric wheels).
        """
        body = self._body
        mu, _, tau_b = self._body_inputs(q, v, tau, c, s)
        model, data = body.folded, body._fold_data
        qf = body.folded_configuration(q, c, s)
        f = body.N0T.dot(tau_b)
        ddq_dq, ddq_dv, Minv = pin.computeABADerivatives(model, data, qf, mu, f)  # views of data
        mudot = data.ddq.copy()  # Minv comes back whole (symmetric), data.M of crba below as its upper triangle
        dq_ = np.zeros((self.nv, self.n))
        dq_[:, body.kept] = ddq_dq
        dq_[:, :2] = 0.0  # x, y: the dynamics do not depend on where the platform is (as in the KKT path)
        dmu = ddq_dv.copy()
        _, NtDN, NtE, _ = self._products_with_N()
        if self._has_friction:
            dmu -= Minv.dot(NtDN)
        dtau = Minv.dot(NtE)
        K = pin.crba(model, data, qf).copy()
        lower = body._fold_lower
        K[lower] = K.T[lower]
        return dq_, dmu, dtau, K, mudot

    def _with_base_rates(self, q, v, c, s, dq_, dmu, dtau, K, mudot) -> ForwardDynamicsDerivatives:
        """The derivatives of μ' turned into those of v' where v holds the base rates (μ = Pᵀ v)."""
        if not self._base_in_v:
            return ForwardDynamicsDerivatives(mudot, dq_, dmu, dtau, K)
        # μ = Pᵀ v, v' = P μ' + w J v with P = R(phi) on the base block, J = P'Pᵀ = [[0, -1], [1, 0]], w = v[2]
        w = v[2]
        R = np.array(((c, -s), (s, c)))
        dq_[:, 2] += dmu[:, :2].dot(np.array((-s * v[0] + c * v[1], -c * v[0] - s * v[1])))  # ∂μ/∂phi = P'ᵀ v
        dmu[:, :2] = dmu[:, :2].dot(R.T)  # ∂μ'/∂v = ∂μ'/∂μ Pᵀ
        vdot = mudot.copy()
        vdot[:2] = R.dot(mudot[:2]) + w * np.array((-v[1], v[0]))
        for X in (dq_, dmu, dtau, K):
            X[:2] = R.dot(X[:2])
        K[:, :2] = K[:, :2].dot(R.T)  # K of v = P K_μ Pᵀ
        dq_[:2, 2] += np.array(((-s, -c), (c, -s))).dot(mudot[:2])  # P' μ'
        dmu[0, 1] -= w
        dmu[1, 0] += w
        dmu[0, 2] -= v[1]
        dmu[1, 2] += v[0]
        return ForwardDynamicsDerivatives(vdot, dq_, dmu, dtau, K)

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
        q = self._check_q(q)
        v = self._check_v(v)
        tau = self._check_tau(tau)
        vdot, dq, dv, dtau, _, kin = _forward_general(self, q, v, tau, self._check_variant(model))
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
