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
# # 1. Modelling a mobile manipulator: `planar_2dof`
#
# This notebook loads the bundled robot of the paper's Fig. 2 — a differential-drive platform carrying a
# planar two-link arm — and looks at every term of its full-state model: the kinematics, the inertia,
# Coriolis and gravity terms $M$, $C$, $g$, the wheel constraints $A(q)\,\dot q = 0$ and their null-space
# basis $F(q)$, the reduced dynamics $K\dot v = S\tau + C$, and what the *partial-state* variants, which
# neglect the platform–arm interaction, leave out.
#
# The configuration is $q = (x, y, \varphi, \theta_1, \theta_2, \theta_l, \theta_r) \in \mathbb{R}^7$: the
# platform pose, the arm joints, the wheel angles. $\dot q$ is Pinocchio's velocity, so every matrix below
# is taken with respect to $q$.

# %%
# %matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
import mm_dyn

np.set_printoptions(precision=4, suppress=True, linewidth=110)
robot = mm_dyn.load("planar_2dof")
print(robot.summary())
rng = np.random.default_rng(7)
q = robot.random_configuration(rng)
v = np.array([0.6, -0.8, 3.0, 2.0])      # reduced velocity: arm joint speeds, wheel speeds [rad/s]
qdot = robot.qdot(q, v)                  # q' = F(q) v
print("q  =", q)
print("q' =", qdot)

# %% [markdown]
# ## Kinematics (Eq. 1-4, 47)
#
# The end effector's world position is ${}^w x_e = f(q)$, from ${}^wT_e = {}^wT_p\,{}^pT_b\,{}^bT_e$. For this
# robot, with the arm mounted $d = 0.25$ m ahead of the wheel axis and links $l_1 = 0.5$ m, $l_2 = 0.3$ m,
#
# $$x_e = x + d\cos\varphi + l_1\cos(\varphi+\theta_1) + l_2\cos(\varphi+\theta_1+\theta_2),\qquad
#   y_e = y + d\sin\varphi + l_1\sin(\varphi+\theta_1) + l_2\sin(\varphi+\theta_1+\theta_2)\quad(47)$$
#
# and $\dot x_e = J(q)\,\dot q$ (4). mm-dyn computes both with Pinocchio from the URDF; the closed form and a
# central finite difference check them (the printed Eq. 48 has a sign error in its second row: see the
# ERRATA).

# %%
d, l1, l2 = 0.25, 0.5, 0.3

def f47(q):
    x, y, phi, t1, t2 = q[:5]
    return np.array([x + d*np.cos(phi) + l1*np.cos(phi+t1) + l2*np.cos(phi+t1+t2),
                     y + d*np.sin(phi) + l1*np.sin(phi+t1) + l2*np.sin(phi+t1+t2)])

p = robot.end_effector_position(q)
J = robot.position_jacobian(q, robot.end_effector)[:2]
eps = 1e-6
J_fd = np.column_stack([(f47(q + eps*e) - f47(q - eps*e)) / (2*eps) for e in np.eye(robot.n)])
print("x_e (Pinocchio) =", p[:2], "  Eq. 47:", f47(q))
print("max |J - J_fd| =", np.abs(J - J_fd).max())
print("J =")
print(J)

# %% [markdown]
# ## Dynamics (Eq. 7-9)
#
# The unconstrained tree obeys
#
# $$M(q)\ddot q + C(q,\dot q)\dot q + g(q) + D\dot q = E\tau + A^T(q)\lambda,$$
#
# with $M$ from the composite-rigid-body algorithm, $C$ Pinocchio's Coriolis matrix (chosen so that
# $\dot M - 2C$ is skew-symmetric), $g$ the gravity torques (zero here: the arm moves in a horizontal plane),
# $D$ the URDF's viscous damping, $E$ the selection of actuated coordinates and $A^T\lambda$ the wheels'
# constraint forces. Below: $M$ as a picture, and the skew-symmetry checked with $\dot M$ from a finite
# difference along $\dot q$.

