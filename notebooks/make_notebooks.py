"""Write the example notebooks of mm-dyn (unexecuted) with nbformat: ``python notebooks/make_notebooks.py``.

The notebooks are generated so that their JSON is valid and their code stays in
one reviewed place; ``tests/test_notebooks.py`` executes every one of them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent


def _cells(spec: list[tuple[str, str]]):
    out = []
    for kind, text in spec:
        text = text.strip("\n")
        out.append(new_markdown_cell(text) if kind == "md" else new_code_cell(text))
    return out


def notebook(spec: list[tuple[str, str]]) -> nbformat.NotebookNode:
    nb = new_notebook(cells=_cells(spec))
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    nb.metadata["language_info"] = {"name": "python"}
    return nb


MD, PY = "md", "py"

# ------------------------------------------------------------------------------------------------
MODELLING = [
    (
        MD,
        r"""
# 1. Modelling a mobile manipulator: `planar_2dof`

This notebook loads the bundled robot of the paper's Fig. 2 — a differential-drive platform carrying a
planar two-link arm — and looks at every term of its full-state model: the kinematics, the inertia,
Coriolis and gravity terms $M$, $C$, $g$, the wheel constraints $A(q)\,\dot q = 0$ and their null-space
basis $F(q)$, the reduced dynamics $K\dot v = S\tau + C$, and what the *partial-state* variants, which
neglect the platform–arm interaction, leave out.

The configuration is $q = (x, y, \varphi, \theta_1, \theta_2, \theta_l, \theta_r) \in \mathbb{R}^7$: the
platform pose, the arm joints, the wheel angles. $\dot q$ is Pinocchio's velocity, so every matrix below
is taken with respect to $q$.
""",
    ),
    (
        PY,
        """
%matplotlib inline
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
""",
    ),
    (
        MD,
        r"""
## Kinematics (Eq. 1-4, 47)

The end effector's world position is ${}^w x_e = f(q)$, from ${}^wT_e = {}^wT_p\,{}^pT_b\,{}^bT_e$. For this
robot, with the arm mounted $d = 0.25$ m ahead of the wheel axis and links $l_1 = 0.5$ m, $l_2 = 0.3$ m,

$$x_e = x + d\cos\varphi + l_1\cos(\varphi+\theta_1) + l_2\cos(\varphi+\theta_1+\theta_2),\qquad
  y_e = y + d\sin\varphi + l_1\sin(\varphi+\theta_1) + l_2\sin(\varphi+\theta_1+\theta_2)\quad(47)$$

and $\dot x_e = J(q)\,\dot q$ (4). mm-dyn computes both with Pinocchio from the URDF; the closed form and a
central finite difference check them (the printed Eq. 48 has a sign error in its second row: see the
ERRATA).
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
## Dynamics (Eq. 7-9)

The unconstrained tree obeys

$$M(q)\ddot q + C(q,\dot q)\dot q + g(q) + D\dot q = E\tau + A^T(q)\lambda,$$

with $M$ from the composite-rigid-body algorithm, $C$ Pinocchio's Coriolis matrix (chosen so that
$\dot M - 2C$ is skew-symmetric), $g$ the gravity torques (zero here: the arm moves in a horizontal plane),
$D$ the URDF's viscous damping, $E$ the selection of actuated coordinates and $A^T\lambda$ the wheels'
constraint forces. Below: $M$ as a picture, and the skew-symmetry checked with $\dot M$ from a finite
difference along $\dot q$.
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
## Wheel constraints and the null-space basis (Eq. 5, 10, 14-15)

Each conventional wheel forbids slipping sideways and must roll without slipping forward, so
$A(q)\,\dot q = 0$ has three rows for a differential drive (the paper's Eq. 14 keeps two; the full-state
model keeps all three: see the ERRATA). The admissible velocities are $\dot q = F(q)\,v$ with the columns of
$F$ spanning the null space of $A$; mm-dyn builds $F$ by coordinate partitioning, so that
$v = \dot q_{\text{independent}}$ — here the arm joint speeds and the two wheel speeds — and
$F[\text{independent}] = I$. Below: $AF = 0$, and $\dot F v$ against a finite difference.
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
## The reduced (full-state) model (Eq. 11-13)

With $\dot q = Fv$ and $\ddot q = F\dot v + \dot F v$, premultiplying the dynamics by $F^T$ removes the
multipliers ($F^TA^T = 0$):

