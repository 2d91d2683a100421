"""Robust sliding-mode control on the reduced model, Eq. (39)-(46) with the ERRATA fixes.

For a robot whose reduced velocity integrates (q_r = q[independent_indices],
q_r' = v: omnidirectional platforms), write the reduced dynamics as

.. math:: K(q)\\,\\dot v + C_r(q, v)\\,v + D_r v + g_r(q) = S\\tau,
          \\qquad C_r = F^T(M\\dot F + C F),\\ D_r = F^T D F,\\ g_r = F^T g

(K' - 2C_r skew-symmetric, ERRATA). With q̃ = q_r - q_d, Λ symmetric positive definite,

.. math::
    s = \\dot{\\tilde q} + \\Lambda\\tilde q = v - v_r, \\qquad v_r = \\dot q_d - \\Lambda\\tilde q \\quad (40)

and V = ½ sᵀ K s (41, A → K) gives V' = sᵀ(Sτ - K v_r' - C_r v_r - D_r v_r - g_r) - sᵀ D_r s (42).
The law (43)-(44), in generalized forces along v,

.. math::
    S\\tau = \\hat T - k \\circ \\mathrm{sgn}(s), \\qquad
    \\hat T = \\hat K \\dot v_r + \\hat C_r v_r + \\hat D_r v_r + \\hat g_r

with T̂ from the ESTIMATED model (the controller's robot) and
k_i ≥ |(T̂ - T)_i| + η_i (45) gives V' ≤ -Σ η_i |s_i| (46): s reaches zero in finite
time and stays. ``boundary_layer`` Φ replaces sgn(s) by sat(s/Φ) against chattering;
s then reaches and stays in |s_i| ≲ Φ_i.

The gain k is either given, or computed at every call from bound (45) for a stated
:class:`ParameterUncertainty`. The dynamics are linear in Pinocchio's inertial
parameters π (10 per body) and in the damping coefficients d, T = Y π + D_r v_r, so
with |π_j - π̂_j| ≤ ρ_I |π̂_j| and |d_j - d̂_j| ≤ ρ_D d̂_j

.. math:: |T - \\hat T|_i \\le \\rho_I \\sum_j |Y_{ij}\\hat\\pi_j| + \\rho_D \\sum_j |(F^T)_{ij} \\hat d_j (F v_r)_j|

(a bound over the whole box of parameters, not an estimate at one corner). With a
partial ``model``, the known neglected part |T̂_full - T̂_model| is added.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mm_dyn.exceptions import InvalidArgumentError

from ._model import ReferenceDynamics, ReferenceTerms
from .base import (
    Controller,
    as_gain_matrix,
    as_positive_vector,
    as_state,
    require_fully_actuated,
    require_integrable,
    solve_inputs,
)
from .references import Reference, as_reference


@dataclass(frozen=True)
class ParameterUncertainty:
    """Relative bounds on the estimated parameters, for the gain bound (45).

    Attributes:
        inertial: ρ_I ≥ 0: every inertial parameter of every body (mass m, first moments
            m c, inertia about the body frame origin, Pinocchio's 10 per body) is within
            ±ρ_I of its estimate. Lengths (the joint placements) are exact.
        damping: ρ_D ≥ 0: every viscous coefficient within ±ρ_D of its estimate.

    Table 2 against Table 1 lies within ``ParameterUncertainty(0.3, 0.3)``
    (masses up to +30 %, inertias about the joint +5 %, damping +30 %).
    """

    inertial: float = 0.3
    damping: float = 0.3

    def __post_init__(self) -> None:
        for name in ("inertial", "damping"):
            val = getattr(self, name)
            if not isinstance(val, int | float) or not np.isfinite(val) or val < 0:
                raise InvalidArgumentError(name, val, "a finite relative bound ≥ 0 (0.3 for ±30 %)")


class SlidingModeController(Controller):
    """τ = S⁻¹ (T̂ - k ∘ sgn(s)) on the reduced model (Eq. 43-45), optionally with a boundary layer.

    Args:
        robot: The controller's model of the plant (the estimated parameters).
        reference: Desired q_d(t) of the nv coordinates q[robot.independent_indices],
            a Reference of dimension nv.
        lam: Λ [1/s]: scalar, vector of nv or an nv×nv symmetric positive definite matrix.
        gain: Constant k, scalar or (nv,) [N or N·m along v], instead of the bound.
        uncertainty: A :class:`ParameterUncertainty` (or one float ρ for both) for k from
            bound (45) at every call.
        eta: η_i > 0 of (45)-(46) [N or N·m], scalar or (nv,).
        boundary_layer: Φ_i > 0 [units of v: m/s, rad/s], scalar or (nv,): sat(s/Φ) in
            place of sgn(s); ``None`` keeps sgn(s).
        model: ``"full"``, ``"no_coupling"`` or ``"decoupled"``: the estimated model of T̂.

    Raises:
        ControlLawNotApplicableError: a nonholonomic platform.
        InvalidArgumentError: neither or both of ``gain`` and ``uncertainty``.
        ShapeError: gains of the wrong shape.
    """

    law_name = "sliding mode"

    def __init__(
        self,
        robot,
        reference: Reference,
        lam=2.0,
        *,
        gain=None,
        uncertainty: ParameterUncertainty | float | None = None,
        eta=0.1,
        boundary_layer=None,
        model: str = "full",
    ) -> None:
        super().__init__(robot, model)
        require_integrable(robot, "SlidingModeController")
        require_fully_actuated(robot, "SlidingModeController")
        nv = robot.nv
        self.reference = as_reference(reference, nv, "reference")
        self.Lambda = as_gain_matrix("lam", lam, nv)
        if (gain is None) == (uncertainty is None):
            raise InvalidArgumentError(
                "gain/uncertainty",
                (gain, uncertainty),
                "exactly one of gain= (a constant k) and uncertainty= (k from bound (45))",
            )
        self.gain = None if gain is None else as_positive_vector("gain", gain, nv)
        if isinstance(uncertainty, int | float) and not isinstance(uncertainty, bool):
            uncertainty = ParameterUncertainty(float(uncertainty), float(uncertainty))
        if uncertainty is not None and not isinstance(uncertainty, ParameterUncertainty):
            raise InvalidArgumentError("uncertainty", uncertainty, "a ParameterUncertainty or a relative bound ρ ≥ 0")
        self.uncertainty = uncertainty
        self.eta = as_positive_vector("eta", eta, nv)
        self.boundary_layer = (
            None if boundary_layer is None else as_positive_vector("boundary_layer", boundary_layer, nv)
        )
        self._terms = ReferenceDynamics(robot, model)
        self._abs_pi = np.abs(self._terms.parameters)
        self._idx = robot.independent_indices
        self._S_rows = robot.input_indices

    # -- pieces of the law -------------------------------------------------------------------
    def sliding_variables(self, t: float, q: np.ndarray, v: np.ndarray):
        """(s, v_r, v_r') at time t: s = q̃' + Λ q̃, v_r = q_d' - Λ q̃, v_r' = q_d'' - Λ q̃' (Eq. 40)."""
        q, v = as_state(self.robot, q, v)
        return self._sliding(t, q, v)

    def _sliding(self, t: float, q: np.ndarray, v: np.ndarray):
        """(s, v_r, v_r') of checked arrays q, v."""
        ref = self.reference.evaluate(t)
        e = q[self._idx] - ref.position
        edot = v - ref.velocity
        v_r = ref.velocity - self.Lambda @ e
        vdot_r = ref.acceleration - self.Lambda @ edot
        return v - v_r, v_r, vdot_r

    def sliding_surface(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """s(t) ∈ R^{nv} (Eq. 40)."""
        return self.sliding_variables(t, q, v)[0]

    def reference_terms(self, q: np.ndarray, v: np.ndarray, v_r: np.ndarray, vdot_r: np.ndarray) -> ReferenceTerms:
        """T̂ = K̂ v_r' + Ĉ_r v_r + D̂_r v_r + ĝ_r and its regressor at (q, v) (Eq. 44)."""
        return self._terms.evaluate(q, v, v_r, vdot_r)

    def bound(self, terms: ReferenceTerms) -> np.ndarray:
        """max |T - T̂| over the uncertainty box (Eq. 45 without η), shape (nv,)."""
        unc = self.uncertainty
        out = unc.inertial * (np.abs(terms.Y) @ self._abs_pi)
        out += unc.damping * (np.abs(terms.friction_columns) @ self.robot.damping)
        if self.model != "full":
            out += np.abs(terms.T_full - terms.T)
        return out

    def gain_at(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """k(t) ∈ R^{nv}: the constant gain, or bound (45) + η at this state."""
        if self.gain is not None:
            return self.gain
        _, v_r, vdot_r = self.sliding_variables(t, q, v)
        return self.bound(self.reference_terms(q, v, v_r, vdot_r)) + self.eta

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        q, v = as_state(self.robot, q, v)
        s, v_r, vdot_r = self._sliding(t, q, v)
        terms = self._terms.evaluate(q, v, v_r, vdot_r)
        k = self.gain if self.gain is not None else self.bound(terms) + self.eta
        if self.boundary_layer is None:
            switch = np.sign(s)
        else:  # sat(s / Φ); np.clip's own checks cost more than the two ufuncs
            switch = np.minimum(np.maximum(s / self.boundary_layer, -1.0), 1.0)
        f = terms.T - k * switch
        return solve_inputs(terms.F[self._S_rows].T, f)


__all__ = ["ParameterUncertainty", "SlidingModeController"]
