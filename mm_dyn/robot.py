"""The :class:`MobileManipulator`: Pinocchio model, minimal coordinates, constraints, dynamics.

Build one with :func:`mm_dyn.load` or :func:`mm_dyn.compose` (:mod:`mm_dyn.loading`);
the coordinates are described in :mod:`mm_dyn.coordinates`, the wheel model in
:mod:`mm_dyn.platforms` and :mod:`mm_dyn.constraints`, the dynamics in
:mod:`mm_dyn.dynamics`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ._indexing import index_or_slice
from ._validation import as_positive, as_vector
from .body_frame_derivatives import BodyFrameDerivativesMixin
from .constraints import BASE, MimicJoint, PlatformConstraint, ResolvedCaster, ResolvedWheel
from .contact.mixin import GroundContactMixin
from .coordinates import CoordinatesMixin
from .derivatives import DerivativesMixin
from .dynamics import DynamicsMixin
from .exceptions import (
    FrameNotFoundError,
    InvalidArgumentError,
    JointNotFoundError,
    PlatformError,
    URDFError,
    WheelError,
)
from .kinematics import KinematicsMixin
from .platforms import Platform
from .skid_steer import SkidSteer, SkidSteerConstraint
from .steered_constraint import SteeredConstraint
from .urdf_model import BASE_JOINT_NAMES, PLATFORM_FRAME, MimicSpec, find_frame
from .wheel_geometry import resolve_steered, resolve_wheels

if TYPE_CHECKING:
    from .description import Description


class MobileManipulator(
    CoordinatesMixin,
    KinematicsMixin,
    DynamicsMixin,
    DerivativesMixin,
    BodyFrameDerivativesMixin,
    GroundContactMixin,
):
    """A mobile manipulator: Pinocchio model, minimal coordinates, constraints, dynamics.

    Build one with :func:`load` or :func:`compose`.

    Attributes:
        name: Robot name.
        model: The ``pinocchio.Model``; joints 1-3 are the planar base
            ``platform_x``, ``platform_y`` (prismatic [m]) and ``platform_yaw``
            (revolute [rad]).
        data: A ``pinocchio.Data`` for it.
        platform: The platform specification.
        constraint: The resolved :class:`~mm_dyn.constraints.PlatformConstraint`.
        end_effector: Name of the end-effector frame.
        coordinate_names: Names of the entries of q (n of them).
        input_names: Actuated joints, in the order of tau (nu of them).
        wheel_names: Wheel joints.
        reduced_velocity_names: Names of the entries of v (nv of them).
        n, nv, nu, k: Numbers of coordinates, reduced velocities, inputs and
            independent constraint rows.
        base_indices, wheel_indices, platform_indices, arm_indices,
        input_indices, independent_indices: Index arrays into q.
        damping: Viscous friction coefficient of every coordinate [N·m·s/rad or N·s/m].
    """

    def __init__(
        self,
        name: str,
        model: pin.Model,
        platform: Platform,
        wheel_radii: dict[str, float | None],
        end_effector: str,
        *,
        visual_builder=None,
        friction: bool = True,
        source: str | None = None,
        mimics: Sequence[MimicSpec] = (),
        passive_joints: Sequence[str] = (),
        locked_joints: dict[str, float] | None = None,
        descriptions: Sequence[Description] = (),
    ) -> None:
        self.name = name
        self.model = model
        self.data = model.createData()
        self.platform = platform
        self.source = source
        #: the descriptions the robot was read from (one, or the platform's and the arm's for compose)
        self.descriptions: tuple[Description, ...] = tuple(descriptions)
        self._visual_builder = visual_builder
        self._visual_model = None
        self._mimic_specs = tuple(mimics)
        self.passive_joints: tuple[str, ...] = tuple(passive_joints)
        self.locked_joints: dict[str, float] = dict(locked_joints or {})
        if model.nq == 0 or tuple(model.names[1:4]) != BASE_JOINT_NAMES:
            raise URDFError(name, "the model must start with the planar base joints " + ", ".join(BASE_JOINT_NAMES))
        self._setup_coordinates()
        self._setup_wheels(wheel_radii)
        self._setup_end_effector(end_effector)
        self.damping = np.array(model.damping, dtype=float) if friction else np.zeros(self.n)
        self._setup_dynamics()
        self._setup_steered_dynamics()

    @property
    def damping(self) -> np.ndarray:
        """Viscous friction coefficient of every coordinate, shape (n,) [N·m·s/rad or N·s/m]."""
        return self._damping

    def without_friction(self) -> MobileManipulator:
        """An independent copy of this robot (its own Pinocchio model) with zero joint damping."""
        return MobileManipulator(
            self.name,
            self.model.copy(),
            self.platform,
            self._radii(),
            self.end_effector,
            visual_builder=self._visual_builder,
            friction=False,
            source=self.source,
            mimics=self._mimic_specs,
            passive_joints=self.passive_joints,
            locked_joints=self.locked_joints,
            descriptions=self.descriptions,
        )

    def refresh(self) -> None:
        """Rebuild what is derived from :attr:`model` after editing it in place.

        The fast path of the full dynamics and the ``"decoupled"`` variant use
        copies of the model built at load time (a platform-frame base, a platform
        without its arm). After changing ``robot.model`` (inertias, gravity,
        armature), call ``robot.refresh()`` so that every call sees the change. The
        viscous damping is the robot's own, set with ``robot.damping = ...`` (no refresh
        needed); ``robot.model.damping`` is read once, when the robot is loaded.
        """
        damping = self._damping.copy()
        self.data = self.model.createData()
        self._setup_wheels(self._radii())
        self._setup_dynamics()
        self._setup_steered_dynamics()
        self.damping = damping

    @damping.setter
    def damping(self, value) -> None:
        value = as_vector("damping", value, self.n, self.coordinate_names)
        if np.any(value < 0):
            raise InvalidArgumentError("damping", value, "non-negative viscous coefficients")
        if np.any(value[:3] != 0):
            raise InvalidArgumentError(
                "damping", value, "zero on the planar base coordinates (platform_x, platform_y, platform_yaw)"
            )
        self._damping = value.copy()
        self._neg_damping = -self._damping  # for the fast path's E tau - D nu
        self._has_friction = bool(np.any(value != 0.0))
        self._constant_products = None  # D Ñ and its projections, rebuilt by the derivatives when needed

    # ---------------------------------------------------------------------------------------
    def _setup_coordinates(self) -> None:
        m = self.model
        names, plain_q, plain_v, cont_q, cont_v = [], [], [], [], []
        self._joint_of_index: list[int] = []
        for jid in range(1, m.njoints):
            j = m.joints[jid]
            if j.nv != 1:
                raise URDFError(
                    self.name,
                    f"joint {m.names[jid]!r} ({j.shortname()}) has {j.nv} degrees of freedom; mm-dyn supports "
                    "1-DOF joints (revolute, continuous, prismatic) besides its own planar base",
                )
            names.append(m.names[jid])
            self._joint_of_index.append(jid)
            if j.nq == 1:
                plain_q.append(j.idx_q)
                plain_v.append(j.idx_v)
            else:
                cont_q.append(j.idx_q)
                cont_v.append(j.idx_v)
        self.coordinate_names: tuple[str, ...] = tuple(names)
        self.n = m.nv
        self._plain_q = np.array(plain_q, dtype=int)
        self._plain_v = np.array(plain_v, dtype=int)
        self._cont_q = np.array(cont_q, dtype=int)
        self._cont_v = np.array(cont_v, dtype=int)
        self._has_cont = len(cont_q) > 0
        # the same index sets as slices where they are evenly spaced, for _to_pin (called at every
        # integration stage): basic indexing costs a fraction of a gather
        self._pin_index = (
            index_or_slice(self._plain_q, strided=True),
            index_or_slice(self._plain_v, strided=True),
            index_or_slice(self._cont_v, strided=True),
            index_or_slice(self._cont_q, strided=True),
            index_or_slice(self._cont_q + 1, strided=True),
        )
        self.base_indices = np.array(BASE, dtype=int)
        lo = np.full(self.n, -np.inf)
        hi = np.full(self.n, np.inf)
        lo[self._plain_v] = m.lowerPositionLimit[self._plain_q]
        hi[self._plain_v] = m.upperPositionLimit[self._plain_q]
        big = np.abs(lo) > 1e300
        lo[big] = -np.inf
        big = np.abs(hi) > 1e300
        hi[big] = np.inf
        self.lower_limits = lo
        self.upper_limits = hi

    def _index_of_joint(self, name: str, role: str = "joint") -> int:
        if not isinstance(name, str) or name not in self.coordinate_names:
            fixed = isinstance(name, str) and self.model.existFrame(name, pin.FrameType.FIXED_JOINT)
            if fixed and name not in {f.name for f in self.model.frames if f.type == pin.FrameType.JOINT}:
                # a fixed joint of the URDF is a frame, not a coordinate: say so rather than "unknown"
                kind = "a wheel" if "wheel" in role else f"a {role}"
                raise WheelError(name, f"it is a fixed joint; {kind} must be a revolute or continuous joint")
            raise JointNotFoundError(str(name), self.coordinate_names, role)
        return self.coordinate_names.index(name)

    def _radii(self) -> dict[str, float]:
        out = {w.joint: w.radius for w in self.wheels}
        out.update({c.wheel: c.radius for c in self.casters})
        out.update({w: r for s in self.steered for w, r in zip(s.wheels, s.radius, strict=True)})
        return out

    def _setup_steered_dynamics(self) -> None:
        if self.steered:  # the KKT solve with the platform-frame rows A_b(β) (mm_dyn.body_frame_path)
            self._setup_steered_fast_path()

    def _setup_wheels(self, wheel_radii: dict[str, float | None]) -> None:
        m = self.model
        resolved, casters = resolve_wheels(m, self.platform, wheel_radii, self._index_of_joint, self._joint_of_index)
        self.wheels: tuple[ResolvedWheel, ...] = tuple(resolved)
        self.casters: tuple[ResolvedCaster, ...] = tuple(casters)
        self.wheel_names: tuple[str, ...] = tuple(w.joint for w in resolved)
        self.wheel_indices = np.array([w.index for w in resolved], dtype=int)
        self.caster_indices = np.array([i for c in casters for i in (c.swivel_index, c.wheel_index)], dtype=int)
        steered = resolve_steered(m, self.platform, wheel_radii, self._index_of_joint, self._joint_of_index)
        self.steered_indices = np.array([i for s in steered for i in (s.steer_index, *s.wheel_indices)], dtype=int)
        self._kinematic = np.setdiff1d(np.arange(self.n), self.wheel_indices)  # kinematic_indices, once
        self.mimic_joints: tuple[MimicJoint, ...] = tuple(
            MimicJoint(
                s.joint,
                self._index_of_joint(s.joint),
                s.primary,
                self._index_of_joint(s.primary),
                s.multiplier,
                s.offset,
            )
            for s in self._mimic_specs
        )
        platform_idx = np.concatenate(
            [
                self.base_indices,
                np.sort(self.wheel_indices),
                np.sort(self.caster_indices),
                np.sort(self.steered_indices),
            ]
        )
        self.platform_indices = platform_idx.astype(int)
        self.arm_indices = np.setdiff1d(np.arange(self.n), self.platform_indices)
        if isinstance(self.platform, SkidSteer):
            self.constraint = SkidSteerConstraint(m, self.platform, resolved, self.mimic_joints, self._to_pin)
        elif steered:
            self.constraint = SteeredConstraint(
                m, self.platform, resolved, casters, self.mimic_joints, self._to_pin, steered, self.coordinate_names
            )
        else:
            self.constraint = PlatformConstraint(m, self.platform, resolved, casters, self.mimic_joints, self._to_pin)
        #: The steered wheels (:class:`~mm_dyn.resolved.ResolvedSteered`), with their ``independent`` flags.
        self.steered = getattr(self.constraint, "steered", ())
        self.k = self.constraint.k
        self.independent_indices = self.constraint.independent_indices
        self.nv = self.constraint.nv
        self.reduced_velocity_names = tuple(self.coordinate_names[i] for i in self.independent_indices)
        not_inputs = {m.index for m in self.mimic_joints}
        not_inputs |= {self._index_of_joint(j) for j in self.passive_joints}
        not_inputs |= {i for c in casters if not c.actuated for i in (c.swivel_index, c.wheel_index)}
        if len(resolved) or len(casters) or len(steered):
            not_inputs |= set(BASE)
        self.input_indices = np.array([i for i in range(self.n) if i not in not_inputs], dtype=int)
        self.input_names = tuple(self.coordinate_names[i] for i in self.input_indices)
        self.nu = len(self.input_indices)

    def _setup_end_effector(self, end_effector: str) -> None:
        m = self.model
        frames = [f.name for f in m.frames]
        fid = find_frame(m, end_effector)
        if fid is None:
            raise FrameNotFoundError(str(end_effector), [f for f in frames if f != "universe"])
        self.end_effector = end_effector
        self.ee_frame_id = fid
        self.platform_frame_id = find_frame(m, PLATFORM_FRAME)

    # -- constraints -----------------------------------------------------------------------
    def constraint_matrix(self, q: np.ndarray) -> np.ndarray:
        """A(q) ∈ R^{k×n}: the wheels' no-slip rows, A(q) q' = 0, from frame Jacobians [1 or m]."""
        q = self._check_q(q)
        return self.constraint.matrix(self._to_pin(q))

    def constraint_matrix_partials(self, q: np.ndarray) -> np.ndarray:
        """∂A/∂q_i ∈ R^{n×k×n}, exact: entry [i] is the derivative of :meth:`constraint_matrix` along q_i."""
        return self.constraint.matrix_partials(self._check_q(q))

    def consistent_steering(self, q: np.ndarray) -> np.ndarray:
        """q with every coordinated steering angle set to meet the others' instantaneous centre of rotation.

        On a base with several steered wheels (:mod:`mm_dyn.steering`), the independent
        steering angles (and a fixed axle) set the ICR; each coordinated steering angle
        β_k is set, in closed form, to the angle nearest to q[β_k] whose axle line passes
        through it. Returns a copy (equal to q where there are no coordinated wheels).
        """
        q = self._check_q(q)
        cons = self.constraint
        return cons.consistent(q) if isinstance(cons, SteeredConstraint) else q.copy()

    def _mimic_consistent(self, q: np.ndarray) -> np.ndarray:
        # neutral() and random_configuration(): mimic joints, and the coordinated steering angles
        q = super()._mimic_consistent(q)
        cons = getattr(self, "constraint", None)
        return cons.consistent(q) if isinstance(cons, SteeredConstraint) else q

    def _check_steering(self, q: np.ndarray) -> None:
        cb = self.constraint.caster_basis
        if self.steered and cb is not None:
            cb.check_consistent(q)

    def F(self, q: np.ndarray) -> np.ndarray:
        """F(q) ∈ R^{n×nv}: q' = F(q) v, a basis of the null space of A(q) (Eq. 10).

        Raises:
            InconsistentSteeringError: a coordinated steering angle disagrees with the others'
                instantaneous centre of rotation (:meth:`consistent_steering` sets them).
        """
        q = self._check_q(q)
        self._check_steering(q)
        return self.constraint.basis_at(q)

    def F_dot(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """F'(q, v) ∈ R^{n×nv}: time derivative of F along q' = F v [1/s]."""
        q = self._check_q(q)
        v = self._check_v(v)
        F = self.constraint.basis_at(q)
        return self.constraint.basis_dot(q, F @ v)

    def F_partials(self, q: np.ndarray) -> np.ndarray:
        """∂F/∂q_i ∈ R^{n×n×nv}, exact: entry [i] is the derivative of :meth:`F` along q_i."""
        return self.constraint.basis_partials(self._check_q(q))

    def qdot(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """q' = F(q) v ∈ R^n."""
        return self.F(q) @ self._check_v(v)

    def reduced_velocity(self, q: np.ndarray, qdot: np.ndarray, tol: float = 1e-8) -> np.ndarray:
        """v = q'[independent] ∈ R^{nv} for a q' that satisfies A(q) q' = 0.

        Raises:
            InvalidArgumentError: if ``|A(q) q'| > tol``: the velocity slips.
        """
        q = self._check_q(q)
        qdot = self._check_qdot(qdot)
        tol = as_positive("tol", tol)
        res = self.constraint.matrix(self._to_pin(q)) @ qdot
        if res.size and np.abs(res).max() > tol:
            raise InvalidArgumentError(
                "qdot",
                qdot,
                f"a velocity that satisfies the wheel constraints (|A q'| = {np.abs(res).max():.3g} > {tol})",
            )
        return qdot[self.independent_indices].copy()

    # -- wheel-free (kinematic) coordinates, for planning --------------------------------------
    @property
    def kinematic_indices(self) -> np.ndarray:
        """Indices of the kinematic coordinates (platform pose and arm joints, no wheels) in q.

        Raises:
            PlatformError: the robot has casters or mimic joints, whose coordinates the wheel-free
                (planning) form does not reconstruct yet.
        """
        if len(self.casters) or len(self.mimic_joints) or len(self.steered):
            raise PlatformError(
                f"robot {self.name!r} has "
                + ("casters" if len(self.casters) else "steered wheels" if len(self.steered) else "mimic joints")
                + ": the wheel-free kinematic coordinates used by planning do not reconstruct their "
                "dependent coordinates yet; plan on a model without them (locked_joints=[...] for mimic joints) "
                "or use the full dynamics (robot.F, simulate)"
            )
        return self._kinematic.copy()

    def no_slip_matrix(self, q: np.ndarray) -> np.ndarray:
        """G(q) ∈ R^{k_g×n_k}: no-slip constraints G(q) q'_k = 0 on the kinematic coordinates (Eq. 5).

        The wheel speeds are eliminated; q'_k = q'[kinematic_indices]. A differential
        drive gives one row (the lateral no-slip of its axle; proportional to
        [sin phi, -cos phi, 0, ..., 0] when the root link's origin is on the axle, Eq. 5),
        an omnidirectional platform none.
        """
        q = self._check_q(q)
        Gb = self.constraint.no_slip_base_rows(q[2])
        G = np.zeros((Gb.shape[0], len(self.kinematic_indices)))
        G[:, :3] = Gb
        return G

    def no_slip_matrix_derivative(self, q: np.ndarray) -> np.ndarray:
        """∂G/∂q_k ∈ R^{n_k×k_g×n_k}: entry [i] is the derivative of :meth:`no_slip_matrix` along q_k,i.

        G depends on the heading phi (q_k,2) alone, so only entry [2] is non-zero, and it
        is exact: G's base block is a rotation by phi of constant platform-frame rows.
        With it, (G(q) q')' = G' q' + G q'' where G' = Σ_i ∂G/∂q_k,i q'_k,i = (∂G/∂phi) phi'.
        """
        q = self._check_q(q)
        n_k = len(self.kinematic_indices)
        dGb = self.constraint.no_slip_base_rows_derivative(q[2])
        out = np.zeros((n_k, dGb.shape[0], n_k))
        out[2, :, :3] = dGb
        return out

    def wheel_speeds(self, q: np.ndarray, base_rates: np.ndarray) -> np.ndarray:
        """Wheel speeds [rad/s], in the order of :attr:`wheel_names`, for base rates (x', y', phi')."""
        q = self._check_q(q)
        base_rates = as_vector("base_rates", base_rates, 3, ("x'", "y'", "phi'"))
        return self.constraint.wheel_rates(q[2], base_rates)

    def complete_qdot(self, q: np.ndarray, qdot_kinematic: np.ndarray) -> np.ndarray:
        """Full q' ∈ R^n from kinematic rates q'_k (wheel speeds reconstructed by rolling)."""
        q = self._check_q(q)
        qk = as_vector("qdot_kinematic", qdot_kinematic, len(self.kinematic_indices))
        out = np.zeros(self.n)
        out[self.kinematic_indices] = qk
        out[self.wheel_indices] = self.constraint.wheel_rates(q[2], qk[:3])
        return out

    def add_frame(self, name: str, parent: str = PLATFORM_FRAME, translation=(0.0, 0.0, 0.0)) -> int:
        """Add an operational frame rigidly attached to a frame (default: the platform).

        Args:
            name: New frame name (must not exist yet).
            parent: Existing frame it is attached to.
            translation: Its position in the parent frame, shape (3,) [m].

        Returns:
            The Pinocchio frame index.
        """
        if self.model.existFrame(name):
            raise InvalidArgumentError("name", name, "a frame name the model does not have yet")
        pid = self.frame_id(parent)
        pf = self.model.frames[pid]
        t = as_vector("translation", translation, 3)
        placement = pf.placement * pin.SE3(np.eye(3), t)
        fid = self.model.addFrame(pin.Frame(name, pf.parentJoint, pid, placement, pin.FrameType.OP_FRAME))
        self.data = self.model.createData()
        self.constraint._data = self.model.createData()
        return fid

    def summary(self) -> str:
        """Human-readable summary: coordinates, inputs, masses, wheel geometry."""
        m = self.model
        lines = [
            f"{self.name}: n = {self.n} coordinates, nv = {self.nv} reduced velocities, nu = {self.nu} inputs, "
            f"k = {self.k} constraints ({type(self.platform).__name__})"
        ]
        lines.append("  coordinates q: " + ", ".join(self.coordinate_names))
        lines.append("  reduced velocity v: " + ", ".join(self.reduced_velocity_names))
        lines.append("  inputs tau: " + ", ".join(self.input_names))
        not_inputs = [c for i, c in enumerate(self.coordinate_names) if i not in set(self.input_indices.tolist())]
        lines.append("  not inputs: " + (", ".join(not_inputs) or "none"))
        if self.passive_joints:
            lines.append("  passive joints: " + ", ".join(self.passive_joints))
        for mj in self.mimic_joints:
            lines.append(f"  mimic joint {mj.joint} = {mj.multiplier:.4g} * {mj.primary} + {mj.offset:.4g}")
        if self.locked_joints:
            shown = ", ".join(f"{k}={v:.4g}" for k, v in list(self.locked_joints.items())[:12])
            more = f", ... ({len(self.locked_joints)} in all)" if len(self.locked_joints) > 12 else ""
            lines.append(f"  locked joints: {shown}{more}")
        plat_mass = sum(m.inertias[j].mass for j in range(1, 4))
        wheel_ids = [w.joint_id for w in self.wheels] + [j for c in self.casters for j in (c.swivel_id, c.wheel_id)]
        wheel_ids += [j for st in self.steered for j in (st.steer_id, *st.wheel_ids)]
        wheel_mass = sum(m.inertias[j].mass for j in wheel_ids)
        total = sum(m.inertias[j].mass for j in range(m.njoints))
        lines.append(
            f"  mass [kg]: total {total:.4g}, platform body {plat_mass:.4g}, wheels and casters {wheel_mass:.4g}, "
            f"arm {total - plat_mass - wheel_mass:.4g}"
        )
        for w in self.wheels:
            c = w.center_in_platform
            lines.append(
                f"  wheel {w.joint}: {w.kind}, radius {w.radius:.4g} m, centre ({c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g}) m, "
                f"axle ({w.axis_in_platform[0]:.3g}, {w.axis_in_platform[1]:.3g}, {w.axis_in_platform[2]:.3g})"
                + (f", roller angle {np.degrees(w.roller_angle):.4g} deg" if w.roller_angle is not None else "")
            )
        if getattr(self.constraint, "skid_steer", False):
            c = self.constraint
            lines.append(
                f"  skid steer (ICR kinematic approximation): track {c.track:.4g} m, effective track "
                f"{c.effective_track:.4g} m, ICR offset {c.icr_offset:.4g} m"
            )
        for st in self.steered:
            role = "independent" if st.independent else "coordinated (ICR)"
            lines.append(
                f"  steered {st.steer} / {', '.join(st.wheels)}: {role} steering, radius {st.radius[0]:.4g} m, "
                f"axis at ({st.axis_point[0]:.4g}, {st.axis_point[1]:.4g}) m"
            )
        for c in self.casters:
            lines.append(
                f"  caster {c.swivel} / {c.wheel}: {'powered' if c.actuated else 'passive'}, radius {c.radius:.4g} m, "
                f"trail {c.trail:.4g} m"
            )
        lines.append(f"  end effector: {self.end_effector}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"MobileManipulator({self.name!r}, n={self.n}, nv={self.nv}, nu={self.nu}, platform={self.platform!r})"

    # -- visual geometry (lazy: meshes are read only when a viewer asks) --------------------
    @property
    def visual_model(self) -> pin.GeometryModel:
        """Pinocchio visual ``GeometryModel`` of the robot (built on first use)."""
        if self._visual_model is None:
            if self._visual_builder is None:
                raise URDFError(self.name, "this robot was built without visual geometry")
            self._visual_model = self._visual_builder()
        return self._visual_model


# load and compose live in mm_dyn.loading; re-exported here for ``from mm_dyn.robot import load``.
from .bundled import BUNDLED, bundled_robots, example_robot_data_urdf, urdf_directory  # noqa: E402
from .loading import compose, load  # noqa: E402

__all__ = [
    "BUNDLED",
    "MobileManipulator",
    "bundled_robots",
    "compose",
    "example_robot_data_urdf",
    "load",
    "urdf_directory",
]
