"""Section 5.3: two-step feedback-linearizing decoupling of the planar mobile manipulator (Fig. 2, Fig. 6).

Plant: ``planar_2dof`` with its full dynamics. Controller: :class:`mm_dyn.controllers.TwoStepController`
(Eq. 55-65) whose step 1 uses the ``"full"``, ``"no_coupling"`` or ``"decoupled"`` model.
Outputs: the set point p_s of the preferred configuration in the world (Eq. 56-57) and the
arm's end point in the platform frame (Eq. 55). Three tasks (the paper's list):

1. ``line``: the end effector on a straight line;
2. ``circle``: the end effector on a circle;
3. ``platform_line``: the platform (its set point) on a straight line along world y at
   constant speed while the arm's end point oscillates along the platform's x axis.

The paper gives no sizes, speeds, durations or gains; the choices are in :data:`SETTINGS`
and in ``metrics.json``. Every reference starts from rest (a C² smooth start), the robot
starts at rest on it in the preferred configuration, so all errors come from the model
that step 1 uses.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mm_dyn.controllers import Circle, Oscillation, SmoothStart, Stack, StraightLine, TwoStepController
from mm_dyn.controllers.two_step import arm_target

from ..progress import step
from ..robot import load
from ..simulation import simulate
from ._report import (
    GROUND_HEADER,
    claim,
    export_animation,
    format_table,
    ground_columns,
    print_claims,
    pyplot,
    rms,
    save_figure,
    tracking_metrics,
    vmax,
    write_metrics,
)

MODELS: tuple[str, ...] = ("full", "no_coupling", "decoupled")

#: Choices the paper leaves open (written to metrics.json as "settings").
SETTINGS: dict = {
    "robot": "planar_2dof",
    "t_final_s": 10.0,
    "t_final_quick_s": 3.0,
    "dt_s": 4e-3,
    "integrator": "rk4 (controller evaluated at every stage)",
    "lambda_1_per_s": 3.0,
    "alpha": "(lambda^2, 2 lambda) for every output: a double pole at -lambda",
    "Lambda": 1.0,
    "smooth_start_s": 2.0,
    "preferred_configuration": "theta2 = +90 deg, theta1 = -atan(l2/l1): end point at (x_b + sqrt(l1^2 + l2^2), y_b)",
    "line": {"direction_deg": 45.0, "speed_m_per_s": 0.2, "platform_heading0_deg": 0.0},
    "circle": {"radius_m": 0.8, "angular_speed_rad_per_s": 0.25, "platform_heading0_deg": 0.0},
    "platform_line": {
        "speed_m_per_s": 0.2,
        "platform_heading0_deg": 90.0,
        "arm_oscillation_amplitude_m": 0.1,
        "arm_oscillation_frequency_Hz": 0.25,
    },
}


@dataclass(frozen=True)
class Geometry:
    """The planar arm's geometry read from the model [m] and its preferred configuration [rad]."""

    base: np.ndarray
    l1: float
    l2: float
    theta1: float
    theta2: float

    @property
    def set_point(self) -> np.ndarray:
        """(l_x, l_y) of Eq. (56): the end point at the preferred configuration, platform frame [m]."""
        return np.array([self.base[0] + np.hypot(self.l1, self.l2), self.base[1]])


def geometry(robot) -> Geometry:
    """Arm base (x_b, y_b), link lengths l1, l2 and the preferred configuration of ``planar_2dof``."""
    q = robot.neutral()
    b = robot.frame_position_in_platform(q, "joint1")
    j2 = robot.frame_position_in_platform(q, "joint2")
    e = robot.frame_position_in_platform(q)
    l1 = float(np.linalg.norm((j2 - b)[:2]))
    l2 = float(np.linalg.norm((e - j2)[:2]))
    return Geometry(b[:2].copy(), l1, l2, -float(np.arctan2(l2, l1)), float(np.pi / 2))


@dataclass
class Task:
    """One task: its controller references, initial pose and desired end-effector path."""

    name: str
    description: str
    controller_kwargs: dict
    q0: np.ndarray
    desired_ee: object  # t (N,) -> (N, 2) [m]


def _rot(phi: float) -> np.ndarray:
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def _q0(robot, geo: Geometry, phi0: float, p_s0: np.ndarray) -> np.ndarray:
    q0 = robot.neutral()
    q0[2] = phi0
    q0[robot.index("joint1")] = geo.theta1
    q0[robot.index("joint2")] = geo.theta2
    q0[:2] = p_s0 - _rot(phi0) @ geo.set_point
    return q0


