"""Null-space multi-task motion planning (Section 3, with the equations of ERRATA).

A plan is a sequence of end-effector :class:`Task` s. The :class:`Planner`
integrates the self-motion equations (23) and (27) on the kinematic coordinates
(platform pose and arm joints) under the platform's no-slip constraint, task after
task, for given initial values [c; λ_g] of each task (or shooting segment), and
:meth:`Planner.optimize` searches those values with Powell's method (the paper's)
or with L-BFGS (:mod:`mm_dyn.planning.lbfgs`, from the gradient of V_o that each
linearisation gives), in the well-conditioned node coordinates of
:mod:`mm_dyn.planning.node_coordinates` (linearised on ensembles of segment runs,
:mod:`mm_dyn.planning.ensemble`) and from a starting motion of your choice
(:mod:`mm_dyn.planning.shooting`). :func:`transcribe` solves the same problem by
direct transcription, as an independent reference (and, coarse, as a start)::

    import mm_dyn
    from mm_dyn.planning import Planner, Task, TorqueNorm

    robot = mm_dyn.load("planar_2dof")
    t1 = Task.line(0.0, 3.0, [0.889, 0.389], [0.707, 0.707])
    t2 = Task.line(3.0, 6.0, [3.01, 2.51], [1.0, 0.0], beta=TorqueNorm(robot), force=[0, 10, 0])
    planner = Planner(robot, [t1, t2], q0)          # q0 with f(q0) = (0.889, 0.389)
    result = planner.optimize()                     # the paper's: zero initial values
    coarse = transcribe(planner, intervals=8)       # a stiff β: start from a coarse direct solution
    result = planner.optimize(start=coarse, coordinates="nodes")
    result = planner.optimize(start="gradient-projection", method="l-bfgs")  # no transcription, gradients
    result.plan.to_trajectory()                     # full q(t), wheels reconstructed
"""

from .costs import CallableCost, Cost, JointLimitDistance, Manipulability, ObstacleDistance, SumCost, TorqueNorm
from .ensemble import EnsembleRun, integrate_ensemble
from .esmv import PlanningModel, TaskSystem
from .integration import TaskRun, integrate_task, integrate_task_adaptive
from .lbfgs import LBFGSOutcome, lbfgs
from .node_coordinates import NodeCoordinates
from .planner import Plan, Planner, PlanningResult
from .shooting import FitResult, LocalPlan, best_gradient_projection, fit_initial_values, gradient_projection
from .task import Task
from .transcription import TranscriptionResult, transcribe

__all__ = [
    "CallableCost",
    "Cost",
    "EnsembleRun",
    "FitResult",
    "JointLimitDistance",
    "LBFGSOutcome",
    "LocalPlan",
    "Manipulability",
    "NodeCoordinates",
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
    "best_gradient_projection",
    "fit_initial_values",
    "gradient_projection",
    "integrate_ensemble",
    "integrate_task",
    "integrate_task_adaptive",
    "lbfgs",
    "transcribe",
]