$$K\dot v = S\tau + C,\qquad K = F^TMF,\quad S = F^TE,\quad C = -F^T\big(M\dot Fv + C\dot q + g + D\dot q\big),$$

and $x = [q; v]$ evolves as $\dot x = a(x) + B(x)\tau$ with $a = [Fv;\ K^{-1}C]$, $B = [0;\ K^{-1}S]$.
An independent check is the Lagrange-multiplier (KKT) form, which keeps $\lambda$:

$$\begin{bmatrix} M & A^T \\ A & 0\end{bmatrix}\begin{bmatrix}\ddot q\\ -\lambda\end{bmatrix} =
  \begin{bmatrix} E\tau - h \\ -\dot A\dot q\end{bmatrix},\qquad h = C\dot q + g + D\dot q;$$

both must give the same $\ddot q$.
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
## Full-state against partial-state terms (Eq. 8-9)

Partitioned into platform coordinates $q_p = (x, y, \varphi, \theta_l, \theta_r)$ and arm coordinates
$q_m = (\theta_1, \theta_2)$,

$$M = \begin{bmatrix} M_p & D_p\\ D_m & M_m\end{bmatrix},\qquad
  C\dot q = \begin{bmatrix} C_{p1} + C_{p2}\\ C_{m1} + C_{m2}\end{bmatrix}:$$

$D_p = D_m^T$ is the inertial coupling and $C_{p2}$, $C_{m2}$ the velocity coupling. The variant
`"no_coupling"` drops $D_p$, $D_m$, $C_{p2}$, $C_{m2}$; `"decoupled"` also computes the platform block as if
it carried no arm. The coupling grows with the arm's speed: below, its size against the arm speed, then the
same open-loop torques applied to the three models.
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        PY,
        """
def rk4(model, q0, v0, torque, t_final=2.0, dt=5e-3):
    \"\"\"Integrate q' = F v, K v' = S tau + C of one model variant (fixed-step RK4).\"\"\"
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
""",
    ),
    (
        MD,
        r"""
## Energy: the constraint forces do no work

Without inputs and friction, $\dot E = \dot q^T(E\tau - D\dot q) = 0$ because $A\dot q = 0$ makes
$\dot q^TA^T\lambda = 0$: the total energy $E = \tfrac12\dot q^TM\dot q + U(q)$ stays constant along a
simulation of the reduced model. mm-dyn's `simulate` (RK4 at 1 ms) keeps it to round-off and truncation.
""",
    ),
    (
        PY,
        """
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
""",
    ),
]