def make_tasks(robot, geo: Geometry) -> list[Task]:
    """The three tasks of Section 5.3 with the sizes of :data:`SETTINGS`."""
    ts = SETTINGS["smooth_start_s"]
    sp = geo.set_point
    tasks = []
    # 1. end effector on a straight line
    c = SETTINGS["line"]
    th = np.deg2rad(c["direction_deg"])
    p0 = sp.copy()
    line = SmoothStart(StraightLine(p0, c["speed_m_per_s"] * np.array([np.cos(th), np.sin(th)])), ts)
    tasks.append(
        Task(
            "line",
            f"end effector on a straight line at {c['direction_deg']:g} deg, {c['speed_m_per_s']:g} m/s",
            {"end_effector_reference": line},
            _q0(robot, geo, np.deg2rad(c["platform_heading0_deg"]), p0),
            line.position,
        )
    )
    # 2. end effector on a circle
    c = SETTINGS["circle"]
    circle = SmoothStart(Circle.through(p0, p0 + np.array([0.0, c["radius_m"]]), c["angular_speed_rad_per_s"]), ts)
    tasks.append(
        Task(
            "circle",
            f"end effector on a circle of radius {c['radius_m']:g} m at {c['angular_speed_rad_per_s']:g} rad/s",
            {"end_effector_reference": circle},
            _q0(robot, geo, np.deg2rad(c["platform_heading0_deg"]), p0),
            circle.position,
        )
    )
    # 3. platform along world y at constant speed, arm oscillating along the platform's x
    c = SETTINGS["platform_line"]
    phi0 = np.deg2rad(c["platform_heading0_deg"])
    ps0 = np.array([0.0, 0.0]) + _rot(phi0) @ sp
    ps_line = SmoothStart(StraightLine(ps0, [0.0, c["speed_m_per_s"]]), ts)
    osc = SmoothStart(Oscillation(sp, [c["arm_oscillation_amplitude_m"], 0.0], c["arm_oscillation_frequency_Hz"]), ts)
    R0 = _rot(phi0)

    def desired_ee(t, ps_line=ps_line, osc=osc, R0=R0, sp=sp):
        return ps_line.position(t) + (osc.position(t) - sp) @ R0.T

    tasks.append(
        Task(
            "platform_line",
            f"set point along world y at {c['speed_m_per_s']:g} m/s, arm end point oscillating along the "
            f"platform x ({c['arm_oscillation_amplitude_m']:g} m, {c['arm_oscillation_frequency_Hz']:g} Hz)",
            {"output_reference": Stack([ps_line, osc])},
            _q0(robot, geo, phi0, ps0),
            desired_ee,
        )
    )
    return tasks


def _output_errors(ctrl: TwoStepController, traj) -> np.ndarray:
    """y - y_d along the trajectory, (N, 4) [m] (the (58) target at the actual platform pose)."""
    out = np.empty((len(traj.t), 4))
    for i, (t, q, qd) in enumerate(zip(traj.t, traj.q, traj.qdot, strict=True)):
        y = ctrl.outputs.evaluate(q, qd).y
        if ctrl.output_reference is not None:
            y_d = ctrl.output_reference.position(t)
        else:
            p = ctrl.ee_reference.evaluate(t)
            y_d = np.concatenate([p.position, arm_target(q, qd, p.position, p.velocity, p.acceleration)[0]])
        out[i] = y - y_d
    return out


def _figure(task: Task, runs: dict, out_dir: Path, robot) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(2, 2, figsize=(11, 8.5))
    t = runs["full"]["traj"].t
    des = task.desired_ee(t)
    styles = {"full": ("C0", "-"), "no_coupling": ("C1", "--"), "decoupled": ("C3", ":")}
    a = ax[0, 0]
    a.plot(des[:, 0], des[:, 1], "k-", lw=3, alpha=0.3, label="desired end effector")
    for m, run in runs.items():
        col, ls = styles[m]
        tr = run["traj"]
        a.plot(tr.ee_position[:, 0], tr.ee_position[:, 1], color=col, ls=ls, label=f"end effector ({m})")
    tr = runs["full"]["traj"]
    a.plot(tr.q[:, 0], tr.q[:, 1], color="0.4", lw=1, label="platform centre (full)")
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.set_aspect("equal", adjustable="datalim")
    a.set_title(f"{task.name}: paths in the world frame")
    a.legend(fontsize=8)
    a = ax[0, 1]
    for m, run in runs.items():
        col, ls = styles[m]
        a.semilogy(t, np.maximum(run["ee_error"], 1e-16), color=col, ls=ls, label=m)
    a.set_xlabel("t [s]")
    a.set_ylabel("|end-effector position error| [m]")
    a.set_title("end-effector error (log scale)")
    a.legend(fontsize=8)
    a = ax[1, 0]
    names = ["set point x", "set point y", "arm end x (platform)", "arm end y (platform)"]
    for m in ("no_coupling", "decoupled"):
        col, ls = styles[m]
        err = runs[m]["output_error"]
        for j in range(4):
            a.plot(t, 1e3 * err[:, j], color=f"C{j + 4}", ls=ls, lw=1, label=f"{names[j]} ({m})")
    a.set_xlabel("t [s]")
    a.set_ylabel("output error y - y_d [mm]")
    full_max = float(np.abs(runs["full"]["output_error"]).max())
    a.set_title(f"output errors of the partial models (full: max {1e3 * full_max:.1e} mm)")
    a.legend(fontsize=6, ncol=2)
    a = ax[1, 1]
    for m in ("full", "decoupled"):
        col, ls = styles[m]
        tau = runs[m]["traj"].tau
        for j, n in enumerate(robot.input_names):
            a.plot(t, tau[:, j], color=f"C{j}", ls=ls, lw=1, label=f"{n} ({m})")
    a.set_xlabel("t [s]")
    a.set_ylabel("torque [N·m]")
    a.set_title("input torques (full solid, decoupled dotted)")
    a.legend(fontsize=6, ncol=2)
    return save_figure(fig, out_dir / f"fig6_{task.name}.png", dpi=110)


