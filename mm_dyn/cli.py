"""The ``mm-dyn`` command line: ``info``, ``check``, ``view``, ``reproduce`` and ``study`` (``mm-dyn --help``)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .exceptions import MmDynError


def _count(minimum: int):
    """An argparse type: an integer >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid integer {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is below {minimum}: give an integer >= {minimum}")
        return value

    return parse


def _seconds(text: str) -> float:
    """An argparse type: a finite number of seconds >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid number {text!r}") from None
    if not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"{value} is not a finite number of seconds >= 0")
    return value


def _writable_directory(path: str | Path, option: str) -> Path:
    """Create ``path`` and write a probe file in it, before any long computation; return it.

    Raises:
        InvalidArgumentError: naming the option, when it cannot be created or written.
    """
    from .exceptions import InvalidArgumentError  # noqa: PLC0415

    out = Path(path)
    probe = out / ".mm_dyn_write_test"
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise InvalidArgumentError(
            option, str(path), f"a directory mm-dyn can create and write ({exc.strerror})"
        ) from exc
    return out


def _xacro_args(items: list[str] | None) -> dict[str, str] | None:
    """``--xacro-arg name:=value`` options as {name: value}."""
    if not items:
        return None
    from .exceptions import InvalidArgumentError  # noqa: PLC0415

    out = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not name.strip():
            raise InvalidArgumentError("--xacro-arg", item, "name:=value, e.g. --xacro-arg prefix:=left_")
        out[name.strip()] = value
    return out


def _robot_and_description(args):
    """The robot of the command line and the one reading of its description."""
    from .loading import _read, _source, load  # noqa: PLC0415
    from .platforms import DifferentialDrive, Mecanum, Omnidirectional  # noqa: PLC0415

    extra = {"locked_joints": args.locked_joint, "passive_joints": args.passive_joint}
    src, bundled = _source(args.robot)
    desc = _read(src, args.package_dir, _xacro_args(args.xacro_arg))
    if bundled is not None and not (args.left_wheel or args.omni_wheels or args.mecanum_wheels):
        return load(desc, end_effector=args.end_effector, **extra), desc
    if args.left_wheel or args.right_wheel:
        platform = DifferentialDrive(args.left_wheel, args.right_wheel, radius=args.wheel_radius)
    elif args.omni_wheels:
        platform = Omnidirectional(args.omni_wheels.split(","), radius=args.wheel_radius)
    elif args.mecanum_wheels:
        names = args.mecanum_wheels.split(",")
        if len(names) != 4:
            from .exceptions import InvalidArgumentError  # noqa: PLC0415

            raise InvalidArgumentError(
                "--mecanum-wheels", args.mecanum_wheels, "four joints: front_left,front_right,rear_left,rear_right"
            )
        platform = Mecanum(*names, radius=args.wheel_radius)
    else:
        platform = None
    return load(desc, platform=platform, end_effector=args.end_effector, **extra), desc


def _robot_from_args(args):
    return _robot_and_description(args)[0]


def _add_robot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("robot", help="bundled robot name (planar_2dof, omni_3dof, ...), URDF or .urdf.xacro path")
    p.add_argument("--left-wheel", help="left wheel joint (differential drive)")
    p.add_argument("--right-wheel", help="right wheel joint (differential drive)")
    p.add_argument("--omni-wheels", help="comma-separated omni wheel joints (omnidirectional platform)")
    p.add_argument(
        "--mecanum-wheels", help="comma-separated mecanum wheel joints: front_left,front_right,rear_left,rear_right"
    )
    p.add_argument(
        "--locked-joint", action="append", default=None, help="joint name or glob pattern to lock (repeatable)"
    )
    p.add_argument(
        "--passive-joint", action="append", default=None, help="unactuated joint name or pattern (repeatable)"
    )
    p.add_argument(
        "--wheel-radius", type=float, default=None, help="wheel radius [m] (default: the URDF's cylinder or mesh)"
    )
    p.add_argument("--end-effector", help="end-effector frame")
    p.add_argument(
        "--package-dir",
        action="append",
        default=None,
        help="directory holding ROS packages, for $(find pkg) and package:// (repeatable; then ROS_PACKAGE_PATH, "
        "AMENT_PREFIX_PATH)",
    )
    p.add_argument(
        "--xacro-arg", action="append", default=None, metavar="NAME:=VALUE", help="xacro argument (repeatable)"
    )


def cmd_info(args) -> int:
    robot, desc = _robot_and_description(args)
    print(robot.summary())
    radii = desc.wheel_radii(robot.platform)
    if radii:
        print("  wheel radii (primitive: the URDF's cylinder or sphere; mesh: the mesh file's vertices; given):")
        for r in radii:
            print("    " + r.describe())
    return 0


def cmd_check(args) -> int:
    from .checks import format_checks, model_checks  # noqa: PLC0415
    from .robot import bundled_robots, load  # noqa: PLC0415

    names = args.robots or [n for n in bundled_robots() if n != "omni_platform"]
    out = _writable_directory(args.out, "--out") if args.out else None  # before the checks, not after
    rows = []
    for name in names:
        robot = load(name)
        print(robot.summary())
        print()
        rows.append(model_checks(robot, samples=args.samples))
    print("Model checks (worst over random states; energy: 2 s unforced, frictionless, RK4 at 1 ms):")
    print(format_checks(rows))
    if out is not None:
        (out / "model_checks.json").write_text(json.dumps([r.as_dict() for r in rows], indent=2))
    return 0


def cmd_reproduce(args) -> int:
    from . import experiments  # noqa: PLC0415
    from .progress import step  # noqa: PLC0415

    out = _writable_directory(args.out, "--out")
    if args.experiment != "all":
        kwargs = {}
        if args.experiment == "robustness":
            kwargs = {"draws": args.draws, "outside_draws": args.outside_draws}
            kwargs.update(scheduler=args.scheduler, workers=args.workers)
        if args.experiment == "planning":
            from .experiments.planning import YIELD_NICENESS  # noqa: PLC0415

            kwargs = {"yield_niceness": YIELD_NICENESS}  # this process ends with the experiment
        with step(f"mm-dyn reproduce {args.experiment}"):
            experiments.get(args.experiment).run(out, html=args.html, quick=args.quick, **kwargs)
        return 0
    from .experiments.runner import run_all  # noqa: PLC0415

    names = [n for n in experiments.available() if n not in experiments.NOT_IN_ALL]
    run_all([*names, "check"], out, html=args.html, quick=args.quick, jobs=args.jobs)
    return 0


def cmd_study(args) -> int:
    from .studies import StudySpec, run_study, worst_cases, write_report  # noqa: PLC0415

    spec = StudySpec.from_toml(args.file)
    if args.samples is not None:
        spec = spec.with_samples(args.samples)
    out = Path(args.out) if args.out else Path("results") / Path(args.file).stem  # run_study checks it is writable
    scheduler = args.scheduler or ("serial" if args.workers == 0 else None)
    try:
        res = run_study(
            spec,
            out,
            scheduler=scheduler,
            workers=args.workers or None,
            progress=not args.no_progress,
            checkpoint_s=args.checkpoint,
        )
    except KeyboardInterrupt:
        print(
            f"mm-dyn study: interrupted; the runs computed so far are in {out} (study.json: complete = false, "
            "no report written); the same command computes the rest",
            file=sys.stderr,
        )
        raise
    files = write_report(res.records, out, title=spec.name)
    df = res.records
    print(
        f"{spec.name}: {len(df)} runs ({res.computed} computed now, {res.reused} stored; {res.mode}, "
        f"{res.wall_time_s:.1f} s), {int((df.status != 'ok').sum())} diverged or failed"
    )
    ok = df[df.status == "ok"]
    if len(ok):
        print(ok.groupby(["reference", "controller"])[["ee_rms_m", "ee_max_m", "tau_peak_Nm"]].describe().T.to_string())
    print("\nworst cases (largest RMS end-effector error):")
    print(worst_cases(df, n=3).to_string(max_colwidth=60))
    print(f"\nwrote {out / 'records.parquet'}, records.csv, study.json, " + ", ".join(files))
    return 0


def cmd_view(args) -> int:
    from . import viz  # noqa: PLC0415

    if args.html is not None:
        if Path(args.html).is_dir():
            from .exceptions import InvalidArgumentError  # noqa: PLC0415

            raise InvalidArgumentError("--html", args.html, "a file name for the HTML page, not a directory")
        _writable_directory(Path(args.html).parent, "--html")
    robot = _robot_from_args(args)
    return viz.cli_view(robot, html=args.html)


def main(argv: list[str] | None = None) -> int:
    from . import __version__, experiments  # noqa: PLC0415

    parser = argparse.ArgumentParser(
        prog="mm-dyn",
        description="Mobile-manipulator modelling, planning and control from URDF, on Pinocchio.",
        epilog="`mm-dyn COMMAND --help` gives each command's options.",
    )
    parser.add_argument("-V", "--version", action="version", version=f"mm-dyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", title="commands")
    p = sub.add_parser("info", help="coordinates, inputs, masses, wheel geometry of a robot")
    _add_robot_args(p)
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("check", help="model invariants of the bundled robots, as figures")
    p.add_argument("robots", nargs="*", help="bundled robot names (default: all)")
    p.add_argument("--samples", type=_count(1), default=10, help="random states per robot (default 10)")
    p.add_argument("--out", default=None, help="write model_checks.json here")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser(
        "reproduce",
        help="run an experiment (metrics.json, tables, figures), or all of them",
        description="'all' runs every experiment except robustness (a Monte-Carlo of thousands of closed-loop "
        "runs, minutes to hours: run it by name, with --draws to size it)",
    )
    p.add_argument(
        "experiment",
        choices=["all", *experiments.EXPERIMENTS],
        help="an experiment, or `all`: every experiment "
        + (f"but {', '.join(experiments.NOT_IN_ALL)} " if experiments.NOT_IN_ALL else "")
        + "as parallel processes, with `mm-dyn check`",
    )
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument("--html", action="store_true", help="also write a meshcat animation (HTML)")
    p.add_argument("--quick", action="store_true", help="shortened runs (for tests)")
    p.add_argument("--jobs", type=_count(1), default=None, help="with `all`: processes at once (default: the cores)")
    p.add_argument("--draws", type=_count(1), default=None, help="robustness: draws inside the ±30%% box (default 500)")
    p.add_argument(
        "--outside-draws", type=_count(1), default=None, help="robustness: draws in the ±45%% box (default 200)"
    )
    p.add_argument("--scheduler", default=None, help="robustness: Dask scheduler address (default: a local cluster)")
    p.add_argument(
        "--workers", type=_count(1), default=None, help="robustness: local Dask workers (default: the cores)"
    )
    p.set_defaults(func=cmd_reproduce)
    p = sub.add_parser("study", help="run a robustness study described in a TOML file; write records and figures")
    p.add_argument("file", help="study description (TOML)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address tcp://host:port (default: local cluster)")
    p.add_argument(
        "--workers", type=_count(0), default=None, help="local Dask workers (default: the cores; 0: in-process)"
    )
    p.add_argument("--out", default=None, help="output directory (default: results/<file stem>); re-runs extend it")
    p.add_argument("--samples", type=_count(1), default=None, help="override the file's number of draws")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--checkpoint", type=_seconds, default=5.0, help="save the records at least every SECONDS (5)")
    p.set_defaults(func=cmd_study)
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
    except OSError as exc:  # a file that cannot be read or written: its name and the reason, no traceback
        print(f"mm-dyn: error: {exc.strerror or exc}: {exc.filename!r}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mm-dyn: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
