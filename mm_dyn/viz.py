"""Meshcat visualisation: show a robot, animate a trajectory, export a self-contained HTML page.

The robot is drawn with Pinocchio's ``MeshcatVisualizer`` from the URDF's visual
geometry (:attr:`~mm_dyn.MobileManipulator.visual_model`: boxes, cylinders,
spheres with their materials, or meshes found through ``package_dirs``). A
configuration in mm-dyn's minimal coordinates q ∈ R^n is turned into Pinocchio's
with :meth:`~mm_dyn.MobileManipulator.to_pinocchio` and every visual geometry g
is placed at its world pose

.. math:: {}^{0}T_g(q) = {}^{0}T_{j(g)}(q)\\,{}^{j(g)}T_g,

the pose of its parent joint j(g) from forward kinematics times its fixed
placement. An animation stores, for every frame k at time t_k = t_0 + k/fps,
these poses as meshcat keyframes (a three.js ``AnimationClip``), so the page
plays, pauses and scrubs it in the meshcat controls ("Animations" folder)
without Python.

The scene is kept in-process: :class:`Viewer` hands meshcat a window object that
records every command in a scene tree, exactly as meshcat's server does, and
:meth:`Viewer.static_html` packs that tree with meshcat's JavaScript bundle into
one HTML file. So building a scene and exporting it needs neither a browser nor
the meshcat server; the server (a local zmq/websocket process) is started only
when asked for (``Viewer(robot, open=True)`` or ``server=True``), and
:meth:`Viewer.close` stops it.

Example::

    import mm_dyn
    from mm_dyn import viz

    robot = mm_dyn.load("planar_2dof")
    traj = mm_dyn.simulate(robot, None, robot.neutral(), [0.0, 0.0, 2.0, 2.0], t_final=2.0)
    viz.export_html(robot, traj, "planar_2dof.html")   # open it in a browser, press play
"""

from __future__ import annotations

import base64
import contextlib
import io
import os
import sys
import time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .exceptions import InvalidArgumentError, MmDynError, ShapeError

INSTALL_HINT = 'pip install "meshcat>=0.3.2"  (it is a dependency of mm-dyn: pip install mm-dyn brings it)'

#: Colours of the drawn paths (0xRRGGBB).
COLORS: dict[str, int] = {
    "reference": 0x2CA02C,  # green
    "end_effector": 0xD62728,  # red
    "platform": 0xFFD21F,  # yellow
}

#: Meshcat's default camera: vertical field of view [deg] (three.js ``PerspectiveCamera(75, ...)``).
CAMERA_FOV_DEG = 75.0

#: Direction from the target to the camera of :meth:`Viewer.frame_camera` (world frame, normalised there).
CAMERA_DIRECTION = (0.55, -1.0, 0.6)

_ROOT = "mm_dyn"  # meshcat node of the robot and its paths: /meshcat/mm_dyn/...


class MeshcatUnavailableError(MmDynError, ImportError):
    """The optional viewer dependency meshcat (or Pinocchio's meshcat visualizer) cannot be imported.

    Attributes:
        reason: The original import error's text.
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(
            f"mm_dyn.viz needs meshcat, which cannot be imported ({reason}); install it with: {INSTALL_HINT}"
        )


class ViewerError(MmDynError):
    """The viewer could not do its work (no browser, a failed rendering, a server that does not answer)."""


class ViewerServerError(ViewerError):
    """The meshcat server did not start or stopped answering."""


def _meshcat():
    """Import meshcat and Pinocchio's meshcat visualizer at the point of use."""
    import warnings  # noqa: PLC0415

    try:
        with warnings.catch_warnings():  # meshcat 0.3 imports zmq.eventloop.ioloop, deprecated by pyzmq
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat  # noqa: PLC0415
            import meshcat.animation  # noqa: PLC0415
            import meshcat.geometry  # noqa: PLC0415
            import meshcat.visualizer  # noqa: PLC0415
            import umsgpack  # noqa: PLC0415  (a dependency of meshcat)
            from pinocchio.visualize import MeshcatVisualizer  # noqa: PLC0415
    except ImportError as exc:
        raise MeshcatUnavailableError(str(exc)) from exc
    if MeshcatVisualizer is None:  # pinocchio.visualize sets missing back-ends to None in some versions
        raise MeshcatUnavailableError("pinocchio.visualize.MeshcatVisualizer is not available")
    return meshcat, umsgpack, MeshcatVisualizer


# ------------------------------------------------------------------------------------------------
# an in-process meshcat "window": the scene tree of meshcat's server, without the server
class _Node(dict):
    __slots__ = ("animation", "object", "properties", "transform")

    def __init__(self) -> None:
        super().__init__()
        self.object: bytes | None = None
        self.properties: list[bytes] = []
        self.transform: bytes | None = None
        self.animation: bytes | None = None

    def find(self, path: Sequence[str]) -> _Node:
        node = self
        for p in path:
            node = node.setdefault(p, _Node())
        return node

    def walk(self):
        yield self
        for child in self.values():
            yield from child.walk()


