"""The :class:`Viewer`: a robot and its trajectories in a meshcat scene, animations as keyframes."""

from __future__ import annotations

import contextlib
import os
import weakref
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..exceptions import InvalidArgumentError, ShapeError
from .scene import _ROOT, CAMERA_DIRECTION, CAMERA_FOV_DEG, COLORS, _meshcat, _SceneWindow, _start_server, _stop_server


@dataclass(frozen=True)
class AnimationInfo:
    """What :meth:`Viewer.animate` put in the scene.

    Attributes:
        frames: Number of keyframes F.
        fps: Keyframes per second of animation time [1/s].
        duration: t_{F-1} - t_0 [s].
        times: Trajectory time of every keyframe, shape (F,) [s].
        lines: Names of the paths drawn with it.
    """

    frames: int
    fps: float
    duration: float
    times: np.ndarray = field(repr=False)
    lines: tuple[str, ...] = ()


def _as_points(name: str, points, z: float = 0.0) -> np.ndarray:
    """A path as an (N, 3) array [m]; (N, 2) planar paths get height ``z``."""
    if hasattr(points, "ee_position"):
        points = points.ee_position
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidArgumentError(name, type(points).__name__, "an (N, 2) or (N, 3) array of points [m]") from exc
    if p.ndim != 2 or p.shape[1] not in (2, 3) or p.shape[0] < 2:
        raise ShapeError(name, ("N>=2", 3), p.shape, "an (N, 2) or (N, 3) array of points [m]")
    if not np.isfinite(p).all():
        raise InvalidArgumentError(name, "non-finite points", "finite coordinates [m]")
    if p.shape[1] == 2:
        p = np.column_stack([p, np.full(len(p), z)])
    return p


