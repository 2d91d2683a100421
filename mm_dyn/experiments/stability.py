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

**Closed loop** (:mod:`mm_dyn.experiments.stability_mpc`): ``planar_2dof`` reaching 0.3 m ahead under
the MPC experiment's Section 5.3 MPC, without the stability terms (it tips and slips) and with them.

**The stability-constrained optimisation**: the same robot (without joint damping) reaching 0.5 m
ahead in 0.7 s, optimised by :class:`~mm_dyn.optimal_control.TrajectoryOptimizer` without and
with :class:`~mm_dyn.optimal_control.ZMPMarginCost` and
:class:`~mm_dyn.optimal_control.FrictionCost`, each optimum simulated with the full model under
FDDP's local policy (τ_k - K_k (x - x_k)): metrics.json's ``optimisation`` holds each run's
simulated minimum margin, maximum utilisation and tool error.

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
from .stability_mpc import MPC_SETTINGS, mpc_figure, mpc_runs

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
    # the same task optimised without and with the stability terms (TrajectoryOptimizer, box-FDDP, RK4 nodes):
    # the tool goal_ahead_m ahead of its start in horizon_s, from rest, arm forward, the payload in the hand;
    # the constrained solve starts from the unconstrained optimum. Both are simulated with the full model under
    # FDDP's local policy (their torques and feedback gains, sampled and held per node). The optimiser's and the
    # simulated robot has no joint damping (friction=False): the URDF's damping on arm_joint5 (damping-to-inertia
    # rate 322 1/s) makes RK4 nodes of 35 ms unstable
    "optimisation": {
        "goal_ahead_m": 0.5,
        "horizon_s": 0.7,
        "nodes": 20,
        "ee_weight": 1e4,
        "terminal_velocity_weight": 1e2,
        "torque_weight": 1e-2,
        "velocity_weight": 0.1,
        "zmp_margin_m": 0.03,
        "zmp_weight": 1e5,
        "friction_weight": 10.0,
        "friction_margin": 0.05,
        "max_iterations": 300,
        "simulation_steps_per_node": 10,
    },
    # --quick (tests): shorter runs, a coarser sweep
    "quick": {
        "t_final_s": 0.2,
        "dt_s": 4e-3,
        "wheel_torques_Nm": [-0.5, -1.5, -3.0, -6.0],
        "bisection_steps": 2,
        "optimisation": {"nodes": 10, "max_iterations": 100},  # the rest as above
    },
}


def make_robot(friction: bool = True):
    """mecanum_5dof with the payload (a point mass) at its tool frame (``friction``: the URDF's joint damping)."""
    robot = load(SETTINGS["robot"], friction=friction)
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


class _FeedbackReplay:
    """τ = τ_k - K_k (x - x_k) for t ∈ [t_k, t_{k+1}), sampled and held: FDDP's local policy about its optimum.

    The plan's torques alone (open loop) drift off it within the horizon (the arm under gravity is
    open-loop unstable, and the optimiser's RK4 nodes are coarser than the simulation's steps);
    FDDP's own feedback gains K_k keep the simulated run on the optimum.
    """

    def __init__(self, result, gains, dt: float) -> None:
        from ..optimal_control.replay import _SampleAndHold

        self.xs, self.us = np.asarray(result.xs), np.asarray(result.us)
        self.K = [np.array(k) for k in gains]
        self._hold = _SampleAndHold(dt)
        self._u = self.us[0]

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self._hold.new_sample(t):
            k = min(max(self._hold.index, 0), len(self.us) - 1)
            self._u = self.us[k] - self.K[k] @ (np.concatenate([q, v]) - self.xs[k])
        return self._u


def optimisation(settings: dict) -> tuple[dict, dict]:
    """The same reaching task optimised without and with the stability terms, each simulated with the full model.

    Returns:
        (metrics per run ``"plain"`` / ``"stability"``, their simulated :class:`~mm_dyn.Trajectory`).
    """
    from ..optimal_control import (
        FramePositionCost,
        FrictionCost,
        TorqueRegularization,
        TrajectoryOptimizer,
        VelocityRegularization,
        ZMPMarginCost,
    )
    from ..simulation import simulate

    s = settings["optimisation"]
    robot = make_robot(friction=False)
    q0, v0 = initial_state(robot)
    goal = robot.end_effector_position(q0) + np.array([s["goal_ahead_m"], 0.0, 0.0])
    out, trajs = {}, {}
    warm = None
    for name in ("plain", "stability"):

        def running(stab=name == "stability"):
            extra = []
            if stab:
                extra = [
                    ZMPMarginCost(s["zmp_margin_m"], s["zmp_weight"]),
                    FrictionCost(s["friction_weight"], s["friction_margin"]),
                ]
            return [TorqueRegularization(s["torque_weight"]), VelocityRegularization(s["velocity_weight"]), *extra]

        opt = TrajectoryOptimizer(
            robot,
            running,
            lambda: [FramePositionCost(goal, s["ee_weight"]), VelocityRegularization(s["terminal_velocity_weight"])],
            horizon=s["horizon_s"],
            nodes=s["nodes"],
        )
        init = {} if warm is None else {"init_xs": list(warm.xs), "init_us": list(warm.us)}
        res = opt.solve(q0, v0, max_iterations=s["max_iterations"], **init)
        warm = res
        policy = _FeedbackReplay(res, opt.solver.K, opt.dt)
        traj = simulate(robot, policy, q0, v0, s["horizon_s"], opt.dt / s["simulation_steps_per_node"])
        trajs[name] = traj
        planned = res.trajectory
        out[name] = {
            "converged": res.converged,
            "iterations": res.iterations,
            "solve_time_s": res.solve_time,
            "planned_min_tip_over_margin_m": float(planned.tip_over_margin.min()),
            "planned_max_friction_utilisation": float(planned.friction_utilisation.max()),
            "simulated_min_tip_over_margin_m": float(traj.tip_over_margin.min()),
            "simulated_max_friction_utilisation": float(traj.friction_utilisation.max()),
            "simulated_ee_error_m": float(np.linalg.norm(traj.ee_position[-1] - goal)),
        }
    return out, trajs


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


