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
# # 3. Robust sliding-mode control of the omnidirectional mobile manipulator (Section 5.2)
#
# The plant is `omni_3dof_real` (Table 2: masses up to 30 % above the estimates, inertias +5 %, damping
# +30 %); the controllers believe in `omni_3dof` (Table 1). The omni platform's reduced velocity integrates,
# $v = \dot q_r$ with $q_r = (x, y, \varphi, \theta_1, \theta_2, \theta_3)$, and the reduced dynamics read
#
# $$K(q)\dot v + C_r(q, v)\,v + D_rv + g_r(q) = S\tau,\qquad C_r = F^T(M\dot F + CF),$$
#
# with $\dot K - 2C_r$ skew-symmetric (ERRATA). With $\tilde q = q_r - q_d$ and $\Lambda \succ 0$,
#
# $$s = \dot{\tilde q} + \Lambda\tilde q = v - v_r,\quad v_r = \dot q_d - \Lambda\tilde q\quad(40),\qquad
#   V = \tfrac12 s^TKs\quad(41),$$
#
# and the law (43)-(44) with the estimated model $\hat\cdot$,
#
# $$S\tau = \hat K\dot v_r + \hat C_rv_r + \hat D_rv_r + \hat g_r - k\circ\operatorname{sgn}(s),\qquad
#   k_i \ge \big|(\hat T - T)_i\big| + \eta_i\quad(45)$$
#
# gives $\dot V \le -\sum_i\eta_i|s_i|$ (46): $s$ reaches zero in finite time whatever the parameters are within
# their bounds. The controller computes the bound (45) at every call from the relative uncertainty of the
# inertial parameters and the damping (30 % here); a boundary layer $\operatorname{sat}(s/\Phi)$ replaces
# $\operatorname{sgn}(s)$ against chattering, and $s$ then stays within $|s_i| \lesssim \Phi_i$. The reference is
# the paper's: the platform's centre on a circle while it turns at 1 °/s, each arm joint on a ramp, started
# from rest; sizes, speeds and gains are those of `mm_dyn.experiments.sliding_mode` (run for 5 s here).
# Computed torque (Eq. 29-31) with the same wrong model is the comparison.

# %%
# %matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
import mm_dyn
from mm_dyn.experiments import sliding_mode
from mm_dyn.controllers import ComputedTorqueController, SlidingModeController

settings = sliding_mode.SETTINGS
plant, estimate = mm_dyn.load(settings["plant"]), mm_dyn.load(settings["controller_model"])
names = estimate.reduced_velocity_names
reference = sliding_mode.make_references()["circle"]     # circle + 1 deg/s heading + joint ramps, smooth start
print("q_r =", names)
print("circle:", settings["circle"], " arm ramps [rad/s]:", settings["arm_ramp_rad_per_s"])
q0 = estimate.neutral()
q0[estimate.independent_indices] = reference.position(0.0)
v0 = np.zeros(estimate.nv)                                # at rest on the reference
lam, dt = settings["lambda_1_per_s"], settings["dt_s"]
# eta_i, the uncertainty box and the boundary layer Phi_i = k_i(0) / (beta K_ii): inside |s_i| < Phi_i the law
# is a gain k_i / Phi_i on s_i, a bandwidth beta = 100 rad/s that the sampled loop (dt = 2 ms) follows
sm = sliding_mode.sliding_mode_settings(estimate, reference, q0)
phi = sm["boundary_layer"]
print("boundary layer Phi =", phi)
controllers = {
    "computed torque": ComputedTorqueController(estimate, reference, lam=lam),
    "sliding mode": SlidingModeController(estimate, reference, lam=lam, uncertainty=sm["uncertainty"],
                                          eta=sm["eta"], boundary_layer=phi),
}
runs = {name: mm_dyn.simulate(plant, ctrl, q0, v0, t_final=5.0, dt=dt) for name, ctrl in controllers.items()}
desired = reference.position(runs["sliding mode"].t)
errors = {name: traj.q[:, estimate.independent_indices] - desired for name, traj in runs.items()}
for name, e in errors.items():
    print(f"{name:16s} RMS platform error {1e3*np.sqrt(np.mean(np.sum(e[:, :2]**2, axis=1))):7.3f} mm,"
          f"  max arm joint error {np.abs(e[:, 3:]).max():.4f} rad,  peak |tau| {np.abs(runs[name].tau).max():.2f} N m")

# %%
t = runs["sliding mode"].t
fig, axes = plt.subplots(1, 3, figsize=(14, 4))
ax = axes[0]
ax.plot(desired[:, 0], desired[:, 1], "k-", lw=4, alpha=0.25, label="reference")
for name, traj in runs.items():
    ax.plot(traj.q[:, 0], traj.q[:, 1], label=name)
ax.set_aspect("equal", adjustable="datalim"); ax.set_xlabel("x [m]"); ax.set_ylabel("y [m]"); ax.legend()
ax.set_title("platform centre")
ax = axes[1]
for name, e in errors.items():
    ax.semilogy(t, np.linalg.norm(e[:, :2], axis=1), label=f"{name}: platform [m]")
    ax.semilogy(t, np.linalg.norm(e[:, 3:], axis=1), "--", label=f"{name}: arm joints [rad]")
ax.set_xlabel("t [s]"); ax.legend(fontsize=8); ax.set_title("tracking errors")
ax = axes[2]
smc = controllers["sliding mode"]
traj = runs["sliding mode"]
s = np.array([smc.sliding_surface(ti, q, v) for ti, q, v in zip(t, traj.q, traj.v)])
for j, n in enumerate(names):
    ax.plot(t, s[:, j] / phi[j], label=n)
ax.axhspan(-1, 1, color="0.9", label="boundary layer")
ax.set_xlabel("t [s]"); ax.set_ylabel("s_i / Phi_i"); ax.legend(fontsize=7); ax.set_title("sliding variables")
for a in axes:
    a.grid(alpha=0.3)
fig.tight_layout()
plt.show()

# %% [markdown]
# The gain the controller applies is the bound (45) evaluated along the run: it is largest where the arm
# accelerates and where gravity, whose 30 % mass error computed torque cannot see, is largest.

# %%
k = np.array([smc.gain_at(ti, q, v) for ti, q, v in zip(t[::10], traj.q[::10], traj.v[::10])])
fig, ax = plt.subplots(figsize=(6, 3.4))
for j, n in enumerate(names):
    ax.plot(t[::10], k[:, j], label=n)
ax.set_xlabel("t [s]"); ax.set_ylabel("k_i [N, N m]"); ax.set_title("switching gain from bound (45)")
ax.legend(fontsize=8); ax.grid(alpha=0.3)
fig.tight_layout()
plt.show()
