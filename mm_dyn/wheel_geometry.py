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

_YAW_JOINT = 3


def _radius(joint: str, given: float | None, radii: Mapping[str, float | None], example: str) -> float:
    radius = given if given is not None else radii.get(joint)
    if radius is None or not np.isfinite(radius) or radius <= 0:
        raise WheelError(
            joint,
            "its radius cannot be read from the URDF (no cylinder or sphere geometry on its link); "
            f"pass it, e.g. {example}",
        )
    return float(radius)


def _revolute(model: pin.Model, jid: int, joint: str) -> None:
    short = model.joints[jid].shortname()
    if "Revolute" not in short and not short.startswith("JointModelR"):
        raise WheelError(joint, f"it is a {short} joint; a wheel must be a revolute or continuous joint")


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
        support = [s for s in model.supports[jid] if s not in (0, 1, 2, 3, jid)]
        if support:
            raise WheelError(
                spec.joint,
                "it is carried by joint(s) "
                + ", ".join(repr(model.names[s]) for s in support)
                + "; wheels must be mounted on the platform body (a wheel on a swivel joint is a "
                "Caster(swivel=..., wheel=...); a suspension joint can be locked: locked_joints=[...])",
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
        if [s for s in model.supports[s_id] if s not in (0, 1, 2, 3, s_id)]:
            raise WheelError(c.swivel, "a caster's swivel joint must be mounted on the platform body")
        between = [s for s in model.supports[w_id] if s not in (0, 1, 2, 3, s_id, w_id)]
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
        casters.append(ResolvedCaster(c.swivel, s_id, s_idx, c.wheel, w_id, w_idx, radius, trail, c.actuated))
    return wheels, casters
