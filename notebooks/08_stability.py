# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 08 — Will it stay on its wheels? Ground forces, tip-over and slip
#
# `robot.ground_forces(q, v, tau)` gives, at any state, the floor's force on every contact:
# the normal load N_i, the tangential force along the wheel's rolling direction and its axle
# (for a mecanum wheel: along its roller's axis only), the zero-moment point, the support
# polygon, the signed tip-over margin, the force-angle measure and each wheel's friction
# utilisation |f_t| / (μ N). The tangential forces are the wheel constraints' multipliers;
# the normal forces balance the gravito-inertial wrench that the planar base absorbs.

# %%
import matplotlib.pyplot as plt
import numpy as np

import mm_dyn

robot = mm_dyn.load("mecanum_5dof")
q = robot.neutral()
q[robot.index("arm_joint2")] = 1.0  # the arm reaching forward
g = robot.ground_forces(q, np.zeros(robot.nv), vdot=np.zeros(robot.nv))
for name, n in zip(g.names, g.normal, strict=True):
    print(f"{name:26s} N = {n:7.2f} N")
print("ZMP", g.zmp.round(4), "margin", round(g.tip_over_margin, 4), "m, force-angle", round(g.force_angle_measure, 2))

# %% [markdown]
# ## Along a run
#
# Every `Trajectory` carries the series: `traj.zmp`, `traj.tip_over_margin`,
# `traj.friction_utilisation`, `traj.ground_forces`, and draws them with `traj.plot_stability()`.
# Here the robot drives backwards from rest under 2 N·m per wheel, the arm held forward.

# %%
from mm_dyn.experiments import stability

robot = stability.make_robot()  # 2 kg in the hand, μ = 0.6
q0, v0 = stability.initial_state(robot)
traj = mm_dyn.simulate(robot, stability.controller(robot, q0, -2.0), q0, v0, 0.4, 2e-3)
print("min margin", traj.tip_over_margin.min().round(4), "m; max utilisation", traj.friction_utilisation.max().round(2))
fig = traj.plot_stability(title="2 N·m per wheel, backwards")
plt.show()

# %% [markdown]
# ## The limit under each model
#
# `mm-dyn reproduce stability` sweeps the wheel torque until the robot slips or tips, with the
# full model and with the motion the `no_coupling` and `decoupled` models predict from the same
# inputs. Its quick form:

# %%
import tempfile
from pathlib import Path

out = Path(tempfile.mkdtemp())
metrics = stability.run(out, quick=True)

# %%
fig, ax = plt.subplots(figsize=(6, 3.5))
models = list(metrics["limits"])
for k, criterion in enumerate(("slips", "tips")):
    values = [abs(metrics["limits"][m][criterion]["limit_Nm"]) for m in models]
    ax.bar(np.arange(len(models)) + 0.38 * k, values, 0.36, label=f"until it {criterion[:-1]}s")
ax.set_xticks(np.arange(len(models)) + 0.19, models)
ax.set_ylabel("limit |T| per wheel [N·m]")
ax.legend()
plt.show()

# %% [markdown]
# ## Keeping it on its wheels: the stability terms in the optimisation
#
# `mm_dyn.optimal_control` has three cost terms that see the ground forces of a node (x, τ) and
# penalise each inequality g_i ≥ 0 by a one-sided quadratic barrier ½ w Σ min(g_i, 0)²: zero
# while it holds, so they leave a safe motion alone and push only where a node is unsafe.
#
# | term | inequality g_i ≥ 0 | weight w |
# | --- | --- | --- |
# | `ZMPMarginCost(margin, weight)` | distance of the ZMP inside each polygon edge, minus `margin` [m] | [1/m²] |
# | `FrictionCost(weight, margin)` | (1 - `margin`) μ_j N_j - \|f_t,j\| at each wheel [N] | [1/N²] |
# | `MinNormalForceCost(minimum, weight)` | N_j - `minimum` at each contact (no wheel lifts) [N] | [1/N²] |
#
# Their derivatives are analytic (the node's v' and ∂v'/∂(x, τ) that the action model computes
# anyway, and Pinocchio's RNEA derivatives of a free-flyer copy of the robot), computed only at
# the nodes where an inequality is active. The contacts must be bolted to the platform (robots
# without casters), and μ is the robot's `friction_coefficient`.
#
# `mm-dyn reproduce stability` optimises one task twice with `TrajectoryOptimizer` (box-FDDP,
# RK4 nodes): the same robot as above (without joint damping) takes its tool 0.5 m ahead in
# 0.7 s from rest, first with torque and velocity regularisation only ("plain"), then with
# `ZMPMarginCost` (3 cm) and `FrictionCost` (5 % reserve) added ("stability", warm-started from
# the plain optimum). Each optimum is simulated with the full model under FDDP's local policy
# τ = τ_k - K_k (x - x_k) (the plan's torques alone drift off it: the arm under gravity is
# open-loop unstable). `stability.optimisation` is that step of the experiment; here with its
# full settings (about 10 s; `stability.SETTINGS["quick"]["optimisation"]` holds the faster ones
# of `--quick`).

# %%
settings = {k: v for k, v in stability.SETTINGS.items() if k != "quick"}  # those of `mm-dyn reproduce stability`
s = settings["optimisation"]
print({k: s[k] for k in ("goal_ahead_m", "horizon_s", "nodes", "zmp_margin_m", "zmp_weight", "friction_weight")})
runs, trajs = stability.optimisation(settings)