# %%
M = robot.mass_matrix(q)
C = robot.coriolis_matrix(q, qdot)
g = robot.gravity(q)
Mdot = (robot.mass_matrix(q + eps*qdot) - robot.mass_matrix(q - eps*qdot)) / (2*eps)
N = Mdot - 2*C
print("g(q) =", g)
print("max |N + N^T| for N = M' - 2C:", np.abs(N + N.T).max(), "  (|M'| =", np.abs(Mdot).max(), ")")
names = [n.replace("_joint", "") for n in robot.coordinate_names]
fig, ax = plt.subplots(figsize=(5.5, 4.5))
im = ax.imshow(np.log10(np.abs(M) + 1e-6), cmap="viridis")
ax.set_xticks(range(robot.n), names, rotation=60, ha="right")
ax.set_yticks(range(robot.n), names)
ax.set_title("log10 |M(q)| (inertia matrix)")
fig.colorbar(im, ax=ax)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Wheel constraints and the null-space basis (Eq. 5, 10, 14-15)
#
# Each conventional wheel forbids slipping sideways and must roll without slipping forward, so
# $A(q)\,\dot q = 0$ has three rows for a differential drive (the paper's Eq. 14 keeps two; the full-state
# model keeps all three: see the ERRATA). The admissible velocities are $\dot q = F(q)\,v$ with the columns of
# $F$ spanning the null space of $A$; mm-dyn builds $F$ by coordinate partitioning, so that
# $v = \dot q_{\text{independent}}$ — here the arm joint speeds and the two wheel speeds — and
# $F[\text{independent}] = I$. Below: $AF = 0$, and $\dot F v$ against a finite difference.

# %%
A = robot.constraint_matrix(q)
F = robot.F(q)
print("A(q) =")
print(A)
print("F(q) =")
print(F)
print("max |A F| =", np.abs(A @ F).max())
print("reduced velocity v:", robot.reduced_velocity_names)
Fdot_fd = (robot.F(q + eps*qdot) - robot.F(q - eps*qdot)) / (2*eps)
print("max |F' v - finite difference| =", np.abs(robot.F_dot(q, v) @ v - Fdot_fd @ v).max())

# %% [markdown]
# ## The reduced (full-state) model (Eq. 11-13)
#
# With $\dot q = Fv$ and $\ddot q = F\dot v + \dot F v$, premultiplying the dynamics by $F^T$ removes the
# multipliers ($F^TA^T = 0$):
#
# $$K\dot v = S\tau + C,\qquad K = F^TMF,\quad S = F^TE,\quad C = -F^T\big(M\dot Fv + C\dot q + g + D\dot q\big),$$
#
# and $x = [q; v]$ evolves as $\dot x = a(x) + B(x)\tau$ with $a = [Fv;\ K^{-1}C]$, $B = [0;\ K^{-1}S]$.
# An independent check is the Lagrange-multiplier (KKT) form, which keeps $\lambda$:
#
# $$\begin{bmatrix} M & A^T \\ A & 0\end{bmatrix}\begin{bmatrix}\ddot q\\ -\lambda\end{bmatrix} =
#   \begin{bmatrix} E\tau - h \\ -\dot A\dot q\end{bmatrix},\qquad h = C\dot q + g + D\dot q;$$
#
# both must give the same $\ddot q$.

# %%
tau = np.array([1.0, -0.5, 2.0, 1.5])            # joint1, joint2, left wheel, right wheel [N m]
red = robot.reduced_dynamics(q, v)
vdot = red.forward(tau)
qddot_reduced = red.qddot(vdot)                   # F v' + F' v
E = np.zeros((robot.n, robot.nu)); E[robot.input_indices, np.arange(robot.nu)] = 1.0
h = robot.bias_forces(q, qdot)
Adot = (robot.constraint_matrix(q + eps*qdot) - robot.constraint_matrix(q - eps*qdot)) / (2*eps)
k = A.shape[0]
kkt = np.block([[M, A.T], [A, np.zeros((k, k))]])
qddot_kkt = np.linalg.solve(kkt, np.concatenate([E @ tau - h, -Adot @ qdot]))[:robot.n]
print("K =")
print(red.K)
print("S =")
print(red.S)
print("C =", red.C)
print("v' =", vdot)
print("max |q''(reduced) - q''(KKT)| =", np.abs(qddot_reduced - qddot_kkt).max())
print("eigenvalues of K (positive definite):", np.linalg.eigvalsh(red.K))

# %% [markdown]
# ## Full-state against partial-state terms (Eq. 8-9)
#
# Partitioned into platform coordinates $q_p = (x, y, \varphi, \theta_l, \theta_r)$ and arm coordinates
# $q_m = (\theta_1, \theta_2)$,
#
# $$M = \begin{bmatrix} M_p & D_p\\ D_m & M_m\end{bmatrix},\qquad
#   C\dot q = \begin{bmatrix} C_{p1} + C_{p2}\\ C_{m1} + C_{m2}\end{bmatrix}:$$
#
# $D_p = D_m^T$ is the inertial coupling and $C_{p2}$, $C_{m2}$ the velocity coupling. The variant
# `"no_coupling"` drops $D_p$, $D_m$, $C_{p2}$, $C_{m2}$; `"decoupled"` also computes the platform block as if
# it carried no arm. The coupling grows with the arm's speed: below, its size against the arm speed, then the
# same open-loop torques applied to the three models.

