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
# # 6. Derivatives, trajectory optimisation and MPC
#
# The reduced dynamics K(q) v' = S(q) τ + C(q, v) of a wheeled mobile manipulator have analytic
# derivatives in mm-dyn (from Pinocchio's RNEA derivatives and the chain rule through the
# null-space basis F(q) of the wheel constraints). This notebook
#
# 1. checks ∂v'/∂q, ∂v'/∂v, ∂v'/∂τ against finite differences and linearises x' = f(x, τ);
# 2. optimises a torque trajectory that brings the end effector of `planar_2dof` to a goal 2 m
#    away under the URDF's torque bounds (Crocoddyl's box-FDDP), and replays it open loop;
# 3. closes the loop with model-predictive control along a circle.
#
# Crocoddyl comes with mm-dyn (`pip install crocoddyl` if it is missing).

# %%
import matplotlib.pyplot as plt
import numpy as np

import mm_dyn

robot = mm_dyn.load("planar_2dof")
rng = np.random.default_rng(0)
q, v, tau = robot.random_configuration(rng), rng.normal(size=robot.nv), rng.normal(size=robot.nu)
d = robot.forward_dynamics_derivatives(q, v, tau)


def central(f, x, h=1e-6):
    return np.array([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))]).T


for name, analytic, numeric in [
    ("dv'/dq", d.dvdot_dq, central(lambda x: robot.forward_dynamics(x, v, tau), q)),
    ("dv'/dv", d.dvdot_dv, central(lambda x: robot.forward_dynamics(q, x, tau), v)),
    ("dv'/dtau", d.dvdot_dtau, central(lambda x: robot.forward_dynamics(q, v, x), tau)),
]:
    print(f"{name:9s} relative difference to central differences: "
          f"{np.linalg.norm(analytic - numeric) / np.linalg.norm(numeric):.1e}")

A, B = robot.linearize(q, v, tau)
print("A:", A.shape, " B:", B.shape, " heading column of the q' rows (∂(F v)/∂phi):", np.round(A[: robot.n, 2], 3))

# %% [markdown]
# ## Reaching a goal 2 m away
#
# The wheel torques are bounded by 2.5 N·m here (the URDF says 100 N·m, which this motion never
# needs), so that the bounds bind. The running cost regularises torques and speeds, the terminal
# cost puts the end effector on the goal at rest.

# %%
from mm_dyn.optimal_control import (
    FramePositionCost,
    MPCController,
    ReplayController,
    TorqueRegularization,
    TrajectoryOptimizer,
    VelocityRegularization,
)

effort = np.array(robot.model.effortLimit)
effort[robot.wheel_indices] = 2.5
robot.model.effortLimit = effort

q0 = robot.neutral()
q0[robot.index("joint2")] = 1.0
v0 = np.zeros(robot.nv)
goal = robot.end_effector_position(q0) + np.array([2.0, 0.0, 0.0])

opt = TrajectoryOptimizer(
    robot,
    lambda: [TorqueRegularization(1e-2), VelocityRegularization(1e-3)],
    lambda: [FramePositionCost(goal, 1e4), VelocityRegularization(1e2)],
    horizon=3.0,
    nodes=30,
    integrator="rk4",
)
res = opt.solve(q0, v0, max_iterations=400)
print(f"converged: {res.converged} after {res.iterations} iterations ({res.solve_time:.1f} s), "
      f"final end-effector error {np.linalg.norm(res.trajectory.ee_position[-1] - goal):.1e} m")

replay = mm_dyn.simulate(robot, ReplayController(res), q0, v0, opt.horizon, 1e-3)
print(f"replayed open loop at 1 ms: final error {np.linalg.norm(replay.ee_position[-1] - goal):.1e} m, "
      f"largest wheel slip {np.abs(replay.constraint_violation()).max():.1e} m/s")

fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
ax[0].plot(replay.ee_position[:, 0], replay.ee_position[:, 1], label="end effector (replay)")
ax[0].plot(replay.q[:, 0], replay.q[:, 1], label="platform")
ax[0].plot(*goal[:2], "k*", ms=12, label="goal")
ax[0].set_aspect("equal", adjustable="datalim")
ax[0].set_xlabel("x [m]")
ax[0].set_ylabel("y [m]")
ax[0].legend()
for j, n in enumerate(robot.input_names):
    ax[1].step(res.trajectory.t[:-1], res.us[:, j], where="post", label=n)
ax[1].axhline(2.5, color="k", ls=":")
ax[1].axhline(-2.5, color="k", ls=":")
ax[1].set_xlabel("t [s]")
ax[1].set_ylabel("τ [N·m]")
ax[1].legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Model-predictive control along a circle
#
# Each 20 ms the controller re-solves a 1 s horizon (50 Euler nodes) from the measured state,
# warm-started from the previous solution, with one box-FDDP iteration. References are
# callables of time, evaluated at each node's time; here a circle of radius 0.5 m started
# from rest (`mm_dyn.controllers.SmoothStart`).

# %%
from mm_dyn.controllers import Circle, SmoothStart

robot = mm_dyn.load("planar_2dof")
p0 = robot.end_effector_position(q0)[:2]
circle = SmoothStart(Circle.through(p0, p0 + np.array([0.0, 0.5]), 0.5), 1.0)  # centre 0.5 m up, 0.5 rad/s


def costs(running=True):
    c = [FramePositionCost(lambda t: circle.position(t), 1e4, axes="xy")]
    return c + [TorqueRegularization(1e-3), VelocityRegularization(1e-3)] if running else c


mpc = MPCController(robot, costs, lambda: costs(False), horizon=1.0, nodes=50, iterations=1)
traj = mm_dyn.simulate(robot, mpc, q0, v0, 3.0, 4e-3)
err = np.linalg.norm(traj.ee_position[:, :2] - circle.position(traj.t), axis=1)
print(f"RMS end-effector error {np.sqrt(np.mean(err**2)):.1e} m, max {err.max():.1e} m; "
      f"median solve {1e3 * np.median(mpc.solve_times[1:]):.1f} ms wall, "
      f"{1e3 * np.median(mpc.solve_cpu_times[1:]):.1f} ms CPU")

fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
ax[0].semilogy(traj.t, np.maximum(err, 1e-9))
ax[0].set_xlabel("t [s]")
ax[0].set_ylabel("|end-effector error| [m]")
ax[1].hist(1e3 * np.array(mpc.solve_cpu_times[1:]), bins=30)
ax[1].set_xlabel("solve time per control step (CPU) [ms]")
fig.tight_layout()
plt.show()
