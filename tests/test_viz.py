"""mm_dyn.viz: the meshcat scene built headless, and the exported page rendered by headless Chromium.

The rendering tests export an animation to HTML, let Chromium play it to its end
and take a screenshot; a second page, identical but with the robot hidden, gives
the background. The pixels that differ must lie where an independent pinhole
model of meshcat's camera (vertical field of view 75°, looking from the
viewer's camera position at its target, z up) projects the robot's geometry at
the trajectory's final configuration, and not where the robot started.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest
import umsgpack
from PIL import Image

import mm_dyn
from mm_dyn import viz
from mm_dyn.exceptions import InvalidArgumentError, MmDynError, ShapeError

from .conftest import default_sigint, make_robot

W, H = 800, 600


def _browser() -> str:
    """Chromium's executable; absent, the rendering test skips locally and fails under CI (``CI=true``)."""
    exe = viz.find_browser()
    if exe is None:
        message = (
            "headless Chromium not found on the PATH: the rendering test needs it "
            "(`apt-get install -y chromium` on Debian/Ubuntu; see the README's 'Tests' section)"
        )
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(message + "; under CI it is required (.ci/run installs it)")
        pytest.skip(message)
    return exe


def _motion(name: str) -> mm_dyn.Trajectory:
    """A 2 s motion at constant reduced velocity (tau = inverse dynamics of v' = 0) away from the start."""
    robot = make_robot(name)
    if name == "planar_2dof":
        v0 = [0.8, -1.0, 6.0, 5.0]  # joint speeds [rad/s], wheel speeds [rad/s]: about 0.55 m/s forward
    else:
        v0 = [0.5, 0.2, 0.6, 0.8, 0.0, 0.0]  # x', y' [m/s], phi' [rad/s], arm speeds [rad/s]
    nv = robot.nv

    def hold_velocity(t, q, v):
        return robot.inverse_dynamics(q, v, np.zeros(nv))

    return mm_dyn.simulate(robot, hold_velocity, robot.neutral(), v0, t_final=2.0, dt=1e-2)


