"""Loading a mobile manipulator from its URDF: :func:`load`, :func:`compose`, :class:`MobileManipulator`.

The user-facing configuration is the paper's minimal coordinates

.. math:: q = [x, y, \\varphi, \\ldots] \\in \\mathbb{R}^n

the platform pose (x, y [m], phi [rad]) followed by every joint of the URDF in
Pinocchio's order (wheel angles and arm joints, one float each, [m] or [rad]).
Its time derivative q' is Pinocchio's velocity vector, so Jacobians and mass
matrices from Pinocchio are taken with respect to q directly. Pinocchio's own
configuration differs only for continuous joints, stored there as (cos, sin):
:meth:`MobileManipulator.to_pinocchio` converts.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ._validation import as_positive, as_vector
from .constraints import BASE, PlatformConstraint, ResolvedWheel
from .derivatives import DerivativesMixin
from .dynamics import MODEL_VARIANTS, DynamicsMixin
from .exceptions import (
    FrameNotFoundError,
    InvalidArgumentError,
    JointNotFoundError,
    UnknownRobotError,
    URDFError,
    WheelError,
)
from .kinematics import KinematicsMixin
from .platforms import DifferentialDrive, Omnidirectional, Platform, Wheel

BASE_JOINT_NAMES: tuple[str, str, str] = ("platform_x", "platform_y", "platform_yaw")
PLATFORM_FRAME = "platform"


@dataclass(frozen=True)
class _Bundled:
    file: str
    platform: Platform
    end_effector: str
    description: str


BUNDLED: dict[str, _Bundled] = {
    "planar_2dof": _Bundled(
        "planar_2dof.urdf",
        DifferentialDrive("left_wheel_joint", "right_wheel_joint"),
        "tool",
        "differential-drive platform and planar 2-link arm (paper Fig. 2)",
    ),
    "omni_3dof": _Bundled(
        "omni_3dof.urdf",
        Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "tool",
        "omnidirectional platform, 3-DOF arm, Table 1 (estimated) parameters (paper Fig. 1b)",
    ),
    "omni_platform": _Bundled(
        "omni_platform.urdf",
        Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "arm_mount",
        "the omni_3dof platform alone, to mount an arm on with compose() (frame 'arm_mount')",
    ),
    "omni_3dof_real": _Bundled(
        "omni_3dof_real.urdf",
        Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "tool",
        "omnidirectional platform, 3-DOF arm, Table 2 (real) parameters",
    ),
}


def urdf_directory() -> Path:
    """Directory holding the bundled URDF files."""
    here = Path(__file__).resolve().parent
    for cand in (here / "urdf", here.parent / "urdf"):
        if (cand / "planar_2dof.urdf").is_file():
            return cand
    raise URDFError("urdf/", "the bundled robot descriptions are missing from the installation")


def bundled_robots() -> tuple[str, ...]:
    """Names of the bundled robots, for :func:`load`."""
    return tuple(sorted(BUNDLED))


def example_robot_data_urdf(name: str) -> tuple[Path, list[str]]:
    """Path of an example-robot-data robot's URDF and the package directories of its meshes.

    Args:
        name: A robot name of example-robot-data, for example ``"tiago"``, ``"ur5"``,
            ``"panda"``.

    Returns:
        (urdf_path, package_dirs) for :func:`load` or :func:`compose`.
    """
    try:
        from example_robot_data import robots_loader
    except ImportError as exc:
        raise URDFError(name, "example-robot-data is not installed: pip install example-robot-data-loaders") from exc
    loaders = {k.lower(): v for k, v in robots_loader.ROBOTS.items()} if hasattr(robots_loader, "ROBOTS") else {}
    loader = loaders.get(name.lower())
    if loader is None:
        raise UnknownRobotError(name, sorted(loaders))
    sub = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    try:
        model_path = Path(robots_loader.getModelPath(sub))
    except OSError as exc:
        raise URDFError(name, f"example-robot-data has no file {sub!r}") from exc
    return model_path / sub, [str(model_path), str((model_path / "../..").resolve())]


def _build_urdf_model(path: Path) -> pin.Model:
    if path.is_dir():
        raise URDFError(str(path), "it is a directory, not a URDF file")
    if not path.is_file():
        raise URDFError(str(path), "no such file")
    text = path.read_text(errors="replace")
    if "<robot" not in text:
        raise URDFError(str(path), "not a URDF file (no <robot> element)")
    try:
        return pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise URDFError(str(path), f"Pinocchio's URDF parser failed: {exc}") from exc


def _base_model() -> tuple[pin.Model, int]:
    base = pin.Model()
    parent = 0
    for jm, name in zip((pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()), BASE_JOINT_NAMES, strict=True):
        parent = base.addJoint(parent, jm, pin.SE3.Identity(), name)
        base.addJointFrame(parent)
    frame = base.addFrame(
        pin.Frame(
            PLATFORM_FRAME, parent, base.getFrameId(BASE_JOINT_NAMES[2]), pin.SE3.Identity(), pin.FrameType.OP_FRAME
        )
    )
    return base, frame


def _wheel_radius_from_urdf(path: Path, joint: str) -> float | None:
    """Radius of the largest cylinder in the wheel link's collision or visual geometry."""
    import yourdfpy

    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises many types on malformed files
        raise URDFError(str(path), f"yourdfpy could not read it: {exc}") from exc
    j = urdf.joint_map.get(joint)
    if j is None:
        return None
    link = urdf.link_map.get(j.child)
    if link is None:
        return None
    radii = [
        g.geometry.cylinder.radius
        for g in list(link.collisions) + list(link.visuals)
        if g.geometry is not None and g.geometry.cylinder is not None
    ]
    return max(radii) if radii else None


