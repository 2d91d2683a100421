"""mm-dyn: full-state modelling, motion planning and control of mobile manipulators.

Load a robot from its URDF, get its full-state dynamics with the platform-arm
interaction and the wheels' nonholonomic constraints, simulate it under a
controller::

    import mm_dyn
    robot = mm_dyn.load("planar_2dof")
    q, v = robot.neutral(), [0.0, 0.0, 1.0, 2.0]   # v = (joint1', joint2', left', right') [rad/s]
    vdot = robot.forward_dynamics(q, v, tau=[0.0, 0.0, 0.0, 0.0])
"""

from pathlib import Path as _Path

from . import _source_tree
from .bundled import bundled_robots, example_robot_data_urdf, urdf_directory
from .constraints import MimicJoint, PlatformConstraint, ResolvedCaster, ResolvedWheel
from .contact import Contact, GroundForces
from .derivatives import (
    DerivativesNotAvailableError,
    ForwardDynamicsDerivatives,
    InverseDynamicsDerivatives,
    Linearization,
)
from .description import Description, read_description
from .dynamics import MODEL_VARIANTS, PartitionedDynamics, ReducedDynamics
from .exceptions import (
    CostLimitError,
    ExperimentError,
    FrameNotFoundError,
    InconsistentSteeringError,
    InvalidArgumentError,
    JointNotFoundError,
    MmDynError,
    ModelVariantError,
    NonFiniteError,
    PackageNotFoundError,
    PlatformError,
    ShapeError,
    SimulationError,
    SingularConfigurationError,
    UnknownRobotError,
    URDFError,
    WheelError,
    XacroError,
)
from .loading import compose, load
from .platforms import Caster, DifferentialDrive, Mecanum, Omnidirectional, Platform, SteeredWheel, Wheel
from .robot import MobileManipulator
from .simulation import Trajectory, simulate
from .skid_steer import SkidSteer
from .steered_platforms import CarLike, SteeredPlatform, Swerve
from .undeclared_wheels import UndeclaredWheelWarning

__version__ = "0.1.0"

_source_tree.install(_Path(__file__).resolve().parent)  # mm_dyn.controllers from a source checkout too

__all__ = [
    "MODEL_VARIANTS",
    "CarLike",
    "Caster",
    "Contact",
    "CostLimitError",
    "DerivativesNotAvailableError",
    "Description",
    "DifferentialDrive",
    "ExperimentError",
    "ForwardDynamicsDerivatives",
    "FrameNotFoundError",
    "GroundForces",
    "InconsistentSteeringError",
    "InvalidArgumentError",
    "InverseDynamicsDerivatives",
    "JointNotFoundError",
    "Linearization",
    "Mecanum",
    "MimicJoint",
    "MmDynError",
    "MobileManipulator",
    "ModelVariantError",
    "NonFiniteError",
    "Omnidirectional",
    "PackageNotFoundError",
    "PartitionedDynamics",
    "Platform",
    "PlatformConstraint",
    "PlatformError",
    "ReducedDynamics",
    "ResolvedCaster",
    "ResolvedWheel",
    "ShapeError",
    "SimulationError",
    "SingularConfigurationError",
    "SkidSteer",
    "SteeredPlatform",
    "SteeredWheel",
    "Swerve",
    "Trajectory",
    "URDFError",
    "UndeclaredWheelWarning",
    "UnknownRobotError",
    "Wheel",
    "WheelError",
    "XacroError",
    "__version__",
    "bundled_robots",
    "compose",
    "example_robot_data_urdf",
    "load",
    "read_description",
    "simulate",
    "urdf_directory",
]
