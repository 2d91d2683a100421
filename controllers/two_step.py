"""Two-step feedback-linearizing decoupling control of a mobile manipulator, Eq. (55)-(65).

Step 1 (Eq. 60-62): on the reduced model K v' = S τ + C (x_3 = v),

.. math:: \\tau = S^{-1}(K u - C) \\quad (61) \\quad\\Rightarrow\\quad \\dot v = u

with K and C of the controller's model variant (``"full"``, ``"no_coupling"``,
``"decoupled"``); the plant keeps its full dynamics, so a partial model leaves
v' ≠ u.

Step 2 (Eq. 59, 63-65 with the ERRATA fixes): the outputs

.. math::
    y = \\begin{bmatrix} \\sigma_1(q_p) \\\\ \\sigma_2(q_m) \\end{bmatrix}
      = \\begin{bmatrix} {}^w p_s \\\\ {}^p p_e \\end{bmatrix},\\quad
    {}^w p_s = p_p + R(\\varphi)\\,[l_x, l_y]^T \\ (57), \\quad
    {}^p p_e = \\sigma_2(q_m) \\ (55)

(the set point p_s of the preferred configuration in the world, the arm's end
point in the platform frame) obey y'' = M* u + M*' x_3 with M* = ∂y/∂q F (64a),
and

.. math:: u = M^{*-1}\\,[\\Lambda w - \\dot M^* x_3] \\quad (65) \\quad\\Rightarrow\\quad \\ddot y = \\Lambda w \\ (64b)

For tracking, Λw = y_d'' + α_1 ∘ (y_d' - y') + α_0 ∘ (y_d - y). Given a world path
p_d(t) of the end effector, the set point is sent along it (y_{12,d} = p_d) and the
arm's target comes from (58) solved for ^p p_e at each instant with the actual
platform pose,

.. math:: r = {}^p p_{e,d} = R^T(\\varphi)\\,(p_d - p_p)

whose second derivative r'' = a_r + B_r q'' depends on the platform acceleration
q'' = F u + F'v: the arm rows are solved with the platform acceleration the
platform rows command (M* is block-diagonal, so this is (65) with w of the arm
rows evaluated at that acceleration). Then p_e - p_d = R(y_34 - r): the
end-effector error is the arm-output error, whatever the platform's.

M* must be nonsingular: the set point off the wheel axis (l_x ≠ 0 for a
differential drive whose platform frame sits on the axle) and the arm away from
singular configurations (ERRATA on Eq. 65).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.linalg import lapack

from mm_dyn.exceptions import InvalidArgumentError, ShapeError, SingularConfigurationError

from ._model import InverseDynamics
from .base import ControlLawNotApplicableError, Controller, as_positive_vector, as_state
from .decoupling import _new_input, as_alpha, checked_inverse
from .outputs import FrameInPlatform, Output, OutputMap, PlatformPoint
from .references import Reference, as_reference

_WHAT = "the decoupling matrix M* = (∂y/∂q) F (Eq. 64a)"
_HINT = "the arm is at a singular configuration, or the set point is on the wheel axis"


def _sampled(reference: Reference, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(r, r', r'') at t through the reference's cache (RK4's two mid-step stages share a time); read-only."""
    sample = reference.evaluate(t)
    return sample.position, sample.velocity, sample.acceleration


def arm_target(q, qdot, p_d, pd_d, pdd_d):
    """The arm's end-point target of Eq. (58), r = R^T(φ)(p_d - p_p), and its derivatives.

    Args:
        q, qdot: Minimal coordinates and their rates (x, y, φ first), each (n,).
        p_d, pd_d, pdd_d: Desired world end-effector position, velocity, acceleration, each (2,).

    Returns:
        (r, r', a_r, B_r): r'' = a_r + B_r q'' with B_r ∈ R^{2×n} nonzero in the x, y, φ columns:

        .. math::
            \\dot r = R^T(\\dot p_d - \\dot p_p) - \\dot\\varphi E r, \\quad
            \\ddot r = R^T(\\ddot p_d - \\ddot p_p) - 2\\dot\\varphi E R^T(\\dot p_d - \\dot p_p)
                      - \\ddot\\varphi E r - \\dot\\varphi^2 r
    """
    # Python floats: scalar arithmetic on numpy elements costs several times more (same IEEE results)
    x, y, phi = np.asarray(q, dtype=float)[:3].tolist()
    xd, yd, w = np.asarray(qdot, dtype=float)[:3].tolist()
    pdx, pdy = np.asarray(p_d, dtype=float).tolist()
    vdx, vdy = np.asarray(pd_d, dtype=float).tolist()
    adx, ady = np.asarray(pdd_d, dtype=float).tolist()
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = pdx - x, pdy - y
    rx, ry = c * dx + s * dy, -s * dx + c * dy  # r = Rᵀ (p_d - p_p)
    vx, vy = vdx - xd, vdy - yd
    ux, uy = c * vx + s * vy, -s * vx + c * vy  # Rᵀ (p_d' - p_p')
    ax, ay = c * adx + s * ady, -s * adx + c * ady  # Rᵀ p_d''
    r = np.array([rx, ry])
    rdot = np.array([ux + w * ry, uy - w * rx])  # E r = (-r_y, r_x)
    a_r = np.array([ax + 2.0 * w * uy - w * w * rx, ay - 2.0 * w * ux - w * w * ry])
    B = np.zeros((2, q.size))
    B[0, 0], B[0, 1], B[1, 0], B[1, 1] = -c, -s, s, -c  # -Rᵀ
    B[0, 2], B[1, 2] = ry, -rx  # -E r
    return r, rdot, a_r, B


