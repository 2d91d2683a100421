"""The floor contact drawn over an animation: support polygon, zero-moment point, contact forces.

:func:`draw_ground` adds, under ``/meshcat/mm_dyn/ground``, the support polygon (a closed line
in the platform frame, moving with the platform; with casters, the polygon of the first
sample), the ZMP (a red sphere on the floor) and one arrow per contact (a line from the contact
point along the floor's force f_t + N ẑ, ``scale`` metres per newton; a lifted contact's arrow
points down), each keyed to the animation's frames (the trajectory sample nearest each frame).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..exceptions import InvalidArgumentError
from .scene import _ROOT

#: Colours of the drawing (hex RGB).
GROUND_COLORS = {"polygon": 0x2E7D32, "zmp": 0xD32F2F, "force": 0x1565C0, "lifted": 0xF57C00}


def _series_of(trajectory):
    if not hasattr(trajectory, "v") and hasattr(trajectory, "to_trajectory"):  # a plan
        trajectory = trajectory.to_trajectory()
    tau = getattr(trajectory, "tau", None)
    if tau is not None and np.any(tau):
        return trajectory.ground
    from ..contact.series import ground_series_of_motion  # noqa: PLC0415 (a plan: no inputs)

    return ground_series_of_motion(trajectory.robot, trajectory.t, trajectory.q, trajectory.v)


def _pose(position, rotation=None) -> np.ndarray:
    T = np.eye(4)
    if rotation is not None:
        T[:3, :3] = rotation
    T[:3, 3] = position
    return T


def _arrow(point: np.ndarray, force: np.ndarray, scale: float) -> tuple[np.ndarray, float]:
    """(pose taking +z to the force's direction at the point, the arrow's length [m])."""
    length = float(np.linalg.norm(force)) * scale
    if length == 0.0:
        return _pose(point), 1e-6
    R = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), force / np.linalg.norm(force)).matrix()
    return _pose(point, R), length


def draw_ground(viewer, trajectory, times: np.ndarray, animation, scale: float | None = None) -> dict:
    """Draw and animate the support polygon, the ZMP and the contact forces of ``trajectory``.

    Args:
        viewer: The :class:`~mm_dyn.viz.Viewer`.
        trajectory: A :class:`~mm_dyn.Trajectory` (ground forces from its inputs) or a plan's
            trajectory (no inputs: from its accelerations, :func:`~mm_dyn.contact.series.ground_series_of_motion`).
        times: The animation's keyframe times, shape (F,) [s].
        animation: The meshcat ``Animation`` being built.
        scale: Arrow length per newton [m/N]; default 0.3 m for the largest force of the run.

    Returns:
        ``{"paths": node paths drawn, "samples": the trajectory sample of each keyframe, "scale": m/N}``.
    """
    mg = viewer._meshcat.geometry
    series = _series_of(trajectory)
    forces = series.forces
    if not forces:
        raise InvalidArgumentError("trajectory", trajectory, "a trajectory with samples")
    totals = np.array([np.linalg.norm(g.tangential + np.outer(g.normal, [0, 0, 1]), axis=1).max() for g in forces])
    if scale is None:
        scale = 0.3 / max(float(totals.max()), 1e-9)
    elif not (math.isfinite(scale) and scale > 0):
        raise InvalidArgumentError("scale", scale, "a positive arrow length per newton [m/N]")
    root = viewer.meshcat[f"{_ROOT}/ground"]
    g0 = forces[0]
    pts = series.to_platform(g0.points, 0)
    hull = np.append(g0.polygon_contacts, g0.polygon_contacts[0])
    floor = float(g0.zmp[2]) + 0.003
    poly = np.column_stack([pts[hull], np.full(len(hull), 0.0)]).T.astype(np.float32)
    root["polygon"].set_object(
        mg.Line(mg.PointsGeometry(np.ascontiguousarray(poly)), mg.LineBasicMaterial(color=GROUND_COLORS["polygon"]))
    )
    root["zmp"].set_object(mg.Sphere(0.015), mg.MeshLambertMaterial(color=GROUND_COLORS["zmp"]))
    unit = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]], dtype=np.float32).T
    names = [f"force_{i}" for i in range(len(g0.names))]
    for name in names:
        root[name].set_object(
            mg.Line(mg.PointsGeometry(np.ascontiguousarray(unit)), mg.LineBasicMaterial(color=GROUND_COLORS["force"]))
        )
    samples = np.clip(np.searchsorted(series.t, np.asarray(times) - 1e-12), 0, len(series.t) - 1)

    def poses(i: int):
        g = forces[i]
        x, y, phi = series.pose[i]
        c, s = math.cos(phi), math.sin(phi)
        out = {"polygon": (_pose([x, y, floor], np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])), 1.0)}
        out["zmp"] = (_pose([g.zmp[0], g.zmp[1], floor]), 1.0)
        wrench = g.tangential + np.outer(g.normal, [0.0, 0.0, 1.0])
        for j, name in enumerate(names):
            out[name] = _arrow(g.points[j], wrench[j], scale)
        return out

    for k, i in enumerate(samples):
        with animation.at_frame(viewer.meshcat, k) as frame:
            for name, (T, length) in poses(int(i)).items():
                frame[f"{_ROOT}/ground/{name}"].set_transform(T)
                if name.startswith("force_"):
                    frame[f"{_ROOT}/ground/{name}"].set_property("scale", "vector3", [1.0, 1.0, length])
    for name, (T, length) in poses(int(samples[0])).items():  # the still scene shows frame 0
        root[name].set_transform(T @ np.diag([1.0, 1.0, length, 1.0]))
    paths = [f"/meshcat/{_ROOT}/ground/{n}" for n in ("polygon", "zmp", *names)]
    return {"paths": paths, "samples": samples, "scale": scale}


__all__ = ["GROUND_COLORS", "draw_ground"]
