"""URDF text for the random-robot generator: links with valid inertias, joints, wheels and casters.

Every inertia is physically valid: the principal moments come from non-negative second
moments of the mass distribution, :math:`I_1 = s_2 + s_3`, :math:`I_2 = s_1 + s_3`,
:math:`I_3 = s_1 + s_2` with :math:`s_i = m\\,\\ell_i^2 \\ge 0`, so they are positive and
satisfy the triangle inequality :math:`I_1 \\le I_2 + I_3`; the tensor is
:math:`R\\,\\mathrm{diag}(I_1, I_2, I_3)\\,R^T` for a random rotation :math:`R`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def _f(x: float) -> str:
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random rotation matrix, shape (3, 3)."""
    quat = rng.normal(size=4)
    w, x, y, z = quat / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def rotation_rpy(rpy) -> np.ndarray:
    """The rotation of URDF's ``rpy`` [rad]: R = Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def unit(v) -> np.ndarray:
    """``v / |v|``."""
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def random_unit(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random unit vector, shape (3,)."""
    while True:
        v = rng.normal(size=3)
        if np.linalg.norm(v) > 1e-3:
            return unit(v)


def random_inertia(rng: np.random.Generator, mass: float, size: float) -> np.ndarray:
    """A random valid inertia tensor [kg·m²] about the centre of mass, shape (3, 3).

    Args:
        rng: Random generator.
        mass: Mass [kg], > 0.
        size: Typical length of the body [m]: each ``ℓ_i`` is drawn in ``[0.05, 1] size``.
    """
    s = mass * (size * rng.uniform(0.05, 1.0, size=3)) ** 2
    moments = np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
    R = random_rotation(rng)
    inertia = R @ np.diag(moments) @ R.T
    return 0.5 * (inertia + inertia.T)


def cylinder_inertia(mass: float, radius: float, length: float, axis: np.ndarray) -> np.ndarray:
    """Inertia [kg·m²] of a solid cylinder about its centre, its axis along ``axis`` (unit), shape (3, 3)."""
    a = unit(axis)
    i_axial = 0.5 * mass * radius**2
    i_perp = mass * (3 * radius**2 + length**2) / 12.0
    return i_perp * (np.eye(3) - np.outer(a, a)) + i_axial * np.outer(a, a)


def rpy_z_to(axis: np.ndarray) -> tuple[float, float, float]:
    """URDF ``rpy`` [rad] of a rotation that maps the z axis onto the horizontal unit vector ``axis``."""
    alpha = math.atan2(axis[1], axis[0])
    return (math.pi / 2, 0.0, alpha + math.pi / 2)


@dataclass
class UrdfWriter:
    """Collects the ``<link>`` and ``<joint>`` elements of one robot.

    Attributes:
        name: The robot's name.
        elements: The XML elements, in order.
        links: Link names written so far.
        joints: Joint names written so far, with their types.
    """

    name: str
    elements: list[str] = field(default_factory=list)
    links: list[str] = field(default_factory=list)
    joints: dict[str, str] = field(default_factory=dict)

    def link(
        self,
        name: str,
        mass: float | None = None,
        com=(0.0, 0.0, 0.0),
        inertia: np.ndarray | None = None,
        geometry: str = "",
    ) -> str:
        """Add a link; ``mass=None`` gives a massless link (no ``<inertial>``)."""
        parts = [f'  <link name="{name}">']
        if mass is not None:
            I = inertia  # noqa: E741
            parts.append(
                f'    <inertial><origin xyz="{_vec(com)}" rpy="0 0 0"/><mass value="{_f(mass)}"/>'
                f'<inertia ixx="{_f(I[0, 0])}" ixy="{_f(I[0, 1])}" ixz="{_f(I[0, 2])}" iyy="{_f(I[1, 1])}" '
                f'iyz="{_f(I[1, 2])}" izz="{_f(I[2, 2])}"/></inertial>'
            )
        if geometry:
            parts.append(f"    <visual>{geometry}</visual>")
            parts.append(f"    <collision>{geometry}</collision>")
        parts.append("  </link>")
        self.elements.append("\n".join(parts))
        self.links.append(name)
        return name

    def joint(
        self,
        name: str,
        kind: str,
        parent: str,
        child: str,
        xyz=(0.0, 0.0, 0.0),
        rpy=(0.0, 0.0, 0.0),
        axis=(0.0, 0.0, 1.0),
        limits: tuple[float, float] | None = None,
        damping: float = 0.0,
        mimic: tuple[str, float, float] | None = None,
    ) -> str:
        """Add a joint; ``limits`` (lower, upper) for revolute and prismatic joints, ``mimic`` (primary, m, offset)."""
        parts = [
            f'  <joint name="{name}" type="{kind}">',
            f'    <parent link="{parent}"/><child link="{child}"/>',
            f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>',
        ]
        if kind != "fixed":
            parts.append(f'    <axis xyz="{_vec(axis)}"/>')
            lo, hi = limits if limits is not None else (0.0, 0.0)
            extra = f'lower="{_f(lo)}" upper="{_f(hi)}" ' if kind in ("revolute", "prismatic") else ""
            parts.append(f'    <limit {extra}effort="100.0" velocity="10.0"/>')
            parts.append(f'    <dynamics damping="{_f(damping)}" friction="0.0"/>')
            if mimic is not None:
                parts.append(f'    <mimic joint="{mimic[0]}" multiplier="{_f(mimic[1])}" offset="{_f(mimic[2])}"/>')
        parts.append("  </joint>")
        self.elements.append("\n".join(parts))
        self.joints[name] = kind
        return name

    def text(self) -> str:
        """The URDF document."""
        body = "\n".join(self.elements)
        return f'<?xml version="1.0"?>\n<robot name="{self.name}">\n{body}\n</robot>\n'


def cylinder(radius: float, length: float, rpy=(0.0, 0.0, 0.0)) -> str:
    """``<origin>`` and ``<geometry>`` of a cylinder (for a ``<visual>`` or ``<collision>``)."""
    shape = f'<cylinder radius="{_f(radius)}" length="{_f(length)}"/>'
    return f'<origin xyz="0 0 0" rpy="{_vec(rpy)}"/><geometry>{shape}</geometry>'


def box(size) -> str:
    """``<origin>`` and ``<geometry>`` of a box of edge lengths ``size`` [m]."""
    return f'<origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="{_vec(size)}"/></geometry>'
