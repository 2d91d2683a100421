"""``mm-dyn reproduce stability``: the paper's thesis carried to the floor, tip-over and slip limits.

A youBot-like ``mecanum_5dof`` with a payload in its hand and the arm reaching forward drives
backwards from rest under a constant torque T on every wheel (the arm held by a PD law with
gravity feed-forward); the harder it drives, the further forward its ZMP moves (the platform
decelerates the forward-leaning mass), until the robot tips over its front wheels or a wheel
slips. T is swept and the limit bisected:

- **full**: the run simulated with the full model, its ground forces (:mod:`mm_dyn.contact`)
  at every sample;
- **no_coupling**, **decoupled**: the same inputs, the motion predicted by the partial-state
  models (``forward_dynamics(model=...)``), and the ground forces of that predicted motion (the
  floor's forces that motion needs): what a planner trusting that model would conclude.

The limit is the smallest |T| at which the minimum tip-over margin along the run falls below
zero or the largest friction utilisation exceeds one (μ = 0.6). metrics.json holds each
model's limit, what limits (tip or slip) and its difference from the full model's.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..contact.series import GroundSeries, _series, plot_stability
from ..progress import step
from ..robot import load
from ._report import format_table, pyplot, save_figure, write_metrics

MODELS: tuple[str, ...] = ("full", "no_coupling", "decoupled")

#: Choices of this experiment (written to metrics.json as "settings").
SETTINGS: dict = {
    "robot": "mecanum_5dof",
    "payload_kg": 2.0,
    "arm_configuration_rad": {"arm_joint2": 1.0},
    # PD on the arm through its inertia block M_aa(q_0): τ_a = g_a + M_aa (ω² e - 2 ζ ω e')
    "arm_pd": {"omega_rad_per_s": 30.0, "damping_ratio": 1.0},
    "friction_coefficient": 0.6,
    "t_final_s": 0.5,
    "dt_s": 2e-3,
    "wheel_torques_Nm": [-0.5, -1.0, -1.5, -2.0, -2.5, -3.0, -3.5, -4.0, -5.0, -6.0],
    "bisection_steps": 6,
    # --quick (tests): shorter runs, a coarser sweep
    "quick": {"t_final_s": 0.2, "dt_s": 4e-3, "wheel_torques_Nm": [-0.5, -1.5, -3.0, -6.0], "bisection_steps": 2},
}


def make_robot():
    """mecanum_5dof with the payload (a point mass) at its tool frame."""
    robot = load(SETTINGS["robot"])
    frame = robot.model.frames[robot.ee_frame_id]
    inertia = robot.model.inertias[frame.parentJoint]
    payload = pin.Inertia(SETTINGS["payload_kg"], frame.placement.translation, np.zeros((3, 3)))
    robot.model.inertias[frame.parentJoint] = inertia + payload
    robot.refresh()
    robot.friction_coefficient = SETTINGS["friction_coefficient"]
    return robot


def initial_state(robot) -> tuple[np.ndarray, np.ndarray]:
    """At rest, the arm reaching forward."""
    q0 = robot.neutral()
    for name, value in SETTINGS["arm_configuration_rad"].items():
        q0[robot.index(name)] = value
    return q0, np.zeros(robot.nv)


def controller(robot, q0: np.ndarray, wheel_torque: float):
    """τ: ``wheel_torque`` [N·m] on every wheel, PD with gravity feed-forward on the arm joints."""
    arm = [robot.index(n) for n in robot.input_names if n not in robot.wheel_names]
    arm_inputs = [i for i, n in enumerate(robot.input_names) if n not in robot.wheel_names]
    wheel_inputs = [i for i, n in enumerate(robot.input_names) if n in robot.wheel_names]
    g = robot.gravity(q0)[arm]
    inertia = robot.mass_matrix(q0)[np.ix_(arm, arm)]
    w, zeta = SETTINGS["arm_pd"]["omega_rad_per_s"], SETTINGS["arm_pd"]["damping_ratio"]
    kp, kd = w * w, 2.0 * zeta * w
    vel = [robot.reduced_velocity_names.index(robot.coordinate_names[i]) for i in arm]

    def ctrl(t, q, v):
        tau = np.empty(robot.nu)
        tau[wheel_inputs] = wheel_torque
        tau[arm_inputs] = g + inertia @ (kp * (q0[arm] - q[arm]) - kd * v[vel])
        return tau

    return ctrl


def predicted_run(robot, ctrl, q0, v0, model: str, timing: tuple[float, float]):
    """(t, q, v, v') of the motion ``model`` predicts under ``ctrl``: RK4 over timing = (t_final, dt) [s]."""
    t_final, dt = timing
    steps = round(t_final / dt)

    def f(t, q, v):
        vdot = robot.forward_dynamics(q, v, ctrl(t, q, v), model=model)
        return robot.qdot(q, v), vdot

    t = np.arange(steps + 1) * dt
    qs, vs, ad = np.empty((steps + 1, robot.n)), np.empty((steps + 1, robot.nv)), np.empty((steps + 1, robot.nv))
    q, v = q0.copy(), v0.copy()
    for k in range(steps + 1):
        qs[k], vs[k] = q, v
        k1q, k1v = f(t[k], q, v)
        ad[k] = k1v
        if k == steps:
            break
        k2q, k2v = f(t[k] + dt / 2, q + dt / 2 * k1q, v + dt / 2 * k1v)
        k3q, k3v = f(t[k] + dt / 2, q + dt / 2 * k2q, v + dt / 2 * k2v)
        k4q, k4v = f(t[k] + dt, q + dt * k3q, v + dt * k3v)
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return t, qs, vs, ad


def assess(robot, wheel_torque: float, model: str, timing: tuple[float, float]) -> tuple[GroundSeries, dict]:
    """The ground forces along the motion ``model`` predicts at ``wheel_torque``, and their verdict."""
    q0, v0 = initial_state(robot)
    t, q, v, vdot = predicted_run(robot, controller(robot, q0, wheel_torque), q0, v0, model, timing)
    series = _series(tuple(robot.ground_forces(a, b, vdot=c) for a, b, c in zip(q, v, vdot, strict=True)), t, q)
    margin, util = series.min_tip_over_margin, series.max_friction_utilisation
    verdict = "tips" if margin < 0 else ("slips" if util > 1 else "safe")
    return series, {
        "wheel_torque_Nm": wheel_torque,
        "min_tip_over_margin_m": margin,
        "max_friction_utilisation": util,
        "peak_deceleration_m_per_s2": float(np.abs(vdot[:, 0]).max()),
        "verdict": verdict,
    }


def limit(robot, model: str, torques, steps: int, criterion: str, timing: tuple[float, float]) -> dict:
    """The sweep over ``torques`` (increasing |T|) until ``criterion`` ("tips" or "slips") holds, then bisection.

    Returns:
        ``sweep`` (each run's figures), ``limit_Nm`` (the bisected |T| limit's signed value, None if the
        sweep never meets the criterion) and ``bracket_Nm``.
    """
    sweep = []
    safe, unsafe = 0.0, None
    key, bad = (
        ("min_tip_over_margin_m", lambda x: x < 0)
        if criterion == "tips"
        else (
            "max_friction_utilisation",
            lambda x: x > 1,
        )
    )
    for T in torques:
        _, m = assess(robot, T, model, timing)
        sweep.append(m)
        if bad(m[key]):
            unsafe = T
            break
        safe = T
    if unsafe is None:
        return {"sweep": sweep, "limit_Nm": None, "bracket_Nm": None}
    lo, hi = safe, unsafe
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        _, m = assess(robot, mid, model, timing)
        if bad(m[key]):
            hi = mid
        else:
            lo = mid
    return {"sweep": sweep, "limit_Nm": 0.5 * (lo + hi), "bracket_Nm": [lo, hi]}


def _figures(robot, results, out_dir: Path, timing: tuple[float, float]) -> list[str]:
    plt = pyplot()
    names = []
    full = results["full"]["tips"]
    T = full["limit_Nm"] if full["limit_Nm"] is not None else SETTINGS["wheel_torques_Nm"][-1]
    series, _ = assess(robot, T, "full", timing)
    fig = plot_stability(series, title=f"mecanum_5dof, {SETTINGS['payload_kg']:g} kg payload, T = {T:.2f} N·m (full)")
    names.append(save_figure(fig, out_dir / "stability_limit_run.png").name)
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    for model in MODELS:
        sw = results[model]["tips"]["sweep"]
        torque = [-m["wheel_torque_Nm"] for m in sw]
        ax[0].plot(torque, [100 * m["min_tip_over_margin_m"] for m in sw], "o-", label=model)
        ax[1].plot(torque, [min(m["max_friction_utilisation"], 5) for m in sw], "o-")
    ax[0].axhline(0, color="k", lw=0.8)
    ax[1].axhline(1, color="k", lw=0.8, ls="--")
    ax[0].set_xlabel("|T| per wheel [N·m]")
    ax[1].set_xlabel("|T| per wheel [N·m]")
    ax[0].set_ylabel("min tip-over margin [cm]")
    ax[1].set_ylabel("max friction utilisation [-] (clipped at 5)")
    ax[0].legend()
    names.append(save_figure(fig, out_dir / "stability_sweep.png").name)
    return names


def run(out_dir: Path, *, html: bool = False, quick: bool = False) -> dict:
    """Sweep the wheel torque under each model, bisect each limit; write metrics.json, figures and a table."""
    start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    robot = make_robot()
    settings = {k: val for k, val in SETTINGS.items() if k != "quick"}
    if quick:
        settings.update(SETTINGS["quick"])
    torques, steps = settings["wheel_torques_Nm"], settings["bisection_steps"]
    timing = (settings["t_final_s"], settings["dt_s"])
    results: dict = {}
    for model in MODELS:
        results[model] = {}
        for criterion in ("slips", "tips"):
            with step(f"{model} model, until it {criterion}: {len(torques)} torques, {steps} bisection steps"):
                results[model][criterion] = limit(robot, model, torques, steps, criterion, timing)
    for criterion in ("slips", "tips"):
        full = results["full"][criterion]["limit_Nm"]
        for model in MODELS:
            lim = results[model][criterion]["limit_Nm"]
            rel = None if lim is None or full is None else (lim - full) / full
            results[model][criterion]["relative_to_full"] = rel
    figures = _figures(robot, results, out_dir, timing)
    metrics = {
        "experiment": "stability",
        "quick": quick,
        "settings": settings,
        "limits": results,
        "figures": figures,
        "not_done": "the limit raised by a stability-constrained trajectory optimisation (mm_dyn.optimal_control"
        ".ZMPMarginCost) is not part of this experiment yet",
        "wall_time_s": time.perf_counter() - start,
    }
    write_metrics(out_dir, metrics)
    rows = []
    for model in MODELS:
        row = [model]
        for criterion in ("slips", "tips"):
            r = results[model][criterion]
            rel = r["relative_to_full"]
            row += ["-" if r["limit_Nm"] is None else abs(r["limit_Nm"]), "-" if rel is None else f"{100 * rel:+.1f} %"]
        rows.append(row)
    print(
        format_table(
            ["model", "slip limit |T| [N·m]", "vs full", "tip-over limit |T| [N·m]", "vs full"],
            rows,
            f"Limits of the wheel torque, {robot.name} with {SETTINGS['payload_kg']:g} kg in the hand, arm forward, "
            f"driving backwards from rest ({settings['t_final_s']:g} s, μ = {SETTINGS['friction_coefficient']:g})",
        )
    )
    del html
    return metrics


__all__ = ["MODELS", "SETTINGS", "assess", "initial_state", "limit", "make_robot", "run"]
