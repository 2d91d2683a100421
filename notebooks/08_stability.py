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
