"""Resolving a platform's wheels and casters against the Pinocchio model.

Each wheel's centre, spin axis and radius are read from the model at q = 0
(where the platform and world frames coincide); each caster's swivel axis must
be vertical, its wheel carried by the swivel joint, and its trail (the
horizontal distance from the swivel axis to the contact point) non-zero.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import pinocchio as pin

from .constraints import ResolvedCaster, ResolvedWheel
from .exceptions import WheelError
from .platforms import Platform
from .resolved import ResolvedSteered

_YAW_JOINT = 3


def _radius(joint: str, given: float | None, radii: Mapping[str, float | None], example: str) -> float:
    radius = given if given is not None else radii.get(joint)
    if radius is None or not np.isfinite(radius) or radius <= 0:
        raise WheelError(
            joint,
            "its radius cannot be read from the URDF (no cylinder, sphere or mesh geometry on its link); "
            f"pass it, e.g. {example}",
        )
    return float(radius)


def _revolute(model: pin.Model, jid: int, joint: str) -> None:
    short = model.joints[jid].shortname()
    if "Revolute" not in short and not short.startswith("JointModelR"):
        raise WheelError(joint, f"it is a {short} joint; a wheel must be a revolute or continuous joint")


def _carriers(model: pin.Model, jid: int, mount: int | None = None) -> list[int]:
    """Joints between the platform body (or ``mount``, a joint on the path) and joint ``jid``, both excluded."""
    skip = {0, 1, 2, 3, jid} if mount is None else {0, 1, 2, 3, mount, jid}
    return [s for s in model.supports[jid] if s not in skip]


def _axis_in_platform(model: pin.Model, data: pin.Data, q0: np.ndarray, jid: int, idx: int) -> np.ndarray:
    axis = pin.computeJointJacobian(model, data, q0, jid)[3:, idx]
    axis = data.oMi[_YAW_JOINT].rotation.T @ (data.oMi[jid].rotation @ axis)
    return axis / np.linalg.norm(axis)


def resolve_wheels(
    model: pin.Model,
    platform: Platform,
    radii: Mapping[str, float | None],
    index_of_joint: Callable[[str, str], int],
    joint_of_index: list[int],
) -> tuple[list[ResolvedWheel], list[ResolvedCaster]]:
    """The platform's :class:`ResolvedWheel` and :class:`ResolvedCaster` objects."""
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    oMp = data.oMi[_YAW_JOINT]
    wheels = []
    for spec in platform.wheels:
        idx = index_of_joint(spec.joint, "wheel joint")
        jid = joint_of_index[idx]
        _revolute(model, jid, spec.joint)
        support = _carriers(model, jid)
        if support:
            raise WheelError(
                spec.joint,
                "it is carried by joint(s) "
                + ", ".join(repr(model.names[s]) for s in support)
                + "; wheels must be mounted on the platform body (a wheel on a steering joint through its "
                "contact is a SteeredWheel(steer=..., wheel=...) of a SteeredPlatform, CarLike or Swerve; one "
                "whose contact trails the joint's axis is a Caster(swivel=..., wheel=...); a suspension joint "
                "can be locked: locked_joints=[...])",
            )
        radius = _radius(
            spec.joint,
            spec.radius,
            radii,
            "DifferentialDrive(left_wheel=..., right_wheel=..., radius=0.1) or Wheel(joint, kind, radius)",
        )
        pMw = oMp.actInv(data.oMi[jid])
        axis = _axis_in_platform(model, data, q0, jid, idx)
        if abs(axis[2]) > 1e-6:
            raise WheelError(
                spec.joint, f"its spin axis {np.round(axis, 6).tolist()} in the platform frame is not horizontal"
            )
        wheels.append(
            ResolvedWheel(spec.joint, jid, idx, spec.kind, radius, pMw.translation.copy(), axis, spec.roller_angle)
        )
    casters = []
    for c in platform.casters:
        s_idx = index_of_joint(c.swivel, "caster swivel joint")
        w_idx = index_of_joint(c.wheel, "caster wheel joint")
        s_id, w_id = joint_of_index[s_idx], joint_of_index[w_idx]
        _revolute(model, s_id, c.swivel)
        _revolute(model, w_id, c.wheel)
        if _carriers(model, s_id):
            raise WheelError(c.swivel, "a caster's swivel joint must be mounted on the platform body")
        between = _carriers(model, w_id, s_id)
        if s_id not in model.supports[w_id] or between:
            raise WheelError(
                c.wheel, f"a caster's wheel joint must be carried directly by its swivel joint {c.swivel!r}"
            )
        s_axis = _axis_in_platform(model, data, q0, s_id, s_idx)
        if abs(abs(s_axis[2]) - 1.0) > 1e-6:
            raise WheelError(c.swivel, f"a caster's swivel axis must be vertical, got {np.round(s_axis, 6).tolist()}")
        w_axis = _axis_in_platform(model, data, q0, w_id, w_idx)
        if abs(w_axis[2]) > 1e-6:
            raise WheelError(c.wheel, f"its spin axis {np.round(w_axis, 6).tolist()} is not horizontal")
        radius = _radius(c.wheel, c.radius, radii, "Caster(swivel=..., wheel=..., radius=0.05)")
        contact = data.oMi[w_id].translation - np.array([0.0, 0.0, radius])
        trail = float(np.linalg.norm((contact - data.oMi[s_id].translation)[:2]))
        if trail < 1e-6:
            raise WheelError(
                c.wheel,
                f"zero trail ({trail:.3g} m): the swivel axis of {c.swivel!r} passes through the contact point, so "
                "rolling does not determine the swivel angle; a caster's contact must trail its swivel axis "
                "(check the wheel joint's origin), or model the wheel as a Swedish/omni wheel",
            )
        axle_xy = w_axis[:2] / np.linalg.norm(w_axis[:2])
        offset = (contact - data.oMi[s_id].translation)[:2]
        if abs(axle_xy[0] * offset[1] - axle_xy[1] * offset[0]) < 1e-6:
            raise WheelError(
                c.wheel,
                f"its contact is {trail:.3g} m beside the swivel axis of {c.swivel!r} along the wheel's axle, with "
                "no trail: rolling does not turn the swivel (its angle is steered by the wheels' speeds). This is "
                "a steering module: SteeredWheel(steer=..., wheel=(left, right)) with both of its wheels (PR2's "
                "casters), or SteeredWheel(steer=..., wheel=...) for one wheel, in a SteeredPlatform or Swerve",
            )
        casters.append(ResolvedCaster(c.swivel, s_id, s_idx, c.wheel, w_id, w_idx, radius, trail, c.actuated))
    return wheels, casters