# ------------------------------------------------------------------------------------------------
YOUR_ROBOT = [
    (
        MD,
        r"""
# 5. Your robot: TIAGo and a UR5 on the omni platform

mm-dyn builds the same full-state model from any URDF whose root link is the platform body: say which
joints are the wheels (`DifferentialDrive` or `Omnidirectional`) and which frame is the end effector. This
notebook loads PAL Robotics' TIAGo and composes Universal Robots' UR5 on the bundled omnidirectional platform,
both from `example-robot-data`, simulates each under one of the library's controllers and animates the
result in meshcat (`mm_dyn.viz`).
""",
    ),
    (
        PY,
        """
%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import IFrame
import mm_dyn
from mm_dyn import viz
from controllers import (ComputedTorqueController, LinearizingDecouplingController, JointPosition, PlatformPoint,
                         Circle, Ramp, Stack, StraightLine)

path, dirs = mm_dyn.example_robot_data_urdf("tiago")
tiago = mm_dyn.load(path, platform=mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint"),
                    end_effector="arm_tool_link", package_dirs=dirs)
print(tiago.summary().splitlines()[0])
print("\\n".join(tiago.summary().splitlines()[-4:]))
""",
    ),
    (
        MD,
        r"""
## TIAGo under linearizing-decoupling control (Eq. 33-38)

TIAGo's reduced velocity $v$ holds its 46 joint speeds (torso, arm, hand, head) and its two wheel speeds.
Its outputs are chosen as in the paper's Section 4.2: a set point $p_s$ fixed in the platform 0.3 m ahead
of the wheel axis (its world position $y_{1,2} = p_p + R_p(\varphi)\,{}^pc$), and every other joint angle.
Each output is differentiated twice, $\ddot y = c^*(x) + M^*(x)\,\tau$ with $M^* = HFK^{-1}S$, and

$$\tau = M^{*-1}\big(\Lambda w - c^* - a^*\big),\qquad a^* = \alpha_0 y + \alpha_1\dot y$$

makes every output an independent linear system $\ddot y_i + \alpha_{i1}\dot y_i + \alpha_{i0}y_i = \lambda_iw_i$.
With $w$ computed from a reference $y_d(t)$, the error $e = y - y_d$ obeys $\ddot e + \alpha_1\dot e + \alpha_0 e = 0$.
Here the set point drives along a circle of 1 m radius while two arm joints ramp for 2 s.
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
## Watching it

`viz.Viewer(robot)` builds a meshcat scene from the URDF's visual geometry (here TIAGo's meshes);
`animate` stores the trajectory as keyframes with the end-effector trace (red), the platform's path
(yellow) and a reference (green). `export_html` writes all of it into one HTML file that plays offline in a
browser (press *Open Controls → Animations → play*). `viz.Viewer(robot, open=True)` serves the same scene
live instead.
""",
    ),
    (
        PY,
        """
page = viz.export_html(tiago, traj_tiago, "tiago_circle.html", reference=yd[:, :2])
print(page, f"{page.stat().st_size / 1e6:.1f} MB")
IFrame(str(page), width="100%", height=420)
""",
    ),
    (
        MD,
        r"""
## A UR5 on the omnidirectional platform, under computed torque (Eq. 29-32)

`mm_dyn.compose` bolts an arm URDF onto a platform URDF at a mount frame. The omni platform's reduced
velocity $v = (\dot x, \dot y, \dot\varphi, \dot\theta)$ integrates to $q_r = (x, y, \varphi, \theta)$, so
computed torque applies directly:

$$S\tau = Ku - C,\qquad u = \ddot q_d - 2\Lambda\dot{\tilde q} - \Lambda^2\tilde q,\qquad \tilde q = q_r - q_d,$$

and, the model being exact, every error coordinate follows
$\tilde q(t) = \big(\tilde q_0 + (\dot{\tilde q}_0 + \lambda\tilde q_0)\,t\big)e^{-\lambda t}$ (32) while the
reference is smooth. The robot starts at rest 0.1 m off a line it should already travel at 0.1 m/s sideways;
the plot compares the simulated error with that closed form.
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        PY,
        """
page = viz.export_html(omni_ur5, traj_ur5, "omni_ur5_line.html")
print(page, f"{page.stat().st_size / 1e6:.1f} MB")
IFrame(str(page), width="100%", height=420)
""",
    ),
]

# ------------------------------------------------------------------------------------------------
PLANNING = [
    (
        MD,
        r"""
# 2. Full-state motion planning: the double task of Section 5.1

The end effector of `planar_2dof` must follow two straight paths in turn (Eq. 53),

$$x_{d,1}(t) = \begin{bmatrix}0.707t + 0.889\\ 0.707t + 0.389\end{bmatrix}\ (0 \le t \le 3\,\mathrm{s}),\qquad
  x_{d,2}(t) = \begin{bmatrix}(t - 3) + 3.01\\ 2.51\end{bmatrix}\ (3 \le t \le 6\,\mathrm{s}),$$

while a static force $f = [0, 10]$ N acts on it during task 2. Over the kinematic coordinates
$q = (x_p, y_p, \varphi, \theta_1, \theta_2)$ the planner minimises

$$V_o = \sum_i \mu_i\int V_i(q,\dot q)\,dt,\qquad V_1 = \tfrac12\dot q^T\dot q,\quad
  V_2 = \tfrac12\dot q^T\dot q + \tfrac12\tau_2^T\tau_2,\ \ \tau_2 = J^T(q)f\quad(16),$$

subject to $f(q) = x_d(t)$ and the no-slip constraint $G(q)\dot q = 0$ (Eq. 5). Every admissible velocity is

$$\dot q = J_e^+\begin{bmatrix}\dot x_d\\ 0\end{bmatrix} + Q_e^Tc,\qquad
  J_e = \begin{bmatrix}J\\ G\end{bmatrix}\quad(6),$$

with $Q_e$ a basis of the null space of $J_e$ and $c$ the self-motion. The Euler-Lagrange equations of the
constrained problem, premultiplied by a null-space basis $Q$ of $J$ to remove the task multipliers, give
$n - m$ linear equations for $[\dot c;\ \dot\lambda_g]$ (Eq. 27 as repaired in the ERRATA),

$$\big[Q\Sigma Q_e^T \mid QG^T\big]\begin{bmatrix}\dot c\\ \dot\lambda_g\end{bmatrix} =
  Q\Big[\nabla\beta - \Sigma\big(\dot J_e^+[\dot x_d; 0] + J_e^+[\ddot x_d; 0] + \dot Q_e^Tc\big) + H\lambda_g\Big],$$

so that a plan is fixed by the free initial values $[c;\ \lambda_g](t_0)$ of each task (three numbers per
task here: $n - m = 3$), each task starting at the previous task's final (*commutation*) configuration.
The *initial solution* has zero self-motion; Powell's method searches the initial values that minimise
$V_o$, here started from the arcs fitted through a coarse direct transcription and moving the segment end
configurations. The settings (initial configuration, integrator, budgets) are those of
`mm_dyn.experiments.planning`; this notebook spends a short search budget, `mm-dyn reproduce planning`
the full one.
""",
    ),
    (
        PY,
        """
%matplotlib inline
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
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
Fig. 3 of the paper: the platform's path and the arm every 0.5 s, for the initial and the optimised plan;
Fig. 4: the torque norm $\tfrac12\tau^T\tau$ with $\tau = J^T(q)f$ along the plan (the force acts in task 2;
task 1 shows what it would cost there).
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        PY,
        """
ts = np.linspace(0.0, 6.0, 121)
desired = np.array([next(t for t in planner.tasks if t.t0 <= tt <= t.tf).reference(tt)[0] for tt in ts])
page = viz.export_html(robot, final.to_trajectory(), "planning_optimised.html", reference=desired)
IFrame(str(page), width="100%", height=400)
""",
    ),
]

