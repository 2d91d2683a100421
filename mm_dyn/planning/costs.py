"""Configuration costs β(q) of a task's criterion V = ½ q'ᵀ Σ q' + β(q) (Eq. 25).

Every cost is a function of the kinematic coordinates q_k = q[robot.kinematic_indices]
(platform pose and arm joints) with its gradient ∇β ∈ R^{n_k}:

- :class:`TorqueNorm`: ½ w ‖S Jᵀ(q) f‖², the joint torques that hold a static
  end-effector force (Section 5.1: τ = Jᵀ f);
- :class:`Manipulability`: -w sqrt(det(J_s J_sᵀ)) (maximises Yoshikawa's measure);
- :class:`ObstacleDistance`: a one-sided quadratic penalty on the clearance of
  chosen frames to circular obstacles in the plane;
- :class:`JointLimitDistance`: w/(2 n_j) Σ ((q_i - q̄_i)/(q_max,i - q_min,i))²;
- :class:`CallableCost`: any user function, with its gradient or central finite
  differences.

All gradients are analytic except :class:`CallableCost` without a gradient;
:meth:`Cost.finite_difference_gradient` gives the central-difference reference
the tests compare against.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .._validation import as_vector
from ..exceptions import InvalidArgumentError, JointNotFoundError, ShapeError
from ._kinematics import FrameKinematics


def _weight(value: float) -> float:
    try:
        w = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError("weight", value, "a finite non-negative number") from exc
    if not np.isfinite(w) or w < 0:
        raise InvalidArgumentError("weight", value, "a finite non-negative number")
    return w


def _kinematic_positions(robot, joints: Sequence[str] | None, default: np.ndarray) -> np.ndarray:
    """Positions in q_k of named coordinates (default: ``default``, indices into q)."""
    kin = list(np.asarray(robot.kinematic_indices, dtype=int))
    if joints is None:
        return np.array([kin.index(i) for i in default], dtype=int)
    names = [robot.coordinate_names[i] for i in kin]
    out = []
    for j in joints:
        if j not in names:
            raise JointNotFoundError(j, names, "kinematic coordinate")
        out.append(names.index(j))
    return np.array(out, dtype=int)


class Cost:
    """Base class of a configuration cost β(q_k) with weight w (≥ 0).

    Subclasses implement :meth:`value` and, where they can, :meth:`gradient`;
    the default gradient is a central finite difference.

    Attributes:
        weight: The factor w in front of the cost.
        n: Number of kinematic coordinates it expects (``None``: any).
        nonnegative: β(q) ≥ 0 for every q (then V ≥ 0 and a plan's running cost never
            decreases, which lets a search stop a trial plan early; ``False`` where unknown).
    """

    weight: float = 1.0
    n: int | None = None
    nonnegative: bool = False

    def value(self, q: np.ndarray) -> float:
        """β(q_k) (units of the cost)."""
        raise NotImplementedError

    def gradient(self, q: np.ndarray) -> np.ndarray:
        """∇β(q_k) ∈ R^{n_k}; default: :meth:`finite_difference_gradient`."""
        return self.finite_difference_gradient(q)

    def value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        """(β(q_k), ∇β(q_k))."""
        return self.value(q), self.gradient(q)

    def _value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        """:meth:`value_and_gradient` for the planner's right-hand side, which passes a float q_k of the
        right size (its own buffer: a copy here; the built-in costs skip the copy and the checks)."""
        return self.value_and_gradient(q.copy())

    def finite_difference_gradient(self, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
        """Central difference (β(q + h e_i) - β(q - h e_i)) / 2h, error O(h²) + O(ε/h)."""
        q = np.asarray(q, dtype=float)
        g = np.empty(q.size)
        for i in range(q.size):
            e = np.zeros(q.size)
            e[i] = step
            g[i] = (self.value(q + e) - self.value(q - e)) / (2 * step)
        return g

    def for_task(self, task) -> Cost:
        """The cost as a given task uses it (a cost that needs the task's static force takes it here)."""
        return self

    def _check(self, q) -> np.ndarray:
        if self.n is None:
            return np.asarray(q, dtype=float)
        return as_vector("q", q, self.n, hint="kinematic coordinates q[robot.kinematic_indices]")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(weight={self.weight:g})"


class TorqueNorm(Cost):
    """β = ½ w ‖S Jᵀ(q) f‖²: generalised forces that balance a static wrench at a frame.

    With f a force ∈ R^3 [N], J is the position Jacobian (3×n_k); with a wrench
    [force; moment] ∈ R^6 [N, N·m], the twist Jacobian (6×n_k). S selects the
    coordinates whose torque counts (default: all kinematic coordinates, as the
    paper's τ = Jᵀ f of Section 5.1).

    Gradient: ∇β = w (∂τ/∂q)ᵀ S ᵀ S τ with (∂τ/∂q)_{:,i} = (∂J/∂q_i)ᵀ f. For a force,
    τ = ∇(fᵀ p(q)) so ∂τ/∂q is a symmetric Hessian and (∂τ/∂q)ᵀ v = J'(q, v)ᵀ f: one
    Pinocchio call along v = Sᵀ S τ instead of n_k.

    Args:
        robot: The robot.
        force: Force (3,) [N] or wrench (6,) [N, N·m] in world axes; ``None`` takes
            the task's static ``force`` (see :class:`~mm_dyn.planning.Task`).
        frame: Frame where it acts (default: the end effector).
        joints: Names of the kinematic coordinates whose torque counts (default: all).
        weight: w.
    """

    nonnegative = True

    def __init__(self, robot, force=None, *, frame: str | None = None, joints=None, weight: float = 1.0) -> None:
        self.robot = robot
        self.kin = FrameKinematics.shared(robot, frame)
        self.frame = frame
        self.n = self.kin.n
        self.weight = _weight(weight)
        self._joints = joints
        self.select = _kinematic_positions(robot, joints, robot.kinematic_indices)
        self._select_all = np.array_equal(self.select, np.arange(self.n))
        self.force = None if force is None else self._check_force(force)

    @staticmethod
    def _check_force(force) -> np.ndarray:
        f = np.asarray(force, dtype=float)
        if f.shape not in ((3,), (6,)):
            raise ShapeError("force", (3,), f.shape, "a force (3,) [N] or a wrench [force; moment] (6,)")
        return as_vector("force", f, f.size)

    def for_task(self, task) -> TorqueNorm:
        if self.force is not None:
            return self
        if task.force is None:
            raise InvalidArgumentError(
                "force", None, "a force for TorqueNorm(robot, force=...) or a task with Task(..., force=...)"
            )
        return TorqueNorm(self.robot, task.force, frame=self.frame, joints=self._joints, weight=self.weight)

    def _force(self) -> np.ndarray:
        if self.force is None:
            raise InvalidArgumentError(
                "force", None, "a force: TorqueNorm(robot, force=...) or use it in a Task with force=..."
            )
        return self.force

    def torque(self, q: np.ndarray) -> np.ndarray:
        """τ = Jᵀ(q) f ∈ R^{n_k} [N·m or N], all kinematic coordinates."""
        q = self._check(q)
        f = self._force()
        _, J = self.kin.jacobian6(q)
        return J[: f.size].T @ f

    def value(self, q: np.ndarray) -> float:
        tau = self.torque(q)[self.select]
        return 0.5 * self.weight * float(tau @ tau)

    def value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        return self._value_and_gradient(self._check(q))

    def _value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        f = self.force if self.force is not None else self._force()
        kin = self.kin
        _, J = kin.jacobian6(q)
        tau = J[: f.size].T @ f
        if self._select_all:
            ts = v = tau
        else:
            ts = tau[self.select]
            v = np.zeros(self.n)
            v[self.select] = ts
        val = 0.5 * self.weight * float(ts @ ts)
        if f.size == 3:
            # the position rows of J'(q, v), Fortran-ordered as jacobian6_dot's (the product's rounding depends on it)
            dJ = kin.frame_jacobian_dot(q, v)
            g = (np.asfortranarray(dJ[:3, kin._cols]) if isinstance(kin._cols, slice) else dJ[:, kin._cols][:3]).T @ f
        else:
            dJ = kin.jacobian_partials(q, slice(0, 6))  # (n_k, 6, n_k): dJ[i] = ∂J/∂q_i
            g = np.einsum("irj,r,j->i", dJ, f, v)
        return val, (g if self.weight == 1.0 else self.weight * g)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        return self.value_and_gradient(q)[1]

    def __repr__(self) -> str:
        return f"TorqueNorm(force={None if self.force is None else self.force.tolist()}, weight={self.weight:g})"


class Manipulability(Cost):
    """β = -w sqrt(det(J_s J_sᵀ)): minimising it maximises Yoshikawa's manipulability.

    J_s = J(q)[rows, joints]: the selected position rows and coordinates (default:
    the rows x, y for a planar robot and x, y, z otherwise; the arm joints, since
    the platform's x, y columns make the whole robot's measure trivial).

    Gradient: ∂w/∂q_i = w tr(J_s⁺ ∂J_s/∂q_i) (Jacobi's formula), with ∂J/∂q_i exact from
    Pinocchio; valid where w > 0 (at a singularity it is not differentiable).

    Args:
        robot: The robot.
        frame: Frame (default: end effector).
        rows: Position rows (indices into x, y, z).
        joints: Names of the kinematic coordinates (default: the arm joints).
        weight: w.
    """

    def __init__(self, robot, *, frame: str | None = None, rows=None, joints=None, weight: float = 1.0) -> None:
        from ._kinematics import is_planar

        self.robot = robot
        self.kin = FrameKinematics.shared(robot, frame)
        self.n = self.kin.n
        self.weight = _weight(weight)
        if rows is None:
            rows = (0, 1) if is_planar(robot, frame) else (0, 1, 2)
        self.rows = np.asarray(rows, dtype=int)
        if self.rows.ndim != 1 or self.rows.size == 0 or np.any((self.rows < 0) | (self.rows > 2)):
            raise InvalidArgumentError("rows", rows, "a non-empty list of position rows among 0, 1, 2 (x, y, z)")
        self.select = _kinematic_positions(robot, joints, robot.arm_indices)
        if self.select.size < self.rows.size:
            raise InvalidArgumentError(
                "joints", joints, f"at least {self.rows.size} coordinates for {self.rows.size} position rows"
            )

    def measure(self, q: np.ndarray) -> float:
        """Yoshikawa's measure sqrt(det(J_s J_sᵀ)) [m^len(rows)]."""
        q = self._check(q)
        _, J = self.kin.jacobian(q)
        Js = J[np.ix_(self.rows, self.select)]
        return float(np.sqrt(max(np.linalg.det(Js @ Js.T), 0.0)))

    def value(self, q: np.ndarray) -> float:
        return -self.weight * self.measure(q)

    def value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        q = self._check(q)
        _, J = self.kin.jacobian(q)
        Js = J[np.ix_(self.rows, self.select)]
        w = float(np.sqrt(max(np.linalg.det(Js @ Js.T), 0.0)))
        if w == 0.0:
            return 0.0, np.zeros(self.n)
        pinv = np.linalg.pinv(Js)
        dJ = self.kin.jacobian_partials(q)[:, self.rows][:, :, self.select]  # (n_k, rows, sel)
        g = w * np.einsum("jr,irj->i", pinv, dJ)
        return -self.weight * w, -self.weight * g

    def gradient(self, q: np.ndarray) -> np.ndarray:
        return self.value_and_gradient(q)[1]


class ObstacleDistance(Cost):
    """β = ½ w Σ_{o,p} max(0, ρ - d_{op}(q))²: keep frames away from circular obstacles in the plane.

    d_{op} = ‖p_xy(q) - c_o‖ - R_o - r_p is the clearance [m] between frame p (a
    disc of radius r_p around its origin) and obstacle o (centre c_o, radius R_o);
    the penalty acts within the influence distance ρ and is C¹.

    Gradient: -w Σ max(0, ρ - d) (p_xy - c)ᵀ/‖p_xy - c‖ J_xy(q).

    Args:
        robot: The robot.
        obstacles: Sequence of (x, y, radius) [m].
        frames: Frame names whose origins are kept away (default: the platform and the end effector).
        frame_radii: Radius r_p of each frame's disc [m] (default 0).
        influence: ρ [m].
        weight: w [1/m²].
    """

    nonnegative = True

    def __init__(
        self,
        robot,
        obstacles,
        *,
        frames: Sequence[str] | None = None,
        frame_radii: Sequence[float] | None = None,
        influence: float = 0.5,
        weight: float = 1.0,
    ) -> None:
        self.robot = robot
        obs = np.asarray(obstacles, dtype=float)
        if obs.ndim == 1 and obs.size == 3:
            obs = obs[None]
        if obs.ndim != 2 or obs.shape[1] != 3 or obs.shape[0] == 0:
            raise ShapeError("obstacles", (1, 3), obs.shape, "rows (x, y, radius) [m]")
        if not np.isfinite(obs).all() or np.any(obs[:, 2] < 0):
            raise InvalidArgumentError("obstacles", obstacles, "finite rows (x, y, radius) with radius >= 0")
        self.obstacles = obs
        if frames is None:
            frames = ("platform", robot.end_effector)
        self.frames = tuple(frames)
        self.kins = [FrameKinematics.shared(robot, f) for f in self.frames]
        radii = np.zeros(len(self.frames)) if frame_radii is None else np.asarray(frame_radii, dtype=float)
        if radii.shape != (len(self.frames),) or np.any(radii < 0):
            raise InvalidArgumentError("frame_radii", frame_radii, f"{len(self.frames)} non-negative radii [m]")
        self.frame_radii = radii
        self.influence = float(influence)
        if not np.isfinite(self.influence) or self.influence <= 0:
            raise InvalidArgumentError("influence", influence, "a positive distance [m]")
        self.weight = _weight(weight)
        self.n = self.kins[0].n

    def clearances(self, q: np.ndarray) -> np.ndarray:
        """d_{op}, shape (n_frames, n_obstacles) [m] (negative inside an obstacle)."""
        q = self._check(q)
        out = np.empty((len(self.kins), len(self.obstacles)))
        for i, (kin, r) in enumerate(zip(self.kins, self.frame_radii, strict=True)):
            p = kin.position(q)[:2]
            out[i] = np.linalg.norm(p - self.obstacles[:, :2], axis=1) - self.obstacles[:, 2] - r
        return out

    def value(self, q: np.ndarray) -> float:
        viol = np.maximum(0.0, self.influence - self.clearances(q))
        return 0.5 * self.weight * float(np.sum(viol**2))

    def value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        q = self._check(q)
        val = 0.0
        g = np.zeros(self.n)
        for kin, r in zip(self.kins, self.frame_radii, strict=True):
            p, J = kin.jacobian(q)
            diff = p[:2] - self.obstacles[:, :2]
            dist = np.linalg.norm(diff, axis=1)
            viol = np.maximum(0.0, self.influence - (dist - self.obstacles[:, 2] - r))
            val += 0.5 * float(np.sum(viol**2))
            act = viol > 0
            if np.any(act):
                unit = diff[act] / np.maximum(dist[act], 1e-300)[:, None]
                g -= (viol[act] @ unit) @ J[:2]
        return self.weight * val, self.weight * g

    def gradient(self, q: np.ndarray) -> np.ndarray:
        return self.value_and_gradient(q)[1]


class JointLimitDistance(Cost):
    """β = w/(2 n_j) Σ_i ((q_i - q̄_i)/(q_max,i - q_min,i))²: stay near the middle of the joint ranges.

    Only coordinates with finite limits count (by default every kinematic
    coordinate with finite limits; the platform pose has none). q̄ is the middle
    of the range. Gradient: w/n_j (q_i - q̄_i)/(q_max,i - q_min,i)².

    Args:
        robot: The robot.
        joints: Names of the coordinates (default: all with finite limits).
        weight: w.
    """

    nonnegative = True

    def __init__(self, robot, *, joints=None, weight: float = 1.0) -> None:
        kin = np.asarray(robot.kinematic_indices, dtype=int)
        self.n = len(kin)
        lo, hi = robot.lower_limits[kin], robot.upper_limits[kin]
        if joints is None:
            sel = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi) & (hi > lo))
        else:
            sel = _kinematic_positions(robot, joints, kin)
            bad = [robot.coordinate_names[kin[i]] for i in sel if not (np.isfinite(lo[i]) and np.isfinite(hi[i]))]
            if bad:
                raise InvalidArgumentError("joints", list(joints), f"joints with finite limits ({bad} have none)")
        if sel.size == 0:
            raise InvalidArgumentError("joints", joints, "at least one kinematic coordinate with finite limits")
        self.select = sel
        self.middle = 0.5 * (lo[sel] + hi[sel])
        self.range = hi[sel] - lo[sel]
        self.weight = _weight(weight)

    def value(self, q: np.ndarray) -> float:
        q = self._check(q)
        z = (q[self.select] - self.middle) / self.range
        return 0.5 * self.weight * float(z @ z) / self.select.size

    def gradient(self, q: np.ndarray) -> np.ndarray:
        q = self._check(q)
        g = np.zeros(self.n)
        g[self.select] = self.weight * (q[self.select] - self.middle) / self.range**2 / self.select.size
        return g


