"""The equivalent self-motion vector (ESMV) equations (23) and (27), as ERRATA writes them.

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

from ..exceptions import InvalidArgumentError, JointNotFoundError, SingularConfigurationError
from ._kinematics import FrameKinematics, index_or_slice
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
        self.kin = FrameKinematics.shared(robot, frame)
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
        self._planned_ix = index_or_slice(self.planned)
        self._all_planned = len(planned) == len(kin_idx)  # planned = q_k, in order (0, 1, 2, then sorted)
        self.names = tuple(names_k[i] for i in self.planned)
        self.n = len(self.planned)
        self.phi = 2
        self.qk_template = np.asarray(q0, dtype=float)[kin_idx].copy()
        self._qk = self.qk_template.copy()
        # G_b(φ) = R(φ) G_b(0): the platform-frame rows, rotated by the heading (see no_slip)
        self._G_body = np.array(robot.constraint.no_slip_base_rows(0.0), dtype=float)
        self.k = int(self._G_body.shape[0])
        self._ix: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}
        self._v = np.zeros(self.kin.n)

    def _index(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = np.asarray(rows, dtype=np.int64).tobytes()  # cheap: this runs twice per right-hand side
        ix = self._ix.get(key)
        if ix is None:
            ix = self._ix[key] = np.ix_(np.frombuffer(key, dtype=np.int64).copy(), self.planned)
        return ix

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

    def _frame_jacobian_dot(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Pinocchio's 6×nv J'(q, q') of the frame, the coordinates that are not planned at rest."""
        qk = self._qk
        qk[self._planned_ix] = q
        if self._all_planned:
            return self.kin.frame_jacobian_dot(qk, qdot)
        self._v[self._planned_ix] = qdot
        return self.kin.frame_jacobian_dot(qk, self._v)

    def no_slip(self, phi: float) -> tuple[np.ndarray, np.ndarray]:
        """(G, dG/dφ), each ∈ R^{k×n}: G(q) q' = 0 on the planned coordinates (Eq. 5).

        G depends on the heading φ alone: its base block is R(φ) applied to constant
        platform-frame rows, so dG/dφ is the block at φ + π/2 with the φ column zeroed.
        """
        G = np.zeros((self.k, self.n))
        dG = np.zeros((self.k, self.n))
        if self.k:
            # the rows rotated in closed form (as PlatformConstraint.no_slip_base_rows does), with
            # scalar math: this runs at every right-hand side of the planner
            c, s = math.cos(phi), math.sin(phi)
            gx, gy = self._G_body[:, 0], self._G_body[:, 1]
            G[:, 0] = c * gx - s * gy
            G[:, 1] = s * gx + c * gy
            G[:, 2] = self._G_body[:, 2]
            dG[:, 0] = -s * gx - c * gy
            dG[:, 1] = c * gx - s * gy
        return G, dG


@dataclass(slots=True)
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