# ------------------------------------------------------------------------------------------------
SLIDING_MODE = [
    (
        MD,
        r"""
# 3. Robust sliding-mode control of the omnidirectional mobile manipulator (Section 5.2)

The plant is `omni_3dof_real` (Table 2: masses up to 30 % above the estimates, inertias +5 %, damping
+30 %); the controllers believe in `omni_3dof` (Table 1). The omni platform's reduced velocity integrates,
$v = \dot q_r$ with $q_r = (x, y, \varphi, \theta_1, \theta_2, \theta_3)$, and the reduced dynamics read

$$K(q)\dot v + C_r(q, v)\,v + D_rv + g_r(q) = S\tau,\qquad C_r = F^T(M\dot F + CF),$$

with $\dot K - 2C_r$ skew-symmetric (ERRATA). With $\tilde q = q_r - q_d$ and $\Lambda \succ 0$,

$$s = \dot{\tilde q} + \Lambda\tilde q = v - v_r,\quad v_r = \dot q_d - \Lambda\tilde q\quad(40),\qquad
  V = \tfrac12 s^TKs\quad(41),$$

and the law (43)-(44) with the estimated model $\hat\cdot$,

$$S\tau = \hat K\dot v_r + \hat C_rv_r + \hat D_rv_r + \hat g_r - k\circ\operatorname{sgn}(s),\qquad
  k_i \ge \big|(\hat T - T)_i\big| + \eta_i\quad(45)$$

gives $\dot V \le -\sum_i\eta_i|s_i|$ (46): $s$ reaches zero in finite time whatever the parameters are within
their bounds. The controller computes the bound (45) at every call from the relative uncertainty of the
inertial parameters and the damping (30 % here); a boundary layer $\operatorname{sat}(s/\Phi)$ replaces
$\operatorname{sgn}(s)$ against chattering, and $s$ then stays within $|s_i| \lesssim \Phi_i$. The reference is
the paper's: the platform's centre on a circle while it turns at 1 °/s, each arm joint on a ramp, started
from rest; sizes, speeds and gains are those of `mm_dyn.experiments.sliding_mode` (run for 5 s here).
Computed torque (Eq. 29-31) with the same wrong model is the comparison.
""",
    ),
    (
        PY,
        """
%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
import mm_dyn
from mm_dyn.experiments import sliding_mode
from controllers import ComputedTorqueController, SlidingModeController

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
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
The gain the controller applies is the bound (45) evaluated along the run: it is largest where the arm
accelerates and where gravity, whose 30 % mass error computed torque cannot see, is largest.
""",
    ),
    (
        PY,
        """
k = np.array([smc.gain_at(ti, q, v) for ti, q, v in zip(t[::10], traj.q[::10], traj.v[::10])])
fig, ax = plt.subplots(figsize=(6, 3.4))
for j, n in enumerate(names):
    ax.plot(t[::10], k[:, j], label=n)
ax.set_xlabel("t [s]"); ax.set_ylabel("k_i [N, N m]"); ax.set_title("switching gain from bound (45)")
ax.legend(fontsize=8); ax.grid(alpha=0.3)
fig.tight_layout()
plt.show()
""",
    ),
]

