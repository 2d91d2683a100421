""":class:`GroundContactMixin`: the ground-contact methods of :class:`~mm_dyn.MobileManipulator`."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence

import numpy as np

from ..exceptions import InvalidArgumentError
from .contacts import Contact, floor_height, support_contacts, wheel_contacts
from .detection import detect_support_points
from .forces import GroundModel
from .ground_forces import GroundForces

#: Default Coulomb friction coefficient of every wheel [-]: rubber on a dry indoor floor
#: (0.6-0.8 is typical; the low end, to err on the safe side).
DEFAULT_FRICTION_COEFFICIENT = 0.6


def _check_mu(value, name: str = "friction_coefficient") -> float:
    try:
        mu = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(name, value, "a friction coefficient μ > 0 (a number, or a dict per wheel)") from exc
    if not np.isfinite(mu) or mu <= 0.0:
        raise InvalidArgumentError(name, value, "a finite friction coefficient μ > 0, e.g. 0.6 for rubber on a floor")
    return mu


def _bundled_support_points(robot):
    from ..bundled import BUNDLED  # noqa: PLC0415

    spec = BUNDLED.get(robot.name)
    if spec is None or robot.source is None or not str(robot.source).endswith(spec.file):
        return None
    points = getattr(spec, "support_points", ())
    return list(points) if points else None


class GroundContactMixin:
    """Floor contacts, ground forces and tip-over stability (see :mod:`mm_dyn.contact`)."""

    # -- settings ------------------------------------------------------------------------------
    @property
    def support_points(self) -> tuple[Contact, ...]:
        """The support points (contacts that carry load but no traction), resolved.

        Set it to a list of frame names fixed to the platform body or platform-frame points
        (x, y) or (x, y, z) [m] on the floor; ``None`` restores the default: the bundled
        robot's own (see :data:`mm_dyn.BUNDLED`), else the platform body's collision spheres
        and cylinders that touch the floor (:mod:`mm_dyn.contact.detection`).
        """
        return tuple(c for c in self._ground_contacts() if c.kind == "support")

    @support_points.setter
    def support_points(self, points) -> None:
        if points is not None:
            wheels = wheel_contacts(self)
            support_contacts(self, points, floor_height(self, wheels))  # check now: raise at the assignment
            points = list(points)
        self._support_spec = points
        self._ground_model = None

    @property
    def friction_coefficient(self) -> float | dict[str, float]:
        """Coulomb friction coefficient μ [-]: one number, or a dict wheel name → μ (others: the default 0.6)."""
        return getattr(self, "_friction_spec", DEFAULT_FRICTION_COEFFICIENT)

    @friction_coefficient.setter
    def friction_coefficient(self, value) -> None:
        self._contact_mu(value)  # validate
        self._friction_spec = dict(value) if isinstance(value, Mapping) else _check_mu(value)
        self._ground_model = None

    def _contact_mu(self, value, contacts: Sequence[Contact] | None = None) -> np.ndarray:
        contacts = self._ground_contacts() if contacts is None else contacts
        names = [c.name for c in contacts]
        if isinstance(value, Mapping):
            unknown = sorted(set(value) - set(names))
            if unknown:
                raise InvalidArgumentError("friction_coefficient", unknown, f"contact names among {names}")
            out = np.full(len(names), DEFAULT_FRICTION_COEFFICIENT)
            for k, mu in value.items():
                out[names.index(k)] = _check_mu(mu, f"friction_coefficient[{k!r}]")
            return out
        if isinstance(value, Sequence | np.ndarray) and not isinstance(value, str):
            arr = np.asarray(value, dtype=float)
            if arr.shape != (len(names),):
                raise InvalidArgumentError(
                    "friction_coefficient", value, f"a number, a dict, or {len(names)} values in the order {names}"
                )
            return np.array([_check_mu(x) for x in arr])
        return np.full(len(names), _check_mu(value))

    # -- contacts ------------------------------------------------------------------------------
    def _ground_contacts(self) -> list[Contact]:
        wheels = wheel_contacts(self)
        floor = floor_height(self, wheels)
        spec = getattr(self, "_support_spec", None)
        if spec is None:
            spec = _bundled_support_points(self)
        if spec is None:
            found = detect_support_points(self, floor)
            seen: dict[str, int] = {}
            points = []
            for link, p in found:
                seen[link] = seen.get(link, 0) + 1
                points.append(p)
            supports = support_contacts(self, points, floor)
            names = [link if seen[link] == 1 else f"{link}_{i}" for i, (link, _) in enumerate(found)]
            supports = [
                Contact(nm, c.kind, c.joint_id, c.index, 0.0, None, c.axis_local, c.point_in_platform, 0)
                for nm, c in zip(names, supports, strict=True)
            ]
        else:
            supports = support_contacts(self, spec, floor)
        return wheels + supports

    def contacts(self) -> tuple[Contact, ...]:
        """The floor contacts: wheels, casters, then support points (:class:`~mm_dyn.contact.Contact`)."""
        return tuple(self._ground_contacts())

    def _ground(self) -> GroundModel:
        gm = self.__dict__.get("_ground_model")
        if gm is None or gm.constraint is not self.constraint or gm.model is not self.model:
            contacts = self._ground_contacts()
            mu = self._contact_mu(self.friction_coefficient, contacts)
            wheels = [c for c in contacts if c.kind != "support"]
            gm = GroundModel(self, contacts, floor_height(self, wheels), mu)
            self._ground_model = gm
        return gm

    def ground_forces(
        self,
        q: np.ndarray,
        v: np.ndarray,
        tau: np.ndarray | None = None,
        *,
        vdot: np.ndarray | None = None,
        friction_coefficient=None,
    ) -> GroundForces:
        """The floor's force on every contact and the robot's tip-over stability at (q, v).

        Of the motion either the inputs τ (then v' from :meth:`forward_dynamics`) or the
        accelerations v' (then τ from :meth:`inverse_dynamics`) are given. The tangential forces
        are the per-contact multipliers of R(q)ᵀ λ = M q'' + h + D q' - E τ; the normal forces
        balance the wrench the planar base absorbs (RNEA's force on the first base joint):
        Σ N_i = F_z and Σ N_i (y_i, -x_i) = (M_x, M_y) about a floor point, minimum-norm for more
        than three contacts (a rigid platform on equally stiff contacts). See
        :mod:`mm_dyn.contact.forces`.

        Args:
            q: Minimal coordinates, shape (n,).
            v: Reduced velocity, shape (nv,).
            tau: Inputs, shape (nu,) [N·m, N]; or None with ``vdot``.
            vdot: Reduced accelerations, shape (nv,); or None with ``tau``.
            friction_coefficient: μ for this call: a number, a dict contact name → μ, or one value per
                contact; default :attr:`friction_coefficient`.

        Returns:
            :class:`~mm_dyn.contact.GroundForces`.

        Raises:
            PlatformError: fewer than three contacts or all on one line (no support polygon), or no wheels.
            InvalidArgumentError: both or neither of ``tau`` and ``vdot``; a bad μ; a ``vdot`` the inputs
                cannot produce.
        """
        if (tau is None) == (vdot is None):
            raise InvalidArgumentError("tau", tau, "exactly one of tau (inputs) and vdot (reduced accelerations)")
        gm = self._ground()
        if vdot is None:
            if not self._plain_arrays(q, v, tau):
                q, v, tau = self._check_q(q), self._check_v(v), self._check_tau(tau)
        else:
            q, v = self._check_q(q), self._check_v(v)
            vdot = self._check_v(vdot, "vdot")
            r = self.reduced_dynamics(q, v)
            tau = r.inverse(vdot)
            res = r.K @ vdot - r.C - r.S @ tau
            if np.abs(res).max(initial=0.0) > 1e-8 * max(1.0, np.abs(r.C).max(initial=0.0), np.abs(r.K @ vdot).max()):
                raise InvalidArgumentError(
                    "vdot", vdot, f"accelerations the inputs {list(self.input_names)} can produce (S τ = K v' - C)"
                )
        if friction_coefficient is not None:
            mu = self._contact_mu(friction_coefficient, gm.contacts)
            gm = copy.copy(gm)
            gm.mu = mu
        return gm.compute(q, v, tau, vdot)  # which names an argument whose NaN or inf reach the result