@dataclass(slots=True)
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
        basis: Q_eᵀ = N(q) P (n×r) the stage used (``None`` without the Euler-Lagrange equations).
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
    basis: np.ndarray | None = None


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
        # -- constants of the right-hand side, hoisted out of it ---------------------------------
        # Σ diagonal: Σ v is the elementwise product (what BLAS computes when the other terms are 0)
        diag = np.diag(self.Sigma).copy()
        self._sigma_diag = diag if np.array_equal(self.Sigma, np.diag(diag)) else None
        self._sigma_identity = self._sigma_diag is not None and bool(np.all(diag == 1.0))
        # where J (rows × planned columns) lies in the frame Jacobian on q_k, and J' in Pinocchio's
        # 6×nv one; slices where the indices are consecutive (no gather)
        rs, cs = index_or_slice(self.rows), index_or_slice(model.planned)
        self._xrows = rs
        self._jix = (rs, cs) if isinstance(rs, slice) and isinstance(cs, slice) else np.ix_(self.rows, model.planned)
        vcols = model.kin.kinematic_indices[model.planned]
        vs = index_or_slice(vcols)
        self._djix = (rs, vs) if isinstance(rs, slice) and isinstance(vs, slice) else np.ix_(self.rows, vcols)
        self._G_rows = [tuple(float(v) for v in row) for row in model._G_body]  # platform-frame rows (gx, gy, gφ)
        self._w = np.zeros(self.m + self.k)  # [u; 0] and [u'; 0] (the trailing k entries stay 0)
        self._wd = np.zeros(self.m + self.k)

    # -- pieces -------------------------------------------------------------------------------
    def geometry(self, t: float, q: np.ndarray) -> Geometry:
        """f(q), J, G, J_e, J_e⁺ (through a Cholesky factor of J_e J_eᵀ) and x_d, x_d', x_d'' at (t, q)."""
        model = self.model
        m, k, n = self.m, self.k, self.n
        qk = model._qk
        qk[model._planned_ix] = q
        p, Jk = model.kin.jacobian6(qk)
        x = p[self._xrows]
        if k:
            # J_e = [J; G] written in place; G(φ) = R(φ) G_b(0) and dG/dφ in scalar closed form
            A = np.zeros((m + k, n))
            A[:m] = Jk[self._jix]
            dG = np.zeros((k, n))
            phi = float(q[model.phi])
            c, s = math.cos(phi), math.sin(phi)
            for j, (gx, gy, gz) in enumerate(self._G_rows):
                A[m + j, 0] = c * gx - s * gy
                A[m + j, 1] = s * gx + c * gy
                A[m + j, 2] = gz
                dG[j, 0] = -s * gx - c * gy
                dG[j, 1] = c * gx - s * gy
            J, G = A[:m], A[m:]
        else:
            A = J = Jk[self._jix].copy()  # a C-ordered copy, as a gather gives (A Aᵀ below depends on the layout)
            G = dG = np.zeros((0, n))
        L, ApT, info = _posv(A @ A.T, A)
        # the Cholesky diagonal is positive when info == 0 (potrf stops at a NaN or non-positive pivot); a
        # finite, positive diagonal within the condition limit keeps J_e⁺ finite too
        if info == 0:
            d = L.diagonal().tolist()
            lo, hi = min(d), max(d)
        if info != 0 or not (lo > 0.0 and math.isfinite(hi)):
            raise SingularConfigurationError("J_e J_eᵀ (extended Jacobian)", math.inf, self._hint(t))
        ratio = hi / lo
        cond = ratio * ratio  # a lower bound on cond(J_e J_eᵀ)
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

    def _sigma(self, v: np.ndarray) -> np.ndarray:
        """Σ v (v: a vector, or a matrix of columns)."""
        if self._sigma_identity:
            return v
        if self._sigma_diag is not None:
            return (self._sigma_diag * v.T).T
        return self.Sigma @ v

    def stage(self, g: Geometry, c: np.ndarray, lam: np.ndarray, P: np.ndarray, euler_lagrange: bool = True) -> Stage:
        """Evaluate (23) and solve (27) for [c'; λ_g'] at a state, with basis field Q_eᵀ = N(q) P.

        With ``euler_lagrange=False`` only (23) is evaluated and c' = 0, λ_g' = 0
        (the zero-self-motion motion when c = 0: q' = J_e⁺ [u; 0]).
        """
        model, Kp = self.model, self.gain
        m, k, n, r = self.m, self.k, self.n, self.r
        q = g.q
        A, Ap = g.A, g.Ap
        # u = x_d' + K_p (x_d - f) and u' = x_d'' + K_p (x_d' - u), entry by entry as numpy would (m <= 3)
        w, wd = self._w, self._wd
        xl, xdl, vdl, adl = g.x.tolist(), g.xd.tolist(), g.vd.tolist(), g.ad.tolist()
        u = [vi + Kp * (xdi - xi) for vi, xdi, xi in zip(vdl, xdl, xl, strict=True)]
        w[:m] = u
        Pc = P @ c
        res = w - A @ Pc
        Ap_res = Ap @ res
        qd = Ap_res + Pc
        if not euler_lagrange:
            beta = self.cost.value(model.qk(q)) if self._has_beta else 0.0
            rate = self.mu * (0.5 * float(qd @ self.Sigma @ qd) + beta)
            z = np.zeros(r)
            zl = np.zeros(k)
            return Stage(qd, z, zl, np.full(n, np.nan), rate, beta, np.full(n, np.nan), None, g.x, g.xd)
        wd[:m] = [ai + Kp * (vi - ui) for ai, vi, ui in zip(adl, vdl, u, strict=True)]
        # derivatives along q'
        dJ = model._frame_jacobian_dot(q, qd)
        phid = float(qd[model.phi])
        if k:
            dG_rows = g.dG.tolist()  # dG/dφ has entries in the x, y columns only
            Ad = np.zeros((m + k, n))
            Ad[:m] = dJ[self._djix]
            for j, row in enumerate(dG_rows):
                Ad[m + j, 0] = row[0] * phid
                Ad[m + j, 1] = row[1] * phid
        else:
            Ad = dJ[self._djix]
        # (J_e⁺)' y = -J_e⁺ J_e' J_e⁺ y + N J_e'ᵀ (J_e J_eᵀ)⁻¹ y, N = I - J_e⁺ J_e
        y = Ad.T @ _potrs(g.L, res)[0]
        apd_res = (y - Ap @ (Ad @ Ap_res)) - Ap @ (A @ y)
        a = apd_res + Ap @ (wd - Ad @ Pc)  # q'' = a + Q_eᵀ c'
        B = P - Ap @ (A @ P)  # Q_eᵀ = N P
        if self._has_beta:
            beta, grad = self.cost._value_and_gradient(model._qk)
            if not model._all_planned:
                grad = grad[model.planned]
        else:
            beta, grad = 0.0, np.zeros(n)
        rhs = grad - self._sigma(a)
        if k:
            # H = (∂(G q')/∂q)ᵀ - G'ᵀ; G depends on φ only: -dGᵀ φ' plus dG q' in the φ row
            H = np.zeros((n, k), order="F")  # the layout of -dGᵀ φ' (H λ_g's rounding depends on it)
            for j, row in enumerate(dG_rows):
                H[0, j] = -row[0] * phid
                H[1, j] = -row[1] * phid
            H[model.phi] = g.dG @ qd
            rhs += H @ lam
        else:
            H = np.zeros((n, 0))
        SB = self._sigma(B)
        if self.solver == "kkt":
            # (27) stacked with the m range-space rows, which only fix λ_e: the square system
            # [Σ Q_eᵀ | Gᵀ | Jᵀ] [c'; λ_g'; λ_e] = ∇β - Σ a + H λ_g, i.e. h = Jᵀ λ_e (21a).
            _, _, z, info = _gesv(np.concatenate((SB, g.G.T, g.J.T), axis=1), rhs)
        else:
            # (27) literally: premultiplied by an orthonormal Q with Q Jᵀ = 0 (complete QR of Jᵀ).
            Q = np.linalg.qr(g.J.T, mode="complete")[0][:, m:].T
            _, _, z, info = _gesv(np.hstack((Q @ SB, Q @ g.G.T)), Q @ rhs)
        # a finite sum means finite entries; only a non-finite one needs the entries checked
        if info != 0 or (not math.isfinite(sum(z.tolist())) and not np.isfinite(z).all()):
            raise SingularConfigurationError(
                "[Q Σ Q_eᵀ | Q Gᵀ] of Eq. (27)", math.inf, "Σ must be positive definite on the self-motions"
            )
        cd, ld = z[:r], z[r : r + k]
        qdd = a + B @ cd
        quad = float(qd @ self.Sigma @ qd) if self._sigma_diag is None else float(self._sigma(qd) @ qd)
        rate = self.mu * (0.5 * quad + beta)
        return Stage(qd, cd, ld, qdd, rate, beta, grad, H, g.x, g.xd, B)

    def rhs(
        self, t: float, q: np.ndarray, c: np.ndarray, lam: np.ndarray, P: np.ndarray, euler_lagrange: bool = True
    ) -> Stage:
        """:meth:`stage` at (t, q, c, λ_g) with basis field N(q) P."""
        return self.stage(self.geometry(t, q), c, lam, P, euler_lagrange)


__all__ = ["SINGULAR_LIMIT", "SOLVERS", "Geometry", "PlanningModel", "Stage", "TaskSystem", "orthonormal_columns"]
