"""Real upstream ROS description packages, loaded end to end without ROS.

``tests/data/ros/upstream`` holds the xacro, URDF and YAML text of four upstream
packages, unchanged (``README.md`` there names each repository and commit):
PAL Robotics' PMB2 base (``pmb2_description`` with ``pal_urdf_utils``), the
Universal Robots ROS 2 description (``ur_description``: ``xacro.load_yaml``
parameters) and Clearpath's Husky (``husky_description``, ROS 1: ``$(optenv)``
everywhere, four wheels, four dependency packages that are not copied). The
references are the numbers in those upstream files, read here by the test (the
xacro properties, the YAML parameters), and the constrained dynamics solved here
from Pinocchio's own terms: the KKT system

.. math::

    \\begin{bmatrix} M & A^T \\\\ A & 0 \\end{bmatrix}
    \\begin{bmatrix} \\ddot q \\\\ -\\lambda \\end{bmatrix} =
    \\begin{bmatrix} S\\tau - h \\\\ -\\dot A \\dot q \\end{bmatrix},

with A the horizontal velocity rows of each driving wheel's contact point
(Pinocchio frame Jacobians, the radius read from the upstream file) and
:math:`\\dot A \\dot q` by central differences along :math:`\\dot q`.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn
from mm_dyn.description import UnresolvedPackageWarning, read_description

UPSTREAM = Path(__file__).parent / "data" / "ros" / "upstream"
PMB2 = UPSTREAM / "pmb2_description" / "robots" / "pmb2.urdf.xacro"
UR = UPSTREAM / "ur_description" / "urdf" / "ur.urdf.xacro"
HUSKY = UPSTREAM / "husky_description" / "urdf" / "husky.urdf.xacro"
PMB2_DD = mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint")
HUSKY_DD = mm_dyn.DifferentialDrive("front_left_wheel", "front_right_wheel")
#: The packages husky.urdf.xacro includes a file of, unconditionally, and that are not vendored.
HUSKY_DEPENDENCIES = {
    "fath_pivot_mount_description": "urdf/lockmount.urdf.xacro",
    "flir_camera_description": "urdf/flir_blackflys.urdf.xacro",
    "lms1xx": "urdf/sick_lms1xx.urdf.xacro",
    "velodyne_description": "urdf/VLP-16.urdf.xacro",
}


@pytest.fixture(scope="module")
def pmb2():
    """PMB2's description, read once: its <gazebo> plugin names a package that is not vendored."""
    with pytest.warns(UnresolvedPackageWarning, match=r"pmb2_controller_configuration.* only in <gazebo>"):
        return read_description(PMB2, package_dirs=[UPSTREAM])


def _property(file: Path, name: str) -> float:
    """A ``<xacro:property name=... value=...>`` number, read from the upstream text."""
    m = re.search(rf'<xacro:property\s+name="{name}"\s+value="([^"$]+)"', file.read_text())
    assert m is not None, f"no property {name} in {file}"
    return float(m.group(1))


def _stand_ins(root: Path) -> Path:
    """Empty stand-ins of Husky's dependency packages (their macros are used only by accessories that are off)."""
    for pkg, rel in HUSKY_DEPENDENCIES.items():
        (root / pkg / rel).parent.mkdir(parents=True)
        (root / pkg / "package.xml").write_text(f'<package format="3"><name>{pkg}</name></package>')
        (root / pkg / rel).write_text('<robot xmlns:xacro="http://ros.org/wiki/xacro"/>')
    return root


def _kkt_acceleration(robot, wheels: dict[str, float], q, qdot, tau) -> np.ndarray:
    """q'' of the rolling wheels' contact constraints, solved from Pinocchio's M, h and frame Jacobians."""
    model = robot.model
    data = model.createData()
    for i, name in enumerate(robot.coordinate_names):  # q' is in Pinocchio's velocity order
        assert model.joints[model.getJointId(name)].idx_v == i

    def rows(q_):
        qp = robot.to_pinocchio(q_)
        pin.computeJointJacobians(model, data, qp)
        pin.updateFramePlacements(model, data)
        out = []
        for joint, r in wheels.items():
            J = pin.getJointJacobian(model, data, model.getJointId(joint), pin.LOCAL_WORLD_ALIGNED)
            Jc = J[:3] + r * pin.skew(np.array([0.0, 0.0, 1.0])) @ J[3:]  # v_c = v_O + omega x (-r z)
            out.append(Jc[:2])
        return np.vstack(out)

    eps = 1e-6
    drift = (rows(q + eps * qdot) - rows(q - eps * qdot)) / (2 * eps) @ qdot
    A = rows(q)
    qp = robot.to_pinocchio(q)
    M = pin.crba(model, data, qp)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.rnea(model, data, qp, qdot, np.zeros(model.nv)) + model.damping * qdot  # the URDF's <dynamics damping>
    S = np.zeros((robot.n, robot.nu))
    S[robot.input_indices, np.arange(robot.nu)] = 1.0
    k = A.shape[0]
    KKT = np.block([[M, A.T], [A, np.zeros((k, k))]])
    sol = np.linalg.lstsq(KKT, np.concatenate([S @ tau - h, -drift]), rcond=None)[0]  # A has a dependent row
    assert np.abs(A @ qdot).max() < 1e-9  # the state rolls without slipping
    return sol[: robot.n]


