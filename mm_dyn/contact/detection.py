"""Support points detected from a URDF's collision geometry (ball casters, skids).

When the user names no support points, the platform body's collision primitives
that touch the floor become support points: a sphere whose lowest point is on the
floor (TIAGo's four casters in example-robot-data are fixed links with a sphere
each), a cylinder lying on its side (its lowest line's midpoint) or standing on the
floor (its bottom disc's centre). Only geometry on links fixed to the platform body
counts: wheels and everything on a joint move.

The collision elements are read from the robot's descriptions (``robot.descriptions``:
the URDF text it was loaded from, xacro expanded) with the standard library's XML
parser and placed with the robot's own Pinocchio frames, so no mesh has to be found
(a mesh never counts as a support point: its lowest point is not known without
loading it).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..urdf_model import find_frame
from .contacts import FLOOR_TOLERANCE, PLATFORM_JOINT


def _origin(elem) -> pin.SE3:
    o = elem.find("origin")
    if o is None:
        return pin.SE3.Identity()
    xyz = np.array([float(x) for x in o.get("xyz", "0 0 0").split()])
    rpy = [float(x) for x in o.get("rpy", "0 0 0").split()]
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz)


def _roots(robot) -> list[ET.Element]:
    """The URDF roots of the robot's descriptions: the text it was loaded from (xacro expanded), not the file.

    A robot built without a description (``MobileManipulator(...)`` by hand) falls back to its ``source``
    files, read as URDF.
    """
    roots = []
    for desc in robot.descriptions:
        try:
            roots.append(ET.fromstring(desc.xml))
        except ET.ParseError:
            continue
    if roots or robot.source is None:
        return roots
    src = robot.source
    paths = [Path(src)] if Path(src).is_file() else [Path(p) for p in str(src).split("+") if Path(p).is_file()]
    for path in paths:
        try:
            roots.append(ET.parse(path).getroot())
        except (ET.ParseError, OSError):
            continue
    return roots


def collision_primitives(robot) -> list[tuple[str, str, pin.SE3, tuple[float, ...]]]:
    """Collision primitives on links fixed to the platform body.

    Returns:
        (link, shape, placement in the platform frame, size) for every ``<sphere>``
        (size (r,)) and ``<cylinder>`` (size (r, length)), axis along the placement's z.
    """
    model = robot.model
    out = []
    for root in _roots(robot):
        for link in root.iter("link"):
            name = link.get("name")
            fid = find_frame(model, name)
            if fid is None or model.frames[fid].parentJoint != PLATFORM_JOINT:
                continue
            pMl = model.frames[fid].placement
            for col in link.findall("collision"):
                geom = col.find("geometry")
                if geom is None:
                    continue
                placement = pMl * _origin(col)
                sphere, cyl = geom.find("sphere"), geom.find("cylinder")
                if sphere is not None:
                    out.append((name, "sphere", placement, (float(sphere.get("radius")),)))
                elif cyl is not None:
                    out.append((name, "cylinder", placement, (float(cyl.get("radius")), float(cyl.get("length")))))
    return out


def detect_support_points(robot, floor: float) -> list[tuple[str, np.ndarray]]:
    """(link name, point in the platform frame [m]) of each collision primitive touching the floor.

    Args:
        robot: The robot.
        floor: Floor height in the platform frame [m].
    """
    found = []
    for link, shape, M, size in collision_primitives(robot):
        c = M.translation
        if shape == "sphere":
            low = c[2] - size[0]
        else:
            r, length = size
            axis = M.rotation[:, 2]
            if abs(axis[2]) < 1e-6:  # lying: lowest line at c - r z
                low = c[2] - r
            elif abs(abs(axis[2]) - 1.0) < 1e-6:  # standing: bottom disc
                low = c[2] - length / 2
            else:
                continue
        if abs(low - floor) <= FLOOR_TOLERANCE:
            found.append((link, np.array([c[0], c[1], floor])))
    return found