class MobileManipulator(KinematicsMixin, DynamicsMixin, DerivativesMixin):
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
    ) -> None:
        self.name = name
        self.model = model
        self.data = model.createData()
        self.platform = platform
        self.source = source
        self._visual_builder = visual_builder
        self._visual_model = None
        if model.nq == 0 or tuple(model.names[1:4]) != BASE_JOINT_NAMES:
            raise URDFError(name, "the model must start with the planar base joints " + ", ".join(BASE_JOINT_NAMES))
        self._setup_coordinates()
        self._setup_wheels(wheel_radii)
        self._setup_end_effector(end_effector)
        self.damping = np.array(model.damping, dtype=float) if friction else np.zeros(self.n)
        self._setup_dynamics()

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
            {w.joint: w.radius for w in self.wheels},
            self.end_effector,
            visual_builder=self._visual_builder,
            friction=False,
            source=self.source,
        )

    def refresh(self) -> None:
        """Rebuild what is derived from :attr:`model` after editing it in place.

        The fast path of the full dynamics and the ``"decoupled"`` variant use
        copies of the model built at load time (a platform-frame base, a platform
        without its arm). After changing ``robot.model`` (inertias, gravity,
        armature, damping), call ``robot.refresh()`` so that every call sees the change.
        """
        damping = self._damping.copy()
        self.data = self.model.createData()
        self._setup_wheels({w.joint: w.radius for w in self.wheels})
        self._setup_dynamics()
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
        self._has_friction = bool(np.any(value != 0.0))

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
            if role == "wheel joint" and isinstance(name, str) and self.model.existFrame(name):
                frame = self.model.frames[self.model.getFrameId(name)]
                if frame.type == pin.FrameType.FIXED_JOINT:
                    raise WheelError(name, "it is a fixed joint; a wheel must be a revolute or continuous joint")
            raise JointNotFoundError(str(name), self.coordinate_names, role)
        return self.coordinate_names.index(name)

    def _setup_wheels(self, wheel_radii: dict[str, float | None]) -> None:
        m = self.model
        data = m.createData()
        q0 = pin.neutral(m)
        pin.forwardKinematics(m, data, q0)
        resolved = []
        yaw_joint = 3
        for spec in self.platform.wheels:
            idx = self._index_of_joint(spec.joint, "wheel joint")
            jid = self._joint_of_index[idx]
            short = m.joints[jid].shortname()
            if "Revolute" not in short and not short.startswith("JointModelR"):
                raise WheelError(spec.joint, f"it is a {short} joint; a wheel must be a revolute or continuous joint")
            support = [s for s in m.supports[jid] if s not in (0, 1, 2, 3, jid)]
            if support:
                raise WheelError(
                    spec.joint,
                    "it is carried by joint(s) "
                    + ", ".join(repr(m.names[s]) for s in support)
                    + "; wheels must be mounted on the platform body",
                )
            radius = spec.radius if spec.radius is not None else wheel_radii.get(spec.joint)
            if radius is None or not np.isfinite(radius) or radius <= 0:
                raise WheelError(
                    spec.joint,
                    "its radius cannot be read from the URDF (no cylinder geometry on its link); pass it, "
                    "e.g. DifferentialDrive(left_wheel=..., right_wheel=..., radius=0.1) or Wheel(joint, kind, radius)",
                )
            oMw = data.oMi[jid]
            oMp = data.oMi[yaw_joint]
            pMw = oMp.actInv(oMw)
            # spin axis in the platform frame: at q = 0 platform and world axes coincide
            axis = pin.computeJointJacobian(m, data, q0, jid)[3:, idx]
            axis = oMp.rotation.T @ (data.oMi[jid].rotation @ axis)
            axis = axis / np.linalg.norm(axis)
            if abs(axis[2]) > 1e-6:
                raise WheelError(
                    spec.joint, f"its spin axis {np.round(axis, 6).tolist()} in the platform frame is not horizontal"
                )
            resolved.append(ResolvedWheel(spec.joint, jid, idx, spec.kind, float(radius), pMw.translation.copy(), axis))
        self.wheels: tuple[ResolvedWheel, ...] = tuple(resolved)
        self.wheel_names: tuple[str, ...] = tuple(w.joint for w in resolved)
        self.wheel_indices = np.array([w.index for w in resolved], dtype=int)
        self.platform_indices = np.concatenate([self.base_indices, np.sort(self.wheel_indices)]).astype(int)
        self.arm_indices = np.setdiff1d(np.arange(self.n), self.platform_indices)
        self.constraint = PlatformConstraint(m, self.platform, resolved)
        self.k = self.constraint.k
        self.independent_indices = self.constraint.independent_indices
        self.nv = self.constraint.nv
        self.reduced_velocity_names = tuple(self.coordinate_names[i] for i in self.independent_indices)
        if len(resolved) == 0:
            self.input_indices = np.arange(self.n)
        else:
            self.input_indices = np.arange(3, self.n)
        self.input_names = tuple(self.coordinate_names[i] for i in self.input_indices)
        self.nu = len(self.input_indices)

    def _setup_end_effector(self, end_effector: str) -> None:
        m = self.model
        frames = [f.name for f in m.frames]
        if not isinstance(end_effector, str) or not m.existFrame(end_effector):
            raise FrameNotFoundError(str(end_effector), [f for f in frames if f != "universe"])
        self.end_effector = end_effector
        self.ee_frame_id = m.getFrameId(end_effector)
        self.platform_frame_id = m.getFrameId(PLATFORM_FRAME)

    # -- coordinates -----------------------------------------------------------------------
    def to_pinocchio(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration of minimal coordinates ``q`` ∈ R^n (continuous joints as (cos, sin))."""
        q = self._check_q(q)
        return self._to_pin(q)

    def _to_pin(self, q: np.ndarray) -> np.ndarray:
        qp = np.empty(self.model.nq)
        qp[self._plain_q] = q[self._plain_v]
        if self._has_cont:
            a = q[self._cont_v]
            qp[self._cont_q] = np.cos(a)
            qp[self._cont_q + 1] = np.sin(a)
        return qp

    def from_pinocchio(self, q_pin: np.ndarray) -> np.ndarray:
        """Minimal coordinates q ∈ R^n of a Pinocchio configuration (angles of continuous joints in (-pi, pi])."""
        q_pin = as_vector("q_pin", q_pin, self.model.nq)
        q = np.empty(self.n)
        q[self._plain_v] = q_pin[self._plain_q]
        if self._has_cont:
            q[self._cont_v] = np.arctan2(q_pin[self._cont_q + 1], q_pin[self._cont_q])
        return q

    def neutral(self) -> np.ndarray:
        """The zero configuration q = 0 ∈ R^n (clipped into joint limits)."""
        return np.clip(np.zeros(self.n), self.lower_limits, self.upper_limits)

    def random_configuration(self, rng: np.random.Generator | int | None = None, base_range: float = 1.0) -> np.ndarray:
        """A random q ∈ R^n: base x, y uniform in ±``base_range`` [m], angles in their limits or ±pi."""
        rng = np.random.default_rng(rng)
        base_range = as_positive("base_range", base_range)
        lo = np.where(np.isfinite(self.lower_limits), self.lower_limits, -np.pi)
        hi = np.where(np.isfinite(self.upper_limits), self.upper_limits, np.pi)
        lo[:2], hi[:2] = -base_range, base_range
        return rng.uniform(lo, hi)

    def index(self, joint: str) -> int:
        """Index of a joint's coordinate in q."""
        return self._index_of_joint(joint)

    def _check_q(self, q) -> np.ndarray:
        return as_vector(
            "q", q, self.n, self.coordinate_names, "minimal coordinates: " + ", ".join(self.coordinate_names[:8])
        )

    def _check_qdot(self, qdot, name: str = "qdot") -> np.ndarray:
        return as_vector(name, qdot, self.n, self.coordinate_names)

    def _check_v(self, v, name: str = "v") -> np.ndarray:
        return as_vector(
            name,
            v,
            self.nv,
            self.reduced_velocity_names,
            "reduced velocity: " + ", ".join(self.reduced_velocity_names[:8]),
        )

    def _check_tau(self, tau) -> np.ndarray:
        return as_vector("tau", tau, self.nu, self.input_names, "inputs: " + ", ".join(self.input_names[:8]))

    def _check_variant(self, model: str) -> str:
        if model not in MODEL_VARIANTS:
            from .exceptions import ModelVariantError

            raise ModelVariantError(model, MODEL_VARIANTS)
        return model

    # -- constraints -----------------------------------------------------------------------
    def constraint_matrix(self, q: np.ndarray) -> np.ndarray:
        """A(q) ∈ R^{k×n}: the wheels' no-slip rows, A(q) q' = 0, from frame Jacobians [1 or m]."""
        q = self._check_q(q)
        return self.constraint.matrix(self._to_pin(q))

    def F(self, q: np.ndarray) -> np.ndarray:
        """F(q) ∈ R^{n×nv}: q' = F(q) v, a basis of the null space of A(q) (Eq. 10)."""
        q = self._check_q(q)
        return self.constraint.basis(q[2])

    def F_dot(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """F'(q, v) ∈ R^{n×nv}: time derivative of F along q' = F v [1/s]."""
        q = self._check_q(q)
        v = self._check_v(v)
        F = self.constraint.basis(q[2])
        return self.constraint.basis_derivative(q[2], F[2] @ v)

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
        """Indices of the kinematic coordinates (platform pose and arm joints, no wheels) in q."""
        return np.setdiff1d(np.arange(self.n), self.wheel_indices)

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
        plat_mass = sum(m.inertias[j].mass for j in range(1, 4))
        wheel_mass = sum(m.inertias[w.joint_id].mass for w in self.wheels)
        total = sum(m.inertias[j].mass for j in range(m.njoints))
        lines.append(
            f"  mass [kg]: total {total:.4g}, platform body {plat_mass:.4g}, wheels {wheel_mass:.4g}, "
            f"arm {total - plat_mass - wheel_mass:.4g}"
        )
        for w in self.wheels:
            c = w.center_in_platform
            lines.append(
                f"  wheel {w.joint}: {w.kind}, radius {w.radius:.4g} m, centre ({c[0]:.4g}, {c[1]:.4g}, {c[2]:.4g}) m, "
                f"axle ({w.axis_in_platform[0]:.3g}, {w.axis_in_platform[1]:.3g}, {w.axis_in_platform[2]:.3g})"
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


def _resolve_source(source: str | os.PathLike) -> tuple[Path, _Bundled | None]:
    if not isinstance(source, str | os.PathLike):
        raise InvalidArgumentError("source", source, f"a bundled robot name {list(bundled_robots())} or a URDF path")
    if isinstance(source, str) and source in BUNDLED:
        return urdf_directory() / BUNDLED[source].file, BUNDLED[source]
    path = Path(source)
    if path.suffix.lower() in (".urdf", ".xml") or path.exists():
        return path, None
    raise UnknownRobotError(str(source), bundled_robots())


def load(
    source: str | os.PathLike,
    platform: Platform | None = None,
    end_effector: str | None = None,
    *,
    package_dirs: Sequence[str] | None = None,
    friction: bool = True,
    name: str | None = None,
) -> MobileManipulator:
    """Load a mobile manipulator from a bundled name or a URDF file.

    The URDF describes the robot on a fixed base (its root link is the platform
    body); mm-dyn adds the planar base joints ``platform_x``, ``platform_y``,
    ``platform_yaw`` under the root link.

    Args:
        source: A bundled robot name (see :func:`bundled_robots`) or a URDF path.
        platform: The platform specification, e.g.
            ``DifferentialDrive(left_wheel="wheel_left_joint", right_wheel="wheel_right_joint")``
            or ``Omnidirectional(wheels=[...])``. Required for a URDF path.
        end_effector: Name of the end-effector frame. Required for a URDF path.
        package_dirs: Directories searched for ``package://`` meshes (visual geometry only).
        friction: Keep the URDF's viscous joint damping (``<dynamics damping>``).
        name: Robot name (defaults to the bundled name or the file stem).

    Returns:
        The :class:`MobileManipulator`.

    Raises:
        UnknownRobotError: ``source`` is neither a bundled name nor a file.
        URDFError: the file is missing or malformed, or has joints with more than one DOF.
        JointNotFoundError, FrameNotFoundError, WheelError: bad wheel or frame names, or a wheel
            that is not a revolute/continuous joint on the platform body with a horizontal axle.
        PlatformError: the wheels do not give the platform's expected degrees of freedom.
        InvalidArgumentError: a missing platform or end effector for a URDF path.
    """
    path, bundled = _resolve_source(source)
    if bundled is not None:
        platform = bundled.platform if platform is None else platform
        end_effector = bundled.end_effector if end_effector is None else end_effector
    if platform is None:
        raise InvalidArgumentError(
            "platform",
            None,
            "DifferentialDrive(left_wheel=..., right_wheel=...) or Omnidirectional(wheels=[...]) "
            "for a URDF that is not bundled",
        )
    if not isinstance(platform, Platform):
        raise InvalidArgumentError("platform", platform, "a DifferentialDrive or Omnidirectional instance")
    if end_effector is None:
        raise InvalidArgumentError("end_effector", None, "the name of the end-effector frame")
    urdf_model = _build_urdf_model(path)
    base, frame = _base_model()
    model = pin.appendModel(base, urdf_model, frame, pin.SE3.Identity())
    model.name = name or (str(source) if bundled else path.stem)
    radii = _radii(path, platform, model)
    dirs = [*(package_dirs or []), str(path.parent)]

    def visual_builder():
        return _visual_from_urdf(model, base, frame, [(path, urdf_model, urdf_model, pin.SE3.Identity(), frame)], dirs)

    return MobileManipulator(
        model.name,
        model,
        platform,
        radii,
        end_effector,
        visual_builder=visual_builder,
        friction=friction,
        source=str(path),
    )


def _radii(path: Path, platform: Platform, model: pin.Model) -> dict[str, float | None]:
    radii: dict[str, float | None] = {}
    for w in platform.wheels:
        if w.radius is None and model.existJointName(w.joint):
            radii[w.joint] = _wheel_radius_from_urdf(path, w.joint)
    return radii


def _visual_from_urdf(model, base, frame, parts, dirs) -> pin.GeometryModel:
    """Visual geometry of base + appended URDF parts, built like the kinematic model.

    Each part is (urdf_path, model_parsed_from_it, model_to_append, placement, mount_frame_id[, prefix]);
    geometry names that an earlier part already uses get the part's prefix (default ``arm_``).
    """
    geom = pin.GeometryModel()
    combined_model = base
    for path, parsed, appended, placement, fid, *prefix in parts:
        try:
            g = pin.buildGeomFromUrdf(parsed, str(path), pin.GeometryType.VISUAL, package_dirs=dirs)
        except (RuntimeError, ValueError) as exc:
            raise URDFError(
                str(path), f"its visual geometry could not be loaded ({exc}); pass package_dirs=[...]"
            ) from exc
        taken = {go.name for go in geom.geometryObjects}
        for i, go in enumerate(g.geometryObjects):
            if go.name in taken:  # e.g. the platform's and the arm's base_link_0
                go.name = (prefix[0] if prefix else "arm_") + go.name
                g.geometryObjects[i] = go
        combined_model, geom = pin.appendModel(combined_model, appended, geom, g, fid, placement)
    return geom


def _prefixed(model: pin.Model, prefix: str, names: set[str]) -> pin.Model:
    """Copy of ``model`` with ``prefix`` before every joint and frame name in ``names``."""
    out = model.copy()
    for i, f in enumerate(out.frames):
        if f.name in names:
            f.name = prefix + f.name
            out.frames[i] = f
    for i in range(out.njoints):
        if out.names[i] in names:
            out.names[i] = prefix + out.names[i]
    return out


def compose(
    platform_urdf: str | os.PathLike,
    arm_urdf: str | os.PathLike,
    platform: Platform,
    end_effector: str,
    *,
    mount_frame: str | None = None,
    placement: pin.SE3 | np.ndarray | None = None,
    package_dirs: Sequence[str] | None = None,
    friction: bool = True,
    name: str | None = None,
    arm_prefix: str = "arm_",
) -> MobileManipulator:
    """Mount an arm URDF on a platform URDF and load the result.

    Args:
        platform_urdf: Bundled name or URDF path of the platform (with its wheels).
            With a bundled robot, its own arm stays unless you pass a platform-only file.
        arm_urdf: URDF path of the arm (its root link is bolted to the mount).
        platform: Platform specification (wheel joints of ``platform_urdf``).
        end_effector: End-effector frame of the arm.
        mount_frame: Frame of the platform URDF where the arm's root goes
            (default: the platform body).
        placement: Pose of the arm's root in ``mount_frame``: a ``pin.SE3`` or a
            4×4 homogeneous matrix [m]. Default identity.
        package_dirs: Mesh search directories (visual geometry only).
        friction: Keep URDF damping.
        name: Robot name.
        arm_prefix: Prepended to the arm's joint and frame names that the
            platform already uses (for example both have a ``base_link``).
            Names that do not clash are kept, so ``end_effector`` is usually the
            arm's own frame name.
    """
    p_path, _ = _resolve_source(platform_urdf)
    a_path, _ = _resolve_source(arm_urdf)
    p_model = _build_urdf_model(p_path)
    a_model = _build_urdf_model(a_path)
    if placement is None:
        placement = pin.SE3.Identity()
    elif not isinstance(placement, pin.SE3):
        try:
            arr = np.asarray(placement, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidArgumentError("placement", placement, "a pin.SE3 or a 4×4 homogeneous matrix") from exc
        if arr.shape != (4, 4):
            from .exceptions import ShapeError

            raise ShapeError("placement", (4, 4), arr.shape, "a pin.SE3 or a homogeneous matrix")
        if not np.isfinite(arr).all():
            raise InvalidArgumentError("placement", arr, "a finite homogeneous matrix")
        rot = arr[:3, :3]
        if (
            np.abs(rot.T @ rot - np.eye(3)).max() > 1e-9
            or abs(np.linalg.det(rot) - 1.0) > 1e-9
            or np.abs(arr[3] - [0, 0, 0, 1]).max() > 0
        ):
            raise InvalidArgumentError(
                "placement", arr, "a rigid transform: orthonormal rotation with det +1, last row [0, 0, 0, 1]"
            )
        placement = pin.SE3(rot, arr[:3, 3])
    base, frame = _base_model()
    model = pin.appendModel(base, p_model, frame, pin.SE3.Identity())
    if mount_frame is None:
        mount_id = frame
    else:
        if not model.existFrame(mount_frame):
            raise FrameNotFoundError(mount_frame, [f.name for f in model.frames if f.name != "universe"])
        mount_id = model.getFrameId(mount_frame)
    platform_only = model
    taken = {f.name for f in platform_only.frames} | set(platform_only.names)
    clash = ({f.name for f in a_model.frames} | set(a_model.names)) & taken - {"universe"}
    a_appended = _prefixed(a_model, arm_prefix, clash) if clash else a_model
    still = ({f.name for f in a_appended.frames} | set(a_appended.names)) & taken - {"universe"}
    if still:
        raise URDFError(
            f"{p_path}+{a_path}",
            f"the platform and arm descriptions share the names {sorted(still)[:8]} even with "
            f"arm_prefix={arm_prefix!r}; pass another arm_prefix",
        )
    model = pin.appendModel(platform_only, a_appended, mount_id, placement)
    model.name = name or f"{p_path.stem}+{a_path.stem}"
    radii = _radii(p_path, platform, model)
    dirs = [*(package_dirs or []), str(p_path.parent), str(a_path.parent)]

    def visual_builder():
        return _visual_from_urdf(
            model,
            base,
            frame,
            [
                (p_path, p_model, p_model, pin.SE3.Identity(), frame),
                (a_path, a_model, a_appended, placement, mount_id, arm_prefix),
            ],
            dirs,
        )

    return MobileManipulator(
        model.name,
        model,
        platform,
        radii,
        end_effector,
        visual_builder=visual_builder,
        friction=friction,
        source=f"{p_path}+{a_path}",
    )


__all__ = [
    "BUNDLED",
    "DifferentialDrive",
    "MobileManipulator",
    "Omnidirectional",
    "Wheel",
    "bundled_robots",
    "compose",
    "example_robot_data_urdf",
    "load",
    "urdf_directory",
]
