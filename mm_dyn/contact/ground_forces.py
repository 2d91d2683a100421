"""The floor's forces on each contact at one state, and the stability measures they give (the result type).

Computed by :meth:`~mm_dyn.MobileManipulator.ground_forces` (:mod:`mm_dyn.contact.forces`);
the geometric measures (support polygon, tip-over margin, force-angle measure) on first access.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .stability import force_angles, signed_margin


@dataclass(frozen=True)
class GroundForces:
    """The floor's forces on each contact at one state, and the robot's stability there.

    Contacts are in the order of :attr:`names` (wheels, casters, support points), m of them;
    every vector is in the world frame [m, N]. The forces, the ZMP and the utilisation are
    computed with the call; the geometric measures (polygon, margins, force-angle measure) on
    first access.

    Attributes:
        names: Contact names (wheel joints, support points).
        kinds: ``"conventional"``, ``"omni"``, ``"swedish"``, ``"caster"``, ``"steered"`` or ``"support"``.
        normal: Normal forces N_i, shape (m,) [N] (the minimum-norm distribution; negative: lifted).
        longitudinal: Tangential force along the wheel's rolling direction t = ẑ × a, shape (m,) [N].
        lateral: Tangential force along the wheel's axle a, shape (m,) [N] (zero at support points).
        friction_coefficient: μ_i, shape (m,) [-].
        utilisation: |f_t,i| / (μ_i N_i), shape (m,) [-] (inf where N_i ≤ 0 and the contact carries
            traction; 0 at support points).
        wrench_and_zmp: :attr:`force`, :attr:`moment` and :attr:`zmp` in one array, shape (9,) [N, N·m, m].
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    normal: np.ndarray
    longitudinal: np.ndarray
    lateral: np.ndarray
    friction_coefficient: np.ndarray
    utilisation: np.ndarray
    wrench_and_zmp: np.ndarray = field(repr=False)
    _state: tuple = field(repr=False, compare=False)

    @property
    def force(self) -> np.ndarray:
        """Total contact force Σ (f_t,i + N_i ẑ), shape (3,) [N]."""
        return self.wrench_and_zmp[:3]

    @property
    def moment(self) -> np.ndarray:
        """Total contact moment about the world origin, shape (3,) [N·m]."""
        return self.wrench_and_zmp[3:6]

    @property
    def zmp(self) -> np.ndarray:
        """Zero-moment point on the floor, shape (3,) [m]."""
        return self.wrench_and_zmp[6:]

    @property
    def lifted(self) -> np.ndarray:
        """N_i < 0: the contact would have to pull on the floor (it lifts), shape (m,) of bool."""
        return self.normal < 0.0

    @property
    def max_utilisation(self) -> float:
        """The largest friction utilisation over the contacts [-] (> 1: a wheel slips)."""
        return float(self.utilisation.max())

    @property
    def min_normal(self) -> float:
        """The smallest normal force [N] (< 0: a contact lifts)."""
        return float(self.normal.min())

    @cached_property
    def _geometry(self):
        gm, q, x, y, c, s = self._state
        return gm.geometry(q, x, y, c, s)

    @property
    def points(self) -> np.ndarray:
        """Contact points on the floor, shape (m, 3) [m]."""
        return self._geometry[0]

    @property
    def tangential(self) -> np.ndarray:
        """Tangential forces f_t,i = longitudinal t_i + lateral a_i, shape (m, 3) [N] (zero z)."""
        t = self._geometry[1]
        return self.longitudinal[:, None] * t + self.lateral[:, None] * np.column_stack([t[:, 1], -t[:, 0], t[:, 2]])

    @property
    def polygon_contacts(self) -> np.ndarray:
        """Indices of the support polygon's vertices in the contacts, counter-clockwise from above, shape (k,)."""
        return self._geometry[2]

    @property
    def polygon(self) -> np.ndarray:
        """Support polygon: the convex hull of the contact points, counter-clockwise from above, shape (k, 3) [m]."""
        return self.points[self.polygon_contacts]

    @cached_property
    def com(self) -> np.ndarray:
        """Centre of mass, shape (3,) [m]."""
        gm, q = self._state[:2]
        return gm.com(q)

    @cached_property
    def _margin(self) -> tuple[float, int]:
        return signed_margin(self.zmp[:2], self.polygon[:, :2])

    @property
    def tip_over_margin(self) -> float:
        """Signed distance from the ZMP to the support polygon's boundary [m]; negative outside (tipping)."""
        return self._margin[0]

    @property
    def margin_edge(self) -> tuple[int, int]:
        """Contact indices (i, j) of the polygon edge nearest to the ZMP."""
        h, e = self.polygon_contacts, self._margin[1]
        return int(h[e]), int(h[(e + 1) % len(h)])

    @property
    def supported(self) -> bool:
        """Whether a distribution with every N_i ≥ 0 exists: F_z > 0 and the ZMP in the polygon."""
        return bool(self.force[2] > 0.0 and self.tip_over_margin >= 0.0)

    @cached_property
    def _force_angles(self) -> tuple[np.ndarray, np.ndarray]:
        com, f, m = self.com, self.force, self.moment
        cx, cy, cz = com.tolist()
        fx, fy, fz = f.tolist()
        moment_com = m - np.array([cy * fz - cz * fy, cz * fx - cx * fz, cx * fy - cy * fx])
        return force_angles(self.polygon, com, -f, -moment_com)

    @property
    def force_angle_measure(self) -> float:
        """β = min_i θ_i ‖d_i‖ ‖f_r‖ [N·m] (Papadopoulos & Rey, 1996); negative: the robot tips."""
        return float(self._force_angles[1].min())

    @property
    def force_angle(self) -> float:
        """θ [rad] about the critical tipping axis (negative: tipping)."""
        theta, beta = self._force_angles
        return float(theta[int(np.argmin(beta))])

    @property
    def critical_axis(self) -> tuple[int, int]:
        """Contact indices (i, j) of the critical tipping axis (the force-angle measure's minimum)."""
        h = self.polygon_contacts
        i = int(np.argmin(self._force_angles[1]))
        return int(h[i]), int(h[(i + 1) % len(h)])

    def __getitem__(self, name: str) -> dict[str, float]:
        """One contact's normal, longitudinal, lateral forces [N] and utilisation by name."""
        i = self.names.index(name)
        return {
            "normal": float(self.normal[i]),
            "longitudinal": float(self.longitudinal[i]),
            "lateral": float(self.lateral[i]),
            "utilisation": float(self.utilisation[i]),
        }


__all__ = ["GroundForces"]
