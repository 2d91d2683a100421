"""Cost terms of the optimal-control problem on x = [q; v] ∈ R^{n+nv} and τ ∈ R^{nu}.

Each term has a residual r(x, τ) and a weight w and costs

.. math:: \\ell(x, \\tau) = \\tfrac{1}{2}\\, w\\, \\lVert r \\rVert^2

(limit terms: ½ w Σ_i (max(r_i - ub_i, 0)² + min(r_i - lb_i, 0)²), zero inside the
bounds). Derivatives are Gauss-Newton: ℓ_x = w R_xᵀ r, ℓ_xx = w R_xᵀ R_x, with R_x
the residual's exact Jacobian. References are attributes, updated in place by the
optimiser and by :class:`~mm_dyn.optimal_control.MPCController` along a horizon.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .._validation import as_positive, as_vector
from ..exceptions import InvalidArgumentError

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL


@dataclass
class CostEvaluation:
    """ℓ and its Gauss-Newton derivatives for one term at (x, τ)."""

    value: float
    Lx: np.ndarray
    Lu: np.ndarray
    Lxx: np.ndarray
    Luu: np.ndarray
    Lxu: np.ndarray


def _as_se3(value) -> pin.SE3:
    if isinstance(value, pin.SE3):
        return value
    arr = np.asarray(value, dtype=float)
    if arr.shape != (4, 4):
        raise InvalidArgumentError("reference", value, "a pin.SE3 or a 4×4 homogeneous matrix")
    return pin.SE3(arr[:3, :3], arr[:3, 3])


class CostTerm:
    """A weighted least-squares term ½ w |r(x, τ)|² (base class).

    Args:
        weight: w > 0 [1/unit²].

    A reference given as a callable ``t -> value`` is time-varying: the optimiser
    calls :meth:`set_time` with each node's time.
    """

    #: Short name used in :attr:`TrajectoryOptimizer.cost_breakdown`.
    name: str = "cost"

    def __init__(self, weight: float) -> None:
        self.weight = as_positive("weight", weight)
        self._reference_functions: dict = {}

    def _reference(self, attr: str, value, convert):
        """Store a reference; a callable t -> value makes it time-varying (see :meth:`set_time`)."""
        if callable(value) and not isinstance(value, pin.SE3):
            self._reference_functions[attr] = (value, convert)
            value = value(0.0)
        setattr(self, attr, None if value is None else convert(value))

    def set_time(self, t: float) -> None:
        """Evaluate the time-varying references at t [s] (the node's time along the horizon)."""
        for attr, (fn, convert) in self._reference_functions.items():
            setattr(self, attr, convert(fn(t)))

    def bind(self, robot) -> None:
        """Check the term against a robot (sizes, frame names) before use."""
        self.robot = robot

    def residual(self, q: np.ndarray, v: np.ndarray, u: np.ndarray | None) -> np.ndarray:
        """r(x, τ)."""
        raise NotImplementedError

    def residual_jacobians(self, q, v, u):
        """(r, R_q, R_v, R_u); R_u is None when r does not depend on τ."""
        raise NotImplementedError

    @staticmethod
    def _diag(k: int):
        i = np.arange(k)
        return i, i

    def value(self, q, v, u) -> float:
        r = self.residual(q, v, u)
        return 0.5 * self.weight * float(r @ r)

    def accumulate(self, q, v, u, acc: CostEvaluation) -> None:
        """Add ℓ and its derivatives at (x, τ) into ``acc`` (in place)."""
        r, Rq, Rv, Ru = self.residual_jacobians(q, v, u)
        w = self.weight
        n = Rq.shape[1]
        acc.value += 0.5 * w * float(r @ r)
        wr = w * r
        acc.Lx[:n] += Rq.T @ wr
        acc.Lx[n:] += Rv.T @ wr
        acc.Lxx[:n, :n] += w * (Rq.T @ Rq)
        acc.Lxx[:n, n:] += w * (Rq.T @ Rv)
        acc.Lxx[n:, :n] += w * (Rv.T @ Rq)
        acc.Lxx[n:, n:] += w * (Rv.T @ Rv)
        if Ru is not None and u is not None:
            acc.Lu += Ru.T @ wr
            acc.Luu += w * (Ru.T @ Ru)
            acc.Lxu[:n] += w * (Rq.T @ Ru)
            acc.Lxu[n:] += w * (Rv.T @ Ru)

    def evaluate(self, q, v, u) -> CostEvaluation:
        """ℓ, ℓ_x, ℓ_u, ℓ_xx, ℓ_uu, ℓ_xu at (x, τ)."""
        r, Rq, Rv, Ru = self.residual_jacobians(q, v, u)
        w = self.weight
        Rx = np.hstack([Rq, Rv])
        nu = self.robot.nu
        Lu = np.zeros(nu) if Ru is None else w * (Ru.T @ r)
        Luu = np.zeros((nu, nu)) if Ru is None else w * (Ru.T @ Ru)
        Lxu = np.zeros((Rx.shape[1], nu)) if Ru is None else w * (Rx.T @ Ru)
        return CostEvaluation(0.5 * w * float(r @ r), w * (Rx.T @ r), Lu, w * (Rx.T @ Rx), Luu, Lxu)


class FramePositionCost(CostTerm):
    """r = p_f(q) - p_ref: world position of a frame (default: the end effector) [m].

    Args:
        reference: p_ref ∈ R^3 [m].
        weight: w [1/m²].
        frame: Frame name; ``None`` for the end effector.
        axes: Which world axes are tracked, e.g. ``"xy"``.
    """

    name = "frame_position"

    def __init__(self, reference, weight: float = 1.0, frame: str | None = None, axes: str = "xyz") -> None:
        super().__init__(weight)
        if not axes or any(a not in "xyz" for a in axes) or len(set(axes)) != len(axes):
            raise InvalidArgumentError("axes", axes, "distinct letters among 'x', 'y', 'z', e.g. 'xy'")
        self.axes = ["xyz".index(a) for a in axes]
        self.frame = frame
        self._reference("reference", reference, lambda r: as_vector("reference", r, len(self.axes)))

    def bind(self, robot) -> None:
        super().bind(robot)
        self.frame_id = robot.frame_id(self.frame)

    def residual(self, q, v, u):
        pin.forwardKinematics(self.robot.model, self.robot.data, self.robot._to_pin(q))
        p = pin.updateFramePlacement(self.robot.model, self.robot.data, self.frame_id).translation
        return p[self.axes] - self.reference

    def residual_jacobians(self, q, v, u):
        r = self.robot
        J = pin.computeFrameJacobian(r.model, r.data, r._to_pin(q), self.frame_id, _LWA)
        p = r.data.oMf[self.frame_id].translation
        return p[self.axes] - self.reference, J[self.axes], np.zeros((len(self.axes), r.nv)), None

    def accumulate(self, q, v, u, acc) -> None:
        r, Jq, _, _ = self.residual_jacobians(q, v, u)
        n, w = self.robot.n, self.weight
        acc.value += 0.5 * w * float(r @ r)
        acc.Lx[:n] += Jq.T @ (w * r)
        acc.Lxx[:n, :n] += w * (Jq.T @ Jq)


class FramePlacementCost(CostTerm):
    """r = log₆(M_ref⁻¹ M_f(q)) ∈ R^6: pose of a frame against a reference placement [m, rad].

    Args:
        reference: M_ref, a ``pin.SE3`` or a 4×4 homogeneous matrix.
        weight: w.
        frame: Frame name; ``None`` for the end effector.
    """

    name = "frame_placement"

    def __init__(self, reference, weight: float = 1.0, frame: str | None = None) -> None:
        super().__init__(weight)
        self.frame = frame
        self._reference("reference", reference, _as_se3)

    def bind(self, robot) -> None:
        super().bind(robot)
        self.frame_id = robot.frame_id(self.frame)

    def residual(self, q, v, u):
        pin.forwardKinematics(self.robot.model, self.robot.data, self.robot._to_pin(q))
        M = pin.updateFramePlacement(self.robot.model, self.robot.data, self.frame_id)
        return pin.log6(self.reference.actInv(M)).vector

    def residual_jacobians(self, q, v, u):
        r = self.robot
        J = pin.computeFrameJacobian(r.model, r.data, r._to_pin(q), self.frame_id, _LOCAL)
        dM = self.reference.actInv(r.data.oMf[self.frame_id])
        return pin.log6(dM).vector, pin.Jlog6(dM) @ J, np.zeros((6, r.nv)), None


class PlatformPoseCost(CostTerm):
    """r = (x - x_ref, y - y_ref, wrap(phi - phi_ref)): the platform pose [m, rad].

    Args:
        reference: (x, y, phi) [m, m, rad].
        weight: w.
        heading_weight: Relative weight of the heading entry (0 ignores it).
    """

    name = "platform_pose"

    def __init__(self, reference, weight: float = 1.0, heading_weight: float = 1.0) -> None:
        super().__init__(weight)
        self._reference("reference", reference, lambda r: as_vector("reference", r, 3, ("x", "y", "phi")))
        self.scale = np.array([1.0, 1.0, math.sqrt(max(float(heading_weight), 0.0))])

    def residual(self, q, v, u):
        e = q[:3] - self.reference
        e[2] = math.remainder(e[2], 2 * math.pi)
        return self.scale * e

    def residual_jacobians(self, q, v, u):
        Rq = np.zeros((3, self.robot.n))
        Rq[[0, 1, 2], [0, 1, 2]] = self.scale
        return self.residual(q, v, u), Rq, np.zeros((3, self.robot.nv)), None


class StateCost(CostTerm):
    """r = [q[q_indices] - q_ref; v - v_ref]·scales: joint-space tracking of a reference state.

    Args:
        q_indices: Indices into q that are tracked.
        q_reference: Their reference values [m or rad].
        v_reference: Reference v ∈ R^{nv}; ``None`` leaves v out.
        weight: w.
        v_weight: Relative weight of the velocity entries.
    """

    name = "state"

    def __init__(self, q_indices, q_reference, v_reference=None, weight: float = 1.0, v_weight: float = 0.1) -> None:
        super().__init__(weight)
        self.q_indices = np.asarray(q_indices, dtype=int)
        k = len(self.q_indices)
        self._reference("q_reference", q_reference, lambda r: as_vector("q_reference", r, k))
        self._reference("v_reference", v_reference, lambda r: np.asarray(r, dtype=float))
        self.v_scale = math.sqrt(float(v_weight))

    def residual(self, q, v, u):
        e = q[self.q_indices] - self.q_reference
        if self.v_reference is None:
            return e
        return np.concatenate([e, self.v_scale * (v - self.v_reference)])

    def residual_jacobians(self, q, v, u):
        r = self.robot
        k = len(self.q_indices)
        nr = k if self.v_reference is None else k + r.nv
        Rq = np.zeros((nr, r.n))
        Rq[np.arange(k), self.q_indices] = 1.0
        Rv = np.zeros((nr, r.nv))
        if self.v_reference is not None:
            Rv[k:] = self.v_scale * np.eye(r.nv)
        return self.residual(q, v, u), Rq, Rv, None


class TorqueRegularization(CostTerm):
    """r = τ - τ_ref [N·m, N]."""

    name = "torque"

    def __init__(self, weight: float = 1e-3, reference=None) -> None:
        super().__init__(weight)
        self._reference("reference", reference, lambda r: np.asarray(r, dtype=float))

    def residual(self, q, v, u):
        return u if self.reference is None else u - self.reference

    def residual_jacobians(self, q, v, u):
        r = self.robot
        return self.residual(q, v, u), np.zeros((r.nu, r.n)), np.zeros((r.nu, r.nv)), np.eye(r.nu)

    def accumulate(self, q, v, u, acc) -> None:
        if u is None:
            return
        e = self.residual(q, v, u)
        w = self.weight
        acc.value += 0.5 * w * float(e @ e)
        acc.Lu += w * e
        acc.Luu[self._diag(len(e))] += w


class VelocityRegularization(CostTerm):
    """r = v - v_ref: the reduced velocity [rad/s, m/s]."""

    name = "velocity"

    def __init__(self, weight: float = 1e-2, reference=None) -> None:
        super().__init__(weight)
        self._reference("reference", reference, lambda r: np.asarray(r, dtype=float))

    def residual(self, q, v, u):
        return v if self.reference is None else v - self.reference

    def residual_jacobians(self, q, v, u):
        r = self.robot
        return self.residual(q, v, u), np.zeros((r.nv, r.n)), np.eye(r.nv), None

    def accumulate(self, q, v, u, acc) -> None:
        e = self.residual(q, v, u)
        w, n = self.weight, self.robot.n
        acc.value += 0.5 * w * float(e @ e)
        acc.Lx[n:] += w * e
        idx = n + np.arange(len(e))
        acc.Lxx[idx, idx] += w


class _BoundsCost(CostTerm):
    """½ w Σ (max(r - ub, 0)² + min(r - lb, 0)²) for a selection r of the state."""

    def _bounds(self, robot) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        raise NotImplementedError

    def bind(self, robot) -> None:
        super().bind(robot)
        self.indices, self.lb, self.ub, self.on_v = self._bounds(robot)

    def _violation(self, q, v):
        x = (v if self.on_v else q)[self.indices]
        return np.maximum(x - self.ub, 0.0) + np.minimum(x - self.lb, 0.0)

    def residual(self, q, v, u):
        return self._violation(q, v)

    def residual_jacobians(self, q, v, u):
        r = self.robot
        x = (v if self.on_v else q)[self.indices]
        e = np.maximum(x - self.ub, 0.0) + np.minimum(x - self.lb, 0.0)
        k = len(self.indices)
        R = np.zeros((k, r.nv if self.on_v else r.n))
        R[np.arange(k), self.indices] = (x > self.ub).astype(float) + (x < self.lb)
        if self.on_v:
            return e, np.zeros((k, r.n)), R, None
        return e, R, np.zeros((k, r.nv)), None


class JointPositionLimits(_BoundsCost):
    """Penalty outside the URDF position limits of the coordinates of q that have finite ones.

    Args:
        weight: w [1/rad²].
        margin: Limits are tightened by this much on each side [rad or m].
    """

    name = "joint_position_limits"

    def __init__(self, weight: float = 1e3, margin: float = 0.0) -> None:
        super().__init__(weight)
        self.margin = float(margin)

    def _bounds(self, robot):
        idx = np.flatnonzero(np.isfinite(robot.lower_limits) & np.isfinite(robot.upper_limits))
        return idx, robot.lower_limits[idx] + self.margin, robot.upper_limits[idx] - self.margin, False


class JointVelocityLimits(_BoundsCost):
    """Penalty outside the URDF velocity limits (``<limit velocity>``) of the entries of v.

    Args:
        weight: w [s²/rad²].
        scale: Fraction of the URDF limit that is allowed (≤ 1).
    """

    name = "joint_velocity_limits"

    def __init__(self, weight: float = 1e2, scale: float = 1.0) -> None:
        super().__init__(weight)
        self.scale = as_positive("scale", scale)

    def _bounds(self, robot):
        lim = velocity_limits(robot)[robot.independent_indices]
        idx = np.flatnonzero(np.isfinite(lim))
        return idx, -self.scale * lim[idx], self.scale * lim[idx], True


def velocity_limits(robot) -> np.ndarray:
    """URDF velocity limits of every coordinate of q' ∈ R^n (inf where none) [rad/s, m/s]."""
    lim = np.array(robot.model.velocityLimit, dtype=float)
    lim = np.where((lim > 1e300) | (lim <= 0.0), np.inf, lim)
    return lim


def effort_limits(robot) -> np.ndarray:
    """URDF effort limits of the inputs τ ∈ R^{nu} (inf where none) [N·m, N]."""
    lim = np.array(robot.model.effortLimit, dtype=float)[robot.input_indices]
    return np.where((lim > 1e300) | (lim <= 0.0), np.inf, lim)


__all__ = [
    "CostEvaluation",
    "CostTerm",
    "FramePlacementCost",
    "FramePositionCost",
    "JointPositionLimits",
    "JointVelocityLimits",
    "PlatformPoseCost",
    "StateCost",
    "TorqueRegularization",
    "VelocityRegularization",
    "effort_limits",
    "velocity_limits",
]
