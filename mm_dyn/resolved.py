"""A platform's wheels, casters and mimic joints after resolution against the Pinocchio model."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class ResolvedWheel:
    """A wheel after resolution against the model.

    Attributes:
        joint: Joint name.
        joint_id: Pinocchio joint index.
        index: Index of the wheel angle in q (and of its speed in q').
        kind: ``"conventional"``, ``"omni"`` or ``"swedish"``.
        radius: Radius [m].
        center_in_platform: Wheel centre in the platform frame [m], shape (3,).
        axis_in_platform: Unit spin axis in the platform frame, shape (3,).
        roller_angle: Roller angle γ [rad] (None for a conventional wheel).
    """

    joint: str
    joint_id: int
    index: int
    kind: str
    radius: float
    center_in_platform: np.ndarray
    axis_in_platform: np.ndarray
    roller_angle: float | None = None

    @property
    def track_direction(self) -> np.ndarray:
        """Unit rolling direction t = z × a in the platform frame."""
        t = np.cross(_Z, self.axis_in_platform)
        return t / np.linalg.norm(t)

    @property
    def roller_axis(self) -> np.ndarray | None:
        """Axis u = cos γ a + sin γ t of the roller in contact, in the platform frame (None if conventional)."""
        if self.roller_angle is None:
            return None
        g = self.roller_angle
        return math.cos(g) * self.axis_in_platform + math.sin(g) * self.track_direction


@dataclass(frozen=True)
class ResolvedCaster:
    """A castor wheel after resolution against the model.

    Attributes:
        swivel: Swivel joint name.
        swivel_id: Its Pinocchio joint index.
        swivel_index: Index of the swivel angle in q.
        wheel: Wheel joint name.
        wheel_id: Its Pinocchio joint index.
        wheel_index: Index of the wheel angle in q.
        radius: Wheel radius [m].
        trail: Horizontal distance from the swivel axis to the contact point [m].
        actuated: Whether both joints are inputs.
    """

    swivel: str
    swivel_id: int
    swivel_index: int
    wheel: str
    wheel_id: int
    wheel_index: int
    radius: float
    trail: float
    actuated: bool


@dataclass(frozen=True)
class MimicJoint:
    """A URDF ``<mimic>`` joint: q_joint = multiplier · q_primary + offset.

    Attributes:
        joint: Mimicking joint name.
        index: Its index in q.
        primary: Name of the joint it mimics.
        primary_index: Index of that joint in q.
        multiplier: m [-].
        offset: Offset [rad or m].
    """

    joint: str
    index: int
    primary: str
    primary_index: int
    multiplier: float
    offset: float


@dataclass(frozen=True)
class ResolvedSteered:
    """A steered wheel (or two-wheel steering module) after resolution against the model.

    Attributes:
        steer: Steering joint name.
        steer_id: Its Pinocchio joint index.
        steer_index: Index of the steering angle β in q.
        wheels: Wheel joint names (one, or two for a module).
        wheel_ids: Their Pinocchio joint indices.
        wheel_indices: Indices of the wheel angles in q.
        radius: Wheel radius [m] (one per wheel), shape (len(wheels),).
        axis_point: The steering axis's point in the platform frame (x, y) [m], shape (2,).
        sign: σ = +1 (steering axis +z) or -1.
        axle: The wheels' axle direction in the platform frame at β = 0 (x, y), unit, shape (2,).
        independent: Whether β is a free coordinate (its rate an input of the model); otherwise it is
            coordinated with the other axles through the instantaneous centre of rotation (:mod:`mm_dyn.steering`).
    """

    steer: str
    steer_id: int
    steer_index: int
    wheels: tuple[str, ...]
    wheel_ids: tuple[int, ...]
    wheel_indices: tuple[int, ...]
    radius: tuple[float, ...]
    axis_point: np.ndarray
    sign: float
    axle: np.ndarray
    independent: bool = True
