"""Full-state dynamics in minimal coordinates, its platform/arm partition and the reduced model.

Unconstrained dynamics of the whole tree (Pinocchio CRBA/RNEA), with the
wheels' constraint forces A(q)ᵀλ:

.. math:: M(q)\\ddot q + C(q,\\dot q)\\dot q + g(q) + D\\dot q = E\\tau + A^T(q)\\lambda

partitioned into platform coordinates q_p = (x, y, phi, wheel angles) and arm
coordinates q_m (Eq. 9a,b):

.. math::
    M = \\begin{bmatrix} M_p & D_p \\\\ D_m & M_m \\end{bmatrix},\\quad
    C\\dot q = \\begin{bmatrix} C_p \\\\ C_m \\end{bmatrix},\\quad
    C_p = C_{p1}(\\dot q_p) + C_{p2}, \\ C_m = C_{m1}(\\dot q_m) + C_{m2}

where C_p1 (C_m1) is the velocity term with the arm's (platform's) speeds set to
zero and C_p2, C_m2 the velocity coupling. With q' = F(q) v and
q'' = F v' + F'v, premultiplying by Fᵀ removes λ (Eq. 11-13):

.. math::
    K(q)\\,\\dot v = S(q)\\,\\tau + C(q, v),\\quad K = F^T M F,\\quad S = F^T E,
    \\quad C = -F^T\\,(M \\dot F v + C\\dot q + g + D\\dot q)

and the state-space form x' = a(x) + B(x) τ with x = [q; v] (Eq. 12-13):
a = [F v; K⁻¹C], B = [0; K⁻¹S].

Model variants (``model=`` everywhere):

- ``"full"``: everything above;
- ``"no_coupling"``: D_p, D_m, C_p2 and C_m2 dropped;
- ``"decoupled"``: as ``"no_coupling"``, and the platform block (M_p, C_p1, its
  gravity) computed as if the platform carried no arm.

``forward_dynamics`` of the full model solves the same dynamics another way, as
Pinocchio's KKT system on a platform-frame copy of the tree (:mod:`mm_dyn.body_frame`);
``reduced_dynamics`` keeps the K, S, C of Eq. (11) for every variant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv

from ._validation import as_vector
from .body_frame import BodyFrameDynamics, _as_slice, body_frame_model
from .body_frame_path import BodyFrameMixin
from .exceptions import InvalidArgumentError, SingularConfigurationError

MODEL_VARIANTS: tuple[str, ...] = ("decoupled", "full", "no_coupling")
_F64 = np.dtype(np.float64)


@dataclass(frozen=True)
class PartitionedDynamics:
    """Platform, arm and interaction blocks of the dynamics at (q, q') (Eq. 9a,b).

    Index sets are :attr:`~mm_dyn.MobileManipulator.platform_indices` (p) and
    :attr:`~mm_dyn.MobileManipulator.arm_indices` (m). Forces in [N] or [N·m].

    Attributes:
        M_p: Platform inertia, shape (n_p, n_p).
        D_p: Arm-to-platform inertia coupling, shape (n_p, n_m).
        D_m: Platform-to-arm inertia coupling, shape (n_m, n_p) (= D_pᵀ).
        M_m: Arm inertia, shape (n_m, n_m).
        C_p: Platform velocity term (Coriolis and centrifugal), shape (n_p,).
        C_m: Arm velocity term, shape (n_m,).
        C_p1: C_p with the arm at rest (q'_m = 0).
        C_p2: C_p - C_p1, the velocity coupling.
        C_m1: C_m with the platform at rest (q'_p = 0).
        C_m2: C_m - C_m1, the velocity coupling.
        g_p: Gravity on the platform coordinates.
        g_m: Gravity on the arm coordinates.
        friction_p: Viscous friction D q' on the platform coordinates.
        friction_m: Viscous friction on the arm coordinates.
    """

    M_p: np.ndarray
    D_p: np.ndarray
    D_m: np.ndarray
    M_m: np.ndarray
    C_p: np.ndarray
    C_m: np.ndarray
    C_p1: np.ndarray
    C_p2: np.ndarray
    C_m1: np.ndarray
    C_m2: np.ndarray
    g_p: np.ndarray
    g_m: np.ndarray
    friction_p: np.ndarray
    friction_m: np.ndarray


@dataclass(frozen=True)
class ReducedDynamics:
    """The reduced dynamics K v' = S τ + C at one state (Eq. 11-13), for one model variant.

    Attributes:
        variant: ``"full"``, ``"no_coupling"`` or ``"decoupled"``.
        q: Minimal coordinates, shape (n,).
        v: Reduced velocity, shape (nv,).
        qdot: q' = F v, shape (n,).
        F: Null-space basis F(q), shape (n, nv).
        Fdot_v: Drift F'(q, v) v, shape (n,) [rad/s² or m/s²].
        M: Mass matrix of the variant, shape (n, n).
        h: Velocity, gravity and friction terms of the variant, shape (n,).
        K: Reduced inertia Fᵀ M F, shape (nv, nv), symmetric positive definite.
        S: Reduced input matrix Fᵀ E, shape (nv, nu).
        C: Reduced bias -Fᵀ(M F'v + h), shape (nv,).
    """

    variant: str
    q: np.ndarray
    v: np.ndarray
    qdot: np.ndarray
    F: np.ndarray
    Fdot_v: np.ndarray
    M: np.ndarray
    h: np.ndarray
    K: np.ndarray
    S: np.ndarray
    C: np.ndarray

    def forward(self, tau: np.ndarray) -> np.ndarray:
        """v' = K⁻¹ (S τ + C) ∈ R^{nv}."""
        tau = as_vector("tau", tau, self.S.shape[1])
        return _spd_solve(self.K, self.S @ tau + self.C)

    def inverse(self, vdot: np.ndarray) -> np.ndarray:
        """τ with S τ = K v' - C (least-norm where S has more columns than rows) ∈ R^{nu}."""
        vdot = as_vector("vdot", vdot, self.K.shape[0])
        return _solve_inputs(self.S, self.K @ vdot - self.C)

    def qddot(self, vdot: np.ndarray) -> np.ndarray:
        """q'' = F v' + F'v ∈ R^n."""
        return self.F @ vdot + self.Fdot_v


def _spd_solve(K: np.ndarray, b: np.ndarray) -> np.ndarray:
    _, x, info = dposv(K, b)
    if info != 0:
        raise SingularConfigurationError(
            "the reduced inertia K = Fᵀ M F",
            np.linalg.cond(K),
            "K must be positive definite; check link masses and the wheel geometry",
        )
    return x


def _spd_solve_in_place(K: np.ndarray, b: np.ndarray) -> None:
    """b ← K⁻¹ b for a symmetric positive definite K and a Fortran-ordered b (no copy of b)."""
    # K is symmetric: its transpose is the Fortran-ordered view LAPACK takes without a copy
    _, _, info = dposv(K.T, b, overwrite_a=False, overwrite_b=True)
    if info != 0:
        _spd_solve(K, b)  # raises the named error


def _solve_inputs(S: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    if S.shape[0] == S.shape[1]:
        try:
            return np.linalg.solve(S, rhs)
        except np.linalg.LinAlgError:
            pass  # rank-deficient square S (a passive joint beside over-actuated wheels): least norm below
    tau, *_ = np.linalg.lstsq(S, rhs, rcond=None)
    res = S @ tau - rhs
    if np.abs(res).max(initial=0.0) > 1e-8 * max(1.0, np.abs(rhs).max()):
        raise InvalidArgumentError(
            "vdot", rhs, "an acceleration the inputs can produce (the platform is under-actuated)"
        )
    return tau


class DynamicsMixin(BodyFrameMixin):
    """Dynamics methods of :class:`~mm_dyn.MobileManipulator`."""

    def _setup_dynamics(self) -> None:
        m = self.model
        self._zeros_n = np.zeros(self.n)
        self._p = self.platform_indices
        self._m = self.arm_indices
        self._p_mask = np.zeros(self.n, dtype=bool)
        self._p_mask[self._p] = True
        # the platform-platform and arm-arm blocks of an n×n matrix (model variants, per call)
        self._pp_mask = np.logical_and.outer(self._p_mask, self._p_mask)
        self._mm_mask = np.logical_and.outer(~self._p_mask, ~self._p_mask)
        # Platform as if it carried no arm: every body moved by an arm joint is massless.
        arm_joints = {self._joint_of_index[i] for i in self.arm_indices}
        model0 = m.copy()
        for jid in range(1, m.njoints):
            if jid in arm_joints or any(s in arm_joints for s in m.supports[jid]):
                model0.inertias[jid] = pin.Inertia.Zero()
        self.platform_only_model = model0
        self._data0 = model0.createData()
        self._E_rows = self.input_indices
        # Fast path of the full model (mm_dyn.body_frame): the body model's KKT solve, with
        # nu = Ñ(β) mu and mu = v with its base part (if any) rotated into the platform frame.
        # The other variants take the general path (_reduced).
        self._fast = True
        self._steered_body = None  # a steered base's KKT solve (mm_dyn.body_frame_steered), set by the robot
        self._base_in_v = self.platform.independent == "base"
        self._base_inputs = bool(len(self._E_rows)) and self._E_rows[0] == 0
        cons = self.constraint
        casters = cons.caster_basis.casters if cons.caster_basis is not None else ()
        self._body = BodyFrameDynamics(
            body_frame_model(m),
            cons.basis_at(np.zeros(self.n)),
            cons.independent_indices,
            cons.dependent_indices,
            casters,
            self._E_rows,
        )
        # the platform-frame derivatives (mm_dyn.derivatives) where Ñ is constant: no casters
        self._fast_derivatives = bool(getattr(cons, "platform_frame_constant", False)) and not casters
        self._E_slice = _as_slice(self._E_rows)
        self._plain = not (self._base_in_v or self._base_inputs or casters)
        self._neg_E = np.zeros((self.n, self.nu))  # -E, for the derivatives' right-hand sides
        self._neg_E[self._E_rows, np.arange(self.nu)] = -1.0
        self._tau_b = np.zeros(self.n)  # E tau without friction, a work buffer
        self._shapes = ((self.n,), (self.nv,), (self.nu,))

    # -- unreduced terms ---------------------------------------------------------------------
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) ∈ R^{n×n} [kg, kg·m, kg·m²] (CRBA), symmetric positive definite."""
        q = self._check_q(q)
        return pin.crba(self.model, self.data, self._to_pin(q)).copy()

    def coriolis_matrix(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """C(q, q') ∈ R^{n×n} with M' - 2C skew-symmetric (Pinocchio's Christoffel form)."""
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        return pin.computeCoriolisMatrix(self.model, self.data, self._to_pin(q), qdot).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q) ∈ R^n, generalized gravity [N, N·m]."""
        q = self._check_q(q)
        return pin.computeGeneralizedGravity(self.model, self.data, self._to_pin(q)).copy()

    def friction(self, qdot: np.ndarray) -> np.ndarray:
        """D q' ∈ R^n: viscous friction from the URDF's joint damping [N, N·m]."""
        return self.damping * self._check_qdot(qdot)

    def bias_forces(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """h(q, q') = C(q, q') q' + g(q) + D q' ∈ R^n (RNEA with q'' = 0)."""
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        return pin.rnea(self.model, self.data, self._to_pin(q), qdot, self._zeros_n) + self.damping * qdot

    def kinetic_energy(self, q: np.ndarray, qdot: np.ndarray) -> float:
        """½ q'ᵀ M(q) q' [J]."""
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        return float(pin.computeKineticEnergy(self.model, self.data, self._to_pin(q), qdot))

    def potential_energy(self, q: np.ndarray) -> float:
        """Gravitational potential energy [J] (zero at the world origin's height)."""
        q = self._check_q(q)
        return float(pin.computePotentialEnergy(self.model, self.data, self._to_pin(q)))

    def total_energy(self, q: np.ndarray, v: np.ndarray) -> float:
        """Kinetic plus potential energy at (q, v) [J]."""
        qdot = self.qdot(q, v)
        return self.kinetic_energy(q, qdot) + self.potential_energy(q)

    def partition(self, q: np.ndarray, qdot: np.ndarray) -> PartitionedDynamics:
        """The platform/arm/interaction blocks of Eq. (9a,b) at (q, q')."""
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        qp = self._to_pin(q)
        M = pin.crba(self.model, self.data, qp).copy()
        g = pin.computeGeneralizedGravity(self.model, self.data, qp).copy()
        c = pin.rnea(self.model, self.data, qp, qdot, self._zeros_n) - g
        c_p_only = pin.rnea(self.model, self.data, qp, np.where(self._p_mask, qdot, 0.0), self._zeros_n) - g
        c_m_only = pin.rnea(self.model, self.data, qp, np.where(self._p_mask, 0.0, qdot), self._zeros_n) - g
        p, m = self._p, self._m
        fr = self.damping * qdot
        return PartitionedDynamics(
            M_p=M[np.ix_(p, p)],
            D_p=M[np.ix_(p, m)],
            D_m=M[np.ix_(m, p)],
            M_m=M[np.ix_(m, m)],
            C_p=c[p],
            C_m=c[m],
            C_p1=c_p_only[p],
            C_p2=c[p] - c_p_only[p],
            C_m1=c_m_only[m],
            C_m2=c[m] - c_m_only[m],
            g_p=g[p],
            g_m=g[m],
            friction_p=fr[p],
            friction_m=fr[m],
        )

    def _variant_terms(self, qp: np.ndarray, qdot: np.ndarray, variant: str) -> tuple[np.ndarray, np.ndarray]:
        """(M, h) of a model variant at Pinocchio configuration qp; h includes gravity and friction."""
        model, data = self.model, self.data
        M = pin.crba(model, data, qp).copy()
        fr = self.damping * qdot
        if variant == "full":
            return M, pin.rnea(model, data, qp, qdot, self._zeros_n) + fr
        mask = self._p_mask
        qd_p = np.where(mask, qdot, 0.0)
        qd_m = np.where(mask, 0.0, qdot)
        h_m = pin.rnea(model, data, qp, qd_m, self._zeros_n)
        if variant == "no_coupling":
            h_p = pin.rnea(model, data, qp, qd_p, self._zeros_n)
            M_p = M
        else:  # decoupled
            h_p = pin.rnea(self.platform_only_model, self._data0, qp, qd_p, self._zeros_n)
            M_p = pin.crba(self.platform_only_model, self._data0, qp)
        Mv = np.where(self._pp_mask, M_p, 0.0)
        Mv += np.where(self._mm_mask, M, 0.0)
        return Mv, np.where(mask, h_p, h_m) + fr

    def variant_terms(self, q: np.ndarray, qdot: np.ndarray, model: str = "full") -> tuple[np.ndarray, np.ndarray]:
        """(M, h) ∈ R^{n×n} × R^n of a model variant, with h = velocity + gravity + friction terms."""
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        return self._variant_terms(self._to_pin(q), qdot, self._check_variant(model))

    # -- reduced model ------------------------------------------------------------------------
    def reduced_dynamics(self, q: np.ndarray, v: np.ndarray, model: str = "full") -> ReducedDynamics:
        """K, S, C of Eq. (11)-(13) at (q, v) for a model variant."""
        q = self._check_q(q)
        v = self._check_v(v)
        return self._reduced(q, v, self._check_variant(model))

    def _reduced(self, q: np.ndarray, v: np.ndarray, variant: str) -> ReducedDynamics:
        cons = self.constraint
        F = cons.basis_at(q)
        qdot = F @ v
        Fdv = cons.basis_dot(q, qdot) @ v
        qp = self._to_pin(q)
        M, h = self._variant_terms(qp, qdot, variant)
        MF = M @ F
        K = F.T @ MF
        C = -(F.T @ (M @ Fdv + h))
        S = F[self._E_rows].T
        return ReducedDynamics(variant, q, v, qdot, F, Fdv, M, h, K, S, C)

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, model: str = "full") -> np.ndarray:
        """v' ∈ R^{nv} from K v' = S τ + C (Eq. 11) [rad/s², m/s²].

        Args:
            q: Minimal coordinates, shape (n,).
            v: Reduced velocity, shape (nv,).
            tau: Inputs in the order of :attr:`input_names`, shape (nu,) [N·m, N].
            model: ``"full"``, ``"no_coupling"`` or ``"decoupled"``.
        """
        if not self._plain_arrays(q, v, tau):
            q = self._check_q(q)
            v = self._check_v(v)
            tau = self._check_tau(tau)
        try:
            if model == "full" and self._fast:
                out = self._fd_full(q, v, tau)
            else:
                out = self._reduced(q, v, self._check_variant(model)).forward(tau)
        except (ValueError, SingularConfigurationError):
            # math.cos(inf), or a NaN steering angle taken for a singular A_d: name the argument
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
            raise
        if not math.isfinite(out.dot(out)):
            # NaN/inf propagate to the result: name the argument that carried them; with finite
            # arguments, the reduced form's Cholesky names a singular K = Fᵀ M F.
            self._check_q(q)
            self._check_v(v)
            self._check_tau(tau)
            if model == "full" and self._fast:
                return self._reduced(q, v, "full").forward(tau)
        return out

    def _plain_arrays(self, q, v, tau) -> bool:
        """Whether (q, v, tau) are float64 ndarrays of the right shapes: the hot paths skip the conversions.

        Their values are checked afterwards: a NaN or inf reaches the result, which is then
        checked and the offending argument named.
        """
        nd = np.ndarray
        n_shape, nv_shape, nu_shape = self._shapes
        return (
            q.__class__ is nd
            and v.__class__ is nd
            and tau.__class__ is nd
            and q.dtype is _F64
            and v.dtype is _F64
            and tau.dtype is _F64
            and q.shape == n_shape
            and v.shape == nv_shape
            and tau.shape == nu_shape
        )

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray, model: str = "full") -> np.ndarray:
        """τ ∈ R^{nu} that produces v' at (q, v): S τ = K v' - C [N·m, N]."""
        vdot = self._check_v(vdot, "vdot")
        return self.reduced_dynamics(q, v, model).inverse(vdot)

    def state_space(self, x: np.ndarray, model: str = "full") -> tuple[np.ndarray, np.ndarray]:
        """a(x) ∈ R^{n+nv} and B(x) ∈ R^{(n+nv)×nu} of x' = a(x) + B(x) τ, x = [q; v] (Eq. 12-13)."""
        x = as_vector("x", x, self.n + self.nv, hint="x = [q; v]")
        r = self.reduced_dynamics(x[: self.n], x[self.n :], model)
        a = np.concatenate([r.qdot, _spd_solve(r.K, r.C)])
        KiS = np.linalg.solve(r.K, r.S)
        B = np.vstack([np.zeros((self.n, self.nu)), KiS])
        return a, B

    def reduced_coriolis_matrix(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C_r = Fᵀ (M F' + C F) ∈ R^{nv×nv}, with K' - 2 C_r skew-symmetric (ERRATA)."""
        q = self._check_q(q)
        v = self._check_v(v)
        F = self.constraint.basis_at(q)
        qdot = F @ v
        Fd = self.constraint.basis_dot(q, qdot)
        qp = self._to_pin(q)
        M = pin.crba(self.model, self.data, qp).copy()
        C = pin.computeCoriolisMatrix(self.model, self.data, qp, qdot)
        return F.T @ (M @ Fd + C @ F)

    def constrained_acceleration(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, model: str = "full"
    ) -> np.ndarray:
        """q'' = F v' + F'v ∈ R^n under the wheel constraints."""
        r = self.reduced_dynamics(q, v, model)
        return r.qddot(r.forward(tau))
