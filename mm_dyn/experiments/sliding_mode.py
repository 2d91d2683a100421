"""Section 5.2: sliding-mode against computed-torque control of the omnidirectional MM (Fig. 1b, Fig. 5).

Plant: ``omni_3dof_real`` (Table 2, the "real" parameters). Both controllers believe in
``omni_3dof`` (Table 1, the estimates) with the same Λ = λI:

- :class:`mm_dyn.controllers.ComputedTorqueController` (Eq. 29-31), exact only for a perfect model;
- :class:`mm_dyn.controllers.SlidingModeController` (Eq. 39-46) with k from bound (45) for a
  stated relative uncertainty of every parameter (Table 2 lies inside it) and a
  boundary layer Φ against chattering.

Two paths of the platform's centre (a straight line, a circle) while the platform turns
at 1 deg/s and every arm joint follows a ramp. Sizes, speeds, durations and gains that
the paper does not give are in :data:`SETTINGS` and in ``metrics.json``. The reference
starts from rest (a C² smooth start of 1 s) and the robot starts at rest on it, so every
error is caused by the parameter mismatch.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from mm_dyn.controllers import (
    Circle,
    ComputedTorqueController,
    ParameterUncertainty,
    Ramp,
    SlidingModeController,
    SmoothStart,
    Stack,
    StraightLine,
)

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

#: Choices the paper leaves open (written to metrics.json as "settings").
SETTINGS: dict = {
    "plant": "omni_3dof_real",
    "controller_model": "omni_3dof",
    "t_final_s": 10.0,
    "t_final_quick_s": 3.0,
    "dt_s": 2e-3,
    "integrator": "rk4 (controller evaluated at every stage)",
    "lambda_1_per_s": 3.0,
    "smooth_start_s": 1.0,
    "heading_rate_deg_per_s": 1.0,
    "arm_start_rad": [0.0, 0.4, -0.8],
    "arm_ramp_rad_per_s": [0.1, 0.05, 0.08],
    "line": {"start_m": [0.0, 0.0], "direction_deg": 30.0, "speed_m_per_s": 0.1},
    "circle": {"start_m": [0.0, 0.0], "center_m": [0.0, 0.5], "angular_speed_rad_per_s": 0.2},
    "uncertainty": {"inertial": 0.3, "damping": 0.3},
    "eta": "eta_i = 0.5 [m/s^2 or rad/s^2] x K_ii(q0): a reaching acceleration of 0.5",
    "eta_acceleration": 0.5,
    "boundary_layer": "Phi_i = k_i(0) / (beta K_ii(q0)): the layer's own bandwidth k/(Phi K) is beta",
    "boundary_layer_bandwidth_beta_rad_per_s": 100.0,
}


def make_references() -> dict:
    """The two references of q_r = (x, y, phi, theta1, theta2, theta3) (Section 5.2)."""
    s = SETTINGS
    heading = Ramp(0.0, np.deg2rad(s["heading_rate_deg_per_s"]), name="platform_yaw")
    arm = [
        Ramp(a, r, name=f"joint{i + 1}")
        for i, (a, r) in enumerate(zip(s["arm_start_rad"], s["arm_ramp_rad_per_s"], strict=True))
    ]
    c = s["line"]
    th = np.deg2rad(c["direction_deg"])
    line = StraightLine(c["start_m"], c["speed_m_per_s"] * np.array([np.cos(th), np.sin(th)]), names=("x", "y"))
    c = s["circle"]
    circle = Circle.through(c["start_m"], c["center_m"], c["angular_speed_rad_per_s"])
    ts = s["smooth_start_s"]
    return {
        "line": SmoothStart(Stack([line, heading, *arm]), ts),
        "circle": SmoothStart(Stack([circle, heading, *arm]), ts),
    }


def sliding_mode_settings(
    est,
    ref,
    q0: np.ndarray,
    *,
    lam: float | None = None,
    uncertainty: dict | None = None,
    eta_acceleration: float | None = None,
    bandwidth: float | None = None,
) -> dict:
    """η, Φ and the uncertainty of the sliding-mode controller (rules of :data:`SETTINGS`).

    Args:
        est: The controller's robot (estimated parameters).
        ref: The reference q_d(t).
        q0: Configuration where K(q0) and k(0) are evaluated, shape (n,).
        lam: λ [1/s]; default ``SETTINGS["lambda_1_per_s"]``.
        uncertainty: ``{"inertial": ρ_I, "damping": ρ_D}``; default ``SETTINGS["uncertainty"]``.
        eta_acceleration: η_i = a K_ii(q0), a [m/s² or rad/s²]; default ``SETTINGS["eta_acceleration"]``.
        bandwidth: β [rad/s] of Φ_i = k_i(0) / (β K_ii(q0)); default from :data:`SETTINGS`.
    """
    lam = SETTINGS["lambda_1_per_s"] if lam is None else lam
    uncertainty = SETTINGS["uncertainty"] if uncertainty is None else uncertainty
    a = SETTINGS["eta_acceleration"] if eta_acceleration is None else eta_acceleration
    beta = SETTINGS["boundary_layer_bandwidth_beta_rad_per_s"] if bandwidth is None else bandwidth
    v0 = np.zeros(est.nv)
    Kd = np.diag(est.reduced_dynamics(q0, v0).K).copy()
    unc = ParameterUncertainty(**uncertainty)
    eta = a * Kd
    probe = SlidingModeController(est, ref, lam, uncertainty=unc, eta=eta)
    k0 = probe.gain_at(0.0, q0, v0)
    phi = k0 / (beta * Kd)
    return {"uncertainty": unc, "eta": eta, "boundary_layer": phi, "k0": k0, "K_diag": Kd}


def _figures(name: str, runs: dict, ref, out_dir: Path, plant, phi: np.ndarray) -> list[str]:
    plt = pyplot()
    t = runs["sliding_mode"]["traj"].t
    qd = ref.position(t)
    styles = {"sliding_mode": ("C0", "-"), "computed_torque": ("C3", "--")}
    labels = {"sliding_mode": "sliding mode", "computed_torque": "computed torque"}
    fig, ax = plt.subplots(2, 3, figsize=(15, 8.5))
    a = ax[0, 0]
    a.plot(qd[:, 0], qd[:, 1], "k-", lw=3, alpha=0.3, label="desired")
    for c, run in runs.items():
        col, ls = styles[c]
        a.plot(run["traj"].q[:, 0], run["traj"].q[:, 1], color=col, ls=ls, label=labels[c])
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.set_aspect("equal", adjustable="datalim")
    a.set_title(f"{name}: platform centre path")
    a.legend(fontsize=8)
    a = ax[0, 1]
    for c, run in runs.items():
        col, ls = styles[c]
        a.semilogy(t, np.maximum(run["ee_error"], 1e-12), color=col, ls=ls, label=labels[c])
    a.set_xlabel("t [s]")
    a.set_ylabel("|end-effector position error| [m]")
    a.set_title("end-effector error (log scale)")
    a.legend(fontsize=8)
    a = ax[0, 2]
    for c, run in runs.items():
        col, ls = styles[c]
        e = run["q_error"]
        a.plot(t, 1e3 * e[:, 0], color=col, ls=ls, lw=1, label=f"x ({labels[c]})")
        a.plot(t, 1e3 * e[:, 1], color=col, ls=ls, lw=2, alpha=0.6, label=f"y ({labels[c]})")
    a.set_xlabel("t [s]")
    a.set_ylabel("platform position error [mm]")
    a.set_title("platform centre errors")
    a.legend(fontsize=7)
    a = ax[1, 0]
    for c, run in runs.items():
        col, ls = styles[c]
        e = run["q_error"]
        for j, lab in enumerate(["heading", "joint1", "joint2", "joint3"]):
            a.plot(t, e[:, 2 + j], color=f"C{j + 4}", ls=ls, lw=1, label=f"{lab} ({labels[c]})")
    a.set_xlabel("t [s]")
    a.set_ylabel("angle error [rad]")
    a.set_title("heading and joint errors (solid: SM, dashed: CT)")
    a.legend(fontsize=6, ncol=2)
    for a, c in ((ax[1, 1], "sliding_mode"), (ax[1, 2], "computed_torque")):
        tau = runs[c]["traj"].tau
        for j, n in enumerate(plant.input_names):
            a.plot(t, tau[:, j], lw=1, label=n)
        a.set_xlabel("t [s]")
        a.set_ylabel("torque [N·m]")
        a.set_title(f"input torques, {labels[c]}")
        a.legend(fontsize=7, ncol=2)
    p1 = save_figure(fig, out_dir / f"fig5_{name}.png", dpi=100)
    fig, a = plt.subplots(figsize=(8, 4.5))
    s = runs["sliding_mode"]["s"]
    for j, n in enumerate(["x", "y", "phi", "joint1", "joint2", "joint3"]):
        a.semilogy(t, np.maximum(np.abs(s[:, j]) / phi[j], 1e-8), lw=1, label=n)
    a.axhline(1.0, color="k", ls="--", lw=1, label="boundary layer |s_i| = Φ_i")
    a.set_xlabel("t [s]")
    a.set_ylabel("|s_i| / Φ_i [-]")
    a.set_title(f"{name}: sliding variables relative to the boundary layer")
    a.legend(fontsize=7, ncol=2)
    p2 = save_figure(fig, out_dir / f"sliding_surface_{name}.png", dpi=100)
    return [p1.name, p2.name]


def run(out_dir: Path, *, html: bool = False, quick: bool = False) -> dict:
    """Run both paths under both controllers; write metrics.json, figures and a table.

    Args:
        out_dir: Output directory (created).
        html: Also write an HTML animation of each path under sliding-mode control.
        quick: Shorter runs (``t_final_quick_s``), for tests.

    Returns:
        The metrics (as written to ``metrics.json``).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    plant = load(SETTINGS["plant"])
    est = load(SETTINGS["controller_model"])
    t_final = SETTINGS["t_final_quick_s"] if quick else SETTINGS["t_final_s"]
    dt = SETTINGS["dt_s"]
    lam = SETTINGS["lambda_1_per_s"]
    idx = est.independent_indices
    coord = est.reduced_velocity_names
    results: dict = {}
    claims: list = []
    rows: list = []
    figures: list = []
    sm_used: dict = {}
    for name, ref in make_references().items():
        q0 = est.neutral()
        q0[idx] = ref.position(0.0)
        v0 = np.zeros(est.nv)
        sm = sliding_mode_settings(est, ref, q0)
        sm_used[name] = {k: v for k, v in sm.items() if k != "uncertainty"}
        ctrls = {
            "sliding_mode": SlidingModeController(
                est, ref, lam, uncertainty=sm["uncertainty"], eta=sm["eta"], boundary_layer=sm["boundary_layer"]
            ),
            "computed_torque": ComputedTorqueController(est, ref, lam),
        }
        runs = {}
        for cname, ctrl in ctrls.items():
            with step(f"{name}, {cname}: {t_final:g} s simulated at dt = {dt:g} s"):
                traj = simulate(plant, ctrl, q0, v0, t_final, dt)
            qd = ref.position(traj.t)
            q_err = traj.q[:, idx] - qd
            q_des = np.tile(q0, (len(traj.t), 1))
            q_des[:, idx] = qd
            ee_des = np.array([plant.end_effector_position(q) for q in q_des])
            ee_err = np.linalg.norm(traj.ee_position - ee_des, axis=1)
            m = {
                **tracking_metrics(ee_err, traj, plant.input_names),
                "platform_position_rms_m": rms(q_err[:, :2]),
                "platform_position_max_m": vmax(q_err[:, :2]),
                "joint_rms": {n: rms(q_err[:, j]) for j, n in enumerate(coord)},
                "joint_max": {n: vmax(q_err[:, j]) for j, n in enumerate(coord)},
                "joint_units": {n: ("m" if n in ("platform_x", "platform_y") else "rad") for n in coord},
                "arm_joint_rms_rad": rms(q_err[:, 3:]),
            }
            run_data = {"traj": traj, "q_error": q_err, "ee_error": ee_err, "metrics": m}
            if cname == "sliding_mode":
                s = np.array([ctrl.sliding_surface(t, q, v) for t, q, v in zip(traj.t, traj.q, traj.v, strict=True)])
                rel = np.abs(s) / sm["boundary_layer"]
                inside = np.all(rel <= 1.0, axis=1)
                outside = np.flatnonzero(~inside)
                t_reach = 0.0 if outside.size == 0 else float(traj.t[min(outside[-1] + 1, len(traj.t) - 1)])
                first_in = np.flatnonzero(inside)
                m["boundary_layer"] = {
                    "first_inside_s": float(traj.t[first_in[0]]) if first_in.size else None,
                    "inside_for_good_after_s": t_reach,
                    "fraction_of_samples_inside": float(inside.mean()),
                    "max_abs_s_over_phi": {n: float(rel[:, j].max()) for j, n in enumerate(coord)},
                }
                run_data["s"] = s
            runs[cname] = run_data
            rows.append(
                [
                    name,
                    cname,
                    m["ee_rms_m"],
                    m["ee_max_m"],
                    m["platform_position_rms_m"],
                    m["arm_joint_rms_rad"],
                    m["tau_peak_Nm"],
                    m["tau_rms_Nm"],
                    *ground_columns(m),
                ]
            )
        results[name] = {"q0": q0, **{c: runs[c]["metrics"] for c in runs}}
        ct, smm = runs["computed_torque"]["metrics"], runs["sliding_mode"]["metrics"]
        claims.append(
            claim(
                f"{name}: RMS end-effector error, computed torque / sliding mode",
                ct["ee_rms_m"],
                smm["ee_rms_m"],
                5.0,
                "sliding mode's RMS tracking error is at least 5x lower than computed torque's (Table 2 mismatch)",
            )
        )
        ratios = {n: ct["joint_rms"][n] / smm["joint_rms"][n] for n in coord}
        worst = min(ratios, key=ratios.get)
        c = claim(
            f"{name}: RMS joint-space error of the worst coordinate ({worst}), computed torque / sliding mode",
            ct["joint_rms"][worst],
            smm["joint_rms"][worst],
            5.0,
            "every tracked coordinate of q_r is tracked at least 5x better by sliding mode",
        )
        c["per_coordinate_ratio"] = ratios
        claims.append(c)
        figures += _figures(name, runs, ref, out_dir, plant, sm["boundary_layer"])
        if html:
            tr = runs["sliding_mode"]["traj"]
            q_des = np.tile(q0, (len(tr.t), 1))
            q_des[:, idx] = ref.position(tr.t)
            ee_des = np.array([plant.end_effector_position(q) for q in q_des])
            path = export_animation(plant, tr, out_dir / f"sliding_mode_{name}.html", ee_des)
            if path is not None:
                figures.append(Path(path).name)
    settings = dict(SETTINGS)
    settings.update(
        {
            "t_final_used_s": t_final,
            "dt_used_s": dt,
            "tracked_coordinates": list(coord),
            "sliding_mode_per_path": sm_used,
            "initial_state": "at rest on the reference (every error comes from the parameter mismatch)",
            "metrics": "RMS = sqrt(mean_t |e|^2); end-effector error against f(q_d(t)) in the world",
        }
    )
    metrics = {
        "experiment": "sliding-mode",
        "section": "5.2",
        "quick": quick,
        "settings": settings,
        "paths": results,
        "claims": claims,
        "figures": figures,
        "wall_time_s": time.perf_counter() - start,
    }
    write_metrics(out_dir, metrics)
    print(
        format_table(
            [
                "path",
                "controller",
                "ee RMS [m]",
                "ee max [m]",
                "platform RMS [m]",
                "arm joints RMS [rad]",
                "tau peak [N·m]",
                "tau RMS [N·m]",
                *GROUND_HEADER,
            ],
            rows,
            f"Section 5.2, plant {plant.name}, controllers on {est.name} ({t_final:g} s, dt = {dt:g} s, "
            f"lambda = {lam:g} 1/s)",
        )
    )
    print_claims(claims)
    return metrics


__all__ = ["SETTINGS", "make_references", "run", "sliding_mode_settings"]
