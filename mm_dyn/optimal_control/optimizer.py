"""Whole-body trajectory optimisation of a mobile manipulator on Crocoddyl: :class:`TrajectoryOptimizer`.

The problem is the discrete optimal-control problem over N nodes of step dt = T/N,

.. math::
    \\min_{x_{0..N},\\, \\tau_{0..N-1}} \\sum_{k<N} dt\\,\\ell(x_k, \\tau_k, t_k) + \\ell_N(x_N, t_N)
    \\quad\\text{s.t.}\\quad x_{k+1} = \\Phi_{dt}(x_k, \\tau_k),\\ x_0 = [q_0; v_0],
    \\ \\tau^- \\le \\tau_k \\le \\tau^+

with x = [q; v], Φ the Euler or RK4 step of the reduced dynamics (see
:mod:`mm_dyn.optimal_control.action`), ℓ sums of :mod:`mm_dyn.optimal_control.costs`
terms and τ^± the URDF effort limits, solved by Crocoddyl's box-FDDP.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .._validation import as_positive
from ..exceptions import InvalidArgumentError
from ..simulation import Trajectory
from .action import IntegratedReducedModel, ReducedDynamicsModel, crocoddyl
from .costs import CostTerm, effort_limits

CostFactory = Callable[[], Sequence[CostTerm]]


@dataclass
class OptimizationResult:
    """What :meth:`TrajectoryOptimizer.solve` found.

    Attributes:
        trajectory: The optimal motion as a :class:`~mm_dyn.Trajectory` on the node times
            (N+1 samples; ``tau[N]`` repeats ``tau[N-1]``).
        xs: Node states x_k = [q; v], shape (N+1, n+nv).
        us: Controls τ_k, shape (N, nu) [N·m, N].
        converged: Whether FDDP stopped on its own tolerance (not on the iteration limit).
        iterations: FDDP iterations used.
        cost: Total cost at the solution.
        stop: FDDP's stopping criterion at the end.
        solve_time: Wall time of the solve [s].
    """

    trajectory: Trajectory
    xs: np.ndarray
    us: np.ndarray
    converged: bool
    iterations: int
    cost: float
    stop: float
    solve_time: float
    info: dict = field(default_factory=dict)


class TrajectoryOptimizer:
    """Torque-level trajectory optimisation through the reduced dynamics (box-FDDP).

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator` to optimise for.
        running_costs: A factory ``() -> [CostTerm, ...]`` called once per running node
            (so every node owns its terms; time-varying references are evaluated at the
            node's time), or a list of terms shared by every node.
        terminal_costs: The same for the terminal node (default: none).
        horizon: T [s].
        nodes: N, the number of running nodes (dt = T/N).
        model: Dynamics variant, ``"full"``, ``"no_coupling"`` or ``"decoupled"``.
        integrator: ``"euler"`` or ``"rk4"``.
        torque_bounds: Bound τ by the URDF effort limits (box-FDDP); otherwise unbounded FDDP.
        threshold: FDDP's stopping tolerance (``th_stop``).

    Example::

        from mm_dyn.optimal_control import FramePositionCost, TorqueRegularization, TrajectoryOptimizer
        opt = TrajectoryOptimizer(robot, lambda: [TorqueRegularization(1e-3)],
                                  lambda: [FramePositionCost(goal, 1e3)], horizon=3.0, nodes=60)
        result = opt.solve(q0, v0)
    """

    def __init__(
        self,
        robot,
        running_costs: CostFactory | Sequence[CostTerm],
        terminal_costs: CostFactory | Sequence[CostTerm] | None = None,
        *,
        horizon: float = 1.0,
        nodes: int = 50,
        model: str = "full",
        integrator: str = "rk4",
        torque_bounds: bool = True,
        threshold: float = 1e-9,
    ) -> None:
        self.robot = robot
        self.horizon = as_positive("horizon", horizon)
        if not isinstance(nodes, int | np.integer) or nodes < 1:
            raise InvalidArgumentError("nodes", nodes, "a positive integer number of running nodes")
        self.nodes = int(nodes)
        self.dt = self.horizon / self.nodes
        self.variant = robot._check_variant(model)
        self.integrator = integrator
        self.torque_bounds = bool(torque_bounds)
        self.running_models = [
            IntegratedReducedModel(
                ReducedDynamicsModel(robot, _costs(running_costs), model, torque_bounds), self.dt, integrator
            )
            for _ in range(self.nodes)
        ]
        self.terminal_model = IntegratedReducedModel(
            ReducedDynamicsModel(robot, _costs(terminal_costs), model, torque_bounds), 0.0, integrator
        )
        self.threshold = as_positive("threshold", threshold)
        self.t0 = 0.0
        self.set_time(0.0)
        x0 = np.concatenate([robot.neutral(), np.zeros(robot.nv)])
        self.problem = crocoddyl.ShootingProblem(x0, self.running_models, self.terminal_model)
        self.solver = crocoddyl.SolverBoxFDDP(self.problem) if torque_bounds else crocoddyl.SolverFDDP(self.problem)
        self.solver.th_stop = self.threshold
        self.u_lb = -effort_limits(robot) if torque_bounds else np.full(robot.nu, -np.inf)
        self.u_ub = -self.u_lb

    def set_time(self, t0: float) -> None:
        """Place the horizon at [t0, t0 + T]: every time-varying reference is evaluated at t0 + k dt."""
        self.t0 = float(t0)
        for k, m in enumerate([*self.running_models, self.terminal_model]):
            for c in m.differential.costs:
                c.set_time(self.t0 + k * self.dt)

    def set_input_offset(self, tau_b: np.ndarray | None) -> None:
        """Add τ_b ∈ R^{nu} (or one row per node, shape (N+1, nu)) to the controls in the dynamics (None: none).

        The model becomes x' = f(x, τ + τ_b): a known disturbance held over the horizon, for
        example the input-space equivalent S⁻¹ Fᵀ Jᵀ f of an external force f. Costs and the
        torque bounds still apply to τ.
        """
        models = [*self.running_models, self.terminal_model]
        if tau_b is None:
            for m in models:
                m.differential.input_offset = None
            return
        for m in models:  # every model refuses, or none is changed
            m.differential._check_input_offset(tau_b)
        arr = np.asarray(tau_b, dtype=float)
        if arr.ndim == 2:
            if arr.shape != (len(models), self.robot.nu) or not np.isfinite(arr).all():
                raise InvalidArgumentError(
                    "tau_b", arr.shape, f"finite offsets of shape ({len(models)}, {self.robot.nu})"
                )
            rows = list(arr)
        else:
            rows = [self.robot._check_tau(arr)] * len(models)
        for m, row in zip(models, rows, strict=True):
            m.differential.input_offset = row

    def initial_guess(self, q0: np.ndarray, v0: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The state held at x0 and τ holding the robot at rest there (S τ = -C(q0, 0)), clipped to the bounds."""
        r = self.robot
        x0 = np.concatenate([q0, v0])
        try:
            u0 = r.inverse_dynamics(q0, np.zeros(r.nv), np.zeros(r.nv), model=self.variant)
        except Exception:  # under-actuated: no input holds the robot at rest
            u0 = np.zeros(r.nu)
        u0 = np.clip(u0, self.u_lb, self.u_ub)
        return [x0.copy() for _ in range(self.nodes + 1)], [u0.copy() for _ in range(self.nodes)]

    def solve(
        self,
        q0: np.ndarray,
        v0: np.ndarray,
        *,
        t0: float = 0.0,
        max_iterations: int = 100,
        init_xs: Sequence[np.ndarray] | None = None,
        init_us: Sequence[np.ndarray] | None = None,
        regularization: float = 1e-9,
    ) -> OptimizationResult:
        """Solve from x0 = [q0; v0] at time t0 [s].

        Args:
            q0: Initial minimal coordinates, shape (n,).
            v0: Initial reduced velocity, shape (nv,).
            t0: Time of the first node (time-varying references are evaluated from it).
            max_iterations: FDDP iteration limit.
            init_xs, init_us: Warm start (N+1 states, N controls); default :meth:`initial_guess`.
            regularization: Initial regularisation of the backward pass.
        """
        r = self.robot
        q0 = r._check_q(q0)
        v0 = r._check_v(v0, "v0")
        if t0 != self.t0:
            self.set_time(t0)
        xs_guess, us_guess = self.initial_guess(q0, v0)
        if init_xs is not None:
            xs_guess = [np.asarray(x, dtype=float) for x in init_xs]
            xs_guess[0] = np.concatenate([q0, v0])
        if init_us is not None:
            us_guess = [np.asarray(u, dtype=float) for u in init_us]
        if len(xs_guess) != self.nodes + 1 or len(us_guess) != self.nodes:
            raise InvalidArgumentError(
                "init_xs/init_us", (len(xs_guess), len(us_guess)), f"{self.nodes + 1} states and {self.nodes} controls"
            )
        self.problem.x0 = np.concatenate([q0, v0])
        start = time.perf_counter()
        self.solver.solve(xs_guess, us_guess, int(max_iterations), False, regularization)
        wall = time.perf_counter() - start
        return self._result(wall)

    def _result(self, wall: float) -> OptimizationResult:
        r, s = self.robot, self.solver
        xs = np.array(s.xs)
        us = np.array(s.us)
        converged = bool(s.stop < self.threshold)
        t = self.t0 + self.dt * np.arange(self.nodes + 1)
        q, v = xs[:, : r.n], xs[:, r.n :]
        tau = np.vstack([us, us[-1:]])
        qdot = np.array([r.constraint.basis_at(qk) @ vk for qk, vk in zip(q, v, strict=True)])
        ee = np.array([r._placement(qk, r.ee_frame_id).translation.copy() for qk in q])
        info = {"solver": type(s).__name__, "integrator": self.integrator, "dt": self.dt, "model": self.variant}
        traj = Trajectory(r, t, q, v, qdot, tau, ee, wall, info)
        return OptimizationResult(traj, xs, us, converged, int(s.iter), float(s.cost), float(s.stop), wall, info)


def _costs(spec) -> list[CostTerm]:
    if spec is None:
        return []
    if callable(spec):
        spec = spec()
    out = list(spec)
    for c in out:
        if not isinstance(c, CostTerm):
            raise InvalidArgumentError("costs", c, "CostTerm instances (or a factory returning a list of them)")
    return out


__all__ = ["OptimizationResult", "TrajectoryOptimizer"]
