"""ROS description packages without ROS: xacro, ``$(find)``, ``package://``, wheel radii from meshes.

The description package under ``tests/data/ros`` is written the way real ones
are: ``mini_base_description/urdf/robot.urdf.xacro`` includes the wheel macro of
a second package through ``$(find mini_wheel_description)`` and its own
inertial macros through ``$(find mini_base_description)``, with ``xacro:arg``,
``xacro:property``, ``xacro:if`` and math in ``${...}``. Its reference is
``mini_expected.urdf``, the same robot expanded and evaluated by hand. Wheel
meshes are written by the tests with trimesh.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn
from mm_dyn.description import PackageIndex, mesh_wheel_radius, read_description

DATA = Path(__file__).parent / "data" / "ros"
XACRO = DATA / "mini_base_description" / "urdf" / "robot.urdf.xacro"
DD = mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint")


def _rotation(rng) -> np.ndarray:
    return pin.exp3(rng.normal(size=3))


def _mesh_package(root: Path, radius_mm: float, rotation: np.ndarray, name: str = "wheel_meshes") -> Path:
    """A package ``name`` with meshes/wheel.stl: a cylinder [mm] whose axis is rotation @ z."""
    import trimesh

    pkg = root / name
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "package.xml").write_text(f'<package format="3"><name>{name}</name><version>0.0.0</version></package>')
    mesh = trimesh.creation.cylinder(radius=radius_mm, height=40.0, sections=96)
    T = np.eye(4)
    T[:3, :3] = rotation
    mesh.apply_transform(T)
    mesh.export(pkg / "meshes" / "wheel.stl")
    return pkg / "meshes" / "wheel.stl"


def _rpy_taking(rotation: np.ndarray) -> str:
    """The URDF rpy of R_origin with R_origin @ rotation @ z = y (the wheel's spin axis)."""
    target = pin.exp3(np.array([-math.pi / 2, 0.0, 0.0]))  # maps z to y
    return " ".join(repr(float(a)) for a in pin.rpy.matrixToRpy(target @ rotation.T))


def _mesh_args(rotation: np.ndarray) -> dict[str, str]:
    return {
        "wheel_mesh": "package://wheel_meshes/meshes/wheel.stl",
        "wheel_mesh_rpy": _rpy_taking(rotation),
        "wheel_mesh_scale": "0.001 0.001 0.001",
    }


def test_xacro_package_is_the_hand_expanded_urdf():
    """$(find), includes, macros, properties and math give the robot written out by hand."""
    robot = mm_dyn.load(XACRO, DD, "tool")  # the sibling package is found without package_dirs
    ref = mm_dyn.load(DATA / "mini_expected.urdf", DD, "tool")
    assert robot.name == "robot" and robot.coordinate_names == ref.coordinate_names
    m, r = robot.model, ref.model
    for j in range(1, m.njoints):
        np.testing.assert_allclose(m.jointPlacements[j].homogeneous, r.jointPlacements[j].homogeneous, atol=1e-12)
        np.testing.assert_allclose(m.inertias[j].toDynamicParameters(), r.inertias[j].toDynamicParameters(), atol=1e-12)
    for attr in ("lowerPositionLimit", "upperPositionLimit", "effortLimit", "velocityLimit", "damping"):
        np.testing.assert_allclose(getattr(m, attr), getattr(r, attr), atol=1e-12)
    assert [(w.radius, w.joint) for w in robot.wheels] == [(0.08, "left_wheel_joint"), (0.08, "right_wheel_joint")]
    assert [(mj.joint, mj.primary, mj.multiplier) for mj in robot.mimic_joints] == [
        ("finger_right_joint", "finger_left_joint", 1.0)
    ]
    q = robot.random_configuration(np.random.default_rng(1))
    v = np.random.default_rng(2).normal(size=robot.nv)
    np.testing.assert_allclose(robot.mass_matrix(q), ref.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(
        robot.forward_dynamics(q, v, np.ones(robot.nu)), ref.forward_dynamics(q, v, np.ones(robot.nu)), atol=1e-9
    )


def test_xacro_arguments_reach_the_model():
    """prefix:= renames every joint; arm_length:= moves the elbow and the tool along the arm."""
    base = mm_dyn.load(XACRO, DD, "tool", package_dirs=[DATA])
    longer = mm_dyn.load(
        XACRO,
        mm_dyn.DifferentialDrive("a_left_wheel_joint", "a_right_wheel_joint"),
        "a_tool",
        xacro_args={"prefix": "a_", "arm_length": 0.55},
    )
    assert longer.coordinate_names[3:] == tuple("a_" + n for n in base.coordinate_names[3:])
    q = base.neutral()
    q[base.index("shoulder_joint")] = 0.7  # the arm turned by 0.7 rad about z
    d = longer.transform_frame_to_world(q)[:3, 3] - base.transform_frame_to_world(q)[:3, 3]
    np.testing.assert_allclose(d, 0.15 * np.array([math.cos(0.7), math.sin(0.7), 0.0]), atol=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mesh_radius_about_the_spin_axis_in_any_orientation(seed):
    """A tessellated cylinder of radius r, turned and shifted along its axis: r to 1e-12; off-centre: refused."""
    import trimesh

    rng = np.random.default_rng(seed)
    r, R = 0.05 + 0.1 * rng.random(), _rotation(rng)
    mesh = trimesh.creation.cylinder(radius=r, height=0.03, sections=64)
    axis = R @ [0.0, 0.0, 1.0]
    vertices = mesh.vertices @ R.T + 0.02 * axis  # mesh frame turned by R, pushed along the axis
    got = mesh_wheel_radius(vertices, axis)
    assert abs(got.radius - r) < 1e-12 and got.offset < 1e-12 and abs(got.width - 0.03) < 1e-12
    # the same mesh given in its own frame with <origin> R and a scale: same radius
    T = np.eye(4)
    T[:3, :3] = R
    scaled = mesh_wheel_radius(mesh.vertices * 1000.0, axis, origin=T, scale=0.001)
    assert abs(scaled.radius - r) < 1e-12
    with pytest.raises(mm_dyn.WheelError, match="not centred on the spin axis"):
        mesh_wheel_radius(vertices + 0.1 * r * np.cross(axis, _rotation(rng)[:, 0]), axis, file="w.stl")


def test_collada_unit_is_applied(tmp_path):
    """A DAE in millimetres (<unit meter="0.001">) gives vertices in metres, as RViz draws it."""
    import trimesh

    from mm_dyn.description import mesh_vertices

    trimesh.creation.cylinder(radius=80.0, height=40.0, sections=32).export(tmp_path / "plain.dae")
    text = (tmp_path / "plain.dae").read_text()
    assert "<unit" not in text
    (tmp_path / "mm.dae").write_text(text.replace("<asset>", '<asset><unit meter="0.001" name="millimeter"/>', 1))
    plain, mm = mesh_vertices(tmp_path / "plain.dae"), mesh_vertices(tmp_path / "mm.dae")
    np.testing.assert_allclose(mm, plain * 0.001, rtol=0, atol=1e-15)
    assert abs(mesh_wheel_radius(mm, [0.0, 0.0, 1.0]).radius - 0.08) < 1e-6


def test_mesh_wheel_robot_equals_the_robot_given_its_radius(tmp_path):
    """An STL wheel in mm, turned in its file: radius from the mesh to 1e-6; the robot is the one given r."""
    R = _rotation(np.random.default_rng(5))
    stl = _mesh_package(tmp_path, 76.5, R)
    desc = read_description(XACRO, package_dirs=[tmp_path], xacro_args=_mesh_args(R))
    robot = mm_dyn.load(desc, DD, "tool")
    radii = desc.wheel_radii(DD)
    assert [(w.source, w.detail) for w in radii] == [("mesh", str(stl.resolve()))] * 2
    assert all(abs(w.radius - 0.0765) < 1e-6 for w in robot.wheels)
    given = mm_dyn.load(
        XACRO,
        mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint", radius=0.0765),
        "tool",
        package_dirs=[tmp_path],
        xacro_args=_mesh_args(R),
    )
    rng = np.random.default_rng(6)
    for _ in range(3):
        q, v = robot.random_configuration(rng), rng.normal(size=robot.nv)
        qp = robot.to_pinocchio(q)
        np.testing.assert_allclose(robot.constraint.matrix(qp), given.constraint.matrix(qp), atol=1e-6)
        np.testing.assert_allclose(
            robot.forward_dynamics(q, v, np.ones(robot.nu)), given.forward_dynamics(q, v, np.ones(robot.nu)), atol=1e-5
        )


def test_cli_info_and_view_of_a_xacro_package(tmp_path, capsys):
    """info names each radius's source (mesh with its file, primitive, given); view draws the mesh found."""
    import umsgpack

    from mm_dyn import viz
    from mm_dyn.cli import main

    R = _rotation(np.random.default_rng(7))
    stl = _mesh_package(tmp_path, 76.5, R)
    argv = [str(XACRO), "--left-wheel", "left_wheel_joint", "--right-wheel", "right_wheel_joint"]
    argv += ["--end-effector", "tool", "--package-dir", str(DATA), "--package-dir", str(tmp_path)]
    mesh_argv = argv + [f"--xacro-arg={k}:={v}" for k, v in _mesh_args(R).items()]
    assert main(["info", *mesh_argv]) == 0
    out = capsys.readouterr().out
    assert f"left_wheel_joint: 0.0765 m, mesh ({stl.resolve()})" in out
    assert main(["info", *argv]) == 0
    assert "right_wheel_joint: 0.08 m, primitive (cylinder)" in capsys.readouterr().out
    assert main(["info", *argv, "--wheel-radius", "0.081"]) == 0
    assert "left_wheel_joint: 0.081 m, given" in capsys.readouterr().out
    page = tmp_path / "view.html"
    assert main(["view", *mesh_argv, "--html", str(page)]) == 0
    assert "MeshCat.Viewer" in page.read_text()
    robot = mm_dyn.load(XACRO, DD, "tool", package_dirs=[tmp_path], xacro_args=_mesh_args(R))
    with viz.Viewer(robot) as viewer:
        node = viewer._window.tree.find(["meshcat", "mm_dyn", "robot", "visuals", "left_wheel_link_0"])
        geometry = umsgpack.unpackb(node.object)["object"]["geometries"][0]
    assert geometry["format"] == "stl" and bytes(geometry["data"].data) == stl.read_bytes()


def test_packages_from_ros_package_path_and_ament_prefix_path(tmp_path):
    """ROS_PACKAGE_PATH is crawled (a package named by its package.xml); AMENT_PREFIX_PATH gives share/<pkg>."""
    ros = tmp_path / "ws" / "src" / "group" / "checkout-dir"
    ros.mkdir(parents=True)
    (ros / "package.xml").write_text("<package><name>crawled_pkg</name></package>")
    ignored = tmp_path / "ws" / "src" / "skipped" / "hidden_pkg"
    ignored.mkdir(parents=True)
    (ignored / "package.xml").write_text("<package><name>hidden_pkg</name></package>")
    (ignored.parent / "COLCON_IGNORE").write_text("")
    share = tmp_path / "install" / "share" / "ament_pkg"
    share.mkdir(parents=True)
    (share / "package.xml").write_text("<package><name>ament_pkg</name></package>")
    (share / "meshes").mkdir()
    (share / "meshes" / "a.stl").write_text("solid a\nendsolid a\n")
    env = {"ROS_PACKAGE_PATH": str(tmp_path / "ws" / "src"), "AMENT_PREFIX_PATH": str(tmp_path / "install")}
    index = PackageIndex(environ=env)
    assert index.find("crawled_pkg") == ros.resolve() and index.find("ament_pkg") == share.resolve()
    assert index.resolve("package://ament_pkg/meshes/a.stl") == ((share / "meshes" / "a.stl").resolve(), "")
    with pytest.raises(mm_dyn.PackageNotFoundError, match="hidden_pkg") as info:
        index.find("hidden_pkg")
    assert str(tmp_path / "ws" / "src") in info.value.searched and str(tmp_path / "install" / "share") in str(
        info.value
    )


def test_plain_urdf_reading_is_pinocchios_model_and_radius():
    """A plain URDF read once: the model equals Pinocchio's own parse of the file, the radius the file's."""
    import xml.etree.ElementTree as ET

    path, dirs = mm_dyn.example_robot_data_urdf("tiago")
    desc = read_description(path, package_dirs=dirs)
    assert desc.xacro is None
    ours, theirs = desc.model(), pin.buildModelFromUrdf(str(path))
    assert list(ours.names) == list(theirs.names)
    for j in range(1, theirs.njoints):
        np.testing.assert_array_equal(ours.inertias[j].toDynamicParameters(), theirs.inertias[j].toDynamicParameters())
        np.testing.assert_array_equal(ours.jointPlacements[j].homogeneous, theirs.jointPlacements[j].homogeneous)
    root = ET.parse(path).getroot()
    child = next(j.find("child").get("link") for j in root.iter("joint") if j.get("name") == "wheel_left_joint")
    link = next(link for link in root.iter("link") if link.get("name") == child)
    expected = max(float(c.get("radius")) for c in link.iter("cylinder"))
    got = desc.wheel_radius("wheel_left_joint")
    assert (got.radius, got.source, got.detail) == (expected, "primitive", "cylinder")


def test_one_reading_feeds_every_consumer(monkeypatch):
    """The file is read once; no consumer parses it again from disk (model, mimics, radii, visual geometry)."""
    import xacro
    import yourdfpy

    def refuse(*_args, **_kwargs):
        raise AssertionError("a second reading of the file")

    for owner, name in [
        (pin, "buildModelFromUrdf"),
        (pin, "buildGeomFromUrdf"),
        (yourdfpy.URDF, "load"),
        (xacro, "process_file"),
    ]:
        monkeypatch.setattr(owner, name, refuse)
    reads = []
    original = Path.read_text

    def counting(self, *args, **kwargs):
        if self.resolve() == XACRO.resolve():
            reads.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Path, "read_text", counting)
    robot = mm_dyn.load(XACRO, DD, "tool")
    assert robot.visual_model.ngeoms == 3 and len(robot.mimic_joints) == 1 and robot.wheels[0].radius == 0.08
    assert len(reads) == 1


def test_the_find_patch_is_scoped(tmp_path):
    """xacro's own $(find) resolver is back after an expansion that succeeds and after one that fails."""
    from xacro import substitution_args

    before = (substitution_args._eval_find, substitution_args._eval_dict["find"])
    path = tmp_path / "eval.urdf.xacro"
    path.write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="e">'
        '<xacro:include filename="$(find mini_wheel_description)/urdf/wheel.xacro"/>'
        '<link name="base"/><xacro:wheel prefix="" side="left" reflect="1" parent="base" radius="0.05" '
        'width="0.02" mass="0.3" separation="0.3"/></robot>'
    )
    desc = read_description(path, package_dirs=[DATA])
    assert desc.xacro.files == ((DATA / "mini_wheel_description" / "urdf" / "wheel.xacro").resolve(),)
    assert desc.wheel_radius("left_wheel_joint").radius == 0.05
    assert (substitution_args._eval_find, substitution_args._eval_dict["find"]) == before
    with pytest.raises(mm_dyn.PackageNotFoundError):
        read_description(path)  # tmp_path holds no mini_wheel_description
    assert (substitution_args._eval_find, substitution_args._eval_dict["find"]) == before
