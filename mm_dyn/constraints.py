"""The Pfaffian constraint A(q) q' = 0 of a wheeled platform and its null-space basis F(q).

See :mod:`mm_dyn.platforms` for the wheel model. This module turns a platform
specification and a Pinocchio model into:

- :meth:`PlatformConstraint.matrix`: A(q) ∈ R^{k×n} from frame Jacobians at any q
  (independent rows only: a conventional wheel pair on one axle forbids the
  lateral slip twice, and the duplicate row is dropped);
- :meth:`PlatformConstraint.basis`: F(q) ∈ R^{n×nv} by coordinate partitioning,
  with F[independent, :] = I, so that the reduced velocity is v = q'[independent];
- :meth:`PlatformConstraint.basis_derivative`: F'(q, v) = dF/dt along q' = F v.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import PlatformError, WheelError
from .platforms import Platform

#: Indices of the platform's planar pose (x, y, phi) in q and q'.
BASE = (0, 1, 2)
_Z = np.array([0.0, 0.0, 1.0])


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


@dataclass(frozen=True)
class ResolvedWheel:
    """A wheel after resolution against the model.

    Attributes:
        joint: Joint name.
        joint_id: Pinocchio joint index.
        index: Index of the wheel angle in q (and of its speed in q').
        kind: ``"conventional"`` or ``"omni"``.
        radius: Radius [m].
        center_in_platform: Wheel centre in the platform frame [m], shape (3,).
        axis_in_platform: Unit spin axis in the platform frame, shape (3,).
    """

    joint: str
    joint_id: int
    index: int
    kind: str
    radius: float
    center_in_platform: np.ndarray
    axis_in_platform: np.ndarray

    @property
    def track_direction(self) -> np.ndarray:
        """Unit rolling direction t = z × a in the platform frame."""
        t = np.cross(_Z, self.axis_in_platform)
        return t / np.linalg.norm(t)


class PlatformConstraint:
    """Velocity constraints of a platform, resolved against a Pinocchio model.

    Args:
        model: Pinocchio model whose joints 1-3 are the planar base (x, y, phi).
        platform: The platform specification.
        wheels: The resolved wheels (same order as ``platform.wheels``).
    """

    def __init__(self, model: pin.Model, platform: Platform, wheels: list[ResolvedWheel]) -> None:
        self.platform = platform
        self.wheels = tuple(wheels)
        self._model = model
        self._data = model.createData()  # joint quantities only: frames added later do not matter
        n = model.nv
        self.n = n
        platform_idx = list(BASE) + [w.index for w in wheels]
        self.platform_indices = np.array(platform_idx, dtype=int)
        # Rows at phi = 0, where world and platform axes coincide.
        q0 = pin.neutral(model)
        rows = self._all_rows(q0)
        if rows.shape[0]:
            off = np.delete(rows, self.platform_indices, axis=1)
            if np.abs(off).max(initial=0.0) > 1e-9:
                raise WheelError(
                    ",".join(platform.wheel_names),
                    "the wheels' contact velocity depends on joints other than the platform pose and "
                    "the wheels themselves; wheels must be mounted on the platform body",
                )
        sub = rows[:, self.platform_indices]
        keep = _independent_rows(sub)
        self.row_indices = keep
        self.k = len(keep)
        a_body = sub[keep]
        n_p = len(platform_idx)
        if platform.independent == "wheels":
            indep_local = list(range(3, n_p))
            dep_local = [0, 1, 2]
        else:
            indep_local = [0, 1, 2]
            dep_local = list(range(3, n_p))
        if len(dep_local) != self.k:
            raise PlatformError(
                f"{type(platform).__name__} with wheels {list(platform.wheel_names)}: the wheels give "
                f"{self.k} independent constraints on {n_p} platform coordinates, so the platform has "
                f"{n_p - self.k} degrees of freedom, but {len(indep_local)} independent coordinates "
                f"({platform.independent}) were expected; check the wheel kinds ('conventional' or 'omni') "
                "and their placement"
            )
        a_dep = a_body[:, dep_local]
        cond = np.linalg.cond(a_dep) if self.k else 1.0
        if not np.isfinite(cond) or cond > 1e10:
            raise PlatformError(
                f"the constraint block of the dependent coordinates is singular (condition {cond:.3g}); "
                "the wheel placement does not determine the "
                + ("platform velocity from the wheel speeds" if platform.independent == "wheels" else "wheel speeds")
            )
        # N: dependent velocities (base ones expressed in the platform frame) per unit independent velocity.
        self._N = -np.linalg.solve(a_dep, a_body[:, indep_local]) if self.k else np.zeros((0, 3))
        self.dependent_indices = self.platform_indices[dep_local]
        indep = np.setdiff1d(np.arange(n), self.dependent_indices)
        self.independent_indices = indep
        self.nv = len(indep)
        self._F0 = np.zeros((n, self.nv))
        self._F0[indep, np.arange(self.nv)] = 1.0
        self._indep_cols = np.searchsorted(indep, self.platform_indices[indep_local])
        self._dep = self.dependent_indices
        # Wheel-free form for kinematic planning: eliminating the wheel speeds from
        # A_b nu_b + A_w q'_w = 0 leaves G_b nu_b = 0 with G_b = U^T A_b, U spanning the
        # left null space of A_w; the wheel speeds are then q'_w = -A_w^+ A_b nu_b.
        n_w = len(wheels)
        a_b, a_w = a_body[:, :3], a_body[:, 3:]
        if self.k and n_w:
            u, sv, _ = np.linalg.svd(a_w)
            rank_w = int(np.sum(sv > 1e-9 * max(1.0, sv.max())))
            self._G_body = u[:, rank_w:].T @ a_b
            self._W = -np.linalg.pinv(a_w) @ a_b
        else:
            self._G_body = a_b.copy() if self.k else np.zeros((0, 3))
            self._W = np.zeros((n_w, 3))
        self.k_kinematic = self._G_body.shape[0]
        # F(phi) is linear in (cos phi, sin phi): F = F_k + c F_c + s F_s
        f0, f90, f180 = (self._basis_explicit(a) for a in (0.0, math.pi / 2, math.pi))
        self._Fk = 0.5 * (f0 + f180)
        self._Fc = 0.5 * (f0 - f180)
        self._Fs = f90 - self._Fk

    # -- the general, geometric constraint ---------------------------------------------------
    def _all_rows(self, q_pin: np.ndarray) -> np.ndarray:
        model, data = self._model, self._data
        pin.computeJointJacobians(model, data, q_pin)
        rows = []
        for w in self.wheels:
            J = pin.getJointJacobian(model, data, w.joint_id, pin.LOCAL_WORLD_ALIGNED)
            axis = J[3:, w.index].copy()
            nrm = np.linalg.norm(axis)
            axis /= nrm
            if abs(axis[2]) > 1e-6:
                raise WheelError(
                    w.joint,
                    f"its axis {np.round(axis, 6)} is not horizontal; a wheel must spin about a horizontal axle",
                )
            Jc = J[:3] + w.radius * _skew(_Z) @ J[3:]
            t = np.cross(_Z, axis)
            t /= np.linalg.norm(t)
            rows.append(t @ Jc)
            if w.kind == "conventional":
                rows.append(axis @ Jc)
        return np.array(rows).reshape(len(rows), self.n)

    def matrix(self, q_pin: np.ndarray) -> np.ndarray:
        """A(q) ∈ R^{k×n}: independent rows of the wheels' no-slip constraints.

        Computed from Pinocchio joint Jacobians at ``q_pin`` (Pinocchio's
        configuration), not from the platform-frame shortcut used by
        :meth:`basis`, so that the two can be checked against each other.
        """
        return self._all_rows(q_pin)[self.row_indices]

    # -- the coordinate-partitioning basis ----------------------------------------------------
    def _basis_explicit(self, phi: float) -> np.ndarray:
        F = self._F0.copy()
        if self.k:
            c, s = np.cos(phi), np.sin(phi)
            N = self._N
            blk = np.empty_like(N)
            if self.platform.independent == "wheels":
                # q'_base = R~(phi) N q'_wheels
                blk[0] = c * N[0] - s * N[1]
                blk[1] = s * N[0] + c * N[1]
                blk[2] = N[2]
            else:
                # q'_wheels = N R~(phi)^T q'_base
                blk[:, 0] = c * N[:, 0] - s * N[:, 1]
                blk[:, 1] = s * N[:, 0] + c * N[:, 1]
                blk[:, 2] = N[:, 2]
            F[np.ix_(self._dep, self._indep_cols)] = blk
        return F

    def basis(self, phi: float) -> np.ndarray:
        """F(q) ∈ R^{n×nv}, a basis of the null space of A(q); depends on phi [rad] alone.

        F(phi) = F_k + cos(phi) F_c + sin(phi) F_s with constant F_k, F_c, F_s.
        """
        return self._Fk + math.cos(phi) * self._Fc + math.sin(phi) * self._Fs

    def basis_derivative(self, phi: float, phi_dot: float) -> np.ndarray:
        """F'(q, q') = phi' dF/dphi ∈ R^{n×nv} [1/s]."""
        return (phi_dot * math.cos(phi)) * self._Fs - (phi_dot * math.sin(phi)) * self._Fc

    def no_slip_base_rows(self, phi: float) -> np.ndarray:
        """G_b(phi) ∈ R^{k_g×3}: constraints on (x', y', phi') alone, wheels eliminated.

        One row (the lateral no-slip of Eq. 5, up to scale) for a differential drive,
        none for an omnidirectional platform.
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