def _check_forward_dynamics(robot, wheels: dict[str, float], seed: int) -> None:
    rng = np.random.default_rng(seed)
    q = robot.random_configuration(rng)
    v = rng.normal(size=robot.nv)
    tau = rng.normal(size=robot.nu)
    vdot = robot.forward_dynamics(q, v, tau)
    qdot = robot.qdot(q, v)
    qddot = robot.F(q) @ vdot + robot.F_dot(q, v) @ v
    ref = _kkt_acceleration(robot, wheels, q, qdot, tau)
    np.testing.assert_allclose(qddot, ref, atol=1e-6 * max(1.0, np.abs(ref).max()))


def test_pmb2_base_loads_end_to_end(pmb2):
    """PAL's PMB2: two wheels on prismatic suspensions, four two-joint casters; xacro → model → dynamics."""
    desc = pmb2
    base = UPSTREAM / "pmb2_description" / "urdf" / "base" / "base.urdf.xacro"
    radius = _property(base, "wheel_radius")
    for joint in ("wheel_left_joint", "wheel_right_joint"):
        r = desc.wheel_radius(joint)
        assert (r.radius, r.source, r.detail) == (radius, "primitive", "sphere")
    # the model is Pinocchio's own parse of the xacro output (mm-dyn only rewrote the mesh paths)
    ref = pin.buildModelFromXML(desc.xacro.xml)
    model = desc.model()
    assert list(model.names) == list(ref.names)
    for a, b in zip(model.inertias, ref.inertias, strict=True):
        assert np.allclose(a.toDynamicParameters(), b.toDynamicParameters())
    assert "package://pmb2_description/meshes/wheels/wheel.stl" in desc.missing  # meshes are not vendored
    assert desc.xacro.unresolved == {"pmb2_controller_configuration": "gazebo"}  # the plugin's parameters
    assert all("pmb2_controller_configuration" not in str(j) for j in desc.urdf.robot.joints + desc.urdf.robot.links)
    robot = mm_dyn.load(desc, PMB2_DD, "base_footprint", passive_joints=["caster_*"], locked_joints=["suspension_*"])
    separation = _property(base, "wheel_separation")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.to_pinocchio(robot.neutral()))
    left, right = (data.oMi[robot.model.getJointId(f"wheel_{s}_joint")].translation for s in ("left", "right"))
    assert np.isclose(np.linalg.norm(left - right), separation)
    assert robot.nu == 2 and robot.n == 3 + 2 + 8
    _check_forward_dynamics(robot, {"wheel_left_joint": radius, "wheel_right_joint": radius}, seed=3)


def test_pmb2_wheel_radius_from_a_stand_in_mesh_in_the_upstream_pose(tmp_path, pmb2):
    """With the collision sphere removed, the radius comes from the visual mesh, posed per side as upstream."""
    import trimesh

    desc = pmb2
    radius, width = 0.0983, 0.0877  # about the upstream wheel.stl (not vendored)
    pkg = tmp_path / "pmb2_description"
    (pkg / "meshes" / "wheels").mkdir(parents=True)
    (pkg / "package.xml").write_text('<package format="3"><name>pmb2_description</name></package>')
    mesh = trimesh.creation.cylinder(radius=radius, height=width, sections=128)
    mesh.apply_translation([0.0, 0.0, 0.0005])  # off-centre along the axis, as the upstream mesh
    mesh.export(pkg / "meshes" / "wheels" / "wheel.stl")
    root = ET.fromstring(desc.xacro.xml)
    for link in root.iter("link"):
        if link.get("name") in ("wheel_left_link", "wheel_right_link"):
            for col in link.findall("collision"):
                link.remove(col)
            rpy = link.find("visual/origin").get("rpy").split()
            assert abs(float(rpy[0])) > 3.0 if link.get("name") == "wheel_left_link" else float(rpy[0]) == 0.0
    urdf = tmp_path / "pmb2_mesh_wheels.urdf"
    urdf.write_text(ET.tostring(root, encoding="unicode"))
    mesh_desc = read_description(urdf, package_dirs=[tmp_path])
    for joint in ("wheel_left_joint", "wheel_right_joint"):
        r = mesh_desc.wheel_radius(joint)
        assert r.source == "mesh" and r.detail == str((pkg / "meshes" / "wheels" / "wheel.stl").resolve())
        assert abs(r.radius - radius) < 1e-6
    kw = {"passive_joints": ["caster_*"], "locked_joints": ["suspension_*"]}
    from_mesh = mm_dyn.load(mesh_desc, PMB2_DD, "base_footprint", **kw)
    given = mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint", radius=radius)
    by_hand = mm_dyn.load(urdf, given, "base_footprint", package_dirs=[tmp_path], **kw)
    rng = np.random.default_rng(5)
    q, v, tau = from_mesh.random_configuration(rng), rng.normal(size=from_mesh.nv), rng.normal(size=2)
    np.testing.assert_allclose(from_mesh.forward_dynamics(q, v, tau), by_hand.forward_dynamics(q, v, tau), atol=1e-5)


