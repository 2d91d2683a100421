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


def candidate_wheels(desc) -> list[tuple[str, float, np.ndarray, str | None]]:
    """(joint, radius [m], position (3,) [m], caster swivel or None) of a description's wheel-like joints.

    For a URDF loaded without a platform: every revolute or continuous joint with a horizontal axis
    whose link has a wheel radius in the description, that hangs from the root link directly,
    through prismatic joints (a suspension), or through one vertical revolute joint (a caster's
    swivel, returned with it), and whose rim, at the URDF's neutral configuration, is at the lowest
    rim of them all and no higher than the model's lowest frame (within 1 mm or 2 % of the radius:
    a leg's hip joint is not a wheel, its foot is lower).

    Args:
        desc: A :class:`~mm_dyn.description.Description`.
    """
    try:
        model = desc.model()
    except MmDynError:
        return []
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))

    def axis(jid: int) -> np.ndarray:
        return pin.getJointJacobian(model, data, jid, pin.LOCAL_WORLD_ALIGNED)[3:, model.joints[jid].idx_v]

    found = []
    for jid in range(1, model.njoints):
        if model.joints[jid].nv != 1:
            continue
        a = axis(jid)
        if np.linalg.norm(a) < 0.5 or abs(a[2]) > 1e-6 * np.linalg.norm(a):
            continue  # prismatic, or not a horizontal spin axis
        swivel, parent = None, model.parents[jid]
        while parent != 0 and model.joints[parent].nv == 1 and np.linalg.norm(axis(parent)) < 0.5:
            parent = model.parents[parent]  # a prismatic joint: a suspension
        if parent != 0 and model.joints[parent].nv == 1 and model.parents[parent] == 0:
            b = axis(parent)
            if np.linalg.norm(b) > 0.5 and np.linalg.norm(b[:2]) < 1e-6 * np.linalg.norm(b):
                swivel, parent = model.names[parent], 0  # a vertical revolute joint on the root: a caster
        if parent != 0:
            continue
        try:
            r = desc.wheel_radius(model.names[jid]).radius
        except (MmDynError, KeyError, AttributeError, ValueError):
            continue
        if r:
            found.append((model.names[jid], float(r), data.oMi[jid].translation.copy(), swivel))
    if not found:
        return []
    floor = min(p[2] - r for _, r, p, _ in found)
    pin.updateFramePlacements(model, data)
    lowest = min(f.translation[2] for f in data.oMf)  # a leg's foot, say: then no rim is on the floor
    return [
        c
        for c in found
        if abs(c[2][2] - c[1] - floor) <= max(_FLOOR_TOLERANCE, 0.02 * c[1])
        and c[2][2] - c[1] <= lowest + max(_FLOOR_TOLERANCE, 0.02 * c[1])
    ]


def describe_candidates(desc) -> str:
    """A clause listing :func:`candidate_wheels` for an error message (empty if there is none)."""
    try:
        found = candidate_wheels(desc)
    except Exception:  # noqa: BLE001 - a hint only: whatever fails here must not replace the error it adds to
        return ""
    if not found:
        return ""
    wheels = [(n, r, p) for n, r, p, sw in found if sw is None]
    casters = [(sw, n) for n, _, _, sw in found if sw is not None]
    parts = [f"{n!r} (r = {r:.4g} m at x = {p[0]:+.3g}, y = {p[1]:+.3g} m)" for n, r, p in wheels]
    parts += [f"a caster (swivel {sw!r}, wheel {n!r})" for sw, n in casters]
    text = f"; joints that look like wheels on the floor in this URDF: {', '.join(parts)}"
    if len(wheels) == 2:
        (a, _, pa), (b, _, pb) = wheels
        left, right = (a, b) if pa[1] >= pb[1] else (b, a)
        caster_args = ""
        if casters:
            caster_args = ", casters=[" + ", ".join(f"mm_dyn.Caster({sw!r}, {n!r})" for sw, n in casters) + "]"
        text += f", e.g. platform=mm_dyn.DifferentialDrive({left!r}, {right!r}{caster_args})"
    return text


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
