"""The Pfaffian constraint A(q) q' = 0 of a wheeled platform and its null-space basis F(q).

See :mod:`mm_dyn.platforms` for the wheel models. This module turns a platform
specification and a Pinocchio model into:

- :meth:`PlatformConstraint.matrix`: A(q) ∈ R^{k×n} from joint Jacobians at any q
  (independent rows only: a conventional wheel pair on one axle forbids the
  lateral slip twice, and the duplicate row is dropped). Besides the wheels'
  and casters' contact rows, A holds one row per URDF ``<mimic>`` joint,
  q'_mimic - m q'_primary = 0;
- :meth:`PlatformConstraint.matrix_partials`: ∂A/∂q_i ∈ R^{n×k×n}, exact (from
  Pinocchio's Jacobian time variation, which is linear in q': ∂A/∂q_i = Ȧ(q, e_i));
- :meth:`PlatformConstraint.basis_at`: F(q) ∈ R^{n×nv} by coordinate partitioning,
  with F[independent, :] = I, so that the reduced velocity is v = q'[independent],
  and F[dependent, :] = -A_d⁻¹ A_i;
- :meth:`PlatformConstraint.basis_dot`: F'(q, q') with F'[dependent] = -A_d⁻¹ Ȧ F
  (from A F = 0), and :meth:`PlatformConstraint.basis_partials`: ∂F/∂q_i =
  -A_d⁻¹ (∂A/∂q_i) F on the dependent rows.

When every wheel is bolted to the platform body (no casters) the constraint is
constant in the platform frame (:attr:`PlatformConstraint.platform_frame_constant`):
F depends on the heading phi alone, F(phi) = F_k + cos(phi) F_c + sin(phi) F_s,
and F'v = phi' ∂F/∂phi v. With casters, F depends on the caster swivel angles β
too: F = T(phi) Ñ(β) P(phi)ᵀ in closed form (:mod:`mm_dyn.caster_basis`), checked
at load against the Jacobian-based path (:meth:`PlatformConstraint.basis_general`,
:meth:`PlatformConstraint.basis_dot_general`), which holds for any platform.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from .caster_basis import CasterBasis, CasterGeometry, rotate, rotate_dphi
from .exceptions import PlatformError, SingularConfigurationError, WheelError
from .platforms import Platform
from .resolved import MimicJoint, ResolvedCaster, ResolvedWheel

#: Indices of the platform's planar pose (x, y, phi) in q and q'.
BASE = (0, 1, 2)
_Z = np.array([0.0, 0.0, 1.0])


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


_SKEW_Z = _skew(_Z)


def _z_cross(a: np.ndarray) -> np.ndarray:
    """z × a (np.cross is slow on 3-vectors)."""
    return np.array([-a[1], a[0], 0.0])


class PlatformConstraint:
    """Velocity constraints of a platform, resolved against a Pinocchio model.

    Args:
        model: Pinocchio model whose joints 1-3 are the planar base (x, y, phi).
        platform: The platform specification.
        wheels: The resolved wheels (same order as ``platform.wheels``).
        casters: The resolved casters.
        mimics: The mimic joints.
        to_pin: Map from minimal coordinates q to Pinocchio's configuration
            (needed by the q-based methods); identity if None.

    Attributes:
        platform_frame_constant: True when every contact is bolted to the
            platform body (no casters), so that A is constant in the platform
            frame and F depends on phi alone (the fast paths); False otherwise.
        k: Number of independent rows of A.
        nv: Number of reduced velocities.
        dependent_indices, independent_indices: Coordinate partition of q'.
        row_indices: Rows of the full stack kept in A.
    """

    def __init__(
        self,
        model: pin.Model,
        platform: Platform,
        wheels: list[ResolvedWheel],
        casters: Sequence[ResolvedCaster] = (),
        mimics: Sequence[MimicJoint] = (),
        to_pin: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        self.platform = platform
        self.wheels = tuple(wheels)
        self.casters = tuple(casters)
        self.mimics = tuple(mimics)
        self._model = model
        self._data = model.createData()  # joint quantities only: frames added later do not matter
        self._to_pin = to_pin if to_pin is not None else (lambda q: q)
        n = model.nv
        self.n = n
        self.platform_frame_constant = not self.casters
        caster_idx = [i for c in self.casters for i in (c.swivel_index, c.wheel_index)]
        platform_idx = list(BASE) + [w.index for w in wheels] + caster_idx
        self.platform_indices = np.array(platform_idx, dtype=int)
        #: coordinates A may depend on: the heading and the caster swivel angles
        self.configuration_indices = np.array([2] + [c.swivel_index for c in self.casters], dtype=int)
        q0 = pin.neutral(model)
        rows = self._all_rows(q0)
        n_contact = self._n_contact_rows
        if n_contact:
            off = np.delete(rows[:n_contact], self.platform_indices, axis=1)
            if np.abs(off).max(initial=0.0) > 1e-9:
                raise WheelError(
                    ",".join(platform.wheel_names + platform.caster_joint_names),
                    "the contact velocity depends on joints other than the platform pose, the wheels and the "
                    "casters; wheels must be mounted on the platform body (casters on their swivel joint)",
                )
        self._check_fixed_axles(rows)
        keep = _independent_rows(rows)
        self.row_indices = keep
        self.k = len(keep)
        rows = rows[keep]
        if platform.independent == "wheels":
            dep = list(BASE)
        else:
            dep = [w.index for w in wheels]
        dep += caster_idx + [m.index for m in self.mimics]
        dep = np.array(dep, dtype=int)
        if len(dep) != self.k:
            raise PlatformError(_undescribable(platform, self.k > len(dep)))
        self.dependent_indices = dep
        self._dep = dep
        indep = np.setdiff1d(np.arange(n), dep)
        self.independent_indices = indep
        self.nv = len(indep)
        a_dep = rows[:, dep]
        cond = np.linalg.cond(a_dep) if self.k else 1.0
        if not np.isfinite(cond) or cond > 1e10:
            raise PlatformError(
                f"the constraint block of the dependent coordinates is singular (condition {cond:.3g}); "
                "the wheel placement does not determine the "
                + ("platform velocity from the wheel speeds" if platform.independent == "wheels" else "wheel speeds")
            )
        # Wheel-free form for kinematic planning (bolted wheels only): eliminating the wheel speeds from
        # A_b nu_b + A_w q'_w = 0 leaves G_b nu_b = 0 with G_b = U^T A_b, U spanning the left null
        # space of A_w; the wheel speeds are then q'_w = -A_w^+ A_b nu_b.
        wheel_rows = self._all_rows(q0)[: self._n_wheel_rows]
        w_cols = [w.index for w in wheels]
        wk = _independent_rows(wheel_rows) if len(wheel_rows) else np.zeros(0, dtype=int)
        a_b, a_w = wheel_rows[wk][:, list(BASE)], wheel_rows[wk][:, w_cols]
        n_w = len(wheels)
        if len(wk) and n_w:
            u, sv, _ = np.linalg.svd(a_w)
            rank_w = int(np.sum(sv > 1e-9 * max(1.0, sv.max())))
            self._G_body = u[:, rank_w:].T @ a_b
            self._W = -np.linalg.pinv(a_w) @ a_b
        else:
            self._G_body = a_b.copy() if len(wk) else np.zeros((0, 3))
            self._W = np.zeros((n_w, 3))
        self.k_kinematic = self._G_body.shape[0]
        self.caster_basis = None
        if self.casters:
            self.caster_basis = self._make_caster_basis(q0)
        if self.platform_frame_constant:
            # F(phi) is linear in (cos phi, sin phi): F = F_k + c F_c + s F_s
            f0, f90, f180 = (self._basis_general(self._q_at_heading(q0, a)) for a in (0.0, math.pi / 2, math.pi))
            self._Fk = 0.5 * (f0 + f180)
            self._Fc = 0.5 * (f0 - f180)
            self._Fs = f90 - self._Fk

    @property
    def heading_parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(F_k, F_c, F_s) of F(phi) = F_k + cos(phi) F_c + sin(phi) F_s, each ∈ R^{n×nv}.

        Raises:
            PlatformError: F depends on more than the heading (casters).
        """
        if not self.platform_frame_constant:
            raise PlatformError("F depends on the caster swivel angles, not on the heading alone")
        return self._Fk, self._Fc, self._Fs

    def _make_caster_basis(self, q0: np.ndarray) -> CasterBasis:
        """Closed-form F with casters (:mod:`mm_dyn.caster_basis`), checked against the Jacobian-based basis."""
        model = self._model
        data = model.createData()
        pin.computeJointJacobians(model, data, q0)
        geoms = []
        for c in self.casters:
            J_s = pin.getJointJacobian(model, data, c.swivel_id, pin.LOCAL_WORLD_ALIGNED)
            J_w = pin.getJointJacobian(model, data, c.wheel_id, pin.LOCAL_WORLD_ALIGNED)
            axle = J_w[3:, c.wheel_index] / np.linalg.norm(J_w[3:, c.wheel_index])
            s_pos = data.oMi[c.swivel_id].translation[:2]
            w_pos = data.oMi[c.wheel_id].translation[:2]
            sign = float(np.sign(J_s[5, c.swivel_index]))
            geoms.append(
                CasterGeometry(
                    c.swivel_index, c.wheel_index, s_pos.copy(), sign, w_pos - s_pos, axle[:2].copy(), c.radius
                )
            )
        basis = CasterBasis(self._basis_general(q0), geoms, self.platform.independent == "base")
        rng = np.random.default_rng(0)
        for _ in range(3):
            q = np.zeros(self.n)
            q[self.configuration_indices] = rng.uniform(-math.pi, math.pi, len(self.configuration_indices))
            F_closed = rotate(basis.body(q), math.cos(q[2]), math.sin(q[2]), basis.base_in_v)
            F_jac = self._basis_general(self._to_pin(q))
            if np.abs(F_closed - F_jac).max() > 1e-9 * max(1.0, np.abs(F_jac).max()):
                raise PlatformError(
                    "the casters' closed-form basis disagrees with their Jacobians "
                    f"(by {np.abs(F_closed - F_jac).max():.3g}); check that each swivel axis is vertical and "
                    "carries its wheel directly"
                )
        return basis

    def _q_at_heading(self, q0_pin: np.ndarray, phi: float) -> np.ndarray:
        q = q0_pin.copy()
        jm = self._model.joints[3]
        q[jm.idx_q] = phi
        return q

    # -- the general, geometric constraint ---------------------------------------------------
    def _check_fixed_axles(self, rows: np.ndarray) -> None:
        """Fixed wheels whose axles do not meet in one point leave the platform no motion (skid steer)."""
        fixed = [i for i, w in enumerate(self.wheels) if w.kind == "conventional"]
        if len(fixed) < 2:
            return
        lateral = np.array([rows[self._lateral_row[i]][list(BASE)] for i in fixed])
        rank = np.linalg.matrix_rank(lateral, tol=1e-9 * max(1.0, np.abs(lateral).max()))
        if rank >= 3 or (rank == 2 and len(fixed) > 2):
            names = [self.wheels[i].joint for i in fixed]
            raise PlatformError(
                f"the fixed (conventional) wheels {names} have axles that are not one line (for example two or "
                "more fixed wheels per side on different axles, a skid-steer base), so the platform has at most one "
                "degree of freedom (rolling straight or turning about one point) without slipping: such a base "
                "turns by skidding, which rolling without slip does not describe. For a skid-steer base use "
                "SkidSteer(left=[...], right=[...], track_factor=..., icr_offset=...) (the ICR kinematic "
                "approximation), or name one wheel per side, e.g. DifferentialDrive(left_wheel=..., "
                "right_wheel=...) with the wheels of one axle, and pass the other wheel joints in "
                "passive_joints=[...] (they then roll freely and carry no constraint) or locked_joints=[...]"
            )
        if rank == 2 and self.platform.independent == "wheels":
            names = [self.wheels[i].joint for i in fixed]
            raise PlatformError(
                f"the fixed (conventional) wheels {names} are not on one axle: their axles cross in one point or "
                "are parallel but apart, so the platform could only turn about that point or roll straight, not "
                "drive as a differential drive. Name the two wheels of one axle, e.g. DifferentialDrive("
                "left_wheel=..., right_wheel=...), and pass the other wheel joints in passive_joints=[...] or "
                "locked_joints=[...]"
            )

    def _all_rows(self, q_pin: np.ndarray, qdot: np.ndarray | None = None):
        """Stacked rows (contacts, then mimic joints) at q_pin; with qdot also their time derivative."""
        model, data = self._model, self._data
        if qdot is None:
            pin.computeJointJacobians(model, data, q_pin)
        else:
            pin.computeJointJacobiansTimeVariation(model, data, q_pin, qdot)
        rows, drows = [], []
        lateral: dict[int, int] = {}

        def contact(jid: int, idx: int, radius: float, name: str):
            J = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
            axis = J[3:, idx].copy()
            nrm = np.linalg.norm(axis)
            axis /= nrm
            if abs(axis[2]) > 1e-6:
                raise WheelError(
                    name, f"its axis {np.round(axis, 6)} is not horizontal; a wheel must spin about a horizontal axle"
                )
            Jc = J[:3] + radius * (_SKEW_Z @ J[3:])
            if qdot is None:
                return axis, Jc, None, None
            dJ = pin.getJointJacobianTimeVariation(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
            daxis = dJ[3:, idx] / nrm
            daxis = daxis - axis * (axis @ daxis)
            dJc = dJ[:3] + radius * (_SKEW_Z @ dJ[3:])
            return axis, Jc, daxis, dJc

        for i, w in enumerate(self.wheels):
            axis, Jc, daxis, dJc = contact(w.joint_id, w.index, w.radius, w.joint)
            t = _z_cross(axis)
            dt = None if daxis is None else _z_cross(daxis)
            if w.kind == "conventional":
                dirs = [(t, dt), (axis, daxis)]
                lateral[i] = len(rows) + 1
            else:
                c, s = math.cos(w.roller_angle), math.sin(w.roller_angle)
                u = c * axis + s * t
                du = None if daxis is None else c * daxis + s * dt
                dirs = [(u, du)]
            for d, dd in dirs:
                rows.append(d @ Jc)
                if dd is not None:
                    drows.append(dd @ Jc + d @ dJc)
        self._n_wheel_rows = len(rows)
        for c in self.casters:
            axis, Jc, daxis, dJc = contact(c.wheel_id, c.wheel_index, c.radius, c.wheel)
            t = _z_cross(axis)
            dt = None if daxis is None else _z_cross(daxis)
            for d, dd in ((t, dt), (axis, daxis)):
                rows.append(d @ Jc)
                if dd is not None:
                    drows.append(dd @ Jc + d @ dJc)
        self._n_contact_rows = len(rows)
        self._lateral_row = lateral
        for m in self.mimics:
            r = np.zeros(self.n)
            r[m.index] = 1.0
            r[m.primary_index] = -m.multiplier
            rows.append(r)
            drows.append(np.zeros(self.n))
        A = np.array(rows).reshape(len(rows), self.n)
        if qdot is None:
            return A
        return A, np.array(drows).reshape(len(rows), self.n)

    def matrix(self, q_pin: np.ndarray) -> np.ndarray:
        """A(q) ∈ R^{k×n}: independent rows of the no-slip (and mimic) constraints.

        Computed from Pinocchio joint Jacobians at ``q_pin`` (Pinocchio's
        configuration), not from the platform-frame shortcut used by
        :meth:`basis`, so that the two can be checked against each other.
        """
        return self._all_rows(q_pin)[self.row_indices]

    def matrix_dot(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Ȧ(q, q') = Σ_i ∂A/∂q_i q'_i ∈ R^{k×n} [1/s], exact, at minimal coordinates q."""
        _, dA = self._all_rows(self._to_pin(q), qdot)
        return dA[self.row_indices]

    def matrix_partials(self, q: np.ndarray) -> np.ndarray:
        """∂A/∂q_i ∈ R^{n×k×n}: entry [i] is the derivative of A along q_i (exact).

        A depends on the heading and the caster swivel angles only
        (:attr:`configuration_indices`); the other entries are zero.
        """
        out = np.zeros((self.n, self.k, self.n))
        qp = self._to_pin(q)
        for i in self.configuration_indices:
            e = np.zeros(self.n)
            e[i] = 1.0
            out[i] = self._all_rows(qp, e)[1][self.row_indices]
        return out

    # -- the coordinate-partitioning basis ----------------------------------------------------
    def _solve_dependent(self, A: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        a_dep = A[:, self._dep]
        try:
            return np.linalg.solve(a_dep, rhs)
        except np.linalg.LinAlgError as exc:
            raise SingularConfigurationError(
                "the constraint block A_d of the dependent coordinates", np.inf, "a caster at a singular angle"
            ) from exc

    def _basis_general(self, q_pin: np.ndarray) -> np.ndarray:
        A = self.matrix(q_pin)
        F = np.zeros((self.n, self.nv))
        F[self.independent_indices, np.arange(self.nv)] = 1.0
        if self.k:
            F[self._dep] = -self._solve_dependent(A, A[:, self.independent_indices])
        return F

    def basis(self, phi) -> np.ndarray:
        """F(q) ∈ R^{n×nv}, a basis of the null space of A(q).

        Args:
            phi: The heading [rad] when :attr:`platform_frame_constant` (then
                F(phi) = F_k + cos(phi) F_c + sin(phi) F_s with constant F_k, F_c,
                F_s), or the minimal coordinates q, shape (n,) (any platform).
        """
        if np.ndim(phi) == 0:
            if not self.platform_frame_constant:
                raise PlatformError(
                    "with casters F depends on the caster swivel angles, not on the heading alone: "
                    "pass the minimal coordinates q (constraint.basis(q)) or use robot.F(q)"
                )
            return self._Fk + math.cos(phi) * self._Fc + math.sin(phi) * self._Fs
        return self.basis_at(np.asarray(phi, dtype=float))

    def basis_at(self, q: np.ndarray) -> np.ndarray:
        """F(q) ∈ R^{n×nv} at minimal coordinates q.

        F(phi) = F_k + cos(phi) F_c + sin(phi) F_s when :attr:`platform_frame_constant`,
        T(phi) Ñ(β) P(phi)ᵀ in closed form with casters (:mod:`mm_dyn.caster_basis`).
        """
        phi = q[2]
        if self.platform_frame_constant:
            return self._Fk + math.cos(phi) * self._Fc + math.sin(phi) * self._Fs
        cb = self.caster_basis
        return rotate(cb.body(q), math.cos(phi), math.sin(phi), cb.base_in_v)

    def basis_general(self, q: np.ndarray) -> np.ndarray:
        """F(q) from the Jacobian-based A(q) (-A_d⁻¹ A_i), for any platform: the reference for the fast paths."""
        return self._basis_general(self._to_pin(q))

    def basis_derivative(self, phi: float, phi_dot: float) -> np.ndarray:
        """F'(q, q') = phi' dF/dphi ∈ R^{n×nv} [1/s] (only when :attr:`platform_frame_constant`)."""
        if not self.platform_frame_constant:
            raise PlatformError("with casters F' is not a phi' term alone: use constraint.basis_dot(q, qdot)")
        return (phi_dot * math.cos(phi)) * self._Fs - (phi_dot * math.sin(phi)) * self._Fc

    def basis_dot(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """F'(q, q') ∈ R^{n×nv} [1/s]: F'[dependent] = -A_d⁻¹ Ȧ F, F'[independent] = 0 (exact)."""
        if self.platform_frame_constant:
            return self.basis_derivative(q[2], qdot[2])
        cb = self.caster_basis
        c, s = math.cos(q[2]), math.sin(q[2])
        N, parts = cb.body_and_partials(q)
        dN = sum(qdot[i] * d for i, d in parts.items())
        return qdot[2] * rotate_dphi(N, c, s, cb.base_in_v) + rotate(dN, c, s, cb.base_in_v)

    def basis_dot_general(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """F'(q, q') from the Jacobian-based A and Ȧ: the reference for :meth:`basis_dot`."""
        qp = self._to_pin(q)
        A, dA = self._all_rows(qp, qdot)
        A, dA = A[self.row_indices], dA[self.row_indices]
        F = np.zeros((self.n, self.nv))
        F[self.independent_indices, np.arange(self.nv)] = 1.0
        F[self._dep] = -self._solve_dependent(A, A[:, self.independent_indices])
        out = np.zeros((self.n, self.nv))
        out[self._dep] = -self._solve_dependent(A, dA @ F)
        return out

    def basis_partials(self, q: np.ndarray) -> np.ndarray:
        """∂F/∂q_i ∈ R^{n×n×nv}: entry [i] is the derivative of F along q_i (exact).

        By the chain rule on A F = 0 with F[independent] = I:
        ∂F/∂q_i [dependent] = -A_d⁻¹ (∂A/∂q_i) F. Nonzero only for i in
        :attr:`configuration_indices`; with :attr:`platform_frame_constant` only
        for i = 2, where it is cos(phi) F_s - sin(phi) F_c.
        """
        out = np.zeros((self.n, self.n, self.nv))
        if self.platform_frame_constant:
            phi = q[2]
            out[2] = math.cos(phi) * self._Fs - math.sin(phi) * self._Fc
            return out
        cb = self.caster_basis
        c, s = math.cos(q[2]), math.sin(q[2])
        N, parts = cb.body_and_partials(q)
        out[2] = rotate_dphi(N, c, s, cb.base_in_v)
        for i, d in parts.items():
            out[i] = rotate(d, c, s, cb.base_in_v)
        return out

    # -- wheel-free (kinematic) form ------------------------------------------------------------
    def no_slip_base_rows(self, phi: float) -> np.ndarray:
        """G_b(phi) ∈ R^{k_g×3}: constraints on (x', y', phi') alone, wheels eliminated.

        One row (the lateral no-slip of Eq. 5, up to scale) for a differential drive,
        none for an omnidirectional platform. Casters do not restrict the base.
        """
        c, s = np.cos(phi), np.sin(phi)
        G = self._G_body
        out = np.empty_like(G)
        out[:, 0] = c * G[:, 0] - s * G[:, 1]
        out[:, 1] = s * G[:, 0] + c * G[:, 1]
        out[:, 2] = G[:, 2]
        return out

    def no_slip_base_rows_derivative(self, phi: float) -> np.ndarray:
        """dG_b/dphi ∈ R^{k_g×3}: G_b is a rotation by phi of constant platform-frame rows (exact)."""
        c, s = np.cos(phi), np.sin(phi)
        G = self._G_body
        out = np.zeros_like(G)
        out[:, 0] = -s * G[:, 0] - c * G[:, 1]
        out[:, 1] = c * G[:, 0] - s * G[:, 1]
        return out

    def wheel_rates(self, phi: float, base_rates: np.ndarray) -> np.ndarray:
        """Wheel speeds ∈ R^{n_w} [rad/s] that roll without slip under base rates (x', y', phi')."""
        c, s = np.cos(phi), np.sin(phi)
        x, y, w = base_rates
        nu = np.array([c * x + s * y, -s * x + c * y, w])
        return self._W @ nu


def _undescribable(platform: Platform, too_many: bool) -> str:
    """Why a wheel set does not give the platform class's reduced velocity, in the user's terms."""
    who = f"{type(platform).__name__} with wheels {list(platform.wheel_names)}"
    if platform.casters:
        who += f" and casters {[c.swivel for c in platform.casters]}"
    if too_many:
        what = (
            "the wheels forbid more motion than this platform class leaves free: rolling without slip, they would "
            "lock some of the motion the reduced velocity ("
            + ("the wheel speeds" if platform.independent == "wheels" else "x', y', phi'")
            + ") is meant to drive"
        )
    else:
        what = (
            "the wheels do not determine the "
            + ("platform's motion from the wheel speeds" if platform.independent == "wheels" else "wheel speeds")
            + " (too few wheels, or rollers and axles in directions that leave a motion free)"
        )
    return (
        f"{who}: {what}. Check each wheel's kind ('conventional', 'omni', 'swedish' with its roller_angle) and "
        "placement, or choose the class that fits the base: DifferentialDrive (two conventional wheels on one "
        "axle), Omnidirectional or Mecanum (Swedish wheels), SteeredPlatform, CarLike or Swerve (wheels on "
        "steering joints: SteeredWheel(steer=..., wheel=...) or wheel=(left, right) for two-wheel modules), "
        "Caster(swivel=..., wheel=...) for wheels whose contact trails a swivel axis; wheels that roll freely "
        "and carry no constraint go in passive_joints=[...]"
    )


def _independent_rows(rows: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Indices of a maximal set of linearly independent rows, in their order."""
    keep: list[int] = []
    basis = np.zeros((0, rows.shape[1]))
    for i, r in enumerate(rows):
        cand = np.vstack([basis, r])
        if np.linalg.matrix_rank(cand, tol=tol * max(1.0, np.abs(rows).max())) > len(keep):
            keep.append(i)
            basis = cand
    return np.array(keep, dtype=int)
