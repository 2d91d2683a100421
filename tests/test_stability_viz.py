"""The viewer draws the support polygon, the ZMP and the contact forces over an animation."""

from __future__ import annotations

import numpy as np
import pytest

import mm_dyn

viz = pytest.importorskip("mm_dyn.viz")
umsgpack = pytest.importorskip("umsgpack")

from tests.conftest import make_robot  # noqa: E402


def test_animation_draws_polygon_zmp_and_force_arrows():
    robot = make_robot("caster_2dof")
    tau = np.full(robot.nu, 2.0)
    traj = mm_dyn.simulate(robot, lambda t, q, v: tau, robot.neutral(), np.zeros(robot.nv), 0.2, dt=2e-3)
    viewer = viz.Viewer(robot)
    info = viewer.animate(traj, fps=20.0, stability=True)
    drawing = viewer.ground_drawing
    anim = umsgpack.unpackb(viewer._window.tree.animation)
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    samples = drawing["samples"]
    assert len(samples) == info.frames
    zmp = clips["/meshcat/mm_dyn/ground/zmp"]
    pos = next(t for t in zmp["tracks"] if t["name"] == ".position")
    for k in (0, info.frames // 2, info.frames - 1):
        i = samples[k]
        assert abs(traj.t[i] - info.times[k]) <= 1e-9 + 2e-3  # the sample at or just after the frame
        np.testing.assert_allclose(pos["keys"][k]["value"][:2], traj.zmp[i, :2], atol=1e-6)
    # each contact's arrow: from its point, along f_t + N z, scale m/N long
    g = traj.ground_forces[samples[-1]]
    for j in range(len(g.names)):
        clip = clips[f"/meshcat/mm_dyn/ground/force_{j}"]
        p = next(t for t in clip["tracks"] if t["name"] == ".position")["keys"][-1]["value"]
        s = next(t for t in clip["tracks"] if t["name"] == ".scale")["keys"][-1]["value"]
        q = next(t for t in clip["tracks"] if t["name"] == ".quaternion")["keys"][-1]["value"]  # x, y, z, w
        np.testing.assert_allclose(p, g.points[j], atol=1e-6)
        f = g.tangential[j] + np.array([0.0, 0.0, g.normal[j]])
        assert s[2] == pytest.approx(np.linalg.norm(f) * drawing["scale"], rel=1e-6)
        x, y, z, w = q
        z_axis = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])  # R e_z
        np.testing.assert_allclose(z_axis, f / np.linalg.norm(f), atol=1e-6)
    for name in ("polygon", "zmp", "force_0"):  # objects in the scene the HTML export carries
        assert viewer._window.tree.find(["meshcat", "mm_dyn", "ground", name]).object is not None
