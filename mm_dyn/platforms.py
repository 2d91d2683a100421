"""Wheeled platforms and their velocity constraints.

A platform is described by its wheel joints; everything else comes from the
robot's kinematic tree. For each wheel, the velocity of the wheel's material
point in contact with the floor follows from Pinocchio frame Jacobians:

.. math::

    v_c = v_O + \\omega \\times (-r \\hat z), \\qquad
    J_c(q) = J_O(q) + r\\,[\\hat z]_\\times J_\\omega(q) \\in \\mathbb{R}^{3 \\times n}

where :math:`O` is the wheel centre (the wheel joint's origin), :math:`r` the
radius and :math:`\\hat z` the world vertical. A conventional wheel forbids both
in-plane slip directions (rolling direction :math:`t = \\hat z \\times a` and
axle direction :math:`a`), an omnidirectional (orthogonal, Swedish) wheel only
its drive direction :math:`t`. Stacking the rows gives the Pfaffian constraint
:math:`A(q)\\,\\dot q = 0` (the paper's :math:`G(q)\\dot q = 0`, Eq. 5 and 14).

A basis :math:`F(q)` of its null space follows by coordinate partitioning: the
reduced velocity :math:`v` is a subset of :math:`\\dot q`, and
:math:`\\dot q = F(q) v` (Eq. 10). With the wheels mounted on the platform body
the constraint is constant in the platform frame, so :math:`F` depends on the
heading :math:`\\varphi` alone and :math:`\\dot F v = \\dot\\varphi\\,
\\partial F / \\partial \\varphi\\, v` is exact.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .exceptions import InvalidArgumentError

WheelKind = Literal["conventional", "omni"]
WHEEL_KINDS: tuple[str, ...] = ("conventional", "omni")


@dataclass(frozen=True)
class Wheel:
    """One wheel of a platform.

    Attributes:
        joint: Name of the wheel's revolute or continuous joint in the URDF.
        kind: ``"conventional"`` (no slip in either in-plane direction) or
            ``"omni"`` (an orthogonal/Swedish wheel: no slip along its drive
            direction only).
        radius: Wheel radius [m]. ``None`` reads it from the cylinder geometry
            of the wheel's link in the URDF.
    """

    joint: str
    kind: WheelKind = "conventional"
    radius: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.joint, str) or not self.joint:
            raise InvalidArgumentError("joint", self.joint, "a joint name (non-empty string)")
        if self.kind not in WHEEL_KINDS:
            raise InvalidArgumentError("kind", self.kind, f"one of {WHEEL_KINDS}")
        if self.radius is not None and not (
            isinstance(self.radius, int | float) and np.isfinite(self.radius) and self.radius > 0
        ):
            raise InvalidArgumentError("radius", self.radius, "a positive radius [m] or None")


class Platform:
    """Base class of platform specifications.

    Attributes:
        wheels: The wheels, in the order of the constraint rows.
        independent: Which platform coordinates form the reduced velocity:
            ``"wheels"`` (wheel speeds) or ``"base"`` (x', y', phi').
    """

    kind: str = "platform"
    independent: Literal["wheels", "base"] = "base"

    def __init__(self, wheels: Sequence[Wheel]) -> None:
        self.wheels: tuple[Wheel, ...] = tuple(wheels)
        names = [w.joint for w in self.wheels]
        if len(set(names)) != len(names):
            raise InvalidArgumentError("wheels", names, "distinct wheel joint names")

    @property
    def wheel_names(self) -> tuple[str, ...]:
        """Names of the wheel joints."""
        return tuple(w.joint for w in self.wheels)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(wheels={list(self.wheel_names)!r})"


class DifferentialDrive(Platform):
    """A nonholonomic differential-drive platform (two conventional wheels).

    The reduced velocity v holds the two wheel speeds and the arm joint speeds,
    in the order these coordinates have in q (Pinocchio's order); the platform
    cannot slip sideways (the paper's Eq. 5) and each wheel rolls.

    Args:
        left_wheel: Name of the left wheel joint.
        right_wheel: Name of the right wheel joint.
        radius: Wheel radius [m]; ``None`` reads it from the URDF.
    """

    kind = "differential_drive"
    independent = "wheels"

    def __init__(self, left_wheel: str, right_wheel: str, radius: float | None = None) -> None:
        super().__init__([Wheel(left_wheel, "conventional", radius), Wheel(right_wheel, "conventional", radius)])


class Omnidirectional(Platform):
    """A holonomic omnidirectional platform.

    The reduced velocity is the platform's world velocity (x', y', phi') and
    the arm joint speeds; the wheel speeds follow from the omni wheels' rolling
    constraints (the wheels' inverse kinematics).

    Args:
        wheels: Wheel joint names (omni/orthogonal wheels) or :class:`Wheel`
            objects. An empty list gives a free planar base whose three
            coordinates are then actuated directly: forces along the world x
            and y axes [N] and a torque about the vertical [N·m].
        radius: Radius [m] for the wheels given by name; ``None`` reads it from
            the URDF.
    """

    kind = "omnidirectional"
    independent = "base"

    def __init__(self, wheels: Sequence[str | Wheel] = (), radius: float | None = None) -> None:
        if isinstance(wheels, str) or not isinstance(wheels, Sequence):
            raise InvalidArgumentError("wheels", wheels, "a list of wheel joint names (or Wheel objects)")
        specs = [w if isinstance(w, Wheel) else Wheel(w, "omni", radius) for w in wheels]
        super().__init__(specs)


def rotation_2d(phi: float) -> np.ndarray:
    """R(phi) ∈ R^{2×2}, rotation of the platform frame to the world [rad]."""
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])
