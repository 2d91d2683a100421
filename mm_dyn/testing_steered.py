"""Steered and skid-steer wheel arrangements for :func:`mm_dyn.testing.random_robot`.

Registered on import (by :mod:`mm_dyn.testing`) beside the arrangements of
:mod:`mm_dyn.testing_arrangements`:

- ``steered_casters``: Campion class (2,1), one steered drive wheel and 1-3 passive casters;
- ``car_like``: class (1,1), a fixed rear axle and two Ackermann-tied steered front wheels
  (:class:`~mm_dyn.CarLike`) at a random heading, wheelbase and tracks;
- ``swerve``: class (1,2), 2-4 steering modules at random placements, each a single steered
  wheel or a PR2-type module of two wheels on either side of its steering axis (:class:`~mm_dyn.Swerve`);
- ``skid_steer``: 2-3 fixed wheels per side, the ICR approximation (:class:`~mm_dyn.SkidSteer`) with a
  random track factor α ∈ [1, 2] and ICR offset x_0 ∈ [-0.1, 0.1] m.

A steering joint is written with a random ``<origin rpy>`` and its ``<axis>`` chosen so that
it is vertical in the platform frame (``axis = ±Rᵀ e_z``); the wheels below it are written in
that rotated frame, so the loader's axis and contact geometry are exercised at every orientation.
"""

from __future__ import annotations

import math

import numpy as np

from ._urdf_writer import random_inertia, random_rotation, rotation_rpy, unit
from .exceptions import InvalidArgumentError, PlatformError, WheelError
from .platforms import Platform, SteeredWheel
from .skid_steer import SkidSteer
from .steered_platforms import CarLike, SteeredPlatform, Swerve
from .testing_arrangements import BASE_LINK, PlatformBuilder, _passive_casters, _radius, register_arrangement

Z = np.array([0.0, 0.0, 1.0])
MODULE_DEFECTS = (None, "tilted_steering", "wheel_not_carried", "steered_trail", "module_axles_differ")


