"""The full model's dynamics derivatives in the platform frame where Ñ depends on the swivel and steering angles.

With casters or steered wheels F(q) = T(phi) Ñ(β) P(phi)ᵀ (:mod:`mm_dyn.caster_basis`,
:mod:`mm_dyn.steering`). On the platform-frame body model (:mod:`mm_dyn.body_frame`) gravity is
vertical, so its inverse dynamics ID_b(q_b, ν, ν') (Pinocchio's RNEA) does not depend on x, y or
the heading, and Ñ depends on β alone. With μ = P(phi)ᵀ v, ν = Ñ(β) μ and
ν' = a = Ñ μ' + Ñ'μ, Ñ' = Σ_k T_k β'_k (T_k = ∂Ñ/∂β_k, β'_k = ν[β_k]), the reduced dynamics are

.. math::
    r(q, \\mu, \\mu', \\tau) = \\tilde N^T\\big(\\mathrm{ID}_b(q_b, \\nu, a) - \\tau_b(\\nu, \\tau)\\big) = 0,
    \\qquad \\tau_b = E\\tau - D\\nu.

With f = ID_b - τ_b (the constraint force), G = ∂ID_b/∂ν + D, P_β = [T_k μ]_k, Q = [T_k μ']_k
and H = [Σ_k ∂²Ñ/∂β_j∂β_k μ β'_k]_j, its partials at fixed μ are

.. math::
    \\frac{\\partial r}{\\partial q} = \\tilde N^T \\frac{\\partial \\mathrm{ID}_b}{\\partial q_b}
    + \\Big[T_j^T f + \\tilde N^T\\big(G P_\\beta + M_b (Q + H + P_\\beta P_\\beta[\\beta])\\big)\\Big]_{\\beta_j},

    \\frac{\\partial r}{\\partial \\mu} =
    \\tilde N^T\\big(G \\tilde N + M_b(\\tilde N' + P_\\beta \\tilde N[\\beta])\\big),

∂r/∂τ = -Ñᵀ E (τ holds no base forces with casters or steered wheels) and ∂r/∂μ' = K = Ñᵀ M_b Ñ,
so ∂μ'/∂x = -K⁻¹ ∂r/∂x (the implicit-function theorem), with one ``pin.computeRNEADerivatives``
of the body model. q_b's tangent holds the base displacement in the platform frame; the dynamics
do not depend on it, and the joint columns are those of q. Where v holds the base rates,
μ = Pᵀ v and v' = P μ' + P'μ add the chain rule through P
(:meth:`~mm_dyn.body_frame_derivatives.BodyFrameDerivativesMixin._with_base_rates`). The chain
rule on the full model (:func:`mm_dyn.general_derivatives.reference_forward_derivatives`) is the
reference (tested equal); it stays for the partial models.

:class:`FrameGeneralPath` holds the per-robot buffers; its glue runs as compiled kernels
(:mod:`mm_dyn.body_frame_general_kernels`, :mod:`mm_dyn.body_frame_general_solve`) where numba
is available, else as the NumPy code here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ._jit import KERNELS_AVAILABLE
from .body_frame_general_kernels import jet_kernel, work_views
from .body_frame_general_solve import frame_kinematics, solve
from .dynamics import _spd_solve_in_place


@dataclass
class FrameKinematics:
    """q' = F v, P = ∂(F v)/∂q and F at (q, v), for the linearisation's q' rows.

    Attributes:
        qdot: q' ∈ R^n.
        P: ∂(F(q) v)/∂q ∈ R^{n×n}.
        F: F(q) ∈ R^{n×nv}.
    """

    qdot: np.ndarray
    P: np.ndarray
    F: np.ndarray

    @property
    def jet(self):
        """Self: ``kin.jet.F`` as for :class:`~mm_dyn.general_derivatives.BasisJet`."""
        return self


class FrameGeneralPath:
    """The platform-frame derivatives of a robot whose Ñ depends on β (see the module docstring).

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator` (its body model, basis and inputs).

    Attributes:
        use_kernels: Whether the compiled kernels run (numba available); the NumPy code otherwise.
    """

    def __init__(self, robot) -> None:
        self.robot = robot
        cb = robot.constraint.caster_basis
        self.basis = cb
        self.idx = np.array(cb.configuration_indices, dtype=np.int64)
        self.use_kernels = KERNELS_AVAILABLE
        self._E_rows = np.asarray(robot._E_rows, dtype=np.int64)
        n, nv = robot.n, robot.nv
        self._n, self._nv = n, nv
        self._width = n + nv + robot.nu
        if self.use_kernels:
            # the jet kernel's constants, work array and its views (Ñ, ∂Ñ/∂β, H, ν, ν', A_body, q_b)
            self._jet, self._fc, self._ic, self._W, self._bufs = jet_kernel(cb)
            self._nu, self._acc, self._qb = self._bufs[3], self._bufs[4], self._bufs[6]
            self._model, self._data = robot._body.model, robot._body.data  # refresh() builds a new path
            self._sol_shape, self._K_shape, self._n_nv = (nv, self._width), (nv, nv), n + nv
            k = self._k = self._bufs[5].shape[0]
            self._sizes = np.array((n, nv, len(self.idx), k, robot.nu, *self.idx, *self._E_rows), dtype=np.int64)

    def __getstate__(self) -> dict:
        # the views of the work array W are rebuilt from the copy of W (a deep copy would make them arrays
        # of their own, which the jet kernel would no longer write)
        return {k: val for k, val in self.__dict__.items() if k not in ("_bufs", "_nu", "_acc", "_qb")}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        if self.use_kernels:
            self._bufs = work_views(self._W, self._n, self._nv, len(self.idx), self._k)
            self._nu, self._acc, self._qb = self._bufs[3], self._bufs[4], self._bufs[6]

    def derivatives(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray):
        """v' of the full model and its derivatives, at arguments of the right shapes.

        Args:
            q: Minimal coordinates, shape (n,).
            v: Reduced velocity, shape (nv,).
            tau: Inputs, shape (nu,) [N·m, N].

        Returns:
            (v', ∂v'/∂q, ∂v'/∂v, ∂v'/∂τ, K): shapes (nv,), (nv, n), (nv, nv), (nv, nu), (nv, nv).

        Raises:
            NonFiniteError: NaN or inf in an argument.
            SingularConfigurationError: A_d of a steered base, or K, is singular at q.
        """
        robot = self.robot
        vdot = robot._fd_full(q, v, tau)
        if not math.isfinite(vdot.dot(vdot)):
            # a NaN or inf argument (named here), or the body model's M_b singular (massless wheels, say)
            # though K = Ñᵀ M_b Ñ need not be: v' from the reduced form, as forward_dynamics does
            robot._check_q(q)
            robot._check_v(v)
            robot._check_tau(tau)
            vdot = robot._reduced(q, v, "full").forward(tau)
        base_in_v = robot._base_in_v
        if self.use_kernels and not base_in_v:  # μ = v: _kernels inline (the optimisers call it per node)
            if not self._jet(q, v, vdot, self._fc, self._ic, self._W) <= 1e12:
                self.basis._factor(self._bufs[5].copy(), q)  # raises the basis' named SingularConfigurationError
                sol, K = self._solve_numpy(q, v, vdot, tau)  # its exact check passed: the NumPy code, whole
                n, m = self._n, self._n_nv
                return vdot, sol[:, :n], sol[:, n:m], sol[:, m:], K
            data = self._data
            dq, dnu, M = pin.computeRNEADerivatives(self._model, data, self._qb, self._nu, self._acc)
            sol = np.empty(self._sol_shape)
            K = np.empty(self._K_shape)
            if solve(self._W, self._sizes, v, vdot, dq, dnu, M, data.tau, robot._damping, tau, sol, K):
                sol, K = self._solve_numpy(q, v, vdot, tau)  # K not positive definite: LAPACK decides, names it
            n, m = self._n, self._n_nv
            return vdot, sol[:, :n], sol[:, n:m], sol[:, m:], K
        if base_in_v:  # μ = Pᵀ v, μ' = Pᵀ(v' - P'μ) with P'μ = phi' J v
            c, s = math.cos(q[2]), math.sin(q[2])
            w = v[2]
            mu = v.copy()
            mu[0], mu[1] = c * v[0] + s * v[1], -s * v[0] + c * v[1]
            a0, a1 = vdot[0] + w * v[1], vdot[1] - w * v[0]
            mudot = vdot.copy()
            mudot[0], mudot[1] = c * a0 + s * a1, -s * a0 + c * a1
        else:
            mu, mudot = v, vdot
        sol, K = self._kernels(q, mu, mudot, tau) if self.use_kernels else self._solve_numpy(q, mu, mudot, tau)
        n, nv = self._n, self._nv
        dq_, dmu, dtau = sol[:, :n], sol[:, n : n + nv], sol[:, n + nv :]
        if not base_in_v:
            return mudot, dq_, dmu, dtau, K
        d = robot._with_base_rates(q, v, c, s, dq_.copy(), dmu.copy(), dtau.copy(), K, mudot)
        return d.vdot, d.dvdot_dq, d.dvdot_dv, d.dvdot_dtau, d.K

    def _kernels(self, q, mu, mudot, tau):
        """-K⁻¹ [∂r/∂q, ∂r/∂μ, ∂r/∂τ] and K by the compiled kernels and one Pinocchio call."""
        bufs = self._bufs
        if not self._jet(q, mu, mudot, self._fc, self._ic, self._W) <= 1e12:
            self.basis._factor(bufs[5].copy(), q)  # raises the basis' named SingularConfigurationError
            return self._solve_numpy(q, mu, mudot, tau)  # its exact check passed: the NumPy code, whole
        data = self._data
        dq, dnu, M = pin.computeRNEADerivatives(self._model, data, self._qb, self._nu, self._acc)
        sol = np.empty(self._sol_shape)
        K = np.empty(self._K_shape)
        if solve(self._W, self._sizes, mu, mudot, dq, dnu, M, data.tau, self.robot._damping, tau, sol, K):
            return self._solve_numpy(q, mu, mudot, tau)  # K not positive definite: LAPACK decides, and names it
        return sol, K

    # -- the NumPy path (the reference of the kernels) ------------------------------------------
    def _solve_numpy(self, q, mu, mudot, tau):
        """-K⁻¹ [∂r/∂q, ∂r/∂μ, ∂r/∂τ] of the module docstring and K (NumPy)."""
        N, dN, d2N, _ = self.basis.stacked_jet(q)
        body = self.robot._body
        qb = body.body_configuration(q, math.cos(q[2]), math.sin(q[2]))
        D = self.robot._damping
        idx = self.idx
        nu = N.dot(mu)
        bd = nu[idx]
        Ndot = np.tensordot(bd, dN, axes=1)
        a = N.dot(mudot) + Ndot.dot(mu)
        dq, dnu, M = pin.computeRNEADerivatives(body.model, body.data, qb, nu, a)
        M = np.triu(M) + np.triu(M, 1).T
        f = body.data.tau + D * nu  # ID_b - τ_b
        f[self._E_rows] -= tau
        G = dnu + np.diag(D)
        Pb = dN.dot(mu).T  # [T_k μ]_k, (n, p)
        Q = dN.dot(mudot).T
        H = np.tensordot(d2N.dot(mu), bd, axes=([1], [0])).T  # [Σ_k ∂²Ñ/∂β_j∂β_k μ β'_k]_j
        da_db = Q + H + Pb.dot(Pb[idx])
        NT = N.T
        dr_dq = NT.dot(dq)
        dr_dq[:, idx] += np.einsum("knv,n->vk", dN, f)  # T_jᵀ f
        dr_dq[:, idx] += NT.dot(G.dot(Pb) + M.dot(da_db))
        dr_dmu = NT.dot(G.dot(N) + M.dot(Ndot + Pb.dot(N[idx])))
        dr_dtau = -NT[:, self._E_rows]
        K = NT.dot(M.dot(N))
        K = 0.5 * (K + K.T)
        sol = np.asfortranarray(-np.hstack((dr_dq, dr_dmu, dr_dtau)))
        _spd_solve_in_place(K, sol)
        return sol, K

    def derivatives_and_kinematics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray):
        """:meth:`derivatives`, then the :class:`FrameKinematics` at the same (q, v) (its Ñ reused)."""
        out = self.derivatives(q, v, tau)
        if not self.use_kernels:
            return (*out, self.kinematics(q, v))
        n = self._n
        kin = FrameKinematics(np.empty(n), np.empty((n, n)), np.empty((n, self._nv)))
        bufs = self._bufs  # the jet kernel's Ñ and ∂Ñ/∂β at q
        frame_kinematics(q, v, bufs[0], bufs[1], self.idx, self.robot._base_in_v, kin.qdot, kin.P, kin.F)
        return (*out, kin)

    def kinematics(self, q: np.ndarray, v: np.ndarray, N=None, dN=None) -> FrameKinematics:
        """The :class:`FrameKinematics` at (q, v): F = T Ñ Pᵀ, q' = T ν and ∂(F v)/∂q.

        ``N``, ``dN``: Ñ(β) and ∂Ñ/∂β at q where the caller has them (else from the basis).
        """
        robot = self.robot
        c, s = math.cos(q[2]), math.sin(q[2])
        if N is None:
            N, dN, _, _ = self.basis.stacked_jet(q, second=False)
        mu = v.copy()
        base_in_v = robot._base_in_v
        if base_in_v:
            mu[0], mu[1] = c * v[0] + s * v[1], -s * v[0] + c * v[1]
        nu = N.dot(mu)
        n = robot.n
        R = np.array(((c, -s), (s, c)))
        qdot = nu.copy()
        qdot[:2] = R.dot(nu[:2])
        P = np.zeros((n, n))
        cols = dN.dot(mu).T  # T_k μ, then turned to the world frame
        cols[:2] = R.dot(cols[:2])
        P[:, self.idx] = cols
        dnu = np.zeros(n)  # ∂ν/∂phi = Ñ ∂μ/∂phi, ∂μ/∂phi = (μ_1, -μ_0, 0, ...) where v holds the base rates
        if base_in_v:
            dnu = N[:, :2].dot(np.array((mu[1], -mu[0])))
        col = dnu.copy()
        col[:2] = R.dot(dnu[:2]) + np.array((-s * nu[0] - c * nu[1], c * nu[0] - s * nu[1]))
        P[:, 2] += col
        F = N.copy()
        F[:2] = R.dot(N[:2])
        if base_in_v:
            F[:, :2] = F[:, :2].dot(R.T)
        return FrameKinematics(qdot, P, F)


def frame_general_path(robot) -> FrameGeneralPath | None:
    """The robot's :class:`FrameGeneralPath` (built once), or ``None`` where it does not apply.

    It applies where Ñ depends on the swivel or steering angles and the full model's forward
    dynamics run on the body model (``robot._fast``); τ holds no base forces there (casters and
    steered wheels move the base).
    """
    cached = robot.__dict__.get("_frame_general_path")
    if cached is not None and cached[0] is robot._body:  # refresh() builds a new body model: checked again
        return cached[1]
    cons = robot.constraint
    ok = (
        robot._fast
        and not robot._base_inputs
        and getattr(cons, "caster_basis", None) is not None
        and not getattr(cons, "platform_frame_constant", False)
    )
    path = FrameGeneralPath(robot) if ok else None
    robot._frame_general_path = (robot._body, path)
    return path


__all__ = ["FrameGeneralPath", "FrameKinematics", "frame_general_path"]
