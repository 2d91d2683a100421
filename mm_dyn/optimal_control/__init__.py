"""Trajectory optimisation and model-predictive control through the reduced dynamics, on Crocoddyl.

Requires Crocoddyl (a dependency of mm-dyn; ``pip install crocoddyl``); importing this package without it
raises :class:`CrocoddylUnavailableError` with the install command. ::

    import numpy as np
    import mm_dyn
    from mm_dyn.optimal_control import (FramePositionCost, TorqueRegularization,
                                        TrajectoryOptimizer, VelocityRegularization)

    robot = mm_dyn.load("planar_2dof")
    q0, v0 = robot.neutral(), np.zeros(robot.nv)
    goal = robot.end_effector_position(q0) + [2.0, 0.0, 0.0]
    opt = TrajectoryOptimizer(robot, lambda: [TorqueRegularization(1e-2)],
                              lambda: [FramePositionCost(goal, 1e4), VelocityRegularization(1e2)],
                              horizon=3.0, nodes=30)
    result = opt.solve(q0, v0)          # result.trajectory is an mm_dyn.Trajectory
"""

from ._crocoddyl import CrocoddylUnavailableError, require_crocoddyl

require_crocoddyl()

from .action import (  # noqa: E402
    INTEGRATORS,
    IntegratedReducedModel,
    ReducedDynamicsModel,
    differential_action_model,
    integrated_action_model,
    reduced_state,
)
from .costs import (  # noqa: E402
    CostTerm,
    FramePlacementCost,
    FramePositionCost,
    JointPositionLimits,
    JointVelocityLimits,
    PlatformPoseCost,
    StateCost,
    TorqueRegularization,
    VelocityRegularization,
    effort_limits,
    velocity_limits,
)
from .mpc import MPCController  # noqa: E402
from .optimizer import OptimizationResult, TrajectoryOptimizer  # noqa: E402
from .replay import ReplayController  # noqa: E402
from .stability import FrictionCost, MinNormalForceCost, ZMPMarginCost  # noqa: E402

__all__ = [
    "INTEGRATORS",
    "CostTerm",
    "CrocoddylUnavailableError",
    "FramePlacementCost",
    "FramePositionCost",
    "FrictionCost",
    "IntegratedReducedModel",
    "JointPositionLimits",
    "JointVelocityLimits",
    "MPCController",
    "MinNormalForceCost",
    "OptimizationResult",
    "PlatformPoseCost",
    "ReducedDynamicsModel",
    "ReplayController",
    "StateCost",
    "TorqueRegularization",
    "TrajectoryOptimizer",
    "VelocityRegularization",
    "ZMPMarginCost",
    "differential_action_model",
    "effort_limits",
    "integrated_action_model",
    "reduced_state",
    "velocity_limits",
]