class CallableCost(Cost):
    """A user cost β(q_k) = w fun(q_k), with its gradient or central finite differences.

    Args:
        fun: q_k ∈ R^{n_k} -> float.
        gradient: q_k -> ∇fun ∈ R^{n_k}; ``None`` uses central differences with ``step``.
        weight: w.
        step: Finite-difference step [rad or m].
        nonnegative: Whether fun(q) ≥ 0 for every q (then the L-BFGS line search may stop a
            rejected trial plan early, :data:`~mm_dyn.planning.lbfgs.CUTOFF`); a wrong ``True``
            changes the search.
    """

    def __init__(
        self,
        fun: Callable[[np.ndarray], float],
        gradient: Callable[[np.ndarray], np.ndarray] | None = None,
        *,
        weight: float = 1.0,
        step: float = 1e-6,
        nonnegative: bool = False,
    ) -> None:
        if not callable(fun):
            raise InvalidArgumentError("fun", fun, "a callable q_k -> float")
        if gradient is not None and not callable(gradient):
            raise InvalidArgumentError("gradient", gradient, "None or a callable q_k -> array")
        self.fun = fun
        self.grad = gradient
        self.weight = _weight(weight)
        self.step = float(step)
        self.nonnegative = bool(nonnegative)

    def value(self, q: np.ndarray) -> float:
        val = float(self.fun(np.asarray(q, dtype=float)))
        return self.weight * val

    def gradient(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if self.grad is None:
            return self.finite_difference_gradient(q, self.step)
        g = np.asarray(self.grad(q), dtype=float)
        if g.shape != q.shape:
            raise ShapeError("gradient(q)", q.shape, g.shape, "the user gradient must match q_k")
        return self.weight * g


class SumCost(Cost):
    """β = Σ_j β_j: several costs of one task."""

    def __init__(self, costs: Sequence[Cost]) -> None:
        self.costs = tuple(costs)
        for c in self.costs:
            if not isinstance(c, Cost):
                raise InvalidArgumentError("beta", c, "Cost instances (TorqueNorm, Manipulability, ...)")
        self.weight = 1.0
        self.nonnegative = all(c.nonnegative for c in self.costs)

    def value(self, q: np.ndarray) -> float:
        return float(sum(c.value(q) for c in self.costs))

    def value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        val = 0.0
        g = np.zeros(np.asarray(q).size)
        for c in self.costs:
            v, gc = c.value_and_gradient(q)
            val += v
            g = g + gc
        return val, g

    def _value_and_gradient(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        val = 0.0
        g = None
        for c in self.costs:
            v, gc = c._value_and_gradient(q)
            val += v
            g = gc if g is None else g + gc  # (0 + g₁ differs from g₁ only in the sign of zeros)
        return val, (np.zeros(q.size) if g is None else g)

    def gradient(self, q: np.ndarray) -> np.ndarray:
        return self.value_and_gradient(q)[1]

    def for_task(self, task) -> SumCost:
        return SumCost([c.for_task(task) for c in self.costs])

    def __repr__(self) -> str:
        return " + ".join(repr(c) for c in self.costs) if self.costs else "0"


__all__ = [
    "CallableCost",
    "Cost",
    "JointLimitDistance",
    "Manipulability",
    "ObstacleDistance",
    "SumCost",
    "TorqueNorm",
]
