"""Platforms with steered wheels: Campion, Bastin and d'Andréa-Novel's classes (2,1), (1,1) and (1,2).

A steered (centred orientable) wheel is a conventional wheel on a vertical
steering joint through its contact point (:class:`~mm_dyn.platforms.SteeredWheel`).
Campion et al. (1996) classify a wheeled base by its degree of mobility δm (the
dimension of the mobility inputs η, the kernel of the fixed and steered wheels'
lateral constraints) and its degree of steerability δs (the independent
steering angles, whose rates ζ are inputs):

- (2,1): one steered wheel, no fixed wheel (casters carry the rest): η = (wheel speed, φ');
- (1,1): a fixed axle and steered wheels (car-like, tricycle; :class:`CarLike`);
- (1,2): two or more steered wheels and no fixed wheel (swerve drives, :class:`Swerve`;
  PR2-type two-wheel modules).

With steering angles β the constraint A(q) depends on φ and β. Where there are
more steered axle lines than 2 - (fixed axle lines), the extra steering angles
are coordinated: each is tied by the holonomic concurrency of its axle line with
two defining lines (:mod:`mm_dyn.steering`), which keeps one instantaneous centre
of rotation (ICR) for every wheel (the Ackermann geometry of a car's front pair,
exactly). The reduced velocity v holds η (named wheel speeds, or φ'), the
independent steering angles' rates ζ and the arm joint speeds.
"""

from __future__ import annotations

from collections.abc import Sequence

from .exceptions import InvalidArgumentError
from .platforms import Caster, Platform, SteeredWheel, Wheel


def _names(name: str, value, allow_none: bool = True) -> tuple[str, ...] | None:
    if value is None and allow_none:
        return None
    if isinstance(value, str):
        value = (value,)
    if not isinstance(value, Sequence) or not all(isinstance(v, str) and v for v in value):
        raise InvalidArgumentError(name, value, "a list of joint names")
    return tuple(value)


class SteeredPlatform(Platform):
    """A base with steered wheels (and optionally fixed conventional wheels and casters).

    Args:
        steered: The steered wheels and steering modules (:class:`~mm_dyn.platforms.SteeredWheel`).
        wheels: Fixed conventional wheels bolted to the body (joint names or
            :class:`~mm_dyn.platforms.Wheel` objects of kind ``"conventional"``), all on one axle.
        casters: Castor wheels (:class:`~mm_dyn.platforms.Caster`).
        independent_steering: Steering joints whose angles are free coordinates (their rates
            inputs); ``None`` takes the first 2 - (number of fixed axle lines) steered wheels in
            the order given. The others follow the instantaneous centre of rotation.
        drive: Joints whose speeds form the mobility inputs η (wheel joints, or
            ``"platform_yaw"`` for φ'); ``None`` picks, in the order fixed wheels, steered wheels,
            then φ', the first ones that determine the base's motion.
        radius: Wheel radius [m] for the fixed wheels given by name; ``None`` reads it from the URDF.
    """

    kind = "steered"
    independent = "wheels"

    def __init__(
        self,
        steered: Sequence[SteeredWheel],
        wheels: Sequence[str | Wheel] = (),
        casters: Sequence[Caster] = (),
        independent_steering: Sequence[str] | None = None,
        drive: Sequence[str] | None = None,
        radius: float | None = None,
    ) -> None:
        if isinstance(wheels, str) or not isinstance(wheels, Sequence):
            raise InvalidArgumentError("wheels", wheels, "a list of fixed wheel joint names (or Wheel objects)")
        specs = [w if isinstance(w, Wheel) else Wheel(w, "conventional", radius) for w in wheels]
        for w in specs:
            if w.kind != "conventional":
                raise InvalidArgumentError(
                    "wheels", w, "conventional (fixed) wheels on a steered base; Swedish wheels: Omnidirectional"
                )
        super().__init__(specs, casters, steered=steered)
        if not self.steered:
            raise InvalidArgumentError(
                "steered",
                steered,
                "at least one SteeredWheel(steer=..., wheel=...); a base without steered wheels is a "
                "DifferentialDrive, Omnidirectional or Mecanum platform",
            )
        self.independent_steering = _names("independent_steering", independent_steering)
        steer_names = [s.steer for s in self.steered]
        for name in self.independent_steering or ():
            if name not in steer_names:
                raise InvalidArgumentError("independent_steering", name, f"steering joints among {steer_names}")
        self.drive = _names("drive", drive)

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(steered={[s.steer for s in self.steered]!r}, "
            f"wheels={list(self.wheel_names)!r}" + (f", casters={len(self.casters)}" if self.casters else "") + ")"
        )


