"""Closed-loop cost of the controllers: control steps per second beside the plant's forward dynamics.

Run ``python benchmarks/bench_control.py``. For each robot it prints the plant's own
forward-dynamics cost (µs per call), each controller's cost per evaluation (µs, best of
several repeats at one state, a new time per call), and the closed-loop rate of an RK4 simulation (controller
and plant evaluated at each of the 4 stages), measured on a 1 s run at dt = 1 ms.

``PYTHONPATH=OTHER_TREE python benchmarks/bench_control.py`` times another checkout of
mm-dyn (its ``mm_dyn`` and ``controllers`` come first on the path).
"""

from __future__ import annotations

import itertools
import time
import timeit

import numpy as np

import mm_dyn
from mm_dyn.controllers import (
    Circle,
    ComputedTorqueController,
    FrameInPlatform,
    FramePosition,
    JointPosition,
    LinearizingDecouplingController,
    PlatformPoint,
    Ramp,
    SlidingModeController,
    Stack,
    StraightLine,
    TwoStepController,
)


def best_us(f, number: int = 500, repeat: int = 5) -> float:
    """Best time per call [µs] of ``f`` over ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number * 1e6


def planar_cases():
    robot = mm_dyn.load("planar_2dof")
    sp = np.array([0.25 + np.hypot(0.5, 0.3), 0.0])
    q0 = robot.neutral()
    q0[3], q0[4] = -np.arctan2(0.3, 0.5), np.pi / 2
    ref = Circle.through(sp, sp + np.array([0.0, 0.8]), 0.25)
    outs = [PlatformPoint(sp), FrameInPlatform(axes="xy")]
    y0 = np.concatenate([sp, sp])
    cases = {
        f"two-step ({m})": TwoStepController(robot, sp, end_effector_reference=ref, alpha=(9.0, 6.0), model=m)
        for m in ("full", "no_coupling", "decoupled")
    }
    cases["linearizing-decoupling (full)"] = LinearizingDecouplingController(robot, outs, w=9.0 * y0, alpha=(9.0, 6.0))
    return robot, q0, np.array([0.0, 0.0, 1.0, 1.0]), cases


def omni_cases():
    plant = mm_dyn.load("omni_3dof_real")
    est = mm_dyn.load("omni_3dof")
    ref = Stack([StraightLine([0, 0], [0.1, 0.05]), Ramp(0, 0.0175), Ramp(0, 0.1), Ramp(0.4, 0.05), Ramp(-0.8, 0.08)])
    q0 = est.neutral()
    q0[est.independent_indices] = ref.position(0.0)
    outs = [FramePosition(axes="xyz"), PlatformPoint((0.2, 0.1)), JointPosition("platform_yaw")]
    y0 = LinearizingDecouplingController(est, outs, w=np.zeros(6)).outputs.value(q0)
    cases = {
        f"computed torque ({m})": ComputedTorqueController(est, ref, 3.0, model=m)
        for m in ("full", "no_coupling", "decoupled")
    }
    cases["sliding mode (bound 45)"] = SlidingModeController(
        est, ref, 3.0, uncertainty=0.3, eta=1.0, boundary_layer=[0.005, 0.005, 0.005, 0.005, 0.08, 0.35]
    )
    cases["sliding mode (decoupled, bound 45)"] = SlidingModeController(
        est, ref, 3.0, uncertainty=0.3, eta=1.0, boundary_layer=[0.005, 0.005, 0.005, 0.005, 0.08, 0.35],
        model="decoupled",
    )  # fmt: skip
    # the decoupling law holds the outputs open loop (w constant): closed on the estimated robot itself
    cases["linearizing-decoupling (full, plant = omni_3dof)"] = LinearizingDecouplingController(
        est, outs, w=4.0 * y0, alpha=(4.0, 4.0)
    )
    return plant, q0, np.zeros(6), cases


def main() -> None:
    for make in (planar_cases, omni_cases):
        plant, q0, v0, cases = make()
        tau0 = np.zeros(plant.nu)
        fd = best_us(lambda plant=plant, q0=q0, v0=v0, tau0=tau0: plant.forward_dynamics(q0, v0, tau0), 2000)
        null = mm_dyn.simulate(plant, None, q0, v0, 1.0, 1e-3)
        print(f"\n{plant.name}: plant forward dynamics {fd:.1f} µs/call; open-loop RK4 "
              f"{1000 / null.wall_time:,.0f} steps/s")  # fmt: skip
        print(f"  {'controller':50s} {'µs/call':>9s} {'calls/s':>10s} {'closed-loop RK4 steps/s':>24s} {'x plant':>8s}")
        for name, ctrl in cases.items():
            # a new time per call: a reference keeps its last sample, which one repeated time would reuse
            times = itertools.count(0.1, 1e-6)
            us = best_us(lambda ctrl=ctrl, q0=q0, v0=v0, times=times: ctrl(next(times), q0, v0))
            closed = ctrl.robot if "plant = " in name else plant
            start = time.perf_counter()
            mm_dyn.simulate(closed, ctrl, q0, v0, 1.0, 1e-3)
            wall = time.perf_counter() - start
            print(f"  {name:50s} {us:9.1f} {1e6 / us:10,.0f} {1000 / wall:24,.0f} {us / fd:8.1f}")


if __name__ == "__main__":
    main()
