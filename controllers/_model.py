"""Model terms the control laws need beyond the core's reduced dynamics.

- :func:`dynamic_parameters`: Pinocchio's 10 inertial parameters per body,
  π_b = (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz) about the body
  frame origin, stacked over the bodies; the dynamics are linear in π.
- :func:`variant_matrices`: M, C (Christoffel form, M' - 2C skew for ``"full"``) and g
  of a model variant, so that C q' + g + D q' is the variant's h of
  :meth:`mm_dyn.MobileManipulator.variant_terms`.
- :class:`InverseDynamics`: τ from a reduced acceleration, S τ = K v' - C (one RNEA call
  for the full model);
- :class:`ReferenceDynamics`: the reduced terms along a reference velocity
  (Slotine-Li form, Eq. 42/44 with the ERRATA fix and A → K)

  .. math::
      T = K \\dot v_r + C_r v_r + D_r v_r + g_r
        = F^T\\,[M (F \\dot v_r + \\dot F v_r) + C(q, \\dot q) F v_r + D F v_r + g]

  with C_r = Fᵀ(M F' + C F) (K' - 2C_r skew, ERRATA), and its regressor
  Y_r = Fᵀ Y with T_inertial = Y_r π. C(q, q') b is a symmetric bilinear form in
  (q', b) for Christoffel symbols, so C(q, q') b = ¼ [c(q' + b) - c(q' - b)] with
  c(x) = C(q, x) x: two regressor calls at zero acceleration give it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mm_dyn.robot import MobileManipulator

from .base import solve_inputs


def dynamic_parameters(robot: MobileManipulator) -> np.ndarray:
    """π ∈ R^{10 (njoints - 1)}: the inertial parameters of every body, in Pinocchio's joint order."""
    m = robot.model
    return np.concatenate([m.inertias[j].toDynamicParameters() for j in range(1, m.njoints)])


