"""Skid steer: the instantaneous-centre-of-rotation (ICR) kinematic approximation.

Four or more fixed wheels on two sides (Husky, Jackal, Warthog) cannot all roll
without slipping while the base turns: the base turns by skidding. The field's
standard approximation (Mandow et al. 2007, "Experimental kinematics for wheeled
skid-steer mobile robots"; Kozłowski and Pazderski 2004, "Modeling and control of
a 4-wheel skid-steering mobile robot") replaces the skidding contacts by an
equivalent kinematic model, in the platform frame with ν = (ẋ_b, ẏ_b, φ'):

.. math::
    v_L = \\dot x_b - y_L^{e} \\dot\\varphi,\\quad v_R = \\dot x_b - y_R^{e} \\dot\\varphi,\\qquad
    \\dot\\varphi = \\frac{v_R - v_L}{\\alpha B},\\qquad \\dot y_b + x_0 \\dot\\varphi = 0,

where v_L, v_R [m/s] are the rim speeds of the left and right wheels (the wheels of one
side turn together, r_j θ'_j equal along a side), B [m] the distance between the sides'
wheel centres, α ≥ 1 the track factor (α B the effective track, y_{L,R}^e = y_mid ± α B / 2
the effective lateral positions of the two sides about the sides' midline y_mid), and
x_0 [m] the longitudinal offset of the ICR line: the body's lateral velocity is zero at
x = x_0 in the platform frame. α and x_0 are identified from experiments (Mandow et al.:
α ≈ 1.5-2 on a Pioneer 3-AT on several surfaces; x_0 ≈ 0 near the centre of mass).

**An approximation**: the rows above are imposed as ideal constraints, A(q) q' = 0; their
constraint forces do no work, so the energy the real base dissipates by skidding is not in
the model (add it as joint damping, or as a force on the base). The reduced velocity v holds
the first left and first right wheel speeds and the arm joint speeds; every wheel is an input
(over-actuated with more than two: least-norm τ). The constraint is constant in the platform
frame, so every fast path of the bolted-wheel platforms applies.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from .constraints import BASE, PlatformConstraint
from .exceptions import InvalidArgumentError, PlatformError
from .platforms import Platform, Wheel
from .resolved import MimicJoint, ResolvedWheel


def _side(name: str, wheels) -> tuple[str, ...]:
    if isinstance(wheels, str) or not isinstance(wheels, Sequence) or not all(isinstance(w, str) and w for w in wheels):
        raise InvalidArgumentError(name, wheels, "a list of wheel joint names")
    if len(wheels) < 2:
        raise InvalidArgumentError(
            name,
            list(wheels),
            "two or more wheel joints on this side: a base with one wheel per side rolls without skidding, "
            "DifferentialDrive(left_wheel=..., right_wheel=...)",
        )
    return tuple(wheels)


class SkidSteer(Platform):
    """A skid-steer base (the ICR kinematic approximation of :mod:`mm_dyn.skid_steer`), e.g. Husky, Jackal.

    Args:
        left, right: The wheel joints of each side (two or more per side), front to rear.
        track_factor: α ≥ 1, the effective track over the sides' distance B (default 1 when
            ``effective_track`` is not given).
        effective_track: α B [m], instead of ``track_factor``.
        icr_offset: x_0 [m], where the body's lateral velocity is zero along the platform's x axis.
        radius: Wheel radius [m]; ``None`` reads it from the URDF.

    Attributes:
        left, right: The sides' wheel joints.
        track_factor, effective_track, icr_offset: As given (one of the first two None).
    """

    kind = "skid_steer"
    independent = "wheels"

    def __init__(
        self,
        left: Sequence[str],
        right: Sequence[str],
        track_factor: float | None = None,
        effective_track: float | None = None,
        icr_offset: float = 0.0,
        radius: float | None = None,
    ) -> None:
        self.left = _side("left", left)
        self.right = _side("right", right)
        if track_factor is not None and effective_track is not None:
            raise InvalidArgumentError(
                "effective_track", effective_track, "None when track_factor is given (pass one of the two)"
            )
        if track_factor is None and effective_track is None:
            track_factor = 1.0
        if track_factor is not None and not (
            isinstance(track_factor, int | float) and math.isfinite(track_factor) and track_factor >= 1.0
        ):
            raise InvalidArgumentError(
                "track_factor", track_factor, "α >= 1 (the effective track α B is at least the wheels' track B)"
            )
        if effective_track is not None and not (
            isinstance(effective_track, int | float) and math.isfinite(effective_track) and effective_track > 0
        ):
            raise InvalidArgumentError("effective_track", effective_track, "a positive effective track α B [m]")
        if not (isinstance(icr_offset, int | float) and math.isfinite(icr_offset)):
            raise InvalidArgumentError("icr_offset", icr_offset, "a finite longitudinal offset x_0 [m]")
        self.track_factor = None if track_factor is None else float(track_factor)
        self.effective_track = None if effective_track is None else float(effective_track)
        self.icr_offset = float(icr_offset)
        super().__init__([Wheel(w, "conventional", radius) for w in (*self.left, *self.right)])

    def __repr__(self) -> str:
        return f"SkidSteer(left={list(self.left)!r}, right={list(self.right)!r})"


class SkidSteerConstraint(PlatformConstraint):
    """The constraint of a :class:`SkidSteer` base (an approximation; see :mod:`mm_dyn.skid_steer`).

    Attributes:
        skid_steer: True (the rows are the ICR approximation, not rolling contacts).
        track: B [m]; effective_track: α B [m]; icr_offset: x_0 [m].
        wheels: The resolved wheels (left side, then right side).
    """

    skid_steer = True

    def __init__(
        self,
        model: pin.Model,
        platform: SkidSteer,
        wheels: list[ResolvedWheel],
        mimics: Sequence[MimicJoint],
        to_pin: Callable[[np.ndarray], np.ndarray],
    ) -> None:
        self.platform = platform
        self.wheels = tuple(wheels)
        self.casters = ()
        self.mimics = tuple(mimics)
        self._model = model
        self._data = model.createData()
        self._to_pin = to_pin
        self.n = n = model.nv
        self.platform_frame_constant = True
        self.caster_basis = None
        self.platform_indices = np.array(list(BASE) + [w.index for w in wheels], dtype=int)
        self.configuration_indices = np.array([2], dtype=int)
        nl = len(platform.left)
        left, right = self.wheels[:nl], self.wheels[nl:]
        for w in self.wheels:
            t = np.cross([0.0, 0.0, 1.0], w.axis_in_platform)
            if abs(abs(t[0]) - 1.0) > 1e-6:
                raise PlatformError(
                    f"SkidSteer: wheel {w.joint!r} does not roll along the platform's x axis (its rolling direction "
                    f"is {np.round(t, 6).tolist()}); a skid-steer base's wheels roll forward and back"
                )
        y_l = np.mean([w.center_in_platform[1] for w in left])
        y_r = np.mean([w.center_in_platform[1] for w in right])
        if y_l <= y_r:
            raise PlatformError(
                f"SkidSteer: the left wheels {list(platform.left)} are not to the left (+y) of the right wheels "
                f"{list(platform.right)}; swap left= and right="
            )
        self.track = float(y_l - y_r)
        self.effective_track = (
            platform.effective_track if platform.effective_track is not None else platform.track_factor * self.track
        )
        self.icr_offset = platform.icr_offset
        y_mid = 0.5 * (y_l + y_r)
        # rim speed of wheel j per unit θ'_j: the centre moves along -t at r θ' (t = z × a), so forward at -r t_x θ'
        self._rim = {w.index: -w.radius * float(np.cross([0.0, 0.0, 1.0], w.axis_in_platform)[0]) for w in wheels}
        rows = []
        l0, r0 = left[0], right[0]
        half = 0.5 * self.effective_track
        # ẋ_b - y_mid φ' - (v_L + v_R)/2 = 0 and φ' - (v_R - v_L)/(α B) = 0
        row = np.zeros(n)
        row[0], row[2] = 1.0, -y_mid
        row[l0.index] -= 0.5 * self._rim[l0.index]
        row[r0.index] -= 0.5 * self._rim[r0.index]
        rows.append(row)
        row = np.zeros(n)
        row[2] = 1.0
        row[r0.index] -= self._rim[r0.index] / (2 * half)
        row[l0.index] += self._rim[l0.index] / (2 * half)
        rows.append(row)
        row = np.zeros(n)  # ẏ_b + x_0 φ' = 0
        row[1], row[2] = 1.0, self.icr_offset
        rows.append(row)
        for side in (left, right):  # the wheels of one side turn together: equal rim speeds
            for w in side[1:]:
                row = np.zeros(n)
                row[w.index] = self._rim[w.index]
                row[side[0].index] = -self._rim[side[0].index]
                rows.append(row)
        for m in self.mimics:
            row = np.zeros(n)
            row[m.index] = 1.0
            row[m.primary_index] = -m.multiplier
            rows.append(row)
        self._body_rows = np.array(rows)
        self.k = len(rows)
        self.row_indices = np.arange(self.k)
        dep = list(BASE) + [w.index for w in (*left[1:], *right[1:])] + [m.index for m in self.mimics]
        self.dependent_indices = self._dep = np.array(dep, dtype=int)
        self.independent_indices = np.setdiff1d(np.arange(n), self._dep)
        self.nv = len(self.independent_indices)
        # wheel-free (planning) form: the lateral row alone; wheel rates from the base rates
        self._G_body = np.array([[0.0, 1.0, self.icr_offset]])
        W = np.zeros((len(wheels), 3))
        for k, w in enumerate(wheels):
            y_e = y_mid + half if k < nl else y_mid - half
            W[k] = np.array([1.0, 0.0, -y_e]) / self._rim[w.index]
        self._W = W
        self.k_kinematic = 1
        q0 = pin.neutral(model)
        f0, f90, f180 = (self._basis_general(self._q_at_heading(q0, a)) for a in (0.0, math.pi / 2, math.pi))
        self._Fk = 0.5 * (f0 + f180)
        self._Fc = 0.5 * (f0 - f180)
        self._Fs = f90 - self._Fk

    def _all_rows(self, q_pin: np.ndarray, qdot: np.ndarray | None = None):
        """The rows at q_pin: the platform-frame rows with their base columns rotated by the heading."""
        jm = self._model.joints[3]
        phi = q_pin[jm.idx_q] if jm.nq == 1 else math.atan2(q_pin[jm.idx_q + 1], q_pin[jm.idx_q])
        c, s = math.cos(phi), math.sin(phi)
        B = self._body_rows
        A = B.copy()
        # ν_xy = Rᵀ(φ) (ẋ, ẏ): A[:, x] = c B_x - s B_y, A[:, y] = s B_x + c B_y
        A[:, 0], A[:, 1] = c * B[:, 0] - s * B[:, 1], s * B[:, 0] + c * B[:, 1]
        if qdot is None:
            return A
        dA = np.zeros_like(A)
        dA[:, 0], dA[:, 1] = -s * B[:, 0] - c * B[:, 1], c * B[:, 0] - s * B[:, 1]
        return A, dA * qdot[2]


__all__ = ["SkidSteer", "SkidSteerConstraint"]