class TwoStepController(Controller):
    """Two-step decoupling (Eq. 61 and 65): step 1 makes v' = u, step 2 decouples y = [^w p_s; ^p p_e].

    Args:
        robot: The controller's model of the plant (a differential drive, e.g. ``planar_2dof``).
        set_point: (l_x, l_y), the set point p_s in the platform frame [m] (Eq. 56-57),
            e.g. the arm's end point at its preferred configuration.
        end_effector_reference: Desired world path p_d(t) of the end effector (dimension 2):
            y_12,d = p_d and the arm target from (58).
        output_reference: Desired outputs directly instead (dimension m = 4 + extras):
            [^w p_s,d; ^p p_e,d; extras].
        w: The new input of (64b) directly (ÿ = Λ w): a callable t -> (m,) or a constant.
        frame: The arm's end frame (default the end effector).
        extra_outputs: More outputs (e.g. JointPosition) when the robot has more than
            4 reduced velocities, so that M* is square.
        extra_reference: Their reference (with ``end_effector_reference``).
        alpha: (α_0, α_1) per output or one pair [1/s², 1/s] (default a double pole at -2).
        Lambda: λ_i > 0 of (64b), scalar or (m,).
        model: ``"full"``, ``"no_coupling"`` or ``"decoupled"``: K and C of step 1.
        max_condition: Largest condition number of M* accepted.

    Raises:
        SingularConfigurationError: the set point lies on the wheel axis (l_x = 0); at a
            call, M* singular (the arm at a singular configuration).
        ControlLawNotApplicableError: m ≠ nv, or a steered base of degree of mobility 1 (car-like,
            swerve, PR2-type: M* is singular at every configuration).
        InvalidArgumentError, ShapeError: references or gains inconsistent.
    """

    law_name = "two-step decoupling"

    def __init__(
        self,
        robot,
        set_point=(0.6, 0.0),
        *,
        end_effector_reference: Reference | None = None,
        output_reference: Reference | None = None,
        w=None,
        frame: str | None = None,
        extra_outputs: Sequence[Output] = (),
        extra_reference: Reference | None = None,
        alpha=(4.0, 4.0),
        Lambda=1.0,
        model: str = "full",
        max_condition: float = 1e8,
    ) -> None:
        super().__init__(robot, model)
        delta_m = getattr(robot.constraint, "delta_m", None)  # steered bases (mm_dyn.steered_constraint)
        if delta_m is not None and delta_m < 2:
            raise ControlLawNotApplicableError(
                "TwoStepController",
                f"robot {robot.name!r} is a steered base ({type(robot.platform).__name__}) with degree of mobility "
                f"{delta_m}: its platform moves along the {delta_m} mobility input(s) alone (the steering rates turn "
                "the wheels but move no point of the platform), so the set point's velocity spans fewer than the 2 "
                "directions the law decouples and M* (Eq. 64a) is singular at every configuration; the law needs a "
                "platform of mobility 2 (a differential drive, or a steered wheel with casters) or 3; plan the motion "
                "instead (mm_dyn.optimal_control TrajectoryOptimizer or the MPC)",
            )
        sp = np.asarray(set_point, dtype=float).ravel()
        if sp.shape != (2,) or not np.isfinite(sp).all():
            raise ShapeError("set_point", (2,), sp.shape, "(l_x, l_y) in the platform frame [m]")
        self.set_point = sp
        extra = list(extra_outputs)
        self.outputs = OutputMap(robot, [PlatformPoint(sp, "xy"), FrameInPlatform(frame, "xy"), *extra])
        m = self.outputs.size
        if m != robot.nv:
            raise ControlLawNotApplicableError(
                "TwoStepController",
                f"{m} outputs (set point x, y; arm end point x, y; {len(extra)} extra) for {robot.nv} reduced "
                f"velocities; M* (64a) must be square: pass extra_outputs=[JointPosition(...), ...] for the "
                f"coordinates {', '.join(robot.reduced_velocity_names[:10])} left free",
            )
        given = [x is not None for x in (end_effector_reference, output_reference, w)]
        if sum(given) != 1:
            raise InvalidArgumentError(
                "end_effector_reference/output_reference/w",
                (end_effector_reference, output_reference, w),
                "exactly one of them",
            )
        self.n_extra = m - 4
        self.ee_reference = None
        self.extra_reference = None
        self.output_reference = None
        self._w = None
        if end_effector_reference is not None:
            self.ee_reference = as_reference(end_effector_reference, 2, "end_effector_reference")
            if self.n_extra:
                if extra_reference is None:
                    raise InvalidArgumentError("extra_reference", None, f"a Reference of dimension {self.n_extra}")
                self.extra_reference = as_reference(extra_reference, self.n_extra, "extra_reference")
        elif output_reference is not None:
            self.output_reference = as_reference(output_reference, m, "output_reference")
        else:
            self._w = _new_input(w, m)
        self.alpha = as_alpha(alpha, m)
        self.Lambda = as_positive_vector("Lambda", Lambda, m)
        self.max_condition = float(max_condition)
        self._step1 = InverseDynamics(robot, model)
        self._check_set_point()

    def _check_set_point(self) -> None:
        """Raise if the set point's world velocity cannot span the plane (p_s on the wheel axis)."""
        robot = self.robot
        q = robot.neutral()
        F = robot.F(q)
        H = self.outputs.evaluate(q, np.zeros(robot.n)).H[:2]
        cols = np.flatnonzero(np.isin(robot.independent_indices, robot.platform_indices))
        sv = np.linalg.svd((H @ F)[:, cols], compute_uv=False)
        cond = sv[0] / sv[-1] if sv.size >= 2 and sv[-1] > 0 else np.inf
        if not np.isfinite(cond) or cond > self.max_condition:
            raise SingularConfigurationError(
                "the set-point block (∂σ1/∂q_p) F of M* (Eq. 64a)",
                cond,
                f"the set point p_s = ({self.set_point[0]:g}, {self.set_point[1]:g}) m cannot move in every "
                "direction: for a differential drive it lies on the wheel axis; choose l_x ≠ 0",
            )

    def targets(self, t: float, q: np.ndarray, qdot: np.ndarray):
        """(y_d, y_d', a_d, B_d): y_d'' = a_d + B_d q'' (B_d ≠ 0 only for the (58) arm target)."""
        m = self.outputs.size
        if self.output_reference is not None:
            p, pd, pdd = self.output_reference._at(t)
            return p, pd, pdd, np.zeros((m, self.robot.n))
        p, pd, pdd = _sampled(self.ee_reference, t)
        r, rdot, a_r, B_r = arm_target(q, qdot, p, pd, pdd)
        B = np.zeros((m, self.robot.n))
        B[2:4] = B_r
        if not self.n_extra:
            return np.concatenate([p, r]), np.concatenate([pd, rdot]), np.concatenate([pdd, a_r]), B
        ex, exd, exdd = _sampled(self.extra_reference, t)
        return np.concatenate([p, r, ex]), np.concatenate([pd, rdot, exd]), np.concatenate([pdd, a_r, exdd]), B

    def step2(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """u ∈ R^{nv} of Eq. (65): the reduced acceleration v' that step 1 should produce."""
        cons = self.robot.constraint
        F = cons.basis_at(q)
        qdot = F @ v
        Fdot_v = cons.basis_dot(q, qdot) @ v
        out = self.outputs._evaluate(q, qdot)
        M_star = out.H @ F
        Mdot_x3 = out.H @ Fdot_v + out.drift
        inv = checked_inverse(M_star, self.max_condition, _WHAT, _HINT)
        if self._w is not None:
            w = np.asarray(self._w(t), dtype=float)
            if w.shape != (self.outputs.size,):
                raise ShapeError("w(t)", (self.outputs.size,), w.shape, "one new input per output")
            return inv @ (self.Lambda * w - Mdot_x3)
        a0, a1 = self.alpha[:, 0], self.alpha[:, 1]
        if self.output_reference is not None:
            y_d, yd_d, ydd_d = _sampled(self.output_reference, t)
            return inv @ (ydd_d + a1 * (yd_d - out.ydot) + a0 * (y_d - out.y) - Mdot_x3)
        y_d, yd_d, ydd_d, B_d = self.targets(t, q, qdot)
        rhs = ydd_d + B_d @ Fdot_v + a1 * (yd_d - out.ydot) + a0 * (y_d - out.y) - Mdot_x3
        # A = M* - B_d F is block-triangular with the diagonal blocks of M*: invertible with it.
        # (LAPACK gesv, as np.linalg.solve calls it, without its per-call overhead)
        _, _, u, info = lapack.dgesv(M_star - B_d @ F, rhs)
        if info != 0:
            raise SingularConfigurationError(_WHAT, math.inf, _HINT)
        return u

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        q, v = as_state(self.robot, q, v)
        u = self.step2(t, q, v)
        return self._step1(q, v, u)


__all__ = ["TwoStepController", "arm_target"]
