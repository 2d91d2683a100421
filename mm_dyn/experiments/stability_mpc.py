"""The closed-loop part of ``mm-dyn reproduce stability``: MPC without and with the stability terms.

The MPC experiment's Section 5.3 set-up (:mod:`mm_dyn.experiments.mpc`: ``planar_2dof``, a 1 s
horizon of 50 Euler nodes, one box-FDDP iteration per period, μ = 1e-4) reaching a tool goal
0.3 m ahead from rest, closed loop on the full model: once with the tool, torque and velocity
costs alone, once with :class:`~mm_dyn.optimal_control.ZMPMarginCost`,
:class:`~mm_dyn.optimal_control.FrictionCost` (a 5 % reserve) and
:class:`~mm_dyn.optimal_control.MinNormalForceCost` added. The plain controller's first commands
ask for more than the floor can give (the ZMP leaves the support polygon and the wheels slip);
the constrained one reaches the same goal on its wheels. metrics.json's ``mpc`` holds each run's
minimum tip-over margin, maximum friction utilisation, the share of samples beyond μ N, the final
tool error and the median solve time.
"""

from __future__ import annotations

import numpy as np

#: Choices of the closed-loop runs (in metrics.json's settings as "mpc").
MPC_SETTINGS: dict = {
    "robot": "planar_2dof",
    "goal_ahead_m": 0.3,
    "t_final_s": 1.5,
    "t_final_quick_s": 0.4,
    "dt_s": 2e-3,
    "ee_weight": 1e4,
    "torque_weight": 1e-3,
    "velocity_weight": 1e-3,
    "zmp_margin_m": 0.02,
    "zmp_weight": 1e4,
    # with the tool weight at 1e4 the terms' default weights (1e-2 [1/N²]) leave the friction limit a
    # soft wish; 100 and a 5 % reserve keep the closed loop within it
    "friction_weight": 100.0,
    "friction_margin": 0.05,
    "min_normal_N": 1.0,
    "min_normal_weight": 100.0,
}


def mpc_runs(quick: bool = False) -> tuple[dict, dict]:
    """The reach closed loop under MPC without (``"plain"``) and with (``"stability"``) the stability terms.

    Returns:
        (metrics per run, their :class:`~mm_dyn.Trajectory`).
    """
    from ..optimal_control import (
        FramePositionCost,
        FrictionCost,
        MinNormalForceCost,
        MPCController,
        TorqueRegularization,
        VelocityRegularization,
        ZMPMarginCost,
    )
    from ..robot import load
    from ..simulation import simulate
    from .mpc import SETTINGS as MPC

    s = MPC_SETTINGS
    node = MPC["5.3"]
    robot = load(s["robot"])
    q0, v0 = robot.neutral(), np.zeros(robot.nv)
    goal = robot.end_effector_position(q0)[:2] + np.array([s["goal_ahead_m"], 0.0])
    t_final = s["t_final_quick_s"] if quick else s["t_final_s"]
    out, trajs = {}, {}
    for name in ("plain", "stability"):

        def running(stab=name == "stability"):
            costs = [
                FramePositionCost(goal, s["ee_weight"], axes="xy"),
                TorqueRegularization(s["torque_weight"]),
                VelocityRegularization(s["velocity_weight"]),
            ]
            if stab:
                costs += [
                    ZMPMarginCost(s["zmp_margin_m"], s["zmp_weight"]),
                    FrictionCost(s["friction_weight"], s["friction_margin"]),
                    MinNormalForceCost(s["min_normal_N"], s["min_normal_weight"]),
                ]
            return costs

        ctrl = MPCController(
            robot,
            running,
            lambda: [FramePositionCost(goal, s["ee_weight"], axes="xy")],
            horizon=node["horizon_s"],
            nodes=node["nodes"],
            iterations=MPC["mpc"]["iterations_per_period"],
            first_iterations=MPC["mpc"]["first_solve_iterations"],
            regularization=MPC["mpc"]["regularization"],
        )
        traj = simulate(robot, ctrl, q0, v0, t_final, s["dt_s"])
        util = traj.friction_utilisation.max(axis=1)
        margin = traj.tip_over_margin
        solves = 1e3 * np.array(ctrl.solve_times[1:])
        trajs[name] = traj
        out[name] = {
            "min_tip_over_margin_m": float(margin.min()),
            "tips": bool((margin < 0.0).any()),
            "max_friction_utilisation": float(util.max()),
            "share_beyond_friction": float(np.mean(util > 1.0)),
            "final_ee_error_m": float(np.linalg.norm(traj.ee_position[-1, :2] - goal)),
            "solve_ms_median": float(np.median(solves)),
        }
    return out, trajs


def mpc_figure(trajs: dict, out_dir):
    """Margin and utilisation over time of both closed-loop runs: the figure's path."""
    from ._report import pyplot, save_figure

    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    for name, traj in trajs.items():
        ax[0].plot(traj.t, 100 * np.maximum(traj.tip_over_margin, -50.0), label=name)
        ax[1].plot(traj.t, np.minimum(traj.friction_utilisation.max(axis=1), 5.0))
    ax[0].axhline(100 * MPC_SETTINGS["zmp_margin_m"], color="k", lw=0.8, ls="--")
    ax[1].axhline(1, color="k", lw=0.8, ls="--")
    for a in ax:
        a.set_xlabel("t [s]")
    ax[0].set_ylabel("tip-over margin [cm] (clipped at -50)")
    ax[1].set_ylabel("max friction utilisation [-] (clipped at 5)")
    ax[0].legend()
    ax[0].set_title(f"MPC reaching {MPC_SETTINGS['goal_ahead_m']:g} m ahead, planar_2dof, closed loop")
    return save_figure(fig, out_dir / "stability_mpc.png")


__all__ = ["MPC_SETTINGS", "mpc_figure", "mpc_runs"]