def _steered_spec(name: str, value, radius) -> SteeredWheel:
    if isinstance(value, SteeredWheel):
        return value
    if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2:
        return SteeredWheel(steer=value[0], wheel=value[1], radius=radius)
    raise InvalidArgumentError(
        name, value, "SteeredWheel(steer=..., wheel=...) or a pair (steering joint, wheel joint)"
    )


class CarLike(SteeredPlatform):
    """A car-like (Ackermann) base, class (1,1): a fixed rear axle and two steered front wheels.

    The front-left steering angle is the coordinate; the front-right one follows it by
    the Ackermann condition (both front axle lines meet the rear axle line in one point,
    the instantaneous centre of rotation), exactly and at every angle, as a holonomic
    constraint of the model (:mod:`mm_dyn.steering`). URDF ``<mimic>`` joints would tie
    the two angles linearly, which is not the Ackermann geometry. The mobility input η
    is the rear-left wheel speed.

    Args:
        rear_left, rear_right: The rear (fixed) wheel joints.
        front_left, front_right: The front steered wheels: :class:`~mm_dyn.platforms.SteeredWheel`
            or (steering joint, wheel joint) pairs.
        radius: Wheel radius [m] of every wheel; ``None`` reads it from the URDF.
        casters: Castor wheels, if any.
    """

    kind = "car_like"

    def __init__(
        self,
        rear_left: str,
        rear_right: str,
        front_left: SteeredWheel | tuple[str, str],
        front_right: SteeredWheel | tuple[str, str],
        radius: float | None = None,
        casters: Sequence[Caster] = (),
    ) -> None:
        fl = _steered_spec("front_left", front_left, radius)
        fr = _steered_spec("front_right", front_right, radius)
        super().__init__(
            [fl, fr],
            [rear_left, rear_right],
            casters,
            independent_steering=[fl.steer],
            drive=[rear_left],
            radius=radius,
        )


class Swerve(SteeredPlatform):
    """A swerve drive, class (1,2): steered driven wheels (usually four) and no fixed wheel.

    Two steering angles are coordinates (default: the first and the last module, a
    diagonal pair for the order front-left, front-right, rear-left, rear-right); the
    others follow the instantaneous centre of rotation of the first two
    (:mod:`mm_dyn.steering`). Every steering and wheel joint is an input, so the base is
    over-actuated and τ is the least-norm solution. The parametrisation is singular where
    the two defining axle lines coincide (the ICR on the line through the two defining
    wheels' contacts) or the ICR lies on the drive wheel's contact: there a
    :class:`~mm_dyn.exceptions.SingularConfigurationError` names the wheels; choose other
    ``independent_steering`` or ``drive`` wheels for such manoeuvres.

    Args:
        modules: The steered wheels (:class:`~mm_dyn.platforms.SteeredWheel`, one or two wheels each).
        independent_steering: The two steering joints that are coordinates.
        drive: The wheel joint whose speed is η (default: the first module's wheel).
        casters: Castor wheels, if any.
    """

    kind = "swerve"

    def __init__(
        self,
        modules: Sequence[SteeredWheel],
        independent_steering: Sequence[str] | None = None,
        drive: Sequence[str] | None = None,
        casters: Sequence[Caster] = (),
    ) -> None:
        if isinstance(modules, SteeredWheel) or not isinstance(modules, Sequence) or len(modules) < 2:
            raise InvalidArgumentError("modules", modules, "two or more SteeredWheel(steer=..., wheel=...)")
        mods = list(modules)
        for m in mods:
            if not isinstance(m, SteeredWheel):
                raise InvalidArgumentError("modules", m, "SteeredWheel(steer=..., wheel=...) objects")
        if independent_steering is None:
            independent_steering = [mods[0].steer, mods[-1].steer]
        if drive is None:
            drive = [mods[0].wheels[0]]
        super().__init__(mods, (), casters, independent_steering=independent_steering, drive=drive)
