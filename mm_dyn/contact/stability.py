"""Stability measures on the floor: support polygon, tip-over margin, force-angle measure.

- The **support polygon** is the convex hull of the contact points (all contacts that
  can carry load: wheels, casters, support points), counter-clockwise seen from above.
- The **zero-moment point** (centre of pressure of the normal forces) is
  p_zmp = Σ N_i p_i / Σ N_i; the floor can hold the robot with non-negative normal
  forces iff it lies in the polygon (and Σ N_i > 0).
- The **tip-over margin** is the signed distance from the ZMP to the polygon's boundary
  [m]: the distance to the nearest edge inside, minus the distance to the polygon outside.
- The **force-angle measure** (Papadopoulos & Rey, ICRA 1996): for each tipping axis
  â_i (an edge, counter-clockwise) through p_i, with the net force f_r and moment n_r
  that the supports must resist (gravity and inertia at the centre of mass p_c: minus
  the contact wrench), l_i = (1 - â_i â_iᵀ)(p_i - p_c), f_i = (1 - â_i â_iᵀ) f_r,
  n_i = â_i â_iᵀ n_r and the equivalent force f*_i = f_i + l̂_i × n_i / ‖l_i‖:
  θ_i = σ_i arccos(f̂*_i · l̂_i), with σ_i = +1 when the moment of (f_r, n_r) about the
  axis restores (tips the robot inwards), and β_i = θ_i ‖d_i‖ ‖f_r‖ with
  d_i = -l_i + (l_i · f̂*_i) f̂*_i. β = min_i β_i, at the critical axis; β < 0 tips.
"""

from __future__ import annotations

import math

import numpy as np


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Indices of the convex hull's vertices of 2-D ``points`` (m, 2), counter-clockwise (Andrew's chain).

    Collinear points on an edge are dropped; fewer than three non-collinear points give
    the indices of the extreme points only.
    """
    pts = np.asarray(points, dtype=float)
    order = sorted(range(len(pts)), key=lambda i: (pts[i, 0], pts[i, 1]))
    scale = max(1.0, float(np.abs(pts).max(initial=0.0)))
    tol = 1e-12 * scale * scale

    def cross(o, a, b):
        return (pts[a, 0] - pts[o, 0]) * (pts[b, 1] - pts[o, 1]) - (pts[a, 1] - pts[o, 1]) * (pts[b, 0] - pts[o, 0])

    lower: list[int] = []
    for i in order:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], i) <= tol:
            lower.pop()
        lower.append(i)
    upper: list[int] = []
    for i in reversed(order):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], i) <= tol:
            upper.pop()
        upper.append(i)
    hull = lower[:-1] + upper[:-1]
    return np.array(hull, dtype=int)


def polygon_area(vertices: np.ndarray) -> float:
    """Signed area [m²] of a polygon (k, 2), positive counter-clockwise."""
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def edge_frames(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(unit edge directions, inward unit normals), each (k, 2), of a counter-clockwise polygon."""
    d = np.roll(vertices, -1, axis=0) - vertices
    d = d / np.linalg.norm(d, axis=1)[:, None]
    return d, np.column_stack([-d[:, 1], d[:, 0]])