def _js_command(packed: bytes) -> str:
    """One drawing command for the static page (the form meshcat's server writes)."""
    b64 = base64.b64encode(packed).decode("ascii")
    return (
        f'fetch("data:application/octet-binary;base64,{b64}")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
    )


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title></head>
<body>
<div id="meshcat-pane"></div>
<script>
{mainjs}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{commands}
</script>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style>
</body>
</html>
"""


class _SceneWindow:
    """Stand-in for ``meshcat.visualizer.ViewerWindow`` that records the scene in-process.

    ``send`` stores each command in a scene tree the way meshcat's server does
    (``set_object`` replaces the node's object and clears its properties,
    ``set_transform``/``set_animation`` replace, ``set_property`` appends,
    ``delete`` removes the subtree) and forwards it to a real window when one is
    given (a running meshcat server).
    """

    def __init__(self, umsgpack, forward=None) -> None:
        self._umsgpack = umsgpack
        self.forward = forward
        self.tree = _Node()
        self.commands_sent = 0

    @property
    def web_url(self) -> str | None:
        return None if self.forward is None else self.forward.web_url

    def send(self, command) -> None:
        data = command.lower()
        packed = self._umsgpack.packb(data)
        kind = data["type"]
        path = [p for p in str(data.get("path", "")).split("/") if p]
        if kind == "set_object":
            node = self.tree.find(path)
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            self.tree.find(path).transform = packed
        elif kind == "set_property":
            self.tree.find(path).properties.append(packed)
        elif kind == "set_animation":
            self.tree.find(path).animation = packed
        elif kind == "delete":
            if path:
                self.tree.find(path[:-1]).pop(path[-1], None)
            else:
                self.tree = _Node()
        self.commands_sent += 1
        if self.forward is not None:
            try:
                self.forward.send(command)
            except Exception as exc:  # zmq.Again on a timeout, a closed socket
                raise ViewerServerError(f"the meshcat server did not answer ({type(exc).__name__}: {exc})") from exc

    def scene_commands(self) -> list[bytes]:
        """The recorded commands in the order a page replays them (depth-first, like meshcat's server)."""
        out: list[bytes] = []
        for node in self.tree.walk():
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                out.append(node.animation)
        return out

    def get_scene(self, title: str = "mm-dyn") -> str:
        import meshcat  # noqa: PLC0415

        mainjs = (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(encoding="utf-8")
        commands = "".join(_js_command(c) for c in self.scene_commands())
        return _PAGE.format(title=title, mainjs=mainjs, commands=commands)

    def get_image(self):
        raise ViewerError("this scene is not rendered in Python: export it (Viewer.save_html) and use viz.screenshot")


def _start_server(meshcat, timeout_s: float):
    """Start meshcat's zmq/websocket server as a subprocess; its window, with a reply timeout."""
    import zmq  # noqa: PLC0415  (a dependency of meshcat)

    buf = io.StringIO()
    try:
        with contextlib.redirect_stdout(buf):  # meshcat prints the URL; the caller decides what to print
            window = meshcat.visualizer.ViewerWindow(zmq_url=None, start_server=True, server_args=[])
    except RuntimeError as exc:
        raise ViewerServerError(f"the meshcat server did not start: {exc}") from exc
    window.zmq_socket.setsockopt(zmq.RCVTIMEO, int(timeout_s * 1000))
    window.zmq_socket.setsockopt(zmq.SNDTIMEO, int(timeout_s * 1000))
    window.zmq_socket.setsockopt(zmq.LINGER, 0)
    return window


def _stop_server(window) -> None:
    proc = getattr(window, "server_proc", None)
    sock = getattr(window, "zmq_socket", None)
    if sock is not None:
        with contextlib.suppress(Exception):
            sock.close(linger=0)
    if proc is not None and proc.poll() is None:
        proc.kill()
        with contextlib.suppress(Exception):
            proc.wait(timeout=5)


# ------------------------------------------------------------------------------------------------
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


# ------------------------------------------------------------------------------------------------
BROWSER_HINT = (
    "a headless Chromium is needed to render the page: on Debian/Ubuntu `apt-get install -y chromium`, "
    "elsewhere install Google Chrome or Chromium and pass its executable as browser=..."
)
_BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")


def find_browser() -> str | None:
    """The first Chromium-family executable on the PATH (``chromium``, ``google-chrome``, ...), or ``None``."""
    import shutil  # noqa: PLC0415

    for name in _BROWSERS:
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def screenshot(
    html: str | os.PathLike,
    png: str | os.PathLike,
    *,
    width: int = 800,
    height: int = 600,
    wait_ms: int = 4000,
    browser: str | None = None,
    offline: bool = True,
    timeout_s: float = 120.0,
) -> Path:
    """Render an HTML page (e.g. from :func:`export_html`) to a PNG with headless Chromium.

    WebGL runs on Chromium's software rasteriser (SwiftShader), so no GPU or
    display is needed. ``wait_ms`` of virtual time pass before the picture is
    taken: an animation is shown at about that time after the page loaded
    (after its end it rests on its last frame).

    Args:
        html: The page.
        png: Output image (parent folders created).
        width, height: Window size [px].
        wait_ms: Virtual time budget [ms].
        browser: Chromium executable (default: :func:`find_browser`).
        offline: Route every network request to a closed port, so the picture
            proves the page needs no network.
        timeout_s: Wall-clock limit [s].

    Returns:
        The PNG path.

    Raises:
        ViewerError: no browser, or it failed (its output in the message).
    """
    import subprocess  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    exe = browser or find_browser()
    if exe is None:
        raise ViewerError(f"no Chromium-family browser found on the PATH; {BROWSER_HINT}")
    html, png = Path(html).resolve(), Path(png).resolve()
    if not html.is_file():
        raise InvalidArgumentError("html", str(html), "an existing HTML file")
    png.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="mm-dyn-chromium-") as profile:
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--window-size={int(width)},{int(height)}",
            f"--virtual-time-budget={int(wait_ms)}",
            f"--screenshot={png}",
        ]
        if offline:
            cmd += ["--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>"]
        cmd.append(html.as_uri())
        if png.exists():
            png.unlink()
        try:
            res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, check=False)
        except subprocess.TimeoutExpired as exc:
            raise ViewerError(f"{exe} did not finish within {timeout_s} s") from exc
    if not png.is_file():
        tail = (res.stderr or res.stdout or "")[-2000:]
        raise ViewerError(f"{exe} wrote no screenshot (exit status {res.returncode}): {tail}")
    return png


