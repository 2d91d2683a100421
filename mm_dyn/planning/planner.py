"""The multi-task planner (Section 3): plan evaluation for given [c; λ_g](t0) per task, and Powell's search.

A plan is a sequence of tasks; task i starts from task i-1's final configuration
(the commutation configuration) and is integrated from its free initial values
[c_i; λ_g,i](t_i0), r_i + k numbers (n - m_i in the paper's count). The total cost

.. math:: V_o = \\sum_i \\mu_i \\int_{t_{i0}}^{t_{if}} V_i(q, \\dot q)\\,dt \\qquad (16)

is a smooth function of these numbers, which :meth:`Planner.optimize` minimises
with SciPy's Powell method (the paper's) or by L-BFGS on its gradient in node
coordinates (``method="l-bfgs"``, :mod:`mm_dyn.planning.lbfgs`). The initial solution is the one with zero
self-motion throughout, q' = J_e⁺ [x_d'; 0] (:meth:`Planner.evaluate_pseudoinverse`).

When β is stiff against Σ (large static forces), the Euler-Lagrange flow grows
like exp(ρ t) along the self-motions and one set of initial values per task is
hopeless to shoot with: ``segments`` cuts each task into sub-tasks with their own
free initial values (:meth:`Planner.suggest_segments` picks them from ρ). Powell
then moves the segment end configurations rather than the raw initial values
(:class:`~mm_dyn.planning.node_coordinates.NodeCoordinates`, ``coordinates="nodes"``) and
can start from the arcs fitted through a motion (``start=``): the gradient-projection
plan, or any plan, such as a coarse direct transcription (:func:`~mm_dyn.planning.transcribe`).
The search converges locally: on the stiff problem of Section 5.1 the start
decides how close to the optimum it gets in a given budget.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from .._validation import as_positive, as_vector
from ..exceptions import CostLimitError, InvalidArgumentError, ShapeError
from ._kinematics import is_planar
from .esmv import PlanningModel, TaskSystem, orthonormal_columns
from .integration import TaskRun, integrate_task, integrate_task_adaptive
from .plan import Plan, PlanningResult, assemble_plan
from .search import SEARCH_COORDINATES, PowellSearch
from .task import Task

#: Integrators of the planner.
INTEGRATORS: tuple[str, ...] = ("dopri5", "rk4")


_START_OPTIONS = "'zero', 'gradient-projection' or a motion (a Plan, a LocalPlan, an object with t and q)"

#: Largest |f(q0) - x_d(t0)| [m] (and jump of x_d between tasks) the planner accepts.
START_TOLERANCE = 1e-6


class Planner(PowellSearch):
    """Null-space multi-task motion planner of a mobile manipulator (Section 3, ERRATA's equations).

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator`.
        tasks: The consecutive tasks (each starts when the previous one ends).
        q0: Initial configuration: full (n_robot,) or kinematic (n_k,) coordinates,
            with f(q0) = x_d,1(t0).
        joints: Arm joints to plan (names of kinematic coordinates); ``None``: all.
            The platform pose x, y, phi is always planned; others stay at q0.
        frame: End-effector frame (default: the robot's).
        gain: K_p [1/s] of the task-error feedback x_d' + K_p (x_d - f(q)).
        dt: Sampling step [s] of a recorded plan (:meth:`evaluate`): the largest step of the
            adaptive integrator while recording, the step of ``"rk4"`` always.
        solver: ``"kkt"`` or ``"nullspace"`` (see :class:`~mm_dyn.planning.esmv.TaskSystem`).
        segments: Shooting segments per task (an int for all tasks, or one per task).
            1 is the paper's method: one free [c; λ_g](t0) per task. With s > 1 a task
            is cut into s consecutive sub-tasks of equal length with the same path and
            criterion, each with its own free initial values (multiple shooting): the
            optimum is the same (at the optimum the velocity is continuous across the
            cuts, by the Weierstrass-Erdmann condition) but the search is far better
            conditioned when β is stiff, because the Euler-Lagrange flow grows like
            exp(sqrt(λ_max(Q_e ∇²β Q_eᵀ)) t) over each segment.

        method: ``"dopri5"`` (adaptive Dormand-Prince 5(4), default) or ``"rk4"`` (fixed step ``dt``).
        rtol, atol: Local error tolerances of ``"dopri5"``.
        max_step: Largest step [s] of ``"dopri5"`` in a search (:meth:`cost`).

    Raises:
        InvalidArgumentError: tasks that do not follow each other, f(q0) off the path, bad settings.
    """

    def __init__(
        self,
        robot,
        tasks: Sequence[Task],
        q0,
        *,
        joints: Sequence[str] | None = None,
        frame: str | None = None,
        gain: float = 5.0,
        dt: float = 0.02,
        solver: str = "kkt",
        segments: int | Sequence[int] = 1,
        method: str = "dopri5",
        rtol: float = 1e-8,
        atol: float = 1e-10,
        max_step: float = 0.1,
    ) -> None:
        if isinstance(tasks, Task):
            tasks = [tasks]
        tasks = list(tasks)
        if not tasks or not all(isinstance(t, Task) for t in tasks):
            raise InvalidArgumentError("tasks", tasks, "a non-empty sequence of mm_dyn.planning.Task")
        self.robot = robot
        self.tasks = tuple(tasks)
        self.dt = as_positive("dt", dt)
        if method not in INTEGRATORS:
            raise InvalidArgumentError("method", method, f"one of {INTEGRATORS}")
        self.method = method
        self.rtol = as_positive("rtol", rtol)
        self.atol = as_positive("atol", atol)
        self.max_step = as_positive("max_step", max_step)
        try:
            self.gain = float(gain)
        except (TypeError, ValueError) as exc:
            raise InvalidArgumentError("gain", gain, "a finite non-negative feedback gain [1/s]") from exc
        if not np.isfinite(self.gain) or self.gain < 0:
            raise InvalidArgumentError("gain", gain, "a finite non-negative feedback gain [1/s]")
        n_k = len(robot.kinematic_indices)
        q0 = np.asarray(q0, dtype=float)
        if q0.shape == (robot.n,):
            q_full = as_vector("q0", q0, robot.n, robot.coordinate_names)
        elif q0.shape == (n_k,):
            q_full = np.zeros(robot.n)
            q_full[robot.kinematic_indices] = as_vector("q0", q0, n_k)
        else:
            raise ShapeError("q0", (robot.n,), q0.shape, f"full ({robot.n},) or kinematic ({n_k},) coordinates")
        self.q0 = q_full
        self._joints, self._frame, self._solver = joints, frame, solver
        self.model = PlanningModel(robot, q_full, joints, frame)
        default_rows = (0, 1) if is_planar(robot, frame) else (0, 1, 2)
        self.default_rows = default_rows
        self.systems = tuple(
            TaskSystem(self.model, t, t.rows if t.rows is not None else default_rows, self.gain, solver)
            for t in self.tasks
        )
        for a, b in zip(self.tasks[:-1], self.tasks[1:], strict=True):
            if abs(b.t0 - a.tf) > 1e-9:
                raise InvalidArgumentError(
                    "tasks", b.name or b.t0, f"a task that starts when the previous ends ({a.tf})"
                )
        self._check_start()
        if isinstance(segments, int | np.integer):
            segments = (int(segments),) * len(self.tasks)
        segments = tuple(int(x) for x in segments)
        if len(segments) != len(self.tasks) or min(segments) < 1:
            raise InvalidArgumentError("segments", segments, f"{len(self.tasks)} positive segment counts (or one int)")
        self.segments = segments
        #: (task index, system, t0, tf) of every shooting segment, in time order.
        self.segment_list: tuple[tuple[int, TaskSystem, float, float], ...] = tuple(
            (
                i,
                s,
                s.task.t0 + j * s.task.duration / ns,
                s.task.t0 + (j + 1) * s.task.duration / ns if j + 1 < ns else s.task.tf,
            )
            for i, (s, ns) in enumerate(zip(self.systems, segments, strict=True))
            for j in range(ns)
        )
        self.parameter_sizes = tuple(s.r + s.k for _, s, _, _ in self.segment_list)
        #: Where each segment's initial values start in the flat parameter vector, shape (n_segments + 1,).
        self.parameter_offsets = np.cumsum((0, *self.parameter_sizes))
        self.n_parameters = int(sum(self.parameter_sizes))
        self.P0 = self._initial_basis()
        self._cache: dict | None = None
        self.evaluations = 0

    # -- set-up ------------------------------------------------------------------------------
    def _check_start(self) -> None:
        q = self.model.full_q(self.q0[self.model.kin.kinematic_indices][self.model.planned])
        s0 = self.systems[0]
        x = self.robot.end_effector_position(q, self.model.kin.frame)[s0.rows]
        xd = self.tasks[0].reference(self.tasks[0].t0)[0]
        if np.abs(x - xd).max() > START_TOLERANCE:
            raise InvalidArgumentError(
                "q0", self.q0.tolist(), f"a configuration with f(q0) = x_d(t0) = {xd.tolist()}; it gives {x.tolist()}"
            )
        for i, (a, b) in enumerate(zip(self.systems[:-1], self.systems[1:], strict=True)):
            if tuple(a.rows) == tuple(b.rows):
                xa = a.task.reference(a.task.tf)[0]
                xb = b.task.reference(b.task.t0)[0]
                if np.abs(xa - xb).max() > START_TOLERANCE:
                    raise InvalidArgumentError(
                        "tasks",
                        b.task.name or f"task {i + 2}",
                        f"a path that starts where task {i + 1} ends, {xa.tolist()} (it starts at {xb.tolist()})",
                    )

    def _initial_basis(self) -> np.ndarray:
        """Orthonormal basis of null(J_e(q0)) for task 1, continuous and reproducible.

        The columns of N(q0) = I - J_e⁺J_e of the r most independent coordinates
        (column-pivoted QR), orthonormalised in that order.
        """
        s = self.systems[0]
        q = self.q0[self.model.kin.kinematic_indices][self.model.planned]
        return self._basis_from_coordinates(s, q)

    def _basis_from_coordinates(self, system: TaskSystem, q: np.ndarray) -> np.ndarray:
        import scipy.linalg

        g = system.geometry(system.task.t0, q)
        N = np.eye(system.n) - g.Ap @ g.A
        if system.r == 0:
            return np.zeros((system.n, 0))
        _, _, piv = scipy.linalg.qr(N, pivoting=True)
        cols = np.sort(piv[: system.r])
        P, _ = orthonormal_columns(N[:, cols])
        return P

    # -- conditioning of the shooting ----------------------------------------------------------
    def growth_rates(self, samples: int = 12, step: float = 1e-5) -> np.ndarray:
        """Estimated growth rate ρ_i [1/s] of the Euler-Lagrange flow in each task.

        ρ = sqrt(max |eig((Bᵀ Σ B)⁻¹ Bᵀ ∇²β B)|) over ``samples`` configurations of the
        zero-self-motion plan, B an orthonormal basis of null(J_e) and ∇²β by central
        differences of ∇β. Where β is convex along the self-motions (near its
        minimum, where an optimum lingers) self-motion errors grow like exp(ρ t), so
        shooting over a segment of length T is well conditioned while ρT is a few
        units; the modulus is taken because the zero-self-motion plan may sit where β
        is concave instead.
        """
        plan = self.evaluate_pseudoinverse()
        kin = np.asarray(self.robot.kinematic_indices, dtype=int)
        out = np.zeros(len(self.tasks))
        for i, s in enumerate(self.systems):
            if not s.cost.costs or s.r == 0:
                continue
            idx = np.flatnonzero(plan.task_index == i)
            for j in idx[np.linspace(0, len(idx) - 1, min(samples, len(idx))).astype(int)]:
                q = plan.q[j, kin][self.model.planned]
                g = s.geometry(plan.t[j], q)
                B = np.linalg.svd(np.eye(s.n) - g.Ap @ g.A)[0][:, : s.r]
                Hb = np.empty((s.n, s.n))
                for a in range(s.n):
                    e = np.zeros(s.n)
                    e[a] = step
                    gp = s.cost.gradient(self.model.qk(q + e))[self.model.planned]
                    gm = s.cost.gradient(self.model.qk(q - e))[self.model.planned]
                    Hb[:, a] = (gp - gm) / (2 * step)
                Hb = 0.5 * (Hb + Hb.T)
                ev = np.linalg.eigvals(np.linalg.solve(B.T @ s.Sigma @ B, B.T @ Hb @ B)).real
                out[i] = max(out[i], math.sqrt(float(np.abs(ev).max())))
        return out

    def suggest_segments(self, max_growth: float = 3.0) -> tuple[int, ...]:
        """Shooting segments per task so that ρ_i T_i / segments_i <= ``max_growth`` (see :meth:`growth_rates`)."""
        rho = self.growth_rates()
        return tuple(max(1, math.ceil(r * t.duration / max_growth)) for r, t in zip(rho, self.tasks, strict=True))

    def with_segments(self, segments: int | Sequence[int]) -> Planner:
        """The same planner with other shooting segments."""
        return Planner(
            self.robot,
            self.tasks,
            self.q0,
            joints=self._joints,
            frame=self._frame,
            gain=self.gain,
            dt=self.dt,
            solver=self._solver,
            segments=segments,
            method=self.method,
            rtol=self.rtol,
            atol=self.atol,
            max_step=self.max_step,
        )

    @property
    def nondecreasing_cost(self) -> bool:
        """Every task's β is known to be ≥ 0, so V ≥ 0 (Σ ⪰ 0, μ > 0) and a plan's running cost never decreases."""
        return all(t._beta.nonnegative for t in self.tasks)

    # -- parameters ----------------------------------------------------------------------------
    def initial_parameters(self) -> np.ndarray:
        """Zero self-motion and multipliers: the initial solution, shape (n_parameters,)."""
        return np.zeros(self.n_parameters)

    def split(self, params) -> list[tuple[np.ndarray, np.ndarray]]:
        """[(c, λ_g)] per shooting segment (per task when ``segments=1``) from the flat parameter vector."""
        return [(x[: s.r], x[s.r :]) for x, (_, s, _, _) in zip(self._pieces(params), self.segment_list, strict=True)]

    def _pieces(self, params) -> list[np.ndarray]:
        """The flat parameter vector cut into one vector per shooting segment."""
        p = as_vector("params", params, self.n_parameters, hint="[c_1; λ_g,1; c_2; λ_g,2; ...]")
        o = self.parameter_offsets
        return [p[o[j] : o[j + 1]] for j in range(len(self.segment_list))]

    # -- evaluation -----------------------------------------------------------------------------
    def segment_basis(self, j: int, q: np.ndarray) -> np.ndarray:
        """Orthonormal basis P (n×r) in which segment j's free self-motion vector c is expressed, at start q.

        Segment 0 uses the plan's first basis P0; a later segment uses N(q) P0
        orthonormalised, which depends on its start configuration alone (continuously),
        not on how the previous segment was integrated.
        """
        if j == 0:
            return self.P0
        _, s, t0, _ = self.segment_list[j]
        if self.P0.shape[1] == s.r:
            P, _ = orthonormal_columns(s.basis(s.geometry(t0, q), self.P0))
            return P
        return self._basis_from_coordinates(s, q)

    def run_segment(
        self,
        j: int,
        q: np.ndarray,
        c0: np.ndarray,
        lam0: np.ndarray,
        *,
        record: bool = False,
        wheels: np.ndarray | None = None,
        euler_lagrange: bool = True,
        cost_limit: float = math.inf,
    ) -> TaskRun:
        """Integrate shooting segment j (see :attr:`segment_list`) from configuration q and initial values [c; λ_g].

        Args:
            j: Segment index.
            q: Start configuration (n,) (planned coordinates).
            c0, lam0: Initial self-motion vector (r,) in :meth:`segment_basis` and λ_g (k,).
            record: Keep the samples.
            wheels: Initial wheel angles [rad] (recorded plans).
            euler_lagrange: ``False``: hold c and λ_g (the zero-self-motion motion for c = 0).
            cost_limit: Give up once the segment's cost exceeds it (``"dopri5"``).
        """
        _, s, t0, tf = self.segment_list[j]
        P = self.segment_basis(j, q)
        if self.method == "rk4":
            return integrate_task(
                s, q, c0, lam0, P, self.dt, t0=t0, tf=tf, record=record, wheels0=wheels, euler_lagrange=euler_lagrange
            )
        return integrate_task_adaptive(
            s,
            q,
            c0,
            lam0,
            P,
            rtol=self.rtol,
            atol=self.atol,
            max_step=min(self.dt, self.max_step) if record else self.max_step,
            t0=t0,
            tf=tf,
            record=record,
            wheels0=wheels,
            euler_lagrange=euler_lagrange,
            cost_limit=cost_limit,
        )

    def _integrate(
        self,
        params,
        record: bool,
        euler_lagrange: bool = True,
        cost_limit: float = math.inf,
        coordinates=None,
    ) -> tuple[list[TaskRun], float, np.ndarray]:
        """Integrate every segment; without recording, reuse the unchanged leading segments of the last call.

        With ``coordinates`` (a :class:`~mm_dyn.planning.node_coordinates.NodeCoordinates`),
        ``params`` are its search variables and each segment's initial values are
        computed from them and the segment's actual start configuration.

        Returns:
            The segment runs, the wall time [s] and the initial values [c_1; λ_g,1; ...] used.
        """
        start = time.perf_counter()
        pieces = self._pieces(params)
        q = self.q0[self.model.kin.kinematic_indices][self.model.planned].copy()
        wheels = self.q0[self.robot.wheel_indices].copy()
        runs: list[TaskRun] = []
        used: list[np.ndarray] = []
        first = 0
        cache = self._cache if (not record and euler_lagrange) else None
        if cache is not None and cache["coordinates"] is coordinates:
            while first < len(pieces) and np.array_equal(pieces[first], cache["pieces"][first]):
                first += 1
            first = min(first, len(pieces) - 1)
            runs = list(cache["runs"][:first])
            used = list(cache["used"][:first])
            if first > 0:
                q = runs[-1].q_final
        spent = float(sum(run.cost for run in runs))
        for j in range(first, len(pieces)):
            s = self.segment_list[j][1]
            x = pieces[j] if coordinates is None else coordinates.initial_values(j, pieces[j], q)
            try:
                run = self.run_segment(
                    j,
                    q,
                    x[: s.r],
                    x[s.r :],
                    record=record,
                    wheels=wheels,
                    euler_lagrange=euler_lagrange,
                    cost_limit=cost_limit - spent,
                )
            except CostLimitError as e:  # the segment's share of the limit: report the plan's
                raise CostLimitError(e.time, cost_limit, spent + e.cost) from e
            spent += run.cost
            runs.append(run)
            used.append(np.array(x, dtype=float))
            q = run.q_final
            if record and len(run.wheels):
                wheels = run.wheels[-1]
        if not record and euler_lagrange:
            self._cache = {"pieces": [a.copy() for a in pieces], "runs": runs, "used": used, "coordinates": coordinates}
        self.evaluations += 1
        return runs, time.perf_counter() - start, np.concatenate(used) if used else np.zeros(0)

    def cost(self, params=None, *, limit: float = math.inf) -> float:
        """V_o (16) of the plan with initial values ``params`` (default: zeros).

        Args:
            params: [c_1; λ_g,1; c_2; ...].
            limit: Give up (SimulationError) once the running cost exceeds it (``"dopri5"``).
        """
        params = self.initial_parameters() if params is None else params
        with np.errstate(over="ignore", invalid="ignore"):  # a diverging plan is detected and raised below
            runs, _, _ = self._integrate(params, record=False, cost_limit=limit)
        return float(sum(r.cost for r in runs))

    def evaluate(self, params=None) -> Plan:
        """The full :class:`Plan` for initial values ``params`` (default: zeros), integrating (23) and (27)."""
        params = self.initial_parameters() if params is None else np.asarray(params, dtype=float)
        runs, wall, _ = self._integrate(params, record=True)
        return assemble_plan(self, runs, wall, params, "euler-lagrange")

    def evaluate_pseudoinverse(self) -> Plan:
        """The initial solution: zero self-motion throughout, q' = J_e⁺ [x_d' + K_p (x_d - f); 0] (c ≡ 0, λ_g ≡ 0)."""
        params = self.initial_parameters()
        runs, wall, _ = self._integrate(params, record=True, euler_lagrange=False)
        return assemble_plan(self, runs, wall, params, "zero self-motion")

    # -- search ---------------------------------------------------------------------------------
    def starting_values(self, start: str | object = "zero") -> tuple[np.ndarray, dict]:
        """Initial values [c_1; λ_g,1; ...] to start a search from, and a description of them.

        Args:
            start: ``"zero"`` (zero self-motion and multipliers at every segment start:
                the paper's starting point), ``"gradient-projection"`` (the arcs fitted
                through the best local redundancy resolution q' = J_e⁺[u; 0] - k N Σ⁻¹∇β,
                see :mod:`mm_dyn.planning.shooting`), or a motion to fit the arcs
                through: a :class:`Plan`, a :class:`~mm_dyn.planning.shooting.LocalPlan`
                or any object with ``t`` (N,) and ``q`` (N, n) planned coordinates or
                (N, n_robot) full ones.

        Raises:
            InvalidArgumentError: an unknown ``start``.
        """
        from .shooting import LocalPlan, best_gradient_projection, fit_initial_values

        if isinstance(start, str):
            if start == "zero":
                return self.initial_parameters(), {"start": "zero"}
            if start != "gradient-projection":
                raise InvalidArgumentError("start", start, _START_OPTIONS)
            ref = best_gradient_projection(self)
            info = {
                "start": "gradient-projection",
                "gradient_projection_gain_s": ref.gain,
                "start_motion_cost": ref.cost,
            }
        else:
            t = getattr(start, "t", None)
            q = getattr(start, "q", None)
            if t is None or q is None:
                raise InvalidArgumentError("start", type(start).__name__, _START_OPTIONS)
            t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
            if q.ndim == 2 and q.shape[1] == self.robot.n:
                q = q[:, np.asarray(self.robot.kinematic_indices)[self.model.planned]]
            if q.ndim != 2 or q.shape != (t.size, self.model.n):
                raise ShapeError("start.q", (t.size, self.model.n), q.shape, "planned or full coordinates per sample")
            keep = np.ones(t.size, dtype=bool)
            keep[:-1] = np.diff(t) > 0  # a duplicated commutation time: keep the later sample
            ref = LocalPlan(t[keep], q[keep], math.nan)
            info = {"start": type(start).__name__}
        fit = fit_initial_values(self, ref)
        info.update(fit_residuals=fit.residuals.tolist(), fit_cost=fit.cost)
        return fit.params, info


__all__ = ["INTEGRATORS", "SEARCH_COORDINATES", "START_TOLERANCE", "Plan", "Planner", "PlanningResult"]
