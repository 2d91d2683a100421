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
# # 5. Your robot: TIAGo and a UR5 on the omni platform
#
# mm-dyn builds the same full-state model from any URDF whose root link is the platform body: say which
# joints are the wheels (`DifferentialDrive` or `Omnidirectional`) and which frame is the end effector. This
# notebook loads PAL Robotics' TIAGo and composes Universal Robots' UR5 on the bundled omnidirectional platform,
# both from `example-robot-data`, simulates each under one of the library's controllers and animates the
# result in meshcat (`mm_dyn.viz`).

# %%
# %matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import IFrame
import mm_dyn
from mm_dyn import viz
from mm_dyn.controllers import (ComputedTorqueController, LinearizingDecouplingController, JointPosition, PlatformPoint,
                         Circle, Ramp, Stack, StraightLine)

path, dirs = mm_dyn.example_robot_data_urdf("tiago")
tiago = mm_dyn.load(path, platform=mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint"),
                    end_effector="arm_tool_link", package_dirs=dirs)
print(tiago.summary().splitlines()[0])
print("\n".join(tiago.summary().splitlines()[-4:]))

# %% [markdown]
# ## TIAGo under linearizing-decoupling control (Eq. 33-38)
#
# TIAGo's reduced velocity $v$ holds its 46 joint speeds (torso, arm, hand, head) and its two wheel speeds.
# Its outputs are chosen as in the paper's Section 4.2: a set point $p_s$ fixed in the platform 0.3 m ahead
# of the wheel axis (its world position $y_{1,2} = p_p + R_p(\varphi)\,{}^pc$), and every other joint angle.
# Each output is differentiated twice, $\ddot y = c^*(x) + M^*(x)\,\tau$ with $M^* = HFK^{-1}S$, and
#
# $$\tau = M^{*-1}\big(\Lambda w - c^* - a^*\big),\qquad a^* = \alpha_0 y + \alpha_1\dot y$$
#
# makes every output an independent linear system $\ddot y_i + \alpha_{i1}\dot y_i + \alpha_{i0}y_i = \lambda_iw_i$.
# With $w$ computed from a reference $y_d(t)$, the error $e = y - y_d$ obeys $\ddot e + \alpha_1\dot e + \alpha_0 e = 0$.
# Here the set point drives along a circle of 1 m radius while two arm joints ramp for 2 s.

# %%
joints = [n for n in tiago.reduced_velocity_names if n not in tiago.wheel_names]
outputs = [PlatformPoint((0.3, 0.0))] + [JointPosition(j) for j in joints]
q0 = tiago.neutral()
start = q0[[tiago.index(j) for j in joints]]
moving = {"arm_1_joint": 0.4, "arm_4_joint": 0.5}          # ramp rates [rad/s]
circle = Circle.through([0.3, 0.0], [0.3, 1.0], angular_speed=0.3)
ramps = [Ramp(s, moving.get(j, 0.0), 0.0, 2.0, name=j) for s, j in zip(start, joints)]   # hold the others
reference = Stack([circle] + ramps)
controller = LinearizingDecouplingController(tiago, outputs, reference=reference, alpha=(16.0, 8.0))
traj_tiago = mm_dyn.simulate(tiago, controller, q0, np.zeros(tiago.nv), t_final=3.0, dt=5e-3)
print(f"simulated {traj_tiago.t[-1]:.1f} s in {traj_tiago.wall_time:.2f} s;",
      "max |A q'| =", np.abs(traj_tiago.constraint_violation()).max())

# %%
y = np.array([controller.outputs.evaluate(q, qd).y for q, qd in zip(traj_tiago.q, traj_tiago.qdot)])
yd = np.array([reference.evaluate(t).position for t in traj_tiago.t])
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
ax1.plot(yd[:, 0], yd[:, 1], "k--", label="reference")
ax1.plot(y[:, 0], y[:, 1], label="set point $p_s$")
ax1.plot(traj_tiago.q[:, 0], traj_tiago.q[:, 1], label="platform origin")
ax1.plot(traj_tiago.ee_position[:, 0], traj_tiago.ee_position[:, 1], label="end effector")
ax1.set_aspect("equal"); ax1.set_xlabel("x [m]"); ax1.set_ylabel("y [m]"); ax1.legend(fontsize=8); ax1.grid(alpha=0.3)
for j in moving:
    k = 2 + joints.index(j)
    ax2.plot(traj_tiago.t, y[:, k], label=j)
    ax2.plot(traj_tiago.t, yd[:, k], "k--", lw=0.8)
