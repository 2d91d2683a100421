"""Several runs of one shooting segment integrated together, on one step sequence.

:meth:`~mm_dyn.planning.node_coordinates.NodeCoordinates.linearize` differences the end
configuration and the cost of a segment over B slightly different runs ("members": the
reference and its perturbed initial values or start configurations). Integrated one by
one, every run pays NumPy's per-call overhead on its own small matrices (n ≲ 10), and
each picks its own steps, so a difference also carries the step-size selector's jitter.
Here the members advance together:

- every NumPy operation of (23) and (27) acts on the stack of the B members' matrices
  at once (Pinocchio is still called member by member: f(q), J, J' and β's gradient);
- one Dormand-Prince 5(4) step sequence serves them all: a step is accepted when every
  member's local error is within tolerance, so a difference of two members is the
  difference of one smooth discrete flow (internal numerical differentiation,
  H. G. Bock, 1981), not of two runs whose steps differ.

The equations are those of :meth:`~mm_dyn.planning.esmv.TaskSystem.stage` with the
``"kkt"`` solver, written for a stack; the tests hold the two to each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidArgumentError, ShapeError, SimulationError, SingularConfigurationError
from .esmv import SINGULAR_LIMIT, TaskSystem, orthonormal_columns
from .integration import _DP_A, _DP_C, _DP_E, SPEED_LIMIT, _accepted_step, _next_step

# Dormand-Prince 5(4) (integration's tableau): each stage's coefficients as an array, for the
# stacked combinations Σ a_i k_i
_DP_ROWS = (None, *(np.array(a) for a in _DP_A[1:]))
_DP_ERR = np.array(_DP_E)


@dataclass
class EnsembleRun:
    """The end of B runs of one segment, integrated by :func:`integrate_ensemble`.

    Attributes:
        q_final: End configurations, shape (B, n).
        cost: μ ∫ V dt of each run, shape (B,).
        steps: Accepted plus rejected steps (shared by all members).
    """

    q_final: np.ndarray
    cost: np.ndarray
    steps: int


@dataclass
class _Geometry:
    """The stacked terms of (t, Q) (see :class:`~mm_dyn.planning.esmv.Geometry`), B members."""

    t: float
    Q: np.ndarray  # (B, n)
    X: np.ndarray  # f(q), (B, m)
    A: np.ndarray  # J_e = [J; G], (B, m+k, n)
    dG: np.ndarray  # dG/dφ, (B, k, n)
    Ap: np.ndarray  # J_e⁺, (B, n, m+k)
    W_inv: np.ndarray  # (J_e J_eᵀ)⁻¹, (B, m+k, m+k)
    xd: np.ndarray
    vd: np.ndarray
    ad: np.ndarray
    jacobians: list  # each member's FrameKinematics.last_jacobian()


def _column(M: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The stacked matrix-vector product M_b v_b: (B, p, q) and (B, q) → (B, p)."""
    return (M @ v[..., None])[..., 0]


