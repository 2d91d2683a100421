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

from .export import BROWSER_HINT, Samples, cli_view, export_html, find_browser, screenshot, trajectory_of
from .scene import COLORS, INSTALL_HINT, MeshcatUnavailableError, ViewerError, ViewerServerError
from .viewer import AnimationInfo, Viewer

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
