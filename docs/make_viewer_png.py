"""Render docs/viewer.png: TIAGo in mm-dyn's meshcat viewer after a short controlled motion.

``python docs/make_viewer_png.py`` simulates TIAGo (example-robot-data) for 3 s
under linearizing-decoupling control (a set point 0.3 m ahead of the wheel axis
on a circle of 1 m radius, two arm joints ramping), exports the animation with
:func:`mm_dyn.viz.export_html` and lets headless Chromium play it to the end
(:func:`mm_dyn.viz.screenshot`). The page is kept beside the picture as
``docs/viewer.html`` only with ``--keep-html``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

import mm_dyn
from mm_dyn import viz

HERE = Path(__file__).resolve().parent


def tiago_motion(t_final: float = 3.0):
    """TIAGo, its trajectory and the set point's reference path (M, 2) [m]."""
    from mm_dyn.controllers import Circle, JointPosition, LinearizingDecouplingController, PlatformPoint, Ramp, Stack

    path, dirs = mm_dyn.example_robot_data_urdf("tiago")
    tiago = mm_dyn.load(
        path,
        platform=mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint"),
        end_effector="arm_tool_link",
        package_dirs=dirs,
    )
    joints = [n for n in tiago.reduced_velocity_names if n not in tiago.wheel_names]
    q0 = tiago.neutral()
    start = q0[[tiago.index(j) for j in joints]]
    moving = {"arm_1_joint": 0.4, "arm_4_joint": 0.5}
    circle = Circle.through([0.3, 0.0], [0.3, 1.0], angular_speed=0.3)
    ramps = [Ramp(s, moving.get(j, 0.0), 0.0, 2.0, name=j) for s, j in zip(start, joints, strict=True)]
    reference = Stack([circle, *ramps])
    outputs = [PlatformPoint((0.3, 0.0))] + [JointPosition(j) for j in joints]
    controller = LinearizingDecouplingController(tiago, outputs, reference=reference, alpha=(16.0, 8.0))
    traj = mm_dyn.simulate(tiago, controller, q0, np.zeros(tiago.nv), t_final=t_final, dt=5e-3)
    ref = np.array([reference.evaluate(t).position[:2] for t in traj.t])
    return tiago, traj, ref


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(HERE / "viewer.png"))
    parser.add_argument("--width", type=int, default=960)
    parser.add_argument("--height", type=int, default=540)
    parser.add_argument("--keep-html", action="store_true")
    args = parser.parse_args(argv)
    robot, traj, ref = tiago_motion()
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(args.out).with_suffix(".html") if args.keep_html else Path(tmp) / "viewer.html"
        viewer = viz.Viewer(robot)
        viewer.animate(traj, reference=ref)
        viewer.save_html(page)
        png = viz.screenshot(page, args.out, width=args.width, height=args.height, wait_ms=6000)
    print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