def export_html(
    robot,
    trajectory,
    path: str | os.PathLike,
    reference=None,
    *,
    fps: float = 30.0,
) -> Path:
    """Write a self-contained HTML animation of ``trajectory`` (opens offline in a browser).

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator`.
        trajectory: A :class:`~mm_dyn.Trajectory` or any object with ``t`` (N,) [s]
            and ``q`` (N, n) in minimal coordinates; ``None`` writes the robot at
            its neutral configuration.
        path: Output file (``.html``).
        reference: Optional end-effector reference path, (M, 3) or (M, 2) [m].
        fps: Keyframes per second [1/s].

    Returns:
        The written path.
    """
    viewer = Viewer(robot, server=False)
    if trajectory is not None:
        viewer.animate(trajectory, reference=reference, fps=fps)
    elif reference is not None:
        viewer.add_line("reference", _as_points("reference", reference), COLORS["reference"])
    return viewer.save_html(path)


def cli_view(robot, html: str | os.PathLike | None = None, *, serve_seconds: float | None = None) -> int:
    """``mm-dyn view``: write the robot's HTML page, or serve it live until Ctrl-C.

    Args:
        robot: The robot, shown at its neutral configuration q = 0.
        html: Output file; without it a meshcat server is started, its URL printed,
            and the command waits for Ctrl-C.
        serve_seconds: Stop serving after this many seconds (``None``: until Ctrl-C).

    Returns:
        The exit status (0).
    """
    if html is not None:
        out = export_html(robot, None, html)
        print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB): {robot.name} at q = 0; open it in a web browser")
        return 0
    with Viewer(robot, server=True) as viewer:
        print(f"meshcat is serving {robot.name} at {viewer.url}", flush=True)
        print("open it in a web browser; press Ctrl-C to stop", flush=True)
        start = time.monotonic()
        try:
            while serve_seconds is None or time.monotonic() - start < serve_seconds:
                time.sleep(0.2)
        except KeyboardInterrupt:
            print("stopped", file=sys.stderr)
    return 0


@dataclass(frozen=True)
class Samples:
    """Sampled configurations for :meth:`Viewer.animate` (a plan, a recording).

    Attributes:
        t: Times [s], shape (N,), strictly increasing.
        q: Minimal coordinates, shape (N, n).
    """

    t: np.ndarray
    q: np.ndarray


def trajectory_of(robot, t, q) -> Samples:
    """Check and wrap t (N,) [s] and q (N, n) (minimal coordinates of ``robot``) for :meth:`Viewer.animate`."""
    obj = Samples(np.asarray(t, dtype=float), np.asarray(q, dtype=float))
    _trajectory_arrays(robot, obj)
    return obj


__all__ = [
    "BROWSER_HINT",
    "COLORS",
    "INSTALL_HINT",
    "AnimationInfo",
    "MeshcatUnavailableError",
    "Samples",
    "Viewer",
    "ViewerError",
    "ViewerServerError",
    "cli_view",
    "export_html",
    "find_browser",
    "screenshot",
    "trajectory_of",
]