def _optimisation_figure(trajs: dict, settings: dict, out_dir: Path) -> str:
    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, traj in trajs.items():
        ax[0].plot(traj.t, 100 * traj.tip_over_margin, label=name)
        ax[1].plot(traj.t, np.minimum(traj.friction_utilisation.max(axis=1), 5.0))
    ax[0].axhline(100 * settings["optimisation"]["zmp_margin_m"], color="k", lw=0.8, ls="--")
    ax[1].axhline(1, color="k", lw=0.8, ls="--")
    ax[0].set_xlabel("t [s]")
    ax[1].set_xlabel("t [s]")
    ax[0].set_ylabel("tip-over margin [cm]")
    ax[1].set_ylabel("max friction utilisation [-] (clipped at 5)")
    ax[0].legend()
    return save_figure(fig, out_dir / "stability_optimisation.png").name


def run(out_dir: Path, *, html: bool = False, quick: bool = False) -> dict:
    """Sweep the wheel torque under each model, bisect each limit; write metrics.json, figures and a table."""
    start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    robot = make_robot()
    settings = {k: val for k, val in SETTINGS.items() if k != "quick"}
    if quick:
        settings.update(SETTINGS["quick"])
        settings["optimisation"] = {**SETTINGS["optimisation"], **SETTINGS["quick"]["optimisation"]}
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
    with step("the reaching task optimised without and with the stability terms, each simulated"):
        optimised, opt_trajs = optimisation(settings)
    with step("a reach under MPC without and with the stability terms, closed loop"):
        closed, mpc_trajs = mpc_runs(quick)
    figures = _figures(robot, results, out_dir, timing)
    figures.append(_optimisation_figure(opt_trajs, settings, out_dir))
    figures.append(mpc_figure(mpc_trajs, out_dir).name)
    settings["mpc"] = MPC_SETTINGS
    metrics = {
        "experiment": "stability",
        "quick": quick,
        "settings": settings,
        "limits": results,
        "figures": figures,
        "optimisation": optimised,
        "mpc": closed,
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
    o = settings["optimisation"]
    print(
        format_table(
            ["optimum", "converged", "min margin [cm]", "max utilisation", "tool error [mm]"],
            [
                [
                    name,
                    "yes" if r["converged"] else f"no ({r['iterations']} it.)",
                    f"{100 * r['simulated_min_tip_over_margin_m']:.2f}",
                    f"{r['simulated_max_friction_utilisation']:.3f}",
                    f"{1e3 * r['simulated_ee_error_m']:.1f}",
                ]
                for name, r in optimised.items()
            ],
            f"The tool {o['goal_ahead_m']:g} m ahead in {o['horizon_s']:g} s, optimised without and with the stability "
            f"terms (ZMP margin {100 * o['zmp_margin_m']:g} cm, utilisation <= 1), simulated with the full model",
        )
    )
    m = MPC_SETTINGS
    print(
        format_table(
            ["MPC", "min margin [cm]", "tips", "max utilisation", "samples beyond μN", "tool error [mm]", "solve [ms]"],
            [
                [
                    name,
                    f"{100 * r['min_tip_over_margin_m']:.2f}",
                    "yes" if r["tips"] else "no",
                    f"{r['max_friction_utilisation']:.3f}",
                    f"{100 * r['share_beyond_friction']:.0f} %",
                    f"{1e3 * r['final_ee_error_m']:.1f}",
                    f"{r['solve_ms_median']:.1f}",
                ]
                for name, r in closed.items()
            ],
            f"{m['robot']} reaching {m['goal_ahead_m']:g} m ahead under MPC, closed loop on the full model, without "
            f"and with the stability terms (ZMP margin {100 * m['zmp_margin_m']:g} cm, utilisation <= "
            f"{1 - m['friction_margin']:g}, loads >= {m['min_normal_N']:g} N)",
        )
    )
    del html
    return metrics


__all__ = ["MODELS", "SETTINGS", "assess", "initial_state", "limit", "make_robot", "run"]
