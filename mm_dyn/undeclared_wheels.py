"""Joints that look like wheels on the floor but are not part of the platform.

A URDF's wheel joints are only wheels to mm-dyn when the platform names them. A
wheel that the user leaves out (Husky's rear pair beside a ``DifferentialDrive`` on
its front axle, say) would otherwise load as an actuated joint of the arm, free to
spin in the air: a robot loaded as something it is not. After loading, every
revolute or continuous joint on the platform body with a horizontal axis, whose
link has a wheel radius in the description (a cylinder, sphere or mesh, as for a
declared wheel) and whose rim reaches the floor (the lowest point of the declared
wheels), is reported with an :class:`UndeclaredWheelWarning` naming the fix, unless
it is in ``passive_joints``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin

from .exceptions import MmDynError

#: The platform body's joint (the planar base's heading joint) in every mm-dyn model.
_PLATFORM_JOINT = 3
#: How close to the floor a rim must come [m], besides 2 % of the radius.
_FLOOR_TOLERANCE = 1e-3


class UndeclaredWheelWarning(UserWarning):
    """A joint looks like a wheel touching the floor but is not a wheel of the platform."""


def _declared(platform) -> set[str]:
    names = set(platform.wheel_names) | set(platform.caster_joint_names)
    return names | {joint for joint, _ in platform.wheel_radius_specs()}


def _radius(robot, joint: str) -> float | None:
    for desc in robot.descriptions:
        try:
            found = desc.wheel_radius(joint).radius
        except (MmDynError, KeyError, AttributeError, ValueError):  # a mesh not found: no evidence either way
            continue
        if found is not None:
            return found
    return None


def undeclared_wheels(robot) -> list[tuple[str, float]]:
    """(joint, radius [m]) of every joint that looks like an undeclared wheel on the floor.

    Args:
        robot: A loaded :class:`~mm_dyn.MobileManipulator`.

    Returns:
        The joints in model order; empty when the platform has no wheel to place the floor by.
    """
    model = robot.model
    radii = robot._radii()
    wheels = [j for j in radii if model.existJointName(j)]
    if not wheels or not robot.descriptions:
        return []
    data = model.createData()
    pin.computeJointJacobians(model, data, robot.to_pinocchio(robot.neutral()))
    floor = min(data.oMi[model.getJointId(j)].translation[2] - radii[j] for j in wheels)
    skip = _declared(robot.platform) | set(robot.passive_joints)
    found = []
    for jid in range(_PLATFORM_JOINT + 1, model.njoints):
        name = model.names[jid]
        joint = model.joints[jid]
        if name in skip or model.parents[jid] != _PLATFORM_JOINT or joint.nv != 1:
            continue
        axis = pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)[3:, joint.idx_v]
        if np.linalg.norm(axis) < 0.5 or abs(axis[2]) > 1e-6 * np.linalg.norm(axis):
            continue  # prismatic, or not a horizontal spin axis
        r = _radius(robot, name)
        if r is None:
            continue
        rim = data.oMi[jid].translation[2] - r
        if abs(rim - floor) <= max(_FLOOR_TOLERANCE, 0.02 * r):
            found.append((name, r))
    return found


def warn_undeclared_wheels(robot) -> None:
    """Warn (:class:`UndeclaredWheelWarning`) about the joints :func:`undeclared_wheels` finds."""
    found = undeclared_wheels(robot)
    if not found:
        return
    listed = ", ".join(f"{name!r} (r = {r:.4g} m)" for name, r in found)
    warnings.warn(
        f"{robot.name}: the joints {listed} look like wheels on the floor but are not wheels of the platform "
        f"{type(robot.platform).__name__}, so they load as actuated joints of the arm that spin freely in the "
        "air. Name them in the platform (e.g. SkidSteer(left=[...], right=[...]) for several wheels per side), "
        "or pass them in passive_joints=[...] (they roll with the floor, carrying no constraint) or "
        "locked_joints=[...]",
        UndeclaredWheelWarning,
        stacklevel=3,
    )
