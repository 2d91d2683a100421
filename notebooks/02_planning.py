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
# # 2. Full-state motion planning: the double task of Section 5.1
#
# The end effector of `planar_2dof` must follow two straight paths in turn (Eq. 53),
#
# $$x_{d,1}(t) = \begin{bmatrix}0.707t + 0.889\\ 0.707t + 0.389\end{bmatrix}\ (0 \le t \le 3\,\mathrm{s}),\qquad
#   x_{d,2}(t) = \begin{bmatrix}(t - 3) + 3.01\\ 2.51\end{bmatrix}\ (3 \le t \le 6\,\mathrm{s}),$$
#
# while a static force $f = [0, 10]$ N acts on it during task 2. Over the kinematic coordinates
# $q = (x_p, y_p, \varphi, \theta_1, \theta_2)$ the planner minimises
#
# $$V_o = \sum_i \mu_i\int V_i(q,\dot q)\,dt,\qquad V_1 = \tfrac12\dot q^T\dot q,\quad
#   V_2 = \tfrac12\dot q^T\dot q + \tfrac12\tau_2^T\tau_2,\ \ \tau_2 = J^T(q)f\quad(16),$$
#
# subject to $f(q) = x_d(t)$ and the no-slip constraint $G(q)\dot q = 0$ (Eq. 5). Every admissible velocity is
#
# $$\dot q = J_e^+\begin{bmatrix}\dot x_d\\ 0\end{bmatrix} + Q_e^Tc,\qquad
#   J_e = \begin{bmatrix}J\\ G\end{bmatrix}\quad(6),$$
#
# with $Q_e$ a basis of the null space of $J_e$ and $c$ the self-motion. The Euler-Lagrange equations of the
# constrained problem, premultiplied by a null-space basis $Q$ of $J$ to remove the task multipliers, give
# $n - m$ linear equations for $[\dot c;\ \dot\lambda_g]$ (Eq. 27 as repaired in the ERRATA),
#
# $$\big[Q\Sigma Q_e^T \mid QG^T\big]\begin{bmatrix}\dot c\\ \dot\lambda_g\end{bmatrix} =
#   Q\Big[\nabla\beta - \Sigma\big(\dot J_e^+[\dot x_d; 0] + J_e^+[\ddot x_d; 0] + \dot Q_e^Tc\big) + H\lambda_g\Big],$$
#
# so that a plan is fixed by the free initial values $[c;\ \lambda_g](t_0)$ of each task (three numbers per
# task here: $n - m = 3$), each task starting at the previous task's final (*commutation*) configuration.
# The *initial solution* has zero self-motion; Powell's method searches the initial values that minimise
# $V_o$, here started from the arcs fitted through a coarse direct transcription and moving the segment end
# configurations. The settings (initial configuration, integrator, budgets) are those of
# `mm_dyn.experiments.planning`; this notebook spends a short search budget, `mm-dyn reproduce planning`
# the full one.

# %%
# %matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import IFrame
import mm_dyn
from mm_dyn import viz
from mm_dyn.experiments import planning
from mm_dyn.planning import TorqueNorm

robot = mm_dyn.load("planar_2dof")
planner = planning.make_planner(robot)
names = [robot.coordinate_names[i] for i in robot.kinematic_indices]
print("q0 =", {n: round(float(x), 4) for n, x in zip(names, planner.q0[robot.kinematic_indices])})
print("f(q0) =", robot.end_effector_position(planner.q0)[:2], " segments per task:", planner.segments)
print("free initial values:", planner.n_parameters)

# %%
from mm_dyn.planning import transcribe

