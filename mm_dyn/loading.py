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

A source is read once (:func:`mm_dyn.description.read_description`): a
``.urdf`` or a ``.urdf.xacro`` of a ROS description package, with ``$(find pkg)``
and ``package://`` resolved from ``package_dirs``, ``ROS_PACKAGE_PATH`` and
``AMENT_PREFIX_PATH``; a :class:`~mm_dyn.description.Description` already read
can be passed instead of a path.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from .bundled import BUNDLED, _Bundled, bundled_robots, urdf_directory
from .description import Description, read_description
from .exceptions import FrameNotFoundError, InvalidArgumentError, ShapeError, UnknownRobotError, URDFError
from .platforms import Platform
from .undeclared_wheels import describe_candidates, warn_undeclared_wheels
from .urdf_model import (
    MimicSpec,
    append,
    base_model,
    find_frame,
    lock_joints,
    match_joints,
    normalize_locked,
    prefixed,
    visual_from_urdf,
)

LockedJoints = Sequence[str] | Mapping[str, float | None] | str | None


def _resolve_source(source: str | os.PathLike) -> tuple[Path, _Bundled | None]:
    if not isinstance(source, str | os.PathLike):
        raise InvalidArgumentError(
            "source", source, f"a bundled robot name {list(bundled_robots())}, a URDF or xacro path, or a Description"
        )
    if isinstance(source, str) and source in BUNDLED:
        return urdf_directory() / BUNDLED[source].file, BUNDLED[source]
    path = Path(source)
    if path.suffix.lower() in (".urdf", ".xml", ".xacro") or path.exists():
        return path, None
    raise UnknownRobotError(str(source), bundled_robots())


def _bundled_name(path: Path) -> str | None:
    """The bundled robot whose file is ``path``, if any."""
    for name, b in BUNDLED.items():
        if (urdf_directory() / b.file).resolve() == path.resolve():
            return name
    return None


def _source(source: str | os.PathLike | Description) -> tuple[Path | Description, str | None]:
    """The file (or the description already read) and the bundled robot name (None for another file)."""
    if isinstance(source, Description):
        return source, _bundled_name(source.path)
    path, bundled = _resolve_source(source)
    return path, (source if bundled is not None else None)


def _read(
    source: Path | Description, package_dirs: Sequence[str] | None, xacro_args: Mapping[str, object] | None
) -> Description:
    """The one reading of a file; a Description is taken as it is."""
    if not isinstance(source, Description):
        return read_description(source, package_dirs=package_dirs, xacro_args=xacro_args)
    if package_dirs or xacro_args:
        raise InvalidArgumentError(
            "package_dirs/xacro_args",
            {"package_dirs": package_dirs, "xacro_args": xacro_args},
            "None with a Description (it was read with its own; pass them to read_description)",
        )
    return source


def _check_platform(platform, desc: Description | None = None) -> None:
    """A Platform instance, or an error naming the valid ones (and the URDF's wheel-like joints, given ``desc``)."""
    if platform is None:
        raise InvalidArgumentError(
            "platform",
            None,
            "DifferentialDrive(left_wheel=..., right_wheel=...), Omnidirectional(wheels=[...]) or "
            "Mecanum(front_left=..., ...) for a URDF that is not bundled"
            + (describe_candidates(desc) if desc is not None else ""),
        )
    if not isinstance(platform, Platform):
        raise InvalidArgumentError(
            "platform", platform, "a DifferentialDrive, Omnidirectional, Mecanum or Platform instance"
        )


def _radii(desc: Description, platform: Platform, model: pin.Model) -> dict[str, float | None]:
    """The radius of every wheel the platform leaves to the description (the others are given)."""
    return {
        joint: desc.wheel_radius(joint).radius
        for joint, given in platform.wheel_radius_specs()
        if given is None and model.existJointName(joint)
    }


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
    descriptions: Sequence[Description] = (),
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

    robot = MobileManipulator(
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
        descriptions=descriptions,
    )
    warn_undeclared_wheels(robot)
    return robot


