"""Loading a mobile manipulator: :func:`load` (one URDF) and :func:`compose` (an arm on a platform).

The URDF describes the robot on a fixed base (its root link is the platform
body); mm-dyn adds the planar base joints ``platform_x``, ``platform_y``,
``platform_yaw`` under the root link. Joints that are not coordinates:

- ``locked_joints``: names or glob patterns (``"hand_*"``, ``"suspension_*"``),
  optionally with values, frozen with Pinocchio's ``buildReducedModel``
  (a suspension, a hand, a gripper);
- URDF ``<mimic>`` joints: q_mimic = m q_primary + offset is a constraint row
  of A (see :mod:`mm_dyn.constraints`), so the mimicking joint is a dependent
  coordinate (kept in q for Pinocchio's kinematics) and not an input. Pinocchio
  4.1's own mimic joints (``buildModelFromUrdf(..., mimic=True)``) are not used:
  ``computeKineticEnergy``, ``aba`` and others refuse them;
- ``passive_joints``: unactuated joints, still independent coordinates, not inputs.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from .bundled import BUNDLED, _Bundled, bundled_robots, urdf_directory
from .exceptions import FrameNotFoundError, InvalidArgumentError, ShapeError, UnknownRobotError, URDFError
from .platforms import Platform
from .urdf_model import (
    MimicSpec,
    append,
    base_model,
    build_urdf_model,
    find_frame,
    lock_joints,
    match_joints,
    normalize_locked,
    prefixed,
    read_mimics,
    visual_from_urdf,
    wheel_radius_from_urdf,
)

LockedJoints = Sequence[str] | Mapping[str, float | None] | str | None


def _resolve_source(source: str | os.PathLike) -> tuple[Path, _Bundled | None]:
    if not isinstance(source, str | os.PathLike):
        raise InvalidArgumentError("source", source, f"a bundled robot name {list(bundled_robots())} or a URDF path")
    if isinstance(source, str) and source in BUNDLED:
        return urdf_directory() / BUNDLED[source].file, BUNDLED[source]
    path = Path(source)
    if path.suffix.lower() in (".urdf", ".xml") or path.exists():
        return path, None
    raise UnknownRobotError(str(source), bundled_robots())


def _check_platform(platform) -> None:
    if platform is None:
        raise InvalidArgumentError(
            "platform",
            None,
            "DifferentialDrive(left_wheel=..., right_wheel=...), Omnidirectional(wheels=[...]) or "
            "Mecanum(front_left=..., ...) for a URDF that is not bundled",
        )
    if not isinstance(platform, Platform):
        raise InvalidArgumentError(
            "platform", platform, "a DifferentialDrive, Omnidirectional, Mecanum or Platform instance"
        )


def _radii(path: Path, platform: Platform, model: pin.Model) -> dict[str, float | None]:
    radii: dict[str, float | None] = {}
    specs = [(w.joint, w.radius) for w in platform.wheels] + [(c.wheel, c.radius) for c in platform.casters]
    for joint, radius in specs:
        if radius is None and model.existJointName(joint):
            radii[joint] = wheel_radius_from_urdf(path, joint)
    return radii


def _finish(
    model: pin.Model,
    platform: Platform,
    radii,
    end_effector: str,
    mimics: list[MimicSpec],
    locked_joints: LockedJoints,
    passive_joints: Sequence[str] | None,
    make_visual,
    friction: bool,
    source: str,
):
    from .robot import MobileManipulator  # noqa: PLC0415 (robot.py re-exports load and compose)

    protected = set(platform.wheel_names) | set(platform.caster_joint_names)
    locked = normalize_locked(locked_joints)
    mimics = [m for m in mimics if model.existJointName(m.joint) and model.existJointName(m.primary)]
    reduced, ids, qref, values, kept = lock_joints(model, locked, mimics, protected)
    if isinstance(passive_joints, str):
        passive_joints = [passive_joints]
    passive = match_joints(reduced, list(passive_joints or ()), "passive_joints")
    reduced.name = model.name

    def visual_builder():
        return make_visual(ids, qref)

    return MobileManipulator(
        model.name,
        reduced,
        platform,
        radii,
        end_effector,
        visual_builder=visual_builder,
        friction=friction,
        source=source,
        mimics=kept,
        passive_joints=passive,
        locked_joints=values,
    )


def load(
    source: str | os.PathLike,
    platform: Platform | None = None,
    end_effector: str | None = None,
    *,
    package_dirs: Sequence[str] | None = None,
    friction: bool = True,
    name: str | None = None,
    locked_joints: LockedJoints = None,
    passive_joints: Sequence[str] | None = None,
):
    """Load a mobile manipulator from a bundled name or a URDF file.

    Args:
        source: A bundled robot name (see :func:`bundled_robots`) or a URDF path.
        platform: The platform specification, e.g.
            ``DifferentialDrive(left_wheel="wheel_left_joint", right_wheel="wheel_right_joint")``,
            ``Omnidirectional(wheels=[...])`` or ``Mecanum(front_left=..., ...)``. Required for a URDF path.
        end_effector: Name of the end-effector frame. Required for a URDF path.
        package_dirs: Directories searched for ``package://`` meshes (visual geometry only).
        friction: Keep the URDF's viscous joint damping (``<dynamics damping>``).
        name: Robot name (defaults to the bundled name or the file stem).
        locked_joints: Joints frozen out of the model: names or glob patterns
            (``["hand_*", "suspension_*"]``, locked at 0 clipped into their limits)
            or a dict ``{name or pattern: value [rad or m] or None}``. A joint that
            mimics a locked joint is locked with it.
        passive_joints: Unactuated joints (names or glob patterns): coordinates, not inputs.

    Returns:
        The :class:`~mm_dyn.MobileManipulator`.

    Raises:
        UnknownRobotError: ``source`` is neither a bundled name nor a file.
        URDFError: the file is missing or malformed, or has joints with more than one DOF.
        JointNotFoundError, FrameNotFoundError, WheelError: bad wheel, joint or frame names, or a wheel
            that is not a revolute/continuous joint on the platform body with a horizontal axle.
        PlatformError: the wheels do not give the platform's expected degrees of freedom (e.g. skid steer).
        InvalidArgumentError: a missing platform or end effector for a URDF path.
    """
    path, bundled = _resolve_source(source)
    if bundled is not None:
        platform = bundled.platform if platform is None else platform
        end_effector = bundled.end_effector if end_effector is None else end_effector
        if passive_joints is None:
            passive_joints = bundled.passive_joints
    _check_platform(platform)
    if end_effector is None:
        raise InvalidArgumentError("end_effector", None, "the name of the end-effector frame")
    urdf_model = build_urdf_model(path)
    mimics = read_mimics(path)
    base, frame = base_model()
    model = append(base, urdf_model, frame, pin.SE3.Identity(), str(path))
    model.name = name or (str(source) if bundled else path.stem)
    radii = _radii(path, platform, model)
    dirs = [*(package_dirs or []), str(path.parent)]

    def make_visual(ids, qref):
        parts = [(path, urdf_model, urdf_model, pin.SE3.Identity(), frame)]
        return visual_from_urdf(model, base, frame, parts, dirs, ids, qref)

    return _finish(
        model, platform, radii, end_effector, mimics, locked_joints, passive_joints, make_visual, friction, str(path)
    )


def _as_placement(placement) -> pin.SE3:
    if placement is None:
        return pin.SE3.Identity()
    if isinstance(placement, pin.SE3):
        return placement
    try:
        arr = np.asarray(placement, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError("placement", placement, "a pin.SE3 or a 4×4 homogeneous matrix") from exc
    if arr.shape != (4, 4):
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
    return pin.SE3(rot, arr[:3, 3])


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
    locked_joints: LockedJoints = None,
    passive_joints: Sequence[str] | None = None,
):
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
        locked_joints: As for :func:`load` (names after ``arm_prefix``).
        passive_joints: As for :func:`load`.
    """
    p_path, _ = _resolve_source(platform_urdf)
    a_path, _ = _resolve_source(arm_urdf)
    _check_platform(platform)
    p_model = build_urdf_model(p_path)
    a_model = build_urdf_model(a_path)
    placement = _as_placement(placement)
    source = f"{p_path}+{a_path}"
    base, frame = base_model()
    model = append(base, p_model, frame, pin.SE3.Identity(), str(p_path))
    if mount_frame is None:
        mount_id = frame
    else:
        mount_id = find_frame(model, mount_frame)
        if mount_id is None:
            raise FrameNotFoundError(mount_frame, [f.name for f in model.frames if f.name != "universe"])
    platform_only = model
    taken = {f.name for f in platform_only.frames} | set(platform_only.names)
    clash = ({f.name for f in a_model.frames} | set(a_model.names)) & taken - {"universe"}
    a_appended = prefixed(a_model, arm_prefix, clash) if clash else a_model
    still = ({f.name for f in a_appended.frames} | set(a_appended.names)) & taken - {"universe"}
    if still:
        raise URDFError(
            source,
            f"the platform and arm descriptions share the names {sorted(still)[:8]} even with "
            f"arm_prefix={arm_prefix!r}; pass another arm_prefix",
        )
    model = append(platform_only, a_appended, mount_id, placement, source)
    model.name = name or f"{p_path.stem}+{a_path.stem}"
    rename = {n: arm_prefix + n if n in clash else n for n in a_model.names}
    mimics = read_mimics(p_path) + [
        MimicSpec(rename.get(m.joint, m.joint), rename.get(m.primary, m.primary), m.multiplier, m.offset)
        for m in read_mimics(a_path)
    ]
    radii = _radii(p_path, platform, model)
    dirs = [*(package_dirs or []), str(p_path.parent), str(a_path.parent)]

    def make_visual(ids, qref):
        parts = [
            (p_path, p_model, p_model, pin.SE3.Identity(), frame),
            (a_path, a_model, a_appended, placement, mount_id, arm_prefix),
        ]
        return visual_from_urdf(model, base, frame, parts, dirs, ids, qref)

    return _finish(
        model, platform, radii, end_effector, mimics, locked_joints, passive_joints, make_visual, friction, source
    )


__all__ = ["compose", "load"]
