"""An independent reference for the planner: direct transcription of the multi-task problem (16)-(17).

The planned coordinates are sampled on a time grid, q_j = q(t_j) (q_0 = q0 fixed),
and the problem becomes a nonlinear program:

.. math::
    \\min \\sum_i \\mu_i \\sum_{j \\in i} h_i \\Big[\\tfrac12 v_j^T \\Sigma_i v_j
        + \\tfrac12 (\\beta_i(q_j) + \\beta_i(q_{j+1}))\\Big],
    \\quad v_j = (q_{j+1} - q_j)/h_i

subject to f(q_j) = x_d(t_j) at every knot and G(q_{j+½}) v_j = 0 on every interval
(q_{j+½} the midpoint): a second-order discretisation (midpoint velocities,
trapezoidal β). Nothing of the null-space machinery enters: no J⁺, no Q, no
self-motion vector, no Euler-Lagrange equation. f and J come from the robot's
public kinematics (:meth:`~mm_dyn.MobileManipulator.end_effector_position`,
:meth:`~mm_dyn.MobileManipulator.position_jacobian`), G from
:meth:`~mm_dyn.MobileManipulator.no_slip_matrix` and its derivative
:meth:`~mm_dyn.MobileManipulator.no_slip_matrix_derivative`,
β and ∇β from the task's cost objects. SciPy's SLSQP (default) or trust-constr
solves it from a feasible start (by default the planner's zero-self-motion
solution sampled on the grid).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..exceptions import InvalidArgumentError
from .planner import Planner

METHODS: tuple[str, ...] = ("SLSQP", "trust-constr")


@dataclass
class TranscriptionResult:
    """The direct-transcription optimum.

    Attributes:
        cost: V_o of the discretised problem at the optimum.
        task_costs: μ_i × (its part of the sum), per task.
        t: Knot times [s], shape (N+1,).
        q: Planned coordinates at the knots, shape (N+1, n).
        initial_cost: V_o of the starting guess (same discretisation).
        path_error: Largest |f(q_j) - x_d(t_j)| [m].
        no_slip_violation: Largest |G(q_{j+½}) v_j| [m/s].
        success, message, iterations: The solver's report.
        intervals: Intervals per task.
        wall_time: Seconds.
    """

    cost: float
    task_costs: np.ndarray
    t: np.ndarray
    q: np.ndarray
    initial_cost: float
    path_error: float
    no_slip_violation: float
    success: bool
    message: str
    iterations: int
    intervals: tuple[int, ...]
    wall_time: float


class _Problem:
    def __init__(self, planner: Planner, intervals: tuple[int, ...]) -> None:
        self.planner = planner
        self.robot = planner.robot
        self.model = planner.model
        self.n = planner.model.n
        self.frame = planner.model.kin.frame
        kin = np.asarray(self.robot.kinematic_indices, dtype=int)
        self.full_idx = kin[planner.model.planned]  # planned coordinates in the full q
        self.q_template = planner.q0.copy()
        self.tasks = planner.tasks
        self.systems = planner.systems
        t, task_of_interval, h = [planner.tasks[0].t0], [], []
        for i, (task, N) in enumerate(zip(planner.tasks, intervals, strict=True)):
            hi = task.duration / N
            for j in range(N):
                t.append(task.t0 + (j + 1) * hi if j + 1 < N else task.tf)
                task_of_interval.append(i)
                h.append(hi)
        self.t = np.array(t)
        self.task_of_interval = np.array(task_of_interval, dtype=int)
        self.h = np.array(h)
        self.N = len(h)
        # task of each knot for the path constraint (a shared knot belongs to the later task;
        # consecutive paths meet there)
        self.task_of_knot = np.concatenate([self.task_of_interval, [len(planner.tasks) - 1]])
        self.task_of_knot[1:] = np.maximum(self.task_of_knot[1:], self.task_of_interval)
        self.q0 = planner.q0[self.full_idx].copy()
        self.Sigma = [s.Sigma for s in self.systems]
        self.mu = np.array([t.mu for t in self.tasks])
        self.xd = [self.tasks[i].reference(self.t[j])[0] for j, i in enumerate(self.task_of_knot)]
        self.k = planner.model.k

    def full(self, q: np.ndarray) -> np.ndarray:
        out = self.q_template.copy()
        out[self.full_idx] = q
        return out

    def knots(self, z: np.ndarray) -> np.ndarray:
        return np.vstack([self.q0, z.reshape(self.N, self.n)])

    def betas(self, Q: np.ndarray, with_gradient: bool):
        """β of both adjacent tasks at each knot: (values (N+1, n_tasks), gradients)."""
        kin = np.asarray(self.robot.kinematic_indices, dtype=int)
        planned_in_k = self.model.planned
        vals = np.zeros((self.N + 1, len(self.tasks)))
        grads = np.zeros((self.N + 1, len(self.tasks), self.n)) if with_gradient else None
        for j in range(self.N + 1):
            tasks = set()
            if j > 0:
                tasks.add(self.task_of_interval[j - 1])
            if j < self.N:
                tasks.add(self.task_of_interval[j])
            qk = self.full(Q[j])[kin]
            for i in tasks:
                cost = self.tasks[i].cost
                if not cost.costs:
                    continue
                if with_gradient:
                    v, g = cost.value_and_gradient(qk)
                    vals[j, i] = v
                    grads[j, i] = g[planned_in_k]
                else:
                    vals[j, i] = cost.value(qk)
        return vals, grads

    def objective(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        Q = self.knots(z)
        V = np.diff(Q, axis=0) / self.h[:, None]
        vals, grads = self.betas(Q, True)
        total = 0.0
        g = np.zeros_like(Q)
        for j in range(self.N):
            i = self.task_of_interval[j]
            h, mu, S = self.h[j], self.mu[i], self.Sigma[i]
            Sv = S @ V[j]
            total += mu * h * (0.5 * V[j] @ Sv + 0.5 * (vals[j, i] + vals[j + 1, i]))
            # d/dq_{j+1} of ½ h vᵀSv = Sv; d/dq_j = -Sv
            g[j + 1] += mu * Sv + 0.5 * mu * h * grads[j + 1, i]
            g[j] += -mu * Sv + 0.5 * mu * h * grads[j, i]
        return float(total), g[1:].ravel()

    def task_costs(self, z: np.ndarray) -> np.ndarray:
        Q = self.knots(z)
        V = np.diff(Q, axis=0) / self.h[:, None]
        vals, _ = self.betas(Q, False)
        out = np.zeros(len(self.tasks))
        for j in range(self.N):
            i = self.task_of_interval[j]
            out[i] += self.mu[i] * self.h[j] * (0.5 * V[j] @ self.Sigma[i] @ V[j] + 0.5 * (vals[j, i] + vals[j + 1, i]))
        return out

    # -- constraints: path at knots 1..N, no-slip on intervals 0..N-1 ---------------------
    def _G(self, q: np.ndarray) -> np.ndarray:
        return self.robot.no_slip_matrix(self.full(q))[:, self._g_cols()]

    def _g_cols(self) -> np.ndarray:
        return self.model.planned

    def constraints(self, z: np.ndarray) -> np.ndarray:
        Q = self.knots(z)
        out = []
        for j in range(1, self.N + 1):
            rows = self.systems[self.task_of_knot[j]].rows
            out.append(self.robot.end_effector_position(self.full(Q[j]), self.frame)[rows] - self.xd[j])
        V = np.diff(Q, axis=0) / self.h[:, None]
        for j in range(self.N):
            qm = 0.5 * (Q[j] + Q[j + 1])
            out.append(self._G(qm) @ V[j])
        return np.concatenate(out)

    def jacobian(self, z: np.ndarray) -> np.ndarray:
        Q = self.knots(z)
        n, N = self.n, self.N
        blocks = []
        r0 = 0
        for j in range(1, N + 1):
            rows = self.systems[self.task_of_knot[j]].rows
            J = self.robot.position_jacobian(self.full(Q[j]), self.frame)[np.ix_(rows, self.full_idx)]
            blocks.append((r0, (j - 1) * n, J))
            r0 += len(rows)
        V = np.diff(Q, axis=0) / self.h[:, None]
        for j in range(N):
            qm = 0.5 * (Q[j] + Q[j + 1])
            G = self._G(qm)
            dG = self.robot.no_slip_matrix_derivative(self.full(qm))[2][:, self._g_cols()]  # ∂G/∂phi
            dphi = np.zeros((self.k, n))
            dphi[:, 2] = dG @ V[j]
            h = self.h[j]
            # ∂/∂q_j = -G/h + ½ (dG/dφ v) e_φᵀ, ∂/∂q_{j+1} = G/h + ½ (dG/dφ v) e_φᵀ
            if j > 0:
                blocks.append((r0, (j - 1) * n, -G / h + 0.5 * dphi))
            blocks.append((r0, j * n, G / h + 0.5 * dphi))
            r0 += self.k
        out = np.zeros((r0, N * n))
        for r, c, B in blocks:
            out[r : r + B.shape[0], c : c + B.shape[1]] += B
        return out


def transcribe(
    planner: Planner,
    *,
    intervals: int | tuple[int, ...] = 30,
    initial=None,
    method: str = "SLSQP",
    maxiter: int = 300,
    tol: float = 1e-10,
) -> TranscriptionResult:
    """Solve the planner's problem by direct transcription (an independent reference optimum).

    Args:
        planner: A :class:`~mm_dyn.planning.Planner` (its robot, tasks, q0, planned
            coordinates, rows and costs; none of its ESMV machinery is used).
        intervals: Grid intervals per task (an int for all, or one per task).
        initial: Starting knots (N+1, n) or a :class:`~mm_dyn.planning.Plan` to sample
            (default: the planner's zero-self-motion plan,
            :meth:`~mm_dyn.planning.Planner.evaluate_pseudoinverse`).
        method: ``"SLSQP"`` or ``"trust-constr"``.
        maxiter: Solver iterations.
        tol: Solver tolerance.

    Returns:
        The :class:`TranscriptionResult`.

    The solver runs with one BLAS thread (``threadpoolctl.threadpool_limits``); the limit
    holds for the whole process while it runs, so BLAS calls of other threads are limited too.
    """
    from scipy.optimize import minimize
    from threadpoolctl import threadpool_limits

    if method not in METHODS:
        raise InvalidArgumentError("method", method, f"one of {METHODS}")
    if isinstance(intervals, int | np.integer):
        intervals = (int(intervals),) * len(planner.tasks)
    intervals = tuple(int(i) for i in intervals)
    if len(intervals) != len(planner.tasks) or min(intervals) < 1:
        raise InvalidArgumentError("intervals", intervals, f"{len(planner.tasks)} positive interval counts")
    start = time.perf_counter()
    prob = _Problem(planner, intervals)
    if initial is None:
        initial = planner.evaluate_pseudoinverse()
    if hasattr(initial, "q") and hasattr(initial, "t"):
        kin = np.asarray(planner.robot.kinematic_indices, dtype=int)
        qs = initial.q[:, kin[planner.model.planned]]
        ts = initial.t
        # sample the plan on the grid (linear interpolation, each coordinate)
        order = np.arange(len(ts))
        Q0 = np.array([[np.interp(t, ts[order], qs[order, c]) for c in range(prob.n)] for t in prob.t])
    else:
        Q0 = np.asarray(initial, dtype=float)
        if Q0.shape != (prob.N + 1, prob.n):
            raise InvalidArgumentError("initial", Q0.shape, f"knots of shape {(prob.N + 1, prob.n)} or a Plan")
    z0 = Q0[1:].ravel()
    v0, _ = prob.objective(z0)
    if method == "SLSQP":
        constraints = [{"type": "eq", "fun": prob.constraints, "jac": prob.jacobian}]
        options = {"maxiter": maxiter, "ftol": tol}
    else:
        from scipy.optimize import NonlinearConstraint

        constraints = [NonlinearConstraint(prob.constraints, 0.0, 0.0, jac=prob.jacobian)]
        options = {"maxiter": maxiter, "gtol": 1e-8, "xtol": 1e-10}
    # One BLAS thread: the solver's matrices (a few hundred rows) are too small for a thread pool
    # to pay off. With OpenBLAS's default of a thread per core, the 30-interval transcription of
    # Eq. (53) took 5 s on an idle 2-core machine against 3 s with one thread, and 14 s against
    # 3 s while another process kept the second core busy.
    with threadpool_limits(limits=1, user_api="blas"):
        res = minimize(prob.objective, z0, jac=True, method=method, constraints=constraints, options=options)
    z = res.x
    c = prob.constraints(z)
    n_path = sum(len(prob.systems[prob.task_of_knot[j]].rows) for j in range(1, prob.N + 1))
    tc = prob.task_costs(z)
    return TranscriptionResult(
        cost=float(tc.sum()),
        task_costs=tc,
        t=prob.t.copy(),
        q=prob.knots(z),
        initial_cost=float(v0),
        path_error=float(np.abs(c[:n_path]).max()),
        no_slip_violation=float(np.abs(c[n_path:]).max()) if c.size > n_path else 0.0,
        success=bool(res.success),
        message=str(res.message),
        iterations=int(getattr(res, "nit", 0) or 0),
        intervals=intervals,
        wall_time=time.perf_counter() - start,
    )


__all__ = ["METHODS", "TranscriptionResult", "transcribe"]