def run(out_dir: Path, *, html: bool = False, quick: bool = False) -> dict:
    """Run the three tasks with the three internal models; write metrics.json, figures, a table.

    Args:
        out_dir: Output directory (created).
        html: Also write an HTML animation of each task under the full-state controller.
        quick: Shorter runs (``t_final_quick_s``), for tests.

    Returns:
        The metrics (as written to ``metrics.json``).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    robot = load(SETTINGS["robot"])
    geo = geometry(robot)
    t_final = SETTINGS["t_final_quick_s"] if quick else SETTINGS["t_final_s"]
    dt = SETTINGS["dt_s"]
    lam = SETTINGS["lambda_1_per_s"]
    alpha = (lam * lam, 2.0 * lam)
    tasks = make_tasks(robot, geo)
    results: dict = {}
    claims = []
    rows = []
    figures = []
    for task in tasks:
        runs = {}
        for model in MODELS:
            ctrl = TwoStepController(
                robot, geo.set_point, alpha=alpha, Lambda=SETTINGS["Lambda"], model=model, **task.controller_kwargs
            )
            with step(f"{task.name}, {model} model: {t_final:g} s simulated at dt = {dt:g} s"):
                traj = simulate(robot, ctrl, task.q0, np.zeros(robot.nv), t_final, dt)
            ee_err = np.linalg.norm(traj.ee_position[:, :2] - task.desired_ee(traj.t), axis=1)
            y_err = _output_errors(ctrl, traj)
            m = {
                **tracking_metrics(ee_err, traj, robot.input_names),
                "output_rms_m": rms(y_err),
                "output_max_m": vmax(y_err),
                "set_point_rms_m": rms(y_err[:, :2]),
                "arm_end_point_rms_m": rms(y_err[:, 2:]),
            }
            runs[model] = {"traj": traj, "ee_error": ee_err, "output_error": y_err, "metrics": m}
            rows.append(
                [
                    task.name,
                    model,
                    m["ee_rms_m"],
                    m["ee_max_m"],
                    m["output_rms_m"],
                    m["tau_peak_Nm"],
                    m["tau_rms_Nm"],
                    *ground_columns(m),
                ]
            )
        results[task.name] = {
            "description": task.description,
            "q0": task.q0,
            **{model: runs[model]["metrics"] for model in MODELS},
        }
        claims.append(
            claim(
                f"{task.name}: RMS end-effector error, decoupled / full",
                runs["decoupled"]["metrics"]["ee_rms_m"],
                runs["full"]["metrics"]["ee_rms_m"],
                10.0,
                "the full-state controller's RMS end-effector error is at least 10x lower than the decoupled one's",
            )
        )
        figures.append(_figure(task, runs, out_dir, robot).name)
        if html:
            tr = runs["full"]["traj"]
            des = task.desired_ee(tr.t)
            ref3 = np.column_stack([des, np.full(len(des), tr.ee_position[0, 2])])
            path = export_animation(robot, tr, out_dir / f"two_step_{task.name}.html", ref3)
            if path is not None:
                figures.append(Path(path).name)
    settings = dict(SETTINGS)
    settings.update(
        {
            "t_final_used_s": t_final,
            "dt_used_s": dt,
            "set_point_m": geo.set_point,
            "arm_base_in_platform_m": geo.base,
            "link_lengths_m": [geo.l1, geo.l2],
            "preferred_theta_rad": [geo.theta1, geo.theta2],
            "initial_velocity": "zero (every reference starts from rest)",
            "metrics": "RMS = sqrt(mean_t |e|^2); end-effector error against the desired world path in the plane",
        }
    )
    metrics = {
        "experiment": "two-step",
        "section": "5.3",
        "quick": quick,
        "settings": settings,
        "tasks": results,
        "claims": claims,
        "figures": figures,
        "wall_time_s": time.perf_counter() - start,
    }
    write_metrics(out_dir, metrics)
    print(
        format_table(
            [
                "task",
                "model",
                "ee RMS [m]",
                "ee max [m]",
                "output RMS [m]",
                "tau peak [N·m]",
                "tau RMS [N·m]",
                *GROUND_HEADER,
            ],
            rows,
            f"Section 5.3, two-step decoupling on {robot.name} ({t_final:g} s, dt = {dt:g} s)",
        )
    )
    print_claims(claims)
    return metrics


__all__ = ["MODELS", "SETTINGS", "Geometry", "Task", "geometry", "make_tasks", "run"]