# %%
part = robot.partition(q, qdot)
print("D_p (platform <- arm inertia) =")
print(part.D_p)
print("C_p2 (velocity coupling on the platform) =", part.C_p2)
speeds = np.linspace(0.0, 4.0, 21)
coupling = []
for s in speeds:
    vs = np.array([s, -s, 3.0, 2.0])
    ps = robot.partition(q, robot.qdot(q, vs))
    coupling.append([np.abs(ps.C_p2).max(), np.abs(ps.C_m2).max()])
coupling = np.array(coupling)
fig, ax = plt.subplots(figsize=(5.5, 3.5))
ax.plot(speeds, coupling[:, 0], label=r"max $|C_{p2}|$ (arm on platform)")
ax.plot(speeds, coupling[:, 1], label=r"max $|C_{m2}|$ (platform on arm)")
ax.set_xlabel("arm joint speed |θ'| [rad/s]")
ax.set_ylabel("force / torque [N, N·m]")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
plt.show()
for model in mm_dyn.MODEL_VARIANTS:
    print(f"{model:12s} v' =", robot.forward_dynamics(q, v, tau, model=model))


# %%
def rk4(model, q0, v0, torque, t_final=2.0, dt=5e-3):
    """Integrate q' = F v, K v' = S tau + C of one model variant (fixed-step RK4)."""
    def f(t, q, v):
        return robot.qdot(q, v), robot.forward_dynamics(q, v, torque(t), model=model)
    qs, q, v = [q0], q0.copy(), v0.copy()
    for i in range(round(t_final / dt)):
        t = i * dt
        k1 = f(t, q, v)
        k2 = f(t + dt/2, q + dt/2*k1[0], v + dt/2*k1[1])
        k3 = f(t + dt/2, q + dt/2*k2[0], v + dt/2*k2[1])
        k4 = f(t + dt, q + dt*k3[0], v + dt*k3[1])
        q = q + dt/6*(k1[0] + 2*k2[0] + 2*k3[0] + k4[0])
        v = v + dt/6*(k1[1] + 2*k2[1] + 2*k3[1] + k4[1])
        qs.append(q)
    return np.array(qs)

def torque(t):                                   # swing the arm while driving forward
    return np.array([3.0*np.sin(2*t), 1.0*np.cos(2*t), 0.4, 0.3])

q0 = robot.neutral()
v0 = np.array([0.0, 0.0, 2.0, 2.0])
paths = {m: np.array([robot.end_effector_position(qi) for qi in rk4(m, q0, v0, torque)]) for m in mm_dyn.MODEL_VARIANTS}
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
for m, p in paths.items():
    ax1.plot(p[:, 0], p[:, 1], label=m)
ax1.set_aspect("equal"); ax1.set_xlabel("x [m]"); ax1.set_ylabel("y [m]"); ax1.legend(); ax1.grid(alpha=0.3)
ax1.set_title("end-effector path, same torques")
t = np.arange(len(paths["full"])) * 5e-3
for m in ("no_coupling", "decoupled"):
    ax2.plot(t, 1000*np.linalg.norm(paths[m] - paths["full"], axis=1), label=m)
ax2.set_xlabel("t [s]"); ax2.set_ylabel("distance to the full model [mm]"); ax2.legend(); ax2.grid(alpha=0.3)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Energy: the constraint forces do no work
#
# Without inputs and friction, $\dot E = \dot q^T(E\tau - D\dot q) = 0$ because $A\dot q = 0$ makes
# $\dot q^TA^T\lambda = 0$: the total energy $E = \tfrac12\dot q^TM\dot q + U(q)$ stays constant along a
# simulation of the reduced model. mm-dyn's `simulate` (RK4 at 1 ms) keeps it to round-off and truncation.

# %%
frictionless = robot.without_friction()
traj = mm_dyn.simulate(frictionless, None, q0, np.array([1.5, -2.0, 4.0, 1.0]), t_final=2.0, dt=1e-3)
energy = traj.energy()
fig, ax = plt.subplots(figsize=(5.5, 3.2))
ax.plot(traj.t, energy - energy[0])
ax.set_xlabel("t [s]"); ax.set_ylabel("E(t) - E(0) [J]"); ax.grid(alpha=0.3)
ax.set_title(f"energy drift (E(0) = {energy[0]:.3f} J)")
fig.tight_layout()
plt.show()
print("max |A(q) q'| along the run:", np.abs(traj.constraint_violation()).max())
