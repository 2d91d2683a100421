"""The equivalent self-motion vector (ESMV) equations (23) and (27), as ERRATA writes them, and their integration.

On the planned coordinates q ∈ R^n (platform pose and arm joints: the kinematic
coordinates, or a subset of them) a task imposes f(q) = x_d(t) (m rows, Jacobian
J ∈ R^{m×n}) and the platform imposes G(q) q' = 0 (k rows: one for a differential
drive, none for an omnidirectional platform). With J_e = [J; G] ∈ R^{(m+k)×n} and a
basis Q_eᵀ ∈ R^{n×r} of its null space (r = n - m - k), the velocities that satisfy
both constraints are (Eq. 23)

.. math:: \\dot q = J_e^+ [u; 0] + Q_e^T c, \\qquad u = \\dot x_d + K_p (x_d - f(q))

(c: the self-motion vector; K_p: a small task-error feedback against drift, zero
on the exact path). The Euler-Lagrange equations of min ∫ ½ q'ᵀΣq' + β(q) dt
premultiplied by a basis Q ∈ R^{(n-m)×n} of the null space of J (Q Jᵀ = 0) give
the n - m linear equations (27) in [c'; λ_g']:

.. math::
    [Q \\Sigma Q_e^T \\;|\\; Q G^T] [\\dot c; \\dot\\lambda_g] =
    Q [\\nabla\\beta - \\Sigma((J_e^+)' [u; 0] + J_e^+ [u'; 0] + \\dot Q_e^T c) + H \\lambda_g],
    \\qquad H = (\\partial (G \\dot q)/\\partial q)^T - \\dot G^T

with u' = x_d'' + K_p (x_d' - J q').

Choices made here (the paper is silent):

- **Q** is orthonormal, from a complete QR factorisation of Jᵀ at every evaluation
  (it only premultiplies, so it need not be smooth).
- **Q_e** must be smooth in time because Q_e' enters. It is the projection
  Q_eᵀ(q) = N(q) P of a fixed orthonormal n×r matrix P, N = I - J_e⁺J_e, and P is
  re-anchored at the start of every integration step to the orthonormalised
  N(q_j) P_{j-1} (QR with a positive diagonal, c ← R c so that Q_eᵀ c, the
  self-motion velocity, is unchanged). The basis is thereby transported along
  the motion and never degenerates within a task. The free initial values
  [c; λ_g](t0) of a task (or shooting segment) refer to orth(N(q_start) P0), P0 the
  plan's first basis: it depends continuously on the start configuration alone,
  so the cost is a continuous function of the initial values and does not depend
  on the integrator.
- **Derivatives are analytic**: J' from Pinocchio's Jacobian time variation along
  q', G' = (dG/dφ) φ' with dG/dφ exact (G depends on the heading φ alone: it is
  a rotation of constant platform-frame rows), (J_e⁺)' = -J_e⁺ J_e' J_e⁺ +
  N J_e'ᵀ (J_e J_eᵀ)⁻¹ and N' = -(J_e⁺)' J_e - J_e⁺ J_e'. No finite difference enters.
- **Integration**: fixed-step classical Runge-Kutta (RK4) on the state
  [q; c; λ_g; ∫μV dt] (and the wheel angles when recording); a fixed step keeps
  the cost a smooth function of the initial values, which Powell's method needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from ..exceptions import InvalidArgumentError, JointNotFoundError, SimulationError, SingularConfigurationError
from ._kinematics import FrameKinematics
from .task import Task

#: J_e J_eᵀ with ‖·‖·‖(·)⁻¹‖ beyond this is treated as singular.
SINGULAR_LIMIT = 1e12
_posv = lapack.dposv
_potrs = lapack.dpotrs
_gesv = lapack.dgesv

#: Ways to solve (27) for [c'; λ_g'] (see :class:`TaskSystem`).
SOLVERS: tuple[str, ...] = ("kkt", "nullspace")


class PlanningModel:
    """The planned coordinates of a robot, the task map f(q), J(q), J', and the no-slip rows G(q), dG/dφ.

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator`.
        q0: Full initial configuration (n_robot,); coordinates that are not
            planned stay at their value here.
        joints: Names of the arm joints (kinematic coordinates other than the
            platform pose) that the planner moves; ``None``: all of them. The
            platform pose x, y, phi is always planned.
        frame: End-effector frame (default: the robot's).

    Attributes:
        n: Number of planned coordinates.
        k: Number of no-slip rows of G.
        planned: Positions of the planned coordinates in q_k, shape (n,).
        names: Their names.
    """

    def __init__(self, robot, q0: np.ndarray, joints=None, frame: str | None = None) -> None:
        self.robot = robot
        self.kin = FrameKinematics(robot, frame)
        kin_idx = self.kin.kinematic_indices
        names_k = [robot.coordinate_names[i] for i in kin_idx]
        if joints is None:
            planned = list(range(len(kin_idx)))
        else:
            if isinstance(joints, str):
                joints = [joints]
            planned = [0, 1, 2]
            for j in joints:
                if j not in names_k:
                    raise JointNotFoundError(j, names_k, "kinematic coordinate")
                p = names_k.index(j)
                if p not in planned:
                    planned.append(p)
            planned = [0, 1, 2, *sorted(planned[3:])]
        self.planned = np.array(planned, dtype=int)
        self.names = tuple(names_k[i] for i in self.planned)
        self.n = len(self.planned)
        self.phi = 2
        self.qk_template = np.asarray(q0, dtype=float)[kin_idx].copy()
        self._qk = self.qk_template.copy()
        self.k = int(robot.constraint.no_slip_base_rows(0.0).shape[0])
        self._ix: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}
        self._v = np.zeros(self.kin.n)

    def _index(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = tuple(int(r) for r in rows)
        if key not in self._ix:
            self._ix[key] = np.ix_(np.asarray(key, dtype=int), self.planned)
        return self._ix[key]

    def qk(self, q: np.ndarray) -> np.ndarray:
        """Kinematic coordinates q_k ∈ R^{n_k} of planned coordinates q (the others from q0)."""
        out = self.qk_template.copy()
        out[self.planned] = q
        return out

    def full_q(self, q: np.ndarray, wheels: np.ndarray | None = None) -> np.ndarray:
        """Full configuration (n_robot,) of planned coordinates q and wheel angles."""
        r = self.robot
        out = np.zeros(r.n)
        out[self.kin.kinematic_indices] = self.qk(q)
        if wheels is not None:
            out[r.wheel_indices] = wheels
        return out

    def full_qdot(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Full q' (n_robot,) with the wheel speeds that roll without slip (robot.complete_qdot)."""
        qk_dot = np.zeros(self.kin.n)
        qk_dot[self.planned] = qdot
        return self.robot.complete_qdot(self.full_q(q), qk_dot)

    def task_jacobian(self, q: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f(q) ∈ R^m [m], J(q) ∈ R^{m×n}) for the selected position rows."""
        self._qk[self.planned] = q
        p, J = self.kin.jacobian(self._qk)
        return p[rows], J[self._index(rows)]

    def task_jacobian_dot(self, q: np.ndarray, qdot: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """J'(q, q') ∈ R^{m×n} [m/s per unit q'] for the selected rows."""
        self._qk[self.planned] = q
        self._v[self.planned] = qdot
        return self.kin.jacobian_dot(self._qk, self._v)[self._index(rows)]

    def no_slip(self, phi: float) -> tuple[np.ndarray, np.ndarray]:
        """(G, dG/dφ), each ∈ R^{k×n}: G(q) q' = 0 on the planned coordinates (Eq. 5).

        G depends on the heading φ alone: its base block is R(φ) applied to constant
        platform-frame rows, so dG/dφ is the block at φ + π/2 with the φ column zeroed.
        """
        G = np.zeros((self.k, self.n))
        dG = np.zeros((self.k, self.n))
        if self.k:
            cons = self.robot.constraint
            G[:, :3] = cons.no_slip_base_rows(phi)
            dG[:, :3] = cons.no_slip_base_rows_derivative(phi)
        return G, dG


@dataclass
class Geometry:
    """Terms that depend on (t, q) only, shared by the stage and the basis re-anchoring.

    Attributes:
        t, q: Time [s] and planned coordinates.
        x: f(q) (m,) [m]; J: ∂f/∂q (m×n); G, dG: no-slip rows and dG/dφ (k×n).
        A: J_e = [J; G] ((m+k)×n); Ap: J_e⁺ = J_eᵀ (J_e J_eᵀ)⁻¹ (n×(m+k)); L: Cholesky
            factor of J_e J_eᵀ (upper).
        xd, vd, ad: x_d, x_d', x_d'' at t.
    """

    t: float
    q: np.ndarray
    x: np.ndarray
    J: np.ndarray
    G: np.ndarray
    dG: np.ndarray
    A: np.ndarray
    Ap: np.ndarray
    L: np.ndarray
    xd: np.ndarray
    vd: np.ndarray
    ad: np.ndarray

    def solve_AAt(self, b: np.ndarray) -> np.ndarray:
        """(J_e J_eᵀ)⁻¹ b from the Cholesky factor."""
        x, _ = _potrs(self.L, b)
        return x


@dataclass
class Stage:
    """Everything one evaluation of (23) and (27) produces.

    Attributes:
        qdot: q' (n,) (23).
        cdot: c' (r,) and ``lamdot``: λ_g' (k,), from (27).
        qddot: q'' (n,) implied by them.
        rate: μ V(q, q') [cost/s].
        beta: β(q).
        grad_beta: ∇β (n,).
        H: (∂(G q')/∂q)ᵀ - G'ᵀ (n×k).
        x: f(q) (m,); ``xd``: x_d(t).
    """

    qdot: np.ndarray
    cdot: np.ndarray
    lamdot: np.ndarray
    qddot: np.ndarray
    rate: float
    beta: float
    grad_beta: np.ndarray
    H: np.ndarray
    x: np.ndarray
    xd: np.ndarray


def orthonormal_columns(B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """B = P R with P orthonormal columns and diag(R) > 0 (a continuous QR); raises if B lost rank."""
    if B.shape[1] == 0:
        return B.copy(), np.zeros((0, 0))
    P, R = np.linalg.qr(B)
    s = np.sign(np.diag(R))
    s[s == 0] = 1.0
    P = P * s
    R = s[:, None] * R
    d = np.abs(np.diag(R))
    if d.min() < 1e-8 * max(1.0, d.max()):
        raise SingularConfigurationError(
            "the transported self-motion basis N(q) P", d.max() / max(d.min(), 1e-300), "the null space turned away"
        )
    return P, R


class TaskSystem:
    """(23) and (27) for one task on a :class:`PlanningModel`.

    Args:
        model: The planning model.
        task: The task.
        rows: Position rows of x_d (indices into x, y, z).
        gain: K_p [1/s] of the task-error feedback.
        solver: How (27) is solved: ``"kkt"`` (default) stacks its n - m rows with the
            m rows Jᵀ λ_e of (21a) into one n×n system [Σ Q_eᵀ | Gᵀ | Jᵀ] (the same
            [c'; λ_g'], no null-space basis Q needed); ``"nullspace"`` premultiplies by
            an orthonormal Q (complete QR of Jᵀ) as printed.
    """

    def __init__(self, model: PlanningModel, task: Task, rows, gain: float, solver: str = "kkt") -> None:
        if solver not in SOLVERS:
            raise InvalidArgumentError("solver", solver, f"one of {SOLVERS}")
        self.solver = solver
        self.model = model
        self.task = task
        self.rows = np.asarray(rows, dtype=int)
        self.m = len(self.rows)
        if task.m != self.m:
            raise InvalidArgumentError(
                "rows", tuple(self.rows), f"{task.m} position rows: the task's x_d(t) has {task.m} entries"
            )
        self.k = model.k
        self.n = model.n
        self.r = self.n - self.m - self.k
        if self.r < 0:
            raise InvalidArgumentError(
                "task",
                task.name or task,
                f"at most {self.n - self.k} task rows: {self.n} planned coordinates and {self.k} no-slip rows",
            )
        self.gain = float(gain)
        self.Sigma = task.sigma_matrix(self.n)
        self.cost = task.cost
        self.mu = task.mu
        self._has_beta = len(self.cost.costs) > 0
        self._eye = np.eye(self.n)
        self._zk = np.zeros(self.k)

    # -- pieces -------------------------------------------------------------------------------
    def geometry(self, t: float, q: np.ndarray) -> Geometry:
        """f(q), J, G, J_e, J_e⁺ (through a Cholesky factor of J_e J_eᵀ) and x_d, x_d', x_d'' at (t, q)."""
        model = self.model
        x, J = model.task_jacobian(q, self.rows)
        G, dG = model.no_slip(q[model.phi])
        if self.k:
            A = np.empty((self.m + self.k, self.n))
            A[: self.m] = J
            A[self.m :] = G
        else:
            A = J
        L, ApT, info = _posv(A @ A.T, A)
        d = np.abs(np.diag(L)) if info == 0 else None
        if d is None or not np.isfinite(ApT).all() or d.min() <= 0.0:
            raise SingularConfigurationError("J_e J_eᵀ (extended Jacobian)", math.inf, self._hint(t))
        cond = (d.max() / d.min()) ** 2  # a lower bound on cond(J_e J_eᵀ)
        if cond > SINGULAR_LIMIT:
            raise SingularConfigurationError("J_e J_eᵀ (extended Jacobian)", cond, self._hint(t))
        xd, vd, ad = self.task.reference(t)
        return Geometry(t, q, x, J, G, dG, A, ApT.T, L, xd, vd, ad)

    def _hint(self, t: float) -> str:
        return (
            f"at t = {t:.4g} s the end effector cannot follow x_d and the no-slip constraint at once "
            "(arm stretched or folded, or the task needs lateral platform motion)"
        )

    def basis(self, g: Geometry, P: np.ndarray) -> np.ndarray:
        """Q_eᵀ = N(q) P ∈ R^{n×r}."""
        return P - g.Ap @ (g.A @ P)

    def velocity(self, g: Geometry, c: np.ndarray, P: np.ndarray) -> np.ndarray:
        """q' = J_e⁺ [u; 0] + Q_eᵀ c (23) with u = x_d' + K_p (x_d - f)."""
        u = g.vd + self.gain * (g.xd - g.x)
        w = np.concatenate((u, self._zk))
        Pc = P @ c
        return g.Ap @ (w - g.A @ Pc) + Pc

    def stage(self, g: Geometry, c: np.ndarray, lam: np.ndarray, P: np.ndarray, euler_lagrange: bool = True) -> Stage:
        """Evaluate (23) and solve (27) for [c'; λ_g'] at a state, with basis field Q_eᵀ = N(q) P.

        With ``euler_lagrange=False`` only (23) is evaluated and c' = 0, λ_g' = 0
        (the zero-self-motion motion when c = 0: q' = J_e⁺ [u; 0]).
        """
        model, Kp = self.model, self.gain
        q = g.q
        A, Ap = g.A, g.Ap
        u = g.vd + Kp * (g.xd - g.x)
        w = np.concatenate((u, self._zk))
        Pc = P @ c
        res = w - A @ Pc
        qd = Ap @ res + Pc
        if not euler_lagrange:
            beta = self.cost.value(model.qk(q)) if self._has_beta else 0.0
            rate = self.mu * (0.5 * float(qd @ self.Sigma @ qd) + beta)
            z = np.zeros(self.r)
            zl = np.zeros(self.k)
            return Stage(qd, z, zl, np.full(self.n, np.nan), rate, beta, np.full(self.n, np.nan), None, g.x, g.xd)
        # derivatives along q'
        Jd = model.task_jacobian_dot(q, qd, self.rows)
        phid = qd[model.phi]
        if self.k:
            Ad = np.empty_like(A)
            Ad[: self.m] = Jd
            Ad[self.m :] = g.dG * phid
        else:
            Ad = Jd
        ud = g.ad + Kp * (g.vd - u)  # J q' = u exactly
        wd = np.concatenate((ud, self._zk))
        # (J_e⁺)' y = -J_e⁺ J_e' J_e⁺ y + N J_e'ᵀ (J_e J_eᵀ)⁻¹ y, N = I - J_e⁺ J_e
        y = Ad.T @ g.solve_AAt(res)
        apd_res = -Ap @ (Ad @ (Ap @ res)) + y - Ap @ (A @ y)
        a = apd_res + Ap @ (wd - Ad @ Pc)  # q'' = a + Q_eᵀ c'
        B = P - Ap @ (A @ P)  # Q_eᵀ = N P
        # H = (∂(G q')/∂q)ᵀ - G'ᵀ; G depends on φ only
        if self._has_beta:
            beta, grad_k = self.cost.value_and_gradient(model.qk(q))
            grad = grad_k[model.planned]
        else:
            beta, grad = 0.0, np.zeros(self.n)
        rhs = grad - self.Sigma @ a
        if self.k:
            H = -g.dG.T * phid
            H[model.phi] += g.dG @ qd
            rhs += H @ lam
        else:
            H = np.zeros((self.n, 0))
        SB = self.Sigma @ B
        if self.solver == "kkt":
            # (27) stacked with the m range-space rows, which only fix λ_e: the square system
            # [Σ Q_eᵀ | Gᵀ | Jᵀ] [c'; λ_g'; λ_e] = ∇β - Σ a + H λ_g, i.e. h = Jᵀ λ_e (21a).
            M = np.empty((self.n, self.n))
            M[:, : self.r] = SB
            M[:, self.r : self.r + self.k] = g.G.T
            M[:, self.r + self.k :] = g.J.T
            _, _, z, info = _gesv(M, rhs)
        else:
            # (27) literally: premultiplied by an orthonormal Q with Q Jᵀ = 0 (complete QR of Jᵀ).
            Q = np.linalg.qr(g.J.T, mode="complete")[0][:, self.m :].T
            _, _, z, info = _gesv(np.hstack((Q @ SB, Q @ g.G.T)), Q @ rhs)
        if info != 0 or not np.isfinite(z).all():
            raise SingularConfigurationError(
                "[Q Σ Q_eᵀ | Q Gᵀ] of Eq. (27)", math.inf, "Σ must be positive definite on the self-motions"
            )
        cd, ld = z[: self.r], z[self.r : self.r + self.k]
        qdd = a + B @ cd
        rate = self.mu * (0.5 * float(qd @ self.Sigma @ qd) + beta)
        return Stage(qd, cd, ld, qdd, rate, beta, grad, H, g.x, g.xd)

    def rhs(
        self, t: float, q: np.ndarray, c: np.ndarray, lam: np.ndarray, P: np.ndarray, euler_lagrange: bool = True
    ) -> Stage:
        """:meth:`stage` at (t, q, c, λ_g) with basis field N(q) P."""
        return self.stage(self.geometry(t, q), c, lam, P, euler_lagrange)


@dataclass
class TaskRun:
    """One task integrated by :func:`integrate_task`.

    Attributes:
        t: Sample times [s], shape (N,), from t0 to tf.
        q: Planned coordinates, shape (N, n).
        qdot: q', shape (N, n).
        c: Self-motion vector in the transported basis, shape (N, r).
        lambda_g: λ_g, shape (N, k).
        wheels: Wheel angles (N, n_w) [rad] (zeros when not recorded).
        rate: μV at the samples, shape (N,).
        beta: β at the samples, shape (N,).
        x: f(q) at the samples (N, m) [m]; ``xd``: x_d(t) (N, m).
        cost: μ ∫ V dt over the task (RK4 quadrature).
        q_final, c_final, lambda_final: The final state; ``P_final``: the basis at the end (n×r).
        steps: Number of RK4 steps.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    c: np.ndarray
    lambda_g: np.ndarray
    wheels: np.ndarray
    rate: np.ndarray
    beta: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    cost: float
    q_final: np.ndarray
    c_final: np.ndarray
    lambda_final: np.ndarray
    P_final: np.ndarray
    steps: int


def integrate_task(
    system: TaskSystem,
    q0: np.ndarray,
    c0: np.ndarray,
    lam0: np.ndarray,
    P0: np.ndarray,
    dt: float,
    *,
    t0: float | None = None,
    tf: float | None = None,
    record: bool = True,
    wheels0: np.ndarray | None = None,
    euler_lagrange: bool = True,
) -> TaskRun:
    """Integrate (23) and (27) over one task with RK4, re-anchoring the self-motion basis at every step.

    Args:
        system: The task's equations.
        q0: Start configuration (n,) (the previous task's final one).
        c0: Initial self-motion vector (r,) in the basis P0.
        lam0: Initial λ_g (k,).
        P0: Orthonormal basis (n×r) of null(J_e(q0)).
        dt: Largest step [s]; the interval is cut into ceil(duration/dt) equal steps.
        t0, tf: The interval [s] (default: the task's); a part of a task when it is
            shot in several segments.
        record: Keep the samples (otherwise only the cost and the final state).
        wheels0: Initial wheel angles [rad] (integrated from the rolling constraints when recording).
        euler_lagrange: ``False`` holds c and λ_g constant instead of integrating (27)
            (with c = 0: the zero-self-motion, pseudo-inverse motion).
    """
    task = system.task
    t_start = task.t0 if t0 is None else float(t0)
    t_end = task.tf if tf is None else float(tf)
    duration = t_end - t_start
    n_steps = max(1, math.ceil(duration / dt - 1e-9))
    h = duration / n_steps
    robot = system.model.robot
    cons = robot.constraint
    n_w = len(robot.wheel_indices)
    q, c, lam = np.array(q0, dtype=float), np.array(c0, dtype=float), np.array(lam0, dtype=float)
    wh = np.zeros(n_w) if wheels0 is None else np.array(wheels0, dtype=float)
    P = P0
    cost = 0.0
    N = n_steps + 1
    if record:
        T = t_start + h * np.arange(N)
        T[-1] = t_end
        Qs, QDs = np.empty((N, system.n)), np.empty((N, system.n))
        Cs, Ls = np.empty((N, system.r)), np.empty((N, system.k))
        Ws, Rs, Bs = np.empty((N, n_w)), np.empty(N), np.empty(N)
        Xs, XDs = np.empty((N, system.m)), np.empty((N, system.m))

    def wheel_rates(s: Stage, qq: np.ndarray) -> np.ndarray:
        return cons.wheel_rates(qq[2], s.qdot[:3]) if n_w else wh

    el = euler_lagrange
    t = t_start
    for i in range(n_steps + 1):
        g = system.geometry(t, q)
        if i > 0:
            P, R = orthonormal_columns(system.basis(g, P))
            c = R @ c
        if i == n_steps and not record:
            break
        s1 = system.stage(g, c, lam, P, el)
        if record:
            Qs[i], QDs[i], Cs[i], Ls[i], Ws[i] = q, s1.qdot, c, lam, wh
            Rs[i], Bs[i], Xs[i], XDs[i] = s1.rate, s1.beta, s1.x, s1.xd
        if i == n_steps:
            break
        h2 = 0.5 * h
        q2, c2, l2 = q + h2 * s1.qdot, c + h2 * s1.cdot, lam + h2 * s1.lamdot
        s2 = system.rhs(t + h2, q2, c2, l2, P, el)
        q3, c3, l3 = q + h2 * s2.qdot, c + h2 * s2.cdot, lam + h2 * s2.lamdot
        s3 = system.rhs(t + h2, q3, c3, l3, P, el)
        q4, c4, l4 = q + h * s3.qdot, c + h * s3.cdot, lam + h * s3.lamdot
        s4 = system.rhs(t + h, q4, c4, l4, P, el)
        if record and n_w:
            wh = wh + (h / 6) * (
                wheel_rates(s1, q) + 2 * wheel_rates(s2, q2) + 2 * wheel_rates(s3, q3) + wheel_rates(s4, q4)
            )
        q = q + (h / 6) * (s1.qdot + 2 * s2.qdot + 2 * s3.qdot + s4.qdot)
        c = c + (h / 6) * (s1.cdot + 2 * s2.cdot + 2 * s3.cdot + s4.cdot)
        lam = lam + (h / 6) * (s1.lamdot + 2 * s2.lamdot + 2 * s3.lamdot + s4.lamdot)
        cost += (h / 6) * (s1.rate + 2 * s2.rate + 2 * s3.rate + s4.rate)
        t = t_start + (i + 1) * h if i + 1 < n_steps else t_end
        if not (np.isfinite(q).all() and np.isfinite(c).all() and np.isfinite(lam).all() and np.isfinite(cost)):
            raise SimulationError(t, "the planned motion diverged (NaN or inf in q, c or λ_g)")
    if not record:
        empty = np.zeros((0,))
        return TaskRun(
            empty, empty, empty, empty, empty, empty, empty, empty, empty, empty, cost, q, c, lam, P, n_steps
        )
    return TaskRun(T, Qs, QDs, Cs, Ls, Ws, Rs, Bs, Xs, XDs, cost, q, c, lam, P, n_steps)


# Dormand-Prince 5(4) tableau (FSAL).
_DP_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_DP_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
_DP_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)

#: Largest |q'| (planned coordinates, [m/s] or [rad/s]) before a plan counts as diverged.
SPEED_LIMIT = 100.0


class _Packed:
    """y = [q; c; λ_g; ∫μV dt; wheel angles] and its derivative from a :class:`Stage`."""

    def __init__(self, system: TaskSystem, n_w: int, cons, record: bool) -> None:
        self.n, self.r, self.k = system.n, system.r, system.k
        self.i_c = self.n
        self.i_l = self.n + self.r
        self.i_v = self.i_l + self.k
        self.size = self.i_v + 1 + (n_w if record else 0)
        self.n_err = self.i_v + 1
        self.n_w = n_w if record else 0
        self.cons = cons

    def pack(self, q, c, lam, cost, wheels) -> np.ndarray:
        y = np.empty(self.size)
        y[: self.n] = q
        y[self.i_c : self.i_l] = c
        y[self.i_l : self.i_v] = lam
        y[self.i_v] = cost
        if self.n_w:
            y[self.i_v + 1 :] = wheels
        return y

    def deriv(self, s: Stage, q: np.ndarray) -> np.ndarray:
        d = np.empty(self.size)
        d[: self.n] = s.qdot
        d[self.i_c : self.i_l] = s.cdot
        d[self.i_l : self.i_v] = s.lamdot
        d[self.i_v] = s.rate
        if self.n_w:
            d[self.i_v + 1 :] = self.cons.wheel_rates(q[2], s.qdot[:3])
        return d


def integrate_task_adaptive(
    system: TaskSystem,
    q0: np.ndarray,
    c0: np.ndarray,
    lam0: np.ndarray,
    P0: np.ndarray,
    *,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    max_step: float = 0.1,
    t0: float | None = None,
    tf: float | None = None,
    record: bool = True,
    wheels0: np.ndarray | None = None,
    euler_lagrange: bool = True,
    cost_limit: float = math.inf,
    max_steps: int = 1000,
) -> TaskRun:
    """Integrate (23) and (27) over one task (or segment) with adaptive Dormand-Prince 5(4).

    The local error of [q; c; λ_g; ∫μV dt] is held below ``atol + rtol·|y|``, so the
    step shrinks where the Euler-Lagrange flow is fast (near singular
    configurations, stiff β) and grows where it is slow. The self-motion basis is
    re-anchored (P ← orth(N(q) P), c ← R c) after an accepted step when N(q) P has
    drifted from P by more than 0.05 (the first-same-as-last stage is then
    recomputed). Samples are the accepted steps.

    Args:
        system, q0, c0, lam0, P0: As :func:`integrate_task`.
        rtol, atol: Error tolerances (relative; absolute in [m], [rad], [m/s], cost).
        max_step: Largest step [s].
        t0, tf, record, wheels0, euler_lagrange: As :func:`integrate_task`.
        cost_limit: Stop with :class:`~mm_dyn.exceptions.SimulationError` once
            ∫μV dt exceeds it (a search does not need the rest of a hopeless plan).
        max_steps: Most accepted plus rejected steps.

    Raises:
        SingularConfigurationError: J_e lost rank on the way.
        SimulationError: divergence, too many steps, or ``cost_limit`` exceeded.
    """
    task = system.task
    t = task.t0 if t0 is None else float(t0)
    t_end = task.tf if tf is None else float(tf)
    robot = system.model.robot
    n_w = len(robot.wheel_indices)
    pk = _Packed(system, n_w, robot.constraint, record)
    wh = np.zeros(n_w) if wheels0 is None else np.array(wheels0, dtype=float)
    y = pk.pack(np.asarray(q0, float), np.asarray(c0, float), np.asarray(lam0, float), 0.0, wh)
    P = P0
    el = euler_lagrange
    n, i_c, i_l, i_v = pk.n, pk.i_c, pk.i_l, pk.i_v
    ne = pk.n_err

    def f(tt: float, yy: np.ndarray, g: Geometry | None = None) -> tuple[np.ndarray, Stage]:
        qq = yy[:n]
        st = system.stage(g if g is not None else system.geometry(tt, qq), yy[i_c:i_l], yy[i_l:i_v], P, el)
        return pk.deriv(st, qq), st

    samples: list[tuple] = []
    k1, s1 = f(t, y)
    duration = t_end - t
    h = min(max_step, 0.02 * duration, duration)
    steps = 0
    while True:
        if record:
            samples.append((t, y[:n].copy(), s1.qdot, y[i_c:i_l].copy(), y[i_l:i_v].copy(), y[i_v + 1 :].copy(), s1))
        if t >= t_end:
            break
        while True:
            steps += 1
            if steps > max_steps:
                raise SimulationError(t, f"more than {max_steps} steps: the planned motion is too fast to follow")
            h = min(h, t_end - t)
            if t + 1.01 * h >= t_end:
                h = t_end - t
            ks = [k1]
            try:
                for j in range(1, 7):
                    yj = y + h * sum(a * kk for a, kk in zip(_DP_A[j], ks, strict=False) if a != 0.0)
                    kj, sj = f(t + _DP_C[j] * h, yj)
                    ks.append(kj)
                ok = True
            except (SingularConfigurationError, FloatingPointError):
                ok = False
            if ok:
                y_new = yj  # row 7 of the tableau is the 5th-order solution (FSAL)
                err_vec = h * sum(e * kk[:ne] for e, kk in zip(_DP_E, ks, strict=True) if e != 0.0)
                scale = atol + rtol * np.maximum(np.abs(y[:ne]), np.abs(y_new[:ne]))
                err = float(np.sqrt(np.mean((err_vec / scale) ** 2)))
                if not np.isfinite(err):
                    ok = False
            if ok and err <= 1.0:
                break
            if not ok:
                h *= 0.25
            else:
                h *= max(0.2, 0.9 * err ** (-0.2))
            if h < 1e-10 * max(1.0, abs(t)):
                raise SimulationError(t, "the step size underflowed: the plan meets a singular configuration")
        t = t + h if t + h < t_end else t_end
        y = y_new
        if not np.isfinite(y).all() or np.abs(sj.qdot).max() > SPEED_LIMIT:
            raise SimulationError(t, "the planned motion diverged (NaN, inf or runaway speed)")
        if y[i_v] > cost_limit:
            raise SimulationError(t, f"the cost exceeded {cost_limit:.6g}")
        h_next = h * min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** (-0.2)))
        h = min(h_next, max_step)
        # re-anchor the self-motion basis when N(q) P has drifted from P
        g = system.geometry(t, y[:n])
        B = system.basis(g, P)
        if B.size and np.abs(B - P).max() > 0.05:
            P, R = orthonormal_columns(B)
            y[i_c:i_l] = R @ y[i_c:i_l]
            k1, s1 = f(t, y, g)
        else:
            k1, s1 = kj, sj
    # the basis at the end, for the next task or segment
    g = system.geometry(t_end, y[:n])
    P_end, R = orthonormal_columns(system.basis(g, P))
    c_end = R @ y[i_c:i_l]
    q_end, lam_end, cost = y[:n].copy(), y[i_l:i_v].copy(), float(y[i_v])
    if not record:
        e = np.zeros((0,))
        return TaskRun(e, e, e, e, e, e, e, e, e, e, cost, q_end, c_end, lam_end, P_end, steps)
    T = np.array([sm[0] for sm in samples])
    return TaskRun(
        T,
        np.array([sm[1] for sm in samples]),
        np.array([sm[2] for sm in samples]),
        np.array([sm[3] for sm in samples]).reshape(len(T), system.r),
        np.array([sm[4] for sm in samples]).reshape(len(T), system.k),
        np.array([sm[5] for sm in samples]).reshape(len(T), n_w if record else 0),
        np.array([sm[6].rate for sm in samples]),
        np.array([sm[6].beta for sm in samples]),
        np.array([sm[6].x for sm in samples]),
        np.array([sm[6].xd for sm in samples]),
        cost,
        q_end,
        c_end,
        lam_end,
        P_end,
        steps,
    )


__all__ = [
    "SINGULAR_LIMIT",
    "SOLVERS",
    "SPEED_LIMIT",
    "Geometry",
    "PlanningModel",
    "Stage",
    "TaskRun",
    "TaskSystem",
    "integrate_task",
    "integrate_task_adaptive",
    "orthonormal_columns",
]
