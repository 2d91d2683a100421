"""Crocoddyl action models of the reduced dynamics of a mobile manipulator.

State x = [q; v] ∈ R^{n+nv} (minimal coordinates and reduced velocity), control τ ∈ R^{nu}.

- :func:`differential_action_model` → a ``crocoddyl.DifferentialActionModelAbstract`` whose
  ``calc`` returns the reduced acceleration v' of K v' = S τ + C (Eq. 11) and the running
  cost, and whose ``calcDiff`` returns ∂v'/∂x, ∂v'/∂τ (analytic, see
  :mod:`mm_dyn.derivatives`) and the cost derivatives;
- :func:`integrated_action_model` → a ``crocoddyl.ActionModelAbstract`` that advances
  x' = f(x, τ) = [F(q) v; v'] over dt with explicit Euler, x⁺ = x + dt f(x, τ), or classical
  Runge-Kutta 4 with τ held over the step, and charges dt·ℓ(x, τ).

Crocoddyl's own integrated models assume q' = v; here q' = F(q) v, so the integration
and its Jacobians (∂x⁺/∂x, ∂x⁺/∂τ by the chain rule through every stage) are written out.
Where F depends on the heading alone (a constraint constant in the platform frame) the
q' rows of ∂f/∂x are (∂F/∂phi v) e_phiᵀ and F; with casters, F(q) also depends on the
swivel angles and they are ∂(F(q) v)/∂q = [∂F/∂q_k v]_k and F, with ∂v'/∂x from
:mod:`mm_dyn.general_derivatives`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..exceptions import InvalidArgumentError, SingularConfigurationError
from ..general_derivatives import forward_derivatives as _forward_general
from ._crocoddyl import require_crocoddyl
from .costs import CostEvaluation, CostTerm, effort_limits
from .ground_costs import GroundCosts

crocoddyl = require_crocoddyl()

INTEGRATORS: tuple[str, ...] = ("euler", "rk4")


def reduced_state(robot):
    """``crocoddyl.StateVector`` of x = [q; v] with nq = n and nv = nv of the robot."""
    state = crocoddyl.StateVector(robot.n + robot.nv)
    state.nq = robot.n
    state.nv = robot.nv
    return state


def _costs_value(costs, q, v, u) -> float:
    return sum(c.value(q, v, u) for c in costs)


def _offer_dynamics(costs, q, v, u, vdot=None, derivatives=None) -> None:
    """Hand the node's full-model v' (and derivatives) to the terms that reuse them (the stability terms)."""
    for c in costs:
        offer = getattr(c, "offer_dynamics", None)
        if offer is not None:
            offer(q, v, u, vdot, derivatives)


def _costs_derivatives(costs, nx, nu, q, v, u):
    acc = CostEvaluation(0.0, np.zeros(nx), np.zeros(nu), np.zeros((nx, nx)), np.zeros((nu, nu)), np.zeros((nx, nu)))
    for c in costs:
        c.accumulate(q, v, u, acc)
    return acc.value, acc.Lx, acc.Lu, acc.Lxx, acc.Luu, acc.Lxu


class ReducedDynamicsModel(crocoddyl.DifferentialActionModelAbstract):
    """Differential action model: xout = v'(q, v, τ) of the reduced dynamics, cost Σ ℓ_i(x, τ).

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator` the optimiser believes in.
        costs: Cost terms (bound to ``robot`` here).
        model: Dynamics variant, ``"full"``, ``"no_coupling"`` or ``"decoupled"``.
        torque_bounds: Use the URDF effort limits as the control bounds (box-FDDP).
    """

    def __init__(self, robot, costs: Sequence[CostTerm], model: str = "full", torque_bounds: bool = True) -> None:
        crocoddyl.DifferentialActionModelAbstract.__init__(self, reduced_state(robot), robot.nu, 1)
        self.robot = robot
        self.variant = robot._check_variant(model)
        self._input_offset = None
        self._reusable = False  # set with the costs below and by the input_offset setter
        # F(q) of more than the heading (casters): the general chain rule of mm_dyn.general_derivatives
        self._general = robot._general_basis()
        if not self._general:
            robot._basis_parts()  # raises for robots whose F the derivatives do not cover
        self.costs = list(costs)
        for c in self.costs:
            if not isinstance(c, CostTerm):
                raise InvalidArgumentError("costs", c, "CostTerm instances from mm_dyn.optimal_control")
            c.bind(robot)
        # the node's dynamics are the ground terms' (full model, no input offset): they may reuse them
        self._offers = any(hasattr(c, "offer_dynamics") for c in self.costs)
        self._reusable = self._offers and self.variant == "full"
        #: The stability terms' shared :class:`~mm_dyn.optimal_control.stability.GroundTerms`, whose one KKT
        #: solve gives a node's v' and its ground values together (full model, no input offset), or None.
        self._ground_terms = next((c.terms for c in self.costs if hasattr(c, "offer_dynamics")), None)
        #: The stability terms valued together (:mod:`mm_dyn.optimal_control.ground_costs`), the other terms apart.
        ground = [c for c in self.costs if hasattr(c, "offer_dynamics")]
        self._ground_costs = GroundCosts(ground) if ground else None
        self._other_costs = [c for c in self.costs if not hasattr(c, "offer_dynamics")]
        if torque_bounds:
            lim = effort_limits(robot)
            self.u_lb = -lim
            self.u_ub = lim

    def _split(self, x):
        n = self.robot.n
        return x[:n], x[n:]

    def calc(self, data, x, u=None):
        q, v = self._split(x)
        if u is None:  # terminal node: no dynamics, cost of the state alone
            data.cost = _costs_value(self.costs, q, v, None)
            return
        r = self.robot
        data.xout = r.forward_dynamics(q, v, self._u_dyn(u), model=self.variant)
        if self._reusable:
            _offer_dynamics(self.costs, q, v, u, vdot=data.xout)
        data.cost = _costs_value(self.costs, q, v, u)

    def calcDiff(self, data, x, u=None):
        q, v = self._split(x)
        nx, nu = self.state.ndx, self.nu
        if u is not None and not self._general:
            d = self.robot._fd_derivatives(q, v, self._u_dyn(u), self.variant)
            if self._reusable:
                _offer_dynamics(self.costs, q, v, u, derivatives=d)
        _, Lx, Lu, Lxx, Luu, Lxu = _costs_derivatives(self.costs, nx, nu, q, v, u)
        data.Lx, data.Lxx = Lx, Lxx
        if u is None:
            return
        if self._general:
            _, dq, dv, dtau, _, _ = _forward_general(self.robot, q, v, self._u_dyn(u), self.variant)
            data.Fx = np.hstack([dq, dv])
            data.Fu = dtau
            data.Lu, data.Luu, data.Lxu = Lu, Luu, Lxu
            return
        data.Fx = np.hstack([d.dvdot_dq, d.dvdot_dv])
        data.Fu = d.dvdot_dtau
        data.Lu, data.Luu, data.Lxu = Lu, Luu, Lxu

    @property
    def input_offset(self) -> np.ndarray | None:
        """τ_b ∈ R^{nu} added to the controls in the dynamics, v' = f(q, v, τ + τ_b), or None.

        A known disturbance (an external force's input-space equivalent); costs and bounds see τ alone.
        """
        return self._input_offset

    @input_offset.setter
    def input_offset(self, value: np.ndarray | None) -> None:
        self._check_input_offset(value)
        self._input_offset = value
        # whether the node's v' (and derivatives) are the stability terms' too (full model, no offset)
        self._reusable = self._offers and self.variant == "full" and value is None

    def _check_input_offset(self, value) -> None:
        """Raises InvalidArgumentError for an offset where the stability terms are among the costs."""
        if value is not None and self._offers:
            raise InvalidArgumentError(
                "input_offset",
                value,
                "None with the stability terms (ZMPMarginCost, FrictionCost, MinNormalForceCost): an input offset "
                "stands for an external force, which the ground forces (mm_dyn.contact) do not take; leave the "
                "terms out of this problem, or check the run's ground forces afterwards",
            )

    def _u_dyn(self, u) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        return u if self._input_offset is None else u + self._input_offset

    def createData(self):
        return crocoddyl.DifferentialActionDataAbstract(self)


class IntegratedReducedModel(crocoddyl.ActionModelAbstract):
    """Discrete action model x⁺ = Φ_dt(x, τ) of x' = [F(q) v; v'] with cost dt·ℓ(x, τ).

    Args:
        differential: The :class:`ReducedDynamicsModel`.
        dt: Step [s].
        integrator: ``"euler"`` or ``"rk4"``.
    """

    def __init__(self, differential: ReducedDynamicsModel, dt: float, integrator: str = "euler") -> None:
        if integrator not in INTEGRATORS:
            raise InvalidArgumentError("integrator", integrator, f"one of {INTEGRATORS}")
        if not (np.isfinite(dt) and dt >= 0.0):
            raise InvalidArgumentError("dt", dt, "a finite step ≥ 0 [s] (0 for a terminal node)")
        crocoddyl.ActionModelAbstract.__init__(self, differential.state, differential.nu, 1)
        self.differential = differential
        self.robot = differential.robot
        self.dt = float(dt)
        self.integrator = integrator
        if differential.has_control_limits:
            self.u_lb = differential.u_lb
            self.u_ub = differential.u_ub

    # x' = f(x, τ) and its Jacobians
    def _f(self, x, u):
        r = self.robot
        q, v = x[: r.n], x[r.n :]
        u = self.differential._u_dyn(u)
        qdot, vdot = r._qdot_vdot(q, v, u) if self.differential.variant == "full" else self._qdot_vdot(q, v, u)
        return np.concatenate([qdot, vdot])

    def _qdot_vdot(self, q, v, u):
        r = self.robot
        return r.constraint.basis_at(q) @ v, r.forward_dynamics(q, v, u, model=self.differential.variant)

    def _f_jac(self, x, u):
        r = self.robot
        n = r.n
        q, v = x[:n], x[n:]
        u = self.differential._u_dyn(u)
        variant = self.differential.variant
        if self.differential._general:
            return self._f_jac_general(q, v, u)
        d = r._fd_derivatives(q, v, u, variant)
        self._last_derivatives = d
        F, _, _, qdot, _, dFv = r._kinematic_terms(q, v)
        nx = n + r.nv
        A = np.zeros((nx, nx))
        A[:n, 2] = dFv
        A[:n, n:] = F
        A[n:, :n] = d.dvdot_dq
        A[n:, n:] = d.dvdot_dv
        B = np.zeros((nx, r.nu))
        B[n:] = d.dvdot_dtau
        return np.concatenate([qdot, d.vdot]), A, B

    def _f_jac_general(self, q, v, u):
        """f, A, B where F depends on more than phi (casters): ∂(F v)/∂q = [∂F/∂q_k v]_k."""
        r = self.robot
        n = r.n
        vdot, dq, dv, dtau, _, kin = _forward_general(r, q, v, u, self.differential.variant)
        nx = n + r.nv
        A = np.zeros((nx, nx))
        A[:n, :n] = kin.P
        A[:n, n:] = kin.jet.F
        A[n:, :n] = dq
        A[n:, n:] = dv
        B = np.zeros((nx, r.nu))
        B[n:] = dtau
        return np.concatenate([kin.qdot, vdot]), A, B

    def calc(self, data, x, u=None):
        r = self.robot
        q, v = x[: r.n], x[r.n :]
        if u is None or self.dt == 0.0:
            data.xnext = x
            data.cost = _costs_value(self.differential.costs, q, v, u)
            return
        u = np.asarray(u, dtype=float)
        h = self.dt
        diff = self.differential
        ground = diff._reusable
        try:
            if ground:  # v'(x, u) and the stability terms' values in one solve
                k1 = diff._ground_terms.dynamics(q, v, u)  # a work buffer: read at once
            else:
                k1 = self._f(x, u)
            if self.integrator == "euler":
                data.xnext = x + h * k1
            else:
                k2 = self._f(x + 0.5 * h * k1, u)
                k3 = self._f(x + 0.5 * h * k2, u)
                k4 = self._f(x + h * k3, u)
                data.xnext = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        except SingularConfigurationError:
            # a trial step of the line search left the valid states (NaN/inf): Crocoddyl rejects
            # a NaN cost and shortens the step
            if ground:
                diff._ground_terms.release()
            data.xnext = np.full(x.shape, np.nan)
            data.cost = math.nan
            return
        if ground:  # the stability terms at once, from the values of the dynamics' solve
            cost = _costs_value(diff._other_costs, q, v, u) + sum(diff._ground_costs.values(q, v, u))
            diff._ground_costs.keep(q, v, u)
            diff._ground_terms.release()
        else:
            cost = _costs_value(diff.costs, q, v, u)
        data.cost = h * cost

    def calcDiff(self, data, x, u=None):
        r = self.robot
        q, v = x[: r.n], x[r.n :]
        nx, nu = self.state.ndx, self.nu
        terminal = u is None or self.dt == 0.0
        diff = self.differential
        costs = diff.costs
        ground = not terminal and diff._reusable
        if not terminal:
            u = np.asarray(u, dtype=float)
            self._last_derivatives = None
            k1, A1, B1 = self._f_jac(x, u)  # first: its v' derivatives are the stability terms' too
            if ground:
                # one offer for the stability terms that share it, their values held for this node; the
                # terms whose inequalities all hold add nothing: only the others accumulate
                diff._ground_costs.hold(q, v, u, derivatives=self._last_derivatives)
                values = diff._ground_costs.values(q, v, u)
                costs = diff._other_costs
                if any(values):  # (a NaN counts)
                    costs = costs + [c for c, w in zip(diff._ground_costs.terms, values, strict=True) if w != 0.0]
        _, Lx, Lu, Lxx, Luu, Lxu = _costs_derivatives(costs, nx, nu, q, v, u)
        if ground:
            diff._ground_terms.release()
        if terminal:
            data.Lx, data.Lxx = Lx, Lxx
            data.Fx = np.eye(nx)
            return
        h = self.dt
        eye = np.eye(nx)
        if self.integrator == "euler":
            A, B = A1, B1
            A *= h
            A[np.diag_indices(nx)] += 1.0
            data.Fx = A
            data.Fu = h * B
        else:
            k2, A2, B2 = self._f_jac(x + 0.5 * h * k1, u)
            k3, A3, B3 = self._f_jac(x + 0.5 * h * k2, u)
            _, A4, B4 = self._f_jac(x + h * k3, u)
            dk1x, dk1u = A1, B1
            dk2x, dk2u = A2 @ (eye + 0.5 * h * dk1x), A2 @ (0.5 * h * dk1u) + B2
            dk3x, dk3u = A3 @ (eye + 0.5 * h * dk2x), A3 @ (0.5 * h * dk2u) + B3
            dk4x, dk4u = A4 @ (eye + h * dk3x), A4 @ (h * dk3u) + B4
            data.Fx = eye + (h / 6.0) * (dk1x + 2.0 * dk2x + 2.0 * dk3x + dk4x)
            data.Fu = (h / 6.0) * (dk1u + 2.0 * dk2u + 2.0 * dk3u + dk4u)
        data.Lx, data.Lu = h * Lx, h * Lu
        data.Lxx, data.Luu, data.Lxu = h * Lxx, h * Luu, h * Lxu

    def createData(self):
        return crocoddyl.ActionDataAbstract(self)


def differential_action_model(robot, costs, model: str = "full", torque_bounds: bool = True) -> ReducedDynamicsModel:
    """The :class:`ReducedDynamicsModel` of ``robot`` with these cost terms."""
    return ReducedDynamicsModel(robot, costs, model, torque_bounds)


def integrated_action_model(
    robot, costs, dt: float, *, integrator: str = "euler", model: str = "full", torque_bounds: bool = True
) -> IntegratedReducedModel:
    """An :class:`IntegratedReducedModel` (``dt = 0``: a terminal node charging ℓ(x) once)."""
    return IntegratedReducedModel(ReducedDynamicsModel(robot, costs, model, torque_bounds), dt, integrator)


__all__ = [
    "INTEGRATORS",
    "IntegratedReducedModel",
    "ReducedDynamicsModel",
    "differential_action_model",
    "integrated_action_model",
    "reduced_state",
]
