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


def _tiago(**kw):
    path, dirs = _erd("tiago")
    return mm_dyn.load(
        path,
        mm_dyn.DifferentialDrive("wheel_left_joint", "wheel_right_joint"),
        "arm_tool_link",
        package_dirs=dirs,
        **kw,
    )


def test_locked_hand_is_the_full_model_at_the_locked_angles(rng):
    """Locked joints (glob pattern, values): M and the tool pose equal the full TIAGo's at those angles."""
    full = _tiago()
    locked = _tiago(locked_joints={"hand_*": None, "hand_thumb_abd_joint": 0.3, "torso_lift_joint": 0.2})
    hand = [n for n in full.coordinate_names if n.startswith("hand_")]
    assert len(hand) == 36
    assert locked.n == full.n - 37
    assert not set(hand) & set(locked.coordinate_names)
    assert locked.locked_joints["hand_thumb_abd_joint"] == 0.3
    for _ in range(3):
        q = locked.random_configuration(rng)
        qf = np.zeros(full.n)
        for i, name in enumerate(locked.coordinate_names):
            qf[full.index(name)] = q[i]
        for name, value in locked.locked_joints.items():
            qf[full.index(name)] = value
        keep = [full.index(n) for n in locked.coordinate_names]
        np.testing.assert_allclose(locked.mass_matrix(q), full.mass_matrix(qf)[np.ix_(keep, keep)], atol=1e-10)
        np.testing.assert_allclose(locked.transform_frame_to_world(q), full.transform_frame_to_world(qf), atol=1e-12)


def test_passive_joints_are_coordinates_but_not_inputs():
    robot = _tiago(locked_joints=["hand_*"], passive_joints=["head_*"])
    assert {"head_1_joint", "head_2_joint"} <= set(robot.reduced_velocity_names)
    assert not {"head_1_joint", "head_2_joint"} & set(robot.input_names)
    assert robot.nu == robot.nv - 2
    # an acceleration of the head alone needs a head torque: not producible
    vdot = np.zeros(robot.nv)
    vdot[robot.reduced_velocity_names.index("head_1_joint")] = 1.0
    with pytest.raises(mm_dyn.InvalidArgumentError, match="under-actuated"):
        robot.inverse_dynamics(robot.neutral(), np.zeros(robot.nv), vdot)


def test_panda_finger_mimic_is_dependent_and_not_an_input(rng):
    path, dirs = _erd("panda")
    robot = mm_dyn.compose(
        "omni_platform", path, mm_dyn.Omnidirectional(OMNI), "panda_hand", mount_frame="arm_mount", package_dirs=dirs
    )
    i1, i2 = robot.index("panda_finger_joint1"), robot.index("panda_finger_joint2")
    assert "panda_finger_joint2" not in robot.reduced_velocity_names
    assert "panda_finger_joint2" not in robot.input_names
    assert "panda_finger_joint1" in robot.input_names
    (m,) = robot.mimic_joints
    assert (m.multiplier, m.offset) == (1.0, 0.0)  # the URDF's <mimic joint="panda_finger_joint1"/>
    q = robot.random_configuration(rng)
    assert q[i2] == q[i1]
    F = robot.F(q)
    np.testing.assert_array_equal(F[i2], F[i1])
    np.testing.assert_allclose(robot.constraint_matrix(q) @ F, 0.0, atol=1e-12)


def test_locking_errors_are_actionable():
    with pytest.raises(mm_dyn.JointNotFoundError, match="gripper_"):
        _tiago(locked_joints=["gripper_*"])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="not wheels"):
        _tiago(locked_joints=["wheel_left_joint"])
    with pytest.raises(mm_dyn.InvalidArgumentError, match="finite"):
        _tiago(locked_joints={"torso_lift_joint": float("nan")})
    with pytest.raises(mm_dyn.JointNotFoundError, match="passive_joints"):
        _tiago(passive_joints=["neck_*"])


def test_cli_info_shows_inputs_locked_and_passive_joints(capsys):
    from mm_dyn.cli import main

    path, _ = _erd("tiago")
    argv = ["info", str(path), "--left-wheel", "wheel_left_joint", "--right-wheel", "wheel_right_joint"]
    argv += ["--end-effector", "arm_tool_link", "--locked-joint", "hand_*", "--passive-joint", "head_2_joint"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "locked joints: hand_index_abd_joint=0" in out
    assert "(36 in all)" in out
    assert "passive joints: head_2_joint" in out
    inputs = next(line for line in out.splitlines() if "inputs tau" in line)
    assert "head_1_joint" in inputs and "head_2_joint" not in inputs


def test_locked_model_keeps_its_visual_geometry_consistent():
    robot = _tiago(locked_joints=["hand_*"])
    geom = robot.visual_model
    assert len(geom.geometryObjects) > 0
    assert max(g.parentJoint for g in geom.geometryObjects) < robot.model.njoints


def test_cli_info_builds_a_mecanum_platform(capsys):
    from mm_dyn.cli import main

    path = mm_dyn.urdf_directory() / "mecanum_5dof.urdf"
    wheels = ",".join(f"wheel_{k}_joint" for k in ("front_left", "front_right", "rear_left", "rear_right"))
    assert main(["info", str(path), "--mecanum-wheels", wheels, "--end-effector", "tool"]) == 0
    out = capsys.readouterr().out
    assert "(Mecanum)" in out and "roller angle 45 deg" in out and "roller angle -45 deg" in out
    assert main(["info", str(path), "--mecanum-wheels", "a,b", "--end-effector", "tool"]) == 2
    assert "four joints" in capsys.readouterr().err
