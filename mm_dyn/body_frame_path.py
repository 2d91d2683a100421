"""The body-frame fast path of the full model's dynamics: the per-step calls on the platform-frame body model.

:meth:`~mm_dyn.MobileManipulator.forward_dynamics` of the full model and the simulation's
right-hand side go through here: ν = Ñ μ with μ = P(phi)ᵀ v, the KKT solve of
:mod:`mm_dyn.body_frame` (bolted wheels and casters) or of :mod:`mm_dyn.body_frame_steered`
(steered bases, rows A_b(β) in the platform frame), then v' = P μ' + P' μ. The reduced form
of :mod:`mm_dyn.dynamics` is the reference (tested equal). With casters or steered wheels (and v
without base rates) the NumPy work between Pinocchio's calls is one compiled kernel where numba is
installed (:mod:`mm_dyn.body_frame_kernels`; the path object's ``kernels`` flag, set at load).
"""

from __future__ import annotations

import math

import numpy as np

from .body_frame_steered import SteeredBodyFrame


class BodyFrameMixin:
    """The body-frame fast path of :class:`~mm_dyn.dynamics.DynamicsMixin` (its per-step methods)."""

    def _setup_steered_fast_path(self) -> None:
        """A steered base's full dynamics by the KKT solve with A_b(β) (:mod:`mm_dyn.body_frame_steered`).

        v holds no base rates on a steered base (x', y' are dependent), so μ = v; a platform whose
        v or inputs held them would keep the reduced path (no steered platform class does).
        """
        if self._base_in_v or self._base_inputs:
            self._fast = False
            return
        self._steered_body = SteeredBodyFrame(self._body, self.constraint.caster_basis, self._E_rows)
        self._plain = False

    def _fd_full(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Fast path of the full model: v' of K v' = S tau + C in the platform frame.

        With mu = P(phi)ᵀ v (v's base part rotated into the platform frame; P = I when v
        holds wheel speeds) and nu = Ñ mu: mu' from the body model's KKT solve
        (:mod:`mm_dyn.body_frame`, or :mod:`mm_dyn.body_frame_steered` on a steered base, mu = v),
        then v' = P mu' + P' mu.
        """
        if self._plain:  # v without base rates, no casters, no base inputs: _nudot inline (called per step)
            phi = q[2]
            c, s = math.cos(phi), math.sin(phi)
            body = self._body
            nu = body.N0.dot(v)
            tau_b = self._body_forces(nu, tau)
            return body.acceleration(q, c, s, nu, tau_b)[body.independent]
        path = self._steered_body or self._body
        if path.kernels and not (self._base_in_v or self._base_inputs):
            # one compiled kernel and Pinocchio's KKT solve (mm_dyn.body_frame_kernels); None: the NumPy path decides
            out = path.forward(q, v, tau, self._neg_damping)
            if out is not None:
                return out
        phi = q[2]
        c, s = math.cos(phi), math.sin(phi)
        mu, _, mudot = self._mudot(q, v, tau, c, s)
        return self._vdot_from_mudot(mu, mudot, c, s)

    def _mudot(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, c: float, s: float):
        """(mu, nu, mu') of the body-frame fast path; see :meth:`_fd_full`."""
        if self._steered_body is not None:
            _, nu, nudot = self._nudot(q, v, tau, c, s)
            return v, nu, nudot[self._body.independent]
        mu, nu, tau_b = self._body_inputs(q, v, tau, c, s)
        return mu, nu, self._body.mu_acceleration(q, c, s, nu, tau_b)

    def _nudot(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, c: float, s: float):
        """(mu, nu, nu') of the body-frame fast path, nu' = Ñ mu' + Ñ' mu."""
        steered = self._steered_body
        if steered is not None:  # mu = v: a steered base's x', y' are never in v (mm_dyn.body_frame_steered)
            nu = steered.velocity(q, v)
            return v, nu, steered.acceleration(q, c, s, nu, self._body_forces(nu, tau))
        mu, nu, tau_b = self._body_inputs(q, v, tau, c, s)
        return mu, nu, self._body.acceleration(q, c, s, nu, tau_b)

    def _body_forces(self, nu: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """τ_b = E τ - D ν, the generalised forces on the body model, shape (n,).

        Without friction a work buffer whose input rows alone are ever written (zero elsewhere),
        overwritten by the next call.
        """
        if self._has_friction:
            tau_b = self._neg_damping * nu
            tau_b[self._E_slice] += tau
            return tau_b
        tau_b = self._tau_b
        tau_b[self._E_slice] = tau
        return tau_b

    def _body_inputs(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, c: float, s: float):
        """(mu, nu, tau_b) of the body-frame fast path: tau_b = E tau - D nu in the platform frame."""
        if self._base_in_v:
            mu = v.copy()
            x, y = v[:2].tolist()  # Python floats: cheaper than numpy scalars
            mu[0] = c * x + s * y
            mu[1] = -s * x + c * y
        else:
            mu = v
        body = self._body
        nu = body.velocity(q, mu)
        tau_b = self._body_forces(nu, tau)
        if self._base_inputs:
            # free planar base: (F_x, F_y) are world-frame forces; the body model works in the platform frame
            tau_b = tau_b.copy()
            fx, fy = tau_b[0], tau_b[1]
            tau_b[0], tau_b[1] = c * fx + s * fy, -s * fx + c * fy
        return mu, nu, tau_b

    def _qdot_vdot(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q', v') of the full model at (q, v, tau): the right-hand side of the simulation."""
        if not self._fast:
            r = self._reduced(q, v, "full")
            return r.qdot, r.forward(tau)
        phi = q[2]
        c, s = math.cos(phi), math.sin(phi)
        path = self._steered_body or self._body
        if path.kernels and not (self._base_in_v or self._base_inputs):  # as in _fd_full
            vdot = path.forward(q, v, tau, self._neg_damping)
            if vdot is not None:
                nu = path._kbuf.nu
                qdot = nu.copy()
                qdot[0] = c * nu[0] - s * nu[1]
                qdot[1] = s * nu[0] + c * nu[1]
                return qdot, vdot
        mu, nu, mudot = self._mudot(q, v, tau, c, s)
        qdot = nu.copy()
        qdot[0] = c * nu[0] - s * nu[1]
        qdot[1] = s * nu[0] + c * nu[1]
        return qdot, self._vdot_from_mudot(mu, mudot, c, s)

    def _vdot_from_mudot(self, mu, mudot, c, s):
        if not self._base_in_v:
            return mudot
        m0, m1, w = mu[:3].tolist()  # w = phi' = v[2]
        a0, a1 = mudot[:2].tolist()
        vdot = mudot.copy()
        vdot[0] = c * a0 - s * a1 - w * (s * m0 + c * m1)
        vdot[1] = s * a0 + c * a1 + w * (c * m0 - s * m1)
        return vdot