print(f"{'run':10s} {'converged':>12s} {'min margin [cm]':>16s} {'max utilisation':>16s} {'tool error [mm]':>16s}")
for name, r in runs.items():
    conv = "yes" if r["converged"] else f"no ({r['iterations']} it.)"
    margin, util = r["simulated_min_tip_over_margin_m"], r["simulated_max_friction_utilisation"]
    verdict = "tips" if margin < 0 else ("slips" if util > 1 else "stays on its wheels")
    error = 1e3 * r["simulated_ee_error_m"]
    print(f"{name:10s} {conv:>12s} {100 * margin:16.2f} {util:16.3f} {error:16.1f}  {verdict}")
for name, traj in trajs.items():
    over = traj.friction_utilisation > 1
    slipping = [n for n, o in zip(traj.ground.names, over.T, strict=True) if o.any()]
    print(f"{name}: utilisation > 1 during {100 * over.any(axis=1).mean():.0f} % of the run, wheels {slipping}")

# %% [markdown]
# Both runs reach the goal within a few millimetres. Without the terms, the optimiser
# accelerates and brakes the platform harder than friction allows: the simulation rolls the
# wheels without slip (the wheel constraints), so its ground forces are those the motion needs,
# and at the start and end of the run they exceed μ N many times over: a real robot would slip.
# Its ZMP also comes closer to the front edge than the 3 cm margin. With the terms, the ZMP
# stays well inside the polygon and the utilisation at about 0.95 at most (the 5 % reserve). For each
# run: the ZMP path in the support polygon (platform frame), the tip-over margin (the 3 cm
# margin dashed) and each wheel's utilisation.

# %%
fig, axes = plt.subplots(2, 3, figsize=(13, 7.6))
for row, (name, traj) in zip(axes, trajs.items(), strict=True):
    traj.plot_stability(axes=row)
    row[0].set_title(name)
    row[1].axhline(100 * s["zmp_margin_m"], color="k", lw=0.8, ls="--")
fig.tight_layout()
plt.show()

# %% [markdown]
# The two runs side by side (the figure `stability_optimisation.png` of the experiment): the
# tip-over margin and the largest utilisation of any wheel over time, the required margin and
# the friction limit dashed.

# %%
fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
for name, traj in trajs.items():
    ax[0].plot(traj.t, 100 * traj.tip_over_margin, label=name)
    ax[1].plot(traj.t, np.minimum(traj.friction_utilisation.max(axis=1), 5.0), label=name)
ax[0].axhline(100 * s["zmp_margin_m"], color="k", lw=0.8, ls="--")
ax[1].axhline(1.0, color="k", lw=0.8, ls="--")
ax[0].set_xlabel("t [s]")
ax[1].set_xlabel("t [s]")
ax[0].set_ylabel("tip-over margin [cm]")
ax[1].set_ylabel("max friction utilisation [-] (clipped at 5)")
ax[0].legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# ## On your own robot
#
# Load it, set its friction coefficient (`robot.friction_coefficient = 0.6`, or a dict wheel
# name → μ), and add the terms to the running costs; a factory (a function returning fresh terms)
# gives every node its own. With `TrajectoryOptimizer`, as the experiment does:
#
# ```python
# opt = TrajectoryOptimizer(robot, running, terminal, horizon=0.7, nodes=20)  # box-FDDP, RK4 nodes
# res = opt.solve(q0, v0, max_iterations=300)
# plan = res.trajectory  # plan.tip_over_margin, plan.friction_utilisation, plan.plot_stability()
# ```
#
# `opt.solver.K` holds FDDP's feedback gains about the optimum, which the experiment's simulated
# runs use. The same factories go into `MPCController` for receding-horizon control: one τ per
# sampling instant, the ground terms evaluated at every node of each solve. (The experiment
# checks the terms with `TrajectoryOptimizer` and FDDP's policy only: choose the MPC's horizon,
# nodes and iterations for your task, and check its runs with `traj.plot_stability()`.) Below,
# the experiment's robot stands in for yours, with a minimum wheel load of 20 N added; the first
# MPC step from rest and its ground forces:

# %%
from mm_dyn.optimal_control import (
    FramePositionCost,
    FrictionCost,
    MinNormalForceCost,
    MPCController,
    TorqueRegularization,
    VelocityRegularization,
    ZMPMarginCost,
)

my_robot = stability.make_robot(friction=False)  # yours: mm_dyn.load(...), then .friction_coefficient = μ
q0, v0 = stability.initial_state(my_robot)
goal = my_robot.end_effector_position(q0) + np.array([0.5, 0.0, 0.0])


def running():
    return [
        TorqueRegularization(1e-2),
        VelocityRegularization(0.1),
        ZMPMarginCost(margin=0.03, weight=1e5),
        FrictionCost(weight=10.0, margin=0.05),
        MinNormalForceCost(minimum=20.0, weight=1.0),
    ]


def terminal():
    return [FramePositionCost(goal, 1e4), VelocityRegularization(1e2)]


mpc = MPCController(my_robot, running, terminal, horizon=0.7, nodes=20, integrator="rk4", first_iterations=50)
tau = mpc(0.0, q0, v0)  # the controller (t, q, v) -> τ that mm_dyn.simulate takes
g = my_robot.ground_forces(q0, v0, tau)
print(f"first solve {mpc.solve_times[0]:.2f} s; τ = {tau.round(2)} N·m")
print(
    f"margin {100 * g.tip_over_margin:.1f} cm, max utilisation {g.max_utilisation:.2f}, "
    f"min wheel load {g.min_normal:.1f} N"
)
