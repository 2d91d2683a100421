"""Computed-torque (feedback-linearizing) control in joint space, Eq. (29)-(32).

On the reduced model K(q) v' = S(q) τ + C(q, v) of a robot whose reduced velocity
integrates to configuration coordinates, q_r = q[independent_indices] with
q_r' = v (omnidirectional platforms: q_r = (x, y, phi, arm joints)), the law

.. math::
    S\\tau = K u - C \\quad (29), \\qquad v' = u \\quad (30), \\qquad
    u = \\ddot q_d - 2\\Lambda \\dot{\\tilde q} - \\Lambda^2 \\tilde q \\quad (31)

with q̃ = q_r - q_d gives, when the controller's model is the plant's, the error
dynamics (32)

.. math:: \\ddot{\\tilde q} + 2\\Lambda\\dot{\\tilde q} + \\Lambda^2\\tilde q = 0, \\qquad
          \\tilde q(t) = (\\tilde q_0 + (\\dot{\\tilde q}_0 + \\lambda \\tilde q_0)\\, t)\\, e^{-\\lambda t}

(per coordinate, for Λ = diag(λ)). S is square and invertible for a platform with
as many wheels as degrees of freedom; with more wheels τ is the least-norm solution.
"""

from __future__ import annotations

import numpy as np

from ._model import InverseDynamics
from .base import Controller, as_gain_matrix, as_state, require_fully_actuated, require_integrable
from .references import Reference, as_reference


class ComputedTorqueController(Controller):
    """τ = S⁻¹ (K u - C), u = q_d'' - 2Λ q̃' - Λ² q̃ (Eq. 29-31) on the robot it believes in.

    Args:
        robot: The controller's model of the plant (an omnidirectional mobile manipulator).
        reference: Desired q_d(t) of the nv coordinates q[robot.independent_indices]
            (``robot.reduced_velocity_names``), a :class:`~mm_dyn.controllers.references.Reference`
            of dimension nv, or a constant array.
        lam: λ > 0 [1/s]: a scalar, a vector of nv, or an nv×nv symmetric positive definite Λ.
        model: ``"full"``, ``"no_coupling"`` or ``"decoupled"``: the K and C used in (29).

    Raises:
        ControlLawNotApplicableError: a nonholonomic platform (its v does not integrate).
        ShapeError, InvalidArgumentError: a reference or gain of the wrong shape or sign.
        ModelVariantError: unknown ``model``.
    """

    law_name = "computed torque"

    def __init__(self, robot, reference: Reference, lam=2.0, *, model: str = "full") -> None:
        super().__init__(robot, model)
        require_integrable(robot, "ComputedTorqueController")
        require_fully_actuated(robot, "ComputedTorqueController")
        self.reference = as_reference(reference, robot.nv, "reference")
        self.Lambda = as_gain_matrix("lam", lam, robot.nv)
        self._K_d = 2.0 * self.Lambda
        self._K_p = self.Lambda @ self.Lambda
        self._idx = robot.independent_indices
        self._inverse = InverseDynamics(robot, model)

    def errors(self, t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q̃, q̃') = (q_r - q_d, v - q_d') at time t, each (nv,)."""
        q, v = as_state(self.robot, q, v)
        ref = self.reference.evaluate(t)
        return q[self._idx] - ref.position, v - ref.velocity

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        q, v = as_state(self.robot, q, v)
        ref = self.reference.evaluate(t)
        e = q[self._idx] - ref.position
        edot = v - ref.velocity
        u = ref.acceleration - self._K_d @ edot - self._K_p @ e
        return self._inverse(q, v, u)


__all__ = ["ComputedTorqueController"]