# ------------------------------------------------------------------------------------------------
TWO_STEP = [
    (
        MD,
        r"""
# 4. Two-step feedback-linearizing decoupling (Section 5.3): full against partial-state

The planar mobile manipulator of Fig. 2 has $n_v = 4$ reduced velocities (two wheel speeds, two arm joint
speeds) and four outputs (59): the set point $p_s$ of the arm's *preferred configuration*, fixed in the
platform frame at $(l_x, l_y)$, seen in the world, and the arm's end point in the platform frame,

$$y = \begin{bmatrix} {}^wp_s \\ {}^pp_e\end{bmatrix}
     = \begin{bmatrix} p_p + R(\varphi)\,[l_x, l_y]^T \\ \sigma_2(q_m)\end{bmatrix}\quad(55\text{-}59).$$

**Step 1** (60-62): $\tau = S^{-1}(Ku - C)$ turns the reduced model $K\dot v = S\tau + C$ into $\dot v = u$ —
*if* $K$ and $C$ are the plant's.
**Step 2** (63-65, with the ERRATA fix): $\ddot y = M^*u + \dot M^*v$ with $M^* = \frac{\partial y}{\partial q}F$, and

$$u = M^{*-1}\big[\Lambda w - \dot M^* v\big]\ \Rightarrow\ \ddot y = \Lambda w,\qquad
  \Lambda w = \ddot y_d + \alpha_1(\dot y_d - \dot y) + \alpha_0(y_d - y).$$

Given a world path $p_d(t)$ of the end effector, the set point follows it and the arm's target is (58) solved
for ${}^pp_e$ at the actual platform pose, $r = R^T(\varphi)(p_d - p_p)$. The *partial-state* controllers use
$K$, $C$ of the `"no_coupling"` or `"decoupled"` model in step 1, so the plant does not obey $\dot v = u$ and
the interaction they neglect shows up as tracking error. The settings (sizes, speeds, gains) are those of
`mm_dyn.experiments.two_step`, shortened to 4 s here.
""",
    ),
    (
        PY,
        """
%matplotlib inline
import numpy as np
import matplotlib.pyplot as plt
from IPython.display import IFrame
import mm_dyn
from mm_dyn import viz
from mm_dyn.experiments import two_step
from controllers import TwoStepController

robot = mm_dyn.load("planar_2dof")
geo = two_step.geometry(robot)
tasks = {task.name: task for task in two_step.make_tasks(robot, geo)}
lam = two_step.SETTINGS["lambda_1_per_s"]
print("set point (l_x, l_y) =", geo.set_point, "m;  preferred configuration theta1, theta2 =",
      np.round([geo.theta1, geo.theta2], 4), "rad")
for name, task in tasks.items():
    print(f"{name:14s} {task.description}")
""",
    ),
    (
        PY,
        """
def run(task, model, t_final=4.0, dt=2e-3):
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
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        MD,
        r"""
With the full model, step 1 is exact, the outputs obey $\ddot e + \alpha_1\dot e + \alpha_0 e = 0$ from
$e(0) = \dot e(0) = 0$ (the robot starts at rest on a reference that starts from rest), and the end-effector
error stays at round-off. Each partial model leaves an error that grows with the speeds and accelerations
the interaction terms carry. The third task of the paper drives the platform along world $y$ while the arm's
end point oscillates along the platform's $x$ axis:
""",
    ),
    (
        PY,
        """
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
""",
    ),
    (
        PY,
        """
traj = runs["full"][0]
page = viz.export_html(robot, traj, "two_step_circle.html", reference=circle.desired_ee(traj.t))
IFrame(str(page), width="100%", height=400)
""",
    ),
]

NOTEBOOKS: dict[str, list[tuple[str, str]]] = {
    "01_modelling.ipynb": MODELLING,
    "02_planning.ipynb": PLANNING,
    "03_sliding_mode.ipynb": SLIDING_MODE,
    "04_two_step.ipynb": TWO_STEP,
    "05_your_robot.ipynb": YOUR_ROBOT,
}


def main(argv: list[str] | None = None) -> int:
    """Write the notebooks named in ``argv`` (default: all) beside this script."""
    names = argv or sorted(NOTEBOOKS)
    for name in names:
        nb = notebook(NOTEBOOKS[name])
        nbformat.validate(nb)
        nbformat.write(nb, HERE / name)
        print("wrote", HERE / name)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
