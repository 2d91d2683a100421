"""The planner on the mecanum robot (its law applies: the base is holonomic)."""

from __future__ import annotations

import mm_dyn
from mm_dyn.planning import Planner, Task, TorqueNorm


def test_planner_runs_on_the_mecanum_robot():
    robot = mm_dyn.load("mecanum_5dof")
    q0 = robot.neutral()
    q0[robot.index("arm_joint2")] = 0.6
    q0[robot.index("arm_joint3")] = 0.8
    p0 = robot.end_effector_position(q0)
    task = Task.line(0.0, 1.0, p0, [0.4, 0.2, 0.05], beta=TorqueNorm(robot), force=[0, 0, -10])
    planner = Planner(robot, [task], q0, rtol=1e-7, atol=1e-7)
    assert planner.model.k == 0 and planner.systems[0].m == 3  # holonomic: no no-slip row on the pose
    result = planner.optimize(maxiter=1, progress=False)
    assert result.final_cost < result.initial_cost
    for plan in (result.initial_plan, result.plan):
        assert plan.max_path_error < 1e-6
        assert plan.max_no_slip_violation < 1e-8