def load(
    source: str | os.PathLike | Description,
    platform: Platform | None = None,
    end_effector: str | None = None,
    *,
    package_dirs: Sequence[str] | None = None,
    xacro_args: Mapping[str, object] | None = None,
    friction: bool = True,
    name: str | None = None,
    locked_joints: LockedJoints = None,
    passive_joints: Sequence[str] | None = None,
):
    """Load a mobile manipulator from a bundled name, a URDF or xacro file, or a description already read.

    Args:
        source: A bundled robot name (see :func:`bundled_robots`), a ``.urdf`` or
            ``.urdf.xacro`` path, or a :class:`~mm_dyn.description.Description`
            (:func:`~mm_dyn.description.read_description`).
        platform: The platform specification, e.g.
            ``DifferentialDrive(left_wheel="wheel_left_joint", right_wheel="wheel_right_joint")``,
            ``Omnidirectional(wheels=[...])`` or ``Mecanum(front_left=..., ...)``. Required for a URDF path.
        end_effector: Name of the end-effector frame. Required for a URDF path.
        package_dirs: Directories holding ROS packages (or packages themselves), searched
            first for ``$(find pkg)`` and ``package://pkg/...`` (then the file's own package
            and its siblings, ``ROS_PACKAGE_PATH``, ``AMENT_PREFIX_PATH``).
        xacro_args: Arguments of a xacro file, {name: value} (``name:=value`` on xacro's command line).
        friction: Keep the URDF's viscous joint damping (``<dynamics damping>``).
        name: Robot name (defaults to the bundled name or the file name without ``.urdf``/``.xacro``).
        locked_joints: Joints frozen out of the model: names or glob patterns
            (``["hand_*", "suspension_*"]``, locked at 0 clipped into their limits)
            or a dict ``{name or pattern: value [rad or m] or None}``. A joint that
            mimics a locked joint is locked with it.
        passive_joints: Unactuated joints (names or glob patterns): coordinates, not inputs.

    A wheel without a given radius takes it from its link: a cylinder or sphere,
    or failing those the vertices of its mesh about the spin axis
    (:meth:`~mm_dyn.description.Description.wheel_radius`).

    Returns:
        The :class:`~mm_dyn.MobileManipulator`.

    Raises:
        UnknownRobotError: ``source`` is neither a bundled name nor a file.
        URDFError: the file is missing or malformed, or has joints with more than one DOF.
        XacroError: xacro failed (an undefined property, macro or argument); the file and macro are named.
        PackageNotFoundError: a ``$(find pkg)``, ``package://`` path or wheel mesh that is not found
            (the directories searched are named).
        JointNotFoundError, FrameNotFoundError, WheelError: bad wheel, joint or frame names, or a wheel
            that is not a revolute/continuous joint on the platform body with a horizontal axle.
        PlatformError: the wheels do not give the platform's expected degrees of freedom (e.g. skid steer).
        InvalidArgumentError: a missing platform or end effector for a URDF path; ``xacro_args`` the
            file does not use.
    """
    src, bundled_name = _source(source)
    if bundled_name is not None:
        bundled = BUNDLED[bundled_name]
        platform = bundled.platform if platform is None else platform
        end_effector = bundled.end_effector if end_effector is None else end_effector
        if passive_joints is None:
            passive_joints = bundled.passive_joints
    if platform is None:  # read the description first, to name its joints that look like wheels
        _check_platform(platform, _read(src, package_dirs, xacro_args))
    _check_platform(platform)
    if end_effector is None:
        raise InvalidArgumentError("end_effector", None, "the name of the end-effector frame")
    desc = _read(src, package_dirs, xacro_args)
    urdf_model = desc.model()
    mimics = desc.mimics()
    base, frame = base_model()
    model = append(base, urdf_model, frame, pin.SE3.Identity(), str(desc.path))
    model.name = name or bundled_name or desc.name
    radii = _radii(desc, platform, model)

    def make_visual(ids, qref):
        parts = [(desc, urdf_model, urdf_model, pin.SE3.Identity(), frame)]
        return visual_from_urdf(base, parts, ids, qref)

    return _finish(
        model,
        platform,
        radii,
        end_effector,
        mimics,
        locked_joints,
        passive_joints,
        make_visual,
        friction,
        str(desc.path),
        (desc,),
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
    platform_urdf: str | os.PathLike | Description,
    arm_urdf: str | os.PathLike | Description,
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
        platform_urdf: Bundled name, URDF or xacro path of the platform (with its wheels), or a
            :class:`~mm_dyn.description.Description`. With a bundled robot, its own arm stays
            unless you pass a platform-only file.
        arm_urdf: URDF or xacro path of the arm (its root link is bolted to the mount), or a
            Description. A xacro file with arguments: read it with
            ``read_description(path, xacro_args={...})`` and pass that.
        platform: Platform specification (wheel joints of ``platform_urdf``).
        end_effector: End-effector frame of the arm.
        mount_frame: Frame of the platform URDF where the arm's root goes
            (default: the platform body).
        placement: Pose of the arm's root in ``mount_frame``: a ``pin.SE3`` or a
            4×4 homogeneous matrix [m]. Default identity.
        package_dirs: Directories holding ROS packages, as for :func:`load` (used for paths, not
            for Descriptions, which were read with their own).
        friction: Keep URDF damping.
        name: Robot name.
        arm_prefix: Prepended to the arm's joint and frame names that the
            platform already uses (for example both have a ``base_link``).
            Names that do not clash are kept, so ``end_effector`` is usually the
            arm's own frame name.
        locked_joints: As for :func:`load` (names after ``arm_prefix``).
        passive_joints: As for :func:`load`.
    """
    p_src, _ = _source(platform_urdf)
    a_src, _ = _source(arm_urdf)
    p_desc = _read(p_src, None if isinstance(p_src, Description) else package_dirs, None)
    _check_platform(platform, p_desc)
    a_desc = _read(a_src, None if isinstance(a_src, Description) else package_dirs, None)
    p_path, a_path = p_desc.path, a_desc.path
    p_model = p_desc.model()
    a_model = a_desc.model()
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
    model.name = name or f"{p_desc.name}+{a_desc.name}"
    rename = {n: arm_prefix + n if n in clash else n for n in a_model.names}
    mimics = p_desc.mimics() + [
        MimicSpec(rename.get(m.joint, m.joint), rename.get(m.primary, m.primary), m.multiplier, m.offset)
        for m in a_desc.mimics()
    ]
    radii = _radii(p_desc, platform, model)

    def make_visual(ids, qref):
        parts = [
            (p_desc, p_model, p_model, pin.SE3.Identity(), frame),
            (a_desc, a_model, a_appended, placement, mount_id, arm_prefix),
        ]
        return visual_from_urdf(base, parts, ids, qref)

    return _finish(
        model,
        platform,
        radii,
        end_effector,
        mimics,
        locked_joints,
        passive_joints,
        make_visual,
        friction,
        source,
        (p_desc, a_desc),
    )


__all__ = ["compose", "load"]
