"""Wheeled platforms and their velocity constraints.

A platform is described by its wheel joints; everything else comes from the
robot's kinematic tree. For each wheel, the velocity of the wheel's material
point in contact with the floor follows from Pinocchio frame Jacobians:

.. math::

    v_c = v_O + \\omega \\times (-r \\hat z), \\qquad
    J_c(q) = J_O(q) + r\\,[\\hat z]_\\times J_\\omega(q) \\in \\mathbb{R}^{3 \\times n}

where :math:`O` is the wheel centre (the wheel joint's origin), :math:`r` the
radius and :math:`\\hat z` the world vertical. With the axle :math:`a` (the
joint's spin axis, horizontal) and the rolling direction :math:`t = \\hat z
\\times a`:

- a conventional (fixed) wheel forbids both in-plane slip directions,
  :math:`t^T J_c \\dot q = 0` and :math:`a^T J_c \\dot q = 0`;
- a Swedish wheel with roller angle :math:`\\gamma` forbids slip along the axis
  of the roller in contact only, :math:`u^T J_c \\dot q = 0` with
  :math:`u = \\cos\\gamma\\, a + \\sin\\gamma\\, t` (the roller may spin freely
  about :math:`u`). :math:`\\gamma` is measured from the axle towards
  :math:`t`, counter-clockwise seen from above; flipping the sign of the joint
  axis flips :math:`a` and :math:`t` together, so :math:`\\gamma` does not
  depend on how the URDF orients the axle. The orthogonal ("omni") wheel is
  :math:`\\gamma = 90°` (:math:`u = t`), a mecanum wheel
  :math:`\\gamma = \\pm 45°`;
- a castor wheel (:class:`Caster`) is a conventional wheel on a vertical swivel
  joint whose axis does not pass through the contact point (the trail): both
  in-plane slip directions are forbidden, which fixes the swivel rate and the
  wheel speed from the platform's motion;
- a steered (centred orientable) wheel (:class:`SteeredWheel`) is a conventional
  wheel on a vertical steering joint whose axis passes through the contact
  point: the steering angle β is a configuration coordinate that the contact
  rows depend on, and its rate ζ = β' does not move the contact. Its rolling row
  fixes the wheel speed; its lateral row constrains the base. A module of two
  wheels on either side of a zero-trail steering axis (PR2's casters) has one
  rolling row per wheel (the steering rate turns the wheels in opposite
  senses) and one lateral row. With several steered wheels the axle lines must
  meet in one instantaneous centre of rotation: see :mod:`mm_dyn.steering`.

Stacking the rows gives the Pfaffian constraint :math:`A(q)\\,\\dot q = 0`
(the paper's :math:`G(q)\\dot q = 0`, Eq. 5 and 14); see
:mod:`mm_dyn.constraints` for its null-space basis :math:`F(q)`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .exceptions import InvalidArgumentError

WheelKind = Literal["conventional", "omni", "swedish"]
WHEEL_KINDS: tuple[str, ...] = ("conventional", "omni", "swedish")


def _check_radius(radius: float | None) -> None:
    if radius is not None and not (isinstance(radius, int | float) and np.isfinite(radius) and radius > 0):
        raise InvalidArgumentError("radius", radius, "a positive radius [m] or None")


@dataclass(frozen=True)
class Wheel:
    """One wheel of a platform, bolted to the platform body.

    Attributes:
        joint: Name of the wheel's revolute or continuous joint in the URDF.
        kind: ``"conventional"`` (no slip in either in-plane direction),
            ``"swedish"`` (rollers at ``roller_angle``: no slip along the axis
            of the roller in contact) or ``"omni"`` (the Swedish wheel with
            ``roller_angle = pi/2``, an orthogonal wheel: no slip along its
            drive direction only).
        radius: Wheel radius [m]. ``None`` reads it from the cylinder geometry
            of the wheel's link in the URDF.
        roller_angle: Angle γ [rad] from the axle to the axis of the roller in
            contact, counter-clockwise seen from above; required for
            ``"swedish"``, ``pi/2`` for ``"omni"``, unused for ``"conventional"``.
            ``math.radians(45)`` and ``math.radians(-45)`` are the two mecanum
            handednesses; γ = 0 (rollers along the axle) would not constrain
            the wheel speed and is rejected.
    """

    joint: str
    kind: WheelKind = "conventional"
    radius: float | None = None
    roller_angle: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.joint, str) or not self.joint:
            raise InvalidArgumentError("joint", self.joint, "a joint name (non-empty string)")
        if self.kind not in WHEEL_KINDS:
            raise InvalidArgumentError("kind", self.kind, f"one of {WHEEL_KINDS}")
        _check_radius(self.radius)
        if self.kind == "omni":
            if self.roller_angle is not None and abs(math.sin(self.roller_angle)) < 1 - 1e-12:
                raise InvalidArgumentError(
                    "roller_angle", self.roller_angle, "pi/2 (or None) for an omni wheel; use kind='swedish'"
                )
            object.__setattr__(self, "roller_angle", math.pi / 2)
        elif self.kind == "swedish":
            g = self.roller_angle
            if not isinstance(g, int | float) or not math.isfinite(g):
                raise InvalidArgumentError(
                    "roller_angle", g, "the roller angle [rad] of a Swedish wheel, e.g. math.radians(45)"
                )
            if abs(g) > 2 * math.pi:
                raise InvalidArgumentError("roller_angle", g, "an angle in radians (|γ| <= 2 pi); use math.radians")
            if abs(math.sin(g)) < 1e-6:
                raise InvalidArgumentError(
                    "roller_angle",
                    g,
                    "an angle with sin(γ) != 0: rollers along the axle (γ = 0) leave the wheel speed free",
                )
        elif self.roller_angle is not None:
            raise InvalidArgumentError("roller_angle", self.roller_angle, "None for a conventional wheel")


@dataclass(frozen=True)
class Caster:
    """A castor wheel: a vertical swivel joint carrying a wheel whose contact trails the swivel axis.

    Its contact forbids slip in both in-plane directions, which fixes the swivel
    rate and the wheel speed from the platform's motion: both coordinates are
    dependent. With ``actuated=False`` (a passive caster, as on Fetch, Stretch,
    TIAGo) neither joint is an input; with ``actuated=True`` (a powered caster,
    as on PR2) both are, and the base is omnidirectional and over-actuated.

    Attributes:
        swivel: Name of the swivel joint (revolute or continuous, vertical axis).
        wheel: Name of the wheel joint, carried by the swivel joint (horizontal axle).
        radius: Wheel radius [m]; ``None`` reads it from the URDF.
        actuated: Whether both joints are driven.
    """

    swivel: str
    wheel: str
    radius: float | None = None
    actuated: bool = False

    def __post_init__(self) -> None:
        for name in ("swivel", "wheel"):
            val = getattr(self, name)
            if not isinstance(val, str) or not val:
                raise InvalidArgumentError(name, val, "a joint name (non-empty string)")
        if self.swivel == self.wheel:
            raise InvalidArgumentError("wheel", self.wheel, "a joint other than the swivel joint")
        _check_radius(self.radius)
        if not isinstance(self.actuated, bool):
            raise InvalidArgumentError("actuated", self.actuated, "True or False")


@dataclass(frozen=True)
class SteeredWheel:
    """A steered (centred orientable) wheel, or a steering module of two wheels (PR2's "casters").

    A vertical steering joint carries either one conventional wheel whose contact
    point lies on the steering axis (zero trail), or two wheels on one axle on
    either side of the axis (a small differential drive on the steering joint, as
    PR2's four casters). The steering angle β is a coordinate of the model and
    its rate ζ = β' an input (Campion, Bastin and d'Andréa-Novel's configuration
    kinematic model); both the steering and the wheel joints are actuated unless
    named in ``passive_joints=[...]``. A wheel whose contact trails the steering
    axis is a castor: :class:`Caster` (``actuated=True`` for a powered one).

    Attributes:
        steer: Name of the steering joint (revolute or continuous, vertical axis).
        wheel: Name of the wheel joint carried by the steering joint, or a pair of
            names (two wheels on either side of the steering axis).
        radius: Wheel radius [m]; ``None`` reads it from the URDF.
    """

    steer: str
    wheel: str | tuple[str, str]
    radius: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.steer, str) or not self.steer:
            raise InvalidArgumentError("steer", self.steer, "the steering joint's name (non-empty string)")
        wheel = self.wheel
        if isinstance(wheel, list):
            wheel = tuple(wheel)
            object.__setattr__(self, "wheel", wheel)
        names = (wheel,) if isinstance(wheel, str) else wheel
        if not isinstance(names, tuple) or len(names) not in (1, 2) or not all(isinstance(w, str) and w for w in names):
            raise InvalidArgumentError(
                "wheel", self.wheel, "a wheel joint name, or a pair (left, right) of wheel joint names"
            )
        if len(set(names)) != len(names) or self.steer in names:
            raise InvalidArgumentError("wheel", self.wheel, "wheel joints other than the steering joint and each other")
        _check_radius(self.radius)

    @property
    def wheels(self) -> tuple[str, ...]:
        """The wheel joint names (one, or two for a module)."""
        return (self.wheel,) if isinstance(self.wheel, str) else tuple(self.wheel)


def _steered(steered: Sequence[SteeredWheel]) -> tuple[SteeredWheel, ...]:
    if isinstance(steered, SteeredWheel) or not isinstance(steered, Sequence):
        raise InvalidArgumentError("steered", steered, "a list of SteeredWheel(steer=..., wheel=...)")
    for s in steered:
        if not isinstance(s, SteeredWheel):
            raise InvalidArgumentError("steered", s, "SteeredWheel(steer=..., wheel=...) objects")
    return tuple(steered)


def _casters(casters: Sequence[Caster]) -> tuple[Caster, ...]:
    if isinstance(casters, Caster) or not isinstance(casters, Sequence):
        raise InvalidArgumentError("casters", casters, "a list of Caster(swivel=..., wheel=...)")
    for c in casters:
        if not isinstance(c, Caster):
            raise InvalidArgumentError("casters", c, "Caster(swivel=..., wheel=...) objects")
    return tuple(casters)


class Platform:
    """Base class of platform specifications.

    Args:
        wheels: The wheels bolted to the platform body, in the order of the constraint rows.
        casters: Castor wheels (:class:`Caster`).
        independent: Which platform coordinates form the reduced velocity:
            ``"wheels"`` (wheel speeds) or ``"base"`` (x', y', phi').
        steered: Steered wheels and steering modules (:class:`SteeredWheel`).

    Attributes:
        wheels: The wheels.
        casters: The casters.
        steered: The steered wheels.
        independent: As above.
    """

    kind: str = "platform"
    independent: Literal["wheels", "base"] = "base"

    def __init__(
        self,
        wheels: Sequence[Wheel],
        casters: Sequence[Caster] = (),
        independent: Literal["wheels", "base"] | None = None,
        steered: Sequence[SteeredWheel] = (),
    ) -> None:
        self.wheels: tuple[Wheel, ...] = tuple(wheels)
        for w in self.wheels:
            if not isinstance(w, Wheel):
                raise InvalidArgumentError("wheels", w, "Wheel(joint, kind, radius) objects")
        self.casters: tuple[Caster, ...] = _casters(casters)
        if independent is not None:
            if independent not in ("wheels", "base"):
                raise InvalidArgumentError("independent", independent, "'wheels' or 'base'")
            self.independent = independent
        self.steered: tuple[SteeredWheel, ...] = _steered(steered)
        names = [w.joint for w in self.wheels] + [j for c in self.casters for j in (c.swivel, c.wheel)]
        names += [j for s in self.steered for j in (s.steer, *s.wheels)]
        if len(set(names)) != len(names):
            raise InvalidArgumentError("wheels", names, "distinct wheel, caster and steering joint names")

    @property
    def wheel_names(self) -> tuple[str, ...]:
        """Names of the wheel joints bolted to the platform body."""
        return tuple(w.joint for w in self.wheels)

    @property
    def caster_joint_names(self) -> tuple[str, ...]:
        """Names of the casters' swivel and wheel joints."""
        return tuple(j for c in self.casters for j in (c.swivel, c.wheel))

    @property
    def steered_joint_names(self) -> tuple[str, ...]:
        """Names of the steered wheels' steering and wheel joints."""
        return tuple(j for s in self.steered for j in (s.steer, *s.wheels))

    def wheel_radius_specs(self) -> tuple[tuple[str, float | None], ...]:
        """(joint name, given radius or None) of every joint whose wheel radius the loader must know.

        The wheels bolted to the body, then the casters' wheels, then the steered wheels.
        """
        out = [(w.joint, w.radius) for w in self.wheels] + [(c.wheel, c.radius) for c in self.casters]
        out += [(w, s.radius) for s in self.steered for w in s.wheels]
        return tuple(out)

    def __repr__(self) -> str:
        extra = f", casters={len(self.casters)}" if self.casters else ""
        extra += f", steered={[s.steer for s in self.steered]!r}" if self.steered else ""
        return f"{type(self).__name__}(wheels={list(self.wheel_names)!r}{extra})"


class DifferentialDrive(Platform):
    """A nonholonomic differential-drive platform (two conventional wheels).

    The reduced velocity v holds the two wheel speeds and the arm joint speeds,
    in the order these coordinates have in q (Pinocchio's order); the platform
    cannot slip sideways (the paper's Eq. 5) and each wheel rolls.

    Args:
        left_wheel: Name of the left wheel joint.
        right_wheel: Name of the right wheel joint.
        radius: Wheel radius [m]; ``None`` reads it from the URDF.
        casters: Castor wheels (:class:`Caster`), usually passive.
    """

    kind = "differential_drive"
    independent = "wheels"

    def __init__(
        self, left_wheel: str, right_wheel: str, radius: float | None = None, casters: Sequence[Caster] = ()
    ) -> None:
        super().__init__(
            [Wheel(left_wheel, "conventional", radius), Wheel(right_wheel, "conventional", radius)], casters
        )


class Omnidirectional(Platform):
    """A holonomic omnidirectional platform.

    The reduced velocity is the platform's world velocity (x', y', phi') and
    the arm joint speeds; the wheel speeds follow from the wheels' rolling
    constraints (the wheels' inverse kinematics).

    Args:
        wheels: Wheel joint names (omni/orthogonal wheels) or :class:`Wheel`
            objects (for example Swedish wheels). An empty list gives a free
            planar base whose three coordinates are then actuated directly:
            forces along the world x and y axes [N] and a torque about the
            vertical [N·m].
        radius: Radius [m] for the wheels given by name; ``None`` reads it from
            the URDF.
        casters: Castor wheels (:class:`Caster`), e.g. powered casters.
    """

    kind = "omnidirectional"
    independent = "base"

    def __init__(
        self, wheels: Sequence[str | Wheel] = (), radius: float | None = None, casters: Sequence[Caster] = ()
    ) -> None:
        if isinstance(wheels, str) or not isinstance(wheels, Sequence):
            raise InvalidArgumentError("wheels", wheels, "a list of wheel joint names (or Wheel objects)")
        specs = [w if isinstance(w, Wheel) else Wheel(w, "omni", radius) for w in wheels]
        super().__init__(specs, casters)


#: Default roller angles [rad] of :class:`Mecanum`, the usual X arrangement.
MECANUM_ROLLER_ANGLES: dict[str, float] = {
    "front_left": math.pi / 4,
    "front_right": -math.pi / 4,
    "rear_left": -math.pi / 4,
    "rear_right": math.pi / 4,
}


class Mecanum(Omnidirectional):
    """Four mecanum wheels in the usual X arrangement (youBot, Ridgeback, Summit-XL, TIAGo Pro).

    The reduced velocity is (x', y', phi') and the arm joint speeds, as for
    :class:`Omnidirectional`. Roller handedness is not in a URDF; the default
    is the arrangement of the textbook inverse kinematics (Lynch and Park,
    *Modern Robotics*, Eq. 13.10): with x forward, y left and the wheel centres
    at (±l, ±w), a wheel of radius r turns at

    .. math::
        r\\,\\omega_{fl} = \\dot x_b - \\dot y_b - (l+w)\\dot\\varphi, \\quad
        r\\,\\omega_{fr} = \\dot x_b + \\dot y_b + (l+w)\\dot\\varphi,

        r\\,\\omega_{rl} = \\dot x_b + \\dot y_b - (l+w)\\dot\\varphi, \\quad
        r\\,\\omega_{rr} = \\dot x_b - \\dot y_b + (l+w)\\dot\\varphi

    (platform-frame velocities, wheel speeds positive when the wheel rolls
    forward). The roller in contact then points along (1, -1)/√2 in the
    platform frame (x, y) at the front-left and rear-right wheels (roller angle
    γ = +45°) and along (1, 1)/√2 at the front-right and rear-left wheels
    (γ = -45°); seen from above, the bottom rollers form an "O" and the top
    rollers the "X". A platform with the opposite handedness (wheels swapped
    left/right) is ``Mecanum(..., roller_angles={"front_left": -math.pi / 4, ...})``.

    Args:
        front_left, front_right, rear_left, rear_right: Wheel joint names.
        radius: Wheel radius [m] (the roller envelope); ``None`` reads it from the URDF.
        roller_angles: Per-wheel roller angles γ [rad] overriding the defaults
            (keys ``"front_left"``, ``"front_right"``, ``"rear_left"``, ``"rear_right"``).
        casters: Castor wheels (:class:`Caster`).
    """

    kind = "mecanum"

    def __init__(
        self,
        front_left: str,
        front_right: str,
        rear_left: str,
        rear_right: str,
        radius: float | None = None,
        roller_angles: Mapping[str, float] | None = None,
        casters: Sequence[Caster] = (),
    ) -> None:
        angles = dict(MECANUM_ROLLER_ANGLES)
        if roller_angles is not None:
            if not isinstance(roller_angles, Mapping):
                raise InvalidArgumentError("roller_angles", roller_angles, f"a dict with keys {list(angles)}")
            unknown = set(roller_angles) - set(angles)
            if unknown:
                raise InvalidArgumentError("roller_angles", sorted(unknown), f"keys among {list(angles)}")
            angles.update(roller_angles)
        joints = {
            "front_left": front_left,
            "front_right": front_right,
            "rear_left": rear_left,
            "rear_right": rear_right,
        }
        super().__init__([Wheel(joints[k], "swedish", radius, angles[k]) for k in joints], casters=casters)
        self.roller_angles: dict[str, float] = angles


def rotation_2d(phi: float) -> np.ndarray:
    """R(phi) ∈ R^{2×2}, rotation of the platform frame to the world [rad]."""
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])
