"""The full model's dynamics derivatives on the platform-frame body model (the fast paths).

:meth:`~mm_dyn.MobileManipulator.forward_dynamics_derivatives` of the full model, where
the wheel constraint is constant in the platform frame and there are no casters, works on
the body model of :mod:`mm_dyn.body_frame`: ν = Ñ μ with Ñ constant, and one Pinocchio
derivative call of that model gives ∂μ'/∂(q, μ, τ),

- on the folded-wheel tree (omnidirectional platforms): ``pin.computeABADerivatives``;
- otherwise ``pin.computeRNEADerivatives`` and the KKT form of -K⁻¹ Ñᵀ: on small trees
  without base rates in v from the KKT inverse Pinocchio's constrained solve factorised,
  on large ones with Pinocchio's M⁻¹, else one Cholesky solve with every right-hand side;

then the chain rule through μ = P(phi)ᵀ v where v holds the base rates. The reduced form
of :mod:`mm_dyn.derivatives` is the reference (tested equal, and against finite differences).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .derivatives import ForwardDynamicsDerivatives
from .dynamics import _spd_solve_in_place


class BodyFrameDerivativesMixin:
    """The body-frame fast paths of :class:`~mm_dyn.derivatives.DerivativesMixin`'s full-model derivatives."""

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
        tau_b = self._body_forces(nu, tau)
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

    def _products_with_N(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(D Ñ, Ñᵀ D Ñ, Ñᵀ E) at β = 0, kept in ``_constant_products``.

        Constant where Ñ is (no casters). The first two depend on the damping D, so the
        damping setter drops the cache; Ñᵀ E does not, and is recomputed with them (one
        small product).
        """
        products = self._constant_products
        if products is None:
            N0 = self._body.N0
            DN = self._damping[:, None] * N0
            products = self._constant_products = (DN, self._body.N0T.dot(DN), -self._body.N0T.dot(self._neg_E))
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
        _, NtDN, NtE = self._products_with_N()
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


__all__ = ["BodyFrameDerivativesMixin"]
