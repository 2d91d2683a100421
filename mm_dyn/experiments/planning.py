"""Section 5.1: the double task of Eq. (53) on the planar mobile manipulator (Fig. 3, Fig. 4).

Task 1 (0-3 s): x_d = (0.707 t + 0.889, 0.707 t + 0.389) with V1 = ½ q'ᵀq'. Task 2
(3-6 s): x_d = ((t - 3) + 3.01, 2.51) with V2 = ½ q'ᵀq' + ½ τᵀτ, τ = Jᵀ(q) f and a
static force f = [0, 10] N on the end effector (ERRATA: task 2 runs 3 s, like task 1).
q = (x_p, y_p, phi, theta1, theta2), the kinematic coordinates of ``planar_2dof``.

The paper gives no initial configuration; the choice (heading 45°, along task 1,
theta1 = 0.5 rad, theta2 = -1.2 rad, the platform placed so that f(q0) = (0.889, 0.389))
is in :data:`SETTINGS` and in ``metrics.json``.

Compared: the initial solution (zero self-motion throughout, q' = J_e⁺[x_d'; 0]), the
plan optimised by Powell's method over the initial values [c; λ_g] of every shooting
segment (:class:`~mm_dyn.planning.Planner`), the plan L-BFGS finds from a start that
uses no transcription (:mod:`mm_dyn.planning.lbfgs`), and an independent optimum by
direct transcription (:func:`~mm_dyn.planning.transcribe`).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import time
from pathlib import Path

import numpy as np

from ..progress import step
from ..robot import load
from ._report import (
    GROUND_HEADER,
    export_animation,
    format_table,
    ground_columns,
    motion_ground_metrics,
    pyplot,
    save_figure,
    write_metrics,
)

#: Choices the paper leaves open (written to metrics.json as "settings").
SETTINGS: dict = {
    "robot": "planar_2dof",
    "q0": {"platform_yaw_rad": math.pi / 4, "joint1_rad": 0.5, "joint2_rad": -1.2, "ee_xy_m": [0.889, 0.389]},
    "task1": {"t0_s": 0.0, "tf_s": 3.0, "start_m": [0.889, 0.389], "velocity_m_per_s": [0.707, 0.707]},
    "task2": {"t0_s": 3.0, "tf_s": 6.0, "start_m": [3.01, 2.51], "velocity_m_per_s": [1.0, 0.0]},
    "force_N": [0.0, 10.0, 0.0],
    "sigma": 1.0,
    "mu": [1.0, 1.0],
    "feedback_gain_per_s": 5.0,
    "integrator": "dopri5",
    "rtol": 1e-7,
    "atol": 1e-7,
    "max_step_s": 0.5,
    "sample_step_s": 0.02,
    "max_growth_per_segment": 3.0,
    # the search: Powell in node coordinates, started from the arcs fitted through a coarse
    # direct transcription (the hybrid direct -> indirect start of trajectory optimisation)
    "start": {"kind": "coarse transcription", "intervals_per_task": 8, "method": "SLSQP"},
    "powell": {"coordinates": "nodes", "rounds": 1, "maxiter": 1, "xtol": 1e-2, "ftol": 1e-6},
    # the search from a start that uses no transcription, the gradient-projection plan: L-BFGS in
    # node coordinates, each iteration's gradient from its own linearisation (forward differences).
    # The cost is not convex at that start, so it begins with steepest-descent steps of 0.05; it
    # stops once an iteration lowers V_o by less than 1e-5 (Powell there, 30 evaluations per
    # re-linearised round until a round gained less than 0.1 %, ended +0.51 % above the
    # transcription optimum after 16 rounds and 496 evaluations: 105 s where L-BFGS took 37 s in one
    # run of benchmarks/bench_planning.py --generic)
    "generic_start": {
        "start": "gradient-projection",
        "method": "l-bfgs",
        "maxiter": 100,
        "memory": 10,
        "ftol": 1e-5,
        "step": 0.05,
        "differences": "forward",
    },
    "transcription": {"intervals_per_task": 30, "method": "SLSQP"},
    "quick": {"powell_maxfev": 25, "transcription_intervals_per_task": 8, "generic_maxiter": 3},
}

#: Largest relative excess of the planner's optimum over the transcription optimum that counts as agreement.
AGREEMENT = 0.02

#: Niceness ``mm-dyn reproduce planning`` adds to its own process once the search from the
#: gradient-projection start runs in a second one: that search is the experiment's critical path, and
#: the rest (transcriptions, the coarse-start search, figures) has time to spare beside it. (A process
#: cannot take niceness back, so :func:`run` called from Python leaves the caller's alone by default.)
YIELD_NICENESS = 5


def initial_configuration(robot) -> np.ndarray:
    """q0 (full) with heading 45°, theta1 = 0.5, theta2 = -1.2 and f(q0) = (0.889, 0.389)."""
    s = SETTINGS["q0"]
    q = np.zeros(robot.n)
    q[robot.index("platform_yaw")] = s["platform_yaw_rad"]
    q[robot.index("joint1")] = s["joint1_rad"]
    q[robot.index("joint2")] = s["joint2_rad"]
    p = robot.end_effector_position(q)
    q[0] = s["ee_xy_m"][0] - p[0]
    q[1] = s["ee_xy_m"][1] - p[1]
    return q


def make_planner(robot=None, *, segments=None, quick: bool = False):
    """The Eq. (53) double task as a :class:`~mm_dyn.planning.Planner` (segments: default suggested)."""
    from ..planning import Planner, Task, TorqueNorm

    robot = robot or load(SETTINGS["robot"])
    a, b = SETTINGS["task1"], SETTINGS["task2"]
    t1 = Task.line(a["t0_s"], a["tf_s"], a["start_m"], a["velocity_m_per_s"], mu=SETTINGS["mu"][0], name="task 1")
    t2 = Task.line(
        b["t0_s"],
        b["tf_s"],
        b["start_m"],
        b["velocity_m_per_s"],
        beta=TorqueNorm(robot),
        force=SETTINGS["force_N"],
        mu=SETTINGS["mu"][1],
        name="task 2",
    )
    planner = Planner(
        robot,
        [t1, t2],
        initial_configuration(robot),
        gain=SETTINGS["feedback_gain_per_s"],
        dt=SETTINGS["sample_step_s"],
        method=SETTINGS["integrator"],
        rtol=SETTINGS["rtol"],
        atol=SETTINGS["atol"],
        max_step=SETTINGS["max_step_s"],
    )
    if segments is None:
        segments = planner.suggest_segments(SETTINGS["max_growth_per_segment"])
    return planner.with_segments(segments) if tuple(segments) != planner.segments else planner


def _plan_metrics(robot, plan) -> dict:
    names = [robot.coordinate_names[i] for i in robot.kinematic_indices]
    comm = plan.commutation_configurations[0][robot.kinematic_indices]
    arm = [robot.index(j) for j in ("joint1", "joint2")]
    return {
        "V_o": plan.total_cost,
        "task_costs": plan.task_costs.tolist(),
        "commutation_configuration": dict(zip(names, comm.tolist(), strict=True)),
        "max_path_error_m": plan.max_path_error,
        "max_no_slip_violation_m_per_s": plan.max_no_slip_violation,
        "joint_range_rad": {
            robot.coordinate_names[i]: [float(plan.q[:, i].min()), float(plan.q[:, i].max())] for i in arm
        },
    }


def _torque_norm(robot, plan, force) -> np.ndarray:
    from ..planning import TorqueNorm

    tn = TorqueNorm(robot, force)
    return np.array([tn.value(q) for q in plan.q_kinematic])


def _arm_points(robot, q) -> np.ndarray:
    """Platform centre, arm base, elbow, end effector in the plane, shape (4, 2) [m]."""
    frames = ("platform", "joint1", "joint2", robot.end_effector)
    return np.array([robot.transform_frame_to_world(q, f)[:2, 3] for f in frames])


def _platform_outline(q, length: float = 0.6, width: float = 0.4) -> np.ndarray:
    c, s = math.cos(q[2]), math.sin(q[2])
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [1, 1]]) * [length / 2, width / 2]
    R = np.array([[c, -s], [s, c]])
    return corners @ R.T + q[:2]


def _figure_motion(robot, plans: list, titles: list[str], path: Path, tasks, note: str = "") -> Path:
    plt = pyplot()
    fig, axes = plt.subplots(1, len(plans), figsize=(6.4 * len(plans), 5.2))
    axes = np.atleast_1d(axes)
    ts = np.linspace(tasks[0].t0, tasks[-1].tf, 200)
    xd = np.array([next(t for t in tasks if t.t0 <= tt <= t.tf).reference(tt)[0] for tt in ts])
    for ax, plan, title in zip(axes, plans, titles, strict=True):
        ax.plot(xd[:, 0], xd[:, 1], "k--", lw=1.0, label="desired end-effector path $x_d$")
        ax.plot(plan.ee_position[:, 0], plan.ee_position[:, 1], color="tab:red", lw=1.5, label="end effector")
        ax.plot(plan.q[:, 0], plan.q[:, 1], color="tab:blue", lw=1.5, label="platform centre")
        for k, tk in enumerate(np.linspace(tasks[0].t0, tasks[-1].tf, 13)):
            j = int(np.argmin(np.abs(plan.t - tk)))
            q = plan.q[j]
            out = _platform_outline(q)
            pts = _arm_points(robot, q)
            alpha = 0.35 + 0.65 * k / 12
            ax.plot(out[:, 0], out[:, 1], color="0.5", lw=0.8, alpha=alpha)
            ax.plot(pts[1:, 0], pts[1:, 1], "-o", color="tab:orange", lw=1.6, ms=2.5, alpha=alpha)
            ax.plot(pts[:2, 0], pts[:2, 1], "-", color="0.5", lw=0.6, alpha=alpha)
        ax.set_title(f"{title}: $V_o$ = {plan.total_cost:.2f}")
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, alpha=0.3)
    lo = np.min([ax.get_xlim()[0] for ax in axes]), np.min([ax.get_ylim()[0] for ax in axes])
    hi = np.max([ax.get_xlim()[1] for ax in axes]), np.max([ax.get_ylim()[1] for ax in axes])
    for ax in axes:
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
    axes[0].set_ylabel("y [m]")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle(
        "Double task of Eq. (53): platform path and arm snapshots every 0.5 s (Fig. 3)" + (f"\n{note}" if note else "")
    )
    return save_figure(fig, path, dpi=120)


def _figure_torque(
    robot, curves: list[tuple[str, np.ndarray, np.ndarray]], path: Path, t_switch: float, note: str = ""
) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for label, t, y in curves:
        ax.plot(t, y, label=label)
    ax.axvspan(0.0, t_switch, color="0.9", zorder=0)
    ax.axvline(t_switch, color="0.4", lw=0.8)
    ax.text(
        0.02, 0.03, "task 1: force not applied (shown for reference)", transform=ax.transAxes, va="bottom", fontsize=8
    )
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\frac{1}{2}\tau^T\tau$ [N$^2$m$^2$]  ($\tau = J^T f$, $f$ = [0, 10] N)")
    ax.set_title("Torque norm along the double task (Fig. 4)" + (f"\n{note}" if note else ""), fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center right", fontsize=8)
    return save_figure(fig, path, dpi=120)


def _percent(rel: float) -> str:
    """100·rel with two decimals, three below 0.1 % (so that a small difference does not read as 0.00)."""
    return f"{100 * rel:.3f}" if abs(rel) < 1e-3 else f"{100 * rel:.2f}"


def _verdict(rel: float) -> str:
    if rel < 0:
        return f"lower than the transcription optimum (by {_percent(-rel)} %)"
    if rel <= AGREEMENT:
        return f"within {100 * AGREEMENT:.0f} % of the transcription optimum (+{_percent(rel)} %)"
    return f"ABOVE the transcription optimum by {_percent(rel)} % (more than {100 * AGREEMENT:.0f} %)"


def generic_search(quick: bool = False, planner=None):
    """The search from the gradient-projection start (no transcription anywhere), as in :data:`SETTINGS`.

    Returns:
        The :class:`~mm_dyn.planning.PlanningResult`; when ``planner`` is ``None`` (the
        search ran in a process of its own) without its ``plan`` and ``initial_plan``,
        which the caller re-evaluates from ``parameters``.
    """
    own = planner is None
    planner = planner if planner is not None else make_planner(load(SETTINGS["robot"]))
    gen = dict(SETTINGS["generic_start"])
    if quick:
        gen.update(maxiter=SETTINGS["quick"]["generic_maxiter"])
    result = planner.optimize(**gen)
    return dataclasses.replace(result, plan=None, initial_plan=None) if own else result


def _start_generic_search(quick: bool, parallel: bool | None):
    """The generic search in a second process when there is a core for it (a future), else ``None``."""
    from ..experiments.runner import default_jobs  # noqa: PLC0415

    if parallel is False or (parallel is None and default_jobs() < 2):
        return None
    import multiprocessing  # noqa: PLC0415
    from concurrent.futures import ProcessPoolExecutor  # noqa: PLC0415

    pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"))
    future = pool.submit(generic_search, quick)
    pool.shutdown(wait=False)  # the worker exits once the search is done
    return future


def run(
    out_dir: Path, *, html: bool = False, quick: bool = False, parallel: bool | None = None, yield_niceness: int = 0
) -> dict:
    """Plan the double task, write ``metrics.json``, ``fig3_motion.png``, ``fig4_torque.png`` (and an HTML animation).

    Args:
        out_dir: Output directory (created).
        html: Also write ``planning.html`` with :func:`mm_dyn.viz.export_html`.
        quick: A short search and a coarse transcription (for tests).
        parallel: Run the search from the gradient-projection start in a second process
            (``None``: when this process may use two cores or more). The numbers are the same.
        yield_niceness: Niceness this process adds to itself once that second process runs,
            so that the search, the longest part, is not slowed by the rest (the command line
            passes :data:`YIELD_NICENESS`). It stays for the rest of the process: a process
            cannot take niceness back.

    Returns:
        The metrics.
    """
    from ..planning import transcribe

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    pending = _start_generic_search(quick, parallel)
    if pending is not None and yield_niceness > 0:
        with contextlib.suppress(OSError):  # no niceness on this platform: run as before
            os.nice(int(yield_niceness))
    robot = load(SETTINGS["robot"])
    planner = make_planner(robot)
    rho = planner.growth_rates()
    initial = planner.evaluate_pseudoinverse()
    intervals = (
        SETTINGS["quick"]["transcription_intervals_per_task"]
        if quick
        else SETTINGS["transcription"]["intervals_per_task"]
    )
    # the independent reference: direct transcription from the initial solution
    with step(f"direct transcription, {intervals} intervals per task (the reference)"):
        tr = transcribe(planner, intervals=intervals, method=SETTINGS["transcription"]["method"], initial=initial)
    # the search (its start: a separate, coarse transcription, also from the initial solution)
    t_search = time.perf_counter()
    st = SETTINGS["start"]
    with step("search: coarse transcription, arcs fitted through it, Powell in node coordinates"):
        coarse = transcribe(planner, intervals=st["intervals_per_task"], method=st["method"], initial=initial)
        powell = dict(SETTINGS["powell"])
        if quick:
            powell["maxfev"] = SETTINGS["quick"]["powell_maxfev"]
        result = planner.optimize(start=coarse, **powell)
    search_wall = time.perf_counter() - t_search
    final = result.plan
    # the same search from the gradient-projection start (no transcription anywhere)
    where = "in this process" if pending is None else "in a second process, started with the experiment"
    with step(f"search from the gradient-projection start ({where})"):
        if pending is None:
            generic = generic_search(quick, planner)
        else:
            generic = pending.result()
            generic = dataclasses.replace(generic, plan=planner.evaluate(generic.parameters), initial_plan=initial)
    rel = (final.total_cost - tr.cost) / tr.cost
    verdict = _verdict(rel)
    rel_generic = (generic.plan.total_cost - tr.cost) / tr.cost
    names = [robot.coordinate_names[i] for i in robot.kinematic_indices]
    q0 = planner.q0[robot.kinematic_indices]

    def search_metrics(res, wall: float) -> dict:
        return {
            **_plan_metrics(robot, res.plan),
            "largest_velocity_jump_inside_a_task": res.plan.largest_velocity_jump,
            "start": res.info.get("start"),
            "start_cost": res.start_cost,
            "fit_residuals": res.info.get("fit_residuals"),
            "search_method": res.info.get("method"),
            "coordinates": res.info.get("coordinates"),
            "evaluations": res.evaluations,
            "iterations": res.iterations,
            "powell_rounds": res.info.get("rounds"),
            "powell_repeated_evaluations": res.info.get("repeated_evaluations"),
            "lbfgs_linearizations": res.info.get("linearizations"),
            "lbfgs_cut_evaluations": res.info.get("cut_evaluations"),
            "failed_evaluations": res.failed_evaluations,
            "success": res.success,
            "message": res.message,
            "search_wall_time_s": wall,
            "parameters": res.parameters.tolist(),
        }

    metrics = {
        "experiment": "planning",
        "quick": quick,
        "settings": {**SETTINGS, "segments": list(planner.segments)},
        "q0": dict(zip(names, q0.tolist(), strict=True)),
        "growth_rate_per_task_per_s": rho.tolist(),
        "initial_solution": {
            "description": "zero self-motion throughout (c = 0, lambda_g = 0)",
            **_plan_metrics(robot, initial),
        },
        "optimized": {
            "description": (
                "Powell over the shooting segments' initial values (node coordinates), started from the arcs "
                f"fitted through a coarse transcription ({st['intervals_per_task']} intervals per task)"
            ),
            **search_metrics(result, search_wall),
            "coarse_transcription_V_o": coarse.cost,
            "coarse_transcription_wall_time_s": coarse.wall_time,
        },
        "optimized_generic_start": {
            "description": (
                "L-BFGS in node coordinates (gradients from each iteration's linearisation), started from the "
                "gradient-projection plan (no transcription)"
            ),
            **search_metrics(generic, generic.wall_time),
            "minus_transcription_relative": rel_generic,
            "verdict": _verdict(rel_generic),
        },
        "transcription": {
            "V_o": tr.cost,
            "task_costs": tr.task_costs.tolist(),
            "initial_cost": tr.initial_cost,
            "intervals_per_task": list(tr.intervals),
            "method": SETTINGS["transcription"]["method"],
            "started_from": "the initial solution",
            "success": tr.success,
            "message": tr.message,
            "iterations": tr.iterations,
            "wall_time_s": tr.wall_time,
            "max_path_error_m": tr.path_error,
            "max_no_slip_violation_m_per_s": tr.no_slip_violation,
            "commutation_configuration": dict(
                zip(names, tr.q[intervals[0] if isinstance(intervals, tuple) else intervals].tolist(), strict=True)
            ),
        },
        "comparison": {
            "optimized_minus_transcription_relative": rel,
            "agreement_threshold": AGREEMENT,
            "verdict": verdict,
            "optimized_below_initial": bool(final.total_cost < initial.total_cost),
        },
    }
    tasks = planner.tasks
    note = (
        f"optimised V_o = {final.total_cost:.2f}: {verdict} ({tr.cost:.2f})\n"
        f"L-BFGS from the gradient-projection start: {generic.plan.total_cost:.2f} "
        f"({'+' if rel_generic >= 0 else '-'}{_percent(abs(rel_generic))} %)"
    )
    f3 = _figure_motion(
        robot, [initial, final], ["initial solution", "optimised (Powell)"], out_dir / "fig3_motion.png", tasks, note
    )
    force = np.asarray(SETTINGS["force_N"])
    curves = [
        ("initial solution", initial.t, _torque_norm(robot, initial, force)),
        ("optimised (Powell)", final.t, _torque_norm(robot, final, force)),
        ("L-BFGS from the gradient-projection start", generic.plan.t, _torque_norm(robot, generic.plan, force)),
    ]
    from ..planning import TorqueNorm

    tn = TorqueNorm(robot, force)
    kin = np.asarray(robot.kinematic_indices)
    qk_tr = np.tile(planner.q0[kin], (len(tr.t), 1))
    qk_tr[:, planner.model.planned] = tr.q
    curves.append(("direct transcription", tr.t, np.array([tn.value(q) for q in qk_tr])))
    f4 = _figure_torque(robot, curves, out_dir / "fig4_torque.png", tasks[0].tf, note)
    metrics["figures"] = [f3.name, f4.name]
    # tip-over and slip of executing each plan exactly (no end-effector force): mm_dyn.contact
    for key, plan in (("initial_solution", initial), ("optimized", final), ("optimized_generic_start", generic.plan)):
        metrics[key].update(motion_ground_metrics(plan.to_trajectory()))
    if html:
        path = export_animation(robot, final.to_trajectory(), out_dir / "planning.html", None)
        if path is not None:
            metrics["animation"] = Path(path).name
    metrics["wall_time_s"] = time.perf_counter() - start
    write_metrics(out_dir, metrics)
    rows = []
    for label, m in (
        ("initial solution", metrics["initial_solution"]),
        ("optimised", metrics["optimized"]),
        ("L-BFGS, generic start", metrics["optimized_generic_start"]),
    ):
        rows.append(
            [
                label,
                m["V_o"],
                m["task_costs"][0],
                m["task_costs"][1],
                m["max_path_error_m"],
                m["max_no_slip_violation_m_per_s"],
                *ground_columns(m),
            ]
        )
    rows.append(
        ["transcription", tr.cost, tr.task_costs[0], tr.task_costs[1], tr.path_error, tr.no_slip_violation, "-", "-"]
    )
    print(
        format_table(
            ["plan", "V_o", "mu1 int V1", "mu2 int V2", "max path err [m]", "max no-slip [m/s]", *GROUND_HEADER],
            rows,
            title="Section 5.1 double task (Eq. 53), planar_2dof",
        )
    )
    comm = metrics["optimized"]["commutation_configuration"]
    print("q0: " + ", ".join(f"{k} = {v:.4f}" for k, v in metrics["q0"].items()))
    print("commutation configuration (optimised): " + ", ".join(f"{k} = {v:.4f}" for k, v in comm.items()))
    print(
        f"segments {list(planner.segments)}; search {search_wall:.1f} s (coarse transcription "
        f"{coarse.wall_time:.1f} s, V_o {coarse.cost:.4f}; Powell {result.evaluations} plan evaluations); "
        f"optimised V_o is {verdict}"
    )
    print(
        f"from the gradient-projection start: V_o {generic.start_cost:.4f} -> {generic.plan.total_cost:.4f} "
        f"in {generic.wall_time:.1f} s (L-BFGS: {generic.iterations} iterations, {generic.evaluations} line-search "
        f"plans, {generic.info.get('linearizations')} linearisations): {_verdict(rel_generic)}"
    )
    return metrics


__all__ = [
    "AGREEMENT",
    "SETTINGS",
    "YIELD_NICENESS",
    "generic_search",
    "initial_configuration",
    "make_planner",
    "run",
]
