"""The ``mm-dyn`` command line: ``info``, ``check``, ``view`` and ``reproduce``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .exceptions import MmDynError


def _robot_from_args(args):
    from .platforms import DifferentialDrive, Omnidirectional  # noqa: PLC0415
    from .robot import BUNDLED, load  # noqa: PLC0415

    if args.robot in BUNDLED and not (args.left_wheel or args.omni_wheels):
        return load(args.robot, end_effector=args.end_effector)
    if args.left_wheel or args.right_wheel:
        platform = DifferentialDrive(args.left_wheel, args.right_wheel, radius=args.wheel_radius)
    elif args.omni_wheels:
        platform = Omnidirectional(args.omni_wheels.split(","), radius=args.wheel_radius)
    else:
        platform = None
    return load(args.robot, platform=platform, end_effector=args.end_effector, package_dirs=args.package_dir)


def _add_robot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("robot", help="bundled robot name (planar_2dof, omni_3dof, ...) or URDF path")
    p.add_argument("--left-wheel", help="left wheel joint (differential drive)")
    p.add_argument("--right-wheel", help="right wheel joint (differential drive)")
    p.add_argument("--omni-wheels", help="comma-separated omni wheel joints (omnidirectional platform)")
    p.add_argument("--wheel-radius", type=float, default=None, help="wheel radius [m] if the URDF has no cylinder")
    p.add_argument("--end-effector", help="end-effector frame")
    p.add_argument("--package-dir", action="append", default=None, help="mesh search directory (repeatable)")


def cmd_info(args) -> int:
    robot = _robot_from_args(args)
    print(robot.summary())
    return 0


def cmd_check(args) -> int:
    from .checks import format_checks, model_checks  # noqa: PLC0415
    from .robot import bundled_robots, load  # noqa: PLC0415

    names = args.robots or [n for n in bundled_robots() if n != "omni_platform"]
    rows = []
    for name in names:
        robot = load(name)
        print(robot.summary())
        print()
        rows.append(model_checks(robot, samples=args.samples))
    print("Model checks (worst over random states; energy: 2 s unforced, frictionless, RK4 at 1 ms):")
    print(format_checks(rows))
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "model_checks.json").write_text(json.dumps([r.as_dict() for r in rows], indent=2))
    return 0


def cmd_reproduce(args) -> int:
    from . import experiments  # noqa: PLC0415

    names = experiments.available() if args.experiment == "all" else [args.experiment]
    out = Path(args.out)
    results = {}
    for name in names:
        mod = experiments.get(name)
        print(f"== {name} ==")
        results[name] = mod.run(out / name if args.experiment == "all" else out, html=args.html, quick=args.quick)
    if args.experiment == "all":
        args.robots, args.samples = None, 10
        cmd_check(args)
    return 0


def cmd_view(args) -> int:
    from . import viz  # noqa: PLC0415

    robot = _robot_from_args(args)
    return viz.cli_view(robot, html=args.html)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="mm-dyn", description="Mobile-manipulator modelling, planning and control")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("info", help="coordinates, inputs, masses, wheel geometry of a robot")
    _add_robot_args(p)
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("check", help="model invariants of the bundled robots, as figures")
    p.add_argument("robots", nargs="*", help="bundled robot names (default: all)")
    p.add_argument("--samples", type=int, default=10)
    p.add_argument("--out", default=None, help="write model_checks.json here")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("reproduce", help="run one of the paper's experiments (or all)")
    p.add_argument("experiment", choices=["all", "mpc", "planning", "sliding-mode", "two-step"])
    p.add_argument("--out", default="results", help="output directory")
    p.add_argument("--html", action="store_true", help="also write a meshcat animation (HTML)")
    p.add_argument("--quick", action="store_true", help="shortened runs (for tests)")
    p.set_defaults(func=cmd_reproduce)
    p = sub.add_parser("view", help="show a robot in meshcat, or write a static HTML page")
    _add_robot_args(p)
    p.add_argument("--html", default=None, help="write a self-contained HTML file instead of serving")
    p.set_defaults(func=cmd_view)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except MmDynError as exc:
        print(f"mm-dyn: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
