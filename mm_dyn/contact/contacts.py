"""The robot's floor contacts: wheels, casters and support points (load, no traction).

:func:`list_contacts` is the one place that reads the wheel model
(``robot.constraint``: its wheels and casters, with their joint ids, radii, kinds
and roller angles) and turns it into :class:`Contact` records, in the order
wheels, casters, support points. Each contact has traction directions (the
directions in which the floor's tangential force acts on it):

- a conventional wheel, a caster wheel and a steered wheel: the rolling direction
  t = ẑ × a and the axle a (both in-plane slip directions are forbidden; a caster's and
  a steered wheel's turn with its swivel or steering angle);
- a Swedish (omni, mecanum) wheel: the axis u = cos γ a + sin γ t of the roller in
  contact only; along the free roller direction ẑ × u the floor exerts no force;
- a support point (ball caster, skid, bumper): none; it carries a normal load only.

The contact point of a wheel is its centre minus r ẑ (the floor is horizontal and
the axle horizontal). Support points are fixed to the platform body.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..constraints import PlatformConstraint
from ..exceptions import InvalidArgumentError, PlatformError

#: Pinocchio joint index of the platform body (``platform_yaw``).
PLATFORM_JOINT = 3
#: Largest height [m] of a contact above or below the floor that still counts as touching it.
FLOOR_TOLERANCE = 1e-3
CONTACT_KINDS = ("conventional", "omni", "swedish", "caster", "steered", "support")


@dataclass(frozen=True)
class Contact:
    """One floor contact of the robot.

    Attributes:
        name: The wheel joint's name, or the support point's (its frame name, or ``support_<i>``).
        kind: ``"conventional"``, ``"omni"``, ``"swedish"``, ``"caster"``, ``"steered"`` or ``"support"``.
        joint_id: Pinocchio joint that carries the contact's body (the wheel joint; the
            platform joint for a support point).
        index: Index of the wheel angle in q (None for a support point).
        radius: Wheel radius [m] (0 for a support point).
        roller_angle: Roller angle γ [rad] of a Swedish wheel, else None.
        axis_local: Unit spin axis in the wheel joint's frame, shape (3,) (zeros for a support point).
        point_in_platform: Contact point in the platform frame [m], shape (3,), for a contact
            bolted to the platform (wheels, support points); None for a caster or a steered wheel (it turns).
        n_traction: Number of traction directions: 2, 1 (Swedish) or 0 (support point).
    """

    name: str
    kind: str
    joint_id: int
    index: int | None
    radius: float
    roller_angle: float | None
    axis_local: np.ndarray
    point_in_platform: np.ndarray | None
    n_traction: int


def _axis_local(model: pin.Model, data: pin.Data, jid: int, idx: int) -> np.ndarray:
    J = pin.getJointJacobian(model, data, jid, pin.LOCAL)
    a = J[3:, idx].copy()
    return a / np.linalg.norm(a)


def wheel_contacts(robot) -> list[Contact]:
    """The wheels', casters' and steered wheels' contacts of ``robot`` (from ``robot.constraint``), in that order.

    A steered wheel (``robot.constraint.steered``: a wheel, or each wheel of a two-wheel module)
    is a conventional wheel whose rolling direction t and axle a turn with its steering angle:
    kind ``"steered"``, two traction directions, and no fixed point in the platform frame (its
    contact point moves with the steering where the wheel is off the steering axis). The wheels
    of a skid-steer base are conventional wheels (see :mod:`mm_dyn.contact.forces` for what
    their tangential forces mean under the ICR approximation).

    Raises:
        PlatformError: a base whose constraint is not a wheeled platform's.
    """
    model = robot.model
    data = model.createData()
    q0 = pin.neutral(model)
    pin.computeJointJacobians(model, data, q0)
    oMp = data.oMi[PLATFORM_JOINT]
    cons = robot.constraint
    if not isinstance(cons, PlatformConstraint):
        raise PlatformError(
            f"ground forces of a {type(robot.platform).__name__} base ({type(cons).__name__}) are not available: "
            "mm-dyn lists the contacts of fixed, Swedish, castor, steered and skid-steered wheels"
        )
    out: list[Contact] = []
    for w in cons.wheels:
        p = oMp.actInv(data.oMi[w.joint_id].translation - np.array([0.0, 0.0, w.radius]))
        n_t = 2 if w.kind == "conventional" else 1
        gamma = None if w.kind == "conventional" else float(w.roller_angle)
        axis = _axis_local(model, data, w.joint_id, w.index)
        out.append(Contact(w.joint, w.kind, w.joint_id, w.index, float(w.radius), gamma, axis, p, n_t))
    for c in cons.casters:
        axis = _axis_local(model, data, c.wheel_id, c.wheel_index)
        out.append(Contact(c.wheel, "caster", c.wheel_id, c.wheel_index, float(c.radius), None, axis, None, 2))
    for s in getattr(cons, "steered", ()):
        for name, jid, idx, radius in zip(s.wheels, s.wheel_ids, s.wheel_indices, s.radius, strict=True):
            axis = _axis_local(model, data, jid, idx)
            out.append(Contact(name, "steered", jid, idx, float(radius), None, axis, None, 2))
    return out


def floor_height(robot, contacts: Sequence[Contact]) -> float:
    """Height [m] of the floor in the platform frame, from the wheels' and casters' contact points.

    Raises:
        PlatformError: no wheel, or wheels whose lowest points are not at one height.
    """
    if not contacts:
        raise PlatformError(
            f"robot {robot.name!r} has no wheels or casters: its floor contacts are unknown (a free planar base "
            "has no ground forces); give a wheeled platform"
        )
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    oMp = data.oMi[PLATFORM_JOINT]
    z = []
    for c in contacts:
        if c.point_in_platform is not None:
            z.append(c.point_in_platform[2])
        else:
            z.append(oMp.actInv(data.oMi[c.joint_id].translation - np.array([0.0, 0.0, c.radius]))[2])
    z = np.array(z)
    if np.ptp(z) > FLOOR_TOLERANCE:
        heights = ", ".join(f"{c.name}: {h:.4g} m" for c, h in zip(contacts, z, strict=True))
        raise PlatformError(
            f"the wheels' lowest points are at different heights ({heights}); mm-dyn's ground contact needs a flat "
            "floor under every wheel: check the wheel radii (Wheel(..., radius=...))"
        )
    return float(z.mean())


def support_contacts(robot, points, floor: float) -> list[Contact]:
    """Resolve ``support_points`` (frame names or platform-frame points) into contacts.

    Args:
        robot: The robot.
        points: Frame names fixed to the platform body, or points in the platform frame:
            (x, y) on the floor or (x, y, z) [m].
        floor: Floor height in the platform frame [m].

    Raises:
        InvalidArgumentError: a point that is not a frame name or a 2- or 3-vector, a frame on a
            moving link, or a point that does not touch the floor.
    """
    if isinstance(points, str) or not isinstance(points, Sequence | np.ndarray):
        raise InvalidArgumentError(
            "support_points", points, "a list of frame names or platform-frame points [(x, y) or (x, y, z)] [m]"
        )
    model = robot.model
    out: list[Contact] = []
    zero = np.zeros(3)
    for i, p in enumerate(points):
        if isinstance(p, str):
            fid = robot.frame_id(p)
            frame = model.frames[fid]
            if frame.parentJoint != PLATFORM_JOINT:
                raise InvalidArgumentError(
                    "support_points",
                    p,
                    f"a frame fixed to the platform body; {p!r} moves with joint {model.names[frame.parentJoint]!r}: "
                    "a support point carries load from the platform, so name a frame of the platform body (or a "
                    "link fixed to it) or give the point in the platform frame",
                )
            # frames under the platform joint: placement in the platform (joint 3) frame
            point = np.array(frame.placement.translation, dtype=float)
            name = p
        else:
            try:
                arr = np.asarray(p, dtype=float)
            except (TypeError, ValueError) as exc:
                raise InvalidArgumentError("support_points", p, "a frame name or a point (x, y[, z]) [m]") from exc
            if arr.shape not in ((2,), (3,)) or not np.isfinite(arr).all():
                raise InvalidArgumentError("support_points", p, "a frame name or a finite point (x, y[, z]) [m]")
            point = np.array([arr[0], arr[1], floor if arr.shape == (2,) else arr[2]])
            name = f"support_{i}"
        if abs(point[2] - floor) > FLOOR_TOLERANCE:
            raise InvalidArgumentError(
                "support_points",
                p,
                f"a point on the floor: it is {point[2] - floor:+.4g} m from the floor (z = {floor:.4g} m in the "
                "platform frame, the wheels' lowest points); give (x, y) only to put it on the floor",
            )
        point[2] = floor
        out.append(Contact(name, "support", PLATFORM_JOINT, None, 0.0, None, zero, point, 0))
    names = [c.name for c in out]
    if len(set(names)) != len(names):
        raise InvalidArgumentError("support_points", list(points), "distinct support points")
    return out


def traction_directions(contact: Contact, axle: np.ndarray) -> list[np.ndarray]:
    """The contact's traction directions in the world, from its axle ``axle`` (world, shape (3,))."""
    if contact.n_traction == 0:
        return []
    t = np.array([-axle[1], axle[0], 0.0])
    if contact.roller_angle is None:
        return [t, axle]
    g = contact.roller_angle
    return [math.cos(g) * axle + math.sin(g) * t]


def list_contacts(robot) -> tuple[Contact, ...]:
    """Every floor contact of ``robot``: its wheels and casters (``robot.constraint``), then its support points."""
    return robot.contacts()
