"""mm-dyn: full-state modelling, motion planning and control of mobile manipulators.

Load a robot from its URDF, get its full-state dynamics with the platform-arm
interaction and the wheels' nonholonomic constraints, simulate it under a
controller::

    import mm_dyn
    robot = mm_dyn.load("planar_2dof")
    q, v = robot.neutral(), [0.0, 0.0, 1.0, 2.0]   # v = (joint1', joint2', left', right') [rad/s]
    vdot = robot.forward_dynamics(q, v, tau=[0.0, 0.0, 0.0, 0.0])
"""

from .bundled import bundled_robots, example_robot_data_urdf, urdf_directory
from .constraints import MimicJoint, PlatformConstraint, ResolvedCaster, ResolvedWheel
from .derivatives import (
    DerivativesNotAvailableError,
    ForwardDynamicsDerivatives,
    InverseDynamicsDerivatives,
    Linearization,
)
from .dynamics import MODEL_VARIANTS, PartitionedDynamics, ReducedDynamics
from .exceptions import (
    CostLimitError,
    ExperimentError,
    FrameNotFoundError,
    InvalidArgumentError,
    JointNotFoundError,
    MmDynError,
    ModelVariantError,
    NonFiniteError,
    PlatformError,
    ShapeError,
    SimulationError,
    SingularConfigurationError,
    UnknownRobotError,
    URDFError,
    WheelError,
)
from .loading import compose, load
from .platforms import Caster, DifferentialDrive, Mecanum, Omnidirectional, Platform, Wheel
from .robot import MobileManipulator
from .simulation import Trajectory, simulate

__version__ = "0.1.0"

__all__ = [
    "MODEL_VARIANTS",
    "Caster",
    "CostLimitError",
    "DerivativesNotAvailableError",
    "DifferentialDrive",
    "ExperimentError",
    "ForwardDynamicsDerivatives",
    "FrameNotFoundError",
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
    "Trajectory",
    "URDFError",
    "UnknownRobotError",
    "Wheel",
    "WheelError",
    "__version__",
    "bundled_robots",
    "compose",
    "example_robot_data_urdf",
    "load",
    "simulate",
    "urdf_directory",
]