def signed_margin(point: np.ndarray, vertices: np.ndarray, normals: np.ndarray | None = None) -> tuple[float, int]:
    """Signed distance [m] from ``point`` (2,) to the boundary of a convex polygon, and the nearest edge.

    Positive inside (the distance to the nearest edge), negative outside (minus the
    Euclidean distance to the polygon). Plain floats: the polygons have a handful of edges.

    Args:
        point: The point, shape (2,) [m].
        vertices: Counter-clockwise vertices, shape (k, 2) [m].
        normals: Unused (kept for callers that have them).
    """
    px, py = float(point[0]), float(point[1])
    vs = vertices[:, :2].tolist()
    k = len(vs)
    best, best_i = math.inf, 0
    outside = False
    edges = []
    for i in range(k):
        (x0, y0), (x1, y1) = vs[i], vs[(i + 1) % k]
        ex, ey = x1 - x0, y1 - y0
        length = math.hypot(ex, ey)
        d = (ex * (py - y0) - ey * (px - x0)) / length  # inward normal (-ey, ex) / length
        edges.append((x0, y0, ex, ey, length))
        if d < 0.0:
            outside = True
        if d < best:
            best, best_i = d, i
    if not outside:
        return best, best_i
    best, best_i = math.inf, 0
    for i, (x0, y0, ex, ey, length) in enumerate(edges):
        t = min(1.0, max(0.0, ((px - x0) * ex + (py - y0) * ey) / (length * length)))
        dist = math.hypot(x0 + t * ex - px, y0 + t * ey - py)
        if dist < best:
            best, best_i = dist, i
    return -best, best_i


def force_angles(
    vertices: np.ndarray, com: np.ndarray, force: np.ndarray, moment: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Force-angle θ_i [rad] and measure β_i [N·m] about each edge of a counter-clockwise polygon.

    Plain floats (a handful of edges). With horizontal axes â_i, l̂_i × â_i is computed in closed form.

    Args:
        vertices: Polygon vertices on the floor, shape (k, 3) [m].
        com: Centre of mass, shape (3,) [m].
        force: Net force f_r the supports resist, shape (3,) [N] (minus the contact force).
        moment: Net moment n_r about the centre of mass, shape (3,) [N·m] (minus the contact moment).

    Returns:
        (theta, beta), each shape (k,).
    """
    vs = np.asarray(vertices, dtype=float).tolist()
    cx, cy, cz = (float(x) for x in com)
    fx, fy, fz = (float(x) for x in force)
    nx, ny, nz = (float(x) for x in moment)
    fr = math.sqrt(fx * fx + fy * fy + fz * fz)
    k = len(vs)
    theta = np.zeros(k)
    beta = np.zeros(k)
    for i in range(k):
        (x0, y0, z0), (x1, y1, z1) = vs[i], vs[(i + 1) % k]
        ax, ay, az = x1 - x0, y1 - y0, z1 - z0
        na = math.sqrt(ax * ax + ay * ay + az * az)
        ax, ay, az = ax / na, ay / na, az / na
        lx, ly, lz = x0 - cx, y0 - cy, z0 - cz
        p = ax * lx + ay * ly + az * lz
        lx, ly, lz = lx - p * ax, ly - p * ay, lz - p * az
        ln = math.sqrt(lx * lx + ly * ly + lz * lz)
        hx, hy, hz = lx / ln, ly / ln, lz / ln
        af = ax * fx + ay * fy + az * fz
        an = ax * nx + ay * ny + az * nz
        # f* = f_r - â (â·f_r) + (l̂ × â)(â·n_r)/‖l‖
        sx = fx - af * ax + (hy * az - hz * ay) * an / ln
        sy = fy - af * ay + (hz * ax - hx * az) * an / ln
        sz = fz - af * az + (hx * ay - hy * ax) * an / ln
        ns = math.sqrt(sx * sx + sy * sy + sz * sz)
        # moment of (f_r, n_r) about the axis: (p_c - p_i) × f_r · â + n_r · â = -(l × f_r) · â + â·n_r
        m_axis = -((ly * fz - lz * fy) * ax + (lz * fx - lx * fz) * ay + (lx * fy - ly * fx) * az) + an
        if ns == 0.0:
            continue
        sx, sy, sz = sx / ns, sy / ns, sz / ns
        cos = min(1.0, max(-1.0, sx * hx + sy * hy + sz * hz))
        th = math.acos(cos) if m_axis <= 0.0 else -math.acos(cos)
        q = lx * sx + ly * sy + lz * sz
        dx, dy, dz = -lx + q * sx, -ly + q * sy, -lz + q * sz
        theta[i] = th
        beta[i] = th * math.sqrt(dx * dx + dy * dy + dz * dz) * fr
    return theta, beta
