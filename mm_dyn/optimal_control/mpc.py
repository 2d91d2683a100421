"""Model-predictive control through the reduced dynamics, a controller for :func:`mm_dyn.simulate`.

A sampled-data controller: τ is computed at the sampling instants t_j = j·P from the
plant state there and held (zero-order hold) until t_{j+1}; see
:mod:`mm_dyn.optimal_control.replay` for how the Runge-Kutta stages of
:func:`mm_dyn.simulate` are told apart.
"""

from __future__ import annotations

import math
import time

import numpy as np

from mm_dyn.controllers.base import Controller, as_state

from .._validation import as_positive
from ..exceptions import InvalidArgumentError
from .optimizer import TrajectoryOptimizer
from .replay import _SampleAndHold


class MPCController(Controller):
    """Receding-horizon control through the reduced dynamics: a controller ``(t, q, v) -> τ``.

    At every sampling instant t_j = j·P it solves the problem of
    :class:`~mm_dyn.optimal_control.TrajectoryOptimizer` over [t_j, t_j + T] from the
    measured state, warm-started from the previous solution shifted by P, with a fixed
    budget of box-FDDP iterations, and applies τ_0 until t_{j+1}.

    Args:
        robot: The robot the controller believes in (may differ from the simulated plant).
        running_costs, terminal_costs: Cost factories (see :class:`TrajectoryOptimizer`);
            time-varying references are evaluated at each node's absolute time.
        horizon: T [s].
        nodes: N (node step dt = T/N).
        period: Sampling period P ≤ dt [s] (default dt).
        model: Dynamics variant of the controller's model.
        integrator: ``"euler"`` (default, fast) or ``"rk4"``.
        iterations: FDDP iterations per sampling instant.
        first_iterations: FDDP iterations of the first (cold) solve.
        torque_bounds: Bound τ by the URDF effort limits.
        regularization: Initial regularisation μ of the backward pass in each warm-started
            solve (Crocoddyl adds μ I to Q_uu and to V_xx); the cold first solve keeps the
            optimiser's 1e-9. With one iteration per period each solve takes one Gauss-Newton
            step and applies its first control. Where the costs leave directions almost free (a redundant robot tracking
            only its end effector, with a light torque cost: Q_uu ≈ w_τ dt ≈ 2e-5 there), that
            step overshoots and the applied torque alternates from one period to the next
            (±0.27 N·m on the joints of planar_2dof tracking the 5.3 circle with μ = 1e-9);
            μ = 1e-4 damps the step and removes it, at no cost in solve time.
        disturbance: Optional ``(t_k, q, v) -> τ_b`` evaluated at each sampling instant for every
            node time t_k with the measured (q, v): a known input-space disturbance in the model,
            x' = f(x, τ + τ_b(t_k)) (see :meth:`TrajectoryOptimizer.set_input_offset`).

    Raises:
        InvalidArgumentError: a bad horizon, node count, iteration count or regularisation; a
            ``disturbance`` with the stability terms among the costs (they take no input offset).

    Attributes:
        solve_times: Wall time of each sampling instant's solve, including the warm start
            and the reference updates [s].
        solve_cpu_times: CPU time of the calling thread for each solve [s] (one core; not
            inflated by other processes on a shared machine).
        iterations_used: FDDP iterations of each solve.
    """

    law_name = "MPC"

    def __init__(
        self,
        robot,
        running_costs,
        terminal_costs=None,
        *,
        horizon: float = 1.0,
        nodes: int = 50,
        period: float | None = None,
        model: str = "full",
        integrator: str = "euler",
        iterations: int = 1,
        first_iterations: int = 50,
        torque_bounds: bool = True,
        regularization: float = 1e-4,
        disturbance=None,
    ) -> None:
        super().__init__(robot, model)
        real = isinstance(regularization, int | float | np.integer | np.floating) and not isinstance(
            regularization, bool
        )
        if not (real and 0.0 <= regularization < math.inf):
            raise InvalidArgumentError("regularization", regularization, "a finite regularisation μ ≥ 0")
        self.regularization = float(regularization)
        if disturbance is not None and not callable(disturbance):
            raise InvalidArgumentError("disturbance", disturbance, "a callable (t, q, v) -> tau_b or None")
        self.disturbance = disturbance
        self.optimizer = TrajectoryOptimizer(
            robot,
            running_costs,
            terminal_costs,
            horizon=horizon,
            nodes=nodes,
            model=model,
            integrator=integrator,
            torque_bounds=torque_bounds,
        )
        if disturbance is not None:  # refused now, not at the first period: the stability terms take no offset
            for m in [*self.optimizer.running_models, self.optimizer.terminal_model]:
                m.differential._check_input_offset(np.zeros(robot.nu))
        self.period = self.optimizer.dt if period is None else as_positive("period", period)
        if self.period > self.optimizer.dt * (1 + 1e-9):
            raise InvalidArgumentError(
                "period",
                period,
                f"a sampling period no longer than the node step T/N = {self.optimizer.dt:g} s (τ_0 would be "
                "held longer than the optimiser assumes); use more nodes or a longer horizon",
            )
        if not isinstance(iterations, int | np.integer) or iterations < 1:
            raise InvalidArgumentError("iterations", iterations, "a positive number of FDDP iterations")
        self.iterations = int(iterations)
        self.first_iterations = int(first_iterations)
        self.reset()

    def reset(self) -> None:
        """Forget the warm start and the statistics (before a new run)."""
        self._hold = _SampleAndHold(self.period)
        self._xs = None
        self._us = None
        self._u = np.zeros(self.robot.nu)
        self.solve_times: list[float] = []
        self.solve_cpu_times: list[float] = []
        self.iterations_used: list[int] = []
        self.sample_times: list[float] = []

    def _warm_start(self, t: float):
        """Previous solution shifted to start at t: states interpolated linearly, each control from the
        nearest node of the previous solution (the last node held)."""
        opt = self.optimizer
        if self._xs is None:
            return None, None
        shift = (t - self._t_prev) / opt.dt
        k = np.arange(opt.nodes + 1) + shift
        i0 = np.clip(np.floor(k).astype(int), 0, opt.nodes)
        i1 = np.minimum(i0 + 1, opt.nodes)
        w = np.clip(k - i0, 0.0, 1.0)[:, None]
        xs = (1 - w) * self._xs[i0] + w * self._xs[i1]
        us = self._us[np.clip(np.floor(k[:-1] + 0.5).astype(int), 0, opt.nodes - 1)]
        return list(xs), list(us)

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self._hold.new_sample(t):
            q, v = as_state(self.robot, q, v)
            start, cpu = time.perf_counter(), time.thread_time()
            xs, us = self._warm_start(t)
            cold = xs is None
            if self.disturbance is not None:
                opt = self.optimizer
                times = t + opt.dt * np.arange(opt.nodes + 1)
                self.optimizer.set_input_offset(np.array([self.disturbance(tk, q, v) for tk in times]))
            res = self.optimizer.solve(
                q,
                v,
                t0=t,
                max_iterations=self.first_iterations if cold else self.iterations,
                init_xs=xs,
                init_us=us,
                **({} if cold else {"regularization": self.regularization}),
            )
            self._xs, self._us, self._t_prev = res.xs, res.us, t
            self._u = np.clip(res.us[0], self.optimizer.u_lb, self.optimizer.u_ub)
            self.solve_times.append(time.perf_counter() - start)
            self.solve_cpu_times.append(time.thread_time() - cpu)
            self.iterations_used.append(res.iterations)
            self.sample_times.append(t)
        return self._u


__all__ = ["MPCController"]
