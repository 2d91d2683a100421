"""The robots bundled with mm-dyn and the example-robot-data bridge.

:data:`BUNDLED` maps a name to its URDF file (in ``urdf/``, written by
``urdf/make_urdf.py``), its platform specification and its end effector;
:func:`example_robot_data_urdf` finds the URDF of a robot of
example-robot-data.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from .exceptions import UnknownRobotError, URDFError
from .platforms import Caster, DifferentialDrive, Mecanum, Omnidirectional, Platform, SteeredWheel
from .steered_platforms import CarLike, Swerve


@dataclass(frozen=True)
class _Bundled:
    file: str
    platform: Platform
    end_effector: str
    description: str
    passive_joints: tuple[str, ...] = field(default_factory=tuple)
    #: support points (platform-frame (x, y) [m] or frame names) that carry load but no traction
    support_points: tuple = field(default_factory=tuple)


BUNDLED: dict[str, _Bundled] = {
    "planar_2dof": _Bundled(
        "planar_2dof.urdf",
        DifferentialDrive("left_wheel_joint", "right_wheel_joint"),
        "tool",
        "differential-drive platform and planar 2-link arm (paper Fig. 2)",
        # two ball casters under the chassis' front and rear (its 0.6 m length), which a two-wheel
        # platform needs to stand: they carry load, no traction
        support_points=((0.25, 0.0), (-0.25, 0.0)),
    ),
    "omni_3dof": _Bundled(
        "omni_3dof.urdf",
        Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "tool",
        "omnidirectional platform, 3-DOF arm, Table 1 (estimated) parameters (paper Fig. 1b)",
    ),
    "omni_platform": _Bundled(
        "omni_platform.urdf",
        Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "arm_mount",
        "the omni_3dof platform alone, to mount an arm on with compose() (frame 'arm_mount')",
    ),
    "omni_3dof_real": _Bundled(
        "omni_3dof_real.urdf",
        Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
        "tool",
        "omnidirectional platform, 3-DOF arm, Table 2 (real) parameters",
    ),
    "mecanum_5dof": _Bundled(
        "mecanum_5dof.urdf",
        Mecanum(
            front_left="wheel_front_left_joint",
            front_right="wheel_front_right_joint",
            rear_left="wheel_rear_left_joint",
            rear_right="wheel_rear_right_joint",
        ),
        "tool",
        "youBot-like platform on four mecanum wheels (45 deg rollers, X arrangement) and a 5-DOF arm",
    ),
    "caster_2dof": _Bundled(
        "caster_2dof.urdf",
        DifferentialDrive(
            "left_wheel_joint",
            "right_wheel_joint",
            casters=[
                Caster(swivel="caster_front_swivel_joint", wheel="caster_front_wheel_joint"),
                Caster(swivel="caster_rear_swivel_joint", wheel="caster_rear_wheel_joint"),
            ],
        ),
        "tool",
        "the planar_2dof robot on two passive castor wheels (front and rear, trail 0.03 m)",
    ),
    "car_2dof": _Bundled(
        "car_2dof.urdf",
        CarLike(
            "rear_left_wheel_joint",
            "rear_right_wheel_joint",
            SteeredWheel(steer="front_left_steer_joint", wheel="front_left_wheel_joint"),
            SteeredWheel(steer="front_right_steer_joint", wheel="front_right_wheel_joint"),
        ),
        "tool",
        "car-like (Ackermann) base, class (1,1): fixed rear axle, two steered front wheels, planar 2-link arm",
    ),
    "swerve_2dof": _Bundled(
        "swerve_2dof.urdf",
        Swerve([SteeredWheel(steer=f"{m}_steer_joint", wheel=f"{m}_wheel_joint") for m in ("fl", "fr", "rl", "rr")]),
        "tool",
        "swerve-drive base, class (1,2): four steered driven wheels (over-actuated), planar 2-link arm",
    ),
    "pr2_base_2dof": _Bundled(
        "pr2_base_2dof.urdf",
        Swerve(
            [
                SteeredWheel(
                    steer=f"{m}_caster_rotation_joint", wheel=(f"{m}_caster_l_wheel_joint", f"{m}_caster_r_wheel_joint")
                )
                for m in ("fl", "fr", "bl", "br")
            ]
        ),
        "tool",
        "PR2-like base, class (1,2): four zero-trail steering modules of two driven wheels each, planar 2-link arm",
    ),
}


def urdf_directory() -> Path:
    """Directory holding the bundled URDF files."""
    here = Path(__file__).resolve().parent
    for cand in (here / "urdf", here.parent / "urdf"):
        if (cand / "planar_2dof.urdf").is_file():
            return cand
    raise URDFError("urdf/", "the bundled robot descriptions are missing from the installation")


def bundled_robots() -> tuple[str, ...]:
    """Names of the bundled robots, for :func:`load`."""
    return tuple(sorted(BUNDLED))


def example_robot_data_urdf(name: str) -> tuple[Path, list[str]]:
    """Path of an example-robot-data robot's URDF and the package directories of its meshes.

    Args:
        name: A robot name of example-robot-data, for example ``"tiago"``, ``"ur5"``,
            ``"panda"``.

    Returns:
        (urdf_path, package_dirs) for :func:`load` or :func:`compose`.
    """
    try:
        from example_robot_data import robots_loader
    except ImportError as exc:
        raise URDFError(name, "example-robot-data is not installed: pip install example-robot-data-loaders") from exc
    loaders = {k.lower(): v for k, v in robots_loader.ROBOTS.items()} if hasattr(robots_loader, "ROBOTS") else {}
    loader = loaders.get(name.lower())
    if loader is None:
        raise UnknownRobotError(name, sorted(loaders))
    sub = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    try:
        model_path = Path(robots_loader.getModelPath(sub))
    except OSError as exc:
        raise URDFError(name, f"example-robot-data has no file {sub!r}") from exc
    return model_path / sub, [str(model_path), str((model_path / "../..").resolve())]
