"""The constraint of a base with steered wheels: rows, coordinate partition, F(q) and its derivatives.

:class:`SteeredConstraint` is the :class:`~mm_dyn.constraints.PlatformConstraint` of a
:class:`~mm_dyn.steered_platforms.SteeredPlatform`. Its rows A(q) q' = 0 are, from each
contact point's Pinocchio Jacobian (steering joints included):

- the fixed wheels' rolling and lateral rows (independent ones only);
- per steered wheel, its rolling row, and its lateral row where its steering angle is
  independent; a two-wheel module has one rolling row per wheel and one lateral row;
- the casters' two rows each and the mimic joints' rows;
- per coordinated steered wheel k, the velocity form of the concurrency condition
  Σ_m ∂g_k/∂β_m β'_m = 0 (:mod:`mm_dyn.steering`).

The steering angles enter A as configuration only (a centred wheel's contact does not
move with the steering rate; a module's wheel centres do, along their rolling
direction). The dependent coordinates are the base (x, y, φ), every wheel angle, the
coordinated steering angles and the casters' joints, less the δm mobility inputs η
(``drive=``): v = (η, the independent steering rates ζ, the arm joint speeds).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from .constraints import _SKEW_Z, BASE, PlatformConstraint, _independent_rows, _z_cross
from .exceptions import PlatformError, SingularConfigurationError, WheelError
from .resolved import MimicJoint, ResolvedCaster, ResolvedSteered, ResolvedWheel
from .steering import AxleLine, Concurrency, SteeredBasis


class SteeredConstraint(PlatformConstraint):
    """Velocity constraints of a base with steered wheels (see the module docstring).

    Args:
        model, platform, wheels, casters, mimics, to_pin: As for :class:`~mm_dyn.constraints.PlatformConstraint`.
        steered: The resolved steered wheels (:class:`~mm_dyn.resolved.ResolvedSteered`).
        labels: Coordinate names.

    Attributes:
        steered: The steered wheels, each with its ``independent`` flag set: resolved joint ids,
            indices in q, radii, the steering axis point and sign, the axle direction at β = 0.
            A module's wheels share its steering joint. (For contact models: the wheel joints
            ``s.wheel_ids`` / ``s.wheel_indices`` with radii ``s.radius`` of every ``s`` here.)
        concurrency: The :class:`~mm_dyn.steering.Concurrency` conditions of the coordinated wheels.
        delta_m, delta_s: Campion's degrees of mobility and steerability.
        caster_basis: The closed-form platform-frame basis, a :class:`~mm_dyn.steering.SteeredBasis`.
    """

    def __init__(
        self,
        model: pin.Model,
        platform,
        wheels: list[ResolvedWheel],
        casters: Sequence[ResolvedCaster],
        mimics: Sequence[MimicJoint],
        to_pin: Callable[[np.ndarray], np.ndarray],
        steered: Sequence[ResolvedSteered],
        labels: Sequence[str],
    ) -> None:
        self.platform = platform
        self.wheels = tuple(wheels)
        self.casters = tuple(casters)
        self.mimics = tuple(mimics)
        self._model = model
        self._data = model.createData()
        self._to_pin = to_pin
        self._labels = tuple(labels)
        n = model.nv
        self.n = n
        self.platform_frame_constant = False
        caster_idx = [i for c in self.casters for i in (c.swivel_index, c.wheel_index)]
        steer_idx = [i for s in steered for i in (s.steer_index, *s.wheel_indices)]
        self.platform_indices = np.array(list(BASE) + [w.index for w in wheels] + caster_idx + steer_idx, dtype=int)
        q0 = pin.neutral(model)
        # the fixed wheels' lateral rows: at most one axle line
        self.steered = tuple(steered)
        self.concurrency = ()
        base_rows = super()._all_rows(q0)
        n_fixed_rows = self._n_wheel_rows
        fixed_lat = np.array([base_rows[self._lateral_row[i]][list(BASE)] for i in range(len(wheels))]).reshape(-1, 3)
        rank = np.linalg.matrix_rank(fixed_lat, tol=1e-9) if len(fixed_lat) else 0
        if rank > 1:
            raise PlatformError(
                f"{type(platform).__name__}: the fixed wheels {list(platform.wheel_names)} are not on one axle, so "
                "the base could only turn about one point (or not move) without slipping; a steered base takes "
                "fixed wheels on one axle at most: pass the others as SteeredWheel(...), or in passive_joints=[...]"
            )
        fixed_lines = []
        if rank == 1:
            w = wheels[0]
            fixed_lines.append(AxleLine(w.joint, -1, w.center_in_platform[:2].copy(), w.axis_in_platform[:2].copy()))
        delta_s = min(len(steered), 2 - len(fixed_lines))
        names = [s.steer for s in steered]
        chosen = platform.independent_steering
        if chosen is None:
            chosen = names[:delta_s]
        elif len(chosen) != delta_s:
            raise PlatformError(
                f"{type(platform).__name__}: independent_steering={list(chosen)} names {len(chosen)} steering joints, "
                f"but this base has {delta_s} independent steering angle(s) (2 minus its {len(fixed_lines)} fixed "
                f"axle line(s), at most the {len(steered)} steered wheels): name {delta_s} of {names}"
            )
        self.steered = tuple(dataclasses.replace(s, independent=s.steer in chosen) for s in steered)
        self.delta_s = delta_s
        lines = {
            s.steer: AxleLine(s.steer, s.steer_index, s.axis_point.copy(), s.axle.copy(), s.sign) for s in self.steered
        }
        defining = fixed_lines + [lines[s] for s in chosen]
        self.concurrency = tuple(
            Concurrency((defining[0], defining[1], lines[s.steer])) for s in self.steered if not s.independent
        )
        if self.concurrency:
            li, lj = defining[0], defining[1]
            w = np.cross(li.derivative(0.0, 0), lj.derivative(0.0, 0))
            if np.linalg.norm(w) < 1e-9:
                raise PlatformError(
                    f"{type(platform).__name__}: the axle lines of {li.name!r} and {lj.name!r} coincide at zero "
                    "steering, so they do not fix an instantaneous centre of rotation for the other steered wheels "
                    f"{[c.lines[2].name for c in self.concurrency]} (for a car-like base: a steered wheel on the "
                    "rear axle line; the front axle must be apart from the rear one). Check the joints' origins, or "
                    "name other independent_steering=[...] joints (not on one axle line)"
                )
        coord_idx = [c.index for c in self.concurrency]
        self.configuration_indices = np.array(
            [2] + [c.swivel_index for c in self.casters] + [s.steer_index for s in self.steered], dtype=int
        )
        # rows: fixed wheels (independent ones), casters, mimics, steered, concurrency
        rows, row_coord = self._rows_with_coordinates(q0)
        keep = list(_independent_rows(rows[:n_fixed_rows])) + list(range(n_fixed_rows, len(rows)))
        self.row_indices = np.array(keep, dtype=int)
        self.k = len(keep)
        row_coord = row_coord[self.row_indices]
        wheel_idx = [w.index for w in wheels] + [i for s in self.steered for i in s.wheel_indices]
        candidates = [*wheel_idx, 2]
        all_dep = list(BASE) + wheel_idx + coord_idx + caster_idx + [m.index for m in self.mimics]
        delta_m = len(all_dep) - self.k
        self.delta_m = delta_m
        if delta_m < 1:
            raise PlatformError(
                f"{type(platform).__name__}: the steered wheels {names} and fixed wheels {list(platform.wheel_names)} "
                "leave the base no motion without slipping; check the wheel placement"
            )
        samples = [self._consistent_sample(np.random.default_rng(s)) for s in range(3)]
        probe = self._make_basis(row_coord, all_dep, [], q0)  # A_body only
        A_samples = [probe.matrix(q) for q in samples]

        def regular(eta):
            dep = [i for i in all_dep if i not in eta]
            return all(np.linalg.cond(A[:, dep]) < 1e8 for A in A_samples)

        by_name = {self._labels[i]: i for i in candidates}
        by_name.setdefault("platform_yaw", 2)
        if platform.drive is not None:
            unknown = [d for d in platform.drive if d not in by_name]
            if unknown or len(platform.drive) != delta_m:
                raise PlatformError(
                    f"{type(platform).__name__}: drive={list(platform.drive)} must name {delta_m} joint(s) (the "
                    f"degree of mobility of this base) among the wheel joints {[self._labels[i] for i in wheel_idx]} "
                    "or 'platform_yaw'" + (f"; unknown: {unknown}" if unknown else "")
                )
            eta = [by_name[d] for d in platform.drive]
            if not regular(eta):
                raise PlatformError(
                    f"{type(platform).__name__}: the speeds of drive={list(platform.drive)} do not determine the "
                    "base's motion; name other wheel joints (or 'platform_yaw')"
                )
        else:
            eta = next((list(c) for c in itertools.combinations(candidates, delta_m) if regular(c)), None)
            if eta is None:
                raise PlatformError(
                    f"{type(platform).__name__}: no choice of {delta_m} wheel speeds determines the base's motion; "
                    "check the wheel placement"
                )
        dep = np.array([i for i in all_dep if i not in eta], dtype=int)
        self.dependent_indices = dep
        self._dep = dep
        indep = np.setdiff1d(np.arange(n), dep)
        self.independent_indices = indep
        self.nv = len(indep)
        self._G_body = np.zeros((0, 3))
        self._W = np.zeros((len(wheels), 3))
        self.k_kinematic = 0
        self.caster_basis = self._make_basis(row_coord, dep, indep, q0)
        self._check_basis(samples)

    # -- rows -----------------------------------------------------------------------------------
    def _rows_with_coordinates(self, q_pin):
        rows = self._all_rows(q_pin)
        coord = [-1] * self._n_wheel_rows
        coord += [c.swivel_index for c in self.casters for _ in (0, 1)]
        coord += [-1] * len(self.mimics)
        for s in self.steered:
            coord += [s.steer_index] * (len(s.wheels) + (1 if s.independent else 0))
        coord += [-2] * len(self.concurrency)
        return rows, np.array(coord, dtype=int)

    def _beta_of(self, q_pin: np.ndarray) -> np.ndarray:
        q = np.zeros(self.n)
        for s in self.steered:
            j = self._model.joints[s.steer_id]
            q[s.steer_index] = math.atan2(q_pin[j.idx_q + 1], q_pin[j.idx_q]) if j.nq == 2 else q_pin[j.idx_q]
        return q

    def _all_rows(self, q_pin: np.ndarray, qdot: np.ndarray | None = None):
        """Stacked rows: fixed wheels, casters, mimics (the base class), steered wheels, concurrency."""
        out = super()._all_rows(q_pin, qdot)
        A, dA = (out, None) if qdot is None else out
        model, data = self._model, self._data
        rows, drows = [A], [dA]
        for s in self.steered:
            for k, (jid, idx, r) in enumerate(zip(s.wheel_ids, s.wheel_indices, s.radius, strict=True)):
                J = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
                axis = J[3:, idx].copy()
                nrm = np.linalg.norm(axis)
                axis /= nrm
                if abs(axis[2]) > 1e-6:
                    raise WheelError(s.wheels[k], f"its axis {np.round(axis, 6)} is not horizontal")
                Jc = J[:3] + r * (_SKEW_Z @ J[3:])
                t = _z_cross(axis)
                dirs = [t] + ([axis] if k == 0 and s.independent else [])
                for d in dirs:
                    rows.append((d @ Jc)[None])
                if qdot is not None:
                    dJ = pin.getJointJacobianTimeVariation(model, data, jid, pin.LOCAL_WORLD_ALIGNED)
                    daxis = dJ[3:, idx] / nrm
                    daxis = daxis - axis * (axis @ daxis)
                    dJc = dJ[:3] + r * (_SKEW_Z @ dJ[3:])
                    dt = _z_cross(daxis)
                    ddirs = [(t, dt)] + ([(axis, daxis)] if k == 0 and s.independent else [])
                    for d, dd in ddirs:
                        drows.append((dd @ Jc + d @ dJc)[None])
        if self.concurrency:
            q = self._beta_of(q_pin)
            for c in self.concurrency:
                row = np.zeros((1, self.n))
                drow = np.zeros((1, self.n))
                for m in c.indices:
                    row[0, m] = c.partial(q, (m,))
                    if qdot is not None:
                        drow[0, m] = sum(c.partial(q, (m, i)) * qdot[i] for i in c.indices)
                rows.append(row)
                drows.append(drow)
        A = np.vstack(rows)
        return A if qdot is None else (A, np.vstack(drows))

    # -- the closed-form basis -------------------------------------------------------------------
    def _consistent_sample(self, rng: np.random.Generator) -> np.ndarray:
        q = np.zeros(self.n)
        for s in self.steered:
            q[s.steer_index] = rng.uniform(-0.6, 0.6)
        for i in [c.swivel_index for c in self.casters]:
            q[i] = rng.uniform(-math.pi, math.pi)
        return self.consistent(q)

    def consistent(self, q: np.ndarray) -> np.ndarray:
        """q with every coordinated steering angle set from the ICR of its defining lines (a copy)."""
        q = np.array(q, dtype=float)
        for c in self.concurrency:
            q[c.index] = c.solve(q)
        return q

    def _make_basis(self, row_coord, dep, indep, q0) -> SteeredBasis:
        # A_body(β) = R0 + cos β Rc + sin β Rs row by row, from the Pinocchio rows at β = 0, π/2, π
        def rows_at(beta_value: float | None, index: int | None) -> np.ndarray:
            q = np.zeros(self.n)
            if index is not None:
                q[index] = beta_value
            return self._rows_with_coordinates(self._to_pin(q))[0][self.row_indices]

        r0 = rows_at(None, None)
        R0, Rc, Rs = r0.copy(), np.zeros_like(r0), np.zeros_like(r0)
        for i in sorted({int(c) for c in row_coord if c >= 0}):
            rows = np.flatnonzero(row_coord == i)
            r90, r180 = rows_at(math.pi / 2, i), rows_at(math.pi, i)
            R0[rows] = 0.5 * (r0[rows] + r180[rows])
            Rc[rows] = 0.5 * (r0[rows] - r180[rows])
            Rs[rows] = r90[rows] - R0[rows]
        conc_rows = np.flatnonzero(row_coord == -2)
        R0[conc_rows] = 0.0
        return SteeredBasis(
            self.n,
            R0,
            Rc,
            Rs,
            np.where(row_coord >= 0, row_coord, -1),
            list(zip(conc_rows.tolist(), self.concurrency, strict=True)),
            dep,
            indep,
            [int(i) for i in self.configuration_indices if i != 2],
            self._labels,
        )

    def _check_basis(self, samples) -> None:
        """The closed form against the Pinocchio rows, F against the Jacobian-based basis."""
        cb = self.caster_basis
        for k, q in enumerate(samples):
            q = q.copy()
            q[2] = 0.7 * k - 0.5
            qp = self._to_pin(q)
            A_pin = self.matrix(qp)
            qb = q.copy()
            qb[2] = 0.0
            A_closed = cb.matrix(qb)
            c, s = math.cos(q[2]), math.sin(q[2])
            A_rot = A_closed.copy()
            A_rot[:, 0], A_rot[:, 1] = c * A_closed[:, 0] - s * A_closed[:, 1], s * A_closed[:, 0] + c * A_closed[:, 1]
            err = np.abs(A_rot - A_pin).max()
            F_err = np.abs(self.basis_at(q) - self._basis_general(qp)).max()
            if err > 1e-9 or F_err > 1e-8:
                raise PlatformError(
                    "the steered wheels' closed-form constraint disagrees with their Jacobians "
                    f"(by {max(err, F_err):.3g}); check that each steering axis is vertical and carries its "
                    "wheels directly"
                )

    def _solve_dependent(self, A: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        try:
            return np.linalg.solve(A[:, self._dep], rhs)
        except np.linalg.LinAlgError as exc:
            raise SingularConfigurationError(
                "the constraint block A_d of the steered base's dependent coordinates",
                np.inf,
                "the instantaneous centre of rotation lies on a drive wheel's contact or two defining axle lines "
                "coincide",
            ) from exc

    # -- the wheel-free (planning) form does not apply ------------------------------------------------
    def _no_planning(self, *_args, **_kwargs):
        raise PlatformError(
            "a base with steered wheels has no wheel-free kinematic form yet (its steering angles are "
            "configuration coordinates): use the full dynamics (robot.F, simulate, the optimal control models)"
        )

    no_slip_base_rows = _no_planning
    no_slip_base_rows_derivative = _no_planning
    wheel_rates = _no_planning


__all__ = ["SteeredConstraint"]