# task 2's Euler-Lagrange flow is stiff (see the README): start from the arcs fitted through a
# coarse direct transcription and let Powell move the segment end configurations ("nodes")
coarse = transcribe(planner, intervals=planning.SETTINGS["start"]["intervals_per_task"])
print(f"coarse transcription: V_o = {coarse.cost:.4f} in {coarse.wall_time:.2f} s")
MAXFEV = 20                                            # plan evaluations of this short search
result = planner.optimize(start=coarse, coordinates="nodes", maxiter=1, maxfev=MAXFEV)
initial, final = result.initial_plan, result.plan
header = ["", "V_o", "task 1", "task 2", "max path error [m]", "max |A q'| [m/s]"]
print(f"{header[0]:18s} {header[1]:>9s} {header[2]:>9s} {header[3]:>9s} {header[4]:>19s} {header[5]:>17s}")
for label, plan in (("initial solution", initial), ("optimised", final)):
    print(f"{label:18s} {plan.total_cost:9.4f} {plan.task_costs[0]:9.4f} {plan.task_costs[1]:9.4f} "
          f"{plan.max_path_error:19.2e} {plan.max_no_slip_violation:17.2e}")
print(f"{result.evaluations} evaluations in {result.wall_time:.1f} s; V_o lowered by "
      f"{100 * (1 - result.final_cost / result.initial_cost):.1f} %")
commutation = final.commutation_configurations[0][robot.kinematic_indices]
print("commutation configuration (optimised):", {n: round(float(x), 4) for n, x in zip(names, commutation)})


# %% [markdown]
# Fig. 3 of the paper: the platform's path and the arm every 0.5 s, for the initial and the optimised plan;
# Fig. 4: the torque norm $\tfrac12\tau^T\tau$ with $\tau = J^T(q)f$ along the plan (the force acts in task 2;
# task 1 shows what it would cost there).

# %%
def snapshots(ax, plan, title):
    ts = np.linspace(planner.tasks[0].t0, planner.tasks[-1].tf, 300)
    xd = np.array([next(t for t in planner.tasks if t.t0 <= tt <= t.tf).reference(tt)[0] for tt in ts])
    ax.plot(xd[:, 0], xd[:, 1], "k--", lw=1, label="desired path")
    ax.plot(plan.ee_position[:, 0], plan.ee_position[:, 1], color="tab:red", label="end effector")
    ax.plot(plan.q[:, 0], plan.q[:, 1], color="tab:blue", label="platform centre")
    for tk in np.linspace(0.0, 6.0, 13):
        q = plan.q[int(np.argmin(np.abs(plan.t - tk)))]
        pts = np.array([robot.transform_frame_to_world(q, f)[:2, 3] for f in ("platform", "joint1", "joint2", "tool")])
        ax.plot(pts[1:, 0], pts[1:, 1], "-o", color="tab:orange", ms=2, lw=1.4)
        ax.plot(pts[:2, 0], pts[:2, 1], "-", color="0.5", lw=0.8)
    ax.set_title(f"{title}: V_o = {plan.total_cost:.3f}")
    ax.set_xlabel("x [m]"); ax.set_aspect("equal"); ax.grid(alpha=0.3)

fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
snapshots(axes[0], initial, "initial solution")
snapshots(axes[1], final, "optimised")
axes[0].set_ylabel("y [m]"); axes[0].legend(fontsize=8, loc="upper left")
torque = TorqueNorm(robot, planning.SETTINGS["force_N"])
for label, plan in (("initial solution", initial), ("optimised", final)):
    axes[2].plot(plan.t, [torque.value(q) for q in plan.q_kinematic], label=label)
axes[2].axvline(3.0, color="0.5", lw=0.8)
axes[2].set_xlabel("t [s]"); axes[2].set_ylabel("1/2 tau^T tau [N^2 m^2]"); axes[2].legend(); axes[2].grid(alpha=0.3)
axes[2].set_title("torque norm (Fig. 4)")
fig.tight_layout()
plt.show()

# %%
ts = np.linspace(0.0, 6.0, 121)
desired = np.array([next(t for t in planner.tasks if t.t0 <= tt <= t.tf).reference(tt)[0] for tt in ts])
page = viz.export_html(robot, final.to_trajectory(), "planning_optimised.html", reference=desired)
IFrame(str(page), width="100%", height=400)
