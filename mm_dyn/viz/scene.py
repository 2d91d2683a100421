"""The in-process meshcat scene: a window that records meshcat's commands as its server does, the server process."""

from __future__ import annotations

import base64
import contextlib
import io
from collections.abc import Sequence
from pathlib import Path

from ..exceptions import MmDynError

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