def resolve_steered(
    model: pin.Model,
    platform: Platform,
    radii: Mapping[str, float | None],
    index_of_joint: Callable[[str, str], int],
    joint_of_index: list[int],
) -> list[ResolvedSteered]:
    """The platform's :class:`ResolvedSteered` objects (every steering joint vertical, zero trail)."""
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    oMp = data.oMi[_YAW_JOINT]
    out = []
    for spec in platform.steered:
        s_idx = index_of_joint(spec.steer, "steering joint")
        s_id = joint_of_index[s_idx]
        _revolute(model, s_id, spec.steer)
        carried = _carriers(model, s_id)
        if carried:
            raise WheelError(
                spec.steer,
                "a steering joint must be mounted on the platform body; it is carried by "
                + ", ".join(repr(model.names[s]) for s in carried),
            )
        s_axis = _axis_in_platform(model, data, q0, s_id, s_idx)
        if abs(abs(s_axis[2]) - 1.0) > 1e-6:
            raise WheelError(
                spec.steer,
                f"its axis {np.round(s_axis, 6).tolist()} in the platform frame is not vertical; a steering joint "
                "must turn about the vertical (check the joint's <axis> and <origin rpy>, or lock it: "
                "locked_joints=[...], and declare its wheel as a fixed Wheel)",
            )
        s_pos = oMp.actInv(data.oMi[s_id]).translation[:2]
        w_ids, w_idx, rs, axles = [], [], [], []
        for wname in spec.wheels:
            idx = index_of_joint(wname, "steered wheel joint")
            jid = joint_of_index[idx]
            _revolute(model, jid, wname)
            between = _carriers(model, jid, s_id)
            if s_id not in model.supports[jid] or between:
                raise WheelError(
                    wname,
                    f"a steered wheel's joint must be carried directly by its steering joint {spec.steer!r}"
                    + (
                        f" (it is carried by {[model.names[s] for s in between]})"
                        if between
                        else " (it is not below it in the tree: name the steering joint that carries it)"
                    ),
                )
            axis = _axis_in_platform(model, data, q0, jid, idx)
            if abs(axis[2]) > 1e-6:
                raise WheelError(wname, f"its spin axis {np.round(axis, 6).tolist()} is not horizontal")
            r = _radius(wname, spec.radius, radii, "SteeredWheel(steer=..., wheel=..., radius=0.08)")
            centre = oMp.actInv(data.oMi[jid]).translation[:2]
            a = axis[:2] / np.linalg.norm(axis[:2])
            rho = centre - s_pos
            across = abs(a[0] * rho[1] - a[1] * rho[0])  # the contact's distance from the axle line through the axis
            if across > 1e-6:
                raise WheelError(
                    wname,
                    f"its contact trails the steering axis of {spec.steer!r} by {across:.3g} m: a steered wheel's "
                    "contact must lie on the axle line through the steering axis (zero trail). An off-centred "
                    "steered wheel is a powered castor: Caster(swivel=..., wheel=..., actuated=True)",
                )
            if len(spec.wheels) == 1 and np.linalg.norm(rho) > 1e-6:
                raise WheelError(
                    wname,
                    f"its contact is {np.linalg.norm(rho):.3g} m beside the steering axis of {spec.steer!r} along "
                    "its axle: a single steered wheel's contact must lie on the steering axis (a wheel beside it "
                    "is one of a two-wheel module: SteeredWheel(steer=..., wheel=(left, right)))",
                )
            w_ids.append(jid)
            w_idx.append(idx)
            rs.append(r)
            axles.append(a)
        if len(axles) == 2 and abs(axles[0][0] * axles[1][1] - axles[0][1] * axles[1][0]) > 1e-6:
            raise WheelError(
                spec.wheels[1], f"the two wheels of steering module {spec.steer!r} must share one axle direction"
            )
        sign = float(np.sign(s_axis[2]))
        out.append(
            ResolvedSteered(
                spec.steer,
                s_id,
                s_idx,
                spec.wheels,
                tuple(w_ids),
                tuple(w_idx),
                tuple(rs),
                s_pos.copy(),
                sign,
                axles[0].copy(),
            )
        )
    return out
