"""A planned motion (:class:`Plan`) and the outcome of a search (:class:`PlanningResult`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..simulation import Trajectory

if TYPE_CHECKING:
    from .integration import TaskRun
    from .planner import Planner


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
        evaluations: Plan evaluations spent by the search (L-BFGS: by its line searches; its
            linearisations are counted in ``info["linearizations"]``; Powell: the values it asked
            for, of which ``info["repeated_evaluations"]`` were of a point it had asked for in
            the same round and came from memory, without integrating the plan again).
        iterations: Powell iterations, or L-BFGS iterations that lowered V_o.
        wall_time: Seconds of the search [s].
        plan: The optimised :class:`Plan`.
        initial_plan: The zero-self-motion :class:`Plan` (the initial solution).
        parameters: The optimised initial values [c_1; λ_g,1; ...].
        initial_parameters: The starting ones.
        history: Best V_o after each iteration.
        success: SciPy's flag (L-BFGS: it stopped on ``ftol``).
        message: SciPy's message (L-BFGS: why it stopped).
        failed_evaluations: Evaluations that hit a singular configuration or diverged (given ``penalty``).
        info: How the search started (``start``, the fit residuals of the starting arcs),
            its ``method``, ``coordinates`` and ``penalty``; Powell: each round's coordinates,
            conditioning, costs and evaluations, and ``repeated_evaluations``; L-BFGS: ``linearizations``,
            ``cut_evaluations`` (trial plans stopped at the line search's cut-off),
            ``gradient_norms`` (|∇_w V_o| per iteration), ``memory``, ``differences``.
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


def assemble_plan(planner: Planner, runs: list[TaskRun], wall: float, params, kind: str) -> Plan:
    """The :class:`Plan` of integrated task runs (full q with wheel angles, errors, slip, costs per task)."""
    r = planner.robot
    model = planner.model
    T, Q, QD, EE, IDX, ERR, SLIP, RATE, BETA, LAM, C = ([] for _ in range(11))
    comm = []
    costs = np.zeros(len(planner.tasks))
    for run, (i, s, _, _) in zip(runs, planner.segment_list, strict=True):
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
        if run is runs[-1] or planner.segment_list[len(C)][0] != i:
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
            "dt": planner.dt,
            "gain": planner.gain,
            "segments": planner.segments,
            "steps": [run.steps for run in runs],
        },
    )


__all__ = ["Plan", "PlanningResult", "assemble_plan"]
