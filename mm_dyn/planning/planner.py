"""The multi-task planner (Section 3): plan evaluation for given [c; λ_g](t0) per task, and Powell's search.

A plan is a sequence of tasks; task i starts from task i-1's final configuration
(the commutation configuration) and is integrated from its free initial values
[c_i; λ_g,i](t_i0), r_i + k numbers (n - m_i in the paper's count). The total cost

.. math:: V_o = \\sum_i \\mu_i \\int_{t_{i0}}^{t_{if}} V_i(q, \\dot q)\\,dt \\qquad (16)

is a smooth function of these numbers, which :meth:`Planner.optimize` minimises
with SciPy's Powell method. The initial solution is the one with zero
self-motion throughout, q' = J_e⁺ [x_d'; 0] (:meth:`Planner.evaluate_pseudoinverse`).

When β is stiff against Σ (large static forces), the Euler-Lagrange flow grows
like exp(ρ t) along the self-motions and one set of initial values per task is
hopeless to shoot with: ``segments`` cuts each task into sub-tasks with their own
free initial values (:meth:`Planner.suggest_segments` picks them from ρ). Powell
then moves the segment end configurations rather than the raw initial values
(:class:`~mm_dyn.planning.shooting.NodeCoordinates`, ``coordinates="nodes"``) and
can start from the arcs fitted through a motion (``start=``): the gradient-projection
plan, or any plan, such as a coarse direct transcription (:func:`~mm_dyn.planning.transcribe`).
The search converges locally: on the stiff problem of Section 5.1 the start
decides how close to the optimum it gets in a given budget.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._validation import as_positive, as_vector
from ..exceptions import InvalidArgumentError, MmDynError, ShapeError
from ..simulation import Trajectory
from ._kinematics import is_planar
from .esmv import PlanningModel, TaskRun, TaskSystem, integrate_task, integrate_task_adaptive, orthonormal_columns
from .task import Task

#: Integrators of the planner.
INTEGRATORS: tuple[str, ...] = ("dopri5", "rk4")

#: Coordinates in which :meth:`Planner.optimize` lets Powell move.
SEARCH_COORDINATES: tuple[str, ...] = ("nodes", "initial-values")

_START_OPTIONS = "'zero', 'gradient-projection' or a motion (a Plan, a LocalPlan, an object with t and q)"

#: Largest |f(q0) - x_d(t0)| [m] (and jump of x_d between tasks) the planner accepts.
START_TOLERANCE = 1e-6


@dataclass
class Plan:
    """A planned motion: the full q(t) with reconstructed wheel angles, and its costs.

    Attributes:
        robot: The robot.
        t: Sample times [s], shape (N,); a commutation time appears twice (end of
            one task, start of the next: q is continuous, q' jumps).
        q: Full configurations (N, n_robot), wheel angles integrated from the rolling constraints.
        qdot: Full velocities (N, n_robot) (wheel speeds from ``robot.complete_qdot``).
        ee_position: End-effector world position (N, 3) [m], from ``robot.end_effector_position``.
        task_index: Task of each sample, shape (N,).
        path_error: ‖x_d(t) - f(q)‖ over the task's rows at each sample [m], shape (N,).
        no_slip_violation: max_j |A(q) q'|_j with the robot's full wheel constraint
            matrix A (rolling and lateral no-slip) at each sample [m/s], shape (N,).
        rate: V_i(q, q') at each sample (without μ_i), shape (N,).
        beta: β_i(q) at each sample, shape (N,).
        lambda_g: λ_g at each sample, shape (N, k).
        self_motion: Per shooting segment (per task when ``segments=1``), the
            self-motion vector c at its samples (N_j, r) in the transported orthonormal basis.
        task_costs: μ_i ∫ V_i dt per task, shape (n_tasks,).
        total_cost: V_o = Σ task_costs (16).
        commutation_configurations: Full q at the end of each task, shape (n_tasks, n_robot)
            (q_{1,f}, ..., q_{N,f}; the first n_tasks - 1 are where tasks hand over).
        parameters: The initial values [c_1; λ_g,1; c_2; ...] that produced the plan.
        planned: Names of the planned coordinates.
        wall_time: Seconds spent integrating.
        info: Step counts and settings.
    """

    robot: object
    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    ee_position: np.ndarray
    task_index: np.ndarray
    path_error: np.ndarray
    no_slip_violation: np.ndarray
    rate: np.ndarray
    beta: np.ndarray
    lambda_g: np.ndarray
    self_motion: tuple[np.ndarray, ...]
    task_costs: np.ndarray
    total_cost: float
    commutation_configurations: np.ndarray
    parameters: np.ndarray
    planned: tuple[str, ...]
    wall_time: float = 0.0
    info: dict = field(default_factory=dict)

    @property
    def max_path_error(self) -> float:
        """Largest end-effector path error along the plan [m]."""
        return float(self.path_error.max())

    @property
    def max_no_slip_violation(self) -> float:
        """Largest wheel-constraint violation along the plan [m/s]."""
        return float(self.no_slip_violation.max()) if self.no_slip_violation.size else 0.0

    @property
    def largest_velocity_jump(self) -> float:
        """Largest ‖Δq'‖ of the kinematic coordinates at a cut between shooting segments of one task [m/s, rad/s].

        At an optimum of V_o the velocity is continuous inside a task (Weierstrass-Erdmann),
        so this measures how far a segmented plan is from one Euler-Lagrange arc per task;
        0 with one segment per task. Jumps where one task hands over to the next are not counted.
        """
        cut = np.flatnonzero((np.diff(self.t) == 0) & (np.diff(self.task_index) == 0))
        if cut.size == 0:
            return 0.0
        kin = np.asarray(self.robot.kinematic_indices)
        d = self.qdot[cut + 1][:, kin] - self.qdot[cut][:, kin]
        return float(np.linalg.norm(d, axis=1).max())

    @property
    def q_kinematic(self) -> np.ndarray:
        """Kinematic coordinates q[:, robot.kinematic_indices], shape (N, n_k)."""
        return self.q[:, self.robot.kinematic_indices]

    def to_trajectory(self) -> Trajectory:
        """The plan as a :class:`~mm_dyn.Trajectory` (for :func:`mm_dyn.viz.export_html` and friends).

        Duplicate commutation samples are dropped (the later one is kept); v is
        q'[independent_indices]; tau is zero (a kinematic plan carries no inputs).
        """
        keep = np.ones(len(self.t), dtype=bool)
        keep[:-1] = np.diff(self.t) > 0
        r = self.robot
        qd = self.qdot[keep]
        return Trajectory(
            r,
            self.t[keep].copy(),
            self.q[keep].copy(),
            qd[:, r.independent_indices].copy(),
            qd.copy(),
            np.zeros((int(keep.sum()), r.nu)),
            self.ee_position[keep].copy(),
            self.wall_time,
            {"source": "mm_dyn.planning", **self.info},
        )


@dataclass
class PlanningResult:
    """The outcome of :meth:`Planner.optimize`.

    Attributes:
        initial_cost: V_o of the initial solution: zero self-motion throughout
            (:meth:`Planner.evaluate_pseudoinverse`).
        start_cost: V_o of the plan at the starting initial values of the search (see
            :meth:`Planner.starting_values`).
        final_cost: V_o of the optimised plan.
        evaluations: Plan evaluations spent by the search.
        iterations: Powell iterations.
        wall_time: Seconds of the search [s].
        plan: The optimised :class:`Plan`.
        initial_plan: The zero-self-motion :class:`Plan` (the initial solution).
        parameters: The optimised initial values [c_1; λ_g,1; ...].
        initial_parameters: The starting ones.
        history: Best V_o after each Powell iteration.
        success: SciPy's flag.
        message: SciPy's message.
        failed_evaluations: Evaluations that hit a singular configuration or diverged (given ``penalty``).
        info: How the search started (``start``, the fit residuals of the starting arcs)
            and each round's coordinates, conditioning, costs and evaluations.
    """

    initial_cost: float
    start_cost: float
    final_cost: float
    evaluations: int
    iterations: int
    wall_time: float
    plan: Plan
    initial_plan: Plan
    parameters: np.ndarray
    initial_parameters: np.ndarray
    history: list[float]
    success: bool
    message: str
    failed_evaluations: int = 0
    info: dict = field(default_factory=dict)

    @property
    def improvement(self) -> float:
        """Relative decrease 1 - final/initial."""
        return 1.0 - self.final_cost / self.initial_cost if self.initial_cost else 0.0


class Planner:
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

        With ``coordinates`` (a :class:`~mm_dyn.planning.shooting.NodeCoordinates`),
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
        return self._plan(runs, wall, params, "euler-lagrange")

    def evaluate_pseudoinverse(self) -> Plan:
        """The initial solution: zero self-motion throughout, q' = J_e⁺ [x_d' + K_p (x_d - f); 0] (c ≡ 0, λ_g ≡ 0)."""
        params = self.initial_parameters()
        runs, wall, _ = self._integrate(params, record=True, euler_lagrange=False)
        return self._plan(runs, wall, params, "zero self-motion")

    def _plan(self, runs: list[TaskRun], wall: float, params, kind: str) -> Plan:
        r = self.robot
        model = self.model
        T, Q, QD, EE, IDX, ERR, SLIP, RATE, BETA, LAM, C = ([] for _ in range(11))
        comm = []
        costs = np.zeros(len(self.tasks))
        for run, (i, s, _, _) in zip(runs, self.segment_list, strict=True):
            costs[i] += run.cost
            for j in range(len(run.t)):
                qf = model.full_q(run.q[j], run.wheels[j] if run.wheels.size else None)
                qdf = model.full_qdot(run.q[j], run.qdot[j])
                ee = r.end_effector_position(qf, model.kin.frame)
                T.append(run.t[j])
                Q.append(qf)
                QD.append(qdf)
                EE.append(ee)
                IDX.append(i)
                ERR.append(float(np.linalg.norm(ee[s.rows] - run.xd[j])))
                A = r.constraint_matrix(qf)
                SLIP.append(float(np.abs(A @ qdf).max()) if A.size else 0.0)
                RATE.append(run.rate[j] / s.mu)
                BETA.append(run.beta[j])
                LAM.append(run.lambda_g[j])
            C.append(run.c.copy())
            if run is runs[-1] or self.segment_list[len(C)][0] != i:
                comm.append(Q[-1].copy())
        return Plan(
            robot=r,
            t=np.array(T),
            q=np.array(Q),
            qdot=np.array(QD),
            ee_position=np.array(EE),
            task_index=np.array(IDX, dtype=int),
            path_error=np.array(ERR),
            no_slip_violation=np.array(SLIP),
            rate=np.array(RATE),
            beta=np.array(BETA),
            lambda_g=np.array(LAM).reshape(len(T), model.k),
            self_motion=tuple(C),
            task_costs=costs,
            total_cost=float(costs.sum()),
            commutation_configurations=np.array(comm),
            parameters=np.array(params, dtype=float).copy(),
            planned=model.names,
            wall_time=wall,
            info={
                "kind": kind,
                "dt": self.dt,
                "gain": self.gain,
                "segments": self.segments,
                "steps": [run.steps for run in runs],
            },
        )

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

    def optimize(
        self,
        x0=None,
        *,
        start: str | object = "zero",
        coordinates: str = "initial-values",
        maxiter: int | None = None,
        maxfev: int | None = None,
        xtol: float = 1e-3,
        ftol: float = 1e-6,
        direc: np.ndarray | None = None,
        precondition: bool | None = None,
        rounds: int = 1,
        round_tol: float = 1e-4,
        step: float = 0.1,
        hessian_step: float = 1e-3,
        penalty: float | None = None,
        progress: bool | None = None,
        callback: Callable[[np.ndarray, float], None] | None = None,
    ) -> PlanningResult:
        """Search the initial values [c; λ_g](t0) of every segment with Powell's method (scipy.optimize.minimize).

        Every plan the search evaluates is the plan of some initial values (the
        paper's free parameters): it keeps the path and the no-slip constraint, and
        its V_o is integrated exactly. What the options change is where the search
        starts and in which coordinates Powell moves.

        Args:
            x0: Starting initial values (overrides ``start``).
            start: Where the search starts (see :meth:`starting_values`): ``"zero"``
                (default, the paper's), ``"gradient-projection"`` (the arcs fitted through
                a cheap local plan that descends β), or a motion to fit the arcs through
                (a coarse :func:`~mm_dyn.planning.transcribe` result, a :class:`Plan`, ...).
            coordinates: ``"initial-values"`` (default, the paper's): Powell moves
                [c; λ_g] directly; ``"nodes"``: Powell moves the segment end
                configurations (:class:`~mm_dyn.planning.shooting.NodeCoordinates`,
                re-linearised at the best plan every round), which keeps a change of
                one segment from dragging the later ones along when β is stiff and the
                task is cut into segments. Linearising costs 2(r+k) + 2(n-m)
                integrations of every segment per round.
            maxiter: Powell iterations (sweeps over all directions) per round; ``None``: SciPy's default.
            maxfev: Plan evaluations per round; ``None``: SciPy's default.
            xtol, ftol: SciPy's Powell tolerances (line-search step; relative cost decrease).
            direc: Initial direction set (rows); overrides ``step`` and ``precondition``.
            precondition: Start each round's Powell from the eigenvectors of a
                finite-difference Hessian of V_o in the search coordinates, each scaled by
                min(1, 1/sqrt(|eig|)) (n(n+1)/2 + n + 1 extra evaluations); ``None``: on
                for ``"initial-values"``, off for ``"nodes"`` (which start from ``step``
                times the unit vectors).
            rounds: Powell runs; each after the first restarts from the best plan
                (re-linearised, or with a new preconditioning Hessian); the rounds stop
                early once one lowers V_o by less than ``round_tol`` relative.
            round_tol: Relative decrease below which no further round is run.
            step: Length of the initial Powell directions in node coordinates [m or rad].
            hessian_step: Step of the finite-difference Hessian.
            penalty: Cost returned for initial values whose plan meets a singular
                configuration or diverges, and the running cost at which a plan
                evaluation gives up (default: 10·V_o of the initial solution + 1).
            progress: Show progress (tqdm bar, or printed lines without tqdm); ``None``:
                only on an interactive terminal.
            callback: Called after each Powell iteration with (initial values of the best plan, V_o).

        Returns:
            The :class:`PlanningResult`.

        Raises:
            InvalidArgumentError: an unknown ``start`` or ``coordinates``.
        """
        from scipy.optimize import minimize

        from .shooting import NodeCoordinates

        if coordinates not in SEARCH_COORDINATES:
            raise InvalidArgumentError("coordinates", coordinates, f"one of {SEARCH_COORDINATES}")
        start_time = time.perf_counter()
        initial_plan = self.evaluate_pseudoinverse()
        if x0 is None:
            x0, info = self.starting_values(start)
        else:
            x0, info = as_vector("x0", x0, self.n_parameters), {"start": "x0"}
        info["coordinates"] = coordinates
        try:
            v_start = self.cost(x0)
        except MmDynError:
            v_start = math.inf
        v_init = min(v_start, initial_plan.total_cost)
        if penalty is None:
            penalty = 10.0 * abs(initial_plan.total_cost) + 1.0
        if progress is None:
            progress = sys.stderr.isatty()
        if precondition is None:
            precondition = coordinates == "initial-values"
        bar = _Progress(progress, v_init)
        best_x = np.array(x0, dtype=float)
        state = {"evals": 0, "failed": 0, "best": v_start if math.isfinite(v_start) else math.inf, "x": best_x}
        history: list[float] = [v_init]
        current: dict = {"coordinates": None}

        def objective(z: np.ndarray) -> float:
            state["evals"] += 1
            try:
                with np.errstate(over="ignore", invalid="ignore"):
                    runs, _, used = self._integrate(
                        z, record=False, cost_limit=penalty, coordinates=current["coordinates"]
                    )
                val = float(sum(r.cost for r in runs))
            except MmDynError:
                val, used = math.inf, None
            if not math.isfinite(val):
                state["failed"] += 1
                val = penalty
            elif val < state["best"]:
                state["best"], state["x"] = val, used
            bar.update(state["evals"], state["best"])
            return val

        def cb(xk: np.ndarray) -> None:
            history.append(state["best"])
            bar.iteration(len(history) - 1, state["best"])
            if callback is not None:
                callback(np.array(state["x"]), state["best"])

        nit, success, message = 0, False, ""
        round_info: list[dict] = []
        for _ in range(max(1, int(rounds))):
            v_before = state["best"]
            options: dict = {"xtol": xtol, "ftol": ftol}
            if maxiter is not None:
                options["maxiter"] = int(maxiter)
            if maxfev is not None:
                options["maxfev"] = int(maxfev)
            if coordinates == "nodes":
                try:
                    current["coordinates"] = NodeCoordinates.linearize(self, state["x"])
                except MmDynError:
                    current["coordinates"] = None  # the best plan cannot be linearised: raw initial values
                z0 = np.zeros(self.n_parameters) if current["coordinates"] is not None else np.array(state["x"])
                rinfo = {
                    "coordinates": "nodes" if current["coordinates"] is not None else "initial-values",
                    "condition": None
                    if current["coordinates"] is None
                    else [float(c) for c in current["coordinates"].condition],
                }
            else:
                z0 = np.array(state["x"])
                rinfo = {"coordinates": "initial-values"}
            if direc is not None:
                options["direc"] = np.asarray(direc, dtype=float)
            elif precondition:
                d = _preconditioned_directions(objective, z0, hessian_step, penalty)
                if d is not None:
                    options["direc"] = d
            if "direc" not in options and rinfo["coordinates"] == "nodes":
                options["direc"] = step * np.eye(self.n_parameters)
            objective(z0)
            evals_before = state["evals"]
            res = minimize(objective, z0, method="Powell", options=options, callback=cb)
            nit += int(res.nit)
            success, message = bool(res.success), str(res.message)
            rinfo.update(start_cost=v_before, final_cost=state["best"], evaluations=state["evals"] - evals_before)
            round_info.append(rinfo)
            if not math.isfinite(v_before) or v_before - state["best"] <= round_tol * abs(v_before):
                break
        bar.close()
        info["rounds"] = round_info
        x_best = np.array(state["x"], dtype=float)
        plan = self.evaluate(x_best)
        return PlanningResult(
            initial_cost=initial_plan.total_cost,
            start_cost=v_start,
            final_cost=plan.total_cost,
            evaluations=state["evals"],
            iterations=nit,
            wall_time=time.perf_counter() - start_time,
            plan=plan,
            initial_plan=initial_plan,
            parameters=x_best,
            initial_parameters=np.array(x0),
            history=history,
            success=success,
            message=message,
            failed_evaluations=state["failed"],
            info=info,
        )


def _preconditioned_directions(fun, x: np.ndarray, h: float, penalty: float) -> np.ndarray | None:
    """Eigenvectors of a forward-difference Hessian of ``fun`` at x, scaled by min(1, 1/sqrt(|eig|)) (rows)."""
    n = x.size
    f0 = fun(x)
    fi = np.empty(n)
    for i in range(n):
        e = np.zeros(n)
        e[i] = h
        fi[i] = fun(x + e)
    H = np.empty((n, n))
    for i in range(n):
        for j in range(i, n):
            e = np.zeros(n)
            e[i] += h
            e[j] += h
            H[i, j] = H[j, i] = (fun(x + e) - fi[i] - fi[j] + f0) / (h * h)
    if not np.isfinite(H).all() or max(f0, fi.max()) >= penalty:
        return None
    w, V = np.linalg.eigh(0.5 * (H + H.T))
    scale = np.minimum(1.0, 1.0 / np.sqrt(np.maximum(np.abs(w), 1e-12)))
    return (V * scale).T


class _Progress:
    """Progress of the Powell search: a tqdm bar, or a printed line per iteration."""

    def __init__(self, enabled: bool, v0: float) -> None:
        self.enabled = enabled
        self.bar = None
        if not enabled:
            return
        try:
            from tqdm.auto import tqdm
        except ImportError:
            print(f"Powell search: initial V_o = {v0:.6g}", file=sys.stderr)
            return
        self.bar = tqdm(desc="Powell", unit="plan", file=sys.stderr)
        self.bar.set_postfix_str(f"V_o={v0:.6g}")

    def update(self, evals: int, best: float) -> None:
        if self.bar is not None:
            self.bar.update(1)
            if evals % 10 == 0:
                self.bar.set_postfix_str(f"V_o={best:.6g}")

    def iteration(self, it: int, best: float) -> None:
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.set_postfix_str(f"iter {it}, V_o={best:.6g}")
        else:
            print(f"Powell iteration {it}: V_o = {best:.6g}", file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


__all__ = ["INTEGRATORS", "SEARCH_COORDINATES", "START_TOLERANCE", "Plan", "Planner", "PlanningResult"]
