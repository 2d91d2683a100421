"""Null-space multi-task motion planning (Section 3, with the equations of ERRATA).

A plan is a sequence of end-effector :class:`Task` s. The :class:`Planner`
integrates the self-motion equations (23) and (27) on the kinematic coordinates
(platform pose and arm joints) under the platform's no-slip constraint, task after
task, for given initial values [c; λ_g] of each task, and
:meth:`Planner.optimize` searches those values with Powell's method.
:func:`transcribe` solves the same problem by direct transcription, as an
independent reference::

    import mm_dyn
    from mm_dyn.planning import Planner, Task, TorqueNorm

    robot = mm_dyn.load("planar_2dof")
    t1 = Task.line(0.0, 3.0, [0.889, 0.389], [0.707, 0.707])
    t2 = Task.line(3.0, 6.0, [3.01, 2.51], [1.0, 0.0], beta=TorqueNorm(robot), force=[0, 10, 0])
    planner = Planner(robot, [t1, t2], q0)          # q0 with f(q0) = (0.889, 0.389)
    result = planner.optimize()
    result.plan.to_trajectory()                     # full q(t), wheels reconstructed
"""

from .costs import CallableCost, Cost, JointLimitDistance, Manipulability, ObstacleDistance, SumCost, TorqueNorm
from .esmv import PlanningModel, TaskRun, TaskSystem, integrate_task, integrate_task_adaptive
from .planner import Plan, Planner, PlanningResult
from .task import Task
from .transcription import TranscriptionResult, transcribe

__all__ = [
    "CallableCost",
    "Cost",
    "JointLimitDistance",
    "Manipulability",
    "ObstacleDistance",
    "Plan",
    "Planner",
    "PlanningModel",
    "PlanningResult",
    "SumCost",
    "Task",
    "TaskRun",
    "TaskSystem",
    "TorqueNorm",
    "TranscriptionResult",
    "integrate_task",
    "integrate_task_adaptive",
    "transcribe",
]