def _rpy_of(R: np.ndarray) -> tuple[float, float, float]:
    """URDF ``rpy`` [rad] of a rotation matrix (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    return (math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0]))


def steered_module(
    b: PlatformBuilder,
    name: str,
    position,
    radius: float,
    axle_angle: float,
    wheels: int = 1,
    half_gap: float = 0.05,
    kind: str = "continuous",
    limit: float = math.pi,
    defect: str | None = None,
) -> SteeredWheel:
    """A steering joint ``name + '_steer'`` at ``position`` (x, y) [m] carrying one or two wheels.

    Args:
        b: The builder.
        name: Prefix of the joint names (``<name>_steer``, ``<name>_wheel`` or ``<name>_wheel_l/_r``).
        position: (x, y) of the steering axis in the platform frame [m].
        radius: Wheel radius [m].
        axle_angle: Direction of the wheels' axle at zero steering, from the platform's x axis [rad].
        wheels: 1 (the contact on the steering axis) or 2 (at ``+half_gap`` and, 30 % of the time,
            ``-[0.5, 1.5] half_gap`` otherwise ``-half_gap`` [m] along the axle).
        half_gap: The first wheel's distance from the steering axis in a two-wheel module [m].
        kind: ``"continuous"`` or ``"revolute"`` (limits ``±limit`` [rad]).
        limit: The revolute steering limit [rad].
        defect: ``"tilted_steering"`` (axis 11 deg off the vertical), ``"wheel_not_carried"`` (the
            wheel joint on the platform body), ``"steered_trail"`` (the contact 3 cm behind the axis),
            ``"module_axles_differ"`` (a module's second wheel turned by 0.3 rad); None.
    """
    if wheels not in (1, 2):
        raise InvalidArgumentError("wheels", wheels, "1 (a steered wheel) or 2 (a two-wheel module)")
    if kind not in ("continuous", "revolute"):
        raise InvalidArgumentError("kind", kind, "'continuous' or 'revolute' (the steering joint's type)")
    if defect not in MODULE_DEFECTS:
        raise InvalidArgumentError("defect", defect, f"one of {MODULE_DEFECTS}")
    rng = b.rng
    height = radius + float(rng.uniform(0.02, 0.2))
    R = random_rotation(rng) if rng.random() < 0.7 else np.eye(3)
    rpy = _rpy_of(R)
    R = rotation_rpy(rpy)  # the rotation the URDF's rpy gives, to rounding
    vertical = Z if defect != "tilted_steering" else unit(Z + np.array([0.2, 0.0, 0.0]))
    sign = float(rng.choice([-1.0, 1.0]))
    mass = float(rng.uniform(0.05, 1.0))
    com = R.T @ np.array([*rng.uniform(-0.02, 0.02, size=2), float(rng.uniform(-0.05, 0.0))])
    link = b.urdf.link(name + "_steer_link", mass, com, random_inertia(rng, mass, 0.1))
    limits = (-limit, limit) if kind == "revolute" else None
    steer = b.urdf.joint(
        name + "_steer",
        kind,
        BASE_LINK,
        link,
        xyz=(position[0], position[1], height),
        rpy=rpy,
        axis=sign * (R.T @ vertical),
        limits=limits,
        damping=b._damping(),
    )
    b.wheel_joints.append(steer)
    axle = np.array([math.cos(axle_angle), math.sin(axle_angle), 0.0])
    drop = np.array([0.0, 0.0, radius - height])
    if wheels == 1:
        centres = [drop]
        if defect == "steered_trail":
            centres = [drop + 0.03 * np.cross(Z, axle)]
        names = [name + "_wheel"]
    else:
        other = half_gap * (float(rng.uniform(0.5, 1.5)) if rng.random() < 0.3 else 1.0)  # sometimes off-centre
        centres = [drop + half_gap * axle, drop - other * axle]
        names = [name + "_wheel_l", name + "_wheel_r"]
    joints = []
    for k, (wname, centre) in enumerate(zip(names, centres, strict=True)):
        a = axle
        if defect == "module_axles_differ" and k == 1:  # beside the axis, on an axle line of its own
            a = np.array([math.cos(axle_angle + 0.3), math.sin(axle_angle + 0.3), 0.0])
            centre = drop - half_gap * a
        a = float(rng.choice([-1.0, 1.0])) * a
        if defect == "wheel_not_carried":  # the same place, but bolted to the platform body
            pos = np.array([position[0], position[1], height]) + centre
            joints.append(b.wheel(wname, pos, a, radius))
        else:
            joints.append(b.wheel(wname, R.T @ centre, R.T @ a, radius, parent=link))
    return SteeredWheel(steer=steer, wheel=joints[0] if wheels == 1 else (joints[0], joints[1]))


def steered_casters(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """Class (2,1): one steered drive wheel (zero trail; 30 % a two-wheel module) and 1-3 passive casters."""
    r = _radius(rng)
    pos = rng.uniform(-0.3, 0.3, size=2)
    kind = "continuous" if rng.random() < 0.5 else "revolute"
    limit = float(rng.uniform(0.5, math.pi))
    steered_defect = defect if defect in ("tilted_steering", "wheel_not_carried", "steered_trail") else None
    pair = defect != "steered_trail" and rng.random() < 0.3  # sometimes a PR2-type two-wheel module
    gap = float(rng.uniform(0.03, 0.08))
    angle = float(rng.uniform(-math.pi, math.pi))
    wheel = steered_module(b, "steered", pos, r, angle, 2 if pair else 1, gap, kind, limit, steered_defect)
    casters = _passive_casters(rng, b, int(rng.integers(1, 4)), defect)
    return SteeredPlatform([wheel], casters=casters)


def car_like(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """Class (1,1): a rear axle and two steered front wheels tied by the Ackermann condition.

    The car's forward direction is at a random heading ψ in the platform frame, wheelbase L ∈ [0.3, 0.9] m,
    rear and front tracks T ∈ [0.25, 0.7] m. On the 80 % with revolute steering joints, the limit
    |β| ≤ β_max = min(0.7, atan(L / (T_r + 0.2))) keeps the instantaneous centre of rotation at least 0.2 m
    from the drive wheel's (rear-left) contact, where the rear-left speed could not set the motion; the
    others have continuous steering joints, whose random angles can come near that point.
    """
    r = _radius(rng)
    psi = float(rng.uniform(-math.pi, math.pi))
    fwd = np.array([math.cos(psi), math.sin(psi), 0.0])
    left = np.cross(Z, fwd)
    centre = np.array([*rng.uniform(-0.15, 0.15, size=2), 0.0])
    L = float(rng.uniform(0.3, 0.9))
    t_r, t_f = (float(x) for x in rng.uniform(0.25, 0.7, size=2))
    rear = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        c = centre - 0.5 * L * fwd + 0.5 * s * t_r * left + np.array([0.0, 0.0, r])
        if defect == "rear_wheels_apart" and side == "right":
            c = c + 0.15 * fwd  # the rear wheels on two parallel axle lines: no common axle
        rear[side] = b.wheel(f"wheel_rear_{side}", c, float(rng.choice([-1.0, 1.0])) * left, r)
    beta_max = min(0.7, math.atan(L / (t_r + 0.2)))
    kind = "revolute" if rng.random() < 0.8 else "continuous"
    front = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        p = centre + 0.5 * L * fwd + 0.5 * s * t_f * left
        if defect == "coincident_axles" and side == "left":
            p = centre - 0.5 * L * fwd + 0.5 * (t_r + 0.3) * left  # on the rear axle line
        steer_defect = defect if defect in ("tilted_steering", "wheel_not_carried") and side == "right" else None
        front[side] = steered_module(
            b, f"front_{side}", p[:2], r, psi + math.pi / 2, 1, 0.0, kind, beta_max, steer_defect
        )
    casters = _passive_casters(rng, b, 1, defect) if rng.random() < 0.2 else []
    return CarLike(rear["left"], rear["right"], front["left"], front["right"], casters=casters)


def swerve(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """Class (1,2): 2-4 steering modules around the centre, each one wheel or a PR2-type pair; 20 % a caster."""
    count = int(rng.integers(2, 5))
    if defect == "coincident_defining":
        count = max(count, 3)  # a coordinated module, whose ICR the first and last fix
    first_pair = defect == "module_axles_differ"  # the defect needs a two-wheel module first
    r = _radius(rng) * 0.8
    start = float(rng.uniform(-math.pi, math.pi))
    positions = []
    for i in range(count):
        theta = start + 2 * math.pi * i / count + float(rng.uniform(-0.3, 0.3))
        rho = float(rng.uniform(0.15, 0.45))
        positions.append(np.array([rho * math.cos(theta), rho * math.sin(theta)]))
    angles = [float(rng.uniform(-math.pi, math.pi)) for _ in range(count)]
    if defect == "coincident_defining":  # the first and last axle lines both along the line through their axes
        d = positions[-1] - positions[0]
        angles[0] = angles[-1] = math.atan2(d[1], d[0])
    modules = []
    for i in range(count):
        pair = first_pair if i == 0 else bool(rng.random() < 0.4)
        mod_defect = (
            defect if i == 0 and defect in ("tilted_steering", "wheel_not_carried", "module_axles_differ") else None
        )
        kind = "continuous" if rng.random() < 0.7 else "revolute"
        modules.append(
            steered_module(
                b,
                f"module{i}",
                positions[i],
                r,
                angles[i],
                2 if pair else 1,
                float(rng.uniform(0.03, 0.08)),
                kind,
                math.pi,
                mod_defect,
            )
        )
    casters = _passive_casters(rng, b, 1, defect) if rng.random() < 0.2 else []
    return Swerve(modules, casters=casters)


def skid_steer(rng: np.random.Generator, b: PlatformBuilder, defect: str | None) -> Platform:
    """2-3 fixed wheels per side rolling along the platform's x axis; SkidSteer with random α and x_0."""
    r = _radius(rng)
    track = float(rng.uniform(0.3, 0.7))
    y_mid = float(rng.uniform(-0.05, 0.05))
    sides = {}
    for side, s in (("left", 1.0), ("right", -1.0)):
        count = 1 if (defect == "one_wheel_side" and side == "left") else int(rng.integers(2, 4))
        xs = sorted(rng.uniform(-0.4, 0.4, size=count), reverse=True)  # front to rear
        names = []
        for k, x in enumerate(xs):
            y = y_mid + 0.5 * s * track + float(rng.uniform(-0.02, 0.02))
            axle = np.array([0.0, float(rng.choice([-1.0, 1.0])), 0.0])
            if defect == "crooked_wheel" and side == "right" and k == 0:
                axle = unit(axle + np.array([0.3, 0.0, 0.0]))  # rolls 17 deg off the platform's x axis
            names.append(b.wheel(f"wheel_{side}{k}", (float(x), y, r), axle, r))
        sides[side] = names
    left, right = sides["left"], sides["right"]
    if defect == "sides_swapped":
        left, right = right, left
    icr_offset = float(rng.uniform(-0.1, 0.1))
    if rng.random() < 0.5:
        return SkidSteer(left, right, track_factor=float(rng.uniform(1.0, 2.0)), icr_offset=icr_offset)
    return SkidSteer(left, right, effective_track=track * float(rng.uniform(1.0, 2.0)), icr_offset=icr_offset)


register_arrangement(
    "steered_casters",
    steered_casters,
    {
        "tilted_steering": WheelError,
        "wheel_not_carried": WheelError,
        "steered_trail": WheelError,
        "zero_trail": WheelError,
    },
)
register_arrangement(
    "car_like",
    car_like,
    {
        "coincident_axles": PlatformError,
        "rear_wheels_apart": PlatformError,
        "tilted_steering": WheelError,
        "wheel_not_carried": WheelError,
    },
)
register_arrangement(
    "swerve",
    swerve,
    {
        "coincident_defining": PlatformError,
        "module_axles_differ": WheelError,
        "tilted_steering": WheelError,
        "wheel_not_carried": WheelError,
    },
)
register_arrangement(
    "skid_steer",
    skid_steer,
    {"one_wheel_side": InvalidArgumentError, "crooked_wheel": PlatformError, "sides_swapped": PlatformError},
)

__all__ = ["car_like", "skid_steer", "steered_casters", "steered_module", "swerve"]
