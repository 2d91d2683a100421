"""A wheel's radius from the vertices of its mesh.

With the wheel link's frame at the wheel centre (the joint origin, where the
URDF puts the child link) and the unit spin axis :math:`a` (the joint axis, in
that frame), a vertex :math:`v` of the mesh placed by the geometry's origin
:math:`{}^{L}T_G` and scale :math:`s` is

.. math::

    p = {}^{L}R_G\\,(s \\odot v) + {}^{L}t_G, \\qquad
    \\rho(p) = \\lVert p - (a^T p)\\,a \\rVert,

and the radius is :math:`r = \\max_v \\rho(p)` [m]: the rolling radius of a
wheel whose tread is its outermost surface. The mesh must be centred on the
spin axis: the centre of the vertices' extent across the axis (the middle of
their bounding box in the plane normal to :math:`a`) must lie on the axis to
2 % of :math:`r`, or the radius would not be the distance from the wheel centre
to the floor and :func:`mesh_wheel_radius` raises.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import URDFError, WheelError

#: Largest offset of the mesh's centre from the spin axis, relative to the radius.
CENTRE_TOLERANCE = 0.02


@dataclass(frozen=True)
class MeshRadius:
    """The radius of a wheel mesh about its spin axis.

    Attributes:
        radius: Largest distance of a vertex from the spin axis [m].
        offset: Distance of the vertices' centre (across the axis) from the axis [m].
        width: Extent of the vertices along the axis [m].
    """

    radius: float
    offset: float
    width: float


def mesh_vertices(path: Path) -> np.ndarray:
    """Vertices of a mesh file (STL, OBJ, PLY, DAE, ... through trimesh), shape (N, 3), in the file's units.

    A COLLADA file's ``<unit meter>`` is applied (so its vertices are in metres), as RViz and
    Gazebo apply it (Pinocchio 4.1's mesh loader does not: its viewer draws such a mesh in
    the file's units).

    Raises:
        URDFError: trimesh cannot read the file, or it has no vertices.
    """
    try:
        import trimesh  # noqa: PLC0415
    except ImportError as exc:
        raise URDFError(str(path), f"reading a wheel mesh needs trimesh ({exc}): pip install trimesh") from exc
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:  # trimesh raises many types (ValueError, KeyError, ImportError for DAE without pycollada)
        hint = "; COLLADA files need pycollada: pip install pycollada" if Path(path).suffix.lower() == ".dae" else ""
        raise URDFError(str(path), f"trimesh could not read this mesh ({type(exc).__name__}: {exc}){hint}") from exc
    vertices = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=float).reshape(-1, 3)
    if len(vertices) == 0 or not np.isfinite(vertices).all():
        raise URDFError(str(path), "the mesh has no (finite) vertices")
    return vertices * _collada_unit(path)


def _collada_unit(path: Path) -> float:
    """The ``<asset><unit meter=...>`` of a COLLADA file [m per file unit]; 1 for other formats.

    trimesh records this unit without applying it.
    """
    if Path(path).suffix.lower() != ".dae":
        return 1.0
    import xml.etree.ElementTree as ET  # noqa: PLC0415

    try:
        for _, elem in ET.iterparse(str(path)):
            if elem.tag.rsplit("}", 1)[-1] == "unit" and elem.get("meter"):
                unit = float(elem.get("meter"))
                return unit if np.isfinite(unit) and unit > 0 else 1.0
            if elem.tag.rsplit("}", 1)[-1] == "asset":
                break
    except (ET.ParseError, ValueError, OSError):
        return 1.0
    return 1.0


def mesh_wheel_radius(
    vertices: np.ndarray,
    axis: np.ndarray,
    origin: np.ndarray | None = None,
    scale: float | np.ndarray | None = None,
    *,
    joint: str = "wheel",
    file: str = "",
) -> MeshRadius:
    """The radius of a wheel mesh about the spin axis through the link origin.

    Args:
        vertices: Mesh vertices in the mesh file's frame, shape (N, 3).
        axis: Spin axis in the link frame, shape (3,) (normalized here).
        origin: Pose of the mesh in the link frame (the geometry's ``<origin>``), 4×4; default identity.
        scale: The URDF ``<mesh scale>``: a number or shape (3,); default 1.
        joint: The wheel joint (for error messages).
        file: The mesh file (for error messages).

    Returns:
        The :class:`MeshRadius`.

    Raises:
        WheelError: the axis is zero, or the mesh is not centred on the spin axis.
    """
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    a = np.asarray(axis, dtype=float).reshape(3)
    norm = np.linalg.norm(a)
    if not np.isfinite(norm) or norm < 1e-12:
        raise WheelError(joint, f"its joint axis {a.tolist()} is zero")
    a = a / norm
    s = np.ones(3) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (3,))
    T = np.eye(4) if origin is None else np.asarray(origin, dtype=float).reshape(4, 4)
    p = (v * s) @ T[:3, :3].T + T[:3, 3]
    along = p @ a
    across = p - np.outer(along, a)
    radius = float(np.linalg.norm(across, axis=1).max())
    # two directions normal to the axis: the vertices' bounding box across it
    e1 = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    c1, c2 = across @ e1, across @ e2
    offset = float(np.hypot((c1.max() + c1.min()) / 2, (c2.max() + c2.min()) / 2))
    if radius <= 0 or offset > CENTRE_TOLERANCE * radius:
        raise WheelError(
            joint,
            f"its mesh {file} is not centred on the spin axis (centre {offset:.4g} m off the axis, "
            f"largest distance {radius:.4g} m), so its radius is not the wheel's; pass the radius, e.g. "
            "DifferentialDrive(..., radius=0.1), Wheel(joint, kind, radius) or mm-dyn --wheel-radius",
        )
    return MeshRadius(radius, offset, float(along.max() - along.min()))