def _trajectory_arrays(robot, trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(t (N,), q (N, n)) of a Trajectory or any object with ``t`` and ``q`` in minimal coordinates."""
    if not (hasattr(trajectory, "t") and hasattr(trajectory, "q")):
        raise InvalidArgumentError(
            "trajectory",
            type(trajectory).__name__,
            "a mm_dyn.Trajectory or an object with t (N,) [s] and q (N, n) in minimal coordinates",
        )
    t = np.asarray(trajectory.t, dtype=float).reshape(-1)
    q = np.asarray(trajectory.q, dtype=float)
    if q.ndim != 2 or q.shape != (len(t), robot.n):
        raise ShapeError(
            "trajectory.q", (len(t), robot.n), q.shape, "q in minimal coordinates: " + ", ".join(robot.coordinate_names)
        )
    if len(t) < 1:
        raise InvalidArgumentError("trajectory", "no samples", "at least one sample")
    if not (np.isfinite(t).all() and np.isfinite(q).all()):
        raise InvalidArgumentError("trajectory", "NaN or inf samples", "finite t and q")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        raise InvalidArgumentError("trajectory.t", "not strictly increasing", "strictly increasing times [s]")
    return t, q


class Viewer:
    """A meshcat scene of a robot: show configurations, animate trajectories, draw paths, export HTML.

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator` (its ``visual_model`` gives the geometry).
        open: Start the meshcat server and open the viewer in a web browser.
        server: Start the meshcat server (a local zmq/websocket subprocess) so
            that a browser can watch the scene live at :attr:`url`. Default: the
            value of ``open``. Without a server nothing is started and the scene
            lives only in this object (exported with :meth:`static_html`).
        ground: Draw a ground grid sized to the scene (meshcat's 20 m grid is hidden).
        timeout_s: How long to wait for the server's reply to a command [s]
            before raising :class:`ViewerServerError` (nothing hangs).

    Raises:
        MeshcatUnavailableError: meshcat cannot be imported (with the install command).
        URDFError: the robot has no visual geometry, or its meshes cannot be found.

    Use it as a context manager, or call :meth:`close`, to stop the server.
    """

    def __init__(
        self, robot, open: bool = False, *, server: bool | None = None, ground: bool = True, timeout_s: float = 10.0
    ) -> None:
        meshcat, umsgpack, MeshcatVisualizer = _meshcat()
        self.robot = robot
        self._meshcat = meshcat
        want_server = bool(open) if server is None else bool(server)
        forward = _start_server(meshcat, timeout_s) if want_server else None
        self._window = _SceneWindow(umsgpack, forward)
        self._finalizer = weakref.finalize(self, _stop_server, forward) if forward is not None else None
        try:
            self.meshcat = meshcat.Visualizer(window=self._window)
            self._pin = MeshcatVisualizer(robot.model, None, _unique_geometry_names(robot.visual_model))
            with _quiet_warnings():
                self._pin.initViewer(viewer=self.meshcat, open=False, loadModel=False)
            self._pin.loadViewerModel(rootNodeName=_ROOT + "/robot")
        except BaseException:
            self.close()
            raise
        self._boxes = [_local_box(g.geometry) for g in self._pin.visual_model.geometryObjects]
        self.lines: dict[str, np.ndarray] = {}
        self.animation = None
        self.animation_info: AnimationInfo | None = None
        self.ground_drawing: dict | None = None  # what animate(..., stability=True) drew
        self.camera: tuple[np.ndarray, np.ndarray] | None = None
        self.ground = bool(ground)
        self.ground_step: float | None = None
        self.q = robot.neutral()
        self.display(self.q)
        self.frame_camera()
        if open:
            self.meshcat.open()

    # -- state -------------------------------------------------------------------------------
    @property
    def url(self) -> str | None:
        """The live viewer's web address, or ``None`` without a server."""
        return self._window.web_url

    @property
    def geometry_names(self) -> tuple[str, ...]:
        """Names of the robot's visual geometry objects (meshcat nodes under ``/meshcat/mm_dyn/robot/visuals``)."""
        return tuple(g.name for g in self._pin.visual_model.geometryObjects)

    @property
    def node_paths(self) -> tuple[str, ...]:
        """Paths of the scene nodes that hold an object (robot geometry, paths, camera)."""
        out = []

        def rec(node, prefix):
            if node.object is not None:
                out.append(prefix or "/")
            for k, child in node.items():
                rec(child, prefix + "/" + k)

        rec(self._window.tree, "")
        return tuple(out)

    def geometry_placements(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World pose ⁰T_g(q) of every visual geometry, 4×4 homogeneous matrices [m] (mesh scale applied)."""
        import pinocchio as pin  # noqa: PLC0415

        qp = self.robot.to_pinocchio(q)
        viz = self._pin
        pin.forwardKinematics(viz.model, viz.data, qp)
        pin.updateGeometryPlacements(viz.model, viz.data, viz.visual_model, viz.visual_data)
        out = {}
        for i, g in enumerate(viz.visual_model.geometryObjects):
            out[g.name] = viz.visual_data.oMg[i].homogeneous @ np.diag([*np.asarray(g.meshScale, dtype=float), 1.0])
        return out

    # -- drawing -----------------------------------------------------------------------------
    def display(self, q: np.ndarray) -> None:
        """Place the robot at configuration q ∈ R^n (mm-dyn minimal coordinates)."""
        qp = self.robot.to_pinocchio(q)
        self.q = np.array(q, dtype=float)
        self._pin.display(qp)

    def set_robot_visible(self, visible: bool) -> None:
        """Show or hide the robot's geometry (the paths, ground and camera stay)."""
        self.meshcat[self._pin.viewerVisualGroupName].set_property("visible", bool(visible))

    def add_line(self, name: str, points, color: int = 0x444444, linewidth: float = 2.0) -> None:
        """Draw a polyline through ``points`` (N, 3) [m] (or (N, 2) on the ground) under ``paths/<name>``."""
        mg = self._meshcat.geometry
        if not isinstance(name, str) or not name or "/" in name:
            raise InvalidArgumentError("name", name, "a non-empty path name without '/'")
        p = _as_points(name, points)
        geometry = mg.PointsGeometry(np.ascontiguousarray(p.T, dtype=np.float32))
        material = mg.LineBasicMaterial(color=int(color), linewidth=float(linewidth))
        self.meshcat[f"{_ROOT}/paths/{name}"].set_object(mg.Line(geometry, material))
        self.lines[name] = p

    def remove_line(self, name: str) -> None:
        """Remove a path drawn with :meth:`add_line`."""
        if name not in self.lines:
            raise InvalidArgumentError("name", name, f"one of the drawn paths {sorted(self.lines)}")
        self.meshcat[f"{_ROOT}/paths/{name}"].delete()
        del self.lines[name]

    def set_camera(self, position, target=(0.0, 0.0, 0.0)) -> None:
        """Put meshcat's camera at ``position`` looking at ``target`` (world frame [m]).

        Meshcat's orbit controls always look at (and turn about) the origin of
        the three.js scene, so the robot's scene (the ``/meshcat/mm_dyn`` node
        and meshcat's axes) is shifted by -target and the camera placed at
        position - target; the camera node sits in a y-up frame, where a world
        vector (x, y, z) reads (x, z, -y).
        """
        p = np.asarray(position, dtype=float).reshape(3)
        c = np.asarray(target, dtype=float).reshape(3)
        if not (np.isfinite(p).all() and np.isfinite(c).all()) or np.linalg.norm(p - c) < 1e-9:
            raise InvalidArgumentError("position", p.tolist(), "a finite camera position away from the target")
        shift = np.eye(4)
        shift[:3, 3] = -c
        self.meshcat[_ROOT].set_transform(shift)
        self.meshcat["/Axes"].set_transform(shift)
        d = p - c
        self.meshcat["/Cameras/default/rotated/<object>"].set_property("position", [d[0], d[2], -d[1]])
        self.camera = (p, c)

    def geometry_corners(self, q: np.ndarray) -> np.ndarray:
        """World corners of every visual geometry's bounding box at q, shape (G, 8, 3) [m].

        Corner c of object g is ⁰T_g(q) [b_c; 1] for the corners b_c of its box in
        its own frame (primitives exactly, meshes their vertices' box).
        """
        out = []
        for T, (lo, hi) in zip(self.geometry_placements(q).values(), self._boxes, strict=True):
            local = lo + _CORNERS * (hi - lo)
            out.append(local @ T[:3, :3].T + T[:3, 3])
        return np.array(out).reshape(-1, 8, 3)

    def frame_camera(self, qs: np.ndarray | None = None, extra_points: np.ndarray | None = None) -> None:
        """Aim the camera so that the robot at the configurations ``qs`` (M, n) and the points fit in view.

        The target is the centre c of the world box [lo, hi] that holds the
        geometry's boxes (:meth:`geometry_corners`) and the points; the camera
        stands at c + d u, u = :data:`CAMERA_DIRECTION` normalised, at the
        distance d = r / sin(fov/2) that fits the sphere of radius r = |hi - lo|/2
        in the vertical field of view, brought in to 0.85 d (the box's corners
        are rarely all in view at once).
        """
        qs = np.atleast_2d(self.q if qs is None else np.asarray(qs, dtype=float))
        pts = [self.geometry_corners(q).reshape(-1, 3) for q in qs]
        if extra_points is not None and len(extra_points):
            pts.append(np.asarray(extra_points, dtype=float).reshape(-1, 3))
        pts = np.vstack(pts) if pts else np.zeros((0, 3))
        if len(pts) == 0:  # no geometry at all
            pts = np.array([[-0.5, -0.5, 0.0], [0.5, 0.5, 1.0]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        if self.ground:
            self._draw_ground(lo, hi)
        centre = 0.5 * (lo + hi)
        radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.05)
        u = np.asarray(CAMERA_DIRECTION, dtype=float)
        u /= np.linalg.norm(u)
        distance = 0.85 * radius / np.sin(np.radians(CAMERA_FOV_DEG) / 2)
        self.set_camera(centre + distance * u, centre)

    def _draw_ground(self, lo: np.ndarray, hi: np.ndarray) -> None:
        """A grid on z = 0 under the box [lo, hi] (replaces meshcat's fixed 20 m grid).

        Spacing: the step of 1, 2.5, 5 x 10^k [m] that gives about 8 lines over the
        larger side. Its lines end inside the view, which headless renderers need
        (meshcat's own grid has lines through the camera plane that they drop).
        """
        mg = self._meshcat.geometry
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 0.2))
        margin = 0.25 * span
        raw = (span + 2 * margin) / 8
        k = 10.0 ** np.floor(np.log10(raw))
        step = min((m * k for m in (1.0, 2.5, 5.0, 10.0) if m * k >= raw), default=10 * k)
        x0, x1 = np.floor((lo[0] - margin) / step) * step, np.ceil((hi[0] + margin) / step) * step
        y0, y1 = np.floor((lo[1] - margin) / step) * step, np.ceil((hi[1] + margin) / step) * step
        segs = []
        for x in np.arange(x0, x1 + step / 2, step):
            segs += [(x, y0, 0.0), (x, y1, 0.0)]
        for y in np.arange(y0, y1 + step / 2, step):
            segs += [(x0, y, 0.0), (x1, y, 0.0)]
        pts = np.ascontiguousarray(np.array(segs, dtype=np.float32).T)
        material = mg.LineBasicMaterial(color=0x9A9A9A, linewidth=1.0)
        self.meshcat["/Grid"].set_property("visible", False)
        self.meshcat[f"{_ROOT}/ground"].set_object(mg.LineSegments(mg.PointsGeometry(pts), material))
        self.ground_step = float(step)

    def animate(
        self,
        trajectory,
        reference=None,
        fps: float = 30.0,
        *,
        play: bool = True,
        repetitions: int = 1,
        trace: bool = True,
        max_frames: int = 3000,
        stability: bool = False,
    ) -> AnimationInfo:
        """Store a trajectory as a meshcat animation (play/pause/scrub in the "Animations" controls).

        Keyframe k ∈ {0, ..., F-1} is at trajectory time t_k = t_0 + k/fps with
        F = floor((t_{N-1} - t_0) fps) + 1; q(t_k) is interpolated linearly between
        samples, and every geometry gets its pose ⁰T_g(q(t_k)). If F would exceed
        ``max_frames`` the frame rate is lowered to (max_frames - 1)/(t_{N-1} - t_0).

        Args:
            trajectory: A :class:`~mm_dyn.Trajectory`, or any object with ``t``
                (N,) [s] and ``q`` (N, n) in mm-dyn minimal coordinates (a plan).
            reference: Optional reference path of the end effector: (M, 3) or
                (M, 2) points [m] (planar paths at the end effector's initial
                height), or an object with ``ee_position``.
            fps: Keyframes per second of animation time [1/s].
            play: Start playing when the page opens.
            repetitions: How many times it plays.
            trace: Draw the end-effector trace and the platform's path.
            max_frames: Upper bound on F (keeps the HTML small).
            stability: Draw the support polygon, the ZMP and the contact forces over the
                animation (:func:`mm_dyn.viz.ground.draw_ground`; a robot with a support polygon).

        Returns:
            The :class:`AnimationInfo` (frame count, times, paths drawn).
        """
        anim_mod = self._meshcat.animation
        t, q = _trajectory_arrays(self.robot, trajectory)
        fps = float(fps)
        if not np.isfinite(fps) or fps <= 0:
            raise InvalidArgumentError("fps", fps, "a positive frame rate [1/s]")
        if int(repetitions) < 1:
            raise InvalidArgumentError("repetitions", repetitions, "a positive integer")
        if int(max_frames) < 2:
            raise InvalidArgumentError("max_frames", max_frames, "an integer >= 2")
        duration = float(t[-1] - t[0])
        if duration * fps + 1 > max_frames:
            fps = (int(max_frames) - 1) / duration
        frames = int(np.floor(duration * fps + 1e-9)) + 1
        times = t[0] + np.arange(frames) / fps
        qs = np.column_stack([np.interp(times, t, q[:, j]) for j in range(q.shape[1])]) if len(t) > 1 else q[:1]

        names = self.geometry_names
        animation = anim_mod.Animation(default_framerate=fps)
        group = f"{self._pin.viewerVisualGroupName}"
        for k, qk in enumerate(qs):
            placements = self.geometry_placements(qk)
            with animation.at_frame(self.meshcat, k) as frame:
                for name in names:
                    frame[f"{group}/{name}"].set_transform(placements[name])

        for name in ("end_effector", "platform", "reference"):  # paths of a previous animation
            if name in self.lines:
                self.remove_line(name)
        drawn = []
        if trace and len(t) > 1:
            ee = getattr(trajectory, "ee_position", None)
            ee = np.asarray(ee, dtype=float) if ee is not None else None
            if ee is None or ee.shape != (len(t), 3):
                ee = np.array([self.robot.end_effector_position(qi) for qi in q])
            self.add_line("end_effector", ee, COLORS["end_effector"])
            base = np.column_stack([q[:, 0], q[:, 1], np.full(len(q), 0.002)])
            self.add_line("platform", base, COLORS["platform"])
            drawn += ["end_effector", "platform"]
        if reference is not None:
            z0 = float(self.robot.end_effector_position(q[0])[2])
            self.add_line("reference", _as_points("reference", reference, z0), COLORS["reference"])
            drawn.append("reference")

        if stability:
            from .ground import draw_ground  # noqa: PLC0415

            self.ground_drawing = draw_ground(self, trajectory, times, animation)
        self.display(qs[0])
        stride = max(1, len(qs) // 40)
        extra = np.vstack([self.lines[n] for n in drawn]) if drawn else None
        self.frame_camera(qs[::stride], extra)
        self.meshcat.set_animation(animation, play=bool(play), repetitions=int(repetitions))
        self.animation = animation
        self.animation_info = AnimationInfo(frames, fps, duration, times, tuple(drawn))
        return self.animation_info

    # -- output ------------------------------------------------------------------------------
    def static_html(self) -> str:
        """The scene (robot, paths, camera, animation) as one self-contained HTML page.

        The page holds meshcat's JavaScript bundle and the recorded commands as
        data URIs; it needs no server and no network.
        """
        return self._window.get_scene(title=f"mm-dyn: {self.robot.name}")

    def save_html(self, path: str | os.PathLike) -> Path:
        """Write :meth:`static_html` to ``path`` (parent folders created); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.static_html(), encoding="utf-8")
        return path

    def show(self, height: int = 420):
        """An IPython HTML object embedding the static page in an iframe (for notebooks; no server needed)."""
        from html import escape  # noqa: PLC0415

        from IPython.display import HTML  # noqa: PLC0415

        doc = escape(self.static_html(), quote=True)
        return HTML(
            f'<div style="height: {int(height)}px; width: 100%; resize: both; overflow: hidden">'
            f'<iframe srcdoc="{doc}" style="width: 100%; height: 100%; border: none"></iframe></div>'
        )

    def close(self) -> None:
        """Stop the meshcat server, if one was started (idempotent)."""
        finalizer = getattr(self, "_finalizer", None)
        if finalizer is not None:
            finalizer()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        where = self.url or "no server"
        return f"Viewer({self.robot.name!r}, {len(self.geometry_names)} geometries, {where})"


@contextlib.contextmanager
def _quiet_warnings():
    import warnings  # noqa: PLC0415

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        yield


def _unique_geometry_names(visual_model):
    """A copy of the visual model whose geometry names are unique (they name the meshcat nodes).

    A composed robot can carry two objects of the same name (the platform's and
    the arm's ``base_link_0``); the later ones get a ``_2``, ``_3``, ... suffix.
    """
    model = visual_model.copy()
    seen: dict[str, int] = {}
    taken = {g.name for g in model.geometryObjects}
    for i, g in enumerate(model.geometryObjects):
        count = seen.get(g.name, 0) + 1
        seen[g.name] = count
        if count > 1:
            k, name = count, f"{g.name}_{count}"
            while name in taken:
                k += 1
                name = f"{g.name}_{k}"
            taken.add(name)
            model.geometryObjects[i].name = name
    return model


def _local_box(geom) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box [lo, hi] of a geometry in its own frame [m] (coal shapes and meshes)."""
    if hasattr(geom, "halfSide"):  # box
        h = np.abs(np.asarray(geom.halfSide, dtype=float))
        return -h, h
    if hasattr(geom, "radii"):  # ellipsoid
        h = np.abs(np.asarray(geom.radii, dtype=float))
        return -h, h
    if hasattr(geom, "halfLength") and hasattr(geom, "radius"):  # cylinder, cone, capsule (axis z)
        r, hl = float(geom.radius), float(geom.halfLength)
        hz = hl + (r if type(geom).__name__ == "Capsule" else 0.0)
        return np.array([-r, -r, -hz]), np.array([r, r, hz])
    if hasattr(geom, "radius"):  # sphere
        r = float(geom.radius)
        return np.full(3, -r), np.full(3, r)
    box = getattr(geom, "aabb_local", None)
    if box is not None and not np.all(np.isfinite(box.min_)) and hasattr(geom, "computeLocalAABB"):
        geom.computeLocalAABB()  # meshes: the cached box is empty until computed
        box = geom.aabb_local
    if box is not None:
        lo, hi = np.asarray(box.min_, dtype=float), np.asarray(box.max_, dtype=float)
        if np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(hi >= lo):
            return lo, hi
    return np.full(3, -0.05), np.full(3, 0.05)


_CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], dtype=float)
