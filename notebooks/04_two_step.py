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
# # 4. Two-step feedback-linearizing decoupling (Section 5.3): full against partial-state
#
# The planar mobile manipulator of Fig. 2 has $n_v = 4$ reduced velocities (two wheel speeds, two arm joint
# speeds) and four outputs (59): the set point $p_s$ of the arm's *preferred configuration*, fixed in the
# platform frame at $(l_x, l_y)$, seen in the world, and the arm's end point in the platform frame,
#
# $$y = \begin{bmatrix} {}^wp_s \\ {}^pp_e\end{bmatrix}
#      = \begin{bmatrix} p_p + R(\varphi)\,[l_x, l_y]^T \\ \sigma_2(q_m)\end{bmatrix}\quad(55\text{-}59).$$
#
# **Step 1** (60-62): $\tau = S^{-1}(Ku - C)$ turns the reduced model $K\dot v = S\tau + C$ into $\dot v = u$ —
# *if* $K$ and $C$ are the plant's.
# **Step 2** (63-65, with the ERRATA fix): $\ddot y = M^*u + \dot M^*v$ with $M^* = \frac{\partial y}{\partial q}F$, and
#
# $$u = M^{*-1}\big[\Lambda w - \dot M^* v\big]\ \Rightarrow\ \ddot y = \Lambda w,\qquad
#   \Lambda w = \ddot y_d + \alpha_1(\dot y_d - \dot y) + \alpha_0(y_d - y).$$
#
# Given a world path $p_d(t)$ of the end effector, the set point follows it and the arm's target is (58) solved
# for ${}^pp_e$ at the actual platform pose, $r = R^T(\varphi)(p_d - p_p)$. The *partial-state* controllers use
# $K$, $C$ of the `"no_coupling"` or `"decoupled"` model in step 1, so the plant does not obey $\dot v = u$ and
# the interaction they neglect shows up as tracking error. The settings (sizes, speeds, gains) are those of
# `mm_dyn.experiments.two_step`, shortened to 4 s here.

# %%
# %matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import IFrame
import mm_dyn
from mm_dyn import viz
from mm_dyn.experiments import two_step
from mm_dyn.controllers import TwoStepController

robot = mm_dyn.load("planar_2dof")
geo = two_step.geometry(robot)
tasks = {task.name: task for task in two_step.make_tasks(robot, geo)}
lam = two_step.SETTINGS["lambda_1_per_s"]
print("set point (l_x, l_y) =", geo.set_point, "m;  preferred configuration theta1, theta2 =",
      np.round([geo.theta1, geo.theta2], 4), "rad")
for name, task in tasks.items():
    print(f"{name:14s} {task.description}")


# %%
def run(task, model, t_final=4.0, dt=two_step.SETTINGS["dt_s"]):  # the experiment's step, 4 ms
    ctrl = TwoStepController(robot, geo.set_point, alpha=(lam**2, 2*lam), Lambda=two_step.SETTINGS["Lambda"],
                             model=model, **task.controller_kwargs)
    traj = mm_dyn.simulate(robot, ctrl, task.q0, np.zeros(robot.nv), t_final, dt)
    error = np.linalg.norm(traj.ee_position[:, :2] - task.desired_ee(traj.t), axis=1)
    return traj, error

circle = tasks["circle"]
runs = {model: run(circle, model) for model in two_step.MODELS}
print(f"{'model':12s} {'RMS ee error [mm]':>18s} {'max [mm]':>10s} {'peak |tau| [N m]':>17s}")
for model, (traj, err) in runs.items():
    print(f"{model:12s} {1e3*np.sqrt(np.mean(err**2)):18.4g} {1e3*err.max():10.4g} {np.abs(traj.tau).max():17.4g}")

# %%
styles = {"full": "-", "no_coupling": "--", "decoupled": ":"}
fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(14, 4))
t = runs["full"][0].t
desired = circle.desired_ee(t)
ax1.plot(desired[:, 0], desired[:, 1], "k-", lw=4, alpha=0.25, label="desired")
for model, (traj, err) in runs.items():
    ax1.plot(traj.ee_position[:, 0], traj.ee_position[:, 1], styles[model], label=model)
    ax2.semilogy(t, np.maximum(err, 1e-16), styles[model], label=model)
ax1.plot(runs["full"][0].q[:, 0], runs["full"][0].q[:, 1], color="0.5", lw=1, label="platform (full)")
ax1.set_aspect("equal", adjustable="datalim"); ax1.set_xlabel("x [m]"); ax1.set_ylabel("y [m]")
ax1.legend(fontsize=8); ax1.set_title("circle task: end-effector paths")
ax2.set_xlabel("t [s]"); ax2.set_ylabel("|p_e - p_d| [m]"); ax2.legend(); ax2.set_title("end-effector error")
for j, name in enumerate(robot.input_names):
    ax3.plot(t, runs["full"][0].tau[:, j], label=name)
    ax3.plot(t, runs["decoupled"][0].tau[:, j], ":", color=f"C{j}")
ax3.set_xlabel("t [s]"); ax3.set_ylabel("tau [N m]"); ax3.legend(fontsize=8)
ax3.set_title("torques: full (solid), decoupled (dotted)")
for a in (ax1, ax2, ax3):
    a.grid(alpha=0.3)
fig.tight_layout()
plt.show()

# %% [markdown]
# With the full model, step 1 is exact, the outputs obey $\ddot e + \alpha_1\dot e + \alpha_0 e = 0$ from
# $e(0) = \dot e(0) = 0$ (the robot starts at rest on a reference that starts from rest), and the end-effector
# error stays at round-off. Each partial model leaves an error that grows with the speeds and accelerations
# the interaction terms carry. The third task of the paper drives the platform along world $y$ while the arm's
# end point oscillates along the platform's $x$ axis:

# %%
task = tasks["platform_line"]
fig, ax = plt.subplots(figsize=(6, 3.6))
for model in ("full", "decoupled"):
    traj, err = run(task, model)
    rms_mm = 1e3 * np.sqrt(np.mean(err**2))
    ax.semilogy(traj.t, np.maximum(err, 1e-16), styles[model], label=f"{model}: RMS {rms_mm:.3g} mm")
ax.set_xlabel("t [s]"); ax.set_ylabel("|p_e - p_d| [m]"); ax.grid(alpha=0.3); ax.legend()
ax.set_title("platform along y, arm oscillating")
fig.tight_layout()
plt.show()

# %%
traj = runs["full"][0]
page = viz.export_html(robot, traj, "two_step_circle.html", reference=circle.desired_ee(traj.t))
IFrame(str(page), width="100%", height=400)