def test_husky_needs_its_dependencies_and_loads_on_one_axle(tmp_path, monkeypatch):
    """Husky (ROS 1, $(optenv) arguments): the missing dependency is named; with stand-ins it loads."""
    for var in [v for v in os.environ if v.startswith("HUSKY_")]:
        monkeypatch.delenv(var)
    with pytest.raises(mm_dyn.PackageNotFoundError) as info:
        read_description(HUSKY, package_dirs=[UPSTREAM])
    msg = str(info.value)
    assert info.value.package == "fath_pivot_mount_description"
    assert "husky_description's package.xml declares it" in msg and str(UPSTREAM) in msg
    deps = _stand_ins(tmp_path / "deps")
    extend = 0.1
    monkeypatch.setenv("HUSKY_FRONT_BUMPER_EXTEND", str(extend))  # $(optenv HUSKY_FRONT_BUMPER_EXTEND 0)
    desc = read_description(HUSKY, package_dirs=[UPSTREAM, deps])
    base_x = _property(HUSKY, "base_x_size")
    box = desc.urdf.link_map["base_link"].collisions[0]
    assert np.isclose(box.geometry.box.size[0], base_x + extend) and np.isclose(box.origin[0, 3], extend / 2)
    radius = _property(HUSKY, "wheel_radius")
    robot = mm_dyn.load(desc, HUSKY_DD, "top_plate_link", passive_joints=["rear_*_wheel"])
    assert [desc.wheel_radius(j).describe() for j in ("front_left_wheel", "front_right_wheel")] == [
        f"{j}: {radius:g} m, primitive (cylinder)" for j in ("front_left_wheel", "front_right_wheel")
    ]
    assert robot.input_names == ("front_left_wheel", "front_right_wheel")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.to_pinocchio(robot.neutral()))
    fl = data.oMi[robot.model.getJointId("front_left_wheel")].translation
    rr = data.oMi[robot.model.getJointId("rear_right_wheel")].translation
    np.testing.assert_allclose(fl - rr, [_property(HUSKY, "wheelbase"), _property(HUSKY, "track"), 0.0])
    _check_forward_dynamics(robot, {"front_left_wheel": radius, "front_right_wheel": radius}, seed=11)


