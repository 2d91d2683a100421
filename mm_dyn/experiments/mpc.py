"""Model-predictive control on the paper's control set-ups (beyond the paper): ``mm-dyn reproduce mpc``.

:class:`~mm_dyn.optimal_control.MPCController` (box-FDDP on the reduced dynamics, Euler
nodes, warm-started, a fixed budget of iterations per sampling period) beside the
paper's controllers on the same runs:

- Section 5.2: plant ``omni_3dof_real`` (Table 2), every controller believing in
  ``omni_3dof`` (Table 1), the line and circle references of
  :mod:`mm_dyn.experiments.sliding_mode`; MPC tracks q_r(t) (a joint-space state cost)
  against the sliding-mode controller with the settings of that experiment;
- Section 5.3: ``planar_2dof`` with its full model, the three tasks of
  :mod:`mm_dyn.experiments.two_step`; MPC tracks the desired end-effector path (and,
  for the platform task, the set point's path) against the two-step controller on
  the full model;
- Section 5.1 at torque level: the Eq. (53) double task of
  :mod:`mm_dyn.experiments.planning` (end-effector lines, 10 N on the end effector in
  task 2) tracked by MPC from rest, a dynamic counterpart of the kinematic planner.

Metrics as in the other control experiments (:mod:`mm_dyn.experiments._report`), plus
the wall time of each MPC solve (one per sampling period, on the calling core) and
the largest wheel-slip velocity max_t |A(q) q'|.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mm_dyn.controllers import SlidingModeController, TwoStepController

from ..contact.series import ground_series
from ..optimal_control import FramePositionCost, MPCController, StateCost, TorqueRegularization, VelocityRegularization
from ..robot import load
from ..simulation import simulate
from . import planning as plan_exp
from . import sliding_mode as sm_exp
from . import two_step as ts_exp
from ._mpc_tools import _mpc_metrics, _slip, _Table, force_input
from ._report import (
    GROUND_HEADER,
    format_table,
    ground_columns,
    ground_metrics,
    pyplot,
    rms,
    save_figure,
    torque_metrics,
    vmax,
    write_metrics,
)

#: Choices of this experiment (written to metrics.json as "settings").
SETTINGS: dict = {
    "t_final_s": 5.0,
    "t_final_quick_s": 1.0,
    "mpc": {
        "integrator": "euler",
        "iterations_per_period": 1,
        "first_solve_iterations": 50,
        # μ of the warm-started solves' backward pass (MPCController's default): with 1e-9 the torque
        # alternated from one period to the next on the redundant 5.3 line and circle tasks
        "regularization": 1e-4,
        "torque_bounds": "URDF effort limits (box-FDDP)",
    },
    "5.1": {
        "horizon_s": 1.0,
        "nodes": 50,
        "dt_s": 4e-3,
        "ee_weight": 1e4,
        "velocity_weight": 1e-3,
        "torque_weight": 1e-3,
        "settle_s": 0.5,
        "t_final_quick_s": 3.5,
        "start": "at rest in the planning experiment's q0 (the path starts at 1 m/s: a start-up transient)",
        "force": "10 N along world y on the end effector in task 2, applied as its exact input-space "
        "equivalent S^-1 F^T J_p^T f; the MPC model knows it (disturbance offset per node time) and "
        "regularises the torque about the one that balances it",
    },
    "5.2": {
        "horizon_s": 0.5,
        "nodes": 25,
        "dt_s": sm_exp.SETTINGS["dt_s"],
        "state_weight": 1e4,
        "velocity_weight": 1e-2,
        "torque_weight": 1e-3,
    },
    "5.3": {
        "horizon_s": 1.0,
        "nodes": 50,
        "dt_s": ts_exp.SETTINGS["dt_s"],
        "ee_weight": 1e4,
        "set_point_weight": 1e4,
        "velocity_weight": 1e-3,
        "torque_weight": 1e-3,
    },
}


def _section_52(t_final: float) -> tuple[dict, dict]:
    s = SETTINGS["5.2"]
    plant, est = load(sm_exp.SETTINGS["plant"]), load(sm_exp.SETTINGS["controller_model"])
    idx = est.independent_indices
    dt = s["dt_s"]
    out, trajs = {}, {}
    for name, ref in sm_exp.make_references().items():
        q0 = est.neutral()
        q0[idx] = ref.position(0.0)
        v0 = np.zeros(est.nv)
        t_max = t_final + s["horizon_s"] + 1.0
        h = s["horizon_s"] / s["nodes"]
        qr = _Table(ref.position, t_max, h)
        vr = _Table(ref.velocity, t_max, h)

        def running(qr=qr, vr=vr):
            return [
                StateCost(idx, qr, vr, weight=s["state_weight"], v_weight=s["velocity_weight"]),
                TorqueRegularization(s["torque_weight"]),
            ]

        def terminal(qr=qr, vr=vr):
            return [StateCost(idx, qr, vr, weight=s["state_weight"], v_weight=s["velocity_weight"])]

        smp = sm_exp.sliding_mode_settings(est, ref, q0)
        ctrls = {
            "mpc": MPCController(
                est,
                running,
                terminal,
                horizon=s["horizon_s"],
                nodes=s["nodes"],
                iterations=SETTINGS["mpc"]["iterations_per_period"],
                first_iterations=SETTINGS["mpc"]["first_solve_iterations"],
                regularization=SETTINGS["mpc"]["regularization"],
            ),
            "sliding_mode": SlidingModeController(
                est,
                ref,
                sm_exp.SETTINGS["lambda_1_per_s"],
                uncertainty=smp["uncertainty"],
                eta=smp["eta"],
                boundary_layer=smp["boundary_layer"],
            ),
        }
        runs = {}
        for cname, ctrl in ctrls.items():
            traj = simulate(plant, ctrl, q0, v0, t_final, dt)
            q_des = np.tile(q0, (len(traj.t), 1))
            q_des[:, idx] = ref.position(traj.t)
            ee_des = np.array([plant.end_effector_position(q) for q in q_des])
            ee_err = np.linalg.norm(traj.ee_position - ee_des, axis=1)
            m = {
                "ee_rms_m": rms(ee_err),
                "ee_max_m": vmax(ee_err),
                "joint_space_rms": rms(traj.q[:, idx] - q_des[:, idx]),
                **torque_metrics(traj.tau, plant.input_names),
                "slip_max_m_per_s": _slip(traj),
                "wall_time_s": traj.wall_time,
                **ground_metrics(traj),
            }
            if cname == "mpc":
                m.update(_mpc_metrics(ctrl))
            runs[cname] = m
            trajs[(name, cname)] = (traj, ee_err)
        out[name] = runs
    return out, trajs


def _section_53(t_final: float) -> tuple[dict, dict]:
    s = SETTINGS["5.3"]
    robot = load(ts_exp.SETTINGS["robot"])
    geo = ts_exp.geometry(robot)
    est = load(ts_exp.SETTINGS["robot"])  # the controller's own copy, with a set-point frame
    est.add_frame("set_point", "platform", (float(geo.set_point[0]), float(geo.set_point[1]), 0.0))
    lam = ts_exp.SETTINGS["lambda_1_per_s"]
    dt = s["dt_s"]
    h = s["horizon_s"] / s["nodes"]
    t_max = t_final + s["horizon_s"] + 1.0
    out, trajs = {}, {}
    for task in ts_exp.make_tasks(robot, geo):
        ee = _Table(task.desired_ee, t_max, h)
        ps = None
        if "output_reference" in task.controller_kwargs:
            ref = task.controller_kwargs["output_reference"]
            ps = _Table(lambda t, ref=ref: ref.position(t)[:, :2], t_max, h)

        def costs(ee=ee, ps=ps, running=True):
            c = [FramePositionCost(ee, s["ee_weight"], axes="xy")]
            if ps is not None:
                c.append(FramePositionCost(ps, s["set_point_weight"], frame="set_point", axes="xy"))
            if running:
                c += [TorqueRegularization(s["torque_weight"]), VelocityRegularization(s["velocity_weight"])]
            return c

        ctrls = {
            "mpc": MPCController(
                est,
                costs,
                lambda costs=costs: costs(running=False),
                horizon=s["horizon_s"],
                nodes=s["nodes"],
                iterations=SETTINGS["mpc"]["iterations_per_period"],
                first_iterations=SETTINGS["mpc"]["first_solve_iterations"],
                regularization=SETTINGS["mpc"]["regularization"],
            ),
            "two_step": TwoStepController(
                robot,
                geo.set_point,
                alpha=(lam * lam, 2 * lam),
                Lambda=ts_exp.SETTINGS["Lambda"],
                model="full",
                **task.controller_kwargs,
            ),
        }
        runs = {}
        for cname, ctrl in ctrls.items():
            traj = simulate(robot, ctrl, task.q0, np.zeros(robot.nv), t_final, dt)
            ee_err = np.linalg.norm(traj.ee_position[:, :2] - task.desired_ee(traj.t), axis=1)
            m = {
                "ee_rms_m": rms(ee_err),
                "ee_max_m": vmax(ee_err),
                **torque_metrics(traj.tau, robot.input_names),
                "slip_max_m_per_s": _slip(traj),
                "wall_time_s": traj.wall_time,
                **ground_metrics(traj),
            }
            if cname == "mpc":
                m.update(_mpc_metrics(ctrl))
            runs[cname] = m
            trajs[(task.name, cname)] = (traj, ee_err)
        out[task.name] = runs
    return out, trajs


def _section_51(t_end: float | None) -> tuple[dict, dict]:
    """The 5.1 double task at torque level: end-effector lines, 10 N on the end effector in task 2."""
    s = SETTINGS["5.1"]
    ps = plan_exp.SETTINGS
    robot = load(ps["robot"])
    a, b = ps["task1"], ps["task2"]
    t_switch = b["t0_s"]
    t_end = b["tf_s"] if t_end is None else t_end
    force = np.asarray(ps["force_N"], dtype=float)
    p1, v1 = np.asarray(a["start_m"]), np.asarray(a["velocity_m_per_s"])
    p2, v2 = np.asarray(b["start_m"]), np.asarray(b["velocity_m_per_s"])

    def desired(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.where((t < t_switch)[:, None], p1 + np.outer(t - a["t0_s"], v1), p2 + np.outer(t - t_switch, v2))
        return out

    h = s["horizon_s"] / s["nodes"]
    ee = _Table(desired, b["tf_s"] + s["horizon_s"] + 1.0, h)
    cache: dict = {}

    def tau_f(t, q, v):
        if t < t_switch - 1e-9:
            return np.zeros(robot.nu)
        key = q.tobytes()
        if cache.get("key") != key:
            cache["key"], cache["value"] = key, force_input(robot, q, force)
        return cache["value"]

    def balancing(t):  # regularise τ about the torque that balances the force (at the measured q)
        return -cache["value"] if t >= t_switch - 1e-9 and "value" in cache else np.zeros(robot.nu)

    def costs(running=True):
        c = [FramePositionCost(ee, s["ee_weight"], axes="xy")]
        if running:
            c += [TorqueRegularization(s["torque_weight"], balancing), VelocityRegularization(s["velocity_weight"])]
        return c

    ctrl = MPCController(
        robot,
        costs,
        lambda: costs(running=False),
        horizon=s["horizon_s"],
        nodes=s["nodes"],
        iterations=SETTINGS["mpc"]["iterations_per_period"],
        first_iterations=SETTINGS["mpc"]["first_solve_iterations"],
        regularization=SETTINGS["mpc"]["regularization"],
        disturbance=tau_f,
    )

    def plant_input(t, q, v):  # the controller's torque plus the force's input-space equivalent
        tau = ctrl(t, q, v)
        return tau + force_input(robot, q, force) if t >= t_switch else tau

    q0 = plan_exp.initial_configuration(robot)
    traj = simulate(robot, plant_input, q0, np.zeros(robot.nv), t_end, s["dt_s"])
    tau_ctrl = traj.tau - np.array(
        [
            force_input(robot, q, force) if t >= t_switch else np.zeros(robot.nu)
            for t, q in zip(traj.t, traj.q, strict=True)
        ]
    )
    err = np.linalg.norm(traj.ee_position[:, :2] - desired(traj.t), axis=1)
    settle = traj.t >= s["settle_s"]
    # ground forces (mm_dyn.contact) of task 1 only: they take no external force, and from t_switch on
    # the end-effector force pushes on the robot (its input-space equivalent is no floor load)
    no_ground = dict.fromkeys(("min_tip_over_margin_m", "max_friction_utilisation", "min_normal_N"))
    no_ground["ground_contact"] = (
        f"the {np.linalg.norm(force):g} N end-effector force from t = {t_switch:g} s is an external force, "
        "which mm_dyn.contact's ground forces do not take (task 1's are in task1)"
    )
    out = {}
    for name, sel in (("task1", traj.t < t_switch), ("task2", traj.t >= t_switch)):
        if not sel.any():
            continue
        m = {
            "ee_rms_m": rms(err[sel]),
            "ee_max_m": vmax(err[sel]),
            "ee_rms_after_settle_m": rms(err[sel & settle]) if (sel & settle).any() else None,
            "half_tau_norm_sq_mean_Nm2": float(np.mean(0.5 * np.sum(tau_ctrl[sel] ** 2, axis=1))),
            **torque_metrics(tau_ctrl[sel], robot.input_names),
        }
        if name == "task1":
            g = ground_series(robot, traj.t[sel], traj.q[sel], traj.v[sel], tau_ctrl[sel])
            m.update(min_tip_over_margin_m=g.min_tip_over_margin, max_friction_utilisation=g.max_friction_utilisation)
            m["min_normal_N"] = g.min_normal
        else:
            m.update(no_ground)
        out[name] = m
    whole = {
        "ee_rms_m": rms(err),
        "ee_max_m": vmax(err),
        **torque_metrics(tau_ctrl, robot.input_names),
        "slip_max_m_per_s": _slip(traj),
        "wall_time_s": traj.wall_time,
        **_mpc_metrics(ctrl),
        **no_ground,
    }
    return {"mpc": whole, **out}, {("double_task", "mpc"): (traj, err)}


def _figure(title: str, trajs: dict, names: list[str], path: Path, labels: dict) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(2, len(names), figsize=(4.5 * len(names), 7), squeeze=False)
    for j, name in enumerate(names):
        a = ax[0, j]
        for c, lab in labels.items():
            traj, err = trajs[(name, c)]
            a.semilogy(traj.t, np.maximum(err, 1e-9), label=lab)
        a.set_title(f"{title}: {name}")
        a.set_xlabel("t [s]")
        a.set_ylabel("|end-effector error| [m]")
        a.legend(fontsize=8)
        a = ax[1, j]
        for k, (c, lab) in enumerate(labels.items()):
            traj, _ = trajs[(name, c)]
            a.plot(traj.t, np.linalg.norm(traj.tau, axis=1), color=f"C{k}", label=lab)
        a.set_xlabel("t [s]")
        a.set_ylabel("|τ| [N·m]")
        a.legend(fontsize=8)
    return save_figure(fig, path, dpi=90)


def run(out_dir: Path, *, html: bool = False, quick: bool = False) -> dict:
    """Run MPC beside sliding mode (5.2) and two-step (5.3); write metrics.json, figures, a table.

    Args:
        out_dir: Output directory (created).
        html: Unused (no animations for this experiment).
        quick: Shorter runs (``t_final_quick_s``), for tests.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    t_final = SETTINGS["t_final_quick_s"] if quick else SETTINGS["t_final_s"]
    r51, tr51 = _section_51(SETTINGS["5.1"]["t_final_quick_s"] if quick else None)
    r52, tr52 = _section_52(t_final)
    r53, tr53 = _section_53(t_final)
    figures = [
        _figure("5.2", tr52, list(r52), out_dir / "mpc_5_2.png", {"mpc": "MPC", "sliding_mode": "sliding mode"}).name,
        _figure("5.3", tr53, list(r53), out_dir / "mpc_5_3.png", {"mpc": "MPC", "two_step": "two-step (full)"}).name,
    ]
    figures.append(_figure("5.1", tr51, ["double_task"], out_dir / "mpc_5_1.png", {"mpc": "MPC"}).name)
    claims = []
    for name, runs in r52.items():
        mpc, smc = runs["mpc"], runs["sliding_mode"]
        claims.append(
            {
                "claim": f"5.2 {name}: MPC RMS end-effector error <= sliding mode's, with a lower torque RMS",
                "ee_rms_ratio_mpc_over_sm": mpc["ee_rms_m"] / smc["ee_rms_m"],
                "tau_rms_ratio_mpc_over_sm": mpc["tau_rms_Nm"] / smc["tau_rms_Nm"],
                "pass": bool(mpc["ee_rms_m"] <= smc["ee_rms_m"] and mpc["tau_rms_Nm"] < smc["tau_rms_Nm"]),
            }
        )
    for name, runs in r53.items():
        claims.append(
            {
                "claim": f"5.3 {name}: MPC (full model) RMS end-effector error within 1 mm",
                "ee_rms_m": runs["mpc"]["ee_rms_m"],
                "pass": bool(runs["mpc"]["ee_rms_m"] < 1e-3),
            }
        )
    med = max(runs["mpc"]["solve_ms_median"] for runs in r53.values())
    med_cpu = max(runs["mpc"]["solve_cpu_ms_median"] for runs in r53.values())
    claims.append(
        {
            "claim": "5.3: median MPC solve time per control step <= 20 ms on one core (planar_2dof, 1 s, 50 nodes)",
            "worst_task_median_cpu_ms": med_cpu,
            "worst_task_median_wall_ms": med,
            "pass": bool(med_cpu <= 20.0),
            "wall_pass": bool(med <= 20.0),
            "what": "CPU time of the solving thread per warm-started solve (one core); the wall time is also "
            "given: on a machine shared with other processes it includes time the process waits for a core",
        }
    )
    slip = max(m["slip_max_m_per_s"] for r in (r52, r53) for runs in r.values() for m in runs.values())
    slip = max(slip, r51["mpc"]["slip_max_m_per_s"])
    claims.append({"claim": "wheels slip-free on every run (1e-8 m/s)", "slip_max_m_per_s": slip, "pass": slip < 1e-8})
    settings = dict(SETTINGS)
    settings["t_final_used_s"] = t_final
    metrics = {
        "experiment": "mpc",
        "section": "beyond the paper (5.2 and 5.3 set-ups)",
        "quick": quick,
        "settings": settings,
        "5.1": r51,
        "5.2": r52,
        "5.3": r53,
        "claims": claims,
        "figures": figures,
        "wall_time_s": time.perf_counter() - start,
    }
    write_metrics(out_dir, metrics)
    rows = []
    for sec, res in (("5.2", r52), ("5.3", r53)):
        for name, runs in res.items():
            for c, m in runs.items():
                rows.append(
                    [
                        sec,
                        name,
                        c,
                        m["ee_rms_m"],
                        m["ee_max_m"],
                        m["tau_peak_Nm"],
                        m["tau_rms_Nm"],
                        f"{m['solve_ms_median']:.1f} / {m['solve_cpu_ms_median']:.1f}" if c == "mpc" else "-",
                        m["slip_max_m_per_s"],
                        *ground_columns(m),
                    ]
                )
    print(
        format_table(
            [
                "sec",
                "run",
                "controller",
                "ee RMS [m]",
                "ee max [m]",
                "tau peak [N·m]",
                "tau RMS [N·m]",
                "solve median wall/cpu [ms]",
                "slip max [m/s]",
                *GROUND_HEADER,
            ],
            rows,
            f"MPC beside sliding mode (5.2) and two-step (5.3), {t_final:g} s runs",
        )
    )
    rows51 = [
        [
            k,
            m["ee_rms_m"],
            m["ee_max_m"],
            m.get("ee_rms_after_settle_m") or float("nan"),
            m["tau_peak_Nm"],
            m["tau_rms_Nm"],
            *ground_columns(m),
        ]
        for k, m in r51.items()
        if k != "mpc"
    ]
    print()
    print(
        format_table(
            [
                "task",
                "ee RMS [m]",
                "ee max [m]",
                "ee RMS after 0.5 s [m]",
                "tau peak [N·m]",
                "tau RMS [N·m]",
                *GROUND_HEADER,
            ],
            rows51,
            "5.1 double task at torque level (MPC; 10 N on the end effector in task 2; ground forces: task 1 "
            "only, n/a under the external force)",
        )
    )
    print()
    print(format_table(["claim", "pass"], [[c["claim"], c["pass"]] for c in claims]))
    return metrics


__all__ = ["SETTINGS", "run"]
