"""Minimal coordinates of a mobile manipulator and their conversion to Pinocchio's configuration.

The user-facing configuration is the paper's minimal coordinates

.. math:: q = [x, y, \\varphi, \\ldots] \\in \\mathbb{R}^n

the platform pose (x, y [m], phi [rad]) followed by every joint of the model in
Pinocchio's order (wheel angles and arm joints, one float each, [m] or [rad]).
Its time derivative q' is Pinocchio's velocity vector, so Jacobians and mass
matrices from Pinocchio are taken with respect to q directly. Pinocchio's own
configuration differs only for continuous joints, stored there as (cos, sin).
"""

from __future__ import annotations

import numpy as np

from ._validation import as_positive, as_vector
from .dynamics import MODEL_VARIANTS


class CoordinatesMixin:
    """Coordinate methods of :class:`~mm_dyn.MobileManipulator`."""

    def to_pinocchio(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration of minimal coordinates ``q`` ∈ R^n (continuous joints as (cos, sin))."""
        q = self._check_q(q)
        return self._to_pin(q)

    def _to_pin(self, q: np.ndarray) -> np.ndarray:
        plain_q, plain_v, cont_v, cos_q, sin_q = self._pin_index
        qp = np.empty(self.model.nq)
        qp[plain_q] = q[plain_v]
        if self._has_cont:
            a = q[cont_v]
            qp[cos_q] = np.cos(a)
            qp[sin_q] = np.sin(a)
        return qp

    def from_pinocchio(self, q_pin: np.ndarray) -> np.ndarray:
        """Minimal coordinates q ∈ R^n of a Pinocchio configuration (angles of continuous joints in (-pi, pi])."""
        q_pin = as_vector("q_pin", q_pin, self.model.nq)
        q = np.empty(self.n)
        q[self._plain_v] = q_pin[self._plain_q]
        if self._has_cont:
            q[self._cont_v] = np.arctan2(q_pin[self._cont_q + 1], q_pin[self._cont_q])
        return q

    def neutral(self) -> np.ndarray:
        """The zero configuration q = 0 ∈ R^n (clipped into joint limits; mimic joints at their offset)."""
        return self._mimic_consistent(np.clip(np.zeros(self.n), self.lower_limits, self.upper_limits))

    def random_configuration(self, rng: np.random.Generator | int | None = None, base_range: float = 1.0) -> np.ndarray:
        """A random q ∈ R^n: base x, y uniform in ±``base_range`` [m], angles in their limits or ±pi.

        Mimic joints follow their primary joint (q_mimic = m q_primary + offset).
        """
        rng = np.random.default_rng(rng)
        base_range = as_positive("base_range", base_range)
        lo = np.where(np.isfinite(self.lower_limits), self.lower_limits, -np.pi)
        hi = np.where(np.isfinite(self.upper_limits), self.upper_limits, np.pi)
        lo[:2], hi[:2] = -base_range, base_range
        return self._mimic_consistent(rng.uniform(lo, hi))

    def _mimic_consistent(self, q: np.ndarray) -> np.ndarray:
        for m in self.mimic_joints:
            q[m.index] = m.multiplier * q[m.primary_index] + m.offset
        return q

    def index(self, joint: str) -> int:
        """Index of a joint's coordinate in q."""
        return self._index_of_joint(joint)

    def _check_q(self, q) -> np.ndarray:
        return as_vector(
            "q",
            q,
            self.n,
            self.coordinate_names,
            lambda: "minimal coordinates: " + ", ".join(self.coordinate_names[:8]),
        )

    def _check_qdot(self, qdot, name: str = "qdot") -> np.ndarray:
        return as_vector(name, qdot, self.n, self.coordinate_names)

    def _check_v(self, v, name: str = "v") -> np.ndarray:
        return as_vector(
            name,
            v,
            self.nv,
            self.reduced_velocity_names,
            lambda: "reduced velocity: " + ", ".join(self.reduced_velocity_names[:8]),
        )

    def _check_tau(self, tau) -> np.ndarray:
        return as_vector("tau", tau, self.nu, self.input_names, lambda: "inputs: " + ", ".join(self.input_names[:8]))

    def _check_variant(self, model: str) -> str:
        if model not in MODEL_VARIANTS:
            from .exceptions import ModelVariantError

            raise ModelVariantError(model, MODEL_VARIANTS)
        return model