def test_mm_dyn_info_on_the_upstream_husky(tmp_path, capsys, monkeypatch):
    from mm_dyn.cli import main

    for var in [v for v in os.environ if v.startswith("HUSKY_")]:
        monkeypatch.delenv(var)
    deps = _stand_ins(tmp_path / "deps")
    argv = ["info", str(HUSKY), "--package-dir", str(UPSTREAM), "--package-dir", str(deps)]
    argv += ["--left-wheel", "front_left_wheel", "--right-wheel", "front_right_wheel"]
    argv += ["--passive-joint", "rear_*_wheel", "--end-effector", "top_plate_link"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    radius = _property(HUSKY, "wheel_radius")
    for joint in ("front_left_wheel", "front_right_wheel"):
        assert f"{joint}: {radius:g} m, primitive (cylinder)" in out
    assert "passive joints: rear_left_wheel, rear_right_wheel" in out


def test_ur_yaml_parameters_reach_the_model():
    """UR's ROS 2 description: an argument used before its declaration is named; the YAML parameters load."""
    import yaml

    with pytest.raises(mm_dyn.XacroError, match=r"argument 'name' is used .* before its declaration") as info:
        read_description(UR, xacro_args={"ur_type": "ur5e"})
    assert "xacro_args={'name': 'ur'}" in str(info.value)
    with pytest.raises(mm_dyn.XacroError, match=r"ur_type='ur5x' \(its default\)") as info:
        read_description(UR, xacro_args={"name": "ur"})
    assert "ur5e/" in str(info.value)  # what config/ holds
    desc = read_description(UR, xacro_args={"name": "ur", "ur_type": "ur5e"})
    config = UPSTREAM / "ur_description" / "config" / "ur5e"
    assert {f.name for f in desc.xacro.files if f.suffix == ".yaml"} == {p.name for p in config.glob("*.yaml")}
    physical = yaml.safe_load((config / "physical_parameters.yaml").read_text())
    limits = yaml.safe_load((config / "joint_limits.yaml").read_text())["joint_limits"]
    kinematics = yaml.safe_load((config / "default_kinematics.yaml").read_text())["kinematics"]
    model = desc.model()
    masses = physical["inertia_parameters"]
    for link, key in [("shoulder_link", "shoulder_mass"), ("forearm_link", "forearm_mass")]:
        body = model.frames[model.getFrameId(link)]
        assert np.isclose(model.inertias[body.parentJoint].mass, masses[key])
    jid = model.getJointId("elbow_joint")
    assert np.isclose(model.upperPositionLimit[model.joints[jid].idx_q], limits["elbow_joint"]["max_position"])
    parent = model.frames[model.getFrameId("base_link_inertia")].placement  # the joint's <parent> link
    shoulder = parent.actInv(model.jointPlacements[model.getJointId("shoulder_pan_joint")])
    np.testing.assert_allclose(shoulder.translation, [kinematics["shoulder"][c] for c in "xyz"], atol=1e-12)
    rpy = [kinematics["shoulder"][c] for c in ("roll", "pitch", "yaw")]
    np.testing.assert_allclose(shoulder.rotation, pin.rpy.rpyToMatrix(*rpy), atol=1e-12)


def test_ur5e_on_the_pmb2_base_is_a_mobile_manipulator(pmb2):
    """The two upstream descriptions composed: the arm on the base, the dynamics against the KKT solve."""
    base = pmb2
    arm = read_description(UR, xacro_args={"name": "ur", "ur_type": "ur5e"})
    placement = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.3]))
    robot = mm_dyn.compose(
        base,
        arm,
        PMB2_DD,
        "tool0",
        placement=placement,
        passive_joints=["caster_*"],
        locked_joints=["suspension_*"],
    )
    assert robot.nu == 2 + 6
    radius = _property(UPSTREAM / "pmb2_description" / "urdf" / "base" / "base.urdf.xacro", "wheel_radius")
    _check_forward_dynamics(robot, {"wheel_left_joint": radius, "wheel_right_joint": radius}, seed=7)


HEAD = '<robot name="r" xmlns:xacro="http://ros.org/wiki/xacro">\n'
LINK = '<link name="base_link"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'


@pytest.mark.parametrize(
    ("body", "outcome"),
    [
        ('<xacro:arg name="ctl" default="$(find no_ctl)/c.yaml"/>' + LINK + "</inertial></link>", "loads"),
        (
            LINK + '</inertial></link><gazebo><plugin name="p" filename="x.so">$(find no_ctl)/c.yaml</plugin></gazebo>',
            "warns",
        ),
        (
            LINK + '</inertial><visual><geometry><mesh filename="$(find no_ctl)/m.stl"/></geometry></visual></link>',
            "missing mesh",
        ),
        (LINK + '</inertial></link><link name="$(find no_ctl)"/>', "error"),
        ('<xacro:include filename="$(find no_ctl)/urdf/x.xacro"/>' + LINK + "</inertial></link>", "error"),
        (
            LINK + '</inertial></link><xacro:property name="p" value="${xacro.load_yaml(\'$(find no_ctl)/p.yaml\')}"/>'
            '<link name="${p}"/>',
            "error",
        ),
    ],
    ids=["unused-arg-default", "gazebo-only", "mesh", "link-name", "include", "load-yaml"],
)
def test_a_package_not_found_is_an_error_only_where_the_model_needs_it(tmp_path, body, outcome):
    """Husky's ROS 2 arg default and PMB2's <gazebo> plugin load; an include, a yaml or a link name do not."""
    import warnings

    path = tmp_path / "r.urdf.xacro"
    path.write_text(HEAD + body + "</robot>")
    if outcome == "error":
        with pytest.raises(mm_dyn.PackageNotFoundError, match=r"\$\(find no_ctl\) in .*r\.urdf\.xacro") as info:
            read_description(path)
        assert info.value.package == "no_ctl" and str(tmp_path) in info.value.searched
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        desc = read_description(path)
    assert [type(w.message) for w in caught] == ([UnresolvedPackageWarning] if outcome == "warns" else [])
    assert desc.xacro.unresolved == {"no_ctl": {"loads": "unused", "warns": "gazebo"}.get(outcome, "mesh")}
    assert [link.name for link in desc.urdf.robot.links] == ["base_link"]
    assert desc.urdf.link_map["base_link"].inertial.mass == 1.0 and desc.model().nq == 0
    if outcome == "mesh":
        assert desc.missing == {
            "/mm-dyn-package-not-found/no_ctl/m.stl": "$(find no_ctl): ROS package 'no_ctl' not found"
        }