class _Stacked:
    """(23) and (27) of a :class:`~mm_dyn.planning.esmv.TaskSystem` ("kkt" solver) on a stack of states."""

    def __init__(self, system: TaskSystem) -> None:
        self.system = system
        self.model = system.model

    def sigma(self, V: np.ndarray) -> np.ndarray:
        """Σ v for each member: V of shape (B, n) or (B, n, r) (TaskSystem._sigma on a stack)."""
        s = self.system
        if s._sigma_identity:
            return V
        if s._sigma_diag is not None:
            return s._sigma_diag[:, None] * V if V.ndim == 3 else s._sigma_diag * V
        return s.Sigma @ V if V.ndim == 3 else V @ s.Sigma.T

    def geometry(self, t: float, Q: np.ndarray) -> _Geometry:
        s, model = self.system, self.model
        m, k, n = s.m, s.k, s.n
        B = Q.shape[0]
        A = np.zeros((B, m + k, n))
        X = np.empty((B, m))
        qk, kin = model._qk, model.kin
        jacobians = []
        for b in range(B):
            qk[model._planned_ix] = Q[b]
            p, Jk = kin.jacobian6(qk)
            X[b] = p[s._xrows]
            A[b, :m] = Jk[s._jix]
            jacobians.append(kin.last_jacobian())
        dG = np.zeros((B, k, n))
        if k:
            # G(φ) = R(φ) G_b(0) and dG/dφ (see PlanningModel.no_slip), for every member's heading
            phi = Q[:, model.phi]
            c, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
            gx, gy, gz = model._G_body[:, 0], model._G_body[:, 1], model._G_body[:, 2]
            A[:, m:, 0] = c * gx - sn * gy
            A[:, m:, 1] = sn * gx + c * gy
            A[:, m:, 2] = gz
            dG[:, :, 0] = -sn * gx - c * gy
            dG[:, :, 1] = c * gx - sn * gy
        At = A.transpose(0, 2, 1)
        AAt = A @ At
        try:
            L = np.linalg.cholesky(AAt)
        except np.linalg.LinAlgError:
            L = None
        if L is not None:
            d = np.diagonal(L, axis1=1, axis2=2)
            lo, hi = d.min(axis=1), d.max(axis=1)
        if L is None or not (np.all(lo > 0.0) and np.isfinite(hi).all()):
            raise SingularConfigurationError("J_e J_eᵀ (extended Jacobian)", math.inf, s._hint(t))
        cond = float(((hi / lo) ** 2).max())  # a lower bound on cond(J_e J_eᵀ), as TaskSystem.geometry's
        if cond > SINGULAR_LIMIT:
            raise SingularConfigurationError("J_e J_eᵀ (extended Jacobian)", cond, s._hint(t))
        W_inv = np.linalg.inv(AAt)
        xd, vd, ad = s.task.reference(t)
        return _Geometry(t, Q, X, A, dG, At @ W_inv, W_inv, xd, vd, ad, jacobians)

    def basis(self, g: _Geometry, P: np.ndarray) -> np.ndarray:
        """Q_eᵀ = N(q) P for each member, (B, n, r)."""
        return P - g.Ap @ (g.A @ P)

    def stage(
        self, g: _Geometry, C: np.ndarray, Lam: np.ndarray, P: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q', c', λ_g', μV, Q_eᵀ) of every member: (B, n), (B, r), (B, k), (B,), (B, n, r)."""
        s, model = self.system, self.model
        m, k, n, r = s.m, s.k, s.n, s.r
        Kp = s.gain
        Q, A, Ap = g.Q, g.A, g.Ap
        B = Q.shape[0]
        U = g.vd + Kp * (g.xd - g.X)  # u = x_d' + K_p (x_d - f)
        W = np.zeros((B, m + k))
        W[:, :m] = U
        Wd = np.zeros((B, m + k))
        Wd[:, :m] = g.ad + Kp * (g.vd - U)  # u' = x_d'' + K_p (x_d' - u)
        Pc = _column(P, C)
        res = W - _column(A, Pc)
        Ap_res = _column(Ap, res)
        qd = Ap_res + Pc  # (23)
        # J' along q' and β, ∇β: Pinocchio, member by member (the frame kinematics cache the Jacobian of q)
        Ad = np.zeros((B, m + k, n))
        grad = np.zeros((B, n))
        beta = np.zeros(B)
        cost = s.cost if s._has_beta else None
        kin = model.kin
        for b in range(B):
            Ad[b, :m] = model._frame_jacobian_dot(Q[b], qd[b])[s._djix]  # leaves model._qk at q_b
            if cost is not None:
                kin.recall(g.jacobians[b])  # a cost on the same frame (TorqueNorm) reuses J(q_b)
                beta[b], gb = cost._value_and_gradient(model._qk)
                grad[b] = gb if model._all_planned else gb[model.planned]
        if k:
            phid = qd[:, model.phi][:, None]
            Ad[:, m:, 0] = g.dG[:, :, 0] * phid
            Ad[:, m:, 1] = g.dG[:, :, 1] * phid
        # (J_e⁺)' y = -J_e⁺ J_e' J_e⁺ y + N J_e'ᵀ (J_e J_eᵀ)⁻¹ y
        Adt = Ad.transpose(0, 2, 1)
        y = _column(Adt, _column(g.W_inv, res))
        a = (y - _column(Ap, _column(Ad, Ap_res))) - _column(Ap, _column(A, y)) + _column(Ap, Wd - _column(Ad, Pc))
        Bq = self.basis(g, P)
        rhs = grad - self.sigma(a)
        G = A[:, m:]
        if k:
            # H = (∂(G q')/∂q)ᵀ - G'ᵀ: -dGᵀ φ' in the x, y rows plus dG q' in the φ row
            H = np.zeros((B, n, k))
            H[:, 0, :] = -g.dG[:, :, 0] * phid
            H[:, 1, :] = -g.dG[:, :, 1] * phid
            H[:, model.phi, :] = _column(g.dG, qd)
            rhs = rhs + _column(H, Lam)
        # (27) stacked with the m range-space rows: [Σ Q_eᵀ | Gᵀ | Jᵀ] [c'; λ_g'; λ_e] = ∇β - Σ a + H λ_g
        KKT = np.concatenate((self.sigma(Bq), G.transpose(0, 2, 1), A[:, :m].transpose(0, 2, 1)), axis=2)
        try:
            z = np.linalg.solve(KKT, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            z = None
        if z is None or not np.isfinite(z).all():
            raise SingularConfigurationError(
                "[Q Σ Q_eᵀ | Q Gᵀ] of Eq. (27)", math.inf, "Σ must be positive definite on the self-motions"
            )
        quad = np.einsum("bi,bi->b", self.sigma(qd), qd)
        rate = s.mu * (0.5 * quad + beta)
        return qd, z[:, :r], z[:, r : r + k], rate, Bq


def integrate_ensemble(
    system: TaskSystem,
    Q0: np.ndarray,
    C0: np.ndarray,
    L0: np.ndarray,
    P0: np.ndarray,
    *,
    t0: float,
    tf: float,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    max_step: float = 0.1,
    max_steps: int = 1000,
) -> EnsembleRun:
    """Integrate (23) and (27) from B initial states at once, on one adaptive Dormand-Prince step sequence.

    Each member is what :func:`~mm_dyn.planning.integration.integrate_task_adaptive`
    integrates, with its own basis P; all bases are re-anchored together, once N(q) P
    has drifted by more than 0.05 in any member. A step is accepted when the RMS error
    of every member's [q; c; λ_g; ∫μV dt] is within ``atol + rtol·|y|``, and the next
    step follows the largest of them.

    Args:
        system: The segment's task equations (solver ``"kkt"``).
        Q0: Start configurations (B, n).
        C0: Initial self-motion vectors (B, r), each in its member's basis.
        L0: Initial λ_g (B, k).
        P0: Orthonormal bases (B, n, r) of null(J_e) at the starts.
        t0, tf: The interval [s].
        rtol, atol, max_step, max_steps: As :func:`~mm_dyn.planning.integration.integrate_task_adaptive`.

    Raises:
        ShapeError: arrays of other shapes; InvalidArgumentError: the solver is not ``"kkt"``,
            or tf ≤ t0.
        SingularConfigurationError: J_e lost rank on the way.
        SimulationError: divergence (of any member) or too many steps.
    """
    if system.solver != "kkt":
        raise InvalidArgumentError("solver", system.solver, '"kkt" (the ensemble solves the stacked (27) that way)')
    if not float(tf) > float(t0):
        raise InvalidArgumentError("tf", tf, f"a time after t0 = {t0} s")
    st = _Stacked(system)
    n, r, k = system.n, system.r, system.k
    i_c, i_l, i_v = n, n + r, n + r + k
    size = i_v + 1
    Q0 = np.asarray(Q0, dtype=float)
    if Q0.ndim != 2 or Q0.shape[1] != n or Q0.shape[0] == 0:
        raise ShapeError("Q0", ("B", n), Q0.shape, "one start configuration per member, B >= 1")
    B = Q0.shape[0]
    C0, L0, P = np.asarray(C0, dtype=float), np.asarray(L0, dtype=float), np.array(P0, dtype=float)
    for name, a, shape in (("C0", C0, (B, r)), ("L0", L0, (B, k)), ("P0", P, (B, n, r))):
        if a.shape != shape:
            raise ShapeError(name, shape, a.shape, f"one per member of Q0 ({B})")
    Y = np.empty((B, size))
    Y[:, :n] = Q0
    Y[:, i_c:i_l] = C0
    Y[:, i_l:i_v] = L0
    Y[:, i_v] = 0.0
    K = np.empty((7, B, size))  # k_1 ... k_7 of a step, each stacked over the members
    last: list[_Geometry | None] = [None]

    def f(tt: float, YY: np.ndarray, j: int, g: _Geometry | None = None) -> tuple[np.ndarray, np.ndarray]:
        g = g if g is not None else st.geometry(tt, YY[:, :n])
        last[0] = g
        qd, cd, ld, rate, Bq = st.stage(g, YY[:, i_c:i_l], YY[:, i_l:i_v], P)
        Kj = K[j]
        Kj[:, :n] = qd
        Kj[:, i_c:i_l] = cd
        Kj[:, i_l:i_v] = ld
        Kj[:, i_v] = rate
        return qd, Bq

    t, t_end = float(t0), float(tf)
    qd, Bq = f(t, Y, 0)
    duration = t_end - t
    h = min(max_step, 0.02 * duration, duration)
    steps = 0

    def stages(h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        for j in range(1, 7):
            Yj = Y + h * (_DP_ROWS[j] @ K[:j].reshape(j, -1)).reshape(B, size)
            qd, Bq = f(t + _DP_C[j] * h, Yj, j)
        return Yj, qd, Bq

    def error(h: float, trial: tuple[np.ndarray, np.ndarray, np.ndarray]) -> float:
        E = h * (_DP_ERR @ K.reshape(7, -1)).reshape(B, size)  # the embedded error estimate
        scale = atol + rtol * np.maximum(np.abs(Y), np.abs(trial[0]))
        return float(np.sqrt(np.mean((E / scale) ** 2, axis=1)).max())

    while t < t_end:
        h, err, steps, (Yj, qd, Bq) = _accepted_step(stages, error, h, t, t_end, steps, max_steps)
        t = t + h if t + h < t_end else t_end
        Y = Yj  # row 7 of the tableau is the 5th-order solution (FSAL)
        if not np.isfinite(Y).all() or np.abs(qd).max() > SPEED_LIMIT:
            raise SimulationError(t, "the planned motion diverged (NaN, inf or runaway speed)")
        h = _next_step(h, err, max_step)
        # re-anchor the bases once N(q) P has drifted from P by more than 0.05 in any member, and then in
        # all of them: every member's discrete flow changes its basis field at the same steps (a member
        # re-anchored alone would differ from the others by a truncation error, not by its perturbation).
        # The FSAL stage was at (t, Y) unless t was snapped to t_end.
        g = last[0]
        if g.t != t or not np.array_equal(g.Q, Y[:, :n]):
            g = st.geometry(t, Y[:, :n])
            Bq = st.basis(g, P)
        if r and np.abs(Bq - P).max() > 0.05:
            for b in range(B):
                P[b], R = orthonormal_columns(Bq[b])
                Y[b, i_c:i_l] = R @ Y[b, i_c:i_l]
            qd, Bq = f(t, Y, 0, g)
        else:
            K[0] = K[6]
    return EnsembleRun(Y[:, :n].copy(), Y[:, i_v].copy(), steps)


__all__ = ["EnsembleRun", "integrate_ensemble"]
