"""Integration of one task of the ESMV equations (Eq. 23 and 27): fixed-step RK4 and adaptive Dormand-Prince.

The state is [q; c; λ_g; ∫μV dt] (and the wheel angles when a plan is recorded);
the right-hand side is :meth:`mm_dyn.planning.esmv.TaskSystem.stage`. The fixed step
keeps the cost a smooth function of the initial values (what Powell's method needs);
the adaptive integrator is what the planner uses by default (``method="dopri5"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import CostLimitError, SimulationError, SingularConfigurationError
from .esmv import Geometry, Stage, TaskSystem, orthonormal_columns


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


def _combination(coefficients: tuple[float, ...]) -> tuple[slice | np.ndarray, np.ndarray]:
    """(rows of the stage matrix, column of their non-zero coefficients) of Σ_i a_i k_i.

    ``np.add.reduce(K[rows] * column, axis=0)`` adds the products row after row, in the order
    (and with the roundings) of ``sum(a_i * k_i for a_i != 0)``, in four numpy calls instead of 2j.
    """
    rows = [i for i, a in enumerate(coefficients) if a != 0.0]
    column = np.array([coefficients[i] for i in rows])[:, None]
    if rows == list(range(len(rows))):
        return slice(0, len(rows)), column
    return np.array(rows), column


_DP_STAGES = tuple(_combination(a) if a else None for a in _DP_A)
_DP_ERROR = _combination(_DP_E)

#: Largest |q'| (planned coordinates, [m/s] or [rad/s]) before a plan counts as diverged.
SPEED_LIMIT = 100.0


def _trial_step(h: float, t: float, t_end: float, steps: int, max_steps: int) -> float:
    """The step to try (the ``steps``-th, counting rejections): h cut to the interval's end, and taken
    to the end when that is within 1 % further."""
    if steps > max_steps:
        raise SimulationError(t, f"more than {max_steps} steps: the planned motion is too fast to follow")
    h = min(h, t_end - t)
    return t_end - t if t + 1.01 * h >= t_end else h


def _retry_step(h: float, err: float, t: float) -> float:
    """The step after a rejected one: a quarter after a failed trial (``err`` not finite), else the error's
    5th root rule."""
    h *= max(0.2, 0.9 * err ** (-0.2)) if math.isfinite(err) else 0.25
    if h < 1e-10 * max(1.0, abs(t)):
        raise SimulationError(t, "the step size underflowed: the plan meets a singular configuration")
    return h


def _accepted_step(stages, error, h: float, t: float, t_end: float, steps: int, max_steps: int):
    """The trial loop of the adaptive integrators: try h, shrink it after each rejection, until a trial's
    scaled error is at most 1.

    Args:
        stages: ``stages(h)`` evaluates the trial's stages 2 to 7 from t and returns what ``error``
            and the caller need; a SingularConfigurationError or FloatingPointError there fails the trial.
        error: ``error(h, result)``, the trial's scaled RMS error; a non-finite one fails the trial too.
        h, t, t_end: The step to try first, and the interval still to integrate [s].
        steps, max_steps: Trials so far (rejections included) and the most allowed.

    Returns:
        (h, err, steps, result) of the accepted trial.

    Raises:
        SimulationError: more than ``max_steps`` trials, or a step that underflowed.
    """
    while True:
        steps += 1
        h = _trial_step(h, t, t_end, steps, max_steps)
        try:
            result = stages(h)
        except (SingularConfigurationError, FloatingPointError):
            err = math.nan
        else:
            err = error(h, result)
        if err <= 1.0:  # False for NaN and inf, the failed trials
            return h, err, steps, result
        h = _retry_step(h, err, t)


def _next_step(h: float, err: float, max_step: float) -> float:
    """The step after an accepted one of error ``err`` (at most 5× longer, and at most ``max_step``)."""
    return min(h * min(5.0, max(0.2, 0.9 * max(err, 1e-10) ** (-0.2))), max_step)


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

    def deriv(self, s: Stage, q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        d = np.empty(self.size) if out is None else out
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
        cost_limit: Stop with :class:`~mm_dyn.exceptions.CostLimitError` (a SimulationError) once
            ∫μV dt exceeds it (a search does not need the rest of a hopeless plan).
        max_steps: Most accepted plus rejected steps.

    Raises:
        SingularConfigurationError: J_e lost rank on the way.
        SimulationError: divergence or too many steps; CostLimitError: ``cost_limit`` exceeded.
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

    last: list[Geometry | None] = [None]  # the geometry of the latest stage, reused after an accepted step
    K = np.empty((7, pk.size))  # the stage derivatives k_1 ... k_7 of a step, one per row

    def f(tt: float, yy: np.ndarray, j: int, g: Geometry | None = None) -> Stage:
        qq = yy[:n]
        g = g if g is not None else system.geometry(tt, qq)
        last[0] = g
        st = system.stage(g, yy[i_c:i_l], yy[i_l:i_v], P, el)
        pk.deriv(st, qq, K[j])
        return st

    def stages(h: float) -> tuple[np.ndarray, Stage]:
        for j in range(1, 7):
            rows, column = _DP_STAGES[j]
            yj = y + h * np.add.reduce(K[rows] * column, axis=0)
            sj = f(t + _DP_C[j] * h, yj, j)
        return yj, sj

    def error(h: float, trial: tuple[np.ndarray, Stage]) -> float:
        rows, column = _DP_ERROR
        err_vec = h * np.add.reduce(K[rows, :ne] * column, axis=0)
        scale = atol + rtol * np.maximum(np.abs(y[:ne]), np.abs(trial[0][:ne]))
        # the RMS as np.mean computes it (the same reduction, then / count), without its Python layer
        return math.sqrt(float(np.add.reduce((err_vec / scale) ** 2)) / ne)

    samples: list[tuple] = []
    s1 = f(t, y, 0)
    duration = t_end - t
    h = min(max_step, 0.02 * duration, duration)
    steps = 0
    while True:
        if record:
            samples.append((t, y[:n].copy(), s1.qdot, y[i_c:i_l].copy(), y[i_l:i_v].copy(), y[i_v + 1 :].copy(), s1))
        if t >= t_end:
            break
        h, err, steps, (y_new, sj) = _accepted_step(stages, error, h, t, t_end, steps, max_steps)
        t = t + h if t + h < t_end else t_end
        y = y_new  # row 7 of the tableau is the 5th-order solution (FSAL)
        if not np.isfinite(y).all() or np.abs(sj.qdot).max() > SPEED_LIMIT:
            raise SimulationError(t, "the planned motion diverged (NaN, inf or runaway speed)")
        if y[i_v] > cost_limit:
            raise CostLimitError(t, cost_limit, y[i_v])
        h = _next_step(h, err, max_step)
        # re-anchor the self-motion basis when N(q) P has drifted from P; the last (FSAL) stage
        # was evaluated at (t, y) already, so its geometry serves unless t was snapped to t_end
        g = last[0]
        if g is None or g.t != t or not np.array_equal(g.q, y[:n]):
            g = system.geometry(t, y[:n])
            B = system.basis(g, P)
        else:
            B = sj.basis if sj.basis is not None else system.basis(g, P)  # the FSAL stage's N(q) P
        if B.size and np.abs(B - P).max() > 0.05:
            P, R = orthonormal_columns(B)
            y[i_c:i_l] = R @ y[i_c:i_l]
            s1 = f(t, y, 0, g)
        else:
            K[0] = K[6]
            s1 = sj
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


__all__ = ["SPEED_LIMIT", "TaskRun", "integrate_task", "integrate_task_adaptive"]
