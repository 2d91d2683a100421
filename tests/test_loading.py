"""Loading real URDFs: clashing names, errors naming the file, locked, mimic and passive joints."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mm_dyn

OMNI = ["wheel1_joint", "wheel2_joint", "wheel3_joint"]


def _erd(name):
    return mm_dyn.example_robot_data_urdf(name)


def test_z1_with_a_link_and_a_joint_of_the_same_name_composes():
    path, dirs = _erd("z1")
    robot = mm_dyn.compose(
        "omni_platform", path, mm_dyn.Omnidirectional(OMNI), "gripperStator", mount_frame="arm_mount", package_dirs=dirs
    )
    m = robot.model
    # the link keeps its name (looked up by type: body first); the fixed joint's frame is renamed
    assert m.frames[robot.ee_frame_id].type == pin.FrameType.BODY
    jf = m.getFrameId("gripperStator_joint")
    assert m.frames[jf].type == pin.FrameType.FIXED_JOINT
    q = robot.random_configuration(np.random.default_rng(0))
    # a fixed joint's frame and its child link coincide: same pose seen from both frames
    np.testing.assert_allclose(
        robot.transform_frame_to_world(q, "gripperStator"),
        robot.transform_frame_to_world(q, "gripperStator_joint"),
        atol=1e-12,
    )
    # the same arm alone in Pinocchio, mounted where compose put it: same end-effector height above the mount
    arm = pin.buildModelFromUrdf(str(path))
    arm_data = arm.createData()
    qa = np.zeros(arm.nq)
    pin.framesForwardKinematics(arm, arm_data, qa)
    fid = next(i for i, f in enumerate(arm.frames) if f.name == "gripperStator" and f.type == pin.FrameType.BODY)
    expected = robot.transform_frame_to_world(robot.neutral(), "arm_mount")[:3, 3] + arm_data.oMf[fid].translation
    np.testing.assert_allclose(robot.transform_frame_to_world(robot.neutral())[:3, 3], expected, atol=1e-12)
    assert robot.nu == 3 + 7  # wheels and z1's six joints and gripper


def test_names_shared_by_platform_and_arm_are_prefixed(tmp_path):
    """An arm whose link and joint names are the platform's own (base_link, wheel1_joint)."""
    arm = tmp_path / "arm.urdf"
    arm.write_text(
        """<?xml version="1.0"?>
<robot name="clash">
  <link name="base_link"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="wheel1_link"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="wheel1_joint" type="revolute"><parent link="base_link"/><child link="wheel1_link"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>
"""
    )
    robot = mm_dyn.compose(
        "omni_platform", arm, mm_dyn.Omnidirectional(OMNI), "arm_wheel1_link", mount_frame="arm_mount"
    )
    plain = mm_dyn.load("omni_platform")
    assert "arm_wheel1_joint" in robot.coordinate_names
    # the platform's wheel keeps its geometry, the arm joint is an arm coordinate and an input
    np.testing.assert_allclose(robot.wheels[0].center_in_platform, plain.wheels[0].center_in_platform, atol=1e-15)
    assert "arm_wheel1_joint" in robot.input_names
    assert robot.index("arm_wheel1_joint") in robot.arm_indices


def test_bad_mimic_tag_is_a_urdf_error_naming_the_file(tmp_path):
    bad = tmp_path / "bad_mimic.urdf"
    text = (mm_dyn.urdf_directory() / "planar_2dof.urdf").read_text()
    text = text.replace(
        '<joint name="joint2" type="revolute">',
        '<joint name="joint2" type="revolute">\n    <mimic joint="joint1" multiplier="x"/>',
    )
    bad.write_text(text)
    with pytest.raises(mm_dyn.URDFError, match=r"bad_mimic\.urdf.*(valid URDF|multiplier)"):
        mm_dyn.load(bad, mm_dyn.DifferentialDrive("left_wheel_joint", "right_wheel_joint"), "tool")


def test_every_parser_failure_is_a_urdf_error(tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text(
        '<robot name="x"><link name="a"/><joint name="j" type="revolute"><parent link="a"/></joint></robot>'
    )
    with pytest.raises(mm_dyn.URDFError, match=r"broken\.urdf"):
        mm_dyn.compose("omni_platform", broken, mm_dyn.Omnidirectional(OMNI), "a")


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")
@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan])
def test_forward_dynamics_names_a_non_finite_heading(bad):
    for name in ("planar_2dof", "omni_3dof"):
        robot = mm_dyn.load(name)
        q = robot.neutral()
        q[2] = bad
        with pytest.raises(mm_dyn.NonFiniteError, match="platform_yaw"):
            robot.forward_dynamics(q, np.zeros(robot.nv), np.zeros(robot.nu))
        with pytest.raises(mm_dyn.NonFiniteError, match="platform_yaw"):
            robot.forward_dynamics(q, np.zeros(robot.nv), np.zeros(robot.nu), model="no_coupling")