def _project(points: np.ndarray, camera: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Pixel coordinates (u right, v down) of world points under a pinhole camera looking at the target, z up."""
    eye, target = camera
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    up = np.cross(r, f)
    d = points - eye
    z = d @ f
    assert np.all(z > 0), "test scene: a robot point behind the camera"
    focal = (H / 2) / np.tan(np.radians(75.0) / 2)
    return np.column_stack([W / 2 + focal * (d @ r) / z, H / 2 - focal * (d @ up) / z])


def _box(uv: np.ndarray, pad: int) -> tuple[int, int, int, int]:
    u0, v0 = np.floor(uv.min(axis=0)).astype(int) - pad
    u1, v1 = np.ceil(uv.max(axis=0)).astype(int) + pad
    return max(u0, 0), max(v0, 0), min(u1, W), min(v1, H)


def _pixels(png) -> np.ndarray:
    return np.asarray(Image.open(png).convert("RGB"), dtype=int)


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof"])
def test_exported_animation_is_drawn_by_chromium(name, tmp_path):
    browser = _browser()
    robot = make_robot(name)
    traj = _motion(name)
    pages = {}
    for hidden in (False, True):
        viewer = viz.Viewer(robot)
        info = viewer.animate(traj, reference=traj.ee_position[:, :2])
        if hidden:
            viewer.set_robot_visible(False)
        pages[hidden] = viewer.save_html(tmp_path / f"{name}_{'background' if hidden else 'robot'}.html")
    assert info.duration == pytest.approx(2.0)
    shots = {
        hidden: _pixels(
            viz.screenshot(page, tmp_path / f"{page.stem}.png", width=W, height=H, wait_ms=6000, browser=browser)
        )
        for hidden, page in pages.items()
    }
    assert shots[False].shape == (H, W, 3)
    diff = np.abs(shots[False] - shots[True]).sum(axis=2) > 30  # robot pixels
    end = _box(_project(viewer.geometry_corners(traj.q[-1]).reshape(-1, 3), viewer.camera), pad=4)
    start = _box(_project(viewer.geometry_corners(traj.q[0]).reshape(-1, 3), viewer.camera), pad=4)
    in_end = np.zeros_like(diff)
    in_end[end[1] : end[3], end[0] : end[2]] = True
    in_start_only = np.zeros_like(diff)
    in_start_only[start[1] : start[3], start[0] : start[2]] = True
    in_start_only &= ~in_end
    area = (end[2] - end[0]) * (end[3] - end[1])
    drawn = int(diff[in_end].sum())
    print(f"{name}: {drawn} robot pixels in its {area}-pixel box at the end, {int(diff.sum())} in all")
    # the robot is drawn where it stands at the end of the animation...
    assert drawn > 0.05 * area and drawn > 300
    assert diff[~in_end].sum() < 0.02 * diff.sum()
    # ...and no longer where it started (the animation played)
    assert diff[in_start_only].sum() == 0
    # the page is not blank: the background itself is a gradient, not one colour
    assert shots[True][0].mean() != pytest.approx(shots[True][-1].mean(), abs=5)


def _decode(packed: bytes) -> dict:
    return umsgpack.unpackb(packed)


def _matrix(node) -> np.ndarray:
    return np.array(_decode(node.transform)["matrix"], dtype=float).reshape(4, 4).T


def _line_points(viewer, name) -> np.ndarray:
    obj = _decode(viewer._window.tree.find(["meshcat", "mm_dyn", "paths", name]).object)
    attr = obj["object"]["geometries"][0]["data"]["attributes"]["position"]
    return np.frombuffer(attr["array"].data, dtype=np.float32).reshape(-1, 3)


@pytest.mark.parametrize("name", ["planar_2dof", "omni_3dof", "omni_ur5"])
def test_viewer_scene_headless(name):
    robot = make_robot(name)
    with viz.Viewer(robot) as viewer:
        assert viewer.url is None  # no server was started
        geoms = viewer.geometry_names
        assert len(geoms) == robot.visual_model.ngeoms and len(set(geoms)) == len(geoms)
        paths = set(viewer.node_paths)
        assert {f"/meshcat/mm_dyn/robot/visuals/{g}" for g in geoms} <= paths
        q = robot.random_configuration(np.random.default_rng(3))
        viewer.display(q)
        # every drawn pose equals Pinocchio's geometry placement at to_pinocchio(q)
        import pinocchio as pin

        data, gdata = robot.model.createData(), pin.GeometryData(robot.visual_model)
        pin.forwardKinematics(robot.model, data, robot.to_pinocchio(q))
        pin.updateGeometryPlacements(robot.model, data, robot.visual_model, gdata)
        for i, g in enumerate(geoms):
            node = viewer._window.tree.find(["meshcat", "mm_dyn", "robot", "visuals", g])
            expected = gdata.oMg[i].homogeneous @ np.diag([*robot.visual_model.geometryObjects[i].meshScale, 1.0])
            np.testing.assert_allclose(_matrix(node), expected, atol=1e-6)


def test_tool_sphere_follows_the_end_effector():
    robot = make_robot("planar_2dof")
    viewer = viz.Viewer(robot)
    for q in robot.random_configuration(np.random.default_rng(5)), robot.neutral():
        viewer.display(q)
        node = viewer._window.tree.find(["meshcat", "mm_dyn", "robot", "visuals", "tool_0"])
        np.testing.assert_allclose(_matrix(node)[:3, 3], robot.end_effector_position(q), atol=1e-9)


def test_animation_frames_and_lines():
    robot = make_robot("planar_2dof")
    traj = _motion("planar_2dof")
    viewer = viz.Viewer(robot)
    reference = traj.ee_position[::10, :2] + [0.0, 0.05]
    info = viewer.animate(traj, reference=reference, fps=25.0)
    assert info.frames == 51 and info.fps == 25.0  # 2 s at 25 frames per second, both ends
    np.testing.assert_allclose(info.times, np.linspace(0.0, 2.0, 51))
    anim = _decode(viewer._window.tree.animation)
    assert anim["type"] == "set_animation" and anim["options"]["play"] is True
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    assert len(clips) == len(viewer.geometry_names)
    tool = clips["/meshcat/mm_dyn/robot/visuals/tool_0"]
    assert tool["fps"] == 25.0
    pos = next(t for t in tool["tracks"] if t["name"] == ".position")
    assert len(pos["keys"]) == 51 and pos["keys"][-1]["time"] == 50
    # keyframe k holds the end effector at t_k = k / fps (samples every 10 ms: sample 4 k)
    for k in (0, 10, 25, 50):
        np.testing.assert_allclose(pos["keys"][k]["value"], traj.ee_position[4 * k], atol=1e-9)
    assert set(info.lines) == {"end_effector", "platform", "reference"}
    np.testing.assert_allclose(_line_points(viewer, "end_effector"), traj.ee_position, atol=1e-6)
    base = _line_points(viewer, "platform")
    np.testing.assert_allclose(base[:, :2], traj.q[:, :2], atol=1e-6)
    ref = _line_points(viewer, "reference")
    np.testing.assert_allclose(ref[:, :2], reference, atol=1e-6)
    np.testing.assert_allclose(ref[:, 2], traj.ee_position[0, 2], atol=1e-6)  # planar path at the tool's height
    html = viewer.static_html()
    assert html.count("viewer.handle_command_bytearray") == len(viewer._window.scene_commands())
    assert "MeshCat.Viewer" in html and "<script src" not in html and "<link" not in html


def test_animation_accepts_a_plan_and_caps_frames():
    robot = make_robot("omni_3dof")
    t = np.linspace(0.0, 100.0, 11)
    q = np.zeros((11, robot.n))
    q[:, 0] = np.linspace(0.0, 1.0, 11)
    plan = viz.trajectory_of(robot, t, q)
    viewer = viz.Viewer(robot)
    info = viewer.animate(plan, fps=30.0, max_frames=500)
    assert info.frames == 500 and info.fps == pytest.approx(499 / 100.0)
    ee = np.array([robot.end_effector_position(qi) for qi in q])
    np.testing.assert_allclose(_line_points(viewer, "end_effector"), ee, atol=1e-6)


def test_export_html_and_cli(tmp_path):
    robot = make_robot("omni_3dof")
    traj = _motion("omni_3dof")
    out = viz.export_html(robot, traj, tmp_path / "sub" / "anim.html", reference=traj.ee_position)
    assert out.is_file() and out.stat().st_size > 500_000  # meshcat's JavaScript is inside
    text = out.read_text()
    assert text.count("handle_command_bytearray") > robot.visual_model.ngeoms
    from mm_dyn import cli

    page = tmp_path / "view.html"
    assert cli.main(["view", "planar_2dof", "--html", str(page)]) == 0
    assert page.is_file() and "MeshCat.Viewer" in page.read_text()


def test_bad_input_raises():
    robot = make_robot("planar_2dof")
    viewer = viz.Viewer(robot)
    traj = _motion("planar_2dof")
    with pytest.raises(ShapeError):
        viewer.animate(viz.trajectory_of(robot, traj.t, traj.q[:, :3]))
    with pytest.raises(InvalidArgumentError, match="strictly increasing"):
        viewer.animate(viz.trajectory_of(robot, traj.t[::-1], traj.q))
    with pytest.raises(InvalidArgumentError, match="fps"):
        viewer.animate(traj, fps=0.0)
    with pytest.raises(InvalidArgumentError, match="trajectory"):
        viewer.animate(np.zeros((3, robot.n)))
    with pytest.raises(ShapeError):
        viewer.add_line("x", np.zeros((5, 4)))
    with pytest.raises(ShapeError):
        viewer.display(np.zeros(3))


_HANGING_BROWSER = """#!/bin/sh
# Stands in for Chromium: the first HANG starts hang (with a child) and never finish; later starts write the picture.
n=$(cat "$0.count" 2>/dev/null || echo 0); echo $((n + 1)) > "$0.count"
if [ "$n" -lt "$HANG" ]; then sleep 300 & echo $! >> "$0.children"; sleep 300; fi
for a in "$@"; do case "$a" in --screenshot=*) printf png > "${a#--screenshot=}";; esac; done
"""


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the stand-in browser is a POSIX shell script")
@pytest.mark.parametrize("hangs, finishes", [(2, True), (3, False)])
def test_screenshot_kills_a_hung_browser_and_tries_again(hangs, finishes, tmp_path, monkeypatch):
    fake = tmp_path / "chromium"
    fake.write_text(_HANGING_BROWSER)
    fake.chmod(0o755)
    monkeypatch.setenv("HANG", str(hangs))
    page = tmp_path / "page.html"
    page.write_text("<html></html>")
    start = time.monotonic()
    if finishes:
        png = viz.screenshot(page, tmp_path / "shot.png", browser=str(fake), timeout_s=0.5, attempts=3)
        assert png.read_text() == "png"
    else:
        with pytest.raises(viz.ViewerError, match="in any of 3 attempts"):
            viz.screenshot(page, tmp_path / "shot.png", browser=str(fake), timeout_s=0.5, attempts=3)
    assert time.monotonic() - start < 30.0  # each hung start was stopped at its 0.5 s limit, not at its 300 s sleep
    assert int((tmp_path / "chromium.count").read_text()) == min(hangs + 1, 3)
    children = [int(pid) for pid in (tmp_path / "chromium.children").read_text().split()]
    assert len(children) == min(hangs, 3)
    deadline = time.monotonic() + 5.0
    while any(_alive(pid) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(pid) for pid in children), "a hung attempt's child process survived"
    with pytest.raises(InvalidArgumentError, match="attempts"):
        viz.screenshot(page, tmp_path / "shot.png", browser=str(fake), attempts=0)


def test_missing_meshcat_raises_with_install_hint(monkeypatch):
    robot = make_robot("planar_2dof")
    for mod in [m for m in sys.modules if m == "meshcat" or m.startswith("meshcat.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "meshcat", None)  # makes `import meshcat` raise ImportError
    with pytest.raises(viz.MeshcatUnavailableError, match="pip install") as err:
        viz.Viewer(robot)
    assert isinstance(err.value, MmDynError)
    with pytest.raises(MmDynError, match="meshcat"):
        viz.export_html(robot, None, "never-written.html")


def test_server_serves_and_stops():
    robot = make_robot("planar_2dof")
    viewer = viz.Viewer(robot, server=True, timeout_s=10.0)
    proc = viewer._window.forward.server_proc
    try:
        assert viewer.url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(viewer.url, timeout=10) as page:
            assert page.status == 200 and b"MeshCat" in page.read()
        viewer.display(robot.neutral())  # commands reach the server and return
    finally:
        viewer.close()
    assert proc.wait(timeout=10) is not None
    viewer.close()  # idempotent


@pytest.mark.parametrize(("stop", "name"), [(signal.SIGINT, "Ctrl-C"), (signal.SIGTERM, "kill")])
def test_cli_view_serves_until_ctrl_c_or_kill(stop, name):
    with default_sigint():  # a terminal's foreground job, whatever this process inherited
        proc = subprocess.Popen(
            [sys.executable, "-m", "mm_dyn.cli", "view", "planar_2dof"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONFAULTHANDLER": "1"},  # SIGABRT dumps every thread's stack (see below)
        )
    try:
        line = proc.stdout.readline()
        assert "http://127.0.0.1:" in line, line + proc.stderr.read()
        url = line.split(" at ")[-1].strip()
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200
        time.sleep(0.3)
        proc.send_signal(stop)
        try:
            status = proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            # say where it hangs: the fault handler prints every thread's stack on SIGABRT
            proc.send_signal(signal.SIGABRT)
            _, err = proc.communicate(timeout=10)
            pytest.fail(f"`mm-dyn view` still runs 20 s after {name}; its stacks:\n{err}")
        assert status == 0, proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    with pytest.raises(OSError):  # the meshcat server is gone with it
        urllib.request.urlopen(url, timeout=2)