class InverseDynamics:
    """τ with S τ = K v' - C (step 1 of Eq. 61, Eq. 29) for a model variant of a robot.

    For ``"full"`` it is one RNEA call (ERRATA: M F'v + h is rnea(q, q' = F v, a = F'v)):

    .. math:: S\\tau = F^T\\,[\\mathrm{rnea}(q, F v, F\\dot v + \\dot F v) + D F v]

    the partial variants go through :meth:`mm_dyn.MobileManipulator.reduced_dynamics`.
    Least-norm τ where S has more columns than rows.
    """

    def __init__(self, robot: MobileManipulator, model: str = "full") -> None:
        self.robot = robot
        self.model = robot._check_variant(model)
        self._data = robot.model.createData()

    def __call__(self, q: np.ndarray, v: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        """τ ∈ R^{nu} at checked float arrays q (n,), v and v' (nv,) [N·m, N]."""
        robot = self.robot
        if self.model != "full":
            # the checked state and variant (the constructor's): ReducedDynamics.inverse without re-checks
            return robot._reduced(q, v, self.model).inverse(vdot)
        cons = robot.constraint
        F = cons.basis_at(q)
        qdot = F @ v
        acc = F @ vdot + cons.basis_dot(q, qdot) @ v
        b = pin.rnea(robot.model, self._data, robot._to_pin(q), qdot, acc) + robot.damping * qdot
        return solve_inputs(F[robot.input_indices].T, F.T @ b)


def variant_matrices(
    robot: MobileManipulator, data: pin.Data, data0: pin.Data, qp: np.ndarray, qdot: np.ndarray, model: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, g) of a model variant at Pinocchio configuration ``qp`` and velocity q'.

    ``"no_coupling"`` keeps the platform block (platform velocities only) and the
    arm block (arm velocities only) and drops D_p, D_m, C_p2, C_m2; ``"decoupled"``
    also takes the platform block from the platform-only model (the arm's bodies
    massless), as :mod:`mm_dyn.dynamics` does.
    """
    mdl = robot.model
    if model == "full":
        M = pin.crba(mdl, data, qp).copy()
        C = pin.computeCoriolisMatrix(mdl, data, qp, qdot).copy()
        g = pin.computeGeneralizedGravity(mdl, data, qp).copy()
        return M, C, g
    p, a = robot.platform_indices, robot.arm_indices
    mask = np.zeros(robot.n, dtype=bool)
    mask[p] = True
    qd_p = np.where(mask, qdot, 0.0)
    qd_m = np.where(mask, 0.0, qdot)
    Mf = pin.crba(mdl, data, qp).copy()
    Cm = pin.computeCoriolisMatrix(mdl, data, qp, qd_m).copy()
    gf = pin.computeGeneralizedGravity(mdl, data, qp).copy()
    if model == "no_coupling":
        Mp = Mf
        Cp = pin.computeCoriolisMatrix(mdl, data, qp, qd_p).copy()
        gp = gf
    else:
        m0 = robot.platform_only_model
        Mp = pin.crba(m0, data0, qp).copy()
        Cp = pin.computeCoriolisMatrix(m0, data0, qp, qd_p).copy()
        gp = pin.computeGeneralizedGravity(m0, data0, qp).copy()
    M = np.zeros_like(Mf)
    C = np.zeros_like(Mf)
    M[np.ix_(p, p)] = Mp[np.ix_(p, p)]
    M[np.ix_(a, a)] = Mf[np.ix_(a, a)]
    C[np.ix_(p, p)] = Cp[np.ix_(p, p)]
    C[np.ix_(a, a)] = Cm[np.ix_(a, a)]
    g = np.where(mask, gp, gf)
    return M, C, g


@dataclass(frozen=True)
class ReferenceTerms:
    """The reduced dynamics along a reference velocity at one state.

    Attributes:
        T: K v_r' + C_r v_r + D_r v_r + g_r of the controller's model variant, shape (nv,) [N, N·m].
        T_full: The same with the full model (equal to ``T`` for ``"full"``).
        Y: Reduced regressor Fᵀ Y(q, q', F v_r, F v_r' + F' v_r), shape (nv, p): T_full = Y π + D_r v_r.
        friction_columns: Fᵀ diag(F v_r) per coordinate: D_r v_r = friction_columns @ d, shape (nv, n).
        F: The null-space basis F(q), shape (n, nv).
    """

    T: np.ndarray
    T_full: np.ndarray
    Y: np.ndarray
    friction_columns: np.ndarray
    F: np.ndarray


class ReferenceDynamics:
    """Evaluate T = K v_r' + C_r v_r + D_r v_r + g_r and its regressor for a robot (see module doc).

    Args:
        robot: The robot whose parameters are used (the estimate, for a controller).
        model: Model variant of ``T``.
    """

    def __init__(self, robot: MobileManipulator, model: str = "full") -> None:
        self.robot = robot
        self.model = model
        self.parameters = dynamic_parameters(robot)
        self._data = robot.model.createData()
        self._data0 = robot.platform_only_model.createData()
        self._zeros = np.zeros(robot.n)

    def evaluate(self, q: np.ndarray, v: np.ndarray, v_r: np.ndarray, vdot_r: np.ndarray) -> ReferenceTerms:
        """The terms at state (q, v) for the reference velocity v_r and acceleration v_r' (each (nv,)).

        q (n,) and v (nv,) are float arrays the caller has checked (a controller's ``as_state``).
        """
        robot, mdl, data = self.robot, self.robot.model, self._data
        cons = robot.constraint
        F = cons.basis_at(q)
        qdot = F @ v
        Fd = cons.basis_dot(q, qdot)
        b = F @ v_r
        acc = F @ vdot_r + Fd @ v_r
        qp = robot._to_pin(q)
        # C(q, q') b = ¼ [c(q' + b) - c(q' - b)] (module doc); each call returns a new array
        Y = pin.computeJointTorqueRegressor(mdl, data, qp, qdot + b, self._zeros)
        Y -= pin.computeJointTorqueRegressor(mdl, data, qp, qdot - b, self._zeros)
        Y *= 0.25
        Y += pin.computeJointTorqueRegressor(mdl, data, qp, self._zeros, acc)
        Yr = F.T @ Y
        fric_cols = F.T * b  # column j: F[j, :] b_j, so that fric_cols @ d = Fᵀ (d ∘ b)
        friction = fric_cols @ robot.damping
        T_full = Yr @ self.parameters + friction
        if self.model == "full":
            T = T_full
        else:
            M, C, g = variant_matrices(robot, data, self._data0, qp, qdot, self.model)
            T = F.T @ (M @ acc + C @ b + g) + friction
        return ReferenceTerms(T, T_full, Yr, fric_cols, F)


__all__ = ["InverseDynamics", "ReferenceDynamics", "ReferenceTerms", "dynamic_parameters", "variant_matrices"]