ax2.set_xlabel("t [s]"); ax2.set_ylabel("joint angle [rad]"); ax2.legend(); ax2.grid(alpha=0.3)
fig.tight_layout()
plt.show()
print("largest output error at the end:", np.abs(y[-1] - yd[-1]).max())

# %% [markdown]
# ## Watching it
#
# `viz.Viewer(robot)` builds a meshcat scene from the URDF's visual geometry (here TIAGo's meshes);
# `animate` stores the trajectory as keyframes with the end-effector trace (red), the platform's path
# (yellow) and a reference (green). `export_html` writes all of it into one HTML file that plays offline in a
# browser (press *Open Controls → Animations → play*). `viz.Viewer(robot, open=True)` serves the same scene
# live instead.

# %%
page = viz.export_html(tiago, traj_tiago, "tiago_circle.html", reference=yd[:, :2])
print(page, f"{page.stat().st_size / 1e6:.1f} MB")
IFrame(str(page), width="100%", height=420)

# %% [markdown]
# ## A UR5 on the omnidirectional platform, under computed torque (Eq. 29-32)
#
# `mm_dyn.compose` bolts an arm URDF onto a platform URDF at a mount frame. The omni platform's reduced
# velocity $v = (\dot x, \dot y, \dot\varphi, \dot\theta)$ integrates to $q_r = (x, y, \varphi, \theta)$, so
# computed torque applies directly:
#
# $$S\tau = Ku - C,\qquad u = \ddot q_d - 2\Lambda\dot{\tilde q} - \Lambda^2\tilde q,\qquad \tilde q = q_r - q_d,$$
#
# and, the model being exact, every error coordinate follows
# $\tilde q(t) = \big(\tilde q_0 + (\dot{\tilde q}_0 + \lambda\tilde q_0)\,t\big)e^{-\lambda t}$ (32) while the
# reference is smooth. The robot starts at rest 0.1 m off a line it should already travel at 0.1 m/s sideways;
# the plot compares the simulated error with that closed form.

# %%
ur5_path, ur5_dirs = mm_dyn.example_robot_data_urdf("ur5")
omni_ur5 = mm_dyn.compose("omni_platform", ur5_path,
                          mm_dyn.Omnidirectional(["wheel1_joint", "wheel2_joint", "wheel3_joint"]),
                          "tool0", mount_frame="arm_mount", package_dirs=ur5_dirs)
print(omni_ur5.summary().splitlines()[0])
lam = 3.0
arm0 = np.array([0.0, -1.2, 1.5, -0.3, 1.57, 0.0])
ref_ur5 = Stack([StraightLine([0.0, 0.0], [0.3, 0.1]), Ramp(0.0, 0.3)]
                + [Ramp(a, r, 0.0, 2.0) for a, r in zip(arm0, [0.5, 0.3, -0.4, 0.0, 0.0, 0.0])])
ct = ComputedTorqueController(omni_ur5, ref_ur5, lam=lam)
q0 = omni_ur5.neutral()
q0[[omni_ur5.index(j) for j in omni_ur5.reduced_velocity_names[3:]]] = arm0
q0[1] = 0.1                                                     # start 0.1 m off the line
traj_ur5 = mm_dyn.simulate(omni_ur5, ct, q0, np.zeros(omni_ur5.nv), t_final=3.0, dt=2e-3)
err = np.array([ct.errors(t, q, v)[0] for t, q, v in zip(traj_ur5.t, traj_ur5.q, traj_ur5.v)])
e0, edot0 = err[0, 1], ct.errors(0.0, q0, np.zeros(omni_ur5.nv))[1][1]
closed_form = (e0 + (edot0 + lam * e0) * traj_ur5.t) * np.exp(-lam * traj_ur5.t)
fig, ax = plt.subplots(figsize=(5.5, 3.4))
ax.plot(traj_ur5.t, 1000 * err[:, 1], label="simulated y error")
ax.plot(traj_ur5.t, 1000 * closed_form, "k--", label="Eq. (32)")
ax.set_xlabel("t [s]"); ax.set_ylabel("y - y_d [mm]"); ax.legend(); ax.grid(alpha=0.3)
fig.tight_layout()
plt.show()
print("max |simulated - Eq. 32| =", np.abs(err[:, 1] - closed_form).max(), "m")

# %%
page = viz.export_html(omni_ur5, traj_ur5, "omni_ur5_line.html")
print(page, f"{page.stat().st_size / 1e6:.1f} MB")
IFrame(str(page), width="100%", height=420)
